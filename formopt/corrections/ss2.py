"""Second-order-gravity correction of bounded MHCW (Schweighart-Sedwick) initial conditions.

Ginn (2006) Sec. 5.2, Eq. 5.27-5.38, Example 6, App. D (Eq. D.25), re-derived; see
``shared/ERRATA.md`` and ``notes/ginn_corrections.md``. Frame LVLH/Hill of the mean circular
reference orbit (x radial, y along-track, z orbit normal); km, s, rad. Pure numpy; ``consts`` is
an :class:`formopt.models.ss_solution.SSConstants` (only its attributes n, s, c, k, A_J2, i are
read, so this module does not import it).

Model (Eq. 5.27, theta = theta0 + k t, eps = 3 mu / (2 r_c^4)):

    x'' - 2nc y' - (3 + 5s) n^2 x = (3/4) A_J2 sin^2 i cos 2theta + eps (y^2 + z^2 - 2x^2)
    y'' + 2nc x'                  = (1/2) A_J2 sin^2 i sin 2theta + 2 eps x y
    z'' + (1 + 3s) n^2 z          = 2 eps x z

x = x_h + eps x_p (Eq. 5.28); x_p obeys Eq. 5.32 (MHCW operator, forcing u_h(x_h), no eps on the
right). Derivation of the drift-free ydot_p(0) (exact, by averaging): with g = 2nc,
w = n sqrt(1 - s), h = ydot_p + g x_p, Eq. 5.32 gives h' = u_y and x_p'' + w^2 x_p = g h + u_x.
If x_h is bounded and quasi-periodic, <u_y> = 0 and the long-time means obey
w^2 <x_p> = g <h> + <u_x>, so the secular along-track rate is

    <ydot_p> = <h> - g <x_p> = (5s + 3)/(s - 1) (h(0) + <F>) - g <u_x> / w^2,
    F(t) = int_0^t u_y,  <F> = sum over the sine components b_m sin(W_m t) of u_y of b_m / W_m.

It vanishes for x_p(0) = 0 and

    ydot_p0 = -<F> - 2nc <u_x> / ((3 + 5s) n^2).

<u_x> and <F> are evaluated in closed form from the trigonometric coefficients of x_h (frequencies
w, 2k, n sqrt(1 + 3s)); no small divisor other than 4k^2 - w^2 = 4k^2 - n^2 + n^2 s appears
(as in Ginn's D.25). For J2 = 0 this is the HCW result of :mod:`formopt.corrections.vaddi`.

Reference motion x_h (which starting ICs are assumed):
``x_h0`` must be the bounded MHCW state WITHOUT the mean-orbit J2 term, i.e.
``ss_bounded_ics(x0, consts, theta0)`` (default ``include_j2_term=False``): its homogeneous MHCW
motion is bounded and centred. ERRATA: Example 5's mean-orbit J2 term in ydot makes the deputy
drift ~25.7 km/orbit against a truth model with a real J2 chief, so x_h0 is the useful warm start.
The reference trajectory is x_h(t) = Phi(t) x_h0 + [include_j2_terms] p(t), where p is the
periodic J2 particular solution [alpha_2 cos 2theta, beta_2 sin 2theta, 0, ...] of Eq. 5.21
(alpha_2, beta_2: ERRATA's cos 2kt / sin 2kt amplitudes). With ``include_j2_terms=True`` x_h is a
bounded solution of Eq. 5.21 (mean-orbit frame) that starts at x_h0 + p(0); Ginn's App. D uses
the same motion but parametrises it by its total initial position x_h0 + p(0). With
``include_j2_terms=False`` x_h is the homogeneous MHCW motion (J2 periodic terms dropped from u_h).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..models.ss_solution import ss_stm
from .vaddi import vaddi_eps

__all__ = [
    "ss2_eps",
    "ss2_alpha2_beta2",
    "ss2_reference_terms",
    "ss2_ydot_p0",
    "ss2_drift_rate",
    "SS2Correction",
    "ss2_correction",
    "ss2_ydot_p0_example6",
    "ss2_particular",
    "ss2_perturbation",
    "ss2_solution",
]

_BOUNDED_RTOL = 1e-5


ss2_eps = vaddi_eps  # eps = 3 mu / (2 r_c^4): Ginn Eq. 5.29 is Eq. 4.22


def ss2_alpha2_beta2(consts) -> tuple[float, float]:
    """(alpha_2, beta_2) in km: cos 2theta amplitude of x and sin 2theta amplitude of y of the
    periodic particular solution of Eq. 5.21 (undefined in Ginn App. D; see ERRATA).

    alpha_2 = (Fx - g Fy / (2k)) / (w^2 - 4k^2), beta_2 = -(Fy + 2k g alpha_2) / (4k^2),
    Fx = (3/4) A_J2 sin^2 i, Fy = (1/2) A_J2 sin^2 i, g = 2nc, w = n sqrt(1 - s).
    """
    n, s, k = consts.n, consts.s, consts.k
    g = 2.0 * n * np.sqrt(1.0 + s)
    S = np.sin(consts.i) ** 2
    Fx, Fy = 0.75 * consts.A_J2 * S, 0.5 * consts.A_J2 * S
    om = 2.0 * k
    a2 = (Fx - g * Fy / om) / (n * n * (1.0 - s) - om * om)
    b2 = -(Fy + g * om * a2) / om**2
    return float(a2), float(b2)


class _Trig(NamedTuple):
    """x_h as trigonometric series: per axis a list of (omega, cos coefficient, sin coefficient)."""

    x: list
    y: list
    z: list


def ss2_reference_terms(x_h0, consts, theta0: float = 0.0, include_j2_terms: bool = True,
                        check: bool = True) -> _Trig:
    """Trigonometric coefficients (km) of the reference motion x_h(t) (see module docstring).

    Homogeneous bounded part (w = n sqrt(1 - s), g = 2nc, w_z = n sqrt(1 + 3s)):
    x = x0 cos wt + (xd0/w) sin wt, y = y0 cos wt - (g x0/w) sin wt, z = z0 cos w_z t + (zd0/w_z) sin w_z t;
    J2 part (if include_j2_terms): x += a2 cos 2theta, y += b2 sin 2theta, theta = theta0 + k t.
    Raises ValueError if x_h0 is not a bounded, centred homogeneous MHCW state (relative 1e-5).
    """
    x0 = np.asarray(x_h0, dtype=float)
    n, s, k = consts.n, consts.s, consts.k
    g = 2.0 * n * np.sqrt(1.0 + s)
    w = n * np.sqrt(1.0 - s)
    wz = n * np.sqrt(1.0 + 3.0 * s)
    if check:
        h = x0[4] + g * x0[0]
        y_off = x0[1] - g * x0[3] / w**2
        scale = max(np.linalg.norm(x0[:3]), np.linalg.norm(x0[3:]) / n, 1e-300)
        if abs(h) / n > _BOUNDED_RTOL * scale or abs(y_off) > _BOUNDED_RTOL * scale:
            raise ValueError(
                f"x_h0 is not a bounded centred MHCW state (ydot + 2nc x = {h:.3e} km/s, y_off = {y_off:.3e} km); "
                "use formopt.models.ss_solution.ss_bounded_ics(x0, consts, theta0) (without the mean-orbit J2 term)")
    X = [(w, x0[0], x0[3] / w)]
    Y = [(w, x0[1], -g * x0[0] / w)]
    Z = [(wz, x0[2], x0[5] / wz)]
    if include_j2_terms:
        a2, b2 = ss2_alpha2_beta2(consts)
        om, c2, s2 = 2.0 * k, np.cos(2.0 * theta0), np.sin(2.0 * theta0)
        X.append((om, a2 * c2, -a2 * s2))
        Y.append((om, b2 * s2, b2 * c2))
    return _Trig(X, Y, Z)


def _mean_square(terms) -> float:
    return sum(0.5 * (a * a + b * b) for _, a, b in terms)


def _mean_F(X, Y) -> float:
    """<int_0^t 2 x y> for x = sum a cos + b sin (freq wi), y = sum c cos + d sin (freq wj)."""
    out = 0.0
    for wi, a, b in X:
        for wj, c, d in Y:
            sig, dlt = wi + wj, wi - wj
            out += (a * d + b * c) / sig
            if abs(dlt) > 1e-12 * sig:
                out += (b * c - a * d) / dlt
            elif abs(a * c + b * d) > 1e-12 * (abs(a) + abs(b)) * (abs(c) + abs(d)) + 1e-300:
                raise ValueError("u_y = 2 x_h y_h has a non-zero mean: x_h is not bounded")
    return out


def ss2_ydot_p0(x_h0, consts, theta0: float = 0.0, include_j2_terms: bool = True,
                check: bool = True) -> float:
    """Drift-free ydot_p(0) (per unit eps, km^2 s) of Ginn Eq. 5.32 for the reference x_h.

    ydot_p0 = -<F> - 2nc <u_x> / ((3 + 5s) n^2), x_p0 = 0 (module docstring; Ginn Y_p,t = 0,
    Eq. D.25 and Example 6 corrected). x_h0: bounded MHCW ICs without the mean-orbit J2 term
    (LVLH km, km/s); theta0: chief argument of latitude at t = 0 (rad).
    """
    tr = ss2_reference_terms(x_h0, consts, theta0, include_j2_terms, check)
    ux = _mean_square(tr.y) + _mean_square(tr.z) - 2.0 * _mean_square(tr.x)
    F = _mean_F(tr.x, tr.y)
    g = 2.0 * consts.n * np.sqrt(1.0 + consts.s)
    return float(-F - g * ux / ((3.0 + 5.0 * consts.s) * consts.n**2))


def ss2_drift_rate(x_h0, consts, mu: float, r_c: float, theta0: float = 0.0, ydot_p0: float = 0.0,
                   include_j2_terms: bool = True) -> float:
    """O(eps) along-track secular rate (km/s) of Eq. 5.27 from the reference ICs + eps ydot_p0 e_y.

    = eps (5s + 3)/(s - 1) (ydot_p0 - ss2_ydot_p0(...)); the zeroth-order (MHCW) part is bounded.
    """
    s = consts.s
    star = ss2_ydot_p0(x_h0, consts, theta0, include_j2_terms)
    return float(ss2_eps(mu, r_c) * (5.0 * s + 3.0) / (s - 1.0) * (ydot_p0 - star))


class SS2Correction(NamedTuple):
    """ics: x_h0 + eps [0,0,0,0,ydot_p0,0] (LVLH, km, km/s), the warm start relative to the chief;
    ydot_p0: per unit eps (km^2 s); eps: 3 mu / (2 r_c^4); ics_mean_orbit: the same correction on
    the reference's own initial state x_h0 + p(0) in the mean-orbit frame of Eq. 5.27 (equals
    ``ics`` when include_j2_terms is False)."""

    ics: np.ndarray
    ydot_p0: float
    eps: float
    ics_mean_orbit: np.ndarray


def _j2_periodic0(consts, theta0: float) -> np.ndarray:
    a2, b2 = ss2_alpha2_beta2(consts)
    om, c2, s2 = 2.0 * consts.k, np.cos(2.0 * theta0), np.sin(2.0 * theta0)
    return np.array([a2 * c2, b2 * s2, 0.0, -om * a2 * s2, om * b2 * c2, 0.0])


def ss2_correction(x_h0, consts, theta0: float, mu: float, r_c: float,
                   include_j2_terms: bool = True) -> SS2Correction:
    """Second-order-gravity correction of bounded MHCW ICs (Ginn Sec. 5.2, Example 6, corrected).

    Assumes x_h0 = ``ss_bounded_ics(x0, consts, theta0)`` (bounded MHCW ICs WITHOUT the
    mean-orbit J2 term; LVLH km, km/s), theta0 the chief argument of latitude at t = 0 (rad),
    mu (km^3/s^2) and r_c (km) giving eps = 3 mu / (2 r_c^4). ``include_j2_terms`` keeps the
    alpha_2 / beta_2 J2 periodic terms of the MHCW solution in the forcing u_h (Ginn's choice);
    False drops them (u_h from the homogeneous MHCW motion only). Returns the corrected ICs
    ``ics`` = x_h0 + eps [0,0,0,0,ydot_p0,0] and ``ydot_p0``; for a check in Eq. 5.27 itself
    (mean-orbit frame) start from ``ics_mean_orbit``.
    """
    x0 = np.asarray(x_h0, dtype=float)
    eps = ss2_eps(mu, r_c)
    v = ss2_ydot_p0(x0, consts, theta0, include_j2_terms)
    dx = np.array([0.0, 0.0, 0.0, 0.0, eps * v, 0.0])
    ref0 = x0 + _j2_periodic0(consts, theta0) if include_j2_terms else x0
    return SS2Correction(ics=x0 + dx, ydot_p0=v, eps=eps, ics_mean_orbit=ref0 + dx)


def ss2_ydot_p0_example6(x_h0_total, consts) -> float:
    """Ginn Example 6 / Eq. D.25 closed form (theta0 = 0), with the ERRATA corrections applied.

    Parametrised as in Ginn App. D by the *total* initial position of the bounded Eq. 5.21
    motion: x_h0_total = x_h0 + p(0), i.e. x = x_h0_total[0] (includes alpha_2), y, z, zdot from
    the same state; x_p0 = 0; D = 4k^2 - n^2 + n^2 s, c = sqrt(1 + s):

        ydot_p0 = a2^2 c (12k^2 + 9n^2 + 23n^2 s) / (n (5s+3) D) - c b2^2 / (n (5s+3))
                  - a2 b2 (-12k^2 - n^2 + n^2 s) / (4k D) + c x^2 / (n (5s+3))
                  - a2 c (8k^2 + 10n^2 + 22n^2 s) x / (n (5s+3) D) - 4 b2 k x / D
                  - (11s+5) y^2 / (4nc (5s+3)) - c z^2 / (n (5s+3)) - c zdot^2 / (n^3 (5s+3)(3s+1))

    (printed: 4 a2 b2 for a2 b2, 11 n^2 s for 22 n^2 s, z^2 for zdot^2 in the last term).
    """
    x, y, z, _, _, zd = np.asarray(x_h0_total, dtype=float)
    n, s, k = consts.n, consts.s, consts.k
    c = np.sqrt(1.0 + s)
    a2, b2 = ss2_alpha2_beta2(consts)
    D = 4 * k**2 - n**2 + n**2 * s
    q = n * (5 * s + 3)
    return float(a2**2 * c * (12 * k**2 + 9 * n**2 + 23 * n**2 * s) / (q * D) - c * b2**2 / q
                 - a2 * b2 * (-12 * k**2 - n**2 + n**2 * s) / (4 * k * D) + c * x**2 / q
                 - a2 * c * (8 * k**2 + 10 * n**2 + 22 * n**2 * s) * x / (q * D) - 4 * b2 * k * x / D
                 - (11 * s + 5) * y**2 / (4 * c * q) - c * z**2 / q - c * zd**2 / (n**2 * q * (3 * s + 1)))


# ---- closed-form x_p(t) by harmonic balance (independent of the averaging route above) --------
def _to_exp(terms):
    """a cos wt + b sin wt = C e^{iwt} + conj(C) e^{-iwt}, C = (a - i b)/2."""
    out = []
    for w, a, b in terms:
        if a == 0.0 and b == 0.0:
            continue
        C = 0.5 * (a - 1j * b)
        out += [(w, C), (-w, np.conj(C))]
    return out


def _mul(A, B, scale=1.0):
    return [(wa + wb, scale * ca * cb) for wa, ca in A for wb, cb in B]


def _merge(terms, tol):
    out = []
    for w, C in sorted(terms, key=lambda p: p[0]):
        if out and abs(w - out[-1][0]) <= tol:
            out[-1] = (out[-1][0], out[-1][1] + C)
        else:
            out.append((w, C))
    return out


def _particular_coeffs(x_h0, consts, theta0, include_j2_terms):
    """[(omega, X, Y, Z)] complex amplitudes of a quasi-periodic particular solution of Eq. 5.32."""
    n, s = consts.n, consts.s
    g = 2.0 * n * np.sqrt(1.0 + s)
    a = 3.0 + 5.0 * s
    w2 = n * n * (1.0 - s)
    wz2 = n * n * (1.0 + 3.0 * s)
    tr = ss2_reference_terms(x_h0, consts, theta0, include_j2_terms)
    X, Y, Z = _to_exp(tr.x), _to_exp(tr.y), _to_exp(tr.z)
    tol = 1e-9 * n
    ux = _merge(_mul(Y, Y) + _mul(Z, Z) + _mul(X, X, -2.0), tol)
    uy = _merge(_mul(X, Y, 2.0), tol)
    uz = _merge(_mul(X, Z, 2.0), tol)
    # common frequency clusters; each keeps an exact (unrounded) frequency value
    grid = [f for f, _ in _merge([(f, 0.0) for f, _ in ux + uy + uz], tol)]

    def amp(terms, f0):
        return sum((C for f, C in terms if abs(f - f0) <= tol), 0.0)
    out = []
    for w in grid:
        Ux, Uy, Uz = amp(ux, w), amp(uy, w), amp(uz, w)
        if Ux == 0 and Uy == 0 and Uz == 0:
            continue
        if abs(w) > tol and (abs(abs(w) - np.sqrt(w2)) <= tol or abs(abs(w) - np.sqrt(wz2)) <= tol):
            raise ValueError(f"u_h has a component at a natural frequency ({w:.6e} rad/s): exact resonance")
        if abs(w) <= tol:
            if abs(Uy) > 1e-12 * (abs(Ux) + 1e-300):
                raise ValueError("u_y = 2 x_h y_h has a non-zero mean: x_h is not bounded")
            Xp, Yp = -Ux / (a * n * n), 0.0
        else:
            det = w * w * (w * w - w2)
            # [[-(w^2 + a n^2), -i g w], [i g w, -w^2]] [X, Y] = [Ux, Uy]
            Xp = (-w * w * Ux + 1j * g * w * Uy) / det
            Yp = (-(w * w + a * n * n) * Uy - 1j * g * w * Ux) / det
        Zp = Uz / (wz2 - w * w)
        out.append((w, Xp, Yp, Zp))
    return out


def ss2_particular(t, x_h0, consts, theta0: float = 0.0, include_j2_terms: bool = True) -> np.ndarray:
    """Quasi-periodic particular solution of Eq. 5.32 (per unit eps), LVLH: (N,6) or (6,).

    Harmonic balance on u_h(x_h): u_h is expanded exactly into exponentials at the combination
    frequencies of w, 2k, n sqrt(1 + 3s); each is solved with the MHCW operator (no exact
    resonance occurs for a bounded centred x_h; 2k - w is close to w, giving large but finite
    amplitudes with the divisor k^2 - w^2 of Ginn's App. D). The constant part has x = -<u_x>/((3+5s) n^2).
    """
    coeffs = _particular_coeffs(x_h0, consts, theta0, include_j2_terms)
    t_arr = np.asarray(t, dtype=float)
    tt = np.atleast_1d(t_arr)
    out = np.zeros(tt.shape + (6,))
    for w, Xp, Yp, Zp in coeffs:
        e = np.exp(1j * w * tt)
        for j, C in enumerate((Xp, Yp, Zp)):
            out[:, j] += np.real(C * e)
            out[:, j + 3] += np.real(1j * w * C * e)
    return out[0] if t_arr.ndim == 0 else out


def ss2_perturbation(t, x_h0, consts, theta0: float = 0.0, include_j2_terms: bool = True,
                     x_p0=None) -> np.ndarray:
    """x_p(t) of Eq. 5.32 (per unit eps), LVLH: q(t) + Phi(t) (x_p0 - q(0)), q = ss2_particular.

    x_p0 defaults to the drift-free [0,0,0,0,ydot_p0,0]. Its secular rate is zero for
    ydot_p0 = q_ydot(0) + 2nc q_x(0), which equals :func:`ss2_ydot_p0` (tested).
    Reference x_h as in the module docstring (x_h0 without the mean-orbit J2 term).
    """
    if x_p0 is None:
        x_p0 = np.zeros(6)
        x_p0[4] = ss2_ydot_p0(x_h0, consts, theta0, include_j2_terms)
    x_p0 = np.asarray(x_p0, dtype=float)
    t_arr = np.asarray(t, dtype=float)
    q0 = ss2_particular(0.0, x_h0, consts, theta0, include_j2_terms)
    return ss2_particular(t_arr, x_h0, consts, theta0, include_j2_terms) + \
        ss_stm(t_arr, consts.n, consts.s) @ (x_p0 - q0)


def ss2_solution(t, x_h0, consts, theta0: float, mu: float, r_c: float,
                 include_j2_terms: bool = True, x_p0=None) -> np.ndarray:
    """Second-order predictor x_h(t) + eps x_p(t) of Eq. 5.27 (mean-orbit frame), LVLH km, km/s.

    x_h(t) = Phi(t) x_h0 + [include_j2_terms] p(t) (p: periodic J2 part, see module docstring);
    with include_j2_terms=False it predicts Eq. 5.27 without the J2 forcing terms. Starts at
    SS2Correction.ics_mean_orbit for the default x_p0.
    """
    t_arr = np.asarray(t, dtype=float)
    tt = np.atleast_1d(t_arr)
    x0 = np.asarray(x_h0, dtype=float)
    xh = ss_stm(tt, consts.n, consts.s) @ x0
    if include_j2_terms:
        a2, b2 = ss2_alpha2_beta2(consts)
        om = 2.0 * consts.k
        th2 = 2.0 * (theta0 + consts.k * tt)
        xh[:, 0] += a2 * np.cos(th2)
        xh[:, 1] += b2 * np.sin(th2)
        xh[:, 3] -= om * a2 * np.sin(th2)
        xh[:, 4] += om * b2 * np.cos(th2)
    out = xh + ss2_eps(mu, r_c) * ss2_perturbation(tt, x0, consts, theta0, include_j2_terms, x_p0)
    return out[0] if t_arr.ndim == 0 else out
