"""The model interface every relative-dynamics model implements.

A model is declared once as CasADi SX expressions and wrapped in ``casadi.Function`` objects;
propagation, analytic corrections and every NLP reuse the same function. A model states:

- ``rhs``: ``casadi.Function('rhs', [s, x, u, p], [dx/ds])`` where ``s`` is the independent
  variable (time t in s from the epoch, or the chief's true anomaly f in rad for the
  Tschauner-Hempel models), ``x`` the model state, ``u`` a control acceleration in the chief's
  LVLH frame (km/s^2; for impulses and continuous thrust), ``p`` the numeric parameters;
- ``state_names`` / ``param_names``: the layouts;
- ``params(chief)``: the parameter vector for a chief (body constants, chief orbit);
- ``initial_state(chief, x_lvlh)`` and ``to_lvlh(chief, s, X)``: the map between the model
  state and the deputy's LVLH state [x, y, z, vx, vy, vz] (km, km/s);
- ``eci(chief, s, X)``: chief and deputy ECI states where the model has them, else None;
- optionally ``analytic(chief, x0_lvlh, s)``: a closed-form solution (STM) in LVLH.

Capabilities: ``has_j2`` (the model carries J2 effects), ``keplerian`` (no J2 anywhere: the
chief's orbit is a Kepler orbit, energy matching and exact-period closure apply),
``circular_chief`` (valid only about a circular chief), ``relative_to_chief`` (the state is the
deputy relative to the real chief, so a deputy at the origin stays there; False for models
written about a mean reference orbit, e.g. ``ss_mean``, whose forcing also moves the chief).

State layout (what the NLP layer's symbolic maps, :class:`formopt.nlp.lvlh_sx.ModelMaps`, need
to know instead of the model's name): ``layout`` is one of ``LAYOUTS``:

- ``"lvlh"``: the state is the deputy's LVLH state itself (hcw, hcw2, ss, ss2, ...);
- ``"th"``: the Tschauner-Hempel normalised state in true anomaly (th, th2; ``extra['rho0']``);
- ``"lvlh+chief_polar"``: the LVLH state followed by the chief's polar state (nonlinear);
- ``"eci_pair"``: the chief's and the deputy's ECI states (truth).

``chief_part``: the names of the chief's part of the state (empty when the state has none), in
state order; ``chief_part_at``: where it starts in the state vector. ``fast_propagation``: the
compiled Stoermer-Cowell propagator (formopt.fastprop: ECI two-body + J2, chief and deputy)
integrates this model, so its truth propagations, verifications and flights may use it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import casadi as ca
import numpy as np

from ..elements import Chief

LVLH_NAMES = ("x", "y", "z", "vx", "vy", "vz")
LAYOUTS = ("lvlh", "th", "lvlh+chief_polar", "eci_pair")


@dataclass
class Model:
    """One relative-dynamics model: its CasADi ``rhs(s, x, u, p)``, state and parameter layouts,
    the maps between its state and the LVLH state, its sources and its capabilities (every field
    is described in the module docstring above). Built by ``formopt.models.get_model(name)``."""

    name: str
    title: str
    independent: str  # "t" (s) or "f" (rad, chief true anomaly)
    state_names: tuple[str, ...]
    param_names: tuple[str, ...]
    rhs: ca.Function
    params: Callable[[Chief], np.ndarray]
    initial_state: Callable[[Chief, np.ndarray], np.ndarray]
    to_lvlh: Callable[[Chief, np.ndarray, np.ndarray], np.ndarray]
    equations: str
    assumptions: str
    eci: Optional[Callable[[Chief, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]] = None
    analytic: Optional[Callable[[Chief, np.ndarray, np.ndarray], np.ndarray]] = None
    has_j2: bool = False
    keplerian: bool = True
    circular_chief: bool = True
    relative_to_chief: bool = True
    layout: str = "lvlh"
    chief_part: tuple[str, ...] = ()
    chief_part_at: int = 0
    fast_propagation: bool = False
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.layout not in LAYOUTS:
            raise ValueError(f"model {self.name}: layout must be one of {LAYOUTS}, got {self.layout!r}")

    @property
    def nx(self) -> int:
        """Length of the model state x."""
        return len(self.state_names)

    @property
    def np(self) -> int:
        """Length of the parameter vector p (``params(chief)``)."""
        return len(self.param_names)

    def span(self, chief: Chief, orbits: float) -> tuple[float, float]:
        """Independent-variable span for ``orbits`` chief periods from the epoch."""
        if self.independent == "t":
            return 0.0, orbits * chief.period
        f0 = chief.elements.f
        return f0, f0 + 2.0 * np.pi * orbits

    def describe(self) -> str:
        """One line: name, title, the source equations and the assumptions."""
        return f"{self.name}: {self.title} [{self.equations}] -- {self.assumptions}"


def sx_states(names: tuple[str, ...]) -> ca.SX:
    """A CasADi SX symbol vector ``x`` with one entry per state name."""
    return ca.SX.sym("x", len(names))


def make_rhs(name: str, s: ca.SX, x: ca.SX, u: ca.SX, p: ca.SX, dx: ca.SX) -> ca.Function:
    """The model's ``casadi.Function('<name>_rhs', [s, x, u, p], [dx])`` from its SX expressions
    (inputs named s, x, u, p; output dx: dx/ds)."""
    return ca.Function(f"{name}_rhs", [s, x, u, p], [dx], ["s", "x", "u", "p"], ["dx"])
