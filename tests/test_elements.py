import numpy as np
import pytest

from formopt.constants import load_body
from formopt.elements import (Chief, E_from_f, Elements, M_from_f, coe_to_rv, f_from_E, f_from_M, kepler_E,
                              rv_to_coe)


@pytest.mark.parametrize("e", [0.0, 1e-6, 0.1, 0.5, 0.8, 0.95, 0.999])
def test_kepler_solver_residual(e):
    for M in np.linspace(-7.0, 13.0, 401):
        E = kepler_E(M, e)
        assert abs(E - e * np.sin(E) - M) < 1e-13 * max(1.0, abs(M))


def test_kepler_rejects_hyperbolic():
    with pytest.raises(ValueError):
        kepler_E(1.0, 1.0)


@pytest.mark.parametrize("e", [0.0, 0.3, 0.9])
def test_anomaly_round_trips(e):
    for f in np.linspace(-3.0, 9.0, 50):
        assert abs(f_from_M(M_from_f(f, e), e) - f) < 1e-11
    for E in np.linspace(-3.1, 3.1, 30):
        assert abs(E_from_f(f_from_E(E, e), e) - E) < 1e-12


@pytest.mark.parametrize("el", [
    Elements(7078.0, 0.001, np.radians(98.2), 0.3, 1.1, 2.0),
    Elements(40000.0, 0.8, np.radians(28.5), 4.0, 5.5, 0.7),
    Elements(26560.0, 0.7, np.radians(63.4), 1.0, 4.712, 3.0),
])
def test_coe_rv_round_trip(el):
    mu = load_body().mu
    r, v = coe_to_rv(el, mu)
    back = rv_to_coe(r, v, mu)
    for k in ("a", "e", "i", "raan", "argp", "f"):
        assert abs(getattr(back, k) - getattr(el, k)) < 1e-9 * max(1.0, abs(getattr(el, k))), k
    # energy and angular momentum as independent checks
    assert abs(0.5 * v @ v - mu / np.linalg.norm(r) + mu / (2 * el.a)) < 1e-12 * mu / el.a
    assert abs(np.linalg.norm(np.cross(r, v)) - np.sqrt(mu * el.p)) < 1e-9 * np.sqrt(mu * el.p)


def test_circular_equatorial_conventions():
    mu = load_body().mu
    r, v = coe_to_rv(Elements(7000.0, 0.0, 0.0, 0.0, 0.0, 1.0), mu)
    el = rv_to_coe(r, v, mu)
    assert el.e == 0.0 and el.raan == 0.0 and el.argp == 0.0
    assert abs(el.f - 1.0) < 1e-12


def test_chief_period_and_mean_motion():
    body = load_body()
    ch = Chief.from_elements(body, Elements(7078.0, 0.001, 1.7, 0.0, 0.0, 0.0))
    assert abs(ch.period - 2 * np.pi * np.sqrt(7078.0**3 / body.mu)) < 1e-8
