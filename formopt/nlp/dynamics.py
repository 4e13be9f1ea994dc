"""The state algebra an impulsive transcription is written in: CasADi segment maps, or Taylor
chains with compiled sensitivities.

:class:`formopt.nlp.keeping.DeputyTranscription` writes a deputy's trajectory once, against
the few operations below, and gets either of two engines:

- :class:`SegmentDynamics`: states are MX expressions of the decisions, stretches of RK4 are
  the segment maps of :mod:`formopt.nlp.segments`; nlpsol differentiates the graph (CasADi's AD).
- :class:`TaylorDynamics`: states are :class:`formopt.nlp.taylor.State` objects of a
  :class:`formopt.nlp.taylor.Chain` (order 0: the plain map compiled; orders 1 and 2: Taylor
  polynomials about zbar for the auxiliary NLPs that give nlpsol its exact derivatives).

Operations: ``start(x0_of)``, ``segment(X, s_a, S, n, every)`` (end state and LVLH samples every
``every`` steps, the start included), ``chain_q`` / ``chain_l`` (quadratures / LVLH states at the
ends of ``count`` equal sub-segments of ``q`` steps), ``jump(X, fn)`` (an impulse: fn(X, z)),
``lvlh(X, s)`` and ``state(X)`` (the model state as an MX expression, for algebraic
requirements such as the energy difference). Both engines take the same RK4 steps, so the
same NLP has the same optimum (tests/test_taylor.py).
"""
from __future__ import annotations

from typing import Callable, Optional

import casadi as ca

from . import taylor
from .lvlh_sx import ModelMaps
from .segments import chain, lvlh_weights, segment


class SegmentDynamics:
    """States as MX expressions, RK4 by the segment maps (CasADi differentiates). ``z``: the
    decisions the jumps read (passed to ``fn(X, z)``)."""

    order = None

    def __init__(self, maps: ModelMaps, p, cp, z):
        self.maps, self.p, self.cp, self.z = maps, p, cp, z

    def start(self, x0_of: Callable):
        return x0_of(self.z)

    def lvlh(self, X, s):
        return lvlh_weights(self.maps)(X, s, self.cp)[0]

    def state(self, X):
        return X

    def jump(self, X, fn: Callable):
        return fn(X, self.z)

    def segment(self, X, s_a, S, n: int, every: Optional[int] = None):
        if not every:
            Xf, _, _ = segment(self.maps, n)(X, self.p, self.cp, s_a, S)
            return Xf, []
        k, r = n // every, n % every
        samples = [(0, self.lvlh(X, s_a))]
        Xs, Lf, _ = chain(self.maps, every, k)(X, self.p, self.cp, s_a, S * every / n)
        samples += [((j + 1) * every, Lf[:, j]) for j in range(k)]
        Xf = Xs[:, -1]
        if r:
            Xf, _, _ = segment(self.maps, r)(Xf, self.p, self.cp, s_a + S * (k * every) / n, S * r / n)
        return Xf, samples

    def chain_q(self, X, s_a, S_sub, q: int, count: int):
        return chain(self.maps, q, count)(X, self.p, self.cp, s_a, S_sub)[2]

    def chain_l(self, X, s_a, S_sub, q: int, count: int):
        return chain(self.maps, q, count)(X, self.p, self.cp, s_a, S_sub)[1]


class TaylorDynamics:
    """States of a :class:`formopt.nlp.taylor.Chain` in the decisions ``z`` about ``zbar``."""

    def __init__(self, maps: ModelMaps, p, cp, z, zbar, order: int):
        self.order = int(order)
        self.chain = taylor.Chain(maps, z, zbar, order, p, cp)

    @property
    def k_syms(self) -> list:
        return self.chain.k_syms

    @property
    def k_vals(self) -> list:
        return self.chain.k_vals

    def start(self, x0_of: Callable):
        return self.chain.start(x0_of)

    def lvlh(self, X, s):
        return self.chain.lvlh(X, s)[0]

    def state(self, X):
        return X.poly

    def jump(self, X, fn: Callable):
        return self.chain.jump(X, fn)

    def segment(self, X, s_a, S, n: int, every: Optional[int] = None):
        k = n // every if every else 0
        ends = [every * (j + 1) for j in range(k)]
        end, samples = self.chain.run(X, s_a, S / n, n, ends)
        if not every:
            return end, []
        return end, [(0, self.lvlh(X, s_a))] + [(e, samples[e][0]) for e in ends]

    def chain_q(self, X, s_a, S_sub, q: int, count: int):
        ends = [q * (j + 1) for j in range(count)]
        h = S_sub / q
        _, samples = self.chain.run(X, s_a, h, q * count, ends)
        return taylor.quadratures(self.chain.lvlh(X, s_a)[1], samples, ends, h)

    def chain_l(self, X, s_a, S_sub, q: int, count: int):
        ends = [q * (j + 1) for j in range(count)]
        _, samples = self.chain.run(X, s_a, S_sub / q, q * count, ends)
        return ca.horzcat(*[samples[e][0] for e in ends])


__all__ = ["SegmentDynamics", "TaylorDynamics"]
