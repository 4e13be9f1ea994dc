"""First-order J2 mean <-> osculating map (formopt.meanelements) against the truth model.

The checks use things the map's author did not write: truth propagation (formopt.fastprop, the
compiled two-body + J2 integrator) and the classical closed forms of the short-period terms of
a in Kozai / Brouwer's elements. Measured (30 orbits of truth, 40 samples per orbit):

- mean a from the map minus the time average of the osculating a of truth: SSO -18.0 m,
  i = 45 deg circular -2.0 m, e = 0.1 i = 63 deg -4.1 m, e = 0.5 i = 40 deg +2.3 m, all below
  3 J2^2 a (25 m at 7078 km): the map is first order (O(J2^2) left);
- the oscillation of the mean a is 1.7e-3 ... 2.4e-3 of that of the osculating a (O(J2));
- node rates fitted to the mean node over 30 orbits match the secular formula to 1.6e-5 ...
  1.3e-3 relative (O(J2)); the mean argument-of-latitude rates to 1.3e-10 ... 3.4e-9 rad/s,
  under 3 J2^2 n.
"""
import numpy as np
import pytest

from formopt import fastprop
from formopt.constants import load_body
from formopt.elements import Chief, Elements
from formopt.meanelements import (lambda_from_theta, mean_from_rv, mean_to_osc, nonsingular_from_coe,
                                  nonsingular_from_rv, osc_to_mean, rates_of, rv_from_nonsingular, short_period,
                                  theta_from_lambda)
from formopt.elements import coe_to_rv

BODY = load_body()
J2 = BODY.j2
CHIEFS = {  # (a km, e, i deg, argp deg, f deg)
    "sso": (7078.0, 0.001, 98.2, 0.0, 0.0),
    "i45": (6900.0, 0.0, 45.0, 0.0, 30.0),
    "e01_i63": (7200.0, 0.1, 63.0, 30.0, 10.0),
    "e05_i40": (12000.0, 0.5, 40.0, 60.0, 100.0),
}


def _chief(a, e, i, w, f):
    return Chief.from_elements(BODY, Elements(a, e, np.radians(i), 0.3, np.radians(w), np.radians(f)))


@pytest.fixture(scope="module")
def flights():
    """30 orbits of each chief in truth, 40 samples per orbit: (chief, t, eci states)."""
    out = {}
    for k, el in CHIEFS.items():
        ch = _chief(*el)
        tr = fastprop.propagate_truth(ch, np.zeros(6), orbits=30, samples=30 * 40 + 1, engine="chunk")
        out[k] = (ch, tr.t, tr.eci_chief)
    return out


@pytest.mark.parametrize("case", list(CHIEFS))
def test_mean_a_is_the_orbit_average_of_truth(flights, case):
    ch, t, X = flights[case]
    osc_a = np.array([nonsingular_from_rv(x[:3], x[3:], BODY.mu)[0] for x in X])
    mean0 = mean_from_rv(X[0, :3], X[0, 3:], BODY)
    avg = np.mean(osc_a[:-1])  # uniform samples over 30 whole orbits
    diff_m = (mean0[0] - avg) * 1e3
    print(f"\n[{case}] mean a - <osc a> = {diff_m:+.2f} m (osc a spread {np.ptp(osc_a) * 1e3:.0f} m)")
    assert abs(diff_m) < 3 * J2**2 * ch.a * 1e3           # O(J2^2): 25 m at 7078 km
    assert np.ptp(osc_a) > 9.0                             # km: the short-period term is not small
    # along the flight the mean a stays put to O(J2) of the osculating oscillation
    mean_a = np.array([mean_from_rv(x[:3], x[3:], BODY)[0] for x in X[::10]])
    assert np.ptp(mean_a) < 5e-3 * np.ptp(osc_a)


@pytest.mark.parametrize("case", list(CHIEFS))
def test_secular_rates_match_truth(flights, case):
    ch, t, X = flights[case]
    sel = slice(None, None, 8)
    M = np.array([mean_from_rv(x[:3], x[3:], BODY) for x in X[sel]])
    tt = t[sel]
    lam = np.unwrap([lambda_from_theta(m[1], m[3], m[4]) for m in M])
    node = np.unwrap(M[:, 5])
    r = rates_of(M[0], BODY)
    s_node = np.polyfit(tt, node, 1)[0]
    s_lam = np.polyfit(tt, lam, 1)[0]
    n = np.sqrt(BODY.mu / M[0, 0] ** 3)
    print(f"\n[{case}] node rate fit/theory - 1 = {s_node / r['raan_dot'] - 1:.2e}; "
          f"lambda rate fit - theory = {s_lam - r['lambda_dot']:.2e} rad/s (J2 part {r['lambda_dot'] - n:.2e})")
    assert abs(s_node / r["raan_dot"] - 1) < 3e-3              # O(J2) relative
    assert abs(s_lam - r["lambda_dot"]) < 3 * J2**2 * n        # O(J2^2) absolute
    assert abs(s_lam - n) > 100 * abs(s_lam - r["lambda_dot"])  # the J2 part is really there


@pytest.mark.parametrize("case", list(CHIEFS))
def test_mean_elements_carry_no_short_period_terms(flights, case):
    """Along 30 truth orbits every mean element is smooth (a quadratic in t fits it) to O(J2^2),
    while the osculating ones oscillate at O(J2). Measured max residual / J2^2, mean (osculating):
    SSO lambda 0.97 (830), raan 0.12 (82), i 0.09 (81), q1 1.26 (776), q2 1.22 (1467); e = 0.5:
    lambda 3.4, raan 1.3, i 0.6, q1 12.1 (1107), q2 5.6 (575). Catches a wrong coefficient in any
    periodic term (the rate fits above average periodic errors out)."""
    ch, t, X = flights[case]
    sel = slice(None, None, 3)
    tt = t[sel]
    M = np.array([mean_from_rv(x[:3], x[3:], BODY) for x in X[sel]])
    O = np.array([nonsingular_from_rv(x[:3], x[3:], BODY.mu) for x in X[sel]])

    def resid(y):
        return np.max(np.abs(y - np.polyval(np.polyfit(tt, y, 2), tt))) / J2**2

    lim = 15.0 if ch.e > 0.2 else 2.0
    for k, name in ((1, "lambda"), (5, "raan"), (2, "i"), (3, "q1"), (4, "q2")):
        if k == 1:
            ym = np.unwrap([lambda_from_theta(m[1], m[3], m[4]) for m in M])
            yo = np.unwrap([lambda_from_theta(m[1], m[3], m[4]) for m in O])
        else:
            ym, yo = np.unwrap(M[:, k]), np.unwrap(O[:, k])
        rm, ro = resid(ym), resid(yo)
        assert rm < lim and ro > 50.0, (name, rm, ro)


def test_round_trips():
    for el in CHIEFS.values():
        a, e, i, w, f = el
        x = nonsingular_from_coe(Elements(a, e, np.radians(i), 0.3, np.radians(w), np.radians(f)))
        xm = osc_to_mean(x, BODY)
        assert np.allclose(mean_to_osc(xm, BODY), x, rtol=0, atol=1e-10)   # exact inverse of the map
        assert np.allclose(osc_to_mean(mean_to_osc(x, BODY), BODY), x, rtol=0, atol=1e-10)
        # the map is first order: the explicit first-order inverse x - sp(x) is within O(J2^2)
        explicit = x - short_period(x, BODY)
        scale = np.array([a, 1, 1, 1, 1, 1])
        assert np.max(np.abs(explicit - xm) / scale) < 3 * J2**2
        assert np.max(np.abs(x - xm) / scale) > 1e-4           # while the map itself is O(J2)
        r, v = coe_to_rv(Elements(a, e, np.radians(i), 0.3, np.radians(w), np.radians(f)), BODY.mu)
        r2, v2 = rv_from_nonsingular(nonsingular_from_rv(r, v, BODY.mu), BODY.mu)
        assert np.allclose(r2, r, atol=1e-9) and np.allclose(v2, v, atol=1e-12)
        th = x[1]
        assert theta_from_lambda(lambda_from_theta(th, x[3], x[4]), x[3], x[4]) == pytest.approx(th, abs=1e-12)


@pytest.mark.parametrize("e", [1e-4, 0.05, 0.3, 0.7])
def test_semi_major_axis_term_is_kozai_brouwer(e):
    """a_osc - a_mean = (J2 Re^2 / a) [(3 cos^2 i - 1)/2 ((a/r)^3 - eta^-3) + 3/2 sin^2 i (a/r)^3
    cos 2 theta] (Brouwer 1959; Schaub & Junkins App. F), at the mean elements."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        a, i, w, f = 7000.0 / (1 - e), rng.uniform(0.1, 3.0), rng.uniform(0, 6.28), rng.uniform(0, 6.28)
        x = nonsingular_from_coe(Elements(a, e, i, 0.2, w, f))
        eta = np.sqrt(1 - e * e)
        ar = (1 + e * np.cos(f)) / eta**2
        ref = J2 * BODY.re**2 / a * ((3 * np.cos(i) ** 2 - 1) / 2 * (ar**3 - eta**-3)
                                     + 1.5 * np.sin(i) ** 2 * ar**3 * np.cos(2 * (w + f)))
        assert short_period(x, BODY)[0] == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_circular_closed_forms():
    """e = 0: di = 3/8 J2 (Re/a)^2 sin 2i cos 2u, draan = 3/4 J2 (Re/a)^2 cos i sin 2u (Kozai 1959)."""
    a, i, u = 7000.0, np.radians(51.6), 0.7
    sp = short_period(np.array([a, u, i, 0.0, 0.0, 0.1]), BODY)
    k = J2 * (BODY.re / a) ** 2
    assert sp[2] == pytest.approx(3 / 8 * k * np.sin(2 * i) * np.cos(2 * u), rel=1e-12)
    assert sp[5] == pytest.approx(3 / 4 * k * np.cos(i) * np.sin(2 * u), rel=1e-12)


def test_no_j2_no_correction():
    x = nonsingular_from_coe(Elements(7000.0, 0.01, 1.0, 0.2, 0.3, 0.4))
    assert np.array_equal(osc_to_mean(x, BODY.with_j2(0.0)), x)
