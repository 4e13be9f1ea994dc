"""Tests of formopt.lowerbound: ROE <-> LVLH maps, Keplerian ROE STM, and the closed-form Δv
lower bound (Gaias & D'Amico, JGCD 2015; Chernick & D'Amico, JGCD 2018; any-time-of-flight δλ
terms of /work/shared/LOWERBOUND.md) against a small HCW impulsive optimizer built here.

Frame: chief LVLH (x radial, y along-track, z normal), km, km/s, s. Chief: circular, a = 7000 km,
mu = 398600.4418 km^3/s^2, no J2. The optimizer is independent of the ROE machinery: it uses the
HCW STM directly (Ipopt via CasADi, up to 4 free-time impulses, smooth norms
sqrt(dv.dv + 1e-16 km^2/s^2), several starts); only feasible solutions (final-state residual
< 1e-9 relative) are kept, so every "optimum" here is an achievable HCW Δv, i.e. >= the true one.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from formopt.constants import Body
from formopt.elements import Chief, Elements
from formopt.lowerbound import (
    ROE_NAMES,
    bound_ratio,
    control_matrix,
    keeping_lower_bound,
    lvlh_to_roe,
    lvlh_to_roe_matrix,
    reconfiguration_lower_bound,
    roe_lower_bound,
    roe_stm,
    roe_to_lvlh,
    roe_to_lvlh_matrix,
)
from formopt.models.hcw import hcw_stm

MU = 398600.4418
A = 7000.0
L_REF = 0.1  # km, optimizer length unit (ROE changes of ~100 m)
B = np.vstack([np.zeros((3, 3)), np.eye(3)])


def make_chief(f: float = 0.0, argp: float = 0.0) -> Chief:
    return Chief.from_elements(Body("earth_twobody", MU, 6378.137, 0.0), Elements(A, 0.0, np.radians(51.6), 0.3, argp, f))


@pytest.fixture(scope="module")
def chief() -> Chief:
    return make_chief(f=0.4)


# --------------------------------------------------------------------------- HCW impulsive optimizer
def _ca_stm(t):
    """HCW STM with n = 1 (time in rad of chief motion), CasADi expression (Ginn, after Eq. 4.28)."""
    c, s = ca.cos(t), ca.sin(t)
    return ca.vertcat(
        ca.horzcat(4 - 3 * c, 0, 0, s, 2 * (1 - c), 0),
        ca.horzcat(6 * (s - t), 1, 0, -2 * (1 - c), 4 * s - 3 * t, 0),
        ca.horzcat(0, 0, c, 0, 0, s),
        ca.horzcat(3 * s, 0, 0, c, 2 * s, 0),
        ca.horzcat(-6 * (1 - c), 0, 0, -2 * s, 4 * c - 3, 0),
        ca.horzcat(0, 0, -s, 0, 0, c),
    )


class HCWImpulsive:
    """min sum_k |dv_k| s.t. Phi(T) x0 + sum_k Phi(T - t_k) B dv_k = x_f, t_k in [0, T] free.

    Nondimensional: lengths / L_REF, time * n, velocities / (n L_REF). The smoothing 1e-16 km^2/s^2
    is applied in those units; the returned cost is the exact sum of 2-norms of the feasible solution.
    """

    def __init__(self, n: float, n_imp: int = 4):
        self.n, self.N = n, n_imp
        eps = 1e-16 / (n * L_REF) ** 2
        s = ca.SX.sym("s", n_imp)
        V = ca.SX.sym("v", 3, n_imp)
        p = ca.SX.sym("p", 13)
        x0, xf, T = p[0:6], p[6:12], p[12]
        Bc = ca.vertcat(ca.SX.zeros(3, 3), ca.SX.eye(3))
        g = ca.mtimes(_ca_stm(T), x0) - xf
        J = 0
        for k in range(n_imp):
            g += ca.mtimes(_ca_stm(T * (1 - s[k])), ca.mtimes(Bc, V[:, k]))
            J += ca.sqrt(ca.dot(V[:, k], V[:, k]) + eps)
        opts = {
            "ipopt.print_level": 0,
            "print_time": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": 1e-12,
            "ipopt.max_iter": 500,
            "ipopt.mu_strategy": "adaptive",
        }
        self.solver = ca.nlpsol("hcw_imp", "ipopt", {"x": ca.vertcat(s, ca.vec(V)), "f": J, "g": g, "p": p}, opts)

    def solve(self, x0, xf, tof, n_start=6, seed=0):
        """x0 (epoch), xf (at tof) LVLH (km, km/s) -> (best Δv km/s, times s, dv (N, 3) km/s)."""
        n, N = self.n, self.N
        sc = np.r_[[L_REF] * 3, [n * L_REF] * 3]
        T = n * tof
        p = np.r_[np.asarray(x0) / sc, np.asarray(xf) / sc, T]
        target = p[6:12] - hcw_stm(T, 1.0) @ p[0:6]
        rng = np.random.default_rng(seed)
        lbx = np.r_[np.zeros(N), -np.inf * np.ones(3 * N)]
        ubx = np.r_[np.ones(N), np.inf * np.ones(3 * N)]
        best = (np.inf, None, None)
        for i in range(n_start):
            sk = np.linspace(0.0, 1.0, N) if i == 0 else np.sort(rng.uniform(0.0, 1.0, N))
            Amat = np.hstack([hcw_stm(T * (1 - sk[k]), 1.0) @ B for k in range(N)])
            v0 = np.linalg.lstsq(Amat, target, rcond=None)[0]
            r = self.solver(x0=np.r_[sk, v0], p=p, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
            w = np.asarray(r["x"]).ravel()
            s_opt, V = np.clip(w[:N], 0.0, 1.0), w[N:].reshape(N, 3)
            # polish: with the times fixed, the minimum-norm correction restores exact feasibility
            Amat = np.hstack([hcw_stm(T * (1 - s_opt[k]), 1.0) @ B for k in range(N)])
            v = V.ravel()
            v = v + np.linalg.lstsq(Amat, target - Amat @ v, rcond=None)[0]
            V = v.reshape(N, 3)
            res = Amat @ v - target
            if np.abs(res).max() > 1e-9 * max(1.0, np.abs(target).max()):
                continue
            J = float(np.linalg.norm(V, axis=1).sum())
            if J < best[0]:
                best = (J, s_opt * tof, V * n * L_REF)
        assert np.isfinite(best[0]), "optimizer found no feasible solution"
        return best[0] * n * L_REF, best[1], best[2]


@pytest.fixture(scope="module")
def opt(chief) -> HCWImpulsive:
    return HCWImpulsive(chief.n, 4)


def target_from_delta(chief, x0, delta_tf, tof, u0):
    """Target state at epoch whose freely drifted ROE differ from the deputy's by delta_tf at t_f."""
    n, a = chief.n, chief.a
    r0 = lvlh_to_roe(x0, n, a, u0)
    return roe_to_lvlh(r0 + np.linalg.solve(roe_stm(n, tof), delta_tf), n, a, u0)


# --------------------------------------------------------------------------- ROE maps
def test_roundtrip_and_matrices():
    rng = np.random.default_rng(1)
    n = np.sqrt(MU / A**3)
    for _ in range(50):
        u = rng.uniform(-10, 10)
        x = rng.normal(size=6) * np.r_[[1.0] * 3, [1e-3] * 3]
        r = rng.normal(size=6) * 1e-4
        assert np.allclose(roe_to_lvlh(lvlh_to_roe(x, n, A, u), n, A, u), x, rtol=0, atol=1e-12 * np.abs(x).max())
        assert np.allclose(lvlh_to_roe(roe_to_lvlh(r, n, A, u), n, A, u), r, rtol=0, atol=1e-12 * np.abs(r).max())
        assert np.allclose(lvlh_to_roe_matrix(n, A, u) @ roe_to_lvlh_matrix(n, A, u), np.eye(6), atol=1e-12)
    # batch form
    X = rng.normal(size=(7, 6)) * np.r_[[1.0] * 3, [1e-3] * 3]
    U = rng.uniform(0, 6, 7)
    R = lvlh_to_roe(X, n, A, U)
    assert R.shape == (7, 6)
    assert np.allclose(R[3], lvlh_to_roe(X[3], n, A, U[3]), rtol=1e-14, atol=0)
    assert np.allclose(roe_to_lvlh(R, n, A, U), X, rtol=0, atol=1e-12)


def test_roe_meaning():
    """δa > 0: higher and drifting backwards; δe: radial/along-track 2:1 ellipse; δi: cross-track."""
    n = np.sqrt(MU / A**3)
    x = roe_to_lvlh([1e-5, 0, 0, 0, 0, 0], n, A, 0.0)
    assert np.allclose(x, [A * 1e-5, 0, 0, 0, -1.5 * n * A * 1e-5, 0])  # HCW drift y' = -3/2 n x
    x = roe_to_lvlh([0, 0, 1e-5, 0, 0, 0], n, A, 0.0)
    assert np.allclose(x, [-A * 1e-5, 0, 0, 0, 2 * n * A * 1e-5, 0])
    x = roe_to_lvlh([0, 0, 0, 0, 1e-5, 0], n, A, np.pi / 2)  # δi_x: max z at u = 90 deg
    assert np.allclose(x, [0, 0, A * 1e-5, 0, 0, 0], atol=1e-15)
    assert ROE_NAMES == ("da", "dlambda", "dex", "dey", "dix", "diy")


def test_roe_stm_matches_hcw():
    rng = np.random.default_rng(2)
    n = np.sqrt(MU / A**3)
    for t in (0.0, 100.0, 2900.0, 17000.0, 60000.0):
        for _ in range(5):
            u0 = rng.uniform(0, 2 * np.pi)
            x = rng.normal(size=6) * np.r_[[0.3] * 3, [3e-4] * 3]
            lhs = lvlh_to_roe(hcw_stm(t, n) @ x, n, A, u0 + n * t)
            rhs = roe_stm(n, t) @ lvlh_to_roe(x, n, A, u0)
            assert np.allclose(lhs, rhs, rtol=0, atol=1e-12 * np.abs(rhs).max())
    assert roe_stm(n, np.array([1.0, 2.0])).shape == (2, 6, 6)


def test_control_matrix_matches_hcw():
    """Near-circular GVE + δλ drift equal the HCW effect of an impulse (the bound's basis)."""
    rng = np.random.default_rng(3)
    n = np.sqrt(MU / A**3)
    for _ in range(20):
        u0, T = rng.uniform(0, 2 * np.pi), rng.uniform(100, 20000)
        tk = rng.uniform(0, T)
        G_hcw = lvlh_to_roe_matrix(n, A, u0 + n * T) @ hcw_stm(T - tk, n) @ B
        assert np.allclose(G_hcw, control_matrix(n, A, u0 + n * tk, T - tk), rtol=0, atol=1e-10 / (n * A))


@pytest.mark.parametrize("tof_orbits", [0.1, 0.5, 1.0, 3.0])
def test_each_term_is_a_dual_certificate(tof_orbits):
    """Every term is |λ·Δδα| with max over τ in [0, T], u of ||G(u, τ)^T λ|| <= 1 (per unit n a):
    a strict bound for any number/timing of impulses (weak duality). The published δλ term fails it."""
    n = np.sqrt(MU / A**3)
    T = tof_orbits * 2 * np.pi / n
    nT = n * T
    taus = np.linspace(0.0, T, 1001)
    us = np.linspace(0.0, 2 * np.pi, 37)
    G = np.array([[control_matrix(n, A, u, tau) * n * A for u in us] for tau in taus])  # (τ, u, 6, 3)
    lams = {
        "da": np.r_[0.5, 0, 0, 0, 0, 0],
        "dlambda_1": np.r_[0, 1, 0, 0, 0, 0] / np.sqrt(4 + 9 * nT**2),
        "dlambda_2": np.r_[0.75 * nT, 1, 0, 0, 0, 0] / np.sqrt(4 + 2.25 * nT**2),
        "de": np.r_[0, 0, 0.5, 0, 0, 0],
        "di": np.r_[0, 0, 0, 0, 1.0, 0],
    }
    for name, lam in lams.items():
        gain = np.linalg.norm(np.einsum("tuij,i->tuj", G, lam), axis=-1).max()
        assert gain <= 1 + 1e-12, name
        assert gain >= 1 - 1e-3, name  # and the normalisation is not wasteful
    lam_pub = np.r_[0, 1, 0, 0, 0, 0] / (3 * nT)
    gain = np.linalg.norm(np.einsum("tuij,i->tuj", G, lam_pub), axis=-1).max()
    assert np.isclose(gain, np.sqrt(4 + 9 * nT**2) / (3 * nT), rtol=1e-9)  # > 1: not a certificate


# --------------------------------------------------------------------------- bound vs optimum
def random_cases(chief, count, seed):
    rng = np.random.default_rng(seed)
    n, a = chief.n, chief.a
    u0 = chief.elements.u
    out = []
    for _ in range(count):
        tof = rng.uniform(0.1, 3.0) * chief.period
        x0 = roe_to_lvlh(rng.normal(size=6) * 0.3 / a, n, a, u0)
        d = rng.normal(size=6)
        d *= 0.1 / a / np.linalg.norm(d)  # ~100 m ROE change
        out.append((x0, target_from_delta(chief, x0, d, tof, u0), tof))
    return out


def test_valid_bound_never_above_optimum(chief, opt):
    ratios = []
    for x0, x1, tof in random_cases(chief, 20, seed=11):
        lb = reconfiguration_lower_bound(chief, x0, x1, tof)
        assert lb["variant"] == "valid"
        dv, _, _ = opt.solve(x0, hcw_stm(tof, chief.n) @ x1, tof, n_start=8)
        assert dv >= lb["dv_kms"] * (1 - 1e-6), (tof / chief.period, dv, lb)
        ratios.append(bound_ratio(dv, lb)["ratio"])
    assert 1.0 - 1e-6 <= min(ratios) and max(ratios) < 25


@pytest.mark.parametrize("tof_orbits, excess", [(0.1, 0.458), (0.5, 0.0223), (1.0, 0.0056)])
def test_published_exceeds_optimum_for_short_flights(chief, opt, tof_orbits, excess):
    """A single oblique impulse at t0 with (dv_r, dv_t) ∝ -(2, 3 n T) moves δλ(t_f) by
    sqrt(4 + 9 (nT)^2) |dv| / (n a): optimum = |dv| (reached by the valid bound), but the
    published δλ term claims sqrt(4 + 9 (nT)^2) / (3 nT) times more (46 % at 0.1 orbit)."""
    n = chief.n
    tof = tof_orbits * chief.period
    nT = n * tof
    dv_mag = 5e-5  # km/s
    dv = dv_mag * np.r_[-2.0, -3.0 * nT, 0.0] / np.hypot(2.0, 3.0 * nT)
    x0 = roe_to_lvlh(np.r_[1, -2, 0.5, 1, -1, 0.3] * 0.1 / chief.a, n, chief.a, chief.elements.u)
    x1 = x0 + B @ dv  # target at epoch = the state just after the impulse
    pub = reconfiguration_lower_bound(chief, x0, x1, tof, variant="published")
    val = reconfiguration_lower_bound(chief, x0, x1, tof)
    found, _, _ = opt.solve(x0, hcw_stm(tof, n) @ x1, tof, n_start=4)
    assert found <= dv_mag * (1 + 1e-3)  # the single impulse is feasible (1e-3: norm smoothing)
    assert found >= val["dv_kms"] * (1 - 1e-6)
    assert np.isclose(val["dv_kms"], dv_mag, rtol=1e-9) and val["terms"]["active"] == "dlambda_any_tof_1"
    assert pub["dv_kms"] / found - 1 == pytest.approx(excess, abs=2e-3)
    assert pub["dv_kms"] > found * (1 + 0.5 * excess)


@pytest.mark.parametrize("theta_deg", [0.0, 70.0, 145.0, 250.0])
def test_pure_de_and_di_reached(chief, opt, theta_deg):
    """Pure δe (1.5 orbits: tangential burns at u*, u*+π, u*+2π fit in the window) and pure δi
    (0.5 orbit: one normal burn at u* or u*+π): the optimum equals the bound within 1 %."""
    n, a, u0 = chief.n, chief.a, chief.elements.u
    th = np.radians(theta_deg)
    x0 = roe_to_lvlh(np.r_[0.0, 1.0, 1.0, -0.5, 0.5, 0.8] * 0.2 / a, n, a, u0)
    for delta, tof_orbits in (
        (np.r_[0, 0, np.cos(th), np.sin(th), 0, 0], 1.5),
        (np.r_[0, 0, 0, 0, np.cos(th), np.sin(th)], 0.5),
    ):
        tof = tof_orbits * chief.period
        x1 = target_from_delta(chief, x0, delta * 0.1 / a, tof, u0)
        lb = reconfiguration_lower_bound(chief, x0, x1, tof)
        found, _, _ = opt.solve(x0, hcw_stm(tof, n) @ x1, tof, n_start=6)
        assert lb["dv_kms"] * (1 - 1e-6) <= found <= lb["dv_kms"] * 1.01, (delta, found / lb["dv_kms"])


def test_pure_de_one_orbit_aligned(chief, opt):
    """One orbit suffices for δe when its direction is the chief's phase at epoch (burns at t0,
    t0 + P/2, t0 + P)."""
    n, a, u0 = chief.n, chief.a, chief.elements.u
    tof = chief.period
    x0 = np.zeros(6)
    x1 = target_from_delta(chief, x0, np.r_[0, 0, np.cos(u0), np.sin(u0), 0, 0] * 0.1 / a, tof, u0)
    lb = reconfiguration_lower_bound(chief, x0, x1, tof)
    found, _, _ = opt.solve(x0, hcw_stm(tof, n) @ x1, tof, n_start=6)
    assert lb["dv_kms"] * (1 - 1e-6) <= found <= lb["dv_kms"] * 1.01
    assert np.isclose(lb["dv_kms"], n * a * 0.1 / a / 2, rtol=1e-12)


# --------------------------------------------------------------------------- API behaviour
def test_bound_independent_of_phase_and_published_formula(chief):
    n, a = chief.n, chief.a
    rng = np.random.default_rng(5)
    x0 = rng.normal(size=6) * np.r_[[0.3] * 3, [3e-4] * 3]
    x1 = rng.normal(size=6) * np.r_[[0.3] * 3, [3e-4] * 3]
    tof = 4000.0
    ref = reconfiguration_lower_bound(chief, x0, x1, tof)
    for u in (0.0, 1.0, 4.0):
        assert np.isclose(reconfiguration_lower_bound(chief, x0, x1, tof, u=u)["dv_kms"], ref["dv_kms"], rtol=1e-12)
    # published formula by hand
    d = roe_stm(n, tof) @ (lvlh_to_roe(x1, n, a, 0.0) - lvlh_to_roe(x0, n, a, 0.0))
    inpl = n * a * max(abs(d[0]) / 2, np.hypot(d[2], d[3]) / 2, abs(d[1]) / (3 * n * tof))
    outp = n * a * np.hypot(d[4], d[5])
    pub = reconfiguration_lower_bound(chief, x0, x1, tof, "published")
    assert np.isclose(pub["dv_kms"], np.hypot(inpl, outp), rtol=1e-12)
    assert np.isclose(pub["dv_mps"], 1e3 * pub["dv_kms"])
    assert set(ref["terms"]) >= {"da", "de", "di", "dlambda_published", "dlambda_any_tof_1", "dlambda_any_tof_2", "in_plane", "out_of_plane", "active"}
    assert bound_ratio(2 * ref["dv_kms"], ref)["label"] == "2.000 x LB(valid)"


def test_errors_and_eccentric_warning(chief):
    x = np.zeros(6)
    with pytest.raises(ValueError):
        reconfiguration_lower_bound(chief, x, x, 100.0, variant="nope")
    with pytest.raises(ValueError):
        reconfiguration_lower_bound(chief, x, x, 0.0)
    with pytest.raises(ValueError):
        keeping_lower_bound(chief, x, 100.0, target="bogus")
    with pytest.raises(ValueError):
        keeping_lower_bound(chief, x, 100.0, target={"dq": 0.0})
    ecc = Chief.from_elements(Body("e", MU, 6378.137, 0.0), Elements(A, 0.1, 0.5, 0, 0, 0))
    with pytest.warns(RuntimeWarning, match="eccentricity"):
        reconfiguration_lower_bound(ecc, x, x, 100.0)


def test_keeping_definitions(chief, opt):
    n, a, u0 = chief.n, chief.a, chief.elements.u
    r0 = np.r_[3e-6, 1e-5, -4e-6, 2e-6, 1e-6, -3e-6]
    x0 = roe_to_lvlh(r0, n, a, u0)
    tof = 2.0 * chief.period
    nd = keeping_lower_bound(chief, x0, tof)  # "no_drift"
    assert np.isclose(nd["dv_kms"], n * a * abs(r0[0]) / 2, rtol=1e-12)
    assert nd["terms"]["active"] == "da"
    # a single tangential burn reaches it: the no-drift bound is exact
    x_after = x0 + B @ np.r_[0.0, -n * a * r0[0] / 2, 0.0]
    assert abs(lvlh_to_roe(x_after, n, a, u0)[0]) < 1e-18
    # "hold" = reconfiguration to the epoch's relative orbit with δa removed
    hold = keeping_lower_bound(chief, x0, tof, "hold")
    x_hold = roe_to_lvlh(np.r_[0.0, r0[1:]], n, a, u0)
    rec = reconfiguration_lower_bound(chief, x0, x_hold, tof)
    assert np.isclose(hold["dv_kms"], rec["dv_kms"], rtol=1e-12)
    assert np.allclose(hold["terms"]["delta_roe"], [-r0[0], 1.5 * n * tof * r0[0], 0, 0, 0, 0], atol=1e-20)
    found, _, _ = opt.solve(x0, hcw_stm(tof, n) @ x_hold, tof, n_start=4)
    assert found >= hold["dv_kms"] * (1 - 1e-6)
    # dict / array targets, free components, dead band, user-supplied free drift
    d1 = keeping_lower_bound(chief, x0, tof, {"da": 0.0})
    d2 = keeping_lower_bound(chief, x0, tof, [0.0] + [np.nan] * 5)
    assert np.isclose(d1["dv_kms"], nd["dv_kms"]) and np.isclose(d2["dv_kms"], nd["dv_kms"])
    assert keeping_lower_bound(chief, x0, tof, tol={"da": 2 * abs(r0[0])})["dv_kms"] == 0.0
    half = keeping_lower_bound(chief, x0, tof, tol={"da": abs(r0[0]) / 2})
    assert np.isclose(half["dv_kms"], nd["dv_kms"] / 2)
    ext = keeping_lower_bound(chief, x0, tof, "hold", x_free_tf_lvlh=hcw_stm(tof, n) @ x0)
    assert np.isclose(ext["dv_kms"], hold["dv_kms"], rtol=1e-9)
    de_only = keeping_lower_bound(chief, x0, tof, {"dex": 0.0, "dey": 0.0})
    assert np.isclose(de_only["dv_kms"], n * a * np.hypot(r0[2], r0[3]) / 2, rtol=1e-12)


def test_roe_lower_bound_direct():
    n = np.sqrt(MU / A**3)
    T = 0.1 * 2 * np.pi / n
    d = np.r_[0, 1e-5, 0, 0, 0, 0]
    v = roe_lower_bound(d, n, A, T)
    p = roe_lower_bound(d, n, A, T, "published")
    # with Δδa = 0 the second any-time-of-flight term is the larger one
    assert np.isclose(v["terms"]["dlambda_any_tof_1"], n * A * 1e-5 / np.sqrt(4 + 9 * (n * T) ** 2))
    assert np.isclose(v["dv_kms"], n * A * 1e-5 / np.sqrt(4 + 2.25 * (n * T) ** 2))
    assert v["terms"]["active"] == "dlambda_any_tof_2"
    assert np.isclose(p["dv_kms"], n * A * 1e-5 / (3 * n * T))
    assert roe_lower_bound(np.zeros(6), n, A, T)["terms"]["active"] == "none"


# --------------------------------------------------------------------------- heavy sweep
@pytest.mark.slow
def test_sweep_by_case_type(chief, opt):
    """Case types x time of flight, 3 random cases each, 10 starts: the valid bound is below every
    optimum found; prints the ratio table recorded in notes/lowerbound.md."""
    rng = np.random.default_rng(7)
    n, a, u0 = chief.n, chief.a, chief.elements.u

    def unit(k):
        e = np.zeros(6)
        e[k] = rng.choice([-1.0, 1.0])
        return e

    def ang(i):
        th = rng.uniform(0, 2 * np.pi)
        e = np.zeros(6)
        e[i], e[i + 1] = np.cos(th), np.sin(th)
        return e

    def mixed(k):
        v = np.r_[rng.normal(size=k), np.zeros(6 - k)]
        return v / np.linalg.norm(v)

    kinds = {"da": lambda: unit(0), "dlambda": lambda: unit(1), "de": lambda: ang(2), "di": lambda: ang(4),
             "inplane": lambda: mixed(4), "mixed": lambda: mixed(6)}
    for kind, make in kinds.items():
        for tof_orbits in (0.1, 0.25, 0.5, 1.0, 2.0, 3.0):
            tof = tof_orbits * chief.period
            rv, rp = [], []
            for _ in range(3):
                x0 = roe_to_lvlh(rng.normal(size=6) * 0.3 / a, n, a, u0)
                x1 = target_from_delta(chief, x0, make() * 0.1 / a, tof, u0)
                lbv = reconfiguration_lower_bound(chief, x0, x1, tof)
                lbp = reconfiguration_lower_bound(chief, x0, x1, tof, "published")
                found, _, _ = opt.solve(x0, hcw_stm(tof, n) @ x1, tof, n_start=10, seed=len(rv))
                assert found >= lbv["dv_kms"] * (1 - 1e-6)
                rv.append(found / lbv["dv_kms"])
                rp.append(found / lbp["dv_kms"])
            print(f"{kind:8s} {tof_orbits:4.2f} orbits: opt/valid {min(rv):.3f}-{max(rv):.3f}  opt/published {min(rp):.3f}-{max(rp):.3f}")
