"""The box references of keeping (``requirement.reference``) and the curves they define.

- :class:`Reference`: one deputy's box reference, a coasting LVLH state (given, target or the
  warm start's corrected state) or a curve t_s -> positions (the nominal);
- ``nominal_reference``: the deputy's geometry as the periodic curve it defines (HCW, Ginn Eq.
  4.15, or Tschauner-Hempel, Sengupta Eq. 16-22) at the chief's J2 rate;
- ``reference_curve``: any reference as a function of absolute time (a coasting state flown once
  in truth and Hermite-interpolated): what the receding-horizon planner keeps to from every epoch;
- ``reference_curve_from_document`` / ``curve_from_document``: the same curves rebuilt from a
  stored result (formopt verify);
- ``box_error_envelope``: per chief orbit, the largest error per axis of a flight (the figures);
- ``scp_flow``: which flow the long-keeping engine linearizes for a design.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..flight import chief_latitude_rate
from ..problem import Problem

AXES = ("radial", "along_track", "cross_track")
COAST_SAMPLES_PER_ORBIT = 200  # a coasting reference flown once and Hermite-interpolated (reference_curve)


def hcw_periodic_curve(x0, n: float, omega: float, t) -> np.ndarray:
    """Positions (N, 3) of the periodic HCW relative orbit through the LVLH state x0 (Ginn Eq.
    4.15 with the geometry of its inverse, formopt.corrections.hcw.hcw_geometry, at the chief
    mean motion n), run at the angular rate ``omega`` instead of n, without the drift term:
    x = A cos(omega t + alpha), y = -2 A sin(omega t + alpha) + y_off, z = B cos(omega t + beta)."""
    from ..corrections.hcw import hcw_geometry

    g = hcw_geometry(np.asarray(x0, float), n)
    t = np.asarray(t, float)
    a = omega * t + g.alpha_rad
    b = omega * t + g.beta_rad
    return np.column_stack([g.A_km * np.cos(a), -2.0 * g.A_km * np.sin(a) + g.y_off_km, g.B_km * np.cos(b)])


def th_periodic_curve(th_params, rho0: float, chief, n_anom: float, t) -> np.ndarray:
    """Positions (N, 3) of the periodic Tschauner-Hempel relative orbit of ``th_params`` (rho1,
    rho2, rho3, alpha, beta; Sengupta Eq. 16-22 via formopt.corrections.th.th_periodic_state,
    LVLH by formopt.frames.th_to_lvlh) at the chief true anomaly f(t) of a Kepler orbit whose
    mean anomaly advances at ``n_anom`` (the anomalistic mean motion in J2 truth)."""
    from ..corrections.th import th_periodic_state
    from ..elements import M_from_f, f_from_M
    from ..frames import th_to_lvlh

    el = chief.elements
    M0 = M_from_f(el.f, el.e)
    out = []
    for tk in np.asarray(t, float):
        f = f_from_M(M0 + n_anom * tk, el.e)
        s = th_periodic_state(tuple(th_params), f, el.e)
        out.append(th_to_lvlh(s, f, el.e, chief.n, rho0)[:3])
    return np.array(out).reshape(-1, 3)


# =========================================================================== the long-horizon engine
REFERENCE_SAMPLES_PER_ORBIT = 20  # result.json reference_lvlh


class Reference:
    """The box reference of one deputy: ``kind`` (nominal | given | target | corrected),
    ``state`` (a coasting LVLH state at the epoch, flown in the model / in truth) or ``curve``
    (t_s -> positions (N, 3): the nominal), and what it is (``describe``)."""

    def __init__(self, kind: str, state=None, curve=None, info: Optional[dict] = None):
        self.kind, self.state, self.curve, self.info = kind, state, curve, dict(info or {})

    def model_positions(self, scp) -> np.ndarray:
        """At the engine's sample times: the curve, or the state coasted through its segments."""
        if self.curve is not None:
            return self.curve(scp.sample_times_s())
        return scp.coast_reference(self.state)

    def node_states(self, scp) -> np.ndarray:
        """LVLH states (K, 6) at the impulse times: the curve and its central-difference rate
        (h = 1 s), or the coasting state's nodes in the model."""
        t = np.array([scp.maps.t_of_s(scp.s0 + x * scp.Ts) for x in scp.times])
        if self.curve is not None:
            h = 1.0
            return np.hstack([self.curve(t), (self.curve(t + h) - self.curve(t - h)) / (2 * h)])
        scp.set_truth_steps(self.state)
        scp._cnodes = scp._chief_nodes()
        return scp.forward(self.state, np.zeros((scp.K, 3)))

    def for_truth(self):
        """What the truth check flies against (FlightContext.reference)."""
        return self.curve if self.curve is not None else self.state


def nominal_reference(problem: Problem, deputy, span_s: float, rate: Optional[float] = None) -> Reference:
    """The deputy's geometry as the periodic curve it defines (module docstring of docs/schema.md):
    TH-given deputies (th_geometry): the periodic Tschauner-Hempel orbit at the chief's Kepler
    true anomaly advancing at its anomalistic mean motion in J2 truth (formopt.periods); every
    other deputy: the periodic part of its HCW orbit (Ginn Eq. 4.15) at the chief's mean
    argument-of-latitude rate in J2 truth (one relative orbit per draconitic period: the
    radial / along-track and cross-track motion keep their phases, so parallel e/i vectors stay
    parallel)."""
    chief = problem.chief
    if deputy.th_params is not None and deputy.rho0_km:
        from ..periods import orbit_period

        Ta = orbit_period(chief, True)
        na = 2.0 * np.pi / Ta
        params = tuple(deputy.th_params)
        return Reference("nominal", curve=lambda t: th_periodic_curve(params, deputy.rho0_km, chief, na, t),
                         info={"curve": "periodic Tschauner-Hempel orbit (Sengupta Eq. 16-22) at the chief's Kepler true "
                                        "anomaly", "rate_rad_s": na, "rate_is": "anomalistic mean motion in J2 truth",
                               "period_s": Ta, "th_params": [float(v) for v in params], "rho0_km": float(deputy.rho0_km)})
    w = chief_latitude_rate(chief, span_s) if rate is None else float(rate)
    x0 = np.asarray(deputy.lvlh, float)
    n = chief.n
    return Reference("nominal", curve=lambda t: hcw_periodic_curve(x0, n, w, t),
                     info={"curve": "periodic part of the HCW orbit through the given state (Ginn Eq. 4.15)",
                           "rate_rad_s": w, "rate_is": "the chief's mean argument-of-latitude rate in J2 truth (draconitic)",
                           "period_s": 2.0 * np.pi / w, "through_lvlh": x0.tolist(), "hcw_mean_motion_rad_s": n})


def reference_curve_from_document(dep: dict, chief):
    """The nominal reference curve of a stored deputy block (result.json ``reference_lvlh`` of
    kind nominal: its rate and the curve's own parameters), t_s -> positions (N, 3), or None for
    a coasting reference (then ``analytical.reference_lvlh`` is the state). For ``formopt verify``."""
    ref = dep.get("reference_lvlh")
    if not isinstance(ref, dict) or ref.get("kind") != "nominal":
        return None
    w = float(ref["rate_rad_s"])
    if "th_params" in ref:
        params, rho0 = tuple(ref["th_params"]), float(ref["rho0_km"])
        return lambda t: th_periodic_curve(params, rho0, chief, w, t)
    x0, n = np.asarray(ref["through_lvlh"], float), float(ref["hcw_mean_motion_rad_s"])
    return lambda t: hcw_periodic_curve(x0, n, w, t)


def deputy_reference(problem: Problem, spec, deputy, analytical_design, target) -> Reference:
    """requirement.reference: nominal | given | target; unset: the target, else the given state
    corrected by the warm start (the full NLP's rule)."""
    kind = spec.requirement.reference
    if kind == "nominal":
        return nominal_reference(problem, deputy, spec.horizon_orbits * problem.chief.period)
    if kind == "given":
        return Reference("given", state=np.asarray(deputy.lvlh, float), info={"curve": "the given state coasting"})
    if kind == "target":
        return Reference("target", state=np.asarray(target, float), info={"curve": "design.target coasting"})
    st = np.asarray(analytical_design.reference, float)
    return Reference("target" if target is not None else "corrected", state=st,
                     info={"curve": analytical_design.extra.get("reference_is", "")})


def size_of(reference_positions: np.ndarray, sample_t: np.ndarray, T: float) -> float:
    """A deputy's relative-orbit size: the largest |r_ref| over the reference's first orbit."""
    sel = sample_t <= sample_t[0] + T * (1 + 1e-9)
    return float(np.max(np.linalg.norm(reference_positions[sel], axis=1)))


def reference_curve(problem: Problem, ref, span_s: float):
    """t_s -> LVLH positions (N, 3) of the box reference (:class:`Reference`): the
    nominal curve itself, or the coasting state flown once in truth over ``span_s`` (+ one orbit)
    at COAST_SAMPLES_PER_ORBIT samples per orbit and interpolated by cubic Hermite splines
    on its LVLH positions and velocities (error ~ (n h)^4 / 384 of the orbit size: 4e-8 of it)."""
    if ref.curve is not None:
        return ref.curve
    from scipy.interpolate import CubicHermiteSpline

    from ..flight import fly

    chief = problem.chief
    fl = fly("truth", chief, ref.state, [], span_s + chief.period, tail_orbits=1,
             samples_per_orbit=COAST_SAMPLES_PER_ORBIT, rate=problem.frame_rate)
    t, keep = np.unique(fl.t, return_index=True)
    sp = CubicHermiteSpline(t, fl.lvlh[keep, :3], fl.lvlh[keep, 3:], axis=0)
    return lambda tt: sp(np.asarray(tt, float))


def curve_from_document(dep: dict, problem, span_s: float):
    """The reference curve (in absolute time) of a stored receding deputy (``reference_lvlh``: the nominal curve's
    parameters, or ``coast_lvlh`` the coasting state, flown and interpolated as in the solve)."""
    ref = dep.get("reference_lvlh") or {}
    if ref.get("kind") == "nominal":
        return reference_curve_from_document(dep, problem.chief)
    if "coast_lvlh" not in ref:
        raise ValueError("reference_lvlh.coast_lvlh: missing (the coasting reference state)")
    return reference_curve(problem, Reference(str(ref.get("kind")), state=np.asarray(ref["coast_lvlh"], float)), span_s)


def box_error_envelope(t: np.ndarray, dev: np.ndarray, T: float) -> dict:
    """Per chief orbit, the largest |r - r_ref| per axis (km) of a flight: {t_orbits (the orbit's
    start), radial_km, along_track_km, cross_track_km} (the box-error figure's data)."""
    k = np.floor(t / T + 1e-9).astype(int)
    out = {"t_orbits": [], "radial_km": [], "along_track_km": [], "cross_track_km": []}
    for j in np.unique(k):
        m = np.max(np.abs(dev[k == j]), axis=0)
        out["t_orbits"].append(float(j))
        for a, v in zip(AXES, m):
            out[f"{a}_km"].append(float(v))
    return out


def scp_flow(spec, maps) -> str:
    """The flow the scp engine linearizes: in the truth model with a box, the truth flight's own
    arc map (formopt.flight.coast_rows: the compiled order-10 propagator, values exact to its
    error control; Jacobians from the RK4 segments), so that the plan flown in truth is the plan
    designed (measured: RK4 at 200 steps/orbit is 1.1e-7 km off per half-orbit arc of the helix,
    and open loop over 60 days that took the truth box errors to 8 m radial / 40 m along-track
    for a 5 m / 30 m box); else the RK4 segments (the full NLP's discrete map)."""
    return "truth" if maps.layout == "eci_pair" and spec.requirement.type == "box" else "rk4"


__all__ = ["AXES", "REFERENCE_SAMPLES_PER_ORBIT", "COAST_SAMPLES_PER_ORBIT", "Reference", "hcw_periodic_curve", "th_periodic_curve",
           "nominal_reference", "reference_curve_from_document", "deputy_reference", "size_of", "reference_curve",
           "curve_from_document", "box_error_envelope", "scp_flow"]
