"""ECI <-> LVLH maps (Ginn Eq. 3.29-3.33; book Eq. 4.96-4.99) and the TH scaling (Sengupta Eq. 10-11, 36)."""
import numpy as np
import pytest

from formopt.constants import load_body
from formopt.elements import Chief, Elements
from formopt.frames import (eci_to_lvlh, eci_to_lvlh_batch, lvlh_rate, lvlh_to_eci, lvlh_to_th, th_nbar,
                            th_to_lvlh)
from formopt.models import get_model
from formopt.propagate import propagate

GINN_CHIEF = ([8000.0, 0.0, 0.0], [0.0, 5.7821430, 4.04870010])
GINN_D1 = ([8005.0, -5.7357644, 8.1915204], [0.0, 5.7785291, 4.046169666])
GINN_D2 = ([8000.0, -8.1915204, -5.7357644], [4.4116832e-3, 5.7872039, 4.0414724])


@pytest.mark.parametrize("rate", ["exact", "ginn"])
def test_round_trip_1e12(rate):
    body = load_body()
    rng = np.random.default_rng(1)
    ch = Chief.from_elements(body, Elements(7500.0, 0.05, 1.0, 0.4, 0.9, 2.2))
    for _ in range(20):
        x = np.concatenate([rng.normal(0, 10, 3), rng.normal(0, 0.01, 3)])
        rd, vd = lvlh_to_eci(ch.r, ch.v, x, body, rate)
        back = eci_to_lvlh(ch.r, ch.v, rd, vd, body, rate)
        assert np.allclose(back, x, rtol=1e-12, atol=1e-12 * np.abs(x).max())
        # and ECI -> LVLH -> ECI on the absolute deputy state
        r2, v2 = lvlh_to_eci(ch.r, ch.v, back, body, rate)
        assert np.linalg.norm(r2 - rd) <= 1e-12 * np.linalg.norm(rd)
        assert np.linalg.norm(v2 - vd) <= 1e-12 * np.linalg.norm(vd)


def test_batch_equals_single():
    body = load_body()
    ch = Chief.from_elements(body, Elements(7500.0, 0.05, 1.0, 0.4, 0.9, 2.2))
    rd, vd = lvlh_to_eci(ch.r, ch.v, [1, 2, 3, 1e-3, 2e-3, -1e-3], body)
    single = eci_to_lvlh(ch.r, ch.v, rd, vd, body)
    batch = eci_to_lvlh_batch(np.concatenate([ch.r, ch.v])[None], np.concatenate([rd, vd])[None], body)[0]
    assert np.allclose(single, batch, rtol=0, atol=1e-14)


def test_ginn_example1_deputies_map_to_example4_ics():
    """Eq. 3.35-3.36 (offsets in km, ERRATA) -> Example 4 LVLH ICs, with the thesis' implied mu.

    The printed ECI velocities carry 7 decimals (1e-7 km/s), so the LVLH velocities can be
    reproduced only to that input precision (|error| <= 5e-8 km/s here); positions to 1e-7 km.
    """
    body = load_body("earth_ginn_thesis")
    ch = Chief.from_eci(body, *GINN_CHIEF)
    x1 = eci_to_lvlh(ch.r, ch.v, *GINN_D1, body)
    x2 = eci_to_lvlh(ch.r, ch.v, *GINN_D2, body)
    ex1 = [5, 0, 10, 0, -8.8233665e-3, 0]
    ex2 = [0, -10, 0, -4.4116833e-3, 0, -8.8233665e-3]
    assert np.allclose(x1[:3], ex1[:3], atol=1e-7) and np.allclose(x2[:3], ex2[:3], atol=1e-7)
    assert np.allclose(x1[3:], ex1[3:], atol=5e-8) and np.allclose(x2[3:], ex2[3:], atol=5e-8)
    # printed digits of the velocities that are not limited by the input rounding
    assert f"{x2[3]:.7e}" == "-4.4116833e-03"
    assert round(x1[4], 7) == round(-8.8233665e-3, 7) and round(x2[5], 7) == round(-8.8233665e-3, 7)


def test_exact_rate_is_the_true_lvlh_derivative():
    """Finite differences of the truth LVLH position match the exact-rate velocity, not Ginn's.

    With J2 the LVLH frame rolls about x at r a_h / h; Ginn Eq. 3.33 drops it, an error of
    up to ~9 mm/s in relative velocity for the thesis' 10 km formation.
    """
    body = load_body()
    ch = Chief.from_eci(body, *GINN_CHIEF)
    x0 = eci_to_lvlh(ch.r, ch.v, *GINN_D1, body)
    tr = propagate(get_model("truth"), ch, x0, 1.0, 4000)
    h = tr.t[1] - tr.t[0]
    fd = (tr.lvlh[2:, :3] - tr.lvlh[:-2, :3]) / (2 * h)  # O(h^2) central differences
    err_exact = np.abs(fd - tr.lvlh[1:-1, 3:]).max()
    ginn = eci_to_lvlh_batch(tr.eci_chief, tr.eci_deputy, body, "ginn")
    err_ginn = np.abs(fd - ginn[1:-1, 3:]).max()
    assert err_exact < 1e-8  # km/s (finite-difference truncation ~1e-9)
    assert 8e-6 < err_ginn < 1e-5  # 8-10 mm/s
    w = lvlh_rate(tr.eci_chief[1000, :3], tr.eci_chief[1000, 3:], body, "exact")
    assert abs(w[0]) > 0 and abs(w[1]) == 0


def test_exact_equals_ginn_without_j2():
    body = load_body("earth_twobody")
    ch = Chief.from_elements(body, Elements(7500.0, 0.1, 1.0, 0.4, 0.9, 2.2))
    rd, vd = lvlh_to_eci(ch.r, ch.v, [1, 2, 3, 1e-3, 2e-3, -1e-3], body)
    assert np.allclose(eci_to_lvlh(ch.r, ch.v, rd, vd, body, "exact"), eci_to_lvlh(ch.r, ch.v, rd, vd, body, "ginn"))


def test_th_scaling_round_trip_and_circular_limit():
    n = 1e-3
    for e, f in [(0.0, 0.3), (0.3, 105 * np.pi / 180), (0.8, 3.0)]:
        x = np.array([1.0, -2.0, 0.5, 1e-3, 2e-3, -5e-4])
        s = lvlh_to_th(x, f, e, n, 10.0)
        assert np.allclose(th_to_lvlh(s, f, e, n, 10.0), x, rtol=1e-14, atol=1e-15)
    # e = 0: rho = varrho / rho0 and rho' = varrho-dot / (rho0 n)
    s = lvlh_to_th([1.0, 2.0, 3.0, 4e-3, 5e-3, 6e-3], 0.7, 0.0, n, 2.0)
    assert np.allclose(s, [0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
    assert th_nbar(n, 0.0) == n
