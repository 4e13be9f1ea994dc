"""Long-horizon formation keeping: sequential linearization of the exact discrete flow (SCP /
Gauss-Newton multiple shooting), one sparse convex subproblem per iteration.

Why (notes/long_keeping.md, notes/engine.md): the full keeping NLP of :mod:`formopt.nlp.keeping`
differentiates the RK4 chains twice inside Ipopt (exact Hessian through ``mapaccum``): 3.7 s per
iteration for 10 orbits of one impulse per orbit in multiple shooting. Here the dynamics never
enter an NLP symbolically:

1. Nodes at the impulse times: x_k, the deputy's LVLH state just before impulse k (x_0 is the
   given state, or the given state coasted to the first impulse: no decision before it). An
   impulse adds B dv_k to x_k (B = [0; I]: the position is unchanged and the rotating-frame
   velocity jumps by dv, see :meth:`ModelMaps.apply_dv`).
2. Every segment [t_k, t_k+1] (the last one to the horizon) is the SAME fixed-step RK4 discrete
   map the NLPs use (:func:`formopt.nlp.segments.chain`: the model state built from the LVLH node
   and the chief's part of the state there, i.e. in truth the chief and deputy ECI propagation,
   Ginn Eq. 3.20), evaluated NUMERICALLY with its Jacobian: end state E_k, the LVLH samples
   inside it (the box sample times) and their 6 x 6 sensitivities Phi_k, Psi_kj to the node
   state after the impulse, for all segments of one shape in one ``Function.map`` call.
   The chief's part of the state at each node comes from one chief-only pass over the same
   segments (it does not depend on the decisions).
3. Subproblem in (dv_k, delta x_k), linear dynamics (Gauss-Newton: no second derivatives of the
   flow):  x_k+1 + dx_k+1 = E_k + Phi_k (dx_k + B (dv_k - dv_k-bar));
   box per axis (linear):  |p_j - ref_j|_axis <= tol_axis, p_j = P_j + Psi_j (...);
   a scalar box (sphere, the old meaning): |p_j - ref_j|^2 <= tol^2 (convex quadratic);
   a soft box (``Box.soft_per_km`` = w): slacks s_ji >= 0 (in units of the tolerance),
   |p_j - ref_j|_axis <= tol_axis + s_ji (the sphere: |p_j - ref_j| <= tol + s_j, a cone of
   variable radius) and w sum s_ji added to the objective (an exact L1 penalty: a start outside
   the box stays solvable; ScpOutcome.max_box_violation_km reports what is left);
   terminal requirement (no_drift slope, energy_match) linearized the same way;
   passive safety (``min_rn_km``): the radial / cross-track distance |(x_j, z_j)| >= d is
   replaced by the half-plane n_j . (x_j, z_j) >= d, n_j the unit (x, z) direction of the box
   reference at sample j (of the current iterate without a box): conservative for any unit n_j
   (n . p >= d implies |p| >= d); a fixed reference direction keeps the first iterations
   feasible when the uncontrolled first iterate has drifted far (measured: the 90-day helix's
   first subproblem was infeasible with the iterate's directions);
   objective sum_k ||dv_k||: a second-order cone program, solved by Clarabel with the norms
   exact ((sigma_k, dv_k) in SOC(4)) and a proximal term 1e-3 / 2 |z - z_bar|^2 (z = dv / (n L);
   it vanishes at the fixed point and picks one optimum where the minimum-Δv distribution over
   many impulses is not unique), with a terminal row also 1e-3 / 2 |xi - xi_0|^2 (xi the node
   corrections over (L, L, L, n L, n L, n L), xi_0 those of the defects alone: what the change
   of the impulses does to the trajectory; it vanishes at the fixed point too, see "Why the
   node term" below); without clarabel installed,
   Ipopt on the smooth epigraph of
   :mod:`formopt.nlp.keeping` (sigma_k >= sqrt(dv_k^2 + eps^2) - eps; eps 1e-3 of the warm
   start's mean impulse in the first subproblem, then 1e-8 of the current mean impulse).
4. Re-linearize about the new nodes and impulses (the nodes updated by the linearized defect
   recursion) until the node defects |E_k - x_k+1| are below ``defect_tol_km`` (1e-9 km) and
   the total Δv changed by less than ``dv_rtol`` (1e-6 relative).

Why the node term (notes/long_keeping.md, "one impulse per orbit"): with a single terminal row
(no_drift) and many impulses at the same orbital phase, the linearized drift sensitivity of
every impulse is the same to ~1e-7, so the subproblem's minimum-Δv distribution (one linear
row, a norm objective: a vertex) is decided by differences the next linearization reverses,
and the distributions it jumps between differ by km-scale node changes (Δv moved between
impulses 9 orbits apart): keeping_truth_10orbits with one impulse per orbit cycled with period 3
(defects 5e-9 -> 9e-3 km), 40 orbits with period 8 (defects up to 4 km). The proximal term on
the Δv alone (scaled 1e-3) does not see what the distribution does to the trajectory; the term
on xi - xi_0 measures the step in the flow's own state (a trust region in the metric where the
linearization is made): with it those problems converge in 3 iterations (10, 40, 100 and 438
orbits), to the full NLP's optimum of the same ten times for 10 orbits. Only with a terminal
row: with box rows the samples pin the distribution, and the node term slowed the defects'
convergence (heo_pair_keeping_30d: 7 -> 26 SCP iterations with the term centred at 0; failed
after 30 centred at xi_0: the absolute weight 1e-3 dominates its 0.1 mm/s objective).

Flows: ``rk4`` (the segment values and Jacobians from the RK4 segments: the full NLP's discrete
map, used for the equivalence tests and for models without a chief ECI state) and ``truth`` (the
truth model: segment values from the truth flight's own arc map, formopt.flight.coast_rows, the
compiled order-10 Stoermer-Cowell propagator with the steps per sample formopt.flight.fly's error
control starts from; Jacobians from the RK4 segments; the chief's nodes from one chief-only pass
over the same arcs). RK4 at 200 steps/orbit is 1.1e-7 km off per half-orbit arc, which open loop
over 60 days took the helix outside its box in truth (notes/long_keeping.md).

The fixed point satisfies the discrete dynamics exactly (defects) and the KKT conditions of the
full NLP with the exact constraint Jacobian (the Hessian of the Lagrangian is only needed for
the convergence rate): on the 10-orbit keeping problems it equals
:class:`formopt.nlp.keeping.ImpulsiveNLP`'s optimum (tests/test_keeping_long.py). Cost per
iteration: one numeric pass with first derivatives (linear in the horizon) plus one sparse
interior-point solve (block-banded KKT).

Segment grids (so the discrete map matches the NLP's): a segment without box samples has
max(2, ceil(spo L)) steps (L its length in orbits, as ImpulsiveNLP's ``_n_steps``); a segment in
the box window has nsamp = ceil(samples_per_orbit L) samples, q = ceil(spo L / nsamp) steps
between samples, n = nsamp q steps (ImpulsiveNLP's box grid after the last impulse).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import casadi as ca
import numpy as np

from .lvlh_sx import ModelMaps
from .segments import chain
from .shooting import lsq_slope, numeric, orbit_s, quadrature_means, scales

DEFECT_TOL_KM = 1e-9
DV_RTOL = 1e-6
MAX_ITER = 30
EXPAND_MAX_STEPS = 400  # segments of at most this many RK4 steps are expanded to SX
PROX = 1e-3  # proximal weight of the Clarabel subproblem on the scaled dv and node corrections (see _clarabel)
AXES = ("radial", "along_track", "cross_track")


@dataclass
class Box:
    """Keep |r - r_ref| within the tolerance at the samples of [from_orbits, horizon]:
    ``tol_km`` a number (3-D distance, the sphere) or three numbers (per axis: radial,
    along-track, cross-track).

    ``soft_per_km``: None (a hard box) or the weight w (km/s of Δv per km of violation) of a soft
    box: every sample j (and axis i) gets a slack s_ji >= 0 (km), |p_ji - ref_ji| <= tol_i + s_ji
    (the sphere: |p_j - ref_j| <= tol + s_j, a cone of variable radius), and the objective adds
    w sum s_ji. An exact L1 penalty: with w above the box constraints' multipliers a feasible
    problem has the hard box's optimum (s = 0); a start outside the box (e.g. a receding-horizon
    planner's estimated state after execution and navigation errors) stays solvable."""

    tol_km: object
    samples_per_orbit: int = 20
    from_orbits: float = 0.0
    soft_per_km: Optional[float] = None

    def __post_init__(self):
        if self.soft_per_km is not None:
            w = self.soft_per_km
            if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w <= 0:
                raise ValueError(f"Box.soft_per_km: expected a positive number (km/s of dv per km of violation) "
                                 f"or None, got {w!r}")

    @property
    def per_axis(self) -> bool:
        return np.ndim(self.tol_km) == 1


@dataclass
class ScpOutcome:
    times_s: np.ndarray
    dv_kms: np.ndarray
    total_dv_kms: float
    iterations: int
    history: list
    nodes_lvlh: np.ndarray
    sample_t_s: np.ndarray
    sample_r_km: np.ndarray       # model positions at the samples (m, 3)
    reference_r_km: np.ndarray    # reference at the samples (m, 3)
    success: bool
    status: str
    wall_s: float
    build_s: float
    subproblem_iterations: int
    max_defect_km: float
    terminal_residual: Optional[float] = None
    min_rn_model_km: Optional[float] = None
    timings: dict = field(default_factory=dict)
    # max over the samples (and axes) of max(0, |p - ref| - tol) in the model at the final
    # iterate, km (None without a box); > 0 only with a soft box (or a start outside the box:
    # the sample at the first node is the given state)
    max_box_violation_km: Optional[float] = None

    def as_dict(self) -> dict:
        """The solver block (SolveResult.as_dict-like)."""
        return {"status": self.status, "success": self.success, "iterations": self.subproblem_iterations,
                "wall_s": self.wall_s, "build_s": self.build_s, "engine": "scp",
                "scp_iterations": self.iterations, "max_defect_km": self.max_defect_km,
                "max_box_violation_km": self.max_box_violation_km, "history": self.history, "timings_s": self.timings}


SUBSOLVERS = ("clarabel", "ipopt")
FLOWS = ("rk4", "truth")
TRUTH_SAMPLES_PER_ORBIT = 100  # formopt.flight.fly's default: the truth flight's arc grid


def default_subsolver() -> str:
    """clarabel (an interior-point conic solver: the subproblem is a second-order cone program,
    solved exactly) when it is installed, else Ipopt on the smoothed epigraph (measured: Ipopt
    needs 100s to 1000s of iterations once tens of impulses share many near-active box rows,
    notes/long_keeping.md)."""
    try:
        import clarabel  # noqa: F401
    except ImportError:
        return "ipopt"
    return "clarabel"


# ------------------------------------------------------------------------ segment functions
_FN = {}


def segment_jacobian(maps: ModelMaps, q: int, m: int) -> ca.Function:
    """(x (6), cpart, cp, s_a, S) -> (L (6, m) LVLH at the m sub-segment ends, Xend chief part,
    J (6 m, 6) = d vec(L) / d x): m consecutive q-step RK4 sub-segments of length S / m from the
    deputy's LVLH state x at s_a (the chief's part of the model state there ``cpart``)."""
    key = (maps.structure_key(), int(q), int(m))
    fn = _FN.get(key)
    if fn is None:
        x = ca.MX.sym("x", 6)
        cpart = ca.MX.sym("cpart", max(maps.n_part, 1))
        cp = ca.MX.sym("cp", maps.ncp)
        sa = ca.MX.sym("sa")
        S = ca.MX.sym("S")
        c = maps.chief_values(cp)
        X = maps.to_model(x, sa, cpart[: maps.n_part] if maps.n_part else None, par=cp)
        Xs, Lf, _ = chain(maps, int(q), int(m))(X, c.p, cp, sa, S / m)
        Lv = ca.vec(Lf)
        J = ca.jacobian(Lv, x)
        ce = maps.chief_split(Xs[:, -1]) if maps.n_part else ca.MX.zeros(1)
        fn = ca.Function(f"scpseg_{maps.name}_{q}x{m}", [x, cpart, cp, sa, S], [Lf, ce, J])
        # short segments expanded to SX: 3x faster numeric passes (measured: 300 half-orbit truth
        # segments with Jacobians 2.4 s as MX, 0.79 s expanded; the expansion costs ~1 s once per
        # shape and grows with the steps, so long segments stay MX)
        if q * m <= EXPAND_MAX_STEPS:
            fn = fn.expand()
        if len(_FN) >= 64:
            _FN.pop(next(iter(_FN)))
        _FN[key] = fn
    return fn


def chief_pass(maps: ModelMaps, starts: Sequence[float], lengths: Sequence[float], steps: Sequence[int]) -> np.ndarray:
    """Chief part of the model state at the start of each of N consecutive segments and at the
    end of the last one (n_part, N + 1), flown with the deputy at the chief through the same RK4
    segments (zeros (1, N + 1) for models without a chief part)."""
    N = len(starts)
    if not maps.n_part:
        return np.zeros((1, N + 1))
    from .segments import propagate_numeric

    X = numeric(maps.to_model(ca.DM.zeros(6), maps.s0))
    out = np.zeros((maps.n_part, N + 1))
    for k in range(N):
        out[:, k] = np.array(maps.chief_split(ca.DM(X))).ravel()
        X = propagate_numeric(maps, X, starts[k], lengths[k], int(steps[k]))
    out[:, N] = np.array(maps.chief_split(ca.DM(X))).ravel()
    return out


# ------------------------------------------------------------------------ the engine
class KeepingSCP:
    """Minimum-Δv keeping of one deputy over a long horizon (module docstring).

    ``times_orbits``: fixed impulse times (orbits from the epoch, osculating chief periods as
    everywhere); ``box``: a :class:`Box` or None; ``terminal``: None, ("no_drift", M orbits) or
    ("energy_match",); ``min_rn_km``: passive-safety bound on the radial / cross-track distance
    at the box samples (or at ``samples_per_orbit`` samples without a box)."""

    def __init__(self, maps: ModelMaps, horizon_orbits: float, times_orbits: Sequence[float], box: Optional[Box] = None,
                 terminal: Optional[tuple] = None, steps_per_orbit: int = 200, length_km: float = 1.0,
                 min_rn_km: Optional[float] = None, max_dv_kms: Optional[float] = None, safety_samples_per_orbit: int = 20,
                 subsolver: str = "auto", flow: str = "rk4"):
        t0 = time.perf_counter()
        if flow not in FLOWS:
            raise ValueError(f"flow must be one of {FLOWS}, got {flow!r}")
        if flow == "truth" and (maps.layout != "eci_pair" or terminal is not None):
            raise ValueError("flow 'truth' is for the truth model (chief and deputy ECI) with a box requirement")
        self.flow = flow
        if subsolver not in SUBSOLVERS + ("auto",):
            raise ValueError(f"subsolver must be one of {SUBSOLVERS} or auto, got {subsolver!r}")
        self.subsolver = default_subsolver() if subsolver == "auto" else subsolver
        self.maps = maps
        self.H = float(horizon_orbits)
        self.times = np.asarray(times_orbits, float)
        if len(self.times) < 1 or np.any(np.diff(self.times) <= 0) or self.times[0] < 0 or self.times[-1] > self.H:
            raise ValueError("impulse times must be increasing inside [0, horizon]")
        self.box, self.terminal = box, terminal
        self.spo = int(steps_per_orbit)
        self.L = float(length_km)
        self.min_rn = min_rn_km
        self.max_dv = max_dv_kms
        self.K = len(self.times)
        self.Ts = maps.s_per_orbit()
        self.s0 = maps.s0
        self.sc = scales(maps, self.L)
        self.vs = self.L * maps.n
        self.cp = maps.cp_values()
        self._grid(safety_samples_per_orbit)
        self.build_s = time.perf_counter() - t0

    # -------------------------------------------------------------- grid
    def _grid(self, safety_spo: int) -> None:
        """Segments: (t_a, t_b) orbits, steps n, stride q, samples m, sampled (bool)."""
        edges = list(self.times) + [self.H]
        segs = []
        keep = self.box.from_orbits if self.box is not None else (self.times[0] if self.min_rn else np.inf)
        spb = self.box.samples_per_orbit if self.box is not None else safety_spo
        pre = None
        if self.times[0] > 1e-12:
            ln = self.times[0]
            pre = (0.0, ln, max(2, int(math.ceil(self.spo * ln - 1e-9))))
        for k in range(self.K):
            a, b = edges[k], edges[k + 1]
            ln = b - a
            if ln <= 1e-12:
                segs.append(None)
                continue
            if b > keep + 1e-12:
                nsamp = max(1, int(math.ceil(spb * ln - 1e-9)))
                q = max(1, int(math.ceil(self.spo * ln / nsamp - 1e-9)))
                segs.append((a, b, nsamp * q, q, nsamp, True))
            else:
                n = max(2, int(math.ceil(self.spo * ln - 1e-9)))
                segs.append((a, b, n, n, 1, False))
        self.pre, self.segs, self.keep = pre, segs, keep
        # sample times (orbits): first box segment's start, then every sampled end >= keep
        st, owner = [], []  # owner: (segment k, column j) or (k, -1) for the node itself
        first = True
        for k, sg in enumerate(segs):
            if sg is None or not sg[5]:
                continue
            a, b, n, q, m, _ = sg
            if first and a >= keep - 1e-9:
                st.append(a)
                owner.append((k, -1))
            first = False
            for j in range(m):
                t = a + (b - a) * (j + 1) / m
                if t >= keep - 1e-9:
                    st.append(t)
                    owner.append((k, j))
        self.sample_orbits = np.array(st)
        self.sample_owner = owner
        self.sample_s = self.s0 + self.Ts * self.sample_orbits
        if self.flow == "truth":
            from ..flight import arc_samples

            T = self.Ts  # time model: s = t

            def tgrid(a, b, m):
                n0 = arc_samples(a * T, b * T, TRUTH_SAMPLES_PER_ORBIT, T) - 1
                n = n0 if n0 % m == 0 else m * int(math.ceil(n0 / m))
                return n, n // m

            self.pre_truth = tgrid(self.pre[0], self.pre[1], 1) if self.pre is not None else None
            self.seg_truth = [None if sg is None else tgrid(sg[0], sg[1], sg[4]) for sg in segs]

    def sample_times_s(self) -> np.ndarray:
        return np.array([self.maps.t_of_s(s) for s in self.sample_s])

    # -------------------------------------------------------------- numeric passes
    def _chief_nodes(self) -> np.ndarray:
        """The chief part at each impulse time (n_part, K), from one chief-only pass."""
        if self.flow == "truth":
            from ..flight import coast_rows

            chief = self.maps.chief
            x = np.concatenate([chief.r, chief.v, np.zeros(6)])
            if self.pre is not None:
                x = coast_rows(x, chief.body, (self.pre[1] - self.pre[0]) * self.Ts, self.pre_truth[0], self.m_truth)[-1]
                x[6:] = 0.0
            out = np.zeros((6, self.K))
            for k, sg in enumerate(self.segs):
                out[:, k] = x[:6]
                if sg is not None:
                    x = coast_rows(x, chief.body, (sg[1] - sg[0]) * self.Ts, self.seg_truth[k][0], self.m_truth)[-1]
                    x[6:] = 0.0
            return out
        order = ([self.pre] if self.pre is not None else []) + [sg[:3] for sg in self.segs if sg is not None]
        C = chief_pass(self.maps, [self.s0 + a * self.Ts for a, _, _ in order], [(b - a) * self.Ts for a, b, _ in order],
                       [n for _, _, n in order])
        out = np.zeros((C.shape[0], self.K))
        i = 1 if self.pre is not None else 0
        for k, sg in enumerate(self.segs):
            out[:, k] = C[:, i] if sg is not None else C[:, -1]  # (a zero-length segment: the impulse at the horizon)
            if sg is not None:
                i += 1
        return out

    def evaluate(self, x_plus: np.ndarray) -> dict:
        """All segments from the node states after the impulses x_plus (K, 6): per segment
        k the LVLH samples L_k (6, m_k) (the last column the end) and J_k (6 m_k, 6)."""
        groups = {}
        for k, sg in enumerate(self.segs):
            if sg is not None:
                groups.setdefault((sg[3], sg[4]), []).append(k)
        Ls, Js = [None] * self.K, [None] * self.K
        for (q, m), ks in groups.items():
            F = segment_jacobian(self.maps, q, m)
            N = len(ks)
            Fm = F.map(N, "serial") if N > 1 else F
            xa = x_plus[ks].T
            cpart = self._cnodes[:, ks]
            sa = np.array([self.s0 + self.segs[k][0] * self.Ts for k in ks])[None, :]
            S = np.array([(self.segs[k][1] - self.segs[k][0]) * self.Ts for k in ks])[None, :]
            Lf, _, J = Fm(xa, cpart, ca.repmat(ca.DM(self.cp), 1, N), sa, S)
            Lf, J = np.array(Lf), np.array(J)
            for i, k in enumerate(ks):
                Ls[k] = Lf[:, i * m : (i + 1) * m]
                Js[k] = J[:, i * 6 : (i + 1) * 6]
        if self.flow == "truth":  # the values from the exact flow; the RK4 Jacobians stay (Gauss-Newton)
            for k, sg in enumerate(self.segs):
                if sg is not None:
                    Ls[k] = self._truth_segment(k, x_plus[k])
        return {"L": Ls, "J": Js}

    def _truth_segment(self, k: int, x_plus: np.ndarray, pre: bool = False) -> np.ndarray:
        """LVLH (6, m) at segment k's samples flown in truth (formopt.flight.coast_rows: the truth
        flight's arc map) from the LVLH state x_plus after the impulse."""
        from ..flight import coast_rows, lvlh_offset
        from ..frames import eci_to_lvlh_batch

        chief = self.maps.chief
        if pre:
            a, b, _ = self.pre
            n, stride = self.pre_truth
            c = np.concatenate([chief.r, chief.v])
        else:
            a, b = self.segs[k][0], self.segs[k][1]
            n, stride = self.seg_truth[k]
            c = self._cnodes[:, k]
        x12 = np.concatenate([c, lvlh_offset(c[:3], c[3:], x_plus, chief.body, self.maps.rate)])
        rows = coast_rows(x12, chief.body, (b - a) * self.Ts, n, self.m_truth)[stride::stride]
        return eci_to_lvlh_batch(rows[:, :6], rows[:, :6] + rows[:, 6:], chief.body, self.maps.rate).T

    def _x0(self, x_given) -> np.ndarray:
        """The node before the first impulse: the given state, coasted to t_0 if t_0 > 0."""
        x = np.asarray(x_given, float)
        if self.pre is None:
            return x.copy()
        if self.flow == "truth":
            return self._truth_segment(-1, x, pre=True)[:, -1]
        a, b, n = self.pre
        F = segment_jacobian(self.maps, n, 1)
        c0 = self.maps.chief_part0() if self.maps.n_part else np.zeros(1)
        Lf, _, _ = F(x, c0, self.cp, self.s0, (b - a) * self.Ts)
        return np.array(Lf).ravel()

    def forward(self, x_given, dv: np.ndarray) -> np.ndarray:
        """Nodes (K, 6) of the single-shooting forward pass with impulses dv (K, 3)."""
        nodes = np.zeros((self.K, 6))
        nodes[0] = self._x0(x_given)
        for k in range(self.K - 1):
            sg = self.segs[k]
            xp = nodes[k] + np.concatenate([np.zeros(3), dv[k]])
            if sg is None:
                nodes[k + 1] = xp
                continue
            a, b, n, q, m, _ = sg
            if self.flow == "truth":
                nodes[k + 1] = self._truth_segment(k, xp)[:, -1]
                continue
            F = segment_jacobian(self.maps, q, m)
            Lf, _, _ = F(xp, self._cnodes[:, k], self.cp, self.s0 + a * self.Ts, (b - a) * self.Ts)
            nodes[k + 1] = np.array(Lf)[:, -1]
        return nodes

    def set_truth_steps(self, x_given) -> None:
        """Steps per truth sample interval: where the truth flight's error control starts for this
        schedule (formopt.flight.initial_steps_per_sample)."""
        if self.flow != "truth":
            return
        from ..flight import initial_steps_per_sample

        chief = self.maps.chief
        imps = [(float(t) * chief.period, np.zeros(3)) for t in self.times]
        self.m_truth = initial_steps_per_sample(chief, x_given, imps, self.H * chief.period, TRUTH_SAMPLES_PER_ORBIT,
                                                rate=self.maps.rate)

    def _terminal_fn(self):
        """h(x+ (6), cpart, cp, s) and its Jacobian (1 x 6), scaled, or None."""
        if self.terminal is None:
            return None
        maps = self.maps
        x = ca.MX.sym("x", 6)
        cpart = ca.MX.sym("cpart", max(maps.n_part, 1))
        cp = ca.MX.sym("cp", maps.ncp)
        s = ca.MX.sym("s")
        c = maps.chief_values(cp)
        X = maps.to_model(x, s, cpart[: maps.n_part] if maps.n_part else None, par=cp)
        if self.terminal[0] == "no_drift":
            M = int(self.terminal[1])
            _, _, Q = chain(maps, self.spo, M)(X, c.p, cp, s, orbit_s(maps))
            h = lsq_slope(quadrature_means(Q, 1, M, 1)) / self.L
        elif self.terminal[0] == "energy_match":
            h = maps.energy_difference(X, s, par=cp) / (maps.n**2 * maps.chief.a * self.L)
        else:
            raise ValueError(f"unknown terminal requirement {self.terminal!r}")
        return ca.Function("scp_terminal", [x, cpart, cp, s], [h, ca.jacobian(h, x)])

    # -------------------------------------------------------------- subproblem
    def _subproblem(self, nodes, dv, ev, ref, eps, hterm, z_warm):
        """Build and solve the linearized convex subproblem; returns (dv (K,3), dx (K,6), run info)."""
        K, sc, vs, L = self.K, self.sc, self.vs, self.L
        nz, nxi = 3 * K, 6 * (K - 1)
        nw = nz + K + nxi
        iz = lambda k: 3 * k                     # noqa: E731
        isg = lambda k: nz + k                   # noqa: E731
        ixi = lambda k: nz + K + 6 * (k - 1)     # noqa: E731  (k >= 1)
        Bv = np.vstack([np.zeros((3, 3)), np.eye(3)]) * vs  # d x+ / d z
        rows, cols, vals = [], [], []
        lb, ub = [], []
        r = [0]

        def add_row(entries, lo, hi):
            for c, v in entries:
                if v != 0.0:
                    rows.append(r[0])
                    cols.append(c)
                    vals.append(v)
            lb.append(lo)
            ub.append(hi)
            r[0] += 1

        def lin(k, M):
            """Entries of M (rows, 6) @ delta x+_k in w (per row list), and the constant M B vs z-bar."""
            out = [[] for _ in range(M.shape[0])]
            MB = M @ Bv
            for i in range(M.shape[0]):
                for j in range(3):
                    out[i].append((iz(k) + j, MB[i, j]))
                if k >= 1:
                    MD = M[i] * sc
                    for j in range(6):
                        out[i].append((ixi(k) + j, MD[j]))
            return out, MB @ (dv[k] / vs)

        # defects: xi_{k+1} sc - Phi (sc xi_k + Bv (z - zbar)) = E_k - x_{k+1}
        for k in range(K - 1):
            if self.segs[k] is None:
                Phi = np.eye(6)
                E = nodes[k] + np.concatenate([np.zeros(3), dv[k]])
            else:
                Phi = ev["J"][k][-6:, :]
                E = ev["L"][k][:, -1]
            ent, c0 = lin(k, Phi)
            for i in range(6):
                e = [(c, -v / sc[i]) for c, v in ent[i]] + [(ixi(k + 1) + i, 1.0)]
                rhs = (E[i] - nodes[k + 1][i] - c0[i]) / sc[i]
                add_row(e, rhs, rhs)
        n_eq = r[0]
        # samples: positions p_j = P_j + Psi_j dx+  (affine in w: A_j w + a_j)
        S_aff = []  # (entries per row (3), const (3)) per sample
        for (k, j) in self.sample_owner:
            if j < 0:
                if k == 0:
                    S_aff.append(([[], [], []], nodes[0][:3].copy()))
                else:
                    ent = [[(ixi(k) + i, sc[i])] for i in range(3)]
                    S_aff.append((ent, nodes[k][:3].copy()))
                continue
            Psi = ev["J"][k][6 * j : 6 * j + 3, :]
            P = ev["L"][k][:3, j]
            ent, c0 = lin(k, Psi)
            S_aff.append((ent, P - c0))
        quad = []
        # soft box slacks (Box.soft_per_km): columns after the node states, in units of the
        # tolerance (s_ji = tol_i u_ji, u >= 0: the same scale as the box rows), objective
        # coefficients w tol_i / vs (the objective is sum_k ||dv_k|| / vs)
        soft = self.box.soft_per_km if self.box is not None else None
        slack_cost = []
        quad_slack = []  # per quad entry: its slack column (soft sphere) or None

        def new_slack(cost):
            slack_cost.append(cost)
            return nw0 + len(slack_cost) - 1

        nw0 = nw
        if self.box is not None:
            if self.box.per_axis:
                tol = np.asarray(self.box.tol_km, float)
                for (ent, a0), rf in zip(S_aff, ref):
                    for i in range(3):  # rows scaled by the tolerance (Ipopt's bound relaxation is relative)
                        if not ent[i]:
                            continue
                        e = [(c, v / tol[i]) for c, v in ent[i]]
                        lo, hi = (rf[i] - tol[i] - a0[i]) / tol[i], (rf[i] + tol[i] - a0[i]) / tol[i]
                        if soft is None:
                            add_row(e, lo, hi)
                        else:  # lo - u <= row <= hi + u: two one-sided rows
                            cs = new_slack(soft * tol[i] / vs)
                            add_row(e + [(cs, -1.0)], -np.inf, hi)
                            add_row(e + [(cs, 1.0)], lo, np.inf)
            else:
                tol = float(self.box.tol_km)
                quad = [(ent, (a0 - rf) / tol) for (ent, a0), rf in zip(S_aff, ref) if any(ent)]
                quad_slack = [None if soft is None else new_slack(soft * tol / vs) for _ in quad]
        ns = len(slack_cost)
        nw = nw0 + ns
        islack = np.arange(nw0, nw)
        slack_cost = np.array(slack_cost)
        if len(z_warm) < nw:
            z_warm = np.concatenate([z_warm, np.zeros(nw - len(z_warm))])
        if self.min_rn:
            # the half-plane's normal: from the box reference when there is one (fixed over the
            # iterations; the iterate stays within the box of it), else from the current iterate
            normals = ref if ref is not None else self._sample_positions(ev, nodes)
            for (ent, a0), P in zip(S_aff, normals):
                if not any(ent):
                    continue
                nrm = np.array([P[0], P[2]])
                nn = np.linalg.norm(nrm)
                if nn < 1e-12:
                    continue
                u = nrm / nn
                d = self.min_rn
                e = [(c, u[0] * v / d) for c, v in ent[0]] + [(c, u[1] * v / d) for c, v in ent[2]]
                add_row(e, (d - u[0] * a0[0] - u[1] * a0[2]) / d, np.inf)
        if hterm is not None:
            h, Hx = hterm
            ent, c0 = lin(K - 1, Hx)
            add_row(ent[0], -(h - c0[0]), -(h - c0[0]))
        if self.subsolver == "clarabel":
            return self._clarabel(rows, cols, vals, np.array(lb), np.array(ub), r[0], quad, tol if quad else None,
                                  nw, nz, ixi, n_eq, islack, slack_cost, quad_slack)
        A = ca.DM.triplet(rows, cols, ca.DM(vals), r[0], nw) if r[0] else ca.DM(0, nw)
        w = ca.MX.sym("w", nw)
        g = [ca.mtimes(A, w)]
        glb, gub = list(lb), list(ub)
        for (ent, a0), cs in zip(quad, quad_slack or [None] * len(quad)):
            rows_q, cols_q, vals_q = [], [], []
            for i in range(3):
                for c, v in ent[i]:
                    rows_q.append(i)
                    cols_q.append(c)
                    vals_q.append(v / tol)
            Aq = ca.DM.triplet(rows_q, cols_q, ca.DM(vals_q), 3, nw)
            if cs is None:
                g.append(ca.sumsqr(ca.mtimes(Aq, w) + a0))
                gub.append(1.0)
            else:  # |res| <= 1 + u (u >= 0) as the convex |res|^2 / (1 + u) - u <= 1
                g.append(ca.sumsqr(ca.mtimes(Aq, w) + a0) / (1 + w[cs]) - w[cs])
                gub.append(1.0)
            glb.append(-np.inf)
        zz = ca.reshape(w[:nz], 3, K)
        sg = w[nz : nz + K]
        epi = sg - ca.sqrt(ca.sum1(zz**2).T + eps**2) + eps
        g.append(epi)
        glb += [0.0] * K
        gub += [np.inf] * K
        G = ca.vertcat(*g)
        f = ca.sum1(sg)
        if hterm is not None:
            # the node term of _clarabel's proximal term (with a terminal row only, as there; it
            # stops the one-impulse-per-orbit cycle here too, measured: 10 orbits in 3 iterations);
            # Ipopt has no Δv proximal term (it made the smoothed subproblem harder: the soft-box
            # test's third subproblem hit Ipopt's 3000 iterations, 540 without it)
            f = f + PROX / 2 * ca.sumsqr(w[nz + K : nw0] - self._xibar)
        if ns:
            f = f + ca.dot(ca.DM(slack_cost), w[nw0:nw])
        t_b = time.perf_counter()
        opts = {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-11, "acceptable_tol": 1e-9,
                                                "max_iter": 3000, "mu_strategy": "adaptive",
                                                "jac_d_constant": "no", "hessian_constant": "no"}}
        solver = ca.nlpsol("scp_sub", "ipopt", {"x": w, "f": f, "g": G}, opts)
        t_build = time.perf_counter() - t_b
        lbx = np.full(nw, -np.inf)
        ubx = np.full(nw, np.inf)
        lbx[nz : nz + K] = 0.0
        lbx[nw0:nw] = 0.0
        if self.max_dv:
            ubx[nz : nz + K] = self.max_dv / vs
        t_s = time.perf_counter()
        sol = solver(x0=z_warm, lbx=lbx, ubx=ubx, lbg=np.array(glb), ubg=np.array(gub))
        stats = solver.stats()
        t_solve = time.perf_counter() - t_s
        x = np.array(sol["x"]).ravel()
        dv_new = x[:nz].reshape(K, 3) * vs
        dx = np.zeros((K, 6))
        for k in range(1, K):
            dx[k] = x[ixi(k) : ixi(k) + 6] * sc
        return dv_new, dx, x, {"status": stats["return_status"], "success": bool(stats["success"]),
                               "iterations": int(stats["iter_count"]), "build_s": t_build, "solve_s": t_solve,
                               "rows": r[0] + len(quad) + K, "variables": nw, "n_eq": n_eq}

    def _clarabel(self, rows, cols, vals, lb, ub, m, quad, tol, nw, nz, ixi, n_eq, islack=(), slack_cost=(),
                  quad_slack=()):
        """The subproblem as a second-order cone program for Clarabel (exact ||dv_k||: no
        smoothing): min sum sigma_k (+ the soft box's slack costs) s.t. the equality rows (zero
        cone), the finite sides of the inequality rows and the slacks u >= 0 (nonnegative cone),
        (sigma_k, z_k) and (1 + u_j, scaled sphere residual) in second-order cones (u_j the soft
        sphere's slack, else 1)."""
        import clarabel
        import scipy.sparse as sp

        K, sc, vs = self.K, self.sc, self.vs
        t_b = time.perf_counter()
        G = sp.csr_matrix((vals, (rows, cols)), shape=(m, nw))
        eq = np.isfinite(lb) & (lb == ub)
        hi = ~eq & np.isfinite(ub)
        lo = ~eq & np.isfinite(lb)
        blocks = [G[eq], G[hi], -G[lo]]
        rhs = [lb[eq], ub[hi], -lb[lo]]
        cones = [clarabel.ZeroConeT(int(eq.sum())), clarabel.NonnegativeConeT(int(hi.sum() + lo.sum()))]
        ns = len(islack)
        if ns:  # u >= 0: s = 0 - (-I) u
            blocks.append(sp.csr_matrix((-np.ones(ns), (np.arange(ns), islack)), shape=(ns, nw)))
            rhs.append(np.zeros(ns))
            cones.append(clarabel.NonnegativeConeT(ns))
        if self.max_dv:
            Ab = sp.csr_matrix((np.ones(K), (np.arange(K), nz + np.arange(K))), shape=(K, nw))
            blocks.append(Ab)
            rhs.append(np.full(K, self.max_dv / vs))
            cones.append(clarabel.NonnegativeConeT(K))
        # epigraph cones: s = [sigma_k; z_k] = -A w  ->  A rows -e
        r_e = np.arange(4 * K)
        c_e = np.concatenate([[nz + k, 3 * k, 3 * k + 1, 3 * k + 2] for k in range(K)])
        blocks.append(sp.csr_matrix((-np.ones(4 * K), (r_e, c_e)), shape=(4 * K, nw)))
        rhs.append(np.zeros(4 * K))
        cones += [clarabel.SecondOrderConeT(4)] * K
        for (ent, a0), cs in zip(quad, list(quad_slack) or [None] * len(quad)):
            # s = [1 (+ u); Aq w + a0] -> rows [0 (-1 at u); -Aq], b = [1; a0]
            rq, cq, vq = ([0], [cs], [-1.0]) if cs is not None else ([], [], [])
            for i in range(3):
                for c, v in ent[i]:
                    rq.append(1 + i)
                    cq.append(c)
                    vq.append(-v / tol)
            blocks.append(sp.csr_matrix((vq, (rq, cq)), shape=(4, nw)))
            rhs.append(np.concatenate([[1.0], a0]))
            cones.append(clarabel.SecondOrderConeT(4))
        A = sp.vstack(blocks).tocsc()
        b = np.concatenate(rhs)
        q = np.zeros(nw)
        q[nz : nz + K] = 1.0
        if ns:
            q[np.asarray(islack)] = slack_cost
        # proximal term PROX / 2 |z - z_bar|^2 (z = dv / (n L)): the minimum-Δv optimum of many
        # impulses is often not unique (Δv can move between impulses at the same total), and an
        # unregularized subproblem returned another optimum every iteration, so the node
        # defects stalled at 1.2e-9 km (the LEO cluster's 1 km deputy); the term vanishes at the
        # fixed point, which is a KKT point of the problem without it. With a terminal row the
        # same weight on the scaled node corrections xi about xi_0, those of the defects alone: a
        # step that moves Δv between impulses far apart in time moves the trajectory by km for a
        # Δv change of ~1e-7 relative, and the Δv term alone let the iterates of one impulse per
        # orbit with a no_drift row cycle (module docstring, "Why the node term")
        zbar = self._zbar
        # (with a terminal row only: with box rows the box pins the distribution, and the node term
        # slowed the defects' convergence, measured: heo_pair_keeping_30d 7 -> 26 SCP iterations)
        nxi = 6 * (K - 1) if self.terminal is not None else 0
        ix = np.concatenate([np.arange(nz), nz + K + np.arange(nxi)])
        P = sp.csc_matrix((np.full(nz + nxi, PROX), (ix, ix)), shape=(nw, nw))
        q[:nz] -= PROX * zbar
        if nxi:
            q[nz + K : nz + K + nxi] -= PROX * self._xibar
        st = clarabel.DefaultSettings()
        st.verbose = False
        st.tol_gap_abs = st.tol_gap_rel = 1e-12
        st.tol_feas = 1e-12
        st.tol_ktratio = 1e-10
        st.max_iter = 500
        solver = clarabel.DefaultSolver(P, q, A, b, cones, st)
        t_build = time.perf_counter() - t_b
        t_s = time.perf_counter()
        sol = solver.solve()
        t_solve = time.perf_counter() - t_s
        status = str(sol.status)
        ok = status in ("Solved", "AlmostSolved", "SolverStatus.Solved", "SolverStatus.AlmostSolved")
        x = np.array(sol.x, float)
        dv_new = x[:nz].reshape(K, 3) * vs
        dx = np.zeros((K, 6))
        for k in range(1, K):
            dx[k] = x[ixi(k) : ixi(k) + 6] * sc
        return dv_new, dx, x, {"status": status, "success": ok, "iterations": int(sol.iterations), "build_s": t_build,
                               "solve_s": t_solve, "rows": int(A.shape[0]), "variables": nw, "n_eq": n_eq}

    def _recursion(self, nodes, dv_old, dv_new, ev) -> np.ndarray:
        """dx_k+1 = E_k - x_k+1 + Phi_k (dx_k + B (dv_k - dv_k-old)), dx_0 = 0 (K, 6)."""
        dx = np.zeros((self.K, 6))
        for k in range(self.K - 1):
            d = dx[k] + np.concatenate([np.zeros(3), dv_new[k] - dv_old[k]])
            if self.segs[k] is None:
                dx[k + 1] = nodes[k] + np.concatenate([np.zeros(3), dv_old[k]]) - nodes[k + 1] + d
            else:
                dx[k + 1] = ev["L"][k][:, -1] - nodes[k + 1] + ev["J"][k][-6:, :] @ d
        return dx

    def _sample_positions(self, ev, nodes) -> np.ndarray:
        out = []
        for (k, j) in self.sample_owner:
            out.append(nodes[k][:3] if j < 0 else ev["L"][k][:3, j])
        return np.array(out).reshape(-1, 3)

    # -------------------------------------------------------------- driver
    def solve(self, x_given, dv_guess=None, reference: Optional[Callable] = None, ref_positions=None,
              defect_tol_km: float = DEFECT_TOL_KM, dv_rtol: float = DV_RTOL, max_iter: int = MAX_ITER,
              progress=None, node_guess=None) -> ScpOutcome:
        """Iterate to convergence (module docstring). ``ref_positions`` (m, 3): the reference at
        the sample times (:meth:`sample_times_s`), or ``reference(t_s) -> (m, 3)``. ``node_guess``
        (K, 6): LVLH states before the impulses to start the multiple shooting from (e.g. the
        reference there; node 0 is always the given state), else the forward pass of dv_guess
        (measured: the 90-day helix's first subproblem about its uncontrolled forward pass,
        1 km off the reference at the end, was declared infeasible; started on the reference it
        is not)."""
        t0 = time.perf_counter()
        timings = {"chief_pass": 0.0, "linearize": 0.0, "subproblem_build": 0.0, "subproblem_solve": 0.0}
        tc = time.perf_counter()
        self.set_truth_steps(x_given)
        self._cnodes = self._chief_nodes()
        timings["chief_pass"] = time.perf_counter() - tc
        K = self.K
        dv = np.zeros((K, 3)) if dv_guess is None else np.asarray(dv_guess, float).reshape(K, 3).copy()
        nodes = self.forward(x_given, dv) if node_guess is None else np.asarray(node_guess, float).copy()
        nodes[0] = self._x0(x_given)
        ref = None
        if self.box is not None:
            ref = np.asarray(ref_positions if ref_positions is not None else reference(self.sample_times_s()), float)
            if ref.shape != (len(self.sample_orbits), 3):
                raise ValueError(f"reference: expected ({len(self.sample_orbits)}, 3) positions, got {ref.shape}")
        tf = self._terminal_fn()
        hist, total_prev = [], None
        n_sub = 0
        eps_ref = float(np.sum(np.linalg.norm(dv, axis=1))) / self.vs / K
        eps_ref = eps_ref if eps_ref > 1e-9 else 1e-2
        status, success, max_def = "Maximum_Iterations_Exceeded", False, np.inf
        eps = 1e-3 * eps_ref
        last_x = None
        hterm = None
        for it in range(max_iter):
            tl = time.perf_counter()
            xp = nodes + np.hstack([np.zeros((K, 3)), dv])
            ev = self.evaluate(xp)
            if tf is not None:
                h, Hx = tf(xp[-1], self._cnodes[:, -1], self.cp, self.s0 + self.times[-1] * self.Ts)
                hterm = (float(h), np.array(Hx).reshape(1, 6))
            timings["linearize"] += time.perf_counter() - tl
            defects = [np.max(np.abs(ev["L"][k][:3, -1] - nodes[k + 1][:3])) if self.segs[k] is not None
                       else np.max(np.abs(xp[k][:3] - nodes[k + 1][:3])) for k in range(K - 1)]
            max_def = float(max(defects, default=0.0))
            total = float(np.sum(np.linalg.norm(dv, axis=1)))
            rec = {"iteration": it, "total_dv_mps": 1e3 * total, "max_defect_km": max_def,
                   "terminal": None if hterm is None else hterm[0] * self.L}
            if it >= 2 and total_prev is not None and max_def < defect_tol_km and abs(total - total_prev) <= dv_rtol * max(total, 1e-15):
                rec["converged"] = True
                hist.append(rec)
                status, success = "Solve_Succeeded", True
                break
            z_warm = np.zeros(4 * K + 6 * (K - 1))
            z_warm[: 3 * K] = (dv / self.vs).ravel()
            z_warm[3 * K : 4 * K] = np.linalg.norm(dv, axis=1) / self.vs + 1e-6
            if last_x is not None:
                z_warm[3 * K : 4 * K] = last_x[3 * K : 4 * K]
                z_warm = np.concatenate([z_warm, last_x[len(z_warm):]])  # the soft box's slacks
            self._zbar = (dv / self.vs).ravel()
            # the node corrections of the defects alone (the recursion with the impulses unchanged):
            # the centre of the node term of the proximal term, so that it weighs only what the
            # change of the impulses does to the trajectory, not the closing of the defects
            if self.terminal is not None:
                self._xibar = (self._recursion(nodes, dv, dv, ev)[1:] / self.sc).ravel()
            dv_new, dx, last_x, info = self._subproblem(nodes, dv, ev, ref, eps, hterm, z_warm)
            n_sub += info["iterations"]
            timings["subproblem_build"] += info["build_s"]
            timings["subproblem_solve"] += info["solve_s"]
            rec.update({"subproblem": info["status"], "ipopt_iterations": info["iterations"], "eps": eps,
                        "rows": info["rows"], "variables": info["variables"]})
            hist.append(rec)
            if progress is not None:
                progress(f"SCP iteration {it}: dv {1e3 * total:.6g} m/s, defect {max_def:.2e} km, "
                         f"subproblem {info['status']} ({info['iterations']} its, {info['solve_s']:.2f} s)")
            if not info["success"] and info["status"] not in ("Solved_To_Acceptable_Level", "AlmostSolved"):
                status = f"subproblem {info['status']}"
                break
            total_prev = total
            # node update: the linearized defect equations solved by recursion (exact to rounding,
            # whatever the subproblem solver's equality residual; the solver's dx agrees to it)
            dx = self._recursion(nodes, dv, dv_new, ev)
            dv = dv_new
            nodes = nodes + dx
            mean = float(np.sum(np.linalg.norm(dv, axis=1))) / self.vs / K
            eps = 1e-8 * max(mean, 1e-9)
        xp = nodes + np.hstack([np.zeros((K, 3)), dv])
        ev = self.evaluate(xp)
        P = self._sample_positions(ev, nodes)
        rn = None
        if len(P):
            rn = float(np.min(np.hypot(P[:, 0], P[:, 2])))
        viol = self.box_violation(P, ref)
        t_imp = np.array([self.maps.t_of_s(self.s0 + t * self.Ts) for t in self.times])
        return ScpOutcome(times_s=t_imp, dv_kms=dv, total_dv_kms=float(np.sum(np.linalg.norm(dv, axis=1))),
                          iterations=len(hist), history=hist, nodes_lvlh=nodes, sample_t_s=self.sample_times_s(),
                          sample_r_km=P, reference_r_km=ref if ref is not None else np.zeros((0, 3)), success=success,
                          status=status, wall_s=time.perf_counter() - t0, build_s=self.build_s,
                          subproblem_iterations=n_sub, max_defect_km=max_def,
                          terminal_residual=None if hterm is None else hterm[0] * self.L, min_rn_model_km=rn,
                          timings=timings, max_box_violation_km=viol)

    def box_violation(self, P, ref, per_sample: bool = False):
        """max(0, |p - ref| - tol) (km) over the samples and axes (the sphere: the 3-D distance);
        ``per_sample``: the (m,) array of each sample's maximum over the axes instead. None without
        a box."""
        if self.box is None or ref is None:
            return None
        dev = np.asarray(P, float) - np.asarray(ref, float)
        if self.box.per_axis:
            v = np.max(np.abs(dev) - np.asarray(self.box.tol_km, float)[None, :], axis=1)
        else:
            v = np.linalg.norm(dev, axis=1) - float(self.box.tol_km)
        v = np.maximum(v, 0.0)
        if per_sample:
            return v
        return float(np.max(v)) if len(v) else 0.0

    # -------------------------------------------------------------- references in the model
    def coast_reference(self, x_ref_lvlh) -> np.ndarray:
        """A coasting reference orbit (the given or target state at the epoch) at the sample
        times, flown through the same segments with zero impulses (m, 3)."""
        self.set_truth_steps(x_ref_lvlh)
        self._cnodes = self._chief_nodes()
        nodes = self.forward(x_ref_lvlh, np.zeros((self.K, 3)))
        ev = self.evaluate(nodes)
        return self._sample_positions(ev, nodes)


__all__ = ["KeepingSCP", "Box", "ScpOutcome", "segment_jacobian", "chief_pass", "DEFECT_TOL_KM", "DV_RTOL", "AXES"]
