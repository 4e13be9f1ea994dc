"""Truth propagation (the default of ``formopt.propagate.propagate``) against an independent
80-bit reference: heyoka's Taylor integrator in long double (tol 1e-19) on chief + deputy in
ECI under two-body + J2 with the same constants. Asserted: the LVLH relative-position error is
below 1 mm, and the reported ``integration_error_km`` bounds the measured error and is within
an order of magnitude of it (measured ratios 3.7-5.2, notes/propagation_accuracy.md).

The reference's initial state is formed from the same LVLH state with formopt.frames' DCM and
frame rate, the offsets added to the chief in long double (so the float64 rounding of
r_c + rho, ~1e-12 km, is not in the reference). Cases: the thesis (Ginn Example 1, deputy 1,
5 orbits, 1001 samples); equal-semi-major-axis pairs about e = 0.6 and e = 0.7 chiefs with
perigee 7000 km, separation ~1 km, 10 orbits (default run) and 100 orbits (slow); the thesis
LEO pair over 30 days (slow).
"""
import numpy as np
import pytest

from formopt.models import get_model
from formopt.propagate import propagate

hy = pytest.importorskip("heyoka")
from formopt import reference as _ref  # noqa: E402  (after the skip: heyoka is optional)

MM = 1e-6  # km


def reference_lvlh(chief, x0_lvlh, t, rate="exact"):
    return _ref.reference_lvlh(chief, x0_lvlh, t, rate)


def pair(e, rp=7000.0, sep_km=3.0):
    return _ref.equal_a_pair(e, rp, sep_km)


def check(chief, x0, orbits, samples_per_orbit):
    """Default propagate vs the reference: (measured max error, reported estimate), km."""
    tr = propagate(get_model("truth"), chief, x0, orbits, samples_per_orbit)
    assert tr.method.startswith("sc10")
    ref = reference_lvlh(chief, x0, tr.t)
    err = float(np.max(np.linalg.norm(tr.lvlh[:, :3] - ref[:, :3], axis=1)))
    est = tr.integration_error_km
    assert est is not None
    assert err < 1 * MM, f"error {err / MM:.3g} mm"
    assert err <= est <= 10.0 * err, f"estimate {est / MM:.3g} mm vs measured {err / MM:.3g} mm"
    return err, est


def test_thesis_case_five_orbits(ginn):
    err, est = check(ginn.chief, ginn.deputies[0].lvlh, 5, 200)
    assert est < 0.1 * MM  # the default aims the estimate at a tenth of the 1 mm target


@pytest.mark.parametrize("e", [0.6, 0.7])
def test_eccentric_pair_ten_orbits(e):
    ch, x0 = pair(e)
    check(ch, x0, 10, 20)


@pytest.mark.slow
@pytest.mark.parametrize("e", [0.6, 0.7])
def test_eccentric_pair_hundred_orbits(e):
    ch, x0 = pair(e)
    check(ch, x0, 100, 4)


@pytest.mark.slow
def test_leo_pair_thirty_days(ginn):
    orbits = 30 * 86400.0 / ginn.chief.period
    check(ginn.chief, ginn.deputies[0].lvlh, orbits, 4)


def test_cvodes_estimate_bounds_its_error(ginn):
    """method="integrate" (cvodes, tol 1e-13) reports |cvodes - fastprop| + fastprop's estimate:
    by the triangle inequality at least its true error, and close to it (fastprop is ~1e4 times
    more accurate here), so a caller who picks cvodes is told how (in)accurate it is."""
    tr = propagate(get_model("truth"), ginn.chief, ginn.deputies[0].lvlh, 5, 200, method="integrate")
    ref = reference_lvlh(ginn.chief, ginn.deputies[0].lvlh, tr.t)
    err = float(np.max(np.linalg.norm(tr.lvlh[:, :3] - ref[:, :3], axis=1)))
    assert tr.method == "cvodes" and err > 0.05 * MM  # cvodes at 1e-13: ~0.15 mm here
    assert err <= tr.integration_error_km <= 1.1 * err


def test_cvodes_looser_run_estimate_other_models(ginn):
    """Models without a fast propagator: the estimate is the difference from a 10x looser run."""
    tr = propagate(get_model("nonlinear"), ginn.chief, ginn.deputies[0].lvlh, 1, 100)
    assert tr.method == "cvodes" and 0.0 < tr.integration_error_km < 1 * MM
