"""Analytical initial-condition corrections, one module per method family, behind one call.

``apply(method, chief, x_lvlh)`` corrects a given deputy LVLH state at the chief's epoch and
returns a :class:`Correction` (before, after, impulse, what the method predicts, and the model
the method was derived for). Methods:

==========  =========================================================  ==================
method      what it does (starting ICs it assumes)                      derived for model
==========  =========================================================  ==================
hcw         zero the HCW radial offset: vy = -2 n x (Ginn Eq. 4.15)      hcw
vaddi       hcw, then the second-order along-track correction of         hcw2
            Vaddi-Vadali-Alfriend (Ginn Eq. 4.22-4.32, x2 errata)
ss          drift-free in the relative MHCW model: vy = -2 n c x         ss
            (c = sqrt(1 + s); one impulse along y, offsets kept)
ss2         ss, then the O(eps) along-track correction of the relative  ss2
            ss2 (Eq. 5.28-5.33 averaged anew, no J2 forcing terms,
            along-track offsets included)
ss_mean     Ginn Example 5 with the corrected mean-orbit J2 term:        ss_mean
            bounded, centred in the forced Eq. 5.21 (mean-orbit frame)
ss2_mean    ss_mean, then Ginn Eq. 5.28-5.38 / App. D / D.25 (errata     ss2_mean
            applied, alpha_2 / beta_2 terms): bounded in Eq. 5.27
th          TH periodicity, minimum-norm velocity correction             th
            (Sengupta Eq. 18-20), any epoch f_i
sengupta    th + eps * Delta on the along-track rate (Sengupta Eq. 35,   th2
            Eq. 34 with the corrected last term)
energy      minimum-norm single impulse restoring energy matching       nonlinear
            (book Eq. 4.55-4.56); ``solve_for`` instead solves Eq. 4.37
            for one component and lists every real root (Example 4.1)
==========  =========================================================  ==================

One registry (:data:`REGISTRY`, a :class:`MethodEntry` per method: function, derived-for model,
equations, valid domain) defines them; ``METHODS``, ``DERIVED_FOR`` and ``EQUATIONS`` are derived
from it. The ss family predicts ``drift_after_m_per_orbit`` (and, for ss2 with an along-track
offset, ``drift_growth_m_per_orbit_per_orbit``): what the corrected state shows in the
derived-for model with the CLI's drift estimator (mean y per chief period);
:func:`predicted_drift_m_per_orbit` combines them for an N-orbit verification.
The mean-orbit methods (ss_mean, ss2_mean) treat the state as Ginn does, relative to the mean
circular reference orbit: used against a real J2 chief (truth) they drift ~25.7 km/orbit for the
thesis' chief (ERRATA), by construction.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from ..constants import ConfigError
from ..elements import Chief
from ..io import short
from .j2_invariant import J2InvariantError, correct as _j2_correct


@dataclass(frozen=True)
class MethodEntry:
    """One correction method: its function ``(chief, x, **options) -> (after, predicted)``, the
    model it was derived for (where its prediction holds and its verification is meaningful),
    the seed equations and the states it is valid for."""

    name: str
    function: Callable
    derived_for: str
    equations: str
    domain: str
    options: tuple = ()


REGISTRY: dict[str, MethodEntry] = {}


def _register(name, function, derived_for, equations, domain, options=()):
    REGISTRY[name] = MethodEntry(name, function, derived_for, equations, domain, tuple(options))


@dataclass
class Correction:
    """Result of an analytical correction at one instant (LVLH, km, km/s).

    dv_mps: the velocity change after - before (an impulse at that instant), LVLH, m/s (3);
    dv_norm_mps: its norm, m/s; position_change_km: nonzero only when a position component was
    solved for (energy matching on x, y or z). ``dv_kms`` / ``dv_norm_kms`` (km/s) are internal:
    the package's states are km, km/s (the public unit of a Δv is m/s).
    """

    method: str
    before: np.ndarray
    after: np.ndarray
    predicted: dict = field(default_factory=dict)
    model: str = ""
    equations: str = ""
    note: str = ""

    @property
    def dv_mps(self) -> np.ndarray:
        """The impulse, LVLH, m/s (3)."""
        return 1e3 * self.dv_kms

    @property
    def dv_norm_mps(self) -> float:
        """|dv|, m/s."""
        return 1e3 * self.dv_norm_kms

    @property
    def dv_kms(self) -> np.ndarray:
        """Internal (km/s, the unit of the states): the impulse added to ``before``."""
        return self.after[3:] - self.before[3:]

    @property
    def dv_norm_kms(self) -> float:
        """Internal (km/s): |dv_kms|."""
        return float(np.linalg.norm(self.dv_kms))

    @property
    def position_change_km(self) -> np.ndarray:
        """after - before in position, LVLH, km (3); zero unless a position component was solved for."""
        return self.after[:3] - self.before[:3]


def _chief_polar(chief: Chief):
    """(r0, rdot0, thetadot0, mu, a0) of the chief at its epoch (book Eq. 4.22, 4.33)."""
    r = chief.r_norm
    return r, float(chief.r @ chief.v) / r, chief.h / r**2, chief.body.mu, chief.a


def _hcw(chief: Chief, x):
    from .hcw import hcw_drift_rate, hcw_geometry, hcw_no_drift

    n = chief.n
    nd = hcw_no_drift(x, n)
    g = hcw_geometry(nd.state, n)
    before, after = hcw_drift_rate(x, n) * chief.period * 1e3, hcw_drift_rate(nd.state, n) * chief.period * 1e3
    pred = {
        "hcw_drift_before_m_per_orbit": before,
        "hcw_drift_after_m_per_orbit": after,
        "drift_before_m_per_orbit": before,
        "drift_after_m_per_orbit": after,
        "geometry_after": {"A_km": g.A_km, "alpha_deg": np.degrees(g.alpha_rad), "B_km": g.B_km,
                           "beta_deg": np.degrees(g.beta_rad), "x_off_km": g.x_off_km, "y_off_km": g.y_off_km},
    }
    return nd.state, pred


def _vaddi(chief: Chief, x):
    from .vaddi import vaddi_correction, vaddi_predicted_drift

    xh, pred = _hcw(chief, x)
    for k in ("hcw_drift_before_m_per_orbit", "hcw_drift_after_m_per_orbit"):
        pred.pop(k)
    try:
        vc = vaddi_correction(xh, chief.n, chief.body.mu, chief.a)
    except ValueError as exc:
        raise CorrectionError(f"vaddi: {exc}") from None
    pd = vaddi_predicted_drift(x, chief.n, chief.body.mu, chief.a)
    acc = pd["acceleration_km_per_orbit2"] * 1e3
    # hcw2 figures (the model vaddi is derived for): rates at t = 0; hcw2 itself accelerates an
    # along-track offset at O(eps^2) (a T^2 per orbit^2), so an N-orbit check adds a N / 2
    pred.update({"eps_1_per_km_s2": vc.eps, "ydot_p0": vc.x_p0[4], "second_order_dvy_mps": vc.eps * vc.x_p0[4] * 1e3,
                 "hcw2_drift_before_m_per_orbit": pd["before_km_per_orbit"] * 1e3,
                 "hcw2_drift_after_m_per_orbit": pd["after_km_per_orbit"] * 1e3,
                 "hcw2_drift_acceleration_m_per_orbit2": acc,
                 "drift_before_m_per_orbit": pd["before_km_per_orbit"] * 1e3,
                 "drift_after_m_per_orbit": pd["after_km_per_orbit"] * 1e3,
                 "drift_growth_m_per_orbit_per_orbit": 0.5 * acc})
    return vc.ics, pred


def _ss_consts(chief: Chief):
    from ..models.ss_solution import ss_constants

    b, el = chief.body, chief.elements
    return ss_constants(b.mu, b.re, b.j2, el.a, el.i)


def _ss(chief: Chief, x):
    """Drift-free in the relative MHCW model ``ss``: ydot0 = -2 n c x0 (only; any along-track offset kept)."""
    from ..models.ss_solution import ss_drift_free_ics, ss_secular_terms

    c = _ss_consts(chief)
    after = ss_drift_free_ics(x, c)
    T = chief.period * 1e3
    sec_b = ss_secular_terms(x, c, include_forcing=False)
    sec_a = ss_secular_terms(after, c, include_forcing=False)
    pred = {"s": c.s, "k_rad_s": c.k,
            "ss_drift_before_m_per_orbit": sec_b.drift_rate * T, "ss_drift_after_m_per_orbit": sec_a.drift_rate * T,
            "drift_before_m_per_orbit": sec_b.drift_rate * T, "drift_after_m_per_orbit": sec_a.drift_rate * T,
            "y_off_after_km": sec_a.y_off}
    return after, pred


def _ss_mean(chief: Chief, x):
    """Ginn Example 5 (corrected mean-orbit J2 term): bounded and centred in the forced Eq. 5.21 (``ss_mean``)."""
    from ..models.ss_solution import ss_bounded_ics, ss_secular_terms

    c = _ss_consts(chief)
    th0 = chief.elements.u
    after = ss_bounded_ics(x, c, th0, include_j2_term=True)
    T = chief.period * 1e3
    sec_b = ss_secular_terms(x, c, th0, include_forcing=True)
    sec_a = ss_secular_terms(after, c, th0, include_forcing=True)
    pred = {"s": c.s, "k_rad_s": c.k, "mean_orbit_j2_term": True, "alpha2_km": c.alpha2, "beta2_km": c.beta2,
            "ss_drift_before_m_per_orbit": sec_b.drift_rate * T, "ss_drift_after_m_per_orbit": sec_a.drift_rate * T,
            "drift_before_m_per_orbit": sec_b.drift_rate * T, "drift_after_m_per_orbit": sec_a.drift_rate * T}
    return after, pred


def _rename_first_order(pred: dict, model: str) -> None:
    """The first-order step's drifts hold in its linear model, not in the second-order one:
    keep them under names that say so (``first_order_model`` = that model)."""
    pred["first_order_model"] = model
    pred["first_order_model_drift_before_m_per_orbit"] = pred.pop("ss_drift_before_m_per_orbit")
    pred["first_order_model_drift_after_m_per_orbit"] = pred.pop("ss_drift_after_m_per_orbit")
    del pred["drift_before_m_per_orbit"]


def _second_order(name: str, chief: Chief, x_h, include_j2_terms: bool):
    """The O(eps) along-track correction of the bounded first-order state ``x_h`` (Ginn Eq.
    5.28-5.38, App. D) in ss2 (``include_j2_terms`` False) or ss2_mean (True): the correction and
    its predicted figures (the first-order state's drift in that model, 0 after)."""
    from .ss2 import ss2_correction, ss2_drift_rate

    c = _ss_consts(chief)
    th0 = chief.elements.u
    mu, a = chief.body.mu, chief.a
    try:
        sc = ss2_correction(x_h, c, th0, mu, a, include_j2_terms=include_j2_terms)
    except ValueError as exc:
        raise CorrectionError(f"{name}: {exc}") from None
    d_h = ss2_drift_rate(x_h, c, mu, a, th0, 0.0, include_j2_terms=include_j2_terms) * chief.period * 1e3
    pred = {"eps_1_per_km_s2": sc.eps, "ydot_p0": sc.ydot_p0, "second_order_dvy_mps": sc.eps * sc.ydot_p0 * 1e3,
            "j2_periodic_terms_in_forcing": include_j2_terms,
            "drift_of_first_order_state_m_per_orbit": d_h,  # O(eps): the first-order state flown in the model
            "drift_after_m_per_orbit": 0.0}  # O(eps) drift removed
    return sc, c, pred


def _ss2(chief: Chief, x):
    """``ss``, then the O(eps) along-track correction derived for the relative ``ss2`` (no J2 forcing)."""
    from .ss2 import ss2_offset_acceleration

    xh, pred = _ss(chief, x)
    sc, c, so = _second_order("ss2", chief, xh, False)
    F_y = ss2_offset_acceleration(xh, c, chief.body.mu, chief.a, chief.elements.u, include_j2_terms=False)
    q = (5.0 * c.s + 3.0) / (c.s - 1.0)
    pred.update(so)
    pred.update({"offset_along_track_accel_km_s2": F_y,  # O(eps^2) growth of an along-track offset
                 "drift_growth_m_per_orbit_per_orbit": 0.5 * q * F_y * chief.period**2 * 1e3})
    _rename_first_order(pred, "ss")  # the linear values are not the ss2 drift of an unbounded state
    return sc.ics, pred


def _ss2_mean(chief: Chief, x):
    """Ginn Eq. 5.28-5.38 / App. D / D.25 (errata applied): Example 5's state (``ss_mean``) plus the
    O(eps) correction with the alpha_2 / beta_2 J2 terms, bounded in the forced Eq. 5.27 (``ss2_mean``)."""
    from ..models.ss_solution import ss_j2_periodic

    xb, pred = _ss_mean(chief, x)
    x_h0 = xb - ss_j2_periodic(0.0, _ss_consts(chief), chief.elements.u)  # the homogeneous (bounded, centred) part
    sc, _c, so = _second_order("ss2_mean", chief, x_h0, True)
    pred.update(so)
    _rename_first_order(pred, "ss_mean")
    return sc.ics_mean_orbit, pred


def _th(chief: Chief, x):
    from ..frames import lvlh_to_th
    from ..frames import th_to_lvlh
    from .th import th_correct, th_drift_per_orbit, th_parameters, th_periodicity_residual

    el = chief.elements
    s = lvlh_to_th(x, el.f, el.e, chief.n, 1.0)
    s_c, dprime = th_correct(s, el.f, el.e)
    after = th_to_lvlh(s_c, el.f, el.e, chief.n, 1.0)
    p = th_parameters(s_c, el.f, el.e)
    d0 = 1e3 * th_drift_per_orbit(x, el.f, el.e, chief.n)
    d1 = 1e3 * th_drift_per_orbit(after, el.f, el.e, chief.n)
    pred = {"th_drift_before_m_per_orbit": d0, "th_drift_after_m_per_orbit": d1,
            "drift_before_m_per_orbit": d0, "drift_after_m_per_orbit": d1,
            "periodicity_residual_before": th_periodicity_residual(s, el.f, el.e),
            "periodicity_residual_after": th_periodicity_residual(s_c, el.f, el.e),
            "rho0_km": 1.0, "rho1": p.rho1, "rho2": p.rho2, "rho3": p.rho3,
            "alpha_deg": np.degrees(p.alpha), "beta_deg": np.degrees(p.beta),
            "f_i_deg": np.degrees(el.f), "e": el.e}
    return after, pred


def _sengupta(chief: Chief, x, rho0: Optional[float] = None):
    from ..frames import lvlh_to_th
    from .sengupta import delta, eps_parameter, sengupta_correct_lvlh
    from .th import th_correct, th_parameters

    el = chief.elements
    rho0 = float(rho0 or np.linalg.norm(x[:3]) or 1.0)  # any scale: the result does not depend on it
    after = sengupta_correct_lvlh(x, el.f, el.e, el.a, chief.body.mu, rho0)
    s = lvlh_to_th(x, el.f, el.e, chief.n, rho0)
    s_lin, _ = th_correct(s, el.f, el.e)
    p = th_parameters(s_lin, el.f, el.e)
    eps = eps_parameter(rho0, el.a, el.e)
    pred = {"rho0_km": rho0, "eps": eps, "Delta": delta(p, el.f, el.e), "rho1": p.rho1, "rho2": p.rho2,
            "rho3": p.rho3, "alpha_deg": np.degrees(p.alpha), "beta_deg": np.degrees(p.beta),
            "f_i_deg": np.degrees(el.f), "e": el.e,
            "drift_after_m_per_orbit": 0.0}  # th2 secular drift removed to O(eps) (Sengupta Eq. 35)
    return after, pred


def _energy(chief: Chief, x, solve_for: Optional[str] = None):
    from .energy import energy_match_roots, energy_mismatch
    from .impulse import optimal_impulse

    pol = _chief_polar(chief)
    pred = {"energy_mismatch_before": energy_mismatch(x, *pol)}
    if solve_for is None:
        try:
            imp = optimal_impulse(x, *pol)
        except ValueError as exc:
            raise CorrectionError(f"energy: {exc}") from None
        after = x.copy()
        after[3:] += imp.dv
        pred["dv_magnitude"] = imp.magnitude
    else:
        names = ("x", "y", "z", "vx", "vy", "vz")
        if solve_for not in names:
            raise CorrectionError(f"solve_for: expected one of {', '.join(names)}, got {solve_for!r}")
        roots = energy_match_roots(x, solve_for, *pol)
        if len(roots) == 0:
            raise CorrectionError(f"energy: no real {solve_for} satisfies energy matching (book Eq. 4.37) with the other five states")
        k = names.index(solve_for)
        after = x.copy()
        after[k] = roots[np.argmin(np.abs(roots - x[k]))]
        pred.update({"solve_for": solve_for, "roots": roots.tolist(), "chosen_root": float(after[k])})
    pred["energy_mismatch_after"] = energy_mismatch(after, *pol)
    # energy matched: the deputy's period equals the chief's in the nonlinear (two-body) model, so
    # the secular along-track drift there is zero (book Eq. 4.34)
    pred["drift_after_m_per_orbit"] = 0.0
    return after, pred


_register("hcw", lambda ch, x: _hcw(ch, x), "hcw", "Ginn Eq. 4.15, Table 4.1",
          "any LVLH state about a circular chief")
_register("vaddi", lambda ch, x: _vaddi(ch, x), "hcw2", "Ginn Eq. 4.20-4.32 (Eq. 4.29-4.32 x2, ERRATA)",
          "any LVLH state about a circular chief (the hcw-bounded state is corrected), along-track offsets "
          "included; O(rho/r_c). hcw2 itself accelerates an along-track offset at O(eps^2 y_off^3) (predicted, "
          "drift_growth_m_per_orbit_per_orbit): the 1 % check in hcw2 holds up to |y_off| ~ 3 km at r_c = 7000 km")
_register("ss", lambda ch, x: _ss(ch, x), "ss", "Ginn Eq. 5.13, 5.19, 5.21 (relative, unforced), 5.24 secular term",
          "any LVLH state about a circular J2 chief; along-track offsets kept")
_register("ss2", lambda ch, x: _ss2(ch, x), "ss2",
          "Ginn Eq. 5.27 (relative, no J2 forcing), 5.28-5.33 averaged anew (along-track offsets included)",
          "any LVLH state about a circular J2 chief; along-track offsets kept")
_register("ss_mean", lambda ch, x: _ss_mean(ch, x), "ss_mean", "Ginn Eq. 5.13, 5.19, 5.22-5.25, Example 5 (corrected)",
          "positions about the MEAN circular reference orbit (Ginn's frame); not a real-chief LVLH state")
_register("ss2_mean", lambda ch, x: _ss2_mean(ch, x), "ss2_mean",
          "Ginn Eq. 5.27-5.38, App. D, D.25, Example 6 (errata applied)",
          "positions about the MEAN circular reference orbit (Ginn's frame); not a real-chief LVLH state")
_register("th", lambda ch, x, rho0=None: _th(ch, x), "th", "Sengupta Eq. 16-22", "any LVLH state, any eccentricity and epoch f_i")
_register("sengupta", lambda ch, x, rho0=None: _sengupta(ch, x, rho0), "th2",
          "Sengupta Eq. 30-36 (Eq. 34 last term corrected)",
          "any LVLH state, 0 <= e < 1, any epoch f_i; O(eps), eps = rho0 / (a (1 - e^2)). th2 itself leaves an "
          "O(eps^2) along-track acceleration: the 1 % check in th2 over 5 orbits holds for rho0 up to ~2 km at "
          "a = 7000 km (residual ~6e-3 m/orbit (rho0/km)^3 (7000 km/a)^2 (N/5)); beyond, the two-body check holds",
          ("rho0",))
_register("energy", lambda ch, x, solve_for=None: _energy(ch, x, solve_for), "nonlinear",
          "book Eq. 4.34-4.37, 4.55-4.56", "states with a real energy-matching impulse (|r_d| < 2 a0)", ("solve_for",))


def _j2_invariant(chief: Chief, x, conditions: str):
    try:
        return _j2_correct(chief, x, conditions)
    except J2InvariantError as exc:
        raise CorrectionError(f"{'j2_drift_free' if conditions == 'along_track' else 'j2_invariant'}: {exc}") from None


_register("j2_invariant", lambda ch, x: _j2_invariant(ch, x, "both"), "truth",
          "Schaub & Alfriend 2001 Eq. 8-12 (equal mean node rates, zero mean along-track drift), first-order Brouwer "
          "short-period J2 map (Gim & Alfriend 2003 App.)",
          "LVLH states 0.1-10 km about a J2 chief, 0 <= e <= 0.7, 1 <= i <= 179 deg (no critical-inclination limit: "
          "short-period terms only); near-circular chiefs: raises where cos u ~ 0 and z != 0 (node rate unreachable by "
          "velocity); O(J2^2 rho / a) drift left")
_register("j2_drift_free", lambda ch, x: _j2_invariant(ch, x, "along_track"), "truth",
          "the zero mean along-track drift condition of j2_invariant alone (mean-element rates, Schaub & Alfriend 2001 "
          "Eq. 8-10; Brouwer short-period map): the drift-free condition of ss / ss2 written for mean elements",
          "LVLH states 0.1-10 km about a J2 chief, 0 <= e <= 0.7, 1 <= i <= 179 deg; always reachable (along-track dv); "
          "O(J2^2 rho / a) drift left")

METHODS = tuple(REGISTRY)
DERIVED_FOR = {k: e.derived_for for k, e in REGISTRY.items()}
EQUATIONS = {k: e.equations for k, e in REGISTRY.items()}


def predicted_drift_m_per_orbit(corr: "Correction", orbits: float) -> Optional[float]:
    """The along-track drift (m/orbit, mean-y estimator over ``orbits`` chief periods) that the
    corrected state shows in the model the method was derived for, as the method predicts it:
    ``drift_after_m_per_orbit`` plus, where the model has a constant along-track acceleration
    (ss2 with an along-track offset), ``drift_growth_m_per_orbit_per_orbit`` x orbits
    (y = c t^2 has the mean-y slope c T^2 N over N periods). None if the method predicts none."""
    p = corr.predicted
    if "drift_after_m_per_orbit" not in p:
        return None
    return float(p["drift_after_m_per_orbit"] + p.get("drift_growth_m_per_orbit_per_orbit", 0.0) * orbits)


class CorrectionError(ConfigError):
    """Bad input to :func:`apply` (the message starts with the argument: ``method: ...``,
    ``x_lvlh: ...``) or a correction that cannot be applied to this state (the message says why).
    A :class:`formopt.constants.ConfigError` (the project's input error, exit code 2 on the
    command line), hence also a ValueError."""


STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz")


def _check_method(method) -> None:
    if not isinstance(method, str) or method not in REGISTRY:
        raise CorrectionError(f"method: unknown method {short(method)} (known: {', '.join(METHODS)})")


def _check_state(x_lvlh) -> np.ndarray:
    """The deputy LVLH state as 6 finite floats, or CorrectionError naming ``x_lvlh``."""
    try:
        x = np.array(x_lvlh, dtype=float)
    except (TypeError, ValueError):
        raise CorrectionError(f"x_lvlh: expected 6 numbers [x, y, z, vx, vy, vz] (km, km/s), got {short(x_lvlh)}") from None
    if x.shape != (6,):
        raise CorrectionError(f"x_lvlh: expected 6 numbers [x, y, z, vx, vy, vz] (km, km/s), got shape {x.shape}"
                              + (" (a position only? give the velocity too)" if x.shape == (3,) else ""))
    bad = [STATE_NAMES[k] for k in range(6) if not np.isfinite(x[k])]
    if bad:
        raise CorrectionError(f"x_lvlh: {', '.join(bad)} not finite ({short(x_lvlh)})")
    return x


def apply(method: str, chief: Chief, x_lvlh, *, solve_for: Optional[str] = None, mean_orbit_term: bool = False,
          include_j2_terms: Optional[bool] = None, rho0: Optional[float] = None) -> Correction:
    """Correct the deputy LVLH state ``x_lvlh`` (km, km/s) at the chief's epoch with ``method``.

    Options: ``solve_for`` (energy: solve Eq. 4.37 for that component), ``mean_orbit_term``
    (ss: True gives the ``ss_mean`` correction, Example 5 with the mean-orbit J2 term, bounded
    only in Ginn's mean-orbit model ss_mean; the returned Correction then names ``model``
    ss_mean), ``include_j2_terms`` (ss2 / ss2_mean: the alpha_2 / beta_2 J2 terms in the
    second-order forcing belong to the model: absent from the relative ss2, present in
    ss2_mean; None = the model's own, a contradicting value is an error), ``rho0`` (sengupta:
    the TH scale in km used to report eps and Delta; the corrected state does not depend on it;
    default |rho(0)|). ``predicted["drift_after_m_per_orbit"]`` (ss family) is the along-track
    drift of the corrected state in the derived-for model (mean-y estimator over chief periods),
    for every method; ``drift_before_m_per_orbit`` where the method has a closed form for it.

    Bad arguments raise :class:`CorrectionError` (a ConfigError) whose message starts with the
    argument's name: ``method: unknown method 'SS' (known: hcw, ...)``, ``x_lvlh: expected 6
    numbers ... got shape (3,)``, ``chief: ...``, ``solve_for: ...``, ``mean_orbit_term: ...``,
    ``include_j2_terms: ...``, ``rho0: ...``.
    """
    _check_method(method)
    if not isinstance(chief, Chief):
        raise CorrectionError(f"chief: expected a formopt.elements.Chief (e.g. problem.chief), got {type(chief).__name__}")
    x = _check_state(x_lvlh)
    if not isinstance(mean_orbit_term, bool):
        raise CorrectionError(f"mean_orbit_term: expected True or False, got {short(mean_orbit_term)}")
    if mean_orbit_term and method != "ss":
        raise CorrectionError(f"mean_orbit_term: only for method 'ss' (gives ss_mean), not {method!r}")
    if include_j2_terms is not None and not isinstance(include_j2_terms, bool):
        raise CorrectionError(f"include_j2_terms: expected True, False or None, got {short(include_j2_terms)}")
    if include_j2_terms is not None and method not in ("ss2", "ss2_mean"):
        raise CorrectionError(f"include_j2_terms: only for methods 'ss2' and 'ss2_mean', not {method!r}")
    if solve_for is not None:
        if method != "energy":
            raise CorrectionError(f"solve_for: only for method 'energy', not {method!r}")
        if not isinstance(solve_for, str) or solve_for not in STATE_NAMES:
            raise CorrectionError(f"solve_for: expected one of {', '.join(STATE_NAMES)}, got {short(solve_for)}")
    if rho0 is not None:
        if isinstance(rho0, bool) or not isinstance(rho0, (int, float, np.floating, np.integer)) \
                or not np.isfinite(rho0) or not rho0 > 0:
            raise CorrectionError(f"rho0: expected a finite number > 0 (km) or None, got {short(rho0)}")
        rho0 = float(rho0)
    name = method
    if method == "ss" and mean_orbit_term:
        name = "ss_mean"
    if include_j2_terms is not None and include_j2_terms != (method == "ss2_mean"):
        raise CorrectionError(f"include_j2_terms: {include_j2_terms} contradicts the model {method} is derived for "
                              f"(the J2 periodic terms are {'absent from ss2' if method == 'ss2' else 'part of ss2_mean'}); "
                              f"use method={'ss2_mean' if method == 'ss2' else 'ss2'!r}")
    entry = REGISTRY[name]
    kw = {}
    if "solve_for" in entry.options:
        kw["solve_for"] = solve_for
    if "rho0" in entry.options:
        kw["rho0"] = rho0
    after, pred = entry.function(chief, x, **kw)
    corr = Correction(method=method, before=x, after=np.asarray(after, float), predicted=pred,
                      model=entry.derived_for, equations=entry.equations)
    corr.predicted["dv_norm_mps"] = corr.dv_norm_mps
    return corr


__all__ = ["apply", "predicted_drift_m_per_orbit", "Correction", "CorrectionError", "MethodEntry", "REGISTRY", "METHODS", "DERIVED_FOR", "EQUATIONS"]
