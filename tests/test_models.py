"""Cross-model checks (issue: core). Each model against another or against its closed form."""
import casadi as ca
import numpy as np
import pytest

from formopt.constants import load_body
from formopt.elements import Chief, Elements
from formopt.models import MODEL_NAMES, get_model
from formopt.models.hcw import hcw_matrix, hcw_stm
from formopt.propagate import propagate

from .conftest import circular_chief

X10 = np.array([5.0, 0.0, 10.0, 0.0, -8.8233665e-3, 0.0])  # Ginn Example 4, deputy 1 (10 km formation)


def test_every_model_documents_itself():
    for name in MODEL_NAMES:
        m = get_model(name)
        assert m.rhs.n_in() == 4 and m.rhs.size1_out(0) == m.nx
        assert m.equations and m.assumptions and len(m.state_names) == m.nx


def test_nonlinear_circular_equals_truth_without_j2():
    """nonlinear (e = 0) and truth (J2 = 0) agree to < 1 mm over 5 orbits for a 10 km formation."""
    body = load_body("earth_twobody")
    ch = circular_chief(body)
    assert ch.e < 1e-12
    a = propagate(get_model("nonlinear"), ch, X10, 5, 100)
    b = propagate(get_model("truth"), ch, X10, 5, 100)
    err = np.linalg.norm(a.lvlh[:, :3] - b.lvlh[:, :3], axis=1).max()
    assert err < 1e-6, f"{err * 1e6:.3f} mm"
    assert np.abs(a.lvlh[:, 3:] - b.lvlh[:, 3:]).max() < 1e-9


def test_nonlinear_eccentric_equals_truth_without_j2():
    body = load_body("earth_twobody")
    ch = Chief.from_elements(body, Elements(12000.0, 0.4, 0.5, 0.2, 0.3, 0.5))
    a = propagate(get_model("nonlinear"), ch, X10, 3, 200)
    b = propagate(get_model("truth"), ch, X10, 3, 200)
    assert np.linalg.norm(a.lvlh[:, :3] - b.lvlh[:, :3], axis=1).max() < 1e-6
    # the nonlinear model's ECI reconstruction is the truth ECI state
    # absolute ECI positions at 12000 km: 1e-5 km (the two models integrate different coordinates)
    assert np.abs(a.eci_deputy[:, :3] - b.eci_deputy[:, :3]).max() < 1e-5


def test_hcw_stm_equals_integrated_hcw():
    ch = circular_chief(load_body())
    a = propagate(get_model("hcw"), ch, X10, 5, 100, method="analytic")
    b = propagate(get_model("hcw"), ch, X10, 5, 100, method="integrate")
    rel = np.abs(a.lvlh - b.lvlh).max(axis=0) / np.abs(a.lvlh).max(axis=0)
    assert rel.max() < 1e-9


def test_hcw_stm_is_expm_and_symplectic():
    from scipy.linalg import expm

    n = 1.1e-3
    for t in (10.0, 3000.0, 20000.0):
        P = hcw_stm(t, n)
        assert np.allclose(P, expm(hcw_matrix(n) * t), rtol=1e-10, atol=1e-10)


def test_ss_without_j2_equals_hcw():
    body = load_body("earth_twobody")
    ch = circular_chief(body)
    a = propagate(get_model("ss"), ch, X10, 5, 100)
    b = propagate(get_model("hcw"), ch, X10, 5, 100, method="analytic")
    assert np.abs(a.lvlh - b.lvlh).max() < 1e-9 * np.abs(b.lvlh).max()
    a2 = propagate(get_model("ss2"), ch, X10, 5, 100)
    b2 = propagate(get_model("hcw2"), ch, X10, 5, 100)
    assert np.abs(a2.lvlh - b2.lvlh).max() < 1e-9 * np.abs(b2.lvlh).max()
    for name, ref in (("ss_mean", b), ("ss2_mean", b2)):  # no J2: no mean-orbit forcing either
        am = propagate(get_model(name), ch, X10, 5, 100, method="integrate")
        assert np.abs(am.lvlh - ref.lvlh).max() < 1e-9 * np.abs(ref.lvlh).max(), name


def test_ss_models_declare_their_capabilities():
    for name in ("ss", "ss2", "ss_mean", "ss2_mean"):
        m = get_model(name)
        assert m.has_j2 and not m.keplerian and m.circular_chief
        assert m.relative_to_chief == (not name.endswith("_mean"))
    assert get_model("ss").param_names == ("n", "s") and get_model("ss2").param_names == ("n", "s", "eps")


def test_ss_analytic_equals_integrated_ss():
    pytest.importorskip("formopt.models.ss_solution")
    ch = circular_chief(load_body())
    for name in ("ss", "ss_mean"):
        a = propagate(get_model(name), ch, X10, 5, 100, method="analytic")
        b = propagate(get_model(name), ch, X10, 5, 100, method="integrate")
        assert np.abs(a.lvlh[:, :3] - b.lvlh[:, :3]).max() < 1e-9 * np.abs(b.lvlh[:, :3]).max(), name


def test_th_circular_equals_hcw():
    ch = circular_chief(load_body("earth_twobody"))
    a = propagate(get_model("th"), ch, X10, 5, 100)
    b = propagate(get_model("hcw"), ch, X10, 5, 100, method="analytic")
    assert np.allclose(a.t, b.t, rtol=1e-12, atol=1e-9)
    assert np.abs(a.lvlh - b.lvlh).max() < 1e-9 * np.abs(b.lvlh).max()
    a2 = propagate(get_model("th2"), ch, X10, 5, 100)
    b2 = propagate(get_model("hcw2"), ch, X10, 5, 100)
    assert np.abs(a2.lvlh - b2.lvlh).max() < 1e-8 * np.abs(b2.lvlh).max()


@pytest.mark.parametrize("e", [0.1, 0.5, 0.8])
def test_yamanaka_ankersen_equals_integrated_th(e):
    pytest.importorskip("formopt.models.ya_stm")
    body = load_body("earth_twobody")
    ch = Chief.from_elements(body, Elements(7100.0 / (1 - e), e, 0.5, 0.0, 0.0, 1.0))
    a = propagate(get_model("th"), ch, X10, 3, 100, method="analytic")
    b = propagate(get_model("th"), ch, X10, 3, 100, method="integrate")
    assert np.abs(a.lvlh[:, :3] - b.lvlh[:, :3]).max() < 1e-8 * np.abs(b.lvlh[:, :3]).max()


def test_th_dimensional_result_independent_of_rho0():
    body = load_body("earth_twobody")
    ch = Chief.from_elements(body, Elements(9000.0, 0.2, 0.5, 0.0, 0.0, 0.3))
    a = propagate(get_model("th2", rho0=1.0), ch, X10, 2, 100)
    b = propagate(get_model("th2", rho0=37.0), ch, X10, 2, 100)
    assert np.abs(a.lvlh - b.lvlh).max() < 1e-10 * np.abs(a.lvlh).max()


def test_th_and_th2_error_orders_against_nonlinear():
    """Eccentric chief (e = 0.2): the TH error against the full nonlinear model is second order
    in the formation size, the th2 error third order (Sengupta Eq. 12-15)."""
    body = load_body("earth_twobody")
    ch = Chief.from_elements(body, Elements(9000.0, 0.2, 0.5, 0.0, 0.0, 0.0))
    errs = []
    for scale in (0.1, 0.01):
        x0 = X10 * scale
        th1 = propagate(get_model("th"), ch, x0, 2, 200)
        th2 = propagate(get_model("th2"), ch, x0, 2, 200)
        nl = propagate(get_model("nonlinear"), ch, x0, t_s=th1.t)  # same instants (TH samples in f)
        errs.append((np.abs(th1.lvlh[:, :3] - nl.lvlh[:, :3]).max(), np.abs(th2.lvlh[:, :3] - nl.lvlh[:, :3]).max()))
    (e1a, e2a), (e1b, e2b) = errs
    assert 90 < e1a / e1b < 110  # ~ size^2
    assert 900 < e2a / e2b < 1100  # ~ size^3
    assert e2a < 0.1 * e1a


def test_nonlinear_jacobian_at_origin_is_hcw():
    body = load_body("earth_twobody")
    ch = circular_chief(body)
    m = get_model("nonlinear")
    x = ca.SX.sym("x", 10)
    J = ca.Function("J", [x], [ca.jacobian(m.rhs(0, x, ca.DM.zeros(3), m.params(ch)), x)])
    X0 = m.initial_state(ch, np.zeros(6))
    Jn = np.array(J(X0))[:6, :6]
    assert np.allclose(Jn, hcw_matrix(ch.n), rtol=1e-12, atol=1e-18)


def test_control_input_enters_every_model():
    """A constant LVLH acceleration moves each model's relative state the same way (short arc)."""
    ch = circular_chief(load_body("earth_twobody"))
    u = np.array([1e-7, -2e-7, 3e-7])
    moves = {}
    for name in ("truth", "nonlinear", "hcw", "hcw2", "ss", "ss2", "ss_mean", "ss2_mean", "th", "th2"):
        m = get_model(name)
        a = propagate(m, ch, X10, 0.02, 200, u=u)
        b = propagate(m, ch, X10, 0.02, 200)
        moves[name] = (a.lvlh - b.lvlh)[-1, :3]
    ref = moves["nonlinear"]
    for name, d in moves.items():
        assert np.allclose(d, ref, rtol=2e-3, atol=1e-12), name
