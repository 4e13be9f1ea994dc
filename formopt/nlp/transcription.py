"""Discrete flow maps of a model for use inside NLPs: fixed-step RK4 chains.

A fixed-step RK4 chain has exact derivatives of the discrete map (no integrator tolerance
inside the NLP), and measured here (shared/PERFORMANCE.md) solves small shooting NLPs in a few
ms, where cvodes with sensitivities takes 10-50x longer and failed at tight tolerance inside a
10-impulse truth problem. The chain is built with ``mapaccum`` so the loop lives inside CasADi.

``rk4_chain(model, n)``: Function (x0, u, p, s0, S) -> X (nx, n+1), the states at the n+1
uniform nodes of [s0, s0 + S] (column 0 is x0); ``rk4_segment(model, n)``: the same returning
only the final state. Both are cached per (model, n), at most ``FORMOPT_CHAIN_CACHE`` Functions
(default 64, least recently used evicted: :mod:`formopt.cache`; an NLP that uses a chain keeps
its own reference, so evicting one never changes a built solver). u is a constant LVLH acceleration over the
segment (km/s^2); impulses are applied between segments by the NLPs.
"""
from __future__ import annotations

import casadi as ca

from ..cache import register
from ..models import Model

_CACHE = register("chain")


def rk4_step(model: Model) -> ca.Function:
    """One classical RK4 step: (x, u, p, s, h) -> x(s + h)."""
    key = ("step", id(model))
    fn = _CACHE.get(key)
    if fn is None:
        x = ca.MX.sym("x", model.nx)
        u = ca.MX.sym("u", 3)
        p = ca.MX.sym("p", model.np)
        s = ca.MX.sym("s")
        h = ca.MX.sym("h")
        f = model.rhs
        k1 = f(s, x, u, p)
        k2 = f(s + h / 2, x + h / 2 * k1, u, p)
        k3 = f(s + h / 2, x + h / 2 * k2, u, p)
        k4 = f(s + h, x + h * k3, u, p)
        xn = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        fn = ca.Function(f"rk4_{model.name}", [x, u, p, s, h], [xn], ["x", "u", "p", "s", "h"], ["xn"])
        _CACHE[key] = fn
    return fn


def rk4_chain(model: Model, n: int) -> ca.Function:
    """States at n+1 uniform nodes of [s0, s0+S]: (x0, u, p, s0, S) -> X (nx, n+1)."""
    key = ("chain", id(model), n)
    fn = _CACHE.get(key)
    if fn is None:
        step = rk4_step(model)
        acc = step.mapaccum("acc", n)
        x0 = ca.MX.sym("x0", model.nx)
        u = ca.MX.sym("u", 3)
        p = ca.MX.sym("p", model.np)
        s0 = ca.MX.sym("s0")
        S = ca.MX.sym("S")
        h = S / n
        s_nodes = s0 + h * ca.DM(list(range(n))).T
        Xs = acc(x0, ca.repmat(u, 1, n), ca.repmat(p, 1, n), s_nodes, ca.repmat(h, 1, n))
        fn = ca.Function(f"chain_{model.name}_{n}", [x0, u, p, s0, S], [ca.horzcat(x0, Xs)],
                         ["x0", "u", "p", "s0", "S"], ["X"])
        _CACHE[key] = fn
    return fn


def rk4_segment(model: Model, n: int) -> ca.Function:
    """Final state of an n-step RK4 chain: (x0, u, p, s0, S) -> xf."""
    key = ("seg", id(model), n)
    fn = _CACHE.get(key)
    if fn is None:
        chain = rk4_chain(model, n)
        x0 = ca.MX.sym("x0", model.nx)
        u = ca.MX.sym("u", 3)
        p = ca.MX.sym("p", model.np)
        s0 = ca.MX.sym("s0")
        S = ca.MX.sym("S")
        X = chain(x0, u, p, s0, S)
        fn = ca.Function(f"seg_{model.name}_{n}", [x0, u, p, s0, S], [X[:, -1]], ["x0", "u", "p", "s0", "S"], ["xf"])
        _CACHE[key] = fn
    return fn
