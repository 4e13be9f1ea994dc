"""Second-order (quadratic differential gravity) periodicity correction of Sengupta, Sharma, Vadali.

State: formopt's nondimensional Tschauner-Hempel (TH) state s = [x, y, z, x', y', z'] (x radial,
y along-track, z normal; rho = varrho (1 + e cos f) / rho0, ' = d/df), Keplerian chief,
0 <= e < 1, small parameter eps = rho0 / (a (1 - e^2)) (Sengupta Eq. 9). The model is Eq. 12
truncated after O(eps): Eq. 14 (zeroth order) and Eq. 15 (first order, forced by the periodic
zeroth-order solution Eq. 21 with parameters rho1, rho2, rho3, alpha, beta).

Every appendix coefficient used here was re-derived and checked (tests/test_corrections_sengupta.py):
L' of Eq. 28, q1'' = 3 x_p y_p / (1 + e cos f), (p1 - b3 cos f / (1 + e cos f)) solving the
x1 equation, q2' = -2 p1 + 2 b3 cos f / (1 + e cos f), Eq. 43/46 solving Eq. 15. Misprints
(see notes/sengupta_book_corrections.md):
- Eq. 29: the L_c5 term has a plus sign (then Eq. 29 == Eq. 30).
- Eq. 34: the b3 term is e (1 + e cos f_i cos 2 f_i) b3 / (1 + e cos f_i)^3, not
  e b3 / (1 + e cos f_i)^2 (both agree at f_i = 0, pi). The printed form leaves a secular drift
  at other epochs; the corrected one zeroes it (checked against numerically integrated Eq. 15).
- Eq. 46, first line: G3 sin 3f, not G3 cos 3f.
"""
from __future__ import annotations

import numpy as np

from ..frames import lvlh_to_th, th_to_lvlh
from .th import th_correct, th_correct_lvlh, th_parameters, th_periodic_state

__all__ = [
    "L_coefficients",
    "b3",
    "b3_eq29",
    "second_order_coefficients",
    "p1",
    "p1_prime",
    "q1",
    "q1_prime",
    "q2",
    "q2_prime",
    "delta",
    "delta_apsis",
    "sengupta_correct",
    "sengupta_solution",
    "first_order_solution",
    "sengupta_correct_lvlh",
    "th_correct_lvlh",
    "eps_parameter",
]


def _unpack(params):
    r1, r2, r3, al, be = (float(v) for v in params)
    return r1, r2, r3, al, be


def _need_e(e: float, what: str) -> None:
    if not 0.0 < e < 1.0:
        raise ValueError(f"{what}: needs 0 < e < 1 (it has a 1/e term), got e = {e}")


def eps_parameter(rho0: float, a: float, e: float) -> float:
    """Small parameter eps = rho0 / (a (1 - e^2)) of Sengupta Eq. 9 (rho0, a in km)."""
    return rho0 / (a * (1.0 - e**2))


# --------------------------------------------------------------------------- appendix coefficients
def L_coefficients(params, e: float) -> tuple[float, np.ndarray, np.ndarray]:
    """(L0, [Lc1..Lc5], [Ls1..Ls5]) of Sengupta Eq. 28 (appendix), L = L0 + sum Lck cos kf + Lsk sin kf.

    Nondimensional; params = (rho1, rho2, rho3, alpha, beta) of Eq. 21. As printed (their
    f-derivative was checked against the definition of L in Eq. 28).
    """
    r1, r2, r3, al, be = _unpack(params)
    c2a, s2a, ca, sa = np.cos(2 * al), np.sin(2 * al), np.cos(al), np.sin(al)
    c2b, s2b = np.cos(2 * be), np.sin(2 * be)
    sq1, sq2, sq3, p12 = r1**2, r2**2, r3**2, r1 * r2
    L0 = 9 * e / 8 * sq1 * c2a + 3 * p12 * ca
    Lc = np.array(
        [
            -3 / 8 * sq3 * c2b - 3 / 4 * sq3 + 3 / 4 * sq1 * c2a - 3 / 2 * sq1 + 3 * e**2 / 16 * sq1
            + 3 * e / 4 * p12 * ca - 3 / 2 * sq2 + e**2 / 4 * sq1 * c2a,
            e / 4 * sq1 * c2a,
            e / 4 * p12 * ca + sq3 * c2b / 8 - sq1 * c2a / 4 + e**2 / 32 * sq1 * c2a + e**2 / 16 * sq1,
            -e / 8 * sq1 * c2a,
            -(e**2) / 32 * sq1 * c2a,
        ]
    )
    Ls = np.array(
        [
            -(e**2) / 16 * sq1 * s2a + 3 / 8 * sq3 * s2b - 3 / 4 * sq1 * s2a + 3 * e / 4 * p12 * sa,
            -e / 4 * sq1 * s2a,
            -(e**2) / 32 * sq1 * s2a + sq1 * s2a / 4 - e / 4 * p12 * sa - sq3 * s2b / 8,
            e / 8 * sq1 * s2a,
            e**2 / 32 * sq1 * s2a,
        ]
    )
    return L0, Lc, Ls


def b3_eq29(params, e: float) -> float:
    """b3 from the secular-term condition Sengupta Eq. 29, with the L_c5 term's sign corrected to +.

    Nondimensional, 0 < e < 1. With the printed minus sign this differs from Eq. 30; with the
    plus sign it equals Eq. 30 (see :func:`b3`).
    """
    _need_e(e, "b3_eq29")
    L0, Lc, _ = L_coefficients(params, e)
    k = (
        2 * e * L0
        - 2 / 3 * (2 + e**2) * Lc[0]
        + 2 / (3 * e) * (2 + e**2) * Lc[1]
        - 2 * (2 - e**2) * Lc[2]
        - 2 / (3 * e**3) * (8 - 24 * e**2 + 13 * e**4) * Lc[3]
        + 2 / (3 * e**4) * (32 - 80 * e**2 + 50 * e**4 - 5 * e**6) * Lc[4]
    )
    return -k / (2 * e)


def _e_b3(params, e: float) -> float:
    """e * b3 (Sengupta Eq. 30 times e): finite for every 0 <= e < 1."""
    r1, r2, r3, al, be = _unpack(params)
    S = 2 * r1**2 + 2 * r2**2 + r3**2
    return (
        -(e**2) / 4 * (2 * r1**2 * np.cos(2 * al) + r3**2 * np.cos(2 * be))
        - 2 * e * r1 * r2 * np.cos(al)
        - e**2 / 4 * (r1**2 + 2 * r2**2 + r3**2)
        - S / 2
    )


def b3(params, e: float) -> float:
    """Integration constant b3 that removes the second-order secular terms (Sengupta Eq. 30).

    Nondimensional, 0 < e < 1 (b3 has a 1/e term; e b3, which is what Eq. 34 uses, is regular).
    """
    _need_e(e, "b3")
    return _e_b3(params, e) / e


def _scaled_coefficients(params, e: float) -> dict[str, np.ndarray]:
    """e C_k, e D_k (k = 1..3), E_k, F_k, e G_k, H_k of the Sengupta appendix: regular at e = 0."""
    r1, r2, r3, al, be = _unpack(params)
    c2a, s2a, ca, sa = np.cos(2 * al), np.sin(2 * al), np.cos(al), np.sin(al)
    c2b, s2b = np.cos(2 * be), np.sin(2 * be)
    sq1, sq2, sq3, p12 = r1**2, r2**2, r3**2, r1 * r2
    S = 2 * sq1 + 2 * sq2 + sq3
    eC = np.array(
        [
            e**2 / 4 * sq1 * c2a + 2 * e * p12 * ca + e**2 / 2 * sq1 - S,
            e * (sq1 * c2a / 2 - sq3 * c2b / 4 - S / 4),
            e**2 / 12 * sq1 * c2a,
        ]
    )
    eD = np.array([sq1 * (e**2 / 4 - 1) * s2a + sq3 * s2b + 2 * e * p12 * sa, e * sq1 * s2a / 4, e**2 / 12 * sq1 * s2a])
    E = np.array([-3 * e / 4 * sq1 * c2a - 3 * p12 * ca, -3 / 4 * sq1 * c2a, -e / 12 * sq1 * c2a])
    F = np.array([-3 * e / 4 * sq1 * s2a - 3 * p12 * sa, -3 / 4 * sq1 * s2a, -e / 12 * sq1 * s2a])
    eG = np.array([eD[0] / 2, eD[1], 1.5 * eD[2]])
    H = np.array(
        [
            -(e**2) / 16 * sq1 * c2a - e / 2 * p12 * ca + (0.5 - e**2 / 8) * sq1 + sq2 / 2 + sq3 / 4,
            -7 * e / 8 * sq1 * c2a - 3 * p12 * ca - e / 8 * sq3 * c2b - e / 8 * S,
            -(4 + e**2) / 8 * sq1 * c2a - e / 2 * p12 * ca + sq3 * c2b / 4 + (1 - e**2 / 8) * sq1 + sq2 + sq3 / 2,
            -3 * e / 8 * sq1 * c2a + e / 8 * sq3 * c2b + e / 8 * S,
            -(e**2) / 16 * sq1 * c2a,
        ]
    )
    return {"eC": eC, "eD": eD, "E": E, "F": F, "eG": eG, "H": H}


def second_order_coefficients(params, e: float) -> dict[str, np.ndarray]:
    """Appendix coefficients C_k (k=1..3), D_k (k=0..3), E_k, F_k, G_k (k=1..3), H_k (k=0..4).

    Sengupta Eq. 31 and appendix, as printed (all checked, see module docstring); arrays are
    indexed from their first k (C[0] = C1, D[0] = D0, H[0] = H0). Nondimensional, 0 < e < 1.
    """
    _need_e(e, "second_order_coefficients")
    r1, r2, r3, al, be = _unpack(params)
    k = _scaled_coefficients(params, e)
    D0 = r1**2 * (0.25 - 0.5 / e**2) * np.sin(2 * al) + r3**2 * np.sin(2 * be) / (2 * e**2) + r1 * r2 * np.sin(al) / e
    D = np.concatenate([[D0], k["eD"] / e])
    return {"C": k["eC"] / e, "D": D, "E": k["E"], "F": k["F"], "G": k["eG"] / e, "H": k["H"]}


# --------------------------------------------------------------------------- p1, q1, q2 (Eq. 31)
def _p1_parts(params, f: float, e: float) -> tuple[float, float, float, float]:
    """(g, g', h, h') with e p1 = g + e h: g = sum e G_k sin kf, h = sum H_k cos kf / (1 + e cos f)."""
    k = _scaled_coefficients(params, e)
    eG, H = k["eG"], k["H"]
    k3, k5 = np.arange(1, 4), np.arange(5)
    rho = 1.0 + e * np.cos(f)
    hc = np.sum(H * np.cos(k5 * f))
    hs = -np.sum(k5 * H * np.sin(k5 * f))
    g = np.sum(eG * np.sin(k3 * f))
    gp = np.sum(k3 * eG * np.cos(k3 * f))
    return float(g), float(gp), float(hc / rho), float(hs / rho + hc * e * np.sin(f) / rho**2)


def p1(params, f: float, e: float) -> float:
    """p1(f) of Sengupta Eq. 31a: sum G_k sin kf + (1 + e cos f)^-1 sum H_k cos kf.

    The H(f)-free part of phi int L/phi^2 df (phi = sin f (1 + e cos f)); nondimensional,
    0 < e < 1 (G1 has a 1/e term).
    """
    _need_e(e, "p1")
    g, _, h, _ = _p1_parts(params, f, e)
    return g / e + h


def p1_prime(params, f: float, e: float) -> float:
    """d p1 / df of Sengupta Eq. 31a (analytic), 0 < e < 1."""
    _need_e(e, "p1_prime")
    _, gp, _, hp = _p1_parts(params, f, e)
    return gp / e + hp


def q1(params, f: float, e: float) -> float:
    """q1(f) = 3 int int x_p y_p / (1 + e cos f) df df = sum E_k sin kf + F_k cos kf (Eq. 31b)."""
    k = _scaled_coefficients(params, e)
    kk = np.arange(1, 4)
    return float(np.sum(k["E"] * np.sin(kk * f) + k["F"] * np.cos(kk * f)))


def q1_prime(params, f: float, e: float) -> float:
    """d q1 / df = sum k (E_k cos kf - F_k sin kf) (Sengupta Eq. 31b)."""
    k = _scaled_coefficients(params, e)
    kk = np.arange(1, 4)
    return float(np.sum(kk * (k["E"] * np.cos(kk * f) - k["F"] * np.sin(kk * f))))


def q2(params, f: float, e: float) -> float:
    """q2(f) = D0 + sum C_k sin kf + D_k cos kf (Sengupta Eq. 31c), 0 < e < 1."""
    c = second_order_coefficients(params, e)
    kk = np.arange(1, 4)
    return float(c["D"][0] + np.sum(c["C"] * np.sin(kk * f) + c["D"][1:] * np.cos(kk * f)))


def q2_prime(params, f: float, e: float) -> float:
    """d q2 / df = sum k (C_k cos kf - D_k sin kf); equals -2 p1 + 2 b3 cos f / (1 + e cos f)."""
    c = second_order_coefficients(params, e)
    kk = np.arange(1, 4)
    return float(np.sum(kk * (c["C"] * np.cos(kk * f) - c["D"][1:] * np.sin(kk * f))))


# --------------------------------------------------------------------------- Delta (Eq. 34, 40)
def delta(params, f_i: float, e: float, form: str = "corrected") -> float:
    """Second-order along-track velocity correction Delta = y1'(f_i) of Sengupta Eq. 34.

    With x1 = y1 = x1' = 0 at f_i, this y1' makes the first-order solution of Eq. 15 free of
    secular growth. ``form="corrected"`` (default) uses the b3 term
    e (1 + e cos f_i cos 2 f_i) b3 / (1 + e cos f_i)^3 (the secular-free columns of L-tilde,
    consistent with the H(f)-free p1, p1'); ``form="printed"`` uses Eq. 34 as printed,
    e b3 / (1 + e cos f_i)^2, which is wrong except at f_i = 0, pi. Nondimensional (TH y'),
    regular at e = 0 (there Delta = q1'(f_i) - (2 rho1^2 + 2 rho2^2 + rho3^2) / 2, the HCW value).
    """
    if form not in ("corrected", "printed"):
        raise ValueError(f"delta: form must be 'corrected' or 'printed', got {form!r}")
    c, s = np.cos(f_i), np.sin(f_i)
    rho = 1.0 + e * c
    g, gp, h, hp = _p1_parts(params, f_i, e)
    ep1, ep1p = g + e * h, gp + e * hp  # e p1, e p1' (regular at e = 0)
    eb3 = _e_b3(params, e)
    b3_term = eb3 * (1.0 + e * c * np.cos(2 * f_i)) / rho**3 if form == "corrected" else eb3 / rho**2
    return float(-(c + e * np.cos(2 * f_i)) / rho**2 * ep1 + s / rho * ep1p + q1_prime(params, f_i, e) + b3_term)


def delta_apsis(params, e: float, apoapsis: bool = False) -> float:
    """Closed-form Delta at periapsis (f_i = 0) or apoapsis (f_i = pi), Sengupta Eq. 40.

    Upper signs for periapsis, lower for apoapsis; nondimensional TH y'. Equal to
    :func:`delta` at f_i = 0 and pi (both forms of Eq. 34 agree there).
    """
    r1, r2, r3, al, be = _unpack(params)
    sg = -1.0 if apoapsis else 1.0
    d = 1.0 + sg * e
    return float(
        0.25 * (e**2 - sg * 2 * e - 4) * r1**2 / d
        - 0.25 * (2 + sg * e) / d * (2 * r2**2 + r3**2)
        - sg * 0.25 * e * r3**2 * np.cos(2 * be) / d
        - 0.25 * r1**2 * (3 * e**2 + sg * 8 * e + 6) * np.cos(2 * al) / d
        - r1 * r2 * (2 * e + sg * 3) * np.cos(al) / d
    )


# --------------------------------------------------------------------------- corrections
def sengupta_correct(s, f_i: float, e: float, eps: float, form: str = "corrected") -> np.ndarray:
    """Full initial-condition correction of Sengupta Eq. 35 at epoch f_i.

    TH state s = [x, y, z, x', y', z'] (nondimensional) -> corrected state: Eq. 20 on x', y'
    (linear TH periodicity), then y' += eps * Delta with Delta from Eq. 34 (``form`` as in
    :func:`delta`) evaluated with the Eq. 22 parameters of the linearly corrected state.
    Positions and z' are kept. eps = rho0 / (a (1 - e^2)) (Eq. 9). Two-body, second order in eps.
    """
    s_lin, _ = th_correct(s, f_i, e)
    params = th_parameters(s_lin, f_i, e)
    out = s_lin.copy()
    out[4] += eps * delta(params, f_i, e, form=form)
    return out


def sengupta_correct_lvlh(
    x_lvlh, f_i: float, e: float, a: float, mu: float, rho0: float, form: str = "corrected"
) -> np.ndarray:
    """Dimensional wrapper of :func:`sengupta_correct`.

    x_lvlh: deputy LVLH state [x, y, z, vx, vy, vz] (km, km/s; x radial, y along-track, z normal,
    rotating-frame velocities) at the chief's true anomaly f_i; chief a (km), e, mu (km^3/s^2),
    n = sqrt(mu / a^3). Maps to TH with scale rho0 (Sengupta Eq. 10-11, formopt.frames.lvlh_to_th),
    corrects with eps = rho0 / (a (1 - e^2)), maps back (Eq. 36). The result does not depend on
    rho0: the state scales as 1/rho0, Delta as 1/rho0^2 and eps as rho0.
    """
    n = np.sqrt(mu / a**3)
    s = lvlh_to_th(x_lvlh, f_i, e, n, rho0)
    s_c = sengupta_correct(s, f_i, e, eps_parameter(rho0, a, e), form=form)
    return th_to_lvlh(s_c, f_i, e, n, rho0)


# --------------------------------------------------------------------------- analytical solution
def _cos_series(terms, f: float) -> tuple[float, float]:
    """Value and f-derivative of sum amp * cos(k f + phase) over (amp, k, phase) terms."""
    val = der = 0.0
    for amp, k, ph in terms:
        val += amp * np.cos(k * f + ph)
        der -= amp * k * np.sin(k * f + ph)
    return val, der


def first_order_solution(params, f: float, e: float) -> np.ndarray:
    """Secular-free first-order solution [x1, y1, z1, x1', y1', z1'] of Sengupta Eq. 15.

    x1: Eq. 46 (closed form; its first line has G3 sin 3f, printed G3 cos 3f), y1: Eq. 43,
    z1: Eq. 26 (the choice Eq. 25 of k1, k2). Nondimensional TH units, derivatives w.r.t. f.
    """
    r1, r2, r3, al, be = _unpack(params)
    sq1, sq2, sq3, p12 = r1**2, r2**2, r3**2, r1 * r2
    hp = -0.5 * np.pi  # sin(u) = cos(u - pi/2)
    x_terms = [
        (-((4 - e**2) * sq1 + 4 * sq2 + 2 * sq3) / 8 - e / 4 * p12 * np.cos(al) - e**2 / 8 * sq1 * np.cos(2 * al), 0, 0.0),
        (-1.5 * p12, 1, al),
        (-3 * e / 8 * sq1, 1, 2 * al),
        (-e / 4 * p12, 2, al),
        (e**2 / 8 * sq1, 2, 0.0),
        (-(4 + e**2) / 8 * sq1, 2, 2 * al),
        (sq3 / 4, 2, 2 * be),
        (-e / 8 * sq1, 3, 2 * al),
    ]
    y_terms = [
        (-(e**2) / 8 * sq1, 2, hp),
        (e / 4 * p12, 2, al + hp),
        (-(2 - e**2) / 8 * sq1, 2, 2 * al + hp),
        (-sq3 / 4, 2, 2 * be + hp),
    ]
    z_terms = [(1.5 * r1 * r3 * np.cos(al - be), 0, 0.0), (0.5 * r1 * r3, 2, al + be)]
    (x, xd), (y, yd), (z, zd) = (_cos_series(t, f) for t in (x_terms, y_terms, z_terms))
    return np.array([x, y, z, xd, yd, zd])


def sengupta_solution(params, f: float, e: float, eps: float) -> np.ndarray:
    """Second-order analytical relative motion: Eq. 21 + eps (x1 Eq. 46, y1 Eq. 43, z1 Eq. 26).

    Returns the TH state [x, y, z, x', y', z'] at true anomaly f (nondimensional, ' = d/df);
    accurate to O(eps^2) for the motion started from its own value at any f (Sengupta Eq. 13).
    """
    return th_periodic_state(params, f, e) + eps * first_order_solution(params, f, e)
