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

from formopt.constants import load_body
from formopt.elements import Chief, Elements
from formopt.frames import eci_to_lvlh, eci_to_lvlh_batch, lvlh_dcm, lvlh_rate
from formopt.models import get_model
from formopt.propagate import propagate

hy = pytest.importorskip("heyoka")

MM = 1e-6  # km
LD = np.longdouble
_TA: dict = {}


def heyoka_system(body):
    """Two-body + J2 (Ginn Eq. 3.20 + 3.5) for chief (x0..x5) and deputy (x6..x11), long double."""
    mu, re, j2 = (hy.expression(LD(v)) for v in (body.mu, body.re, body.j2))
    vs = hy.make_vars(*[f"x{i}" for i in range(12)])
    eqs = []
    for b in (0, 6):
        x, y, z, vx, vy, vz = vs[b:b + 6]
        r2 = x * x + y * y + z * z
        r = hy.sqrt(r2)
        z2 = 5.0 * z * z / r2
        k = -1.5 * mu * j2 * re**2 / r**5
        eqs += [(x, vx), (y, vy), (z, vz), (vx, -mu * x / r**3 + k * x * (1.0 - z2)),
                (vy, -mu * y / r**3 + k * y * (1.0 - z2)), (vz, -mu * z / r**3 + k * z * (3.0 - z2))]
    return eqs


def reference_lvlh(chief, x0_lvlh, t, rate="exact"):
    """LVLH relative states at the times t from the long-double Taylor reference."""
    C = lvlh_dcm(chief.r, chief.v)
    w = lvlh_rate(chief.r, chief.v, chief.body, rate)
    rho, drho = np.asarray(x0_lvlh[:3], float), np.asarray(x0_lvlh[3:], float)
    off = np.r_[C.T @ rho, C.T @ (drho + np.cross(w, rho))]
    xc = np.array(np.r_[chief.r, chief.v], dtype=LD)
    X0 = np.concatenate([xc, xc + np.array(off, dtype=LD)])
    key = chief.body
    if key not in _TA:
        _TA[key] = hy.taylor_adaptive(heyoka_system(chief.body), X0, tol=LD(1e-19), fp_type=LD, compact_mode=True)
    ta = _TA[key]
    ta.time = LD(0.0)
    ta.state[:] = X0
    X = ta.propagate_grid(np.array(t, dtype=LD))[5]
    Xc = np.array(X[:, :6], float)
    rel = np.array(X[:, 6:] - X[:, :6], float)
    return eci_to_lvlh_batch(Xc, Xc + rel, chief.body, rate)


def pair(e, rp=7000.0, sep_km=3.0):
    """A chief of perigee radius rp (epoch at perigee) and a deputy of the same a and e with
    small inclination / node / argument / anomaly offsets (no two-body drift)."""
    body = load_body("earth_jgm2")
    a = rp / (1.0 - e)
    ch = Chief.from_elements(body, Elements(a, e, np.radians(50.0), 0.3, 0.7, 0.0))
    d = sep_km / rp
    dep = Chief.from_elements(body, Elements(a, e, np.radians(50.0) + 0.6 * d, 0.3 + 0.3 * d, 0.7 + 0.5 * d, -0.5 * d))
    return ch, np.asarray(eci_to_lvlh(ch.r, ch.v, dep.r, dep.v, body, "exact"), float)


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
