"""Shooting NLPs for the deputy's initial relative state (the ``shooting`` design type).

Decision: the components of the deputy's LVLH state at the epoch listed in ``free``
(x, y, z: km; vx, vy, vz: km/s, rotating-frame rates), the others held at the given state.

Formulation (and why):

- Keplerian models (hcw, hcw2, nonlinear, th, th2; truth with J2 = 0): the relative orbit closes
  after N = ``horizon_orbits`` chief periods, x(N T) = x(0) in LVLH (6 equations). A closed orbit
  of a Keplerian chief and deputy exists exactly (equal energies, book Eq. 4.37), so the
  equations are consistent; near a closed orbit their Jacobian has rank 1 (the monodromy matrix
  minus I is rank one: one energy-like condition), which Ipopt's inertia correction handles
  (measured: 2-6 iterations). For the TH models the period is 2 pi in the chief's true anomaly.
- J2 models (truth, ss, ss2): there is no exact period (the chief itself is not periodic; the
  relative orbit precesses), so closure x(NT) = x(0) has no solution in general. Instead the
  *secular* drift is removed: with m_k the time mean of y over chief orbit k (k = 0..N-1; the
  orbit unit is :func:`orbit_s`: perigee to perigee in truth for an eccentric J2 chief, so the
  windows follow the chief's perigee passages instead of sliding against them,
  trapezoid rule on the RK4 nodes: spectrally accurate for the periodic part), the
  least-squares slope of m_k against k (the revolution-to-revolution change of the along-track
  mean; the same estimator as :func:`formopt.metrics.along_track_drift`, which the truth check
  applies) is constrained to zero. This is the quantity that grows without bound; the slow
  rotation of the relative orbit by differential precession cannot be removed without changing
  the requested geometry, so further secular terms are optional constraints
  (``secular: [along_track, radial, cross_track]``: slope of the per-orbit mean of x, and of the
  per-orbit mean of z^2, the cross-track amplitude squared). N >= 2 is needed for a slope; N = 2
  orbits at 200 RK4 steps per orbit in truth keeps the thesis' deputies within 2-6 mm/orbit
  over 30 orbits (see notes/optimization.md).
- Objective: ``geometry`` = the weighted squared norm of x0 - x_given with positions scaled by a
  length L (the formation size) and velocities by n L (weights default 1), i.e. the smallest
  change of the requested geometry; or ``insertion_dv`` = |v0 - v_given|^2 (only velocity
  components may be free): the smallest insertion impulse at the epoch. Squares give the same
  minimiser as the norms and are smooth.

Transcriptions (RK4 by the segment maps of :mod:`formopt.nlp.segments`: one segment per orbit,
or per sampling interval of a joint NLP, returning its end LVLH state and the time quadratures
the per-orbit means are made of): ``single`` (the segments chained from the epoch; or
``integrator="cvodes"``: one cvodes integration with forward/adjoint sensitivities returning
every node, expand then off) and ``multiple`` (LVLH node
states every 1/``nodes_per_orbit`` orbit as extra unknowns, with continuity constraints; for the
truth and nonlinear models the chief's part of each node is the numeric RK4 chief state there,
computed per chief and passed as a parameter). Both give the same optimum
(tests/test_nlp_shooting.py).

Build once, solve many: the NLP depends on the chief and on the scale L only through its
parameter vector p = [given states (6 per deputy) | chief parameters (ModelMaps.cp_sym) | L |
chief part at the multiple-shooting nodes (truth / nonlinear, multiple shooting only)], so
one build serves every chief and formation size of the same structure (model, frame rate,
Keplerian or not, horizon, steps, free components, objective, transcription, ...).
:meth:`ShootingNLP.bind` points a built NLP at a chief (a ModelMaps) and L; the numeric
helpers (scales, node values, warm-start passes, residuals) then use that chief.
:func:`shooting_solver` caches on the structure only and binds the cached NLP to the caller's
chief. The scaling (positions by L, velocities by n L) is written with the parametric n and L,
so the scaled NLP Ipopt sees is exactly the one a build for that chief would give.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence

import casadi as ca
import numpy as np

from ..models import DEFAULT_STEPS
from ..periods import orbit_period
from ..propagate import integrator as cvodes_integrator
from .ipopt import DEFAULT_SOLVER, NLPSolver, SolveResult, cached_solver, load_solver_config, resolve_expand
from .lvlh_sx import ModelMaps
from . import taylor
from .segments import chain, propagate_numeric

FREE_NAMES = ("x", "y", "z", "vx", "vy", "vz")
SECULAR_TERMS = ("along_track", "radial", "cross_track")
# RK4 steps per orbit inside NLPs: declared per model in the registry (formopt.models.REGISTRY)


# --------------------------------------------------------------------------- shared pieces
def trapezoid_weights(n: int) -> np.ndarray:
    """Weights of the trapezoid rule on n+1 uniform nodes over one interval, summing to 1."""
    w = np.ones(n + 1)
    w[0] = w[-1] = 0.5
    return w / n


def orbit_s(maps: ModelMaps) -> float:
    """Independent-variable length of 'one orbit' in the NLPs' per-orbit measures: 2 pi for the
    TH models (true anomaly); for time models :func:`formopt.periods.orbit_period` (the chief's
    anomalistic period in truth for a J2 model and e >= PERIGEE_E_MIN, else the osculating
    period at the epoch, ``ModelMaps.s_per_orbit``)."""
    if maps.model.independent != "t":
        return maps.s_per_orbit()
    return orbit_period(maps.chief, maps.model.has_j2)


def nlp_cp_values(maps: ModelMaps) -> np.ndarray:
    """``maps.cp_values()`` with its period entry (the NLPs' ``Ts``) set to :func:`orbit_s`:
    the shooting NLP's orbits are then perigee to perigee for an eccentric J2 chief."""
    cp = maps.cp_values()
    if maps.model.independent == "t":
        cp[maps.cp_names.index("period")] = orbit_s(maps)
    return cp


def lsq_slope(values: Sequence) -> ca.MX:
    """Least-squares slope of values[k] against k = 0..M-1 (M >= 2), a linear expression."""
    M = len(values)
    k = np.arange(M) - (M - 1) / 2.0
    return sum(float(k[i]) * values[i] for i in range(M)) / float(np.sum(k**2))


class Flow:
    """The LVLH maps of one model for NLPs, and the cvodes option of the shooting NLP.

    ``lvlh`` / ``lvlh_nodes``: deputy LVLH states of model states (SX inside). ``nodes(X0, s0,
    S, n, p=...)`` (method "cvodes" only) -> MX (nx, n+1): the n+1 samples of one adaptive cvodes
    integration with sensitivities (rtol = atol = ``tol``); RK4 transcriptions use
    :mod:`formopt.nlp.segments`. ``maps`` may be rebound to another chief of the same structure
    (the functions are chief-independent).
    """

    def __init__(self, maps: ModelMaps, method: str = "rk4", tol: float = 1e-10):
        if method not in ("rk4", "cvodes"):
            raise ValueError(f"integrator must be rk4 or cvodes, got {method!r}")
        self.maps = maps
        self.method = method
        self.tol = tol
        self._lvlh = None

    def nodes(self, X0, s0, S, n: int, u=None, p=None):
        """MX (nx, n+1): X0 and the n samples of one cvodes integration with sensitivities from ``s0``
        over ``S`` (constant LVLH control ``u``, km/s^2; model parameters ``p``); method "cvodes" only."""
        model = self.maps.model
        uu = ca.DM.zeros(3) if u is None else u
        pp = self.maps.p if p is None else p
        if self.method != "cvodes":  # RK4 transcriptions go through formopt.nlp.segments
            raise ValueError("Flow.nodes returns every node of a cvodes integration only")
        I = cvodes_integrator(model, int(n) + 1, self.tol, self.tol)
        xf = I(x0=X0, p=ca.vertcat(pp, uu, s0, S))["xf"]
        return ca.horzcat(X0, xf)

    def lvlh_fn(self) -> ca.Function:
        """Function (X (nx), s, cp) -> deputy LVLH (6), SX inside (mapped over node columns);
        cp the chief-parameter vector (ModelMaps.cp_names)."""
        if self._lvlh is None:
            X = ca.SX.sym("X", self.maps.nx)
            s = ca.SX.sym("s")
            cp = ca.SX.sym("cp", self.maps.ncp)
            self._lvlh = ca.Function("to_lvlh", [X, s, cp], [self.maps.to_lvlh(X, s, par=cp)])
        return self._lvlh

    def _par(self, par):
        return ca.DM(self.maps.cp_values()) if par is None else par

    def lvlh(self, X, s, par=None):
        """Deputy LVLH state of one model state X at s (par: chief parameters, default the
        numbers of ``maps``' chief)."""
        return self.lvlh_fn()(X, s, self._par(par))

    def lvlh_nodes(self, Xn, s_nodes, par=None):
        """LVLH states (6, m) of model-state columns Xn at the node values s_nodes (m,)."""
        m = Xn.shape[1]
        sn = s_nodes if isinstance(s_nodes, (ca.MX, ca.SX)) else ca.DM(np.asarray(s_nodes, float)).T
        if sn.shape[0] != 1:
            sn = sn.T
        return self.lvlh_fn().map(m)(Xn, sn, self._par(par))


def orbit_means(L, s_nodes, maps: ModelMaps, n_per_orbit: int, n_orbits: int, rows=(1,), square=False, par=None):
    """Per-orbit time means of LVLH rows over consecutive orbits sampled with n_per_orbit steps.

    L: (6, n_orbits*n_per_orbit + 1) LVLH nodes; s_nodes: their independent-variable values
    (numeric or symbolic row). Time weighting dt/ds makes the TH (true-anomaly) grids time means
    (par: the chief parameters of dt/ds, default the numbers of ``maps``' chief).
    Returns {row: [mean_0, ..., mean_{n_orbits-1}]}.
    """
    w = trapezoid_weights(n_per_orbit)
    out = {r: [] for r in rows}
    symbolic = isinstance(s_nodes, (ca.MX, ca.SX))
    if symbolic and s_nodes.shape[0] == 1:
        s_nodes = s_nodes.T
    for k in range(n_orbits):
        a, b = k * n_per_orbit, (k + 1) * n_per_orbit + 1
        if maps.model.independent == "t":
            wk = ca.DM(w)  # dt/ds = 1
        else:
            sk = s_nodes[a:b] if symbolic else ca.DM(np.asarray(s_nodes, float)[a:b])
            wk = ca.DM(w) * maps.dt_ds(sk, par)
        denom = ca.sum1(wk)
        for r in rows:
            v = L[r, a:b].T
            if square:
                v = v**2
            out[r].append(ca.dot(wk, v) / denom)
    return out


def node_quadratures(L, s_nodes, maps: ModelMaps, n_per_orbit: int, n_orbits: int, par=None):
    """Trapezoid time integrals (4, n_orbits) of the LVLH rows (x, y, z^2) and of 1 over each
    orbit of node columns L (6, n_orbits n_per_orbit + 1) at s_nodes: the layout of
    :mod:`formopt.nlp.segments`' Q, for transcriptions that return every node (cvodes)."""
    symbolic = isinstance(s_nodes, (ca.MX, ca.SX))
    sn = s_nodes.T if (symbolic and s_nodes.shape[0] == 1) else s_nodes
    cols = []
    for k in range(n_orbits):
        a, b = k * n_per_orbit, (k + 1) * n_per_orbit + 1
        sk = sn[a:b] if symbolic else ca.DM(np.asarray(s_nodes, float)[a:b])
        w = ca.DM(trapezoid_weights(n_per_orbit)) * (sk[-1] - sk[0]) * maps.dt_ds(sk, par)
        v = ca.horzcat(L[0, a:b].T, L[1, a:b].T, L[2, a:b].T ** 2, ca.DM.ones(b - a))
        cols.append((w.T @ v).T)
    return ca.horzcat(*cols)


def quadrature_means(Q, row: int, n_orbits: int, per_orbit: int) -> list:
    """Per-orbit time means of quadrature row ``row`` from Q (4, n_orbits per_orbit): the sum
    of an orbit's columns over the sum of their durations (row 3)."""
    out = []
    for k in range(n_orbits):
        blk = Q[:, k * per_orbit : (k + 1) * per_orbit]
        out.append(ca.sum2(blk[row, :]) / ca.sum2(blk[3, :]))
    return out


def numeric(expr) -> np.ndarray:
    """A constant CasADi expression (DM, or SX/MX without symbols) as a flat numpy array."""
    if isinstance(expr, (ca.SX, ca.MX)):
        expr = ca.evalf(expr)
    return np.array(ca.DM(expr)).ravel()


def scales(maps: ModelMaps, length_km, par=None):
    """Scale of each LVLH component: L for positions, n L for velocities.

    Numbers (numpy (6,)) for ``maps``' chief; with ``par`` (the symbolic chief-parameter
    vector) and/or a symbolic ``length_km``, the same as a CasADi column (6, 1)."""
    if par is None and not isinstance(length_km, (ca.MX, ca.SX)):
        L = float(length_km)
        return np.array([L, L, L, L * maps.n, L * maps.n, L * maps.n])
    n = maps.chief_values(par).n
    L = length_km
    return ca.vertcat(L, L, L, L * n, L * n, L * n)


def chief_rk4_nodes(maps: ModelMaps, s_starts: Sequence[float], lengths: Sequence[float], steps: Sequence[int]) -> list:
    """Numeric chief part of the model state (truth, nonlinear) at the end of consecutive RK4
    segments [s_k, s_k + S_k] with n_k steps, starting from the chief at the epoch (the same
    segments the NLPs use, so that continuity is exact). Returns one array per segment."""
    X = numeric(maps.to_model(ca.DM.zeros(6), maps.s0))
    out = []
    for s, S, n in zip(s_starts, lengths, steps):
        if S > 0:
            X = propagate_numeric(maps, X, s, S, int(n))
        out.append(np.array(maps.chief_split(ca.DM(X))).ravel())
    return out


# --------------------------------------------------------------------------- shooting NLP
@dataclass
class ShootingOutcome:
    """Optimized initial state and what the model says about it."""

    x0_lvlh: np.ndarray
    solve: SolveResult
    model_residual: dict = field(default_factory=dict)
    formulation: str = ""


class ShootingNLP:
    """Shooting NLP for one model structure; built once, solved for any chief and given state(s).

    Parameters: ``maps`` (model + chief: the chief the NLP is first bound to), ``horizon_orbits``
    N, ``free`` components, ``objective`` ("geometry" | "insertion_dv"), ``transcription``
    ("single" | "multiple"), ``integrator`` ("rk4" | "cvodes", single shooting only),
    ``steps_per_orbit`` (RK4 steps, or cvodes samples for the per-orbit means),
    ``nodes_per_orbit`` (multiple shooting), ``weights`` (6, geometry objective), ``secular``
    (J2 models), ``closure`` (Keplerian: "along_track" or "full"), ``length_km`` (the scale L, a
    parameter), ``solver`` (config name). ``n_deputies`` > 1 stacks one copy per deputy into a
    joint NLP, with |r_i - r_j| >= ``min_separation_km`` for every pair at
    ``separation_samples_per_orbit`` uniform samples of the horizon.

    The chief and L are NLP parameters (module docstring): :meth:`bind` (or ``maps=`` /
    ``length_km=`` of :meth:`solve`) switches to another chief of the same structure without a
    rebuild.
    """

    def __init__(self, maps: ModelMaps, horizon_orbits: int = 1, free: Sequence[str] = ("vy",),
                 objective: str = "geometry", transcription: str = "single", integrator: str = "rk4",
                 steps_per_orbit: Optional[int] = None, nodes_per_orbit: int = 1,
                 weights: Optional[Sequence[float]] = None, secular: Sequence[str] = ("along_track",),
                 length_km: float = 1.0, solver: str = DEFAULT_SOLVER, cvodes_tol: float = 1e-10,
                 closure: str = "along_track", n_deputies: int = 1, min_separation_km: Optional[float] = None,
                 separation_samples_per_orbit: int = 20, square_hessian: str = "limited-memory"):
        self.maps = maps
        self.build_maps = maps
        self.N = int(horizon_orbits)
        self.free = [FREE_NAMES.index(c) for c in free]
        self.objective = objective
        self.transcription = transcription
        self.integrator = integrator
        self.spo = int(steps_per_orbit or DEFAULT_STEPS.get(maps.name, 200))
        self.npo = int(nodes_per_orbit)
        self.w = np.ones(6) if weights is None else np.asarray(weights, float)
        self.secular = tuple(secular)
        self.L = float(length_km)
        self.keplerian = maps.keplerian
        self.solver_name = solver
        self.n_dep = int(n_deputies)
        self.min_sep = min_separation_km
        self.sep_spo = int(separation_samples_per_orbit)
        if closure not in ("along_track", "full"):
            raise ValueError(f"closure must be along_track or full, got {closure!r}")
        if closure == "full" and len(self.free) < 6:
            raise ValueError("closure 'full' (6 equations) needs all 6 components free")
        self.closure = closure
        if square_hessian not in ("limited-memory", "exact"):
            raise ValueError(f"square_hessian must be limited-memory or exact, got {square_hessian!r}")
        self.square_hessian = square_hessian
        if self.N < 1:
            raise ValueError("horizon_orbits must be >= 1")
        if not self.keplerian and self.N < 2:
            raise ValueError("J2 models need horizon_orbits >= 2 (a slope of per-orbit means)")
        if transcription == "multiple" and integrator != "rk4":
            raise ValueError("multiple shooting uses RK4 segments")
        if self.spo % self.npo:
            raise ValueError("steps_per_orbit must be a multiple of nodes_per_orbit")
        self.flow = Flow(maps, integrator, cvodes_tol)
        t0 = time.perf_counter()
        self._build()
        self.build_s = time.perf_counter() - t0  # transcription + nlpsol (+ the evaluation Function)
        self.bind(maps, self.L)

    # ---------------------------------------------------------------- build
    def _node_grid(self, s0, Ts):
        """Independent-variable values of the N spo + 1 RK4 nodes (a row; symbolic if s0 or Ts is)."""
        k = np.arange(self.N * self.spo + 1)
        if isinstance(s0, (ca.MX, ca.SX)) or isinstance(Ts, (ca.MX, ca.SX)):
            return s0 + Ts * ca.DM(k).T / self.spo
        return s0 + Ts * k / self.spo

    def _pieces(self, tag: str, cp, Lsym, cnodes, z, xg, taylor_ctx=None):
        """Symbolic pieces for one deputy: (variables, objective, constraints, bounds, LVLH
        samples (6, 1 + samples), quadratures, kernel-output symbol and value). cp: chief
        parameters, Lsym: the scale L, cnodes: chief part at the multiple-shooting nodes 1.. (or
        None), z: the free components (scaled), xg: the given state; ``taylor_ctx`` = (order,
        zbar): single shooting written with the Taylor polynomials of :mod:`formopt.nlp.taylor`
        (order 0: the compiled plain map) instead of the segment maps."""
        maps, N, spo, flow = self.maps, self.N, self.spo, self.flow
        c = maps.chief_values(cp)
        sc = scales(maps, Lsym, cp)

        def x0_of(zz):
            dx = ca.MX.zeros(6)
            for j, i in enumerate(self.free):
                dx[i] = zz[j] * sc[i]
            return xg + dx

        x0 = x0_of(z)
        s0 = c.s0
        Ts = c.Ts
        s_nodes = self._node_grid(s0, Ts)
        g, lbg, ubg = [], [], []
        variables = [z]
        k_sym = k_val = None
        if taylor_ctx is not None:
            order, zbar = taylor_ctx
            q = self._sub_steps()
            ends, Q, k_sym, k_val = taylor.sampled(
                maps, lambda zz: maps.to_model(x0_of(zz), s0, par=cp), z, zbar, cp, c.p, s0, Ts / spo, N * spo,
                [q * (k + 1) for k in range(N * spo // q)], order)
            self._q_per_orbit = self.sub_per_orbit
        elif self.integrator == "cvodes":  # one adaptive integration returning every node (option)
            s_nodes = self._node_grid(s0, Ts)
            Xn = flow.nodes(maps.to_model(x0, s0, par=cp), s0, N * Ts, N * spo, p=c.p)
            Ln = flow.lvlh_nodes(Xn, s_nodes, par=cp)
            ends, Q = Ln[:, 1:], node_quadratures(Ln, s_nodes, maps, spo, N, par=cp)
            self.sub_per_orbit = spo  # ends: every node; Q: one column per orbit
            self._q_per_orbit = 1
        else:
            ends, Q, cont = self._segments(x0, cp, c, cnodes, sc, tag, variables)
            if cont is not None:
                g.append(cont)
                lbg += [0.0] * int(cont.numel())
                ubg += [0.0] * int(cont.numel())
            self._q_per_orbit = self.sub_per_orbit
        if self.keplerian:
            last = ends[:, -1]
            if self.closure == "full":
                g.append((last - x0) / sc)
                lbg += [0.0] * 6
                ubg += [0.0] * 6
                self.formulation = f"closure x({N} T) = x(0) in LVLH (6 equations)"
            else:
                g.append((last[1] - x0[1]) / Lsym)
                lbg.append(0.0)
                ubg.append(0.0)
                self.formulation = (f"along-track closure y({N} T) = y(0) (the secular direction of the rank-1 "
                                    "closure map; the full 6-component residual is reported)")
        else:
            rows = {"along_track": (1, Lsym), "radial": (0, Lsym), "cross_track": (2, Lsym**2)}
            for term in self.secular:
                if term not in rows:
                    raise ValueError(f"unknown secular term {term!r}")
                row, unit = rows[term]
                g.append(lsq_slope(quadrature_means(Q, row, N, self._q_per_orbit)) / unit)
                lbg.append(0.0)
                ubg.append(0.0)
            names = {"along_track": "y", "radial": "x", "cross_track": "z^2"}
            self.formulation = ("zero least-squares slope over %d orbits of the per-orbit time mean of %s"
                                % (N, ", ".join(names[t] for t in self.secular)))
        if self.objective == "geometry":
            f = ca.sum1(ca.DM(self.w[self.free]) * z**2)
        elif self.objective == "insertion_dv":
            f = ca.sumsqr(z)
        else:
            raise ValueError(f"objective must be geometry or insertion_dv, got {self.objective!r}")
        samples = ca.horzcat(x0, ends)  # LVLH at t = 0 and at every sub-segment end
        return ca.vertcat(*variables), f, g, lbg, ubg, samples, Q, k_sym, k_val

    def _sub_steps(self) -> int:
        """RK4 steps per sub-segment (the sampling unit, :meth:`_segments`); sets sub_per_orbit."""
        spo = self.spo
        m = spo if self.transcription == "single" else spo // self.npo
        q = m
        if self.n_dep > 1 and self.min_sep:
            q = math.gcd(m, max(1, spo // max(1, self.sep_spo)))
        self.sub_per_orbit = spo // q
        return q

    def _segments(self, x0, cp, c, cnodes, sc, tag, variables):
        """RK4 transcription by segment maps (formopt.nlp.segments): returns (LVLH at the end
        of every sub-segment (6, N * sub_per_orbit), their quadratures Q (4, same), continuity
        residuals of multiple shooting (scaled, one column; None for single shooting)).

        Sub-segments are the sampling unit: q steps each, q = the steps of one orbit (single
        shooting) or of one node interval (multiple), cut to the separation-sampling spacing
        of a joint NLP; the RK4 step is the same whatever q is (uniform grid of spo per orbit)."""
        maps, N, spo = self.maps, self.N, self.spo
        m = spo if self.transcription == "single" else spo // self.npo
        q = self._sub_steps()
        h_sub = c.Ts * q / spo
        X0 = maps.to_model(x0, c.s0, par=cp)
        if self.transcription == "single":
            _, Lf, Q = chain(maps, q, N * spo // q)(X0, c.p, cp, c.s0, h_sub)
            return Lf, Q, None
        nseg, r = N * self.npo, m // q
        seg_S = c.Ts / self.npo
        xi = ca.MX.sym(f"xi_{tag}", 6, nseg - 1) if nseg > 1 else None
        starts = [X0]
        if xi is not None:
            variables.append(ca.vec(xi))
            for k in range(1, nseg):
                cpk = cnodes[:, k - 1] if maps.has_chief_part else None
                starts.append(maps.to_model(xi[:, k - 1] * sc, c.s0 + k * seg_S, cpk, par=cp))
        F = chain(maps, q, r).map(f"ms_{maps.name}_{q}x{r}x{nseg}", "serial", nseg, [1, 2, 4], [])
        _, Lf, Q = F(ca.horzcat(*starts), c.p, cp, c.s0 + seg_S * ca.DM(np.arange(nseg)).T, h_sub)
        cont = None
        if xi is not None:
            ends = Lf[:, [k * r + r - 1 for k in range(nseg - 1)]]
            cont = ca.vec((ends - xi * ca.repmat(sc, 1, nseg - 1)) / ca.repmat(sc, 1, nseg - 1))
        return Lf, Q, cont

    def _n_chief_nodes(self) -> int:
        if self.transcription != "multiple" or not self.maps.has_chief_part:
            return 0
        return self.N * self.npo - 1

    def _assemble(self, cp, Lsym, cnodes, zs, xgs, order=None, zbars=None):
        """Objective, constraints, bounds, LVLH samples, quadratures and the Taylor kernel-output
        symbols / values (empty unless ``order``) of the joint NLP over every deputy."""
        xs, fs, gs, lbg, ubg, Ls, Qs, ks, kvs = [], 0, [], [], [], [], [], [], []
        for i in range(self.n_dep):
            ctx = None if order is None else (order, zs[i] if zbars is None else zbars[i])
            x, f, g, lo, hi, samples, Q, k, kv = self._pieces(f"d{i}", cp, Lsym, cnodes, zs[i], xgs[i], ctx)
            xs.append(x)
            fs = fs + f
            gs += g
            lbg += lo
            ubg += hi
            Ls.append(samples)
            Qs.append(Q)
            if k is not None:
                ks.append(k)
                kvs.append(kv)
        self.n_sep = 0
        if self.n_dep > 1 and self.min_sep:
            # at t = 0 and every sub-segment end (segments cut to the sampling spacing)
            for i in range(self.n_dep):
                for j in range(i + 1, self.n_dep):
                    d = Ls[i][0:3, :] - Ls[j][0:3, :]
                    gs.append(ca.sum1(d**2).T / Lsym**2)
                    n_s = int(d.shape[1])
                    lbg += [np.nan] * n_s  # (min_separation / L)^2, set by bind()
                    ubg += [np.inf] * n_s
                    self.n_sep += n_s
        return xs, fs, ca.vertcat(*gs), lbg, ubg, Ls, Qs, ks, kvs

    def _taylor_eligible(self, cfg) -> bool:
        """Whether this NLP takes its derivatives from formopt.nlp.taylor (solver config
        ``derivatives``: auto / taylor / casadi; see formopt.nlp.ipopt)."""
        if cfg.derivatives == "casadi" or (cfg.derivatives == "auto" and (cfg.compile or cfg.expand is True)):
            return False  # (a config that compiles or expands asks for CasADi's own derivatives)
        fits = (self.integrator == "rk4" and self.transcription == "single"
                and len(self.free) <= taylor.MAX_DIRECTIONS)
        if cfg.derivatives == "taylor" and not fits:
            raise ValueError("derivatives: taylor needs single-shooting RK4 with at most "
                             f"{taylor.MAX_DIRECTIONS} free components")
        return fits and taylor.available()

    def _build(self) -> None:
        maps = self.maps
        cp = maps.cp_sym
        Lsym = ca.MX.sym("L")
        ncn = self._n_chief_nodes()
        cnodes = ca.MX.sym("chief_nodes", maps.n_part, ncn) if ncn > 0 else None
        nf = len(self.free)
        zs = [ca.MX.sym(f"z_d{i}", nf) for i in range(self.n_dep)]
        ps = [ca.MX.sym(f"xg_d{i}", 6) for i in range(self.n_dep)]
        cfg = load_solver_config(self.solver_name)
        self.derivatives = "taylor" if self._taylor_eligible(cfg) else "casadi"
        order0 = 0 if self.derivatives == "taylor" else None
        xs, fs, gg, lbg, ubg, Ls, Qs, _, _ = self._assemble(cp, Lsym, cnodes, zs, ps, order0)
        self.sizes = [int(x.numel()) for x in xs]
        x_all = ca.vertcat(*xs)
        p_chief = [cp, Lsym] + ([ca.vec(cnodes)] if cnodes is not None else [])
        p_all = ca.vertcat(*ps, *p_chief)
        self._lbg0, self._ubg0 = np.array(lbg, float), np.array(ubg, float)
        self.nz = len(self.free)
        expand = resolve_expand(cfg.expand) and self.integrator == "rk4"
        # A square system with a regular Jacobian (as many equations as unknowns, all equalities, no
        # bounds: e.g. vy free with the along-track closure or secular condition, plus multiple-
        # shooting nodes and their continuity equations) has an isolated feasible point: the primal
        # Newton step J^-1 g does not involve the Lagrangian's Hessian, which only shapes the
        # multiplier estimates. Building and evaluating the exact Hessian of the RK4 transcription is
        # most of the cost (notes/engine.md), so such systems use Ipopt's limited-memory Hessian:
        # the same iterates (measured: same iterations, same optimum to 1e-12), exact first
        # derivatives. Closure 'full' is square but rank-deficient near a closed orbit (monodromy
        # minus I has rank one, module docstring): there the objective's curvature picks the point,
        # so it keeps the exact Hessian, as does every other shooting NLP.
        opts = None
        self.square = (int(x_all.numel()) == int(gg.numel()) and bool(np.all(self._lbg0 == 0))
                       and bool(np.all(self._ubg0 == 0)) and self.closure != "full")
        if self.square and self.square_hessian != "exact" and cfg.ipopt.get("hessian_approximation", "exact") == "exact":
            opts = {"hessian_approximation": "limited-memory"}
        self.hessian = "limited-memory (square system)" if opts else cfg.ipopt.get("hessian_approximation", "exact")
        derivs = None
        if self.derivatives == "taylor":
            zbars = [ca.MX.sym(f"zbar_d{i}", nf) for i in range(self.n_dep)]
            aux = []
            for order in ((1, 2) if self.hessian == "exact" else (1,)):
                _, fo, go, _, _, _, _, ks, kvs = self._assemble(cp, Lsym, cnodes, zs, ps, order, zbars)
                aux.append((ca.vertcat(*ks), ca.vertcat(*kvs), fo, go))
            derivs = taylor.derivative_functions(x_all, p_all, ca.vertcat(*zbars), aux[0],
                                                 aux[1] if len(aux) > 1 else None, f"shoot_{self.maps.name}")
        self.solver = NLPSolver(x_all, fs, gg, p=p_all, config=cfg, expand=expand, options=opts,
                                name=f"shoot_{self.maps.name}", derivatives=derivs)
        self._eval = ca.Function("shoot_eval", [x_all, p_all], [ca.vertcat(*Ls), ca.vertcat(*Qs), gg])

    # ---------------------------------------------------------------- chief binding
    def bind(self, maps: ModelMaps, length_km: Optional[float] = None) -> "ShootingNLP":
        """Use this built NLP for ``maps``' chief (same model structure) and scale ``length_km``
        (default: keep L). Sets the numeric parameter block, scales, node grid and bounds.
        Returns self."""
        maps.require_compatible(self.build_maps, "ShootingNLP")
        self.maps = maps
        self.flow.maps = maps
        if length_km is not None:
            self.L = float(length_km)
        self.sc = scales(maps, self.L)
        self.orbit_s = orbit_s(maps)  # the unit of the horizon and of the per-orbit means
        self.s_nodes = maps.s0 + self.orbit_s * np.arange(self.N * self.spo + 1) / self.spo
        cpv = nlp_cp_values(maps)
        self._cp_dm = ca.DM(cpv)
        parts = [cpv, [self.L]]
        self._cnodes = None
        if self.transcription == "multiple" and maps.has_chief_part:
            self._cnodes = self._chief_nodes(self.N * self.npo, self.spo // self.npo, self.orbit_s / self.npo)
            if self._n_chief_nodes():
                parts.append(np.concatenate(self._cnodes[1:]))
        self._p_chief = np.concatenate(parts)
        self.lbg, self.ubg = self._lbg0.copy(), self._ubg0.copy()
        if self.n_sep:
            self.lbg[-self.n_sep:] = (self.min_sep / self.L) ** 2
        return self

    def parameters(self, x_given: Sequence) -> np.ndarray:
        """The NLP's parameter vector for the given states and the bound chief and L."""
        return np.concatenate([np.asarray(x, float) for x in x_given] + [self._p_chief])

    def _chief_nodes(self, nseg: int, m: int, seg_S: float):
        """Numeric chief part of the model state at each multiple-shooting node (truth,
        nonlinear) of the bound chief, from the same RK4 segments the NLP uses (so continuity
        is exact). Node 0 is the epoch."""
        maps = self.maps
        if not maps.has_chief_part:
            return None
        starts = [maps.s0 + (k - 1) * seg_S for k in range(nseg)]
        return chief_rk4_nodes(maps, starts, [0.0] + [seg_S] * (nseg - 1), [m] * nseg)

    # ---------------------------------------------------------------- solve
    def initial_guess(self, x_given, x_warm=None) -> np.ndarray:
        """Scaled decision vector from a warm-start state (only its free components are used);
        multiple-shooting nodes from a forward pass of the warm start."""
        xg = np.asarray(x_given, float)
        xw = xg.copy() if x_warm is None else np.asarray(x_warm, float)
        z0 = (xw - xg)[self.free] / self.sc[self.free]
        if self.transcription == "multiple" and self.N * self.npo > 1:
            return np.concatenate([z0, np.concatenate(self._forward_nodes(z0, xg))])
        return z0

    def _forward_nodes(self, z0, xg):
        maps = self.maps
        m = self.spo // self.npo
        seg_S = self.orbit_s / self.npo
        cps = self._cnodes  # the bound chief's, as in the parameter vector
        x = np.array(xg, float).copy()
        for j, i in enumerate(self.free):
            x[i] += z0[j] * self.sc[i]
        out = []
        for k in range(self.N * self.npo - 1):
            sk = maps.s0 + k * seg_S
            Xm = numeric(maps.to_model(ca.DM(x), sk, None if cps is None else ca.DM(cps[k])))
            Xe = propagate_numeric(maps, Xm, sk, seg_S, m)
            x = np.array(self.flow.lvlh(Xe, sk + seg_S, self._cp_dm)).ravel()
            out.append(x / self.sc)
        return out

    def solve(self, x_given, x_warm=None, maps: Optional[ModelMaps] = None, length_km: Optional[float] = None) -> ShootingOutcome:
        """Solve for one deputy (n_deputies = 1); see :meth:`solve_joint` for several. ``maps`` /
        ``length_km``: bind to that chief / scale first (default: the bound ones)."""
        outs, _, _ = self.solve_joint([x_given], [x_warm], maps=maps, length_km=length_km)
        return outs[0]

    def solve_joint(self, x_given: Sequence, x_warm: Sequence, maps: Optional[ModelMaps] = None,
                    length_km: Optional[float] = None) -> tuple[list, SolveResult, Optional[float]]:
        """Solve for n_deputies given states (warm starts may be None). Returns
        (outcomes, solve result, minimum sampled separation in km or None)."""
        if maps is not None or length_km is not None:
            self.bind(maps or self.maps, length_km)
        xgs = [np.asarray(x, float) for x in x_given]
        w0 = np.concatenate([self.initial_guess(xgs[i], x_warm[i]) for i in range(self.n_dep)])
        pv = self.parameters(xgs)
        res = self.solver.solve(w0, p=pv, lbg=self.lbg, ubg=self.ubg)
        Lall, Qall, gv = (np.array(v) for v in self._eval(res.x, pv))
        outs, off = [], 0
        for i in range(self.n_dep):
            z = res.x[off : off + self.nz]
            off += self.sizes[i]
            x0 = xgs[i].copy()
            for j, c in enumerate(self.free):
                x0[c] += z[j] * self.sc[c]
            Ln = Lall[6 * i : 6 * i + 6]
            resid = {}
            if self.keplerian:
                resid["closure_residual_km"] = float(np.linalg.norm(Ln[:3, -1] - x0[:3]))
                resid["closure_residual_kms"] = float(np.linalg.norm(Ln[3:, -1] - x0[3:]))
            means = quadrature_means(ca.DM(Qall[4 * i : 4 * i + 4]), 1, self.N, self._q_per_orbit)
            if self.N >= 2:
                resid["along_track_drift_m_per_orbit"] = float(lsq_slope([float(m) for m in means])) * 1e3
            outs.append(ShootingOutcome(x0_lvlh=x0, solve=res, model_residual=resid, formulation=self.formulation))
        sep = None
        if self.n_sep:
            sep = float(np.sqrt(np.min(np.array(gv).ravel()[-self.n_sep:])) * self.L)
        return outs, res, sep


def _key_value(v):
    if isinstance(v, (list, tuple, np.ndarray)):
        return tuple(_key_value(a) for a in v)
    if hasattr(v, "__dataclass_fields__"):
        return tuple((k, _key_value(getattr(v, k))) for k in v.__dataclass_fields__)
    if isinstance(v, np.generic):
        return v.item()
    return v


def structural_key(kind: str, maps: ModelMaps, kw: dict, exclude=("length_km",)) -> tuple:
    """Cache key of an NLP: its kind, the model structure (ModelMaps.structure_key: model,
    frame rate, Keplerian or not) and the structural options; never the chief's numbers, and
    not the parametric options named in ``exclude`` (the scale L)."""
    return (kind,) + maps.structure_key() + (tuple(sorted((k, _key_value(v)) for k, v in kw.items() if k not in exclude)),)


def shooting_solver(maps: ModelMaps, **kw) -> ShootingNLP:
    """A cached :class:`ShootingNLP`, bound to ``maps``' chief and ``length_km``: one build per
    model structure and structural options (the chief and L are parameters)."""
    L = kw.pop("length_km", 1.0)
    nlp = cached_solver(structural_key("shooting", maps, kw), lambda: ShootingNLP(maps, length_km=L, **kw))
    return nlp.bind(maps, L)


__all__ = ["ShootingNLP", "ShootingOutcome", "shooting_solver", "Flow", "orbit_means", "lsq_slope", "orbit_s", "nlp_cp_values",
           "trapezoid_weights", "node_quadratures", "quadrature_means", "scales", "chief_rk4_nodes", "structural_key", "FREE_NAMES", "SECULAR_TERMS",
           "DEFAULT_STEPS"]
