"""Exact NLP derivatives from compiled second-order forward sensitivities of the RK4 map.

Why (notes/engine.md): in formopt's RK4 transcriptions CasADi's own derivatives of the segment
maps are what an Ipopt solve waits for: the Hessian of the Lagrangian of the truth shooting NLP
costs ~20x a forward pass on the MX virtual machine, and expanded to SX it costs seconds of build
that grow with the steps (and its C is too large to compile). This module computes the same exact
derivatives of the same discrete map a cheaper way, for NLPs whose integrated part depends on a
few decisions z (nz <= MAX_DIRECTIONS = 6: the free components of a shooting NLP's initial
state, the impulses of a keeping NLP with up to two):

1. **Kernel.** One RK4 step of the model, carrying forward the first- and second-order
   sensitivities of the deputy's part of the state and of the left-point quadrature sums
   (dt/ds)(x, y, z^2, 1) (the quantities :mod:`formopt.nlp.segments` accumulates) with respect to
   z: with v the deputy rows and the quadrature, Phi the step,

       S1' = Phi_v S1,        S2'[:, (i, j)] = Phi_v S2[:, (i, j)] + Phi_vv[S1_i, S1_j]   (i <= j)

   (variational equations of the discrete map, to second order). The chief's rows carry no
   sensitivities: no decision moves the chief. One SX Function per (model structure, nz, order),
   common subexpressions eliminated, compiled to C once per machine by :mod:`formopt.jit` (on
   disk, keyed by :func:`kernel_key`: the serialized rhs and LVLH map and the kernel's code, so a
   second process loads it in milliseconds without building it) and called over the steps by one
   ``mapaccum``.
2. **Taylor composition.** For z-bar a copy of the decisions, every sampled quantity Y is written
   as its Taylor polynomial about z-bar, Y(z-bar) + S1 (z - z-bar) + 1/2 (z - z-bar)^T S2 (z - z-bar),
   with the kernel evaluated at z-bar. Any function G(z, Y) built from these polynomials (the
   LVLH map at the samples, the trapezoid end corrections, per-orbit means, the objective and
   constraints) has, at z = z-bar, exactly the value, gradient and Hessian of G(z, Y(z)): the
   polynomial agrees with Y to second order. So an auxiliary NLP in which z-bar is a *parameter*
   gives, through CasADi's ordinary derivatives of a small algebraic graph (the kernel's outputs
   are constants to it), the exact ``grad_f``, ``jac_g`` and ``hess_lag`` of the real NLP when
   called with z-bar = z; :func:`derivative_functions` wraps them so, and :class:`formopt.nlp.ipopt.NLPSolver`
   hands them to nlpsol (which then generates no derivatives of its own).

3. **Chains with jumps** (:class:`Chain`): a trajectory is a start state, stretches of RK4
   (:meth:`Chain.run`, with samples) and algebraic jumps (:meth:`Chain.jump`: impulses), the
   jump's value and derivatives at z-bar computed from the previous stretch's kernel outputs by
   a small SX Function; :mod:`formopt.nlp.dynamics` offers it to the impulsive transcription.

The values f and g Ipopt sees come from the order-0 kernel (the plain RK4 map, compiled); the
Jacobian from the order-1 kernel, the Hessian from the order-2 one. They are the derivatives of
the same discrete map as CasADi's (tests/test_taylor.py: against CasADi's own Jacobian and Hessian
of the segment transcription to round-off; same iterates and optimum as the CasADi engine).

Without a C compiler (or with ``FORMOPT_JIT=0``) :func:`available` is False and the NLPs keep
CasADi's derivatives (on the virtual machine the kernel is no faster than expanding).
"""
from __future__ import annotations

from dataclasses import dataclass
import inspect
from typing import Callable, Sequence

import casadi as ca
import numpy as np

from .. import jit
from ..cache import register
from .lvlh_sx import ModelMaps
from .segments import lvlh_weights, weighted_rows

_CACHE = register("chain")
NQ = 4  # quadrature rows: (dt/ds) (x, y, z^2, 1)
MAX_DIRECTIONS = 6


def pairs(nz: int) -> list[tuple[int, int]]:
    """The (i, j), i <= j, index pairs of the second-order sensitivities, in column order."""
    return [(i, j) for i in range(nz) for j in range(i, nz)]


def deputy_rows(maps: ModelMaps) -> list[int]:
    """Indices of the model state that a decision can move: every row but the chief's part."""
    chief = set(range(maps.model.chief_part_at, maps.model.chief_part_at + maps.n_part)) if maps.has_chief_part else set()
    return [i for i in range(maps.nx) if i not in chief]


def available() -> bool:
    """True when the kernels can be compiled (a C compiler, FORMOPT_JIT not 0)."""
    return jit.jit_enabled() and jit.find_compiler() is not None


def _rk4_step(maps: ModelMaps, X, q, p, cp, s, h):
    """One RK4 step of the model and the left-point quadrature sum (as formopt.nlp.segments.rk4_block)."""
    f = maps.model.rhs
    u = ca.SX.zeros(3)
    w, _ = weighted_rows(maps, X, s, cp)
    k1 = f(s, X, u, p)
    k2 = f(s + h / 2, X + h / 2 * k1, u, p)
    k3 = f(s + h / 2, X + h / 2 * k2, u, p)
    k4 = f(s + h, X + h * k3, u, p)
    return X + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), q + h * w


def step_kernel(maps: ModelMaps, nz: int, order: int) -> ca.Function:
    """The SX step Function (uncompiled) of the module docstring.

    order 0: (X, q, p, cp, s, h) -> (X', q'); order 1: (X, q, S1, p, cp, s, h) -> (X', q', S1');
    order 2: (X, q, S1, S2, p, cp, s, h) -> (X', q', S1', S2'); S1: (nd + 4, nz), S2: (nd + 4,
    nz (nz + 1) / 2) over the deputy rows (:func:`deputy_rows`) and the quadrature."""
    if order not in (0, 1, 2):
        raise ValueError(f"order must be 0, 1 or 2, got {order}")
    key = ("taylor_step", maps.structure_key(), int(nz), int(order))
    fn = _CACHE.get(key)
    if fn is not None:
        return fn
    model = maps.model
    X = ca.SX.sym("X", model.nx)
    q = ca.SX.sym("q", NQ)
    p = ca.SX.sym("p", model.np)
    cp = ca.SX.sym("cp", maps.ncp)
    s = ca.SX.sym("s")
    h = ca.SX.sym("h")
    Xn, qn = _rk4_step(maps, X, q, p, cp, s, h)
    ins, outs, names_in, names_out = [X, q], [Xn, qn], ["X", "q"], ["Xn", "qn"]
    if order >= 1:
        rows = deputy_rows(maps)
        v = ca.vertcat(X[rows], q)
        phi = ca.vertcat(Xn[rows], qn)
        nv = len(rows) + NQ
        S1 = ca.SX.sym("S1", nv, nz)
        J = ca.jacobian(phi, v)
        ins.append(S1)
        outs.append(ca.mtimes(J, S1))
        names_in.append("S1")
        names_out.append("S1n")
        if order == 2:
            S2 = ca.SX.sym("S2", nv, len(pairs(nz)))
            d1 = [ca.jtimes(phi, v, S1[:, i]) for i in range(nz)]
            cols = [ca.mtimes(J, S2[:, k]) + ca.jtimes(d1[i], v, S1[:, j]) for k, (i, j) in enumerate(pairs(nz))]
            ins.append(S2)
            outs.append(ca.horzcat(*cols))
            names_in.append("S2")
            names_out.append("S2n")
    outs = ca.cse(outs)
    fn = ca.Function(f"taylor{order}_{maps.name}_{nz}", ins + [p, cp, s, h], outs,
                     names_in + ["p", "cp", "s", "h"], names_out)
    _CACHE[key] = fn
    return fn


def kernel_key(maps: ModelMaps, nz: int, order: int) -> str:
    """Everything the step kernel's C depends on, without building it: the model's right-hand
    side and LVLH / quadrature map (serialized SX, so baked-in constants such as the TH scale
    count), which rows are the chief's, nz, the order and the code that writes the kernel
    (step_kernel, _rk4_step, pairs: an edit elsewhere in this module keeps the libraries)."""
    code = "".join(inspect.getsource(f) for f in (_rk4_step, step_kernel, pairs))
    parts = [maps.model.rhs.serialize(), lvlh_weights(maps).serialize(), repr(deputy_rows(maps)),
             f"nz={int(nz)} order={int(order)}", code]
    return "\0".join(parts)


def compiled_kernel(maps: ModelMaps, nz: int, order: int) -> ca.Function:
    """The step kernel as machine code (formopt.jit: on disk, keyed by :func:`kernel_key`, so a
    second process loads it without building it), or the SX Function itself where compiling is
    not possible."""
    key = ("taylor_step_compiled", maps.structure_key(), int(nz), int(order))
    fn = _CACHE.get(key)
    if fn is None:
        name = f"taylor{order}_{maps.name}_{nz}"
        fn = jit.compiled_keyed(name, kernel_key(maps, nz, order), lambda: step_kernel(maps, nz, order), KERNEL_FLAGS)
        if fn is None:
            fn = step_kernel(maps, nz, order)
        _CACHE[key] = fn
    return fn


KERNEL_FLAGS: tuple[str, ...] = ("-O1", "-fPIC", "-shared")  # measured: -O1 of the order-2 truth kernel
# (nz = 3, ~6 k instructions) compiles in 1.3 s and runs 2 us per step; -O3 gains little for its compile time


def _pair_columns(J, z, nz: int):
    """The second-derivative columns d2Y / dz_i dz_j (i <= j, :func:`pairs` order) from the
    Jacobian J = dY/dz, with one Jacobian call."""
    m = int(J.shape[0])
    H = ca.jacobian(ca.vec(J), z)  # row r + m i: d J[r, i] / dz
    return ca.horzcat(*[H[m * i:m * (i + 1), j] for i, j in pairs(nz)])


def _quad(S2, dz, nz: int):
    """1/2 sum_ij S2_ij dz_i dz_j from the pair columns of S2 (i <= j)."""
    terms = [(0.5 if i == j else 1.0) * dz[i] * dz[j] for i, j in pairs(nz)]
    return ca.mtimes(S2, ca.vertcat(*terms))


@dataclass
class State:
    """A model state along a :class:`Chain`: ``poly`` the state as an MX expression of the
    decisions z (order 0: exact; orders 1, 2: its Taylor polynomial about zbar, written with
    kernel-output symbols), ``val`` = (X, S1, S2) at zbar (value, first and second derivatives
    of the deputy rows; order 0: (X,)) as expressions of zbar and the parameters only."""

    poly: ca.MX
    val: tuple


class Chain:
    """One deputy's trajectory with exact derivatives to ``order`` in the decisions ``z`` about
    ``zbar`` (module docstring): :meth:`start` from an initial state, :meth:`run` fixed-step RK4
    stretches with samples, :meth:`jump` algebraic maps (impulses). ``k_syms`` / ``k_vals``
    collect the kernel-output symbols of the polynomials and their values: the auxiliary NLP's
    extra parameters (:func:`derivative_functions`)."""

    def __init__(self, maps: ModelMaps, z, zbar, order: int, p, cp):
        self.maps, self.z, self.zbar, self.order, self.p, self.cp = maps, z, zbar, int(order), p, cp
        self.nz = int(z.numel())
        self.rows = deputy_rows(maps)
        self.npair = len(pairs(self.nz))
        self.dz = z - zbar if self.order else None
        self.lw = lvlh_weights(maps)
        self.k_syms: list = []
        self.k_vals: list = []

    def start(self, x0_of: Callable) -> State:
        """The state x0_of(z) (an MX function of the decisions)."""
        if self.order == 0:
            X = x0_of(self.z)
            return State(X, (X,))
        zz = ca.MX.sym("zz", self.nz)  # (zbar may be a slice of a larger symbol: differentiate in zz)
        X0 = x0_of(zz)
        S1 = ca.jacobian(X0[self.rows], zz)
        val = [X0, S1]
        if self.order == 2:
            val.append(_pair_columns(S1, zz, self.nz))
        return State(x0_of(self.z), tuple(ca.substitute(val, [zz], [self.zbar])))

    def _poly(self, X, S1, S2, dz, q=None):
        """The full state (and quadrature rows) of the Taylor polynomial with value X (+ q) and
        derivative columns S1, S2 over the deputy rows (+ quadrature rows)."""
        v = ca.vertcat(X[self.rows], *([q] if q is not None else [])) + ca.mtimes(S1, dz)
        if S2 is not None:
            v = v + _quad(S2, dz, self.nz)
        parts = [X[i] for i in range(self.maps.nx)]
        for r, i in enumerate(self.rows):
            parts[i] = v[r]
        return ca.vertcat(*parts), (v[len(self.rows):] if q is not None else None)

    def jump(self, state: State, fn: Callable) -> State:
        """The state fn(X, z) right after an algebraic map of the state (an impulse); fn must
        leave the chief's rows alone."""
        poly = fn(state.poly, self.z)
        if self.order == 0:
            return State(poly, (poly,))
        nd = len(self.rows)
        Xs = ca.MX.sym("Xs", self.maps.nx)
        S1s = ca.MX.sym("S1s", nd, self.nz)
        S2s = ca.MX.sym("S2s", nd, self.npair) if self.order == 2 else None
        d = ca.MX.sym("d", self.nz)
        XT, _ = self._poly(Xs, S1s, S2s, d)
        Y = fn(XT, self.zbar + d)
        chief = [i for i in range(self.maps.nx) if i not in self.rows]
        if chief and ca.depends_on(Y[chief], d):
            raise ValueError("a jump may not move the chief's part of the state")
        J = ca.jacobian(Y[self.rows], d)
        outs = [Y, J]
        if self.order == 2:
            outs.append(_pair_columns(J, d, self.nz))
        own = [Xs, S1s, d] + ([S2s] if S2s is not None else [])
        others = [v for v in ca.symvar(ca.vertcat(*[ca.vec(o) for o in outs]))
                  if not any(ca.is_equal(v, o) for o in own)]
        ins = [Xs, S1s] + ([S2s] if S2s is not None else []) + [d] + others
        G = ca.Function("jump", ins, outs).expand()  # algebra only: SX evaluates it fastest
        val = G(*state.val, ca.MX.zeros(self.nz), *others)
        return State(poly, tuple(val))

    def run(self, state: State, s_a, h, n: int, ends: Sequence[int] = ()) -> tuple[State, dict]:
        """n RK4 steps of length h from s_a: (the end state, {e: (L, w, q)} for every e in
        ``ends`` and n: the deputy's LVLH state, the weighted rows (dt/ds)(x, y, z^2, 1) and the
        left-point quadrature sums since s_a, e steps in)."""
        n = int(n)
        order, nz, npair = self.order, self.nz, self.npair
        at = sorted({int(e) for e in ends if 0 < int(e) <= n} | {n})
        ker = compiled_kernel(self.maps, nz, order)
        acc = ker.mapaccum(f"tay{order}_{n}", n, list(range(order + 2)), list(range(order + 2)))
        args = [state.val[0], ca.MX.zeros(NQ)]
        if order >= 1:
            args.append(ca.vertcat(state.val[1], ca.MX.zeros(NQ, nz)))
        if order == 2:
            args.append(ca.vertcat(state.val[2], ca.MX.zeros(NQ, npair)))
        outs = acc(*args, self.p, self.cp, s_a + h * ca.DM(np.arange(n)).T, h)
        widths = (1, 1, nz, npair)[:order + 2]
        cols = [ca.horzcat(*[o[:, (e - 1) * w:e * w] for e in at]) for o, w in zip(outs, widths)]
        nd = len(self.rows)
        end_val = tuple([cols[0][:, -1]] + [c[:nd, -w:] for c, w in zip(cols[2:], widths[2:])])
        if order:
            k_val = ca.vertcat(*[ca.vec(c) for c in cols])
            k_sym = ca.MX.sym(f"k{order}_{len(self.k_syms)}", k_val.sparsity())
            self.k_syms.append(k_sym)
            self.k_vals.append(k_val)
            off, cols = 0, []
            for o, w in zip(outs, widths):
                size = int(o.shape[0]) * w * len(at)
                cols.append(ca.reshape(k_sym[off:off + size], int(o.shape[0]), w * len(at)))
                off += size
        samples = {}
        for m, e in enumerate(at):
            X, q = cols[0][:, m], cols[1][:, m]
            if order:
                S2 = cols[3][:, m * npair:(m + 1) * npair] if order == 2 else None
                X, q = self._poly(X, cols[2][:, m * nz:(m + 1) * nz], S2, self.dz, q)
            L, w = self.lw(X, s_a + h * e, self.cp)
            samples[e] = (L, w, q, X)
        return State(samples[n][3], end_val), samples

    def lvlh(self, state: State, s):
        """(LVLH state, weighted rows) of a state at s."""
        return self.lw(state.poly, s, self.cp)


def quadratures(w0, samples: dict, ends: Sequence[int], h):
    """Trapezoid-rule time quadratures (4, len(ends)) of (x, y, z^2, 1) between consecutive
    samples of one :meth:`Chain.run` (the first from its start, where the weighted rows are
    ``w0``): the ``Q`` of :func:`formopt.nlp.segments.chain` over the same nodes."""
    Q, prev_q, prev_w = [], ca.MX.zeros(NQ), w0
    for e in ends:
        _, w, q, _ = samples[int(e)]
        Q.append(q - prev_q + h / 2 * (w - prev_w))
        prev_q, prev_w = q, w
    return ca.horzcat(*Q)


def sampled(maps: ModelMaps, x0_of: Callable, z, zbar, cp, p, s0, h, n_steps: int, ends: Sequence[int], order: int):
    """LVLH states and time quadratures at sample points of one RK4 chain from the epoch, as
    Taylor polynomials in the decisions ``z`` about ``zbar`` (module docstring; single shooting).

    ``x0_of(zz)``: the model's initial state (MX) as a function of the decisions; ``n_steps``
    uniform steps of length ``h`` from ``s0``; ``ends``: increasing step counts (1..n_steps) at
    which samples are taken. Returns (L, Q, k_sym, k_val): L (6, len(ends)) the deputy's LVLH
    state at each sample and Q (4, len(ends)) the trapezoid-rule time quadratures of
    (x, y, z^2, 1) between consecutive samples (the first from the epoch): the same quantities as
    the ``Lf`` and ``Q`` outputs of :func:`formopt.nlp.segments.chain`. ``order`` 0: plain
    values (k_sym, k_val None); 1 and 2: exact to that order at z = zbar, written with the symbol
    k_sym of the kernel outputs whose value is k_val (:class:`Chain`)."""
    ch = Chain(maps, z, zbar, order, p, cp)
    st = ch.start(x0_of)
    _, w0 = ch.lvlh(st, s0)
    _, samples = ch.run(st, s0, h, n_steps, ends)
    L = ca.horzcat(*[samples[int(e)][0] for e in ends])
    Q = quadratures(w0, samples, ends, h)
    if not order:
        return L, Q, None, None
    return L, Q, ca.vertcat(*ch.k_syms), ca.vertcat(*ch.k_vals)


def derivative_functions(x, p, zbar, aux1: tuple, aux2: tuple | None, name: str) -> dict:
    """nlpsol's custom ``grad_f`` and ``jac_g`` (and ``hess_lag`` if ``aux2``) for the NLP in
    decisions ``x`` and parameters ``p``, from auxiliary NLPs (module docstring).

    ``aux1`` = (k1, k1_val, f1, g1): the objective and constraints written with the order-1
    polynomials in terms of the kernel-output symbol k1, whose value k1_val is an MX expression
    of ``zbar`` (same shape as x) and ``p``; ``aux2`` = (k2, k2_val, f2, g2) likewise with the
    order-2 ones. The auxiliary NLPs take (zbar, k, p) as parameters, so CasADi differentiates only their
    algebra; each returned Function evaluates the kernel at zbar = x and calls the auxiliary's
    derivative Function there."""
    # the auxiliary NLPs are algebra only (the kernel outputs are their parameters): expanded to SX
    opts = {"ipopt": {"print_level": 0, "sb": "yes"}, "print_time": False, "expand": True}
    xs = ca.MX.sym("x", x.sparsity())
    ps = ca.MX.sym("p", p.sparsity())
    out = {}
    jobs = [(aux1, (("grad_f", "nlp_grad_f"), ("jac_g", "nlp_jac_g")))]
    if aux2 is not None:
        jobs.append((aux2, (("hess_lag", "nlp_hess_l"),)))
    for (k, k_val, f, g), wanted in jobs:
        solver = ca.nlpsol(f"{name}_aux", "ipopt", {"x": x, "p": ca.vertcat(zbar, k, p), "f": f, "g": g}, opts)
        kv = ca.Function(f"{name}_k", [zbar, p], [k_val])(xs, ps)
        uses = {"nlp_grad_f": (f,), "nlp_jac_g": (g,), "nlp_hess_l": (f, g)}
        for key, fname in wanted:
            # a function that does not read the kernel (the objective of a shooting NLP) skips it
            needs = any(ca.depends_on(e, k) for e in uses[fname])
            pa = ca.vertcat(xs, kv if needs else ca.MX.zeros(k.sparsity()), ps)
            base = solver.get_function(fname)
            extra = [ca.MX.sym(base.name_in(i), base.sparsity_in(i)) for i in range(2, base.n_in())]
            res = base(xs, pa, *extra)
            res = list(res) if isinstance(res, (list, tuple)) else [res]
            out[key] = ca.Function(f"{name}_{fname}", [xs, ps, *extra], res, base.name_in(), base.name_out())
    return out


__all__ = ["available", "step_kernel", "compiled_kernel", "sampled", "Chain", "State", "quadratures", "derivative_functions", "deputy_rows",
           "pairs", "KERNEL_FLAGS", "MAX_DIRECTIONS"]
