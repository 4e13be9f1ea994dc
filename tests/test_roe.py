"""D'Amico's quasi-nonsingular ROE (formopt.roe) against the linear near-circular map of
formopt.lowerbound (written independently) and against truth (the mean ROE's da stays put)."""
import numpy as np
import pytest

from formopt import fastprop
from formopt.constants import load_body
from formopt.elements import Chief, Elements
from formopt.lowerbound import lvlh_to_roe
from formopt.roe import ROE_NAMES, pair_elements, roe_dict, roe_from_lvlh, roe_from_nonsingular
from formopt import lowerbound


def _chief(body, a=7000.0, e=0.0, i=50.0, u=30.0):
    return Chief.from_elements(body, Elements(a, e, np.radians(i), 0.4, 0.0, np.radians(u)))


def test_names_match_lowerbound():
    assert ROE_NAMES == lowerbound.ROE_NAMES


@pytest.mark.parametrize("u", [0.0, 30.0, 200.0])
def test_osculating_roe_equal_the_linear_map_for_small_separations(u):
    """Two-body, circular chief: the nonlinear ROE of the osculating elements and the HCW map
    differ by O((rho/a)^2): 100x less for 10x smaller states."""
    body = load_body("earth_twobody")
    ch = _chief(body, u=u)
    units = np.random.default_rng(5).uniform(-1, 1, (6, 6))
    errs = {}
    for rho in (1.0, 0.1):
        worst, size = 0.0, 0.0
        for w in units:  # the same directions at both sizes
            x = np.r_[w[:3] * rho, w[3:] * rho * ch.n]
            exact = roe_from_lvlh(ch, x, mean=False)
            lin = lvlh_to_roe(x, ch.n, ch.a, ch.elements.u)
            worst = max(worst, np.max(np.abs(exact - lin)))
            size = max(size, np.max(np.abs(lin)))
        errs[rho] = (worst, size)
    w1, s1 = errs[1.0]
    w01, s01 = errs[0.1]
    print(f"\n[u={u}] max |ROE - linear|: 1 km {w1:.2e} (ROE ~{s1:.1e}), 0.1 km {w01:.2e} (ROE ~{s01:.1e})")
    assert w01 < 2e-3 * s01            # first order in rho / a
    assert 80 < w1 / w01 < 120         # and the difference is quadratic


def test_hand_example():
    """A pure node offset: dl = draan cos i, diy = draan sin i; a pure a offset: da only."""
    xc = np.array([7000.0, 1.0, 0.9, 1e-3, -2e-3, 0.5])
    xd = xc.copy()
    xd[5] += 1e-4
    r = roe_from_nonsingular(xc, xd)
    assert r == pytest.approx([0, 1e-4 * np.cos(0.9), 0, 0, 0, 1e-4 * np.sin(0.9)], abs=1e-15)
    xd = xc.copy()
    xd[0] += 0.7
    assert roe_from_nonsingular(xc, xd) == pytest.approx([0.1e-3, 0, 0, 0, 0, 0], abs=1e-15)
    d = roe_dict(roe_from_nonsingular(xc, xd), 7000.0)
    assert d["da_km"] == pytest.approx(0.7) and d["da"] == pytest.approx(1e-4)


def test_mean_da_is_constant_in_truth_the_osculating_one_is_not():
    """1 km deputy about the SSO chief, 5 orbits of truth: the osculating da oscillates by
    ~10 m, the mean da by < 1 % of that (O(J2))."""
    body = load_body()
    ch = Chief.from_elements(body, Elements(7078.0, 0.001, np.radians(98.2), 0.0, 0.0, 0.0))
    x = np.array([0.5, 0.0, 1.0, 0.0, -1.0602372302363635e-3, 0.0])
    tr = fastprop.propagate_truth(ch, x, orbits=5, samples=201, engine="chunk")
    osc, mean = [], []
    for k in range(0, 201, 4):
        c = Chief.from_eci(body, tr.eci_chief[k, :3], tr.eci_chief[k, 3:])
        osc.append(roe_from_lvlh(ch if k == 0 else c, tr.lvlh[k], mean=False)[0] * ch.a)
        mean.append(roe_from_lvlh(ch if k == 0 else c, tr.lvlh[k], mean=True)[0] * ch.a)
    osc, mean = np.array(osc) * 1e3, np.array(mean) * 1e3
    print(f"\nda spread over 5 orbits: osculating {np.ptp(osc):.2f} m, mean {np.ptp(mean):.4f} m")
    assert np.ptp(osc) > 2.0
    assert np.ptp(mean) < 1e-2 * np.ptp(osc)


def test_pair_elements_mean_and_osculating_differ_by_short_period_terms():
    body = load_body()
    ch = _chief(body)
    x = np.array([0.3, 0.2, -0.4, 1e-4, -6e-4, 2e-4])
    xc_o, xd_o = pair_elements(ch, x, mean=False)
    xc_m, xd_m = pair_elements(ch, x, mean=True)
    assert abs(xc_o[0] - xc_m[0]) > 1.0                            # km: J2 short-period a term
    assert abs((xd_o[0] - xc_o[0]) - (xd_m[0] - xc_m[0])) < 1e-2   # the differences nearly agree
