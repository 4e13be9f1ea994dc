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
from formopt.corrections import DERIVED_FOR, apply, predicted_drift_m_per_orbit
from formopt.corrections.hcw import HCWGeometry, hcw_ics
from formopt.corrections.th import th_drift_per_orbit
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
    """hcw2 figures over ORBITS: the predicted dict's rates at t = 0 plus the acceleration's a N / 2 per
    orbit, the same as predicted_drift_m_per_orbit and as vaddi_predicted_drift(..., orbits=ORBITS)."""
    grow = 0.5 * ORBITS * c.predicted["hcw2_drift_acceleration_m_per_orbit2"]
    after = c.predicted["hcw2_drift_after_m_per_orbit"] + grow
    assert predicted_drift_m_per_orbit(c, ORBITS) == pytest.approx(after, rel=1e-12, abs=1e-12)
    p = vaddi_predicted_drift(x, ch.n, ch.body.mu, ch.a, orbits=ORBITS)
    assert 1e3 * p["after_km_per_orbit"] == pytest.approx(after, rel=1e-12, abs=1e-12)
    return 1e3 * p["before_km_per_orbit"], 1e3 * p["after_km_per_orbit"]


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


_TH_FAST = {(0.0, 0.0), (0.1, 100.0), (0.4, 200.0), (0.7, 0.0), (0.7, 200.0)}
TH_CASES = [(e, f) if (e, f) in _TH_FAST else pytest.param(e, f, marks=pytest.mark.slow)
            for e in (0.0, 0.1, 0.4, 0.7) for f in (0.0, 100.0, 200.0)]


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
        if method == "th":
            # closed-form linear-TH drift (th_drift_per_orbit), for the th_drift_* keys `_th` should set
            # (read from the dict once it does). Tolerance: the CLI estimator integrates y in time by the
            # trapezoid rule on the f-uniform TH grid: relative error 6.3e-4 at e = 0.7 with 100 samples
            # per orbit (4e-5 with 400: O(samples^-2), measured), so 1.5e-3 relative + 1 micron/orbit
            el = ch.elements
            p0, p1 = c.predicted["th_drift_before_m_per_orbit"], c.predicted["th_drift_after_m_per_orbit"]
            assert p0 == pytest.approx(1e3 * th_drift_per_orbit(x, el.f, e, ch.n), rel=1e-12)
            assert predicted_drift_m_per_orbit(c, ORBITS) == p1
            assert p0 == pytest.approx(d0, rel=1.5e-3, abs=1e-6)
            assert p1 == pytest.approx(d1, abs=1e-5)  # 0 against cvodes round-off (<= 1e-6 m/orbit measured)
        else:
            # energy: matched energy = the chief's period in the nonlinear model, predicted drift 0
            assert predicted_drift_m_per_orbit(c, ORBITS) == 0.0
            assert abs(d1) <= 0.01 * abs(d0) + 0.05


def test_leader_follower_vaddi_equals_energy_root_and_sengupta_e0():
    """Three independent routes give the leader-follower second-order term eps ydot_p0 = -n y_off^2 / a:
    vaddi's averaged formula, the exact energy-matching root for vy (book Eq. 4.37) and Sengupta's
    Delta (Eq. 34) at e -> 0; they agree to O(y_off / a)."""
    ch = chief()
    for y_off in (1.0, 10.0):
        x = state(ch, 0.0, 0.0, 0.0, 0.0, y_off=y_off)
        dv_v = apply("vaddi", ch, x).dv_kms[1]
        assert dv_v == pytest.approx(-ch.n * y_off**2 / ch.a, rel=1e-9)
        dv_e = apply("energy", ch, x, solve_for="vy").after[4] - x[4]
        assert dv_e == pytest.approx(dv_v, rel=3 * y_off / ch.a)
        che = chief(1e-7, 0.0)
        dv_s = apply("sengupta", che, x).after[4] - apply("th", che, x).after[4]
        assert dv_s == pytest.approx(dv_v, rel=3 * y_off / ch.a)


# Sengupta in th2. TH-periodic starting states (th_periodic_state of Eq. 21, params rho1, rho2, rho3,
# alpha, beta), scaled to a maximum |rho| of `size` km over the linear TH orbit.
SG_PARAMS = {"ellipse": (1.0, 0.0, 1.0, 0.4, -0.9), "offset": (0.3, 1.0, 0.2, 1.2, 0.3),
             "leader-follower": (0.0, 1.0, 0.0, 0.0, 0.0), "out-of-plane": (0.5, 0.0, 1.0, 2.6, 1.2)}


def th_state(ch, params, size):
    from formopt.corrections.th import th_periodic_state
    from formopt.frames import th_to_lvlh
    el = ch.elements
    x = th_to_lvlh(th_periodic_state(params, el.f, el.e), el.f, el.e, ch.n, 1.0)
    tr = propagate(get_model("th"), ch, x, 1, SAMPLES)
    return x * size / np.linalg.norm(tr.lvlh[:, :3], axis=1).max()


@pytest.mark.parametrize("e,f", [pytest.param(0.05, 60.0, marks=pytest.mark.slow), (0.3, 0.0),
                                 pytest.param(0.5, 240.0, marks=pytest.mark.slow), (0.7, 180.0)])
def test_sengupta_in_th2_small_formations(e, f):
    """|rho| <= 1 km: the criterion holds in th2 for every geometry, e up to 0.7, any epoch (sweep of
    e x f_i x geometry in notes/corrections_consistency.md; worst 0.0063 m/orbit left at 1 km)."""
    ch = chief(e, f)
    for params in SG_PARAMS.values():
        for size in (0.1, 1.0):
            x = th_state(ch, params, size)
            c = apply("sengupta", ch, x)
            d0, d1 = drift_m("th2", ch, x), drift_m("th2", ch, c.after)
            assert criterion(d0, d1), (params, size, d0, d1)
            # predicted: zero to O(eps); the propagation agrees within the criterion's own slack
            assert abs(predicted_drift_m_per_orbit(c, ORBITS) - d1) <= 0.01 * abs(d0) + 0.05


def test_sengupta_first_order_exact_at_any_epoch():
    """Delta (Eq. 34, corrected b3 term) is the exact O(eps) drift-free y' even at f_i = 200 deg,
    e = 0.7, where the th2 residual is largest relative to the O(eps) drift (the TH-corrected state
    of a HCW projected-circular start, 2 km and 0.2 km): the optimal fraction k of the Sengupta
    impulse (drift is linear in it) is 0.45 at 2 km, 0.945 at 0.2 km: 1 - k shrinks like the size."""
    ch = chief(0.7, 200.0)
    ks = []
    for scale in (0.1, 0.01):
        x = state(ch, 5.0 * scale, 0.0, 10.0 * scale, 0.0)
        s_th, s_sg = apply("th", ch, x).after, apply("sengupta", ch, x).after
        d_th, d_sg = drift_m("th2", ch, s_th), drift_m("th2", ch, s_sg)
        ks.append(d_th / (d_th - d_sg))
    assert 0.3 < ks[0] < 0.6
    assert abs(1 - ks[1]) < 0.15 * abs(1 - ks[0])


@pytest.mark.parametrize("e,f,name", [(0.05, 0.0, "leader-follower"), (0.7, 180.0, "offset"), (0.5, 300.0, "out-of-plane")])
def test_sengupta_10km_th2_acceleration_but_nonlinear_ok(e, f, name):
    """10 km: th2 (Eq. 12 truncated after O(eps)) leaves an O(eps^2) along-track *acceleration* (the
    residual drift grows with the horizon, as hcw2's for leader-follower states), up to ~30 % of the
    O(eps) drift at 5 orbits; in the full two-body model ("nonlinear") the same corrected state meets
    the criterion. So the residual is the truncated model's, not the correction's."""
    ch = chief(e, f)
    x = th_state(ch, SG_PARAMS[name], 10.0)
    c = apply("sengupta", ch, x)
    r2, r5 = drift_m("th2", ch, c.after, 2), drift_m("th2", ch, c.after, 5)
    assert abs(r5) > 1.5 * abs(r2) > 0.2  # grows with the horizon: acceleration, m/orbit
    n0, n1 = drift_m("nonlinear", ch, x), drift_m("nonlinear", ch, c.after)
    assert criterion(n0, n1), (n0, n1)


def test_th2_blows_up_for_unbounded_states_physically():
    """Reviewer's crash (sengupta --verify-orbits 10, e = 0.45, f = 200 deg): it is the *uncorrected*
    state in th2. Its HCW start drifts hundreds of km per orbit; once |rho| reaches the chief's p the
    quadratic truncation (x'' ~ -3 eps x^2 / (1 + e cos f)) escapes to infinity in finite time
    (|rho| 3.9e3 km at 5 orbits, 5.9e4 km at 5.25, integrator fails before 5.5), while the two-body
    ("nonlinear") motion of the same state stays below 700 km for 10 orbits and the corrected state is
    bounded in th2. A property of the model, not an integration bug."""
    ch = chief(0.45, 200.0)
    x = state(ch, 5.0, 0.0, 10.0, 0.0)
    c = apply("sengupta", ch, x)
    tr = propagate(get_model("th2"), ch, x, 5.0, SAMPLES)
    assert np.linalg.norm(tr.lvlh[-1, :3]) > 0.5 * ch.a * (1 - ch.e**2)
    with pytest.raises(Exception):
        propagate(get_model("th2"), ch, x, 10.0, SAMPLES)
    nl = propagate(get_model("nonlinear"), ch, x, 10.0, SAMPLES)
    assert np.linalg.norm(nl.lvlh[:, :3], axis=1).max() < 1000.0
    ok = propagate(get_model("th2"), ch, c.after, 10.0, SAMPLES)
    assert np.linalg.norm(ok.lvlh[:, :3], axis=1).max() < 20.0


@pytest.mark.parametrize("g", VADDI_BOUNDED)
def test_vaddi_general_formula_equals_sengupta_at_e0(g):
    """Independent derivation: Sengupta's Delta (TH, Eq. 34 with the rho2 along-track offset terms) at
    e = 0 is the same along-track impulse as the generalised vaddi ydot_p0 for every bounded HCW state,
    centred or offset (the ERRATA centred-only formula is not, for y_off != 0)."""
    ch = chief(0.0, 17.0)
    x = state(ch, *g)
    dv_v = apply("vaddi", ch, x).dv_kms
    dv_s = apply("sengupta", ch, x).dv_kms
    assert np.allclose(dv_s, dv_v, rtol=1e-9, atol=1e-12 * np.abs(dv_v).max())
