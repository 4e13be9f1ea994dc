"""Segment maps: the one building block every NLP of formopt transcribes its dynamics with.

A *segment* is a fixed-step RK4 integration of a model over [s0, s0 + S] with n uniform steps
(exact derivatives of the discrete map: no integrator tolerance inside an NLP). Its CasADi
Function, built once per (model structure, n) and cached, returns what the NLPs need from the
segment instead of every node state:

    segment(maps, n): (X0 (nx), p (np), cp (ncp), s0, S) -> (Xf (nx), Lf (6), Q (4))

- ``Xf``: the model state at s0 + S; ``Lf``: the deputy's LVLH state there;
- ``Q``: trapezoid-rule integrals over the segment's n + 1 nodes of the LVLH rows
  (x, y, z^2) and of 1 in *time* (dt = (dt/ds) ds: 1 for time models, 1 / (n-bar (1 + e cos f)^2)
  for the TH models), so the per-orbit time mean of y over one orbit is the sum of its
  segments' Q[1] divided by the sum of their Q[3] (the same rule applied to the duration). The trapezoid rule on uniform nodes is spectrally
  accurate for the periodic part, and summing it over consecutive segments equals the rule
  over all their nodes (the shared end node gets the two halves).

Why this shape (measured, notes/engine.md): the NLPs of formopt used to ask a chain for all
(nx, n + 1) node states and convert every node to LVLH in the MX graph; expanded to SX that
made the truth shooting NLP a 6 s build (160 MB when serialized) and unexpanded the LVLH map
over hundreds of columns dominated evaluation. Quadratures accumulated inside the step keep
the graph a few calls long whatever n is; samples (box constraints, separation checks) are
segment ends, so a sampled span is a chain of shorter segments with the same step.

Inside, a block of ``block`` RK4 steps is one SX Function (the accumulated quadrature is part
of its state) and the segment ``mapaccum``s it n / block times, so graph size and build time
do not grow with n. ``block`` is the largest of BLOCKS dividing n.

:func:`chain` calls a segment Function over consecutive equal segments in one ``mapaccum``
node (single shooting of a periodic schedule); :func:`segment_map` maps it over independent
segments (multiple shooting). Cached (``FORMOPT_CHAIN_CACHE``, :mod:`formopt.cache`) by the
model structure (:meth:`ModelMaps.structure_key`), n and the block.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..cache import register
from .lvlh_sx import ModelMaps

_CACHE = register("chain")
BLOCKS = (10, 8, 5, 4, 2, 1)  # RK4 steps per SX block, the largest dividing n is used


def block_size(n: int) -> int:
    """RK4 steps per SX block for an n-step segment."""
    return next(b for b in BLOCKS if n % b == 0)


def weighted_rows(maps: ModelMaps, X, s, cp):
    """(dt/ds) * (x, y, z^2, 1) of the deputy's LVLH position at s (SX)."""
    L = maps.to_lvlh(X, s, par=cp)
    return maps.dt_ds(s, cp) * ca.vertcat(L[0], L[1], L[2] ** 2, 1), L


def rk4_block(maps: ModelMaps, b: int) -> ca.Function:
    """b RK4 steps with the left-point quadrature sum: (X, q, p, cp, s, h) -> (X', q'), where
    q' = q + h sum_j (dt/ds)(s_j) (x, y, z^2, 1)(s_j) over the block's b left nodes (SX)."""
    key = ("block", maps.structure_key(), b)
    fn = _CACHE.get(key)
    if fn is None:
        model = maps.model
        X = ca.SX.sym("X", model.nx)
        q = ca.SX.sym("q", 4)
        p = ca.SX.sym("p", model.np)
        cp = ca.SX.sym("cp", maps.ncp)
        s = ca.SX.sym("s")
        h = ca.SX.sym("h")
        u = ca.SX.zeros(3)
        f = model.rhs
        x, qq = X, q
        for j in range(b):
            sj = s + j * h
            w, _ = weighted_rows(maps, x, sj, cp)
            qq = qq + h * w
            k1 = f(sj, x, u, p)
            k2 = f(sj + h / 2, x + h / 2 * k1, u, p)
            k3 = f(sj + h / 2, x + h / 2 * k2, u, p)
            k4 = f(sj + h, x + h * k3, u, p)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        fn = ca.Function(f"rk4blk_{maps.name}_{b}", [X, q, p, cp, s, h], [x, qq], ["X", "q", "p", "cp", "s", "h"], ["Xn", "qn"])
        _CACHE[key] = fn
    return fn


def lvlh_weights(maps: ModelMaps) -> ca.Function:
    """(X, s, cp) -> (LVLH (6), (dt/ds)(x, y, z^2, 1) (4)) (SX)."""
    key = ("lvlh_w", maps.structure_key())
    fn = _CACHE.get(key)
    if fn is None:
        X = ca.SX.sym("X", maps.nx)
        s = ca.SX.sym("s")
        cp = ca.SX.sym("cp", maps.ncp)
        w, L = weighted_rows(maps, X, s, cp)
        fn = ca.Function(f"lvlhw_{maps.name}", [X, s, cp], [L, w], ["X", "s", "cp"], ["L", "w"])
        _CACHE[key] = fn
    return fn


def segment(maps: ModelMaps, n: int) -> ca.Function:
    """The n-step segment Function (X0, p, cp, s0, S) -> (Xf, Lf, Q) of the module docstring."""
    n = int(n)
    if n < 1:
        raise ValueError(f"a segment needs at least one step, got {n}")
    key = ("segment", maps.structure_key(), n)
    fn = _CACHE.get(key)
    if fn is None:
        b = block_size(n)
        nb = n // b
        blk = rk4_block(maps, b)
        lw = lvlh_weights(maps)
        X0 = ca.MX.sym("X0", maps.nx)
        p = ca.MX.sym("p", maps.model.np)
        cp = ca.MX.sym("cp", maps.ncp)
        s0 = ca.MX.sym("s0")
        S = ca.MX.sym("S")
        h = S / n
        if nb == 1:
            Xf, q = blk(X0, ca.MX.zeros(4), p, cp, s0, h)
        else:
            acc = blk.mapaccum(f"acc{nb}", nb, [0, 1], [0, 1])
            s_blocks = s0 + (b * h) * ca.DM(np.arange(nb)).T
            Xs, qs = acc(X0, ca.MX.zeros(4), p, cp, s_blocks, h)
            Xf, q = Xs[:, -1], qs[:, -1]
        _, w0 = lw(X0, s0, cp)
        Lf, wf = lw(Xf, s0 + S, cp)
        Q = q + h / 2 * (wf - w0)  # left sums -> trapezoid rule over the n + 1 nodes
        fn = ca.Function(f"seg_{maps.name}_{n}", [X0, p, cp, s0, S], [Xf, Lf, Q],
                         ["X0", "p", "cp", "s0", "S"], ["Xf", "Lf", "Q"])
        _CACHE[key] = fn
    return fn


def chain(maps: ModelMaps, n: int, count: int) -> ca.Function:
    """``count`` consecutive equal n-step segments from X0: (X0, p, cp, s0, S) -> (Xf (nx, count),
    Lf (6, count), Q (4, count)), column k the end of segment k (each of length S)."""
    key = ("chainseg", maps.structure_key(), int(n), int(count))
    fn = _CACHE.get(key)
    if fn is None:
        seg = segment(maps, n)
        X0 = ca.MX.sym("X0", maps.nx)
        p = ca.MX.sym("p", maps.model.np)
        cp = ca.MX.sym("cp", maps.ncp)
        s0 = ca.MX.sym("s0")
        S = ca.MX.sym("S")
        if count == 1:
            outs = seg(X0, p, cp, s0, S)
        else:
            acc = seg.mapaccum(f"segacc{count}", int(count), [0], [0])
            outs = acc(X0, p, cp, s0 + S * ca.DM(np.arange(count)).T, S)
        fn = ca.Function(f"chain_{maps.name}_{n}x{count}", [X0, p, cp, s0, S], list(outs),
                         ["X0", "p", "cp", "s0", "S"], ["Xf", "Lf", "Q"])
        _CACHE[key] = fn
    return fn


def segment_map(maps: ModelMaps, n: int, count: int) -> ca.Function:
    """``count`` independent n-step segments (multiple shooting): inputs X0 (nx, count),
    p (np), cp (ncp), s0 (1, count), S (scalar) -> Xf, Lf, Q with one column per segment."""
    key = ("segmap", maps.structure_key(), int(n), int(count))
    fn = _CACHE.get(key)
    if fn is None:
        fn = segment(maps, n).map(f"segmap_{maps.name}_{n}x{count}", "serial", int(count), [1, 2, 4], [])
        _CACHE[key] = fn
    return fn


def propagate_numeric(maps: ModelMaps, X0, s0: float, S: float, n: int) -> np.ndarray:
    """Model state after one n-step segment, numerically (the same discrete map as the NLPs)."""
    Xf, _, _ = segment(maps, n)(np.asarray(X0, float), maps.p, maps.cp_values(), s0, S)
    return np.array(Xf).ravel()


__all__ = ["segment", "chain", "segment_map", "rk4_block", "weighted_rows", "lvlh_weights", "block_size", "propagate_numeric", "BLOCKS"]
