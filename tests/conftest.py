"""Shared fixtures: the thesis' chief and deputies (Ginn Example 1), bodies."""
from pathlib import Path

import numpy as np
import pytest

from formopt.constants import load_body
from formopt.elements import Chief
from formopt.problem import load_problem

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"


@pytest.fixture(scope="session")
def ginn():
    """problems/ginn_example1.yaml loaded (JGM-2 body)."""
    return load_problem(PROBLEMS / "ginn_example1.yaml")


@pytest.fixture(scope="session")
def earth():
    return load_body("earth_jgm2")


@pytest.fixture(scope="session")
def earth_2b():
    return load_body("earth_twobody")


def circular_chief(body, r=8000.0, i_deg=35.0):
    """Exactly circular chief at the ascending node on the X axis (as Ginn Eq. 3.34)."""
    v = np.sqrt(body.mu / r)
    i = np.radians(i_deg)
    return Chief.from_eci(body, [r, 0.0, 0.0], [0.0, v * np.cos(i), v * np.sin(i)])
