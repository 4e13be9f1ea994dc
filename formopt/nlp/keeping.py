"""Impulsive transcription shared by formation keeping and reconfiguration NLPs.

A deputy starts from its given LVLH state at the epoch and applies K impulses dv_k (km/s,
components along the chief's LVLH axes; the position is unchanged by an impulse, so the
rotating-frame relative velocity jumps by the same vector) at times t_1 <= ... <= t_K inside
the horizon [0, H chief orbits]: fixed (``times_orbits``) or decision variables
(``free_times``, ordered, inside [t_min, t_max]). Between impulses the model is propagated by
fixed-step RK4 segment maps (:mod:`formopt.nlp.segments`): ``steps_per_orbit`` steps
per orbit for fixed segment lengths; for free times every variable segment gets the steps of
the longest it can be (so its step is never coarser than the fixed-time grid).

Objective: total Δv = sum_k ||dv_k|| written smoothly with epigraph variables sigma_k >= 0,
minimise sum_k sigma_k subject to (default, ``epigraph="sqrt"``)
sigma_k - sqrt(dv_k.dv_k + eps^2) + eps >= 0, eps = 1e-8 n L: a concave constraint function
(convex feasible set), exact at dv_k = 0 and within eps of ||dv_k|| elsewhere. The alternative
``epigraph="square"``, sigma_k^2 - dv_k.dv_k >= 0, describes the same set with a non-concave
function; measured on the 10-orbit truth keeping problem it needed 11-205 iterations depending
on the start and stopped at totals up to 0.004 % above the sqrt form's, which took 5-20
iterations from every start (notes/optimization.md). The reported Δv is always
sum_k ||dv_k|| of the returned impulses. An optional per-impulse bound ``max_dv_kms`` is the
upper bound of sigma_k. A tiny eps makes the curvature 1/eps where an optimal impulse is zero
(measured: 500+ iterations for a 4-impulse HCW case whose last impulse vanishes), so eps is an
NLP parameter and the solve has two stages: eps1 = 1e-3 of the warm start's total Δv, then
eps2 = 1e-7 of stage 1's total from stage 1's point, with the impulses below 1 % of the total
held at zero as long as their bound multipliers satisfy the primer-vector condition
|lambda| <= 1 (then a zero impulse is optimal for the non-smooth problem; otherwise it is freed
and the stage repeated). Same 4-impulse case: 40 iterations, exact zero impulse.

Requirements after the last impulse (keeping) or at the end (reconfiguration):

- ``energy_match`` (Keplerian models): deputy minus chief Keplerian energy = 0 right after the
  last impulse (book Eq. 4.37, exact two-body energies of the model's chief and deputy).
- ``no_drift``: zero least-squares slope of the per-orbit time means of y over the
  ``drift_orbits`` whole orbits that follow the last impulse (the along-track secular drift in
  the model, the estimator of :func:`formopt.metrics.along_track_drift`; the window may reach
  past the horizon when the last impulse is late: a slope needs two orbits). The window's
  orbit is :func:`formopt.nlp.shooting.orbit_s` (perigee to perigee in truth for an eccentric
  J2 chief, the unit of the truth check), a parameter of the NLP (``Td``); the horizon and the
  impulse times stay in osculating chief periods at the epoch (``ModelMaps.s_per_orbit``).
- ``box``: |r(t_j) - r_ref(t_j)| <= tolerance_km (a number: the 3-D distance; three numbers:
  per axis radial, along-track, cross-track, linear rows) at ``samples_per_orbit`` uniform samples of
  [t_keep, H], r_ref the reference relative orbit propagated in the model from the epoch and
  t_keep the last impulse time (fixed times) or ``from_orbits`` (required with free times; the
  impulses must come before it). Written as squared distances <= tol^2.
- ``reconfiguration``: the LVLH state at the end of the horizon equals the target relative
  orbit propagated in the model (6 equations).

Transcription ``single`` chains the segments; ``multiple`` adds the LVLH state before each
impulse as unknowns with continuity constraints (fixed times only: the chief's part of truth /
nonlinear states at the nodes is then the numeric RK4 chief state there, computed per chief and
passed as a parameter).

Scaling: positions by L (formation size), velocities and Δv by n L, energies by n^2 a L.

Build once, solve many: the chief (ModelMaps.cp_sym: model parameters, the chief's state at the
epoch, e, n, a, period, ...) and L are NLP parameters, so the impulse times and horizons (in
chief orbits), the scaling and the requirement are written once per structure (model, frame
rate, Keplerian or not, horizon, impulse plan, requirement, steps, transcription, ...). The
bounds that depend on them (max_dv / (n L), (tolerance / L)^2, (min separation / L)^2) are
recomputed by :meth:`ImpulsiveNLP.bind`; :func:`impulsive_solver` caches on the structure and
binds the cached NLP to the caller's chief and L.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence

import casadi as ca
import numpy as np

from .ipopt import DEFAULT_SOLVER, NLPSolver, SolveResult, cached_solver, load_solver_config
from .lvlh_sx import ModelMaps
from . import taylor
from .dynamics import SegmentDynamics, TaylorDynamics
from .segments import propagate_numeric
from .shooting import DEFAULT_STEPS, Flow, lsq_slope, numeric, orbit_s, quadrature_means, scales, structural_key

REQUIREMENTS = ("energy_match", "no_drift", "box")
EPIGRAPHS = ("sqrt", "square")
EPIGRAPH_EPS = 1e-8  # smoothing of the sqrt epigraph, in units of n L (bias <= EPIGRAPH_EPS n L per impulse)


@dataclass
class Requirement:
    type: str                      # energy_match | no_drift | box | reconfiguration
    tolerance_km: object = 0.0     # box: a number (3-D distance) or (radial, along-track, cross-track) per axis
    reference: Optional[str] = None  # box: nominal | given | target (None: target, else the corrected given state)
    size_fraction: Optional[float] = None  # box (scp engine): per-axis tolerance = this fraction of each deputy's size
    samples_per_orbit: int = 20    # box samples
    from_orbits: Optional[float] = None  # box: keep from this time (required with free times)
    drift_orbits: Optional[int] = None   # no_drift window (default max(2, whole orbits left))


@dataclass
class ImpulsePlan:
    count: int
    times_orbits: Optional[list] = None
    free_times: bool = False
    window_orbits: Optional[tuple] = None  # (t_min, t_max) for free times, default (0, horizon)
    min_gap_orbits: float = 0.0
    every_orbits: Optional[float] = None   # periodic schedule (times_orbits filled in: offset, offset + every, ... < horizon)
    offset_orbits: float = 0.0
    unit: str = "osculating"               # periodic schedule given in osculating or draconitic periods (converted)
    every_given: Optional[float] = None    # every_orbits as given, in its unit


@dataclass
class ImpulsiveOutcome:
    """Optimized impulses for one deputy and what the model says about them."""

    times_s: np.ndarray            # (K,) s from the epoch
    s_values: np.ndarray           # (K,) model independent variable at the impulses
    dv_kms: np.ndarray             # (K, 3) LVLH
    total_dv_kms: float
    solve: SolveResult
    model_residual: dict = field(default_factory=dict)
    formulation: str = ""


def _vecs(w, K):
    return [w[3 * k : 3 * k + 3] for k in range(K)]


class DeputyTranscription:
    """Symbolic pieces of the impulsive problem for one deputy (used alone or stacked for a
    joint multi-deputy NLP). See the module docstring for the formulation.

    The chief enters only through the chief-parameter vector ``cp_sym`` (default
    ``maps.cp_sym``), the scale L through ``L_sym`` and, for multiple shooting in truth /
    nonlinear, the chief's part of the state at the impulses through ``chief_imp_sym``
    (n_part x K); pass shared symbols to stack several deputies. :meth:`bind` sets the numbers
    for one chief (bounds, scales, grids, :meth:`chief_parameters`)."""

    def __init__(self, maps: ModelMaps, kind: str, horizon_orbits: float, plan: ImpulsePlan,
                 requirement: Requirement, steps_per_orbit: int, length_km: float, transcription: str = "single",
                 max_dv_kms: Optional[float] = None, separation_samples_per_orbit: int = 0, tag: str = "d",
                 epigraph: str = "sqrt", eps_sym=None, cp_sym=None, L_sym=None, chief_imp_sym=None, Td_sym=None,
                 derivatives: str = "casadi"):
        self.eps_sym = eps_sym
        self.maps, self.kind, self.H, self.plan, self.req = maps, kind, float(horizon_orbits), plan, requirement
        self.build_maps = maps
        self.spo = int(steps_per_orbit)
        self.L = float(length_km)
        self.K = int(plan.count)
        self.transcription = transcription
        self.max_dv = max_dv_kms
        self.tag = tag
        if epigraph not in EPIGRAPHS:
            raise ValueError(f"epigraph must be one of {EPIGRAPHS}, got {epigraph!r}")
        self.epigraph = epigraph
        if transcription == "multiple" and plan.free_times:
            raise ValueError("multiple shooting of impulsive problems needs fixed impulse times")
        self.cp_sym = maps.cp_sym if cp_sym is None else cp_sym
        self.L_sym = ca.MX.sym("L") if L_sym is None else L_sym
        self.Td_sym = ca.MX.sym("Td") if Td_sym is None else Td_sym  # drift-window orbit (orbit_s)
        self.n_chief_imp = maps.n_part * self.K if (transcription == "multiple" and maps.has_chief_part) else 0
        if self.n_chief_imp and chief_imp_sym is None:
            chief_imp_sym = ca.MX.sym("chief_imp", maps.n_part, self.K)
        self.chief_imp_sym = chief_imp_sym if self.n_chief_imp else None
        self.flow = Flow(maps)
        self.sep_spo = int(separation_samples_per_orbit)
        self._syms: dict = {}
        self.derivatives = derivatives
        self._build(self.dynamics(0 if derivatives == "taylor" else None))
        self.bind(maps, self.L)

    # ---------------------------------------------------------------- helpers
    def _n_steps(self, length_orbits: float) -> int:
        return max(2, int(math.ceil(self.spo * length_orbits - 1e-9)))

    def _sym(self, name: str, rows: int, cols: int = 1) -> ca.MX:
        """The MX symbol ``name`` of this deputy, the same one in every build (the CasADi and the
        Taylor expressions of one NLP share their decisions and parameters)."""
        if name not in self._syms:
            self._syms[name] = ca.MX.sym(f"{name}_{self.tag}", rows, cols)
        return self._syms[name]

    def dynamics(self, order: Optional[int], zbar=None):
        """The state algebra of a build (formopt.nlp.dynamics): CasADi's segment maps (order
        None) or a Taylor chain of that order in the impulses about ``zbar`` (this deputy's
        slice of the decisions; order 0: the plain compiled map)."""
        c = self.maps.chief_values(self.cp_sym)
        w_dv = self._sym("dv", 3 * self.K)
        if order is None:
            return SegmentDynamics(self.maps, c.p, self.cp_sym, w_dv)
        return TaylorDynamics(self.maps, c.p, self.cp_sym, w_dv, w_dv if zbar is None else zbar, order)

    def taylor_expressions(self, order: int, zbar) -> tuple:
        """(f, g, separation nodes, kernel-output symbols, their values) of this deputy written
        with the Taylor polynomials of ``order`` about ``zbar`` (the auxiliary NLPs of
        formopt.nlp.taylor); the transcription's own attributes are left as they are."""
        dyn = self.dynamics(order, zbar)
        f, g, sep = self._build(dyn, main=False)
        return f, g, sep, dyn.k_syms, dyn.k_vals

    def _lvlh(self, X, s, par=None):
        """Deputy LVLH state of model state X at s (par: chief parameters, default the bound chief)."""
        return self.flow.lvlh(X, s, self._cp_dm if par is None else par)

    # ---------------------------------------------------------------- build
    def _build(self, dyn, main: bool = True):
        """Write the NLP pieces with the state algebra ``dyn``; ``main``: set this transcription's
        attributes (else return (f, g, separation nodes) only)."""
        maps, K, plan, req = self.maps, self.K, self.plan, self.req
        cp, Lsym = self.cp_sym, self.L_sym
        c = maps.chief_values(cp)
        sc = scales(maps, Lsym, cp)
        vs = Lsym * c.n
        Ts, s0 = c.Ts, c.s0
        s_end = s0 + self.H * Ts
        xg = self._sym("xg", 6)
        w_dv = self._sym("dv", 3 * K)
        w_sig = self._sym("sig", K)
        pars = [xg]
        variables = [w_dv, w_sig]
        lbx = [-np.inf] * (3 * K) + [0.0] * K
        ubx = [np.inf] * (3 * K) + [np.inf] * K  # sigma <= max_dv / (n L): set by bind()
        self._sig_slice = slice(3 * K, 4 * K)
        g, lbg, ubg = [], [], []
        self._box_rows = []
        self._box_axis_rows = []
        tau = None
        if plan.free_times:
            tau = self._sym("tau", K)
            variables.append(tau)
            t_min, t_max = plan.window_orbits or (0.0, self.H)
            lbx += [t_min] * K
            ubx += [t_max] * K
            for k in range(K - 1):
                g.append(tau[k + 1] - tau[k])
                lbg.append(plan.min_gap_orbits)
                ubg.append(np.inf)
            s_imp = [s0 + Ts * tau[k] for k in range(K)]
            self.window = (t_min, t_max)
        else:
            times = list(plan.times_orbits)
            s_imp = [s0 + Ts * t for t in times]
        dvs = [v * vs for v in _vecs(w_dv, K)]
        # epigraph of |dv_k| (scaled units)
        eps = self.eps_sym if self.eps_sym is not None else EPIGRAPH_EPS
        for k in range(K):
            d = _vecs(w_dv, K)[k]
            if self.epigraph == "square":
                g.append(w_sig[k] ** 2 - ca.dot(d, d))
            else:
                g.append(w_sig[k] - ca.sqrt(ca.dot(d, d) + eps**2) + eps)
            lbg.append(0.0)
            ubg.append(np.inf)
        f = ca.sum1(w_sig)
        # trajectory
        X = dyn.start(lambda zz: maps.to_model(xg, s0, par=cp))
        s_prev = s0
        t_prev = 0.0  # orbits (structural)
        self._dyn = dyn
        sep_nodes = self._sep_build = []  # (time in orbits, position expr) for joint separation constraints
        node_vars = []
        for k in range(K):
            if plan.free_times:
                n = self._n_steps(self.window[1] if k == 0 else self.window[1] - self.window[0])
                X, _ = dyn.segment(X, s_prev, s_imp[k] - s_prev, n)
            else:
                length = plan.times_orbits[k] - t_prev
                if length > 1e-12:
                    n = self._n_steps(length)
                    X, samples = dyn.segment(X, s_prev, s_imp[k] - s_prev, n, self._sep_every(n, length))
                    self._collect_sep(samples, n, length, t_prev)
            if self.transcription == "multiple" and (k > 0 or plan.times_orbits[0] > 0):
                # node: the LVLH state before impulse k as an unknown + continuity
                xi = self._sym(f"xi{k}", 6)
                node_vars.append(xi)
                variables.append(xi)
                lbx += [-np.inf] * 6
                ubx += [np.inf] * 6
                Lend = dyn.lvlh(X, s_imp[k])
                g.append(Lend / sc - xi)
                lbg += [0.0] * 6
                ubg += [0.0] * 6
                cpk = self.chief_imp_sym[:, k] if self.n_chief_imp else None
                X = maps.to_model(xi * sc, s_imp[k], cpk, par=cp)
            X = dyn.jump(X, lambda XX, zz, k=k: maps.apply_dv(XX, _vecs(zz, K)[k] * vs, s_imp[k], par=cp))
            s_prev = s_imp[k]
            if not plan.free_times:
                t_prev = plan.times_orbits[k]
        X_last, s_last = X, s_prev
        # requirement
        params_extra = []
        if self.kind == "reconfiguration":
            xT = self._sym("xT", 6)  # target LVLH state at the end of the horizon
            params_extra.append(xT)
            Xend = self._propagate_to_end(X_last, s_last, t_prev, s_end)
            g.append((dyn.lvlh(Xend, s_end) - xT) / sc)
            lbg += [0.0] * 6
            ubg += [0.0] * 6
            self.formulation = "end state = target relative orbit propagated in the model (6 equations)"
        elif req.type == "energy_match":
            dE = maps.energy_difference(dyn.state(X_last), s_last, par=cp)
            if dE is None:
                raise ValueError(f"energy_match needs a Keplerian model, got {maps.name}")
            Escale = c.n**2 * c.a * Lsym
            g.append(dE / Escale)
            lbg.append(0.0)
            ubg.append(0.0)
            self.formulation = "deputy Keplerian energy = chief's after the last impulse (book Eq. 4.37)"
        elif req.type == "no_drift":
            M = self.drift_orbits()
            Q = dyn.chain_q(X_last, s_last, self.Td_sym, self.spo, M)
            g.append(lsq_slope(quadrature_means(Q, 1, M, 1)) / Lsym)
            lbg.append(0.0)
            ubg.append(0.0)
            self.formulation = f"zero slope of the per-orbit mean of y over {M} orbits after the last impulse"
        elif req.type == "box":
            t_keep = self.keep_from()
            if plan.free_times:
                n = self._n_steps(max(t_keep - self.window[0], 1e-3))
                Xk, _ = dyn.segment(X_last, s_last, s0 + t_keep * Ts - s_last, n)
            else:
                Xk = X_last
            span = self.H - t_keep
            nsamp = max(1, int(math.ceil(req.samples_per_orbit * span - 1e-9)))
            q = max(1, int(math.ceil(self.spo * span / nsamp - 1e-9)))
            n = nsamp * q
            s_keep = s0 + t_keep * Ts
            idx = list(range(0, n + 1, q))
            Lf = dyn.chain_l(Xk, s_keep, span * Ts / nsamp, q, nsamp)
            Ls = ca.horzcat(dyn.lvlh(Xk, s_keep), Lf)
            rref = self._sym("rref", 3, len(idx))
            params_extra.append(ca.vec(rref))
            self._box_grid = (t_keep, span, n, idx)
            d = Ls[0:3, :] - rref
            if np.ndim(req.tolerance_km) == 1:  # per axis (radial, along-track, cross-track): linear rows
                for j in range(len(idx)):
                    for i in range(3):  # scaled by the tolerance: Ipopt's bound relaxation is then relative to it
                        self._box_axis_rows.append((len(lbg), i))
                        g.append(d[i, j] / float(req.tolerance_km[i]))
                        lbg.append(-1.0)
                        ubg.append(1.0)
                tol_txt = "(" + ", ".join(f"{t:g}" for t in req.tolerance_km) + ") km per axis"
                self.formulation = (f"|r - r_ref| per axis (radial, along-track, cross-track) <= {tol_txt} at "
                                    f"{len(idx)} samples of [{t_keep:g}, {self.H:g}] orbits")
            else:
                for j in range(len(idx)):
                    # |d|^2 / tol^2 <= 1 (scaled by the tolerance: Ipopt relaxes bounds by 1e-8 of
                    # max(1, |bound|); with the old (tol / L)^2 bound that was 3e-5 of tol)
                    self._box_rows.append(len(lbg))
                    g.append(ca.sumsqr(d[:, j]) / float(req.tolerance_km) ** 2)
                    lbg.append(-np.inf)
                    ubg.append(1.0)
                self.formulation = (f"|r - r_ref| <= {req.tolerance_km:g} km at {len(idx)} samples of "
                                    f"[{t_keep:g}, {self.H:g}] orbits")
        else:
            raise ValueError(f"unknown requirement {req.type!r}")
        gg = ca.vertcat(*g) if g else ca.MX(0, 1)
        if not main:
            return f, gg, sep_nodes
        self.node_vars = node_vars
        self.sep_nodes = sep_nodes
        self.x_vars = ca.vertcat(*variables)
        self.p_vars = ca.vertcat(*pars, *params_extra)
        self.f = f
        self.g = gg
        self._lbx0, self._ubx0 = np.array(lbx, float), np.array(ubx, float)
        self._lbg0, self._ubg0 = np.array(lbg, float), np.array(ubg, float)
        self.tau = tau
        self.s_imp_expr = ca.vertcat(*[ca.MX(s) if not isinstance(s, ca.MX) else s for s in s_imp])
        self.dv_expr = ca.horzcat(*dvs).T

    # ---------------------------------------------------------------- chief binding
    def bind(self, maps: ModelMaps, length_km: Optional[float] = None) -> "DeputyTranscription":
        """Use these symbolic pieces for ``maps``' chief (same model structure) and scale
        ``length_km`` (default: keep L): numeric scales, grids and bounds. Returns self."""
        maps.require_compatible(self.build_maps, "impulsive NLP")
        self.maps = maps
        self.flow.maps = maps
        if length_km is not None:
            self.L = float(length_km)
        self.sc = scales(maps, self.L)
        self.vs = self.L * maps.n
        self.Ts = maps.s_per_orbit()
        self.Td = orbit_s(maps)
        self.s0 = maps.s0
        self.s_end = self.s0 + self.H * self.Ts
        self._cp_dm = ca.DM(maps.cp_values())
        self.lbx, self.ubx = self._lbx0.copy(), self._ubx0.copy()
        self.ubx[self._sig_slice] = (self.max_dv / self.vs) if self.max_dv else np.inf
        self.lbg, self.ubg = self._lbg0.copy(), self._ubg0.copy()
        if self._box_rows or self._box_axis_rows:
            t_keep, span, n, idx = self._box_grid
            s_keep = self.s0 + t_keep * self.Ts
            self.box_s = (s_keep + span * self.Ts * (np.arange(n + 1) / n))[idx]
        self._chief_imp = np.concatenate(self._chief_at_impulses()) if self.n_chief_imp else np.zeros(0)
        return self

    def chief_parameters(self) -> np.ndarray:
        """Numbers of the shared parameter block [cp_sym | L_sym | Td_sym | chief_imp_sym] for the bound chief."""
        return np.concatenate([self.maps.cp_values(), [self.L, self.Td], self._chief_imp])

    def chief_parameter_symbols(self) -> ca.MX:
        """The shared parameter block [cp_sym | L_sym | Td_sym | vec(chief_imp_sym)] (symbols)."""
        return ca.vertcat(self.cp_sym, self.L_sym, self.Td_sym, *([ca.vec(self.chief_imp_sym)] if self.n_chief_imp else []))

    def drift_orbits(self) -> int:
        if self.req.drift_orbits:
            return int(self.req.drift_orbits)
        if self.plan.free_times:
            return 2
        rest = self.H - max(self.plan.times_orbits)
        return max(2, int(math.floor(rest + 1e-9)))

    def keep_from(self) -> float:
        if self.req.from_orbits is not None:
            return float(self.req.from_orbits)
        if self.plan.free_times:
            raise ValueError("box with free_times needs requirement.from_orbits")
        return float(max(self.plan.times_orbits))

    def _propagate_to_end(self, X, s_last, t_last_orbits, s_end):
        dyn = self._dyn
        if self.plan.free_times:
            n = self._n_steps(self.H - self.window[0])
            Xe, _ = dyn.segment(X, s_last, s_end - s_last, n)
            return Xe
        length = self.H - t_last_orbits
        if length <= 1e-12:
            return X
        n = self._n_steps(length)
        Xe, samples = dyn.segment(X, s_last, s_end - s_last, n, self._sep_every(n, length))
        self._collect_sep(samples, n, length, t_last_orbits)
        return Xe

    def _sep_every(self, n: int, length: float) -> Optional[int]:
        """Steps between separation samples of an n-step segment (None: no sampling)."""
        if not self.sep_spo:
            return None
        return max(1, int(round(n / max(1, self.sep_spo * length))))

    def _collect_sep(self, samples, n, length, t_a_orbits):
        for j, L in samples:  # into the list of the build in progress
            self._sep_build.append((t_a_orbits + length * j / n, L[0:3]))

    def _chief_at_impulses(self):
        """Numeric chief part at each fixed impulse time (truth, nonlinear) of the bound chief,
        from the same RK4 segments as the NLP, so that LVLH nodes are consistent."""
        maps = self.maps
        if not maps.has_chief_part:
            return None
        X = numeric(maps.to_model(ca.DM.zeros(6), self.s0))
        out = []
        s_prev, t_prev = self.s0, 0.0
        for t in self.plan.times_orbits:
            s = self.s0 + t * self.Ts
            length = t - t_prev  # orbits, as in the NLP's segments
            t_prev = t
            if length > 1e-12:
                X = propagate_numeric(maps, X, s_prev, s - s_prev, self._n_steps(length))
            out.append(np.array(maps.chief_split(ca.DM(X))).ravel())
            s_prev = s
        return out

    # ---------------------------------------------------------------- numeric parameters
    def reference_positions(self, x_ref_lvlh) -> np.ndarray:
        """Reference relative orbit (box) at the sample nodes, propagated in the model with the
        same RK4 steps, as the flat parameter block (3 * n_samples)."""
        return self._model_states_at(x_ref_lvlh, self.box_s)[:, :3].T.ravel(order="F")

    def target_at_end(self, x_target_lvlh) -> np.ndarray:
        return self._model_states_at(x_target_lvlh, np.array([self.s_end]))[0]

    def _model_states_at(self, x_lvlh, s_values, full: bool = False) -> np.ndarray:
        """LVLH (or, with full, model) states (m, 6 | nx) of a coasting deputy at increasing
        s_values, from its LVLH state at the epoch, with this transcription's RK4 steps."""
        maps = self.maps
        X = numeric(maps.to_model(ca.DM(np.asarray(x_lvlh, float)), self.s0))
        out = []
        s_prev = self.s0
        for s in s_values:
            length = (s - s_prev) / self.Ts
            if length > 1e-12:
                X = propagate_numeric(maps, X, s_prev, s - s_prev, self._n_steps(length))
            out.append(X.copy() if full else np.array(self._lvlh(X, s)).ravel())
            s_prev = s
        return np.array(out)

    def _model_state_full(self, x_lvlh, s) -> np.ndarray:
        return self._model_states_at(x_lvlh, np.array([s]), full=True)[0]

    def parameters(self, x_given, x_target=None, x_reference=None) -> np.ndarray:
        parts = [np.asarray(x_given, float)]
        if self.kind == "reconfiguration":
            parts.append(self.target_at_end(x_target))
        elif self.req.type == "box":
            parts.append(self.reference_positions(x_reference))
        return np.concatenate(parts)

    def initial_guess(self, x_given, dv_guess: Optional[np.ndarray] = None, times_guess: Optional[Sequence[float]] = None) -> np.ndarray:
        """Scaled warm start: dv_guess (K, 3) km/s, epigraph sigma = |dv| (plus a small margin),
        free times from times_guess (orbits) or spread uniformly; nodes by a forward pass."""
        K = self.K
        dv = np.zeros((K, 3)) if dv_guess is None else np.asarray(dv_guess, float).reshape(K, 3)
        z = (dv / self.vs).ravel()
        sig = np.linalg.norm(dv, axis=1) / self.vs
        sig = np.maximum(sig * (1 + 1e-6), 1e-6)
        w = [z, sig]
        if self.plan.free_times:
            if times_guess is None:
                a, b = self.window
                times_guess = a + (b - a) * (np.arange(K) + 0.5) / K
            w.append(np.asarray(times_guess, float))
        if self.node_vars:
            w.append(self._forward_nodes(x_given, dv))
        return np.concatenate(w)

    def _forward_nodes(self, x_given, dv) -> np.ndarray:
        maps = self.maps
        X = numeric(maps.to_model(ca.DM(np.asarray(x_given, float)), self.s0))
        s_prev, t_prev = self.s0, 0.0
        nodes = []
        for k, t in enumerate(self.plan.times_orbits):
            s = self.s0 + t * self.Ts
            length = t - t_prev  # orbits, as in the NLP's segments
            t_prev = t
            if length > 1e-12:
                X = propagate_numeric(maps, X, s_prev, s - s_prev, self._n_steps(length))
            if k > 0 or self.plan.times_orbits[0] > 0:
                nodes.append(np.array(self._lvlh(X, s)).ravel() / self.sc)
            X = numeric(maps.apply_dv(ca.DM(X), ca.DM(dv[k]), s))
            s_prev = s
        return np.concatenate(nodes) if nodes else np.zeros(0)

    def unpack(self, w) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s values, times in s, dv (K, 3) km/s) from a solution vector of this deputy."""
        K = self.K
        dv = np.asarray(w[: 3 * K], float).reshape(K, 3) * self.vs
        if self.plan.free_times:
            # Ipopt may step outside bounds by its bound relaxation (1e-8 relative): clip
            tau = np.clip(np.asarray(w[4 * K : 5 * K], float), *self.window)
        else:
            tau = np.asarray(self.plan.times_orbits, float)
        s = self.s0 + self.Ts * tau
        t = np.array([self.maps.t_of_s(v) for v in s])
        return s, t, dv


class ImpulsiveNLP:
    """The impulsive NLP for one or several deputies (joint: common separation constraints).

    Built once per structure; :meth:`solve` takes the deputies' given states (and targets /
    references). The chief and the scale L are parameters: parameter vector
    [deputy blocks | eps | chief parameters (ModelMaps.cp_sym) | L | chief part at the impulses
    (truth / nonlinear multiple shooting)]; :meth:`bind` (or ``maps=`` / ``length_km=`` of
    :meth:`solve`) switches to another chief of the same structure without a rebuild."""

    def __init__(self, maps: ModelMaps, kind: str, horizon_orbits: float, plan: ImpulsePlan, requirement: Requirement,
                 steps_per_orbit: Optional[int] = None, length_km: float = 1.0, transcription: str = "single",
                 max_dv_kms: Optional[float] = None, n_deputies: int = 1, min_separation_km: Optional[float] = None,
                 separation_samples_per_orbit: int = 20, solver: str = DEFAULT_SOLVER, epigraph: str = "sqrt"):
        t0 = time.perf_counter()
        spo = int(steps_per_orbit or DEFAULT_STEPS.get(maps.name, 200))
        sep = separation_samples_per_orbit if (n_deputies > 1 and min_separation_km) else 0
        if sep and plan.free_times:
            raise ValueError("joint separation constraints need fixed impulse times")
        self.eps = ca.MX.sym("eps")
        L_sym = ca.MX.sym("L")
        Td_sym = ca.MX.sym("Td")
        cfg = load_solver_config(solver)
        self.derivatives = "taylor" if _taylor_fits(cfg, plan, transcription) else "casadi"
        first = DeputyTranscription(maps, kind, horizon_orbits, plan, requirement, spo, length_km, transcription,
                                    max_dv_kms, sep, tag="d0", epigraph=epigraph, eps_sym=self.eps, L_sym=L_sym,
                                    Td_sym=Td_sym, derivatives=self.derivatives)
        self.parts = [first] + [DeputyTranscription(maps, kind, horizon_orbits, plan, requirement, spo, length_km,
                                                    transcription, max_dv_kms, sep, tag=f"d{i}", epigraph=epigraph,
                                                    eps_sym=self.eps, cp_sym=first.cp_sym, L_sym=L_sym,
                                                    chief_imp_sym=first.chief_imp_sym, Td_sym=Td_sym,
                                                    derivatives=self.derivatives)
                                for i in range(1, n_deputies)]
        self.maps = maps
        self.build_maps = maps
        self.L = float(length_km)
        self.min_sep = min_separation_km
        x = ca.vertcat(*[p.x_vars for p in self.parts])
        pp = ca.vertcat(*[p.p_vars for p in self.parts], self.eps, first.chief_parameter_symbols())
        f = sum(p.f for p in self.parts)
        self.g = ca.vertcat(*[p.g for p in self.parts], *self._separations([p.sep_nodes for p in self.parts], L_sym))
        self.n_sep = int(self.g.numel()) - sum(int(p.g.numel()) for p in self.parts)
        self.sizes = [int(p.x_vars.numel()) for p in self.parts]
        self.epigraph = epigraph
        self.formulation = self.parts[0].formulation
        derivs = None
        if self.derivatives == "taylor":
            zbar = ca.MX.sym("zbar", x.sparsity())
            aux, off = [], 0
            orders = (1, 2) if cfg.ipopt.get("hessian_approximation", "exact") == "exact" else (1,)
            for order in orders:
                fo, go, seps, ks, kvs, off = 0, [], [], [], [], 0
                for p, size in zip(self.parts, self.sizes):
                    fi, gi, si, ki, kvi = p.taylor_expressions(order, zbar[off:off + 3 * p.K])
                    off += size
                    fo, go, seps, ks, kvs = fo + fi, go + [gi], seps + [si], ks + ki, kvs + kvi
                aux.append((ca.vertcat(*ks), ca.vertcat(*kvs), fo, ca.vertcat(*go, *self._separations(seps, L_sym))))
            derivs = taylor.derivative_functions(x, pp, zbar, aux[0], aux[1] if len(aux) > 1 else None,
                                                 f"impulsive_{maps.name}")
        self.solver = NLPSolver(x, f, self.g, p=pp, config=cfg, name=f"impulsive_{maps.name}", derivatives=derivs)
        self._sep_fn = None
        if self.n_sep:
            self._sep_fn = ca.Function("sep", [x, pp], [self.g[-self.n_sep:]])
        self._x, self._p = x, pp
        self.build_s = time.perf_counter() - t0  # transcription of every deputy + nlpsol
        self.bind(maps, self.L)

    @staticmethod
    def _separations(nodes: list, L_sym) -> list:
        """|r_i - r_j|^2 / L^2 at the common separation samples of every pair of deputies."""
        rows = []
        for i in range(len(nodes)):
            for j in range(i + 1, len(nodes)):
                for (sa, ra), (sb, rb) in zip(nodes[i], nodes[j]):
                    assert abs(sa - sb) < 1e-9
                    rows.append(ca.sumsqr(ra - rb) / L_sym**2)
        return rows

    def bind(self, maps: ModelMaps, length_km: Optional[float] = None) -> "ImpulsiveNLP":
        """Use this built NLP for ``maps``' chief (same model structure) and scale ``length_km``
        (default: keep L): bounds, scales and the chief parameter block. Returns self."""
        for p in self.parts:
            p.bind(maps, length_km)
        self.maps = maps
        self.L = self.parts[0].L
        sep_lo = [np.full(self.n_sep, (self.min_sep / self.L) ** 2)] if self.n_sep else []
        self.lbg = np.concatenate([p.lbg for p in self.parts] + sep_lo)
        self.ubg = np.concatenate([p.ubg for p in self.parts] + ([np.full(self.n_sep, np.inf)] if self.n_sep else []))
        self.lbx = np.concatenate([p.lbx for p in self.parts])
        self.ubx = np.concatenate([p.ubx for p in self.parts])
        self._p_chief = self.parts[0].chief_parameters()
        return self

    def _pv(self, pv0, eps: float) -> np.ndarray:
        """Full parameter vector: deputy blocks, eps, chief block of the bound chief."""
        return np.concatenate([pv0, [eps], self._p_chief])

    def _dv_index(self):
        """[(part, impulse k, indices of dv_k (3) and sigma_k in the stacked decision vector)]."""
        out, off = [], 0
        for i, p in enumerate(self.parts):
            for k in range(p.K):
                out.append((i, k, [off + 3 * k + j for j in range(3)], off + 3 * p.K + k))
            off += self.sizes[i]
        return out

    def _solve_smoothed(self, w0, pv0) -> SolveResult:
        """Two-stage solve of the sqrt epigraph (module docstring): eps1 = 1e-3 dv_ref0 (the warm
        start's total scaled Δv, 1e-2 n L if zero), then eps2 = 1e-7 dv_ref1 (stage 1's total)
        from stage 1's point, with the impulses below 1e-2 dv_ref1 fixed at zero as long as their
        bound multipliers satisfy the primer condition |lambda| <= 1 (then a zero impulse is
        optimal for the non-smooth problem; an impulse that violates it is freed again)."""
        idx = self._dv_index()
        ref = sum(float(np.linalg.norm(w0[d])) for _, _, d, _ in idx)
        ref = ref if ref > 1e-9 else 1e-2
        stages = []
        if self.epigraph == "square":
            return self.solver.solve(w0, p=self._pv(pv0, 0.0), lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        res = self.solver.solve(w0, p=self._pv(pv0, 1e-3 * ref), lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        stages.append({"eps": 1e-3 * ref, "status": res.status, "iterations": res.iterations})
        iters, t_wall = res.iterations, res.wall_s
        if not res.success:
            res.stages = stages
            return res
        x1 = res.x.copy()
        ref1 = sum(float(np.linalg.norm(x1[d])) for _, _, d, _ in idx)
        ref = ref1 if ref1 > 1e-9 else ref
        small = [(d, s) for _, _, d, s in idx if np.linalg.norm(x1[d]) < 1e-2 * ref]
        fixed = list(small)
        for attempt in range(4):
            lbx, ubx, w = self.lbx.copy(), self.ubx.copy(), x1.copy()
            for d, s in fixed:
                lbx[d] = ubx[d] = 0.0
                w[d] = 0.0
                lbx[s] = ubx[s] = w[s] = 0.0
            r2 = self.solver.solve(w, p=self._pv(pv0, 1e-7 * ref), lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
            iters += r2.iterations
            t_wall += r2.wall_s
            stages.append({"eps": 1e-7 * ref, "fixed_zero_impulses": len(fixed), "status": r2.status, "iterations": r2.iterations})
            if not r2.success:
                if fixed:
                    fixed = []
                    continue
                break
            # primer check for the impulses held at zero: |lambda_dv| <= 1 (scaled units)
            viol = [(d, s) for d, s in fixed if np.linalg.norm(r2.lam_x[d]) > 1.0 + 1e-6]
            if fixed:
                stages[-1]["max_primer_at_zero_impulses"] = float(max(np.linalg.norm(r2.lam_x[d]) for d, _ in fixed))
            if viol:
                fixed = [f for f in fixed if f not in viol]
                continue
            # impulses that became small only in this stage: hold them at zero too, and re-check
            ref2 = sum(float(np.linalg.norm(r2.x[d])) for _, _, d, _ in idx)
            new = [(d, s) for _, _, d, s in idx if (d, s) not in fixed and np.linalg.norm(r2.x[d]) < 1e-2 * ref2]
            if not new:
                break
            fixed = fixed + new
            x1 = r2.x.copy()
        res = r2  # a stage-2 failure is a failure (its point is kept for debugging)
        res.iterations = iters
        res.wall_s = t_wall
        res.stages = stages
        return res

    def solve(self, x_given: Sequence, dv_guess: Sequence, targets=None, references=None, times_guess=None,
              maps: Optional[ModelMaps] = None, length_km: Optional[float] = None):
        """Solve for the deputies' given states (one per part). ``maps`` / ``length_km``: bind to
        that chief / scale first (default: the bound ones). Returns (outcomes, result, min
        separation km or None)."""
        if maps is not None or length_km is not None:
            self.bind(maps or self.maps, length_km)
        n = len(self.parts)
        targets = targets or [None] * n
        references = references or [None] * n
        times_guess = times_guess or [None] * n
        w0 = np.concatenate([p.initial_guess(x_given[i], dv_guess[i], times_guess[i]) for i, p in enumerate(self.parts)])
        pv0 = np.concatenate([p.parameters(x_given[i], targets[i], references[i]) for i, p in enumerate(self.parts)])
        res = self._solve_smoothed(w0, pv0)
        outs = []
        off = 0
        for i, p in enumerate(self.parts):
            w = res.x[off : off + self.sizes[i]]
            off += self.sizes[i]
            s, t, dv = p.unpack(w)
            outs.append(ImpulsiveOutcome(times_s=t, s_values=s, dv_kms=dv, total_dv_kms=float(np.sum(np.linalg.norm(dv, axis=1))),
                                         solve=res, formulation=p.formulation))
        sep = None
        if self._sep_fn is not None:
            sep = float(np.sqrt(np.min(np.array(self._sep_fn(res.x, self._pv(pv0, 0.0))).ravel())) * self.parts[0].L)
        return outs, res, sep


def _taylor_fits(cfg, plan: ImpulsePlan, transcription: str) -> bool:
    """Whether an impulsive NLP takes its derivatives from formopt.nlp.taylor (solver config
    ``derivatives``, as for shooting): fixed impulse times, single shooting, at most
    taylor.MAX_DIRECTIONS / 3 impulses per deputy, and a C compiler."""
    if cfg.derivatives == "casadi" or (cfg.derivatives == "auto" and (cfg.compile or cfg.expand is True)):
        return False
    fits = not plan.free_times and transcription == "single" and 3 * int(plan.count) <= taylor.MAX_DIRECTIONS
    if cfg.derivatives == "taylor" and not fits:
        raise ValueError("derivatives: taylor needs fixed impulse times, single shooting and at most "
                         f"{taylor.MAX_DIRECTIONS // 3} impulses per deputy")
    return fits and taylor.available()


def impulsive_solver(maps: ModelMaps, **kw) -> ImpulsiveNLP:
    """A cached :class:`ImpulsiveNLP`, bound to ``maps``' chief and ``length_km``: one build per
    model structure and structural options (the chief and L are parameters)."""
    L = kw.pop("length_km", 1.0)
    nlp = cached_solver(structural_key("impulsive", maps, kw), lambda: ImpulsiveNLP(maps, length_km=L, **kw))
    return nlp.bind(maps, L)


# flying a design (truth by the fast propagator with error control) lives in formopt.flight;
# re-exported here for the callers of formopt.nlp.keeping.fly
from ..flight import Flight, fly  # noqa: E402,F401


__all__ = ["Requirement", "ImpulsePlan", "ImpulsiveOutcome", "DeputyTranscription", "ImpulsiveNLP", "impulsive_solver",
           "Flight", "fly", "REQUIREMENTS"]
