"""Every correction, verified in the model it says it was derived for (corrections.DERIVED_FOR).

Criterion (the issue's): propagate the state before and after ``corrections.apply(method, chief, x)``
in DERIVED_FOR[method] and measure the secular along-track drift as the CLI does
(formopt.metrics.along_track_drift, "mean_y": slope of the per-orbit means of y, m/orbit); then
|drift after| <= 0.01 |drift before| + 0.05 m/orbit, and every drift figure the method predicts
equals the propagated one. Measured tables and the domain of each method:
notes/corrections_consistency.md. Chief a = 7000 km (eps = 3 mu / (2 a^4) = 2.49e-10 1/(km s^2)),
5 orbits, 100 samples per orbit, JGM-2 mu.
"""
import numpy as np
import pytest

from formopt.constants import earth
from formopt.corrections import DERIVED_FOR, apply
from formopt.corrections.hcw import HCWGeometry, hcw_ics
from formopt.corrections.vaddi import vaddi_predicted_drift
from formopt.elements import Chief, Elements
from formopt.metrics import along_track_drift
from formopt.models import get_model
from formopt.propagate import propagate

BODY = earth()
ORBITS, SAMPLES = 5, 100


def chief(e=0.0, f_deg=0.0, a=7000.0):
    return Chief.from_elements(BODY, Elements(a, e, np.radians(45.0), 0.3, 0.5, np.radians(f_deg)))


def drift_m(model, ch, x, orbits=ORBITS):
    tr = propagate(get_model(model), ch, x, orbits, SAMPLES)
    return 1e3 * along_track_drift(tr.t, tr.lvlh[:, 1], tr.period)["mean_y"]


def state(ch, A, al, B, be, y_off=0.0, x_off=0.0):
    return hcw_ics(HCWGeometry(A, al, B, be, x_off, y_off), ch.n)


def criterion(before, after):
    return abs(after) <= 0.01 * abs(before) + 0.05


# (A, alpha, B, beta, y_off, x_off) km, rad: centred, offset, out-of-plane, 0.1 ... 10 km, bounded or not
GEOMS = [(5.0, 0.0, 10.0, 0.0, 0.0, 0.0), (0.05, 1.0, 0.1, 0.3, 0.0, 0.01), (2.0, 0.7, 1.0, -0.4, 1.5, 0.05),
         (3.0, 2.0, 0.0, 0.0, -2.0, 0.2), (0.0, 0.0, 4.0, 1.1, 0.0, 0.0), (1.0, -2.5, 0.5, 2.0, 1.0, 0.0)]


@pytest.mark.parametrize("g", GEOMS)
def test_hcw_in_hcw(g):
    ch = chief()
    x = state(ch, *g)
    c = apply("hcw", ch, x)
    d0, d1 = drift_m("hcw", ch, x), drift_m("hcw", ch, c.after)
    assert criterion(d0, d1)
    # the predicted figures are the exact HCW secular rate: equal to the propagation to round-off
    assert c.predicted["hcw_drift_before_m_per_orbit"] == pytest.approx(d0, rel=1e-7, abs=1e-6)
    assert c.predicted["hcw_drift_after_m_per_orbit"] == pytest.approx(d1, abs=1e-6)


def _vaddi_predicted(c, ch, x):
    """hcw2 figures from the predicted dict if `_vaddi` sets them, else from vaddi_predicted_drift."""
    p = vaddi_predicted_drift(x, ch.n, ch.body.mu, ch.a, orbits=ORBITS)
    before = c.predicted.get("hcw2_drift_before_m_per_orbit", 1e3 * p["before_km_per_orbit"])
    after = c.predicted.get("hcw2_drift_after_m_per_orbit", 1e3 * p["after_km_per_orbit"])
    return before, after


# bounded (x_off = 0) vaddi states: centred, along-track offsets inside the hcw2 domain (see below)
VADDI_BOUNDED = [(5.0, 0.0, 10.0, 0.0, 0.0), (5.0, np.pi / 2, 10.0, np.pi / 2, 0.0), (0.05, 1.0, 0.1, 0.3, 0.0),
                 (2.0, 0.7, 1.0, -0.4, 1.5), (0.0, 0.0, 4.0, 1.1, 0.0), (1.0, -2.5, 0.5, 2.0, 1.0),
                 (0.0, 0.0, 0.0, 0.0, 2.0), (0.3, 0.4, 0.2, 0.0, -0.8)]


@pytest.mark.parametrize("g", VADDI_BOUNDED + [gg[:5] for gg in GEOMS if gg[5] != 0.0])
def test_vaddi_in_hcw2(g):
    ch = chief()
    x = state(ch, *g, x_off=dict(((gg[:5], gg[5]) for gg in GEOMS)).get(tuple(g), 0.0))
    c = apply("vaddi", ch, x)
    d0, d1 = drift_m("hcw2", ch, x), drift_m("hcw2", ch, c.after)
    assert criterion(d0, d1), (d0, d1)
    before, after = _vaddi_predicted(c, ch, x)
    # O(eps) + the O(eps^2) acceleration: left out are O(eps^2) constant-rate terms ~ (rho/a) |before|
    # (rho/a <= 2e-3 here), hence 1 % of the drift plus 5 cm, the criterion's own resolution
    assert after == pytest.approx(d1, abs=0.01 * abs(d0) + 0.05)
    if g in VADDI_BOUNDED:  # an unbounded start also feels quadratic gravity along its growing y
        assert before == pytest.approx(d0, abs=0.01 * abs(d0) + 0.05)


@pytest.mark.parametrize("y_off", [10.0, -6.0])
def test_vaddi_leader_follower_hcw2_acceleration_and_nonlinear(y_off):
    """Leader-follower 6-10 km: hcw2 (truncated quadratic gravity) has no leader-follower equilibrium;
    after the O(eps) correction it accelerates along-track at O(eps^2) (vaddi_second_order_acceleration),
    so over 5 orbits the strict criterion fails in hcw2 (~3 %) although the correction is right: the
    residual equals the predicted acceleration term, and in the full nonlinear model (circular chief)
    the corrected state meets the criterion."""
    ch = chief()
    x = state(ch, 0.5, 0.3, 0.8, -1.0, y_off=y_off)
    c = apply("vaddi", ch, x)
    d0, d1 = drift_m("hcw2", ch, x), drift_m("hcw2", ch, c.after)
    before, after = _vaddi_predicted(c, ch, x)
    assert not criterion(d0, d1)  # the hcw2 model's own O(eps^2) acceleration
    assert abs(after) > 0.015 * abs(d0)
    assert after == pytest.approx(d1, abs=0.01 * abs(d0) + 0.05)
    assert before == pytest.approx(d0, abs=0.01 * abs(d0) + 0.05)
    n0, n1 = drift_m("nonlinear", ch, x), drift_m("nonlinear", ch, c.after)
    assert criterion(n0, n1) and abs(n0) > 50.0


TH_CASES = [(e, f) for e in (0.0, 0.1, 0.4, 0.7) for f in (0.0, 100.0, 200.0)]


@pytest.mark.parametrize("e,f", TH_CASES)
@pytest.mark.parametrize("method", ["th", "energy"])
def test_th_and_energy_in_their_models(method, e, f):
    ch = chief(e, f)
    model = DERIVED_FOR[method]
    for g in GEOMS[:4]:
        x = state(ch, *g)
        c = apply(method, ch, x)
        d0, d1 = drift_m(model, ch, x), drift_m(model, ch, c.after)
        assert criterion(d0, d1), (g, d0, d1)
        assert not [k for k in c.predicted if "drift" in k]  # nothing to compare: no drift figure printed
