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

Along-track offsets (general bounded state): a bounded homogeneous MHCW state (ydot0 = -2nc x0)
may carry an along-track offset y_off = y0 - 2nc xdot0 / w^2; it enters y_h as a zero-frequency
term, so <u_x> gains y_off^2 and <F> gains 2 y_off xdot0 / w^2, while the resonant parts it creates
at w (u_y = 2 y_off x_h, u_x = 2 y_off y_h) cancel in g h + u_x because y_h' = -g x_h. In the HCW
limit (s = 0) this gives, in the initial state,

    ydot_p0 = (x0^2 - z0^2 - 2 y0^2) / (3n) + 2 y0 xdot0 / (3 n^2) - (xdot0^2 + zdot0^2) / (3 n^3),

which for a centred state (xdot0 = n y0 / 2) is ERRATA's general check and for a pure offset has
eps ydot_p0 = -n y0^2 / r_c. At O(eps^2) the offset leaves a constant along-track acceleration
(:func:`ss2_offset_acceleration`), a growing drift of the truncated model itself.

Reference motion x_h (which starting ICs are assumed), by model:
- relative ``ss2`` (method ss2): x_h0 = ``ss_drift_free_ics(x0, consts)`` (or any bounded
  homogeneous MHCW state), ``include_j2_terms=False``: x_h is the homogeneous MHCW motion, as
  in Eq. 5.27 without its J2 forcing; the corrected state is ``ics``.
- mean-orbit ``ss2_mean`` (method ss2_mean, Ginn's Example 6): the bounded, centred Eq. 5.21
  motion x_h(t) = Phi(t) x_h0 + p(t), p the periodic J2 particular solution
  [alpha_2 cos 2theta, beta_2 sin 2theta, 0, ...] (ERRATA's cos 2kt / sin 2kt amplitudes), with
  x_h0 = ss_bounded_ics(x0, consts, theta0, include_j2_term=True) - p(0), ``include_j2_terms=True``;
  the corrected state in Eq. 5.27's frame is ``ics_mean_orbit`` (Ginn's App. D parametrises the
  same motion by its total initial position x_h0 + p(0)).
ERRATA: Eq. 5.27 started from Example 5's ICs without the mean-orbit J2 term drifts tens of km
per orbit at zeroth order: the O(eps) correction needs the bounded ICs of the model it corrects.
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
    "ss2_offset_acceleration",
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

    Homogeneous bounded part (w = n sqrt(1 - s), g = 2nc, w_z = n sqrt(1 + 3s); ydot0 = -g x0):
    x = x0 cos wt + (xd0/w) sin wt, y = y_off + (g xd0/w^2) cos wt - (g x0/w) sin wt with the
    along-track offset y_off = y0 - g xd0/w^2 (a zero-frequency term), z = z0 cos w_z t + (zd0/w_z) sin w_z t;
    J2 part (if include_j2_terms): x += a2 cos 2theta, y += b2 sin 2theta, theta = theta0 + k t.
    Raises ValueError if x_h0 is not a bounded homogeneous MHCW state (ydot0 + g x0 = 0, relative 1e-5).
    """
    x0 = np.asarray(x_h0, dtype=float)
    n, s, k = consts.n, consts.s, consts.k
    g = 2.0 * n * np.sqrt(1.0 + s)
    w = n * np.sqrt(1.0 - s)
    wz = n * np.sqrt(1.0 + 3.0 * s)
    h = x0[4] + g * x0[0]
    y_off = x0[1] - g * x0[3] / w**2
    if check:
        scale = max(np.linalg.norm(x0[:3]), np.linalg.norm(x0[3:]) / n, 1e-300)
        if abs(h) / n > _BOUNDED_RTOL * scale:
            raise ValueError(
                f"x_h0 is not a bounded MHCW state (ydot + 2nc x = {h:.3e} km/s); use "
                "formopt.models.ss_solution.ss_drift_free_ics or ss_bounded_ics(x0, consts, theta0) "
                "(without the mean-orbit J2 term)")
    X = [(w, x0[0], x0[3] / w)]
    Y = [(0.0, y_off, 0.0), (w, g * x0[3] / w**2, -g * x0[0] / w)]
    Z = [(wz, x0[2], x0[5] / wz)]
    if include_j2_terms:
        a2, b2 = ss2_alpha2_beta2(consts)
        om, c2, s2 = 2.0 * k, np.cos(2.0 * theta0), np.sin(2.0 * theta0)
        X.append((om, a2 * c2, -a2 * s2))
        Y.append((om, b2 * s2, b2 * c2))
    return _Trig(X, Y, Z)


def _mean_square(terms) -> float:
    """<(sum a cos wt + b sin wt)^2> for distinct frequencies (a zero-frequency term counts a^2)."""
    return sum(a * a if w == 0.0 else 0.5 * (a * a + b * b) for w, a, b in terms)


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


def ss2_offset_acceleration(x_h0, consts, mu: float, r_c: float, theta0: float = 0.0,
                            include_j2_terms: bool = True) -> float:
    """O(eps^2) constant along-track acceleration (km/s^2) of the drift-free Eq. 5.27 motion:
    F_y = 2 eps^2 <x_h y_p + x_p y_h> (the mean of the O(eps^2) part of 2 eps x y).

    x_p is the drift-free perturbation (:func:`ss2_perturbation`, x_p0 = [0,0,0,0,ydot_p0,0]),
    whose means are taken exactly from its frequency content (harmonic balance + homogeneous
    part). It vanishes for a centred x_h (y_off = 0: y' + g x is then the mean of a quasi-periodic
    motion's momentum) and is set by the along-track offset y_off (the constant term of y_h):
    for a pure HCW offset the drift-free motion has <x> = -eps <u_x> / ((3+5s) n^2) = -y_off^2 / (2 r_c)
    (the orbit's curvature) and F_y = 2 eps <x> y_off = -(3/2) n^2 y_off^3 / r_c^2. The full
    gravity field cancels it with cubic terms the second-order model lacks: it is a property of
    the truncated model that no velocity change removes. In MHCW a constant F_y gives
    y = (q/2) F_y t^2 (q = (5s + 3)/(s - 1)), a growing drift whose mean-y slope over N chief
    periods T is (q/2) F_y T^2 N.
    """
    n, s = consts.n, consts.s
    g = 2.0 * n * np.sqrt(1.0 + s)
    w = n * np.sqrt(1.0 - s)
    tr = ss2_reference_terms(x_h0, consts, theta0, include_j2_terms)
    Xh, Yh = _to_exp(tr.x), _to_exp(tr.y)
    v = ss2_ydot_p0(x_h0, consts, theta0, include_j2_terms)
    co = _particular_coeffs(x_h0, consts, theta0, include_j2_terms)
    q0 = ss2_particular(0.0, x_h0, consts, theta0, include_j2_terms)
    d = np.array([0.0, 0.0, 0.0, 0.0, v, 0.0]) - q0  # homogeneous part Phi(t) d (bounded: d4 + g d0 = 0)
    Xp = [(f, X) for f, X, _, _ in co] + _to_exp([(w, d[0], d[3] / w)])
    Yp = [(f, Y) for f, _, Y, _ in co] + _to_exp([(0.0, d[1] - g * d[3] / w**2, 0.0), (w, g * d[3] / w**2, -g * d[0] / w)])
    tol = 1e-9 * n

    def mean_prod(A, B):
        return sum((Ca * Cb for fa, Ca in A for fb, Cb in B if abs(fa + fb) <= tol), 0.0)
    eps = ss2_eps(mu, r_c)
    return float(np.real(2.0 * eps**2 * (mean_prod(Xh, Yp) + mean_prod(Xp, Yh))))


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

    Assumes x_h0 a bounded homogeneous MHCW state (ydot0 = -2nc x0; along-track offset allowed;
    LVLH km, km/s), theta0 the chief argument of latitude at t = 0 (rad), mu (km^3/s^2) and
    r_c (km) giving eps = 3 mu / (2 r_c^4). ``include_j2_terms`` keeps the alpha_2 / beta_2 J2
    periodic terms of Eq. 5.21's motion in the forcing u_h (Ginn's Eq. 5.27, model ss2_mean);
    False drops them (relative ss2: u_h from the homogeneous MHCW motion only). Returns
    ``ics`` = x_h0 + eps [0,0,0,0,ydot_p0,0] (the relative ss2 state when include_j2_terms is
    False) and ``ics_mean_orbit`` = x_h0 + p(0) + the same (the ss2_mean state in Eq. 5.27's frame).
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
        if abs(w) > tol and abs(abs(w) - np.sqrt(wz2)) <= tol and Uz != 0:
            raise ValueError(f"u_z has a component at the cross-track frequency ({w:.6e} rad/s): exact resonance")
        if abs(w) > tol and abs(abs(w) - np.sqrt(w2)) <= tol:
            # in-plane natural frequency (from an along-track offset: u_y = 2 y_off x_h, u_x = 2 y_off y_h):
            # the MHCW operator is singular there, the forcing is consistent (g h + u_x has no
            # component at w, since y_h' = -g x_h), so take the particular solution with Y = 0
            Xp, Yp = Uy / (1j * g * w), 0.0
            if abs(-(w * w + a * n * n) * Xp - Ux) > 1e-8 * (abs(Ux) + abs(g * w * Xp)) + 1e-300:
                raise ValueError(f"u_h has an inconsistent component at the in-plane frequency ({w:.6e} rad/s): exact resonance")
            Zp = 0.0 if abs(abs(w) - np.sqrt(wz2)) <= tol else Uz / (wz2 - w * w)  # HCW limit: w = w_z, Uz = 0 there
            out.append((w, Xp, Yp, Zp))
            continue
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
