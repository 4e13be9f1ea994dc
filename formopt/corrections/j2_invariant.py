"""J2-invariant relative orbits (Schaub & Alfriend 2001): the minimum-norm velocity change that
makes the deputy's MEAN secular drift of argument of latitude and node equal to the chief's.

Source: H. Schaub and K. T. Alfriend, "J2 invariant relative orbits for spacecraft
formations", Celestial Mechanics and Dynamical Astronomy 79 (2001) 77-95: the mean elements
drift at the first-order J2 secular rates (their Eq. 8-10, :func:`formopt.meanelements.secular_rates`);
a relative orbit is J2 invariant when the deputy's mean rates of the argument of latitude
theta = M + argp and of the node equal the chief's (their Eq. 11-12):

    d/dt(M + argp)_d = d/dt(M + argp)_c,       d/dt raan_d = d/dt raan_c.

The residuals solved for, in km per orbit (a_c times rates times the orbit unit):

(1) the secular rate of the per-orbit time mean of LVLH y, from the mean rate differences
    (:func:`mean_y_rate_over_a`, derived there): a [(1 + e^2/2)(d argp_dot + cos i d raan_dot)
    + eta dM_dot]. For e = 0 it is D'Amico's relative mean longitude rate d(dl)/dt, dl = du +
    draan cos i_c, i.e. Schaub and Alfriend's first condition. For e > 0 their d(M + argp)_dot = 0
    leaves a (eta - 1 - e^2/2) dM_dot of mean-y drift (measured in truth: -2.17 m/orbit predicted
    -2.15 for a 3 km state about an e = 0.3 chief; notes/j2_invariant.md), so the default
    asks for (1) itself; ``conditions="schaub_alfriend"`` solves their pair literally.
(2) the node-rate difference a_c d(raan)_dot (their second condition).

Their linearized solution (Eq. 21-23: da from de and di, deta = -eta tan i di / 4)
is not used: the conditions are solved on the exact first-order osc -> mean map
(:func:`formopt.meanelements.osc_to_mean`, short-period Brouwer terms in Gim-Alfriend's
nonsingular set) by a minimum-norm Newton iteration on the velocity change (position kept):

    dv_{k+1} = J_k^+ (J_k dv_k - g(dv_k)),   J_k = dg/d(dv) by central differences,

whose fixed point satisfies g = 0 with dv in the row space of J, i.e. the minimum-norm Δv
(Lagrange condition). Converges in 2-4 steps (g is nearly linear in dv).

What 3 velocity components can reach (derived from the secular rates; Schaub & Alfriend Sec. 4):
(1) is always reachable with an along-track Δv of O(drift / (3 pi)) (it is mostly -3/2 n da).
(2) needs, with (1), d eta = -(eta / 4) tan i di (their Eq. 23), with d eta = -(e_c de + O(de^2))
/ eta for the deputy's eccentricity change. For a near-circular chief (e_c ~ 1e-3) that costs
de ~ tan i di / (4 e_c): unreachable for any useful di, so the solution takes di ~ 0 instead:
the cross-track motion becomes node-type, which the normal velocity can do
(z = a (di sin u - sin i draan cos u), vz = n a (di cos u + sin i draan sin u)) at a cost
~ n |z tan u| (of the order of metres per second per km of cross-track offset), except near
cos u = 0, where z alone fixes di: there the node condition is not reachable with a bounded
Δv and the correction raises CorrectionError (or gives the along-track condition only with
``conditions="along_track"``). For an eccentric chief the minimum-norm Δv mixes a de change and a
di change. A J2-invariant design is therefore not a small correction of a given state: it
changes the cross-track geometry (the Δv it needs is reported).

``conditions="along_track"``: condition (1) alone (the drift-free condition of the MEAN
elements: the mean-element version of the ss / ss2 drift-free conditions, without their
osculating-state error; issue 10): one equation, minimum-norm Δv. The registry entry
``j2_invariant`` (``formopt correct --method j2_invariant``) is ``conditions="both"``.
"""
from __future__ import annotations

import numpy as np

from ..elements import Chief
from ..frames import lvlh_to_eci
from ..meanelements import nonsingular_from_rv, osc_to_mean, rates_of
from ..roe import roe_dict, roe_from_nonsingular

CONDITIONS = ("both", "along_track", "schaub_alfriend")
TOL_KM_PER_ORBIT = 1e-9           # residual target: 1 um per orbit
MAX_ITER = 20
# Newton stops when the residual meets its target and the step is at the noise floor of the
# residual (osculating-to-mean map and central-difference Jacobian: steps of ~1e-11 km/s about
# |dv| = 1.2e-3 km/s once converged, measured 2026-12-24): an absolute 1e-12 km/s alone left the
# iteration bouncing on that noise for 10 more steps on some machines' BLAS.
STEP_TOL_REL = 1e-8
FD_STEP_KMS = 1e-7                # central-difference step of the Jacobian (0.1 mm/s)
MAX_DV_FRACTION = 0.01            # |dv| above 1 % of the chief's speed: not a relative-orbit correction


class J2InvariantError(ValueError):
    """The conditions cannot be met from this position (message says why)."""


PERIGEE_E_MIN = 0.01  # = formopt.periods.PERIGEE_E_MIN (periods is a higher layer; equality tested)


def orbit_unit(chief: Chief, xc_mean=None) -> float:
    """The per-orbit unit of the truth metrics (s): the osculating period for e < 0.01 (as
    formopt.periods.orbit_period), else the anomalistic period 2 pi / M_dot of the MEAN elements
    (first order; equals the perigee-to-perigee time in truth to O(J2^2), tests/test_j2_invariant.py)."""
    if chief.e < PERIGEE_E_MIN or chief.body.j2 == 0.0:
        return float(chief.period)
    if xc_mean is None:
        xc_mean = osc_to_mean(nonsingular_from_rv(chief.r, chief.v, chief.body.mu), chief.body)
    return float(2.0 * np.pi / rates_of(xc_mean, chief.body)["M_dot"])


def rate_differences(xc_mean, xd_mean, body) -> dict:
    """Deputy minus chief mean secular rates (rad/s): lambda_dot (M + argp), raan_dot, argp_dot, and
    D'Amico's dl_dot = dlambda_dot + draan_dot cos i_c (Schaub & Alfriend Eq. 8-10 for each)."""
    rc, rd = rates_of(xc_mean, body), rates_of(xd_mean, body)
    d = {k: rd[k] - rc[k] for k in rc}
    d["dl_dot"] = d["lambda_dot"] + d["raan_dot"] * np.cos(float(xc_mean[2]))
    e2 = float(xc_mean[3]) ** 2 + float(xc_mean[4]) ** 2
    d["mean_y_dot_over_a"] = mean_y_rate_over_a(d["M_dot"], d["argp_dot"], d["raan_dot"], e2, float(xc_mean[2]))
    return d


def mean_y_rate_over_a(dM_dot: float, dw_dot: float, dO_dot: float, e2: float, i: float) -> float:
    """Secular rate of the per-orbit time mean of LVLH y, divided by a_c (rad/s), from the mean
    rate differences (derived here, first order in the differences): y = r_c (d theta + cos i
    d raan), d theta = d argp + (a/r)^2 eta dM + (2 + e cos f) sin f / eta^2 de, and over one
    orbit <r> = a (1 + e^2/2), <a^2 / r> = a, <r sin f (2 + e cos f)> = 0, so

        d<y>/dt = a [(1 + e^2/2) (d argp_dot + cos i d raan_dot) + eta dM_dot].

    For e = 0 this is a d(dl)/dt (D'Amico's relative mean longitude); for e > 0 the split of
    d(M + argp)_dot = 0 into dM_dot = -d argp_dot still drifts by a (eta - 1 - e^2/2) dM_dot."""
    eta = np.sqrt(1.0 - e2)
    return float((1.0 + 0.5 * e2) * (dw_dot + np.cos(i) * dO_dot) + eta * dM_dot)


def along_track_scale(xc_mean) -> float:
    """km per rad of relative mean longitude in the per-orbit mean of LVLH y: the time mean of
    r_c, a (1 + e^2 / 2)."""
    e2 = float(xc_mean[3]) ** 2 + float(xc_mean[4]) ** 2
    return float(xc_mean[0]) * (1.0 + 0.5 * e2)


class _Problem:
    """g(dv): the residual(s) in km per orbit of the deputy state x with velocity x[3:] + dv."""

    def __init__(self, chief: Chief, x, conditions: str, rate: str):
        self.chief, self.x, self.conditions, self.rate = chief, np.asarray(x, float), conditions, rate
        b = chief.body
        self.xc = osc_to_mean(nonsingular_from_rv(chief.r, chief.v, b.mu), b)
        self.T = orbit_unit(chief, self.xc)
        self.s_al = along_track_scale(self.xc)

    def deputy_mean(self, dv) -> np.ndarray:
        x = self.x.copy()
        x[3:] += dv
        b = self.chief.body
        rd, vd = lvlh_to_eci(self.chief.r, self.chief.v, x, b, self.rate)
        return osc_to_mean(nonsingular_from_rv(rd, vd, b.mu), b)

    def residual(self, dv) -> np.ndarray:
        d = rate_differences(self.xc, self.deputy_mean(dv), self.chief.body)
        a = float(self.xc[0])
        g = [self.s_al * d["dl_dot"] * self.T if self.conditions == "schaub_alfriend" else a * d["mean_y_dot_over_a"] * self.T]
        if self.conditions != "along_track":
            g.append(float(self.xc[0]) * d["raan_dot"] * self.T)
        return np.array(g)

    def jacobian(self, dv) -> np.ndarray:
        J = np.empty((1 if self.conditions == "along_track" else 2, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = FD_STEP_KMS
            J[:, k] = (self.residual(dv + e) - self.residual(dv - e)) / (2.0 * FD_STEP_KMS)
        return J


def solve_min_norm(chief: Chief, x_lvlh, conditions: str = "both", rate: str = "exact",
                   tol: float = TOL_KM_PER_ORBIT, maxiter: int = MAX_ITER) -> tuple[np.ndarray, dict]:
    """Minimum-norm velocity change (km/s, LVLH) meeting the J2-invariance ``conditions``
    ("both": zero secular rate of the per-orbit mean of y (:func:`mean_y_rate_over_a`) and equal
    mean node rates; "along_track": the first only; "schaub_alfriend": equal mean rates of
    M + argp and of the node, their Eq. 11-12 literally: the same as "both" for e = 0)
    from the state ``x_lvlh`` (position kept). Returns (dv, info: iterations, residual_km_per_orbit,
    jacobian singular values). Raises J2InvariantError when the iteration does not converge or
    the Δv leaves the relative-orbit regime (|dv| > 1 % of the chief's speed)."""
    if conditions not in CONDITIONS:
        raise J2InvariantError(f"conditions: expected one of {', '.join(CONDITIONS)}, got {conditions!r}")
    P = _Problem(chief, x_lvlh, conditions, rate)
    dv = np.zeros(3)
    g = P.residual(dv)
    g0 = g.copy()
    vmax = MAX_DV_FRACTION * float(np.linalg.norm(chief.v))
    sv = None
    for it in range(1, maxiter + 1):
        J = P.jacobian(dv)
        sv = np.linalg.svd(J, compute_uv=False)
        new = np.linalg.pinv(J) @ (J @ dv - g)
        step = float(np.linalg.norm(new - dv))
        dv = new
        if not np.all(np.isfinite(dv)) or np.linalg.norm(dv) > vmax:
            raise J2InvariantError(_unreachable(chief, x_lvlh, conditions, dv))
        g = P.residual(dv)
        if np.max(np.abs(g)) < tol and step < STEP_TOL_REL * float(np.linalg.norm(dv)) + 1e-12:
            break
    else:
        if np.max(np.abs(g)) >= tol:
            raise J2InvariantError(f"Newton iteration did not converge in {maxiter} steps "
                                   f"(residual {np.max(np.abs(g)):.3g} km/orbit)")
    return dv, {"iterations": it, "residual_km_per_orbit": g.tolist(), "residual_before_km_per_orbit": g0.tolist(),
                "jacobian_singular_values": [float(s) for s in sv], "deputy_mean": P.deputy_mean(dv),
                "chief_mean": P.xc, "orbit_period_s": P.T, "along_track_scale_km": P.s_al}


def _unreachable(chief: Chief, x, conditions: str, dv) -> str:
    u = np.degrees(chief.elements.u) % 360.0
    what = "along-track condition" if conditions == "along_track" else "node-rate condition"
    return (f"{what} not reachable by a velocity change here (|dv| > {MAX_DV_FRACTION:.0%} of the orbital speed; "
            f"chief u = {u:.1f} deg, z = {float(x[2]):.3g} km: near cos u = 0 the cross-track offset fixes di)")


def predicted(chief: Chief, before, after, conditions: str, info: dict, rate: str = "exact") -> dict:
    """What the corrected state shows in truth, from the mean-element secular theory: along-track
    drift (m/orbit, the per-orbit-mean-y estimator of ``correct --verify-orbits``; ~0 after, O(J2^2)
    left) before and after, node-rate cross-track growth (m/orbit), mean ROE before and after."""
    b = chief.body
    P = _Problem(chief, before, conditions, rate)
    xc = P.xc
    xd0 = P.deputy_mean(np.zeros(3))
    xd1 = P.deputy_mean(np.asarray(after, float)[3:] - np.asarray(before, float)[3:])
    d0, d1 = rate_differences(xc, xd0, b), rate_differences(xc, xd1, b)
    T, s, a, si = P.T, P.s_al, float(xc[0]), np.sin(float(xc[2]))  # s: a (1 + e^2/2)
    return {
        "conditions": conditions,
        "drift_before_m_per_orbit": a * d0["mean_y_dot_over_a"] * T * 1e3,
        "drift_after_m_per_orbit": a * d1["mean_y_dot_over_a"] * T * 1e3,
        "mean_dl_drift_before_m_per_orbit": s * d0["dl_dot"] * T * 1e3,
        "mean_dl_drift_after_m_per_orbit": s * d1["dl_dot"] * T * 1e3,
        "cross_track_growth_before_m_per_orbit": a * si * d0["raan_dot"] * T * 1e3,
        "cross_track_growth_after_m_per_orbit": a * si * d1["raan_dot"] * T * 1e3,
        "mean_da_before_m": (float(xd0[0]) - a) * 1e3, "mean_da_after_m": (float(xd1[0]) - a) * 1e3,
        "mean_roe_before": roe_dict(roe_from_nonsingular(xc, xd0), a),
        "mean_roe_after": roe_dict(roe_from_nonsingular(xc, xd1), a),
        "orbit_period_s": T, "newton_iterations": info["iterations"],
        "residual_km_per_orbit": info["residual_km_per_orbit"],
    }


def j2_invariant_correct(chief: Chief, x_lvlh, conditions: str = "both", rate: str = "exact") -> tuple[np.ndarray, dict]:
    """(corrected LVLH state, predicted dict) of the J2-invariant correction (module doc)."""
    x = np.asarray(x_lvlh, float)
    dv, info = solve_min_norm(chief, x, conditions, rate)
    after = x.copy()
    after[3:] += dv
    return after, predicted(chief, x, after, conditions, info, rate)


def correct(chief: Chief, x_lvlh, conditions: str = "both") -> tuple[np.ndarray, dict]:
    """The registry's entries (formopt.corrections: ``j2_invariant`` = both conditions,
    ``j2_drift_free`` = ``conditions="along_track"``): (corrected state, predicted); raises
    J2InvariantError (the registry turns it into CorrectionError naming the method)."""
    try:
        return j2_invariant_correct(chief, x_lvlh, conditions)
    except np.linalg.LinAlgError as exc:
        raise J2InvariantError(f"singular Newton step ({exc})") from None


__all__ = ["correct", "CONDITIONS", "J2InvariantError", "rate_differences", "solve_min_norm", "predicted", "j2_invariant_correct",
           "orbit_unit", "along_track_scale"]
