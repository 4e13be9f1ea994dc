"""Analytical initial-condition corrections, one module per method family, behind one call.

``apply(method, chief, x_lvlh)`` corrects a given deputy LVLH state at the chief's epoch and
returns a :class:`Correction` (before, after, impulse, what the method predicts, and the model
the method was derived for). Methods:

=========  ==========================================================  ==================
method     what it does (starting ICs it assumes)                       derived for model
=========  ==========================================================  ==================
hcw        zero the HCW radial offset: vy = -2 n x (Ginn Eq. 4.15)       hcw
vaddi      hcw, then the second-order along-track correction of          hcw2
           Vaddi-Vadali-Alfriend (Ginn Eq. 4.22-4.32, x2 errata)
ss         bounded Schweighart-Sedwick ICs (Ginn Example 5), WITHOUT     ss
           the mean-orbit J2 term by default (ERRATA: with it the
           deputy drifts ~25.7 km/orbit against a real J2 chief)
ss2        ss, then the perturbed-MHCW second-order correction           ss2
           (Ginn Eq. 5.28-5.38, App. D, derived anew)
th         TH periodicity, minimum-norm velocity correction              th
           (Sengupta Eq. 18-20), any epoch f_i
sengupta   th + eps * Delta on the along-track rate (Sengupta Eq. 35,    th2
           Eq. 34 with the corrected last term)
energy     minimum-norm single impulse restoring energy matching        nonlinear
           (book Eq. 4.55-4.56); ``solve_for`` instead solves Eq. 4.37
           for one component and lists every real root (Example 4.1)
=========  ==========================================================  ==================
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..elements import Chief

METHODS = ("hcw", "vaddi", "ss", "ss2", "th", "sengupta", "energy")
DERIVED_FOR = {"hcw": "hcw", "vaddi": "hcw2", "ss": "ss", "ss2": "ss2", "th": "th", "sengupta": "th2", "energy": "nonlinear"}
EQUATIONS = {
    "hcw": "Ginn Eq. 4.15, Table 4.1",
    "vaddi": "Ginn Eq. 4.20-4.32 (Eq. 4.29-4.32 x2, ERRATA)",
    "ss": "Ginn Eq. 5.13, 5.19, 5.22-5.25, Example 5 (corrected)",
    "ss2": "Ginn Eq. 5.27-5.38, App. D, Example 6 (derived anew)",
    "th": "Sengupta Eq. 16-22",
    "sengupta": "Sengupta Eq. 30-36 (Eq. 34 last term corrected)",
    "energy": "book Eq. 4.34-4.37, 4.55-4.56",
}


@dataclass
class Correction:
    """Result of an analytical correction at one instant (LVLH, km, km/s).

    dv_kms: the velocity change after - before (an impulse at that instant); position_change_km:
    nonzero only when a position component was solved for (energy matching on x, y or z).
    """

    method: str
    before: np.ndarray
    after: np.ndarray
    predicted: dict = field(default_factory=dict)
    model: str = ""
    equations: str = ""
    note: str = ""

    @property
    def dv_kms(self) -> np.ndarray:
        return self.after[3:] - self.before[3:]

    @property
    def dv_norm_kms(self) -> float:
        return float(np.linalg.norm(self.dv_kms))

    @property
    def position_change_km(self) -> np.ndarray:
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
    pred = {
        "hcw_drift_before_m_per_orbit": hcw_drift_rate(x, n) * chief.period * 1e3,
        "hcw_drift_after_m_per_orbit": hcw_drift_rate(nd.state, n) * chief.period * 1e3,
        "geometry_after": {"A_km": g.A_km, "alpha_deg": np.degrees(g.alpha_rad), "B_km": g.B_km,
                           "beta_deg": np.degrees(g.beta_rad), "x_off_km": g.x_off_km, "y_off_km": g.y_off_km},
    }
    return nd.state, pred


def _vaddi(chief: Chief, x):
    from .vaddi import vaddi_correction

    xh, pred = _hcw(chief, x)
    try:
        vc = vaddi_correction(xh, chief.n, chief.body.mu, chief.a)
    except ValueError as exc:
        raise CorrectionError(f"vaddi: {exc}") from None
    pred.update({"eps_1_per_km_s2": vc.eps, "ydot_p0": vc.x_p0[4], "second_order_dvy_mps": vc.eps * vc.x_p0[4] * 1e3})
    return vc.ics, pred


def _ss_consts(chief: Chief):
    from ..models.ss_solution import ss_constants

    b, el = chief.body, chief.elements
    return ss_constants(b.mu, b.re, b.j2, el.a, el.i)


def _ss(chief: Chief, x, mean_orbit_term: bool = False):
    from ..models.ss_solution import ss_bounded_ics, ss_secular_terms

    c = _ss_consts(chief)
    th0 = chief.elements.u
    after = ss_bounded_ics(x, c, th0, include_j2_term=mean_orbit_term)
    sec_b = ss_secular_terms(x, c, th0, include_forcing=mean_orbit_term)
    sec_a = ss_secular_terms(after, c, th0, include_forcing=mean_orbit_term)
    pred = {"s": c.s, "k_rad_s": c.k, "mean_orbit_j2_term": mean_orbit_term,
            "ss_drift_before_m_per_orbit": sec_b.drift_rate * chief.period * 1e3,
            "ss_drift_after_m_per_orbit": sec_a.drift_rate * chief.period * 1e3}
    return after, pred


def _ss2(chief: Chief, x, include_j2_terms: bool = True):
    from .ss2 import ss2_correction

    xh, pred = _ss(chief, x, mean_orbit_term=False)
    c = _ss_consts(chief)
    try:
        sc = ss2_correction(xh, c, chief.elements.u, chief.body.mu, chief.a, include_j2_terms=include_j2_terms)
    except ValueError as exc:
        raise CorrectionError(f"ss2: {exc}") from None
    pred.update({"eps_1_per_km_s2": sc.eps, "ydot_p0": sc.ydot_p0, "second_order_dvy_mps": sc.eps * sc.ydot_p0 * 1e3,
                 "j2_periodic_terms_in_forcing": include_j2_terms})
    return sc.ics, pred


def _th(chief: Chief, x):
    from ..frames import lvlh_to_th
    from .th import th_correct, th_parameters, th_periodicity_residual

    el = chief.elements
    s = lvlh_to_th(x, el.f, el.e, chief.n, 1.0)
    s_c, dprime = th_correct(s, el.f, el.e)
    from ..frames import th_to_lvlh

    p = th_parameters(s_c, el.f, el.e)
    pred = {"periodicity_residual_before": th_periodicity_residual(s, el.f, el.e),
            "periodicity_residual_after": th_periodicity_residual(s_c, el.f, el.e),
            "rho0_km": 1.0, "rho1": p.rho1, "rho2": p.rho2, "rho3": p.rho3,
            "alpha_deg": np.degrees(p.alpha), "beta_deg": np.degrees(p.beta),
            "f_i_deg": np.degrees(el.f), "e": el.e}
    return th_to_lvlh(s_c, el.f, el.e, chief.n, 1.0), pred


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
            "f_i_deg": np.degrees(el.f), "e": el.e}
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
            raise CorrectionError(f"--solve-for: expected one of {', '.join(names)}, got {solve_for!r}")
        roots = energy_match_roots(x, solve_for, *pol)
        if len(roots) == 0:
            raise CorrectionError(f"energy: no real {solve_for} satisfies energy matching (book Eq. 4.37) with the other five states")
        k = names.index(solve_for)
        after = x.copy()
        after[k] = roots[np.argmin(np.abs(roots - x[k]))]
        pred.update({"solve_for": solve_for, "roots": roots.tolist(), "chosen_root": float(after[k])})
    pred["energy_mismatch_after"] = energy_mismatch(after, *pol)
    return after, pred


class CorrectionError(ValueError):
    """A correction that cannot be applied to this state (the message says why)."""


def apply(method: str, chief: Chief, x_lvlh, *, solve_for: Optional[str] = None, mean_orbit_term: bool = False,
          include_j2_terms: bool = True, rho0: Optional[float] = None) -> Correction:
    """Correct the deputy LVLH state ``x_lvlh`` (km, km/s) at the chief's epoch with ``method``.

    Options: ``solve_for`` (energy: solve Eq. 4.37 for that component), ``mean_orbit_term``
    (ss: add the Example 5 mean-orbit J2 term; bounded only in the mean-orbit models),
    ``include_j2_terms`` (ss2: keep the J2 periodic terms of the MHCW motion in the forcing, as
    Ginn does; default True: measured in truth over 30 orbits for the thesis' deputy 1 it leaves
    -33.2 m/orbit against -48.8 m/orbit without them), ``rho0`` (sengupta: the TH scale in km used
    to report eps and Delta; the corrected state does not depend on it; default |rho(0)|).
    """
    x = np.asarray(x_lvlh, float).copy()
    if method not in METHODS:
        raise CorrectionError(f"--method: unknown method {method!r} (known: {', '.join(METHODS)})")
    if method == "hcw":
        after, pred = _hcw(chief, x)
    elif method == "vaddi":
        after, pred = _vaddi(chief, x)
    elif method == "ss":
        after, pred = _ss(chief, x, mean_orbit_term)
    elif method == "ss2":
        after, pred = _ss2(chief, x, include_j2_terms)
    elif method == "th":
        after, pred = _th(chief, x)
    elif method == "sengupta":
        after, pred = _sengupta(chief, x, rho0)
    else:
        after, pred = _energy(chief, x, solve_for)
    corr = Correction(method=method, before=x, after=np.asarray(after, float), predicted=pred,
                      model=DERIVED_FOR[method], equations=EQUATIONS[method])
    corr.predicted["dv_mps"] = corr.dv_norm_kms * 1e3
    return corr


__all__ = ["apply", "Correction", "CorrectionError", "METHODS", "DERIVED_FOR", "EQUATIONS"]
