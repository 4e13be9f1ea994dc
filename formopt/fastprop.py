"""Fast fixed-step truth propagation: a Stoermer-Cowell multistep scheme generated with CasADi.

Dynamics (the truth model, :mod:`formopt.models.truth`): chief and deputy each in ECI under
two-body + J2 gravity, Ginn Eq. 3.20 added to Eq. 3.5 (Eq. 3.27-3.28; book Eq. 4.93)::

    r'' = g(r) = -mu r / |r|^3 [1 + 3/2 J2 (Re/|r|)^2 (1 - 5 z^2/|r|^2)]   (x, y components)
    z'' =        -mu z / |r|^3 [1 + 3/2 J2 (Re/|r|)^2 (3 - 5 z^2/|r|^2)]

Units km, s, rad. The acceleration depends on position only, so the second-order form is
integrated directly (no velocity in the force evaluation).

Scheme ("sc<p>", Stoermer-Cowell PECE of order p, k = p - 1 back values; Hairer, Norsett &
Wanner, *Solving ODEs I*, Sec. III.10). With a fixed step h, t_n = n h and a_n = g(r_n):

- predictor (explicit Stoermer, k points):   r* = 2 r_n - r_{n-1} + h^2 sum_{i<k} s_i a_{n-i}
- evaluate:                                  a* = g(r*)
- corrector (implicit Cowell, k+1 points):   r_{n+1} = 2 r_n - r_{n-1} + h^2 (c_0 a* + sum c_{i+1} a_{n-i})
- evaluate:                                  a_{n+1} = g(r_{n+1})
- velocity at output samples:                v_n = (r_n - r_{n-1}) / h + h sum_{i<k} w_i a_{n-i}

The weights are integrals of Lagrange polynomials on the integer nodes (computed here in exact
rational arithmetic, :func:`formopt.multistep.lagrange_weights`): s_i and c_i integrate against the kernel
(1 - |s|) on [-1, 1] (r(t+h) - 2 r(t) + r(t-h) = h^2 int (1-|s|) a(t + s h) ds), w_i against
(1 + s) on [-1, 0] (Taylor's formula with integral remainder). The predictor error enters the
corrector multiplied by h^2 c_0 dg/dr, so the PECE pair has the corrector's order p = k + 1.
Two force evaluations per step. Round-off: the state carries d_n = r_n - r_{n-1} (summed form),
not r_{n-1}, and the accelerations are stored pre-multiplied by h^2 (g is linear in mu, so
g(r; h^2 mu) costs nothing extra).

Start: the k - 1 back values r_{-1} .. r_{-(k-1)} are first guessed with one classical RK4 step
backwards per step, then refined by a fixed number of sweeps of the implicit start formula
r_{-j} = r_0 - j h v_0 + h^2 sum_i W_ji a_{-i}, W_ji = int_0^{-j} (-j - s) L_i(s) ds (the
double integral of the polynomial interpolating a on the start window); each sweep gains a
factor ~ (k h)^2 |dg/dr| (about 10 for the default steps), so the start error is at the level
of the scheme's own truncation error. All samples, including those in the first k steps, then
come from the multistep loop, and sample 0 is the initial state exactly.

Relative form (the kernels of :func:`propagate_truth`, ``relative=True``): the deputy is
integrated as its ECI offset d = r_d - r_c from the chief, d'' = g(r_c + d) - g(r_c), the
two-body part of that difference in Encke's cancellation-free form (:func:`twobody_difference`),
and D_0 comes from the start formula, not from differencing two back values. Measured against an 80-bit reference (e = 0.7, 10 orbits,
notes/propagation_accuracy.md): the absolute form has a round-off floor of 0.24-0.6 mm that
grows with the step count; the relative form 1e-5 .. 1e-4 mm.

Error control (:func:`propagate_truth`, :func:`estimate_error`): step doubling. A coarse run at
twice the step on a subset of the samples gives the fine run's truncation error as
|fine - coarse| / (2^8 - 1) (8 = the lowest measured order of the relative position), plus an
empirical round-off bound (:func:`roundoff_bound_km`); the step count is raised until the
estimate is below a tenth of ``tol_km`` and remembered for the same inputs. The estimate is
``Trajectory.integration_error_km``; measured 3.7-5.2 times the true error (thesis case, e = 0.6
and 0.7 pairs over 10 and 100 orbits, LEO over 30 days). Cost: the coarse run, about half the
fine one.

Chief and deputy use one step sequence (one system, or the same kernel for every deputy of a
Monte Carlo batch, where the chief is integrated once: a fixed-step method applied to
decoupled bodies with identical steps is the same as applied to the stacked system), so their
truncation errors cancel in the relative state (shared/PERFORMANCE.md: 200-1000x below the
absolute error).

Time scaling: the built Function takes p = [mu, re, j2, span]; h = span / n_steps inside, so
one compiled Function serves every chief and body for a given (order, columns, samples, steps
per sample). The loop lives inside CasADi (``mapaccum`` over blocks of unrolled steps, ``fold``
for long sample intervals) and is compiled by :func:`formopt.jit.compiled`.

Step count (:func:`steps_per_orbit`) comes from an accuracy target, see its docstring; the
step must divide the sample interval, so n_steps = (samples - 1) * m with the smallest integer
m reaching the target.

Public API:

- ``propagate_truth(chief, x0_lvlh, orbits=5, samples=1001, rate="exact", tol_km=1e-6,
  error_control=True)`` -> :class:`formopt.propagate.Trajectory` (method "sc10-compiled", or
  "sc10" uncompiled; ``integration_error_km``, ``steps_per_orbit``); what
  :func:`formopt.propagate.propagate` runs for the truth model by default;
- ``propagate_batch(chief, X0_lvlh (N, 6), orbits, rate="exact", tol_km=1e-6)`` -> final LVLH
  states (N, 6); ``propagate_batch_grid(..., samples)`` -> :class:`Batch` with every sample
  (still the absolute form and the step rule alone, no error estimate: Monte Carlo at 5-orbit
  spans, where the absolute form's floor is ~1e-3 mm);
- ``steps_per_orbit`` / ``steps_per_sample``: the step-count rule; ``build`` / ``kernel``: the
  CasADi Function and its cached (compiled) evaluator.

Measured (bench/bench_propagation.py, notes/propagation_accuracy.md; Ginn Example 1, 5 orbits,
1001 samples, loaded 2-core VM): the default `propagate` (this module with error control, LVLH
in and out) 2.7 ms at 7e-6 mm, 1.2x heyoka at equal accuracy and 1.5x heyoka at 0.15 mm;
integration core 0.6 ms (fine run), 0.86 ms with the coarse run; 100 orbits at e = 0.7: 0.01 mm
in 0.1 s; Monte Carlo (relative form) ~6 000 cases/s.
"""
from __future__ import annotations

import functools
import hashlib
import math
import os
import platform
import threading
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from . import jit
from .cache import register
from .elements import Chief
from .frames import RATES, eci_to_lvlh_batch, lvlh_dcm, lvlh_rate
from .multistep import ORDERS, cowell_weights, start_weights, stormer_weights, velocity_weights
from .trajectory import Trajectory

DEFAULT_ORDER = 10
DEFAULT_TOL_KM = 1e-6   # target max relative-position error (km): 1 mm
START_SWEEPS = 4
UNROLL_BUDGET = 10  # steps x columns unrolled per loop iteration of the generated code
BATCH_DEPUTIES = 4  # deputy offsets integrated beside the chief in one Monte Carlo kernel call
BATCH_COLUMNS = BATCH_DEPUTIES + 1

_FUNCTIONS: dict = {}
_LOCK = threading.Lock()


# multistep weights: formopt.multistep (exact rationals, tabulated for ORDERS)


# --------------------------------------------------------------------------- force model
def gravity(r, mu, re, j2):
    """Two-body + J2 acceleration (Ginn Eq. 3.20 + 3.5) of one ECI position, as SX.

    One division and one square root. Linear in mu: called with h^2 mu it returns h^2 g.
    """
    x, y, z = r[0], r[1], r[2]
    ir2 = 1.0 / (x * x + y * y + z * z)
    m3 = mu * ir2 * ca.sqrt(ir2)
    k = 1.5 * j2 * re * re * ir2
    z2 = 5.0 * z * z * ir2
    cxy = m3 * (1.0 + k * (1.0 - z2))
    return ca.vertcat(-cxy * x, -cxy * y, -m3 * (1.0 + k * (3.0 - z2)) * z)


def _forces(R, p, cols: int, relative: bool = False):
    """Accelerations of the stacked columns of R. ``relative``: column 0 is the chief's ECI
    position r_c, the others deputy offsets d = r_d - r_c, whose acceleration is
    g(r_c + d) - g(r_c) (the relative form of Ginn Eq. 3.27-3.28: d'' = g(r_d) - g(r_c))."""
    if not relative:
        return ca.vertcat(*[gravity(R[3 * j:3 * j + 3], p[0], p[1], p[2]) for j in range(cols)])
    mu, re, j2 = p[0], p[1], p[2]
    x, y, z = R[0], R[1], R[2]
    ir2 = 1.0 / (x * x + y * y + z * z)
    m3 = mu * ir2 * ca.sqrt(ir2)
    k = 1.5 * j2 * re * re * ir2
    z2 = 5.0 * z * z * ir2
    jxy, jz = m3 * k * (1.0 - z2), m3 * k * (3.0 - z2)   # the chief's J2 term: -(jxy x, jxy y, jz z)
    out = [ca.vertcat(-(m3 + jxy) * x, -(m3 + jxy) * y, -(m3 + jz) * z)]
    for j in range(1, cols):
        dx, dy, dz = R[3 * j], R[3 * j + 1], R[3 * j + 2]
        xd, yd, zd = x + dx, y + dy, z + dz
        # Encke (twobody_difference) with the chief's 1/|r_c|^2 reused: one sqrt, one division
        q = (dx * (x + xd) + dy * (y + yd) + dz * (z + zd)) * ir2
        sq = ca.sqrt(1.0 + q)
        s3 = (1.0 + q) * sq
        inv = 1.0 / (s3 * (s3 + 1.0))
        F = q * (3.0 + q * (3.0 + q)) * inv
        is3 = inv * (s3 + 1.0)                      # (1 + q)^(-3/2) = |r_c|^3 / |r_d|^3
        ir2d = ir2 * is3 * sq                       # 1 / |r_d|^2
        kd = 1.5 * j2 * re * re * ir2d
        z2d = 5.0 * zd * zd * ir2d
        m3d = m3 * is3
        jxyd, jzd = m3d * kd * (1.0 - z2d), m3d * kd * (3.0 - z2d)
        out.append(ca.vertcat(-m3 * (dx - F * xd) - (jxyd * xd - jxy * x),
                              -m3 * (dy - F * yd) - (jxyd * yd - jxy * y),
                              -m3 * (dz - F * zd) - (jzd * zd - jz * z)))
    return ca.vertcat(*out)


def j2_part(r, mu, re, j2):
    """The J2 term of :func:`gravity` alone (Ginn Eq. 3.20)."""
    x, y, z = r[0], r[1], r[2]
    ir2 = 1.0 / (x * x + y * y + z * z)
    m3k = mu * ir2 * ca.sqrt(ir2) * 1.5 * j2 * re * re * ir2
    z2 = 5.0 * z * z * ir2
    return ca.vertcat(-m3k * (1.0 - z2) * x, -m3k * (1.0 - z2) * y, -m3k * (3.0 - z2) * z)


def twobody_difference(rc, d, mu):
    """-mu (rc + d)/|rc + d|^3 + mu rc/|rc|^3 without cancellation (Encke's method; Battin,
    *An Introduction to the Mathematics and Methods of Astrodynamics*, Sec. 9.2):
    = -mu/|rc|^3 [d - F(q) (rc + d)], q = d.(2 rc + d)/|rc|^2, F = 1 - (1 + q)^(-3/2) written as
    q (3 + 3q + q^2) / ((1 + q)^(3/2) ((1 + q)^(3/2) + 1)). Computed as the plain difference,
    its rounding (eps |g| per step, integrated twice) was the relative-position floor left by
    the relative form: 3e-4 .. 2e-3 mm over 10 orbits at e = 0.7 (measured)."""
    rc2 = ca.dot(rc, rc)
    q = ca.dot(d, 2.0 * rc + d) / rc2
    s3 = (1.0 + q) * ca.sqrt(1.0 + q)
    F = q * (3.0 + q * (3.0 + q)) / (s3 * (s3 + 1.0))
    return -(mu / (rc2 * ca.sqrt(rc2))) * (d - F * (rc + d))


def _tree_sum(terms: list):
    """Pairwise sum (shorter dependency chains in the generated code than a running sum)."""
    while len(terms) > 1:
        terms = [terms[i] + terms[i + 1] if i + 1 < len(terms) else terms[i] for i in range(0, len(terms), 2)]
    return terms[0]


def _split_rv(x, cols: int):
    r = ca.vertcat(*[x[6 * j:6 * j + 3] for j in range(cols)])
    v = ca.vertcat(*[x[6 * j + 3:6 * j + 6] for j in range(cols)])
    return r, v


def _join_rv(r, v, cols: int):
    return ca.vertcat(*[ca.vertcat(r[3 * j:3 * j + 3], v[3 * j:3 * j + 3]) for j in range(cols)])


# --------------------------------------------------------------------------- scheme pieces
def state_size(cols: int, k: int, relative: bool = False) -> int:
    """Length of the multistep state [R, D, A_0 .. A_{k-1}] (the same in both forms)."""
    return 3 * cols * (k + 2)


def _sc_step_expr(s, p, cols: int, k: int, relative: bool = False):
    """One PECE step on the state s = [R, D, A_0 .. A_{k-1}] (A = h^2 a), p = [h^2 mu, re, j2].

    ``relative``: the deputy columns hold offsets from the chief (column 0), see :func:`_forces`.
    (Kahan-compensated sums D += h^2 (...), R += D were tried on top of the relative form:
    errors unchanged to 3 digits at e = 0.7 over 10 and 100 orbits, so they are not used.)"""
    S = [float(c) for c in stormer_weights(k)]
    C = [float(c) for c in cowell_weights(k + 1)]
    n3 = 3 * cols
    R, D = s[:n3], s[n3:2 * n3]
    A = [s[(2 + i) * n3:(3 + i) * n3] for i in range(k)]
    # oldest terms first, the newest acceleration last: it is the one the previous step just made
    Dp = (D + _tree_sum([S[i] * A[i] for i in range(k - 1, 0, -1)])) + S[0] * A[0]
    Ap = _forces(R + Dp, p, cols, relative)
    Dc = (D + _tree_sum([C[i + 1] * A[i] for i in range(k - 1, -1, -1)])) + C[0] * Ap
    Rc = R + Dc
    return ca.vertcat(Rc, Dc, _forces(Rc, p, cols, relative), *A[:k - 1])


def _sc_output_expr(s, h, cols: int, k: int):
    """[r, v] per column from the multistep state (velocity formula of the module docstring)."""
    G = [float(c) for c in velocity_weights(k)]
    n3 = 3 * cols
    R, D = s[:n3], s[n3:2 * n3]
    A = [s[(2 + i) * n3:(3 + i) * n3] for i in range(k)]
    return _join_rv(R, (D + _tree_sum([G[i] * A[i] for i in range(k - 1, -1, -1)])) / h, cols)


@functools.lru_cache(maxsize=None)
def _step_fn(cols: int, k: int, relative: bool) -> ca.Function:
    """SX Function (s, p) -> s' of one :func:`_sc_step_expr` step, built once per structure.

    Unrolled blocks call it on SX arguments, which expands it inside CasADi (the same
    expression graph and generated C as writing the steps out in Python, measured: identical
    source hashes, so already compiled libraries are found again), at a fraction of the Python
    cost of building every step's expressions again."""
    s = ca.SX.sym("s", state_size(cols, k, relative))
    p = ca.SX.sym("p", 3)
    return ca.Function("sc_step", [s, p], [_sc_step_expr(s, p, cols, k, relative)])


@functools.lru_cache(maxsize=None)
def _out_fn(cols: int, k: int) -> ca.Function:
    """SX Function (s, h) -> [r, v] per column (:func:`_sc_output_expr`)."""
    s = ca.SX.sym("s", state_size(cols, k))
    h = ca.SX.sym("h")
    return ca.Function("sc_out", [s, h], [_sc_output_expr(s, h, cols, k)])


@functools.lru_cache(maxsize=256)
def _block(cols: int, k: int, samples_per_block: int, steps_per_sample: int, relative: bool = False) -> ca.Function:
    """SX Function (s, p, h) -> (s', Y): ``samples_per_block`` samples of ``steps_per_sample``
    unrolled steps each, Y (6 cols x samples_per_block) the samples."""
    s0 = ca.SX.sym("s", state_size(cols, k, relative))
    p = ca.SX.sym("p", 3)
    h = ca.SX.sym("h")
    step, out = _step_fn(cols, k, relative), _out_fn(cols, k)
    s, ys = s0, []
    for _ in range(samples_per_block):
        for _ in range(steps_per_sample):
            s = step(s, p)
        ys.append(out(s, h))
    tag = "r" if relative else ""
    return ca.Function(f"sc_block{tag}_{cols}_{samples_per_block}x{steps_per_sample}", [s0, p, h], [s, ca.horzcat(*ys)])


@functools.lru_cache(maxsize=256)
def _steps_block(cols: int, k: int, steps: int, relative: bool = False) -> ca.Function:
    """SX Function (s, p) -> s' of ``steps`` unrolled steps (no output)."""
    s0 = ca.SX.sym("s", state_size(cols, k, relative))
    p = ca.SX.sym("p", 3)
    step = _step_fn(cols, k, relative)
    s = s0
    for _ in range(steps):
        s = step(s, p)
    tag = "r" if relative else ""
    return ca.Function(f"sc_steps{tag}_{cols}_{steps}", [s0, p], [s])


@functools.lru_cache(maxsize=None)
def _force_fn(cols: int) -> ca.Function:
    """SX Function (R, p) -> the absolute-form accelerations of :func:`_forces` (called on SX
    arguments it expands to the same expressions, built once)."""
    r = ca.SX.sym("r", 3 * cols)
    p = ca.SX.sym("p", 3)
    return ca.Function(f"forces_abs_{cols}", [r, p], [_forces(r, p, cols)])


@functools.lru_cache(maxsize=None)
def _rk4_back(cols: int) -> ca.Function:
    """Classical RK4 step of [R, V] with step -h (the start guess)."""
    y = ca.SX.sym("y", 6 * cols)
    p = ca.SX.sym("p", 3)
    h = ca.SX.sym("h")
    n3 = 3 * cols

    force = _force_fn(cols)

    def f(z):
        return ca.vertcat(z[n3:], force(z[:n3], p))

    k1 = f(y)
    k2 = f(y - h / 2 * k1)
    k3 = f(y - h / 2 * k2)
    k4 = f(y - h * k3)
    return ca.Function(f"rk4_back_{cols}", [y, p, h], [y - h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


@functools.lru_cache(maxsize=None)
def _start_sweep(cols: int, k: int) -> ca.Function:
    """SX Function (R, r0, v0, p, h) -> R': one sweep of the implicit start formula.

    R (3 cols x k): columns r_0, r_{-1}, .., r_{-(k-1)}; p = [h^2 mu, re, j2]."""
    n3 = 3 * cols
    R = ca.SX.sym("R", n3, k)
    r0 = ca.SX.sym("r0", n3)
    v0 = ca.SX.sym("v0", n3)
    p = ca.SX.sym("p", 3)
    h = ca.SX.sym("h")
    W = [[float(c) for c in row] for row in start_weights(k)]
    force = _force_fn(cols)
    A = [force(R[:, i], p) for i in range(k)]
    cols_new = [r0] + [r0 - j * h * v0 + _tree_sum([W[j][i] * A[i] for i in range(k)]) for j in range(1, k)]
    return ca.Function(f"sc_start_sweep_{cols}", [R, r0, v0, p, h], [ca.horzcat(*cols_new)])


@functools.lru_cache(maxsize=None)
def _forces_map(cols: int, k: int) -> ca.Function:
    rr = ca.SX.sym("r", 3 * cols)
    q = ca.SX.sym("p", 3)
    return ca.Function(f"forces_{cols}", [rr, q], [_forces(rr, q, cols)]).map(k)


def _start_state(x0, p, h, cols: int, k: int):
    """MX: the multistep state at t = 0 from x0 = [r, v] per column (module docstring, Start)."""
    n3 = 3 * cols
    R0, V0 = _split_rv(x0, cols)
    ps = ca.vertcat(h * h * p[0], p[1], p[2])
    back = _rk4_back(cols).mapaccum("rk4_back_chain", k - 1)
    Y = back(ca.vertcat(R0, V0), ca.repmat(p, 1, k - 1), ca.repmat(h, 1, k - 1))
    R = ca.horzcat(R0, Y[:n3, :])
    sweep = _start_sweep(cols, k).fold(START_SWEEPS)
    n = START_SWEEPS
    R = sweep(R, ca.repmat(R0, 1, n), ca.repmat(V0, 1, n), ca.repmat(ps, 1, n), ca.repmat(h, 1, n))
    A = _forces_map(cols, k)(R, ca.repmat(ps, 1, k))
    # D_0 = r_0 - r_{-1} from the start formula itself (h v_0 - h^2 sum_i W_1i a_{-i}), not as a
    # difference of two ~|r| numbers: that difference carries eps |r| (1e-12 km at 7000 km), i.e.
    # a velocity error eps |r| / h that grows with the step count (measured: 3.8 mm over 10 orbits
    # at e = 0.7 between 9200 and 18 400 steps per orbit, when formed as R0 - R[:, 1])
    W1 = [float(c) for c in start_weights(k)[1]]
    D0 = h * V0 - _tree_sum([W1[i] * A[:, i] for i in range(k)])
    return ca.vertcat(R0, D0, ca.vec(A)), ps


def _largest_divisor(n: int, cap: int) -> int:
    return max(d for d in range(1, min(n, cap) + 1) if n % d == 0)


def _to_relative(s, cols: int, k: int, d0, dv0, h):
    """The absolute multistep state s = [R, D, A_0..A_{k-1}] with the deputy columns made
    offsets from column 0 (the chief). The offsets' position is
    d0 exactly and their D = h dv0 - sum_i W_1i (A_d - A_c)_i (the start formula applied to the
    offsets, so no eps |r| enters from differencing absolute values)."""
    n3 = 3 * cols
    blocks = [s[b * n3:(b + 1) * n3] for b in range(k + 2)]
    dA = [ca.vertcat(*[blk[3 * j:3 * j + 3] - blk[0:3] for j in range(1, cols)]) for blk in blocks[2:]]
    W1 = [float(c) for c in start_weights(k)[1]]
    dD = h * dv0 - _tree_sum([W1[i] * dA[i] for i in range(k)])
    parts = [ca.vertcat(blocks[0][0:3], d0), ca.vertcat(blocks[1][0:3], dD)]
    parts += [ca.vertcat(blocks[2 + i][0:3], dA[i]) for i in range(k)]
    return ca.vertcat(*parts)


def build(order: int, cols: int, samples: int, steps_per_sample: int, relative: bool = False) -> ca.Function:
    """Uncompiled CasADi Function (x0, p) -> X of the sc<order> scheme (cached per arguments).

    x0 (6 cols): [r, v] of each body stacked; p = [mu, re, j2, span]; X (6 cols x samples):
    the states at the uniform samples t_j = j span / (samples - 1), column 0 = x0.
    ``relative``: body 0 is the chief in ECI, the others are given, integrated and returned as
    offsets [r_d - r_c, v_d - v_c] (the sums R + D then carry km-sized numbers, not 7000 km
    ones, and the offset force has no cancellation, :func:`_forces`; measured over 10 orbits
    at e = 0.7 against the 80-bit reference, 4600-18 400 steps per orbit: round-off floor
    0.24-0.6 mm in the absolute form, 1e-5 .. 1e-4 mm in this one).
    """
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order}")
    key = (order, cols, samples, steps_per_sample, relative)
    if key in _FUNCTIONS:
        return _FUNCTIONS[key]
    if len(_FUNCTIONS) > 128:
        _FUNCTIONS.pop(next(iter(_FUNCTIONS)))
    k = order - 1
    m = steps_per_sample
    x0 = ca.MX.sym("x0", 6 * cols)
    pp = ca.MX.sym("p", 4)
    h = pp[3] / ((samples - 1) * m)
    if relative:
        xa = ca.vertcat(x0[:6], *[x0[6 * j:6 * j + 6] + x0[:6] for j in range(1, cols)])
        s0, ps = _start_state(xa, pp[:3], h, cols, k)
        s0 = _to_relative(s0, cols, k, ca.vertcat(*[x0[6 * j:6 * j + 3] for j in range(1, cols)]),
                          ca.vertcat(*[x0[6 * j + 3:6 * j + 6] for j in range(1, cols)]), h)
    else:
        s0, ps = _start_state(x0, pp[:3], h, cols, k)
    budget = max(1, UNROLL_BUDGET // cols)
    if m <= budget:
        u = _largest_divisor(samples - 1, max(1, budget // m))
        loop = _block(cols, k, u, m, relative).mapaccum("loop", (samples - 1) // u)
        nb = (samples - 1) // u
        _, Y = loop(s0, ca.repmat(ps, 1, nb), ca.repmat(h, 1, nb))
    else:
        b = _largest_divisor(m, budget)
        ss = ca.MX.sym("s", s0.shape[0])
        pm = ca.MX.sym("p", ps.shape[0])
        hm = ca.MX.sym("h")
        inner = _steps_block(cols, k, b, relative).fold(m // b)
        s1 = inner(ss, ca.repmat(pm, 1, m // b))
        sample = ca.Function("sc_sample", [ss, pm, hm], [s1, _output_fn(cols, k, relative)(s1, hm)])
        loop = sample.mapaccum("loop", samples - 1)
        _, Y = loop(s0, ca.repmat(ps, 1, samples - 1), ca.repmat(h, 1, samples - 1))
    tag = "r" if relative else ""
    fn = ca.Function(f"sc{order}{tag}_c{cols}_s{samples}_m{m}", [x0, pp], [ca.horzcat(x0, Y)], ["x0", "p"], ["X"])
    _FUNCTIONS[key] = fn
    return fn


@functools.lru_cache(maxsize=None)
def _output_fn(cols: int, k: int, relative: bool = False) -> ca.Function:
    s = ca.SX.sym("s", state_size(cols, k, relative))
    h = ca.SX.sym("h")
    return ca.Function(f"sc_out_{cols}", [s, h], [_sc_output_expr(s, h, cols, k)])


# --------------------------------------------------------------------------- evaluation
class Kernel:
    """A :func:`build` Function (compiled or not) called through a CasADi ``FunctionBuffer``.

    The buffer reads and writes numpy arrays in place: about 4 us per call, where a plain call
    costs ~50 us and turning a 12 x 1001 DM into numpy another ~1 ms (measured here).
    """

    def __init__(self, fn: ca.Function, method: str):
        self.fn = fn
        self.method = method
        self._x0 = np.zeros(fn.nnz_in(0))
        self._p = np.zeros(fn.nnz_in(1))
        self._out = np.zeros((fn.size2_out(0), fn.size1_out(0)))  # column-major X -> rows = samples
        self._buf, self._run = fn.buffer()
        self._buf.set_arg(0, memoryview(self._x0))
        self._buf.set_arg(1, memoryview(self._p))
        self._buf.set_res(0, memoryview(self._out))
        self._lock = threading.Lock()

    def __call__(self, x0: np.ndarray, p: np.ndarray) -> np.ndarray:
        """(samples, 6 cols) states for the stacked initial state x0 and p = [mu, re, j2, span]."""
        with self._lock:
            self._x0[:] = x0
            self._p[:] = p
            self._run()
            return self._out.copy()


# Kernels by structure, least recently used evicted (formopt.cache: FORMOPT_KERNEL_CACHE, default
# 32; a kernel holds its compiled Function and output buffers of samples x 6 cols doubles).
_KERNELS = register("kernel")


def kernel(order: int, cols: int, samples: int, steps_per_sample: int, use_jit: bool | None = None,
           relative: bool = False) -> Kernel:
    """Cached :class:`Kernel`; ``use_jit``: None follows ``FORMOPT_JIT`` (see :mod:`formopt.jit`)."""
    enabled = jit.jit_enabled() if use_jit is None else bool(use_jit)
    key = (order, cols, samples, steps_per_sample, enabled, relative)
    with _LOCK:
        k = _KERNELS.get(key)
        if k is None:
            fn = build(order, cols, samples, steps_per_sample, relative)
            cfn = jit.compiled(fn, enabled=enabled)
            method = f"sc{order}-compiled" if cfn is not fn else f"sc{order}"
            k = Kernel(cfn, method)
            _KERNELS[key] = k
        return k


def batch_kernel(order: int, cols: int, samples: int, steps_per_sample: int, n_chunks: int,
                 use_jit: bool | None = None, relative: bool = False) -> Kernel:
    """:func:`kernel` mapped (serially, inside CasADi) over ``n_chunks`` groups of ``cols``
    bodies; p is shared. x0: (6 cols n_chunks); result (n_chunks samples, 6 cols)."""
    base = kernel(order, cols, samples, steps_per_sample, use_jit, relative)
    enabled = jit.jit_enabled() if use_jit is None else bool(use_jit)
    # keyed by the base kernel's structure (not id(base.fn): an evicted base's id can be reused)
    key = ("map", (order, cols, samples, steps_per_sample, enabled, relative), n_chunks)
    with _LOCK:
        k = _KERNELS.get(key)
        if k is None:
            mapped = base.fn.map(f"{base.fn.name()}_map{n_chunks}", "serial", n_chunks, [1], [])
            k = Kernel(mapped, base.method)
            _KERNELS[key] = k
        return k


# --------------------------------------------------------------------------- fixed-chunk kernels
# Two compiled Functions per (order, columns), whatever the span, sample count, step or impulse
# schedule: a START kernel (x0, p, h) -> s0 (the multistep state at the first sample, relative
# form) and a CHUNK kernel (s, p, h) -> (s', Y) advancing the state CHUNK_STEPS steps, Y the
# [r, v] of every column after each step. The state is carried between calls; a caller keeps the
# outputs at its samples (every m-th step) and drops the overshoot of the last chunk. The step
# and output expressions are those of :func:`build` (same SX, same generated arithmetic): a run
# gives the numbers of the span kernel with the same step bit for bit (tests/test_fastprop.py).
CHUNK_STEPS = 40       # steps per small chunk call (a multiple of the unrolled block for 2 and 5 columns)
CHUNK_BIG_STEPS = 400  # steps per large chunk call (used while at least that many steps remain)


class Buffered:
    """A CasADi Function called through a ``FunctionBuffer`` on numpy arrays (every input and
    output dense; outputs copied out as (size2, size1) arrays: samples as rows)."""

    def __init__(self, fn: ca.Function, method: str):
        self.fn, self.method = fn, method
        self._in = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._out = [np.zeros((fn.size2_out(i), fn.size1_out(i))) for i in range(fn.n_out())]
        self._buf, self._run = fn.buffer()
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))
        self.lock = threading.Lock()

    def call(self, *args) -> list[np.ndarray]:
        """Outputs for the inputs (call under ``self.lock`` when shared between threads)."""
        for a, v in zip(self._in, args):
            a[:] = v
        self._run()
        return [o.copy() for o in self._out]


def _start_function(order: int, cols: int, name: str | None = None) -> ca.Function:
    """MX Function (x0, p, h) -> s0: x0 (6 cols) the chief's ECI state and the deputies' offsets
    (as :func:`build` with ``relative``), p = [mu, re, j2], h the step (s)."""
    k = order - 1
    x0 = ca.MX.sym("x0", 6 * cols)
    p = ca.MX.sym("p", 3)
    h = ca.MX.sym("h")
    xa = ca.vertcat(x0[:6], *[x0[6 * j:6 * j + 6] + x0[:6] for j in range(1, cols)])
    s0, _ = _start_state(xa, p, h, cols, k)
    s0 = _to_relative(s0, cols, k, ca.vertcat(*[x0[6 * j:6 * j + 3] for j in range(1, cols)]),
                      ca.vertcat(*[x0[6 * j + 3:6 * j + 6] for j in range(1, cols)]), h)
    return ca.Function(name or f"sc{order}r_start_c{cols}", [x0, p, h], [s0], ["x0", "p", "h"], ["s0"])


def _chunk_function(order: int, cols: int, steps: int = CHUNK_STEPS, name: str | None = None) -> ca.Function:
    """MX Function (s, ps, h) -> (s', Y): ``steps`` steps, ps = [h^2 mu, re, j2], Y (6 cols x
    steps) the [r, v] after each step (relative form)."""
    k = order - 1
    u = _largest_divisor(steps, max(1, UNROLL_BUDGET // cols))
    blk = _block(cols, k, u, 1, True)
    loop = blk.mapaccum("chunk_loop", steps // u)
    s = ca.MX.sym("s", state_size(cols, k, True))
    ps = ca.MX.sym("ps", 3)
    h = ca.MX.sym("h")
    n = steps // u
    S, Y = loop(s, ca.repmat(ps, 1, n), ca.repmat(h, 1, n))
    return ca.Function(name or f"sc{order}r_chunk_c{cols}_{steps}", [s, ps, h], [S[:, -1], Y], ["s", "ps", "h"],
                       ["s1", "Y"])


@functools.lru_cache(maxsize=None)
def code_stamp() -> str:
    """10 hex digits of SHA-256 over this module's source, the CasADi version, the C compiler and
    flags and the machine: everything the chunk kernels' generated C depends on. Part of their
    names, so a compiled library on disk is found by name (:func:`_chunk_compiled`) without
    building the Function and generating its C first (0.2-0.4 s a process, measured)."""
    h = hashlib.sha256(Path(__file__).read_bytes())
    for part in (ca.__version__, str(jit.find_compiler()), " ".join(jit.DEFAULT_FLAGS), platform.machine(),
                 platform.system()):
        h.update(b"\0" + part.encode())
    return h.hexdigest()[:10]


def _chunk_compiled(name: str, builder, enabled: bool, order: int) -> Buffered:
    """A chunk-engine kernel: ``builder(name)`` compiled by :func:`formopt.jit.compiled`, or, when
    jit's library of that name is already in the cache directory, that library loaded directly
    (touched, as jit does: last use for its LRU pruning). Names carry :func:`code_stamp`, so a
    library of the same name was generated from the same code."""
    if enabled and jit.find_compiler() is not None:
        full = f"{name}_{code_stamp()}"
        want = len(full) + 1 + jit.KEY_CHARS + 3
        try:
            found = sorted(p for p in jit.cache_dir().glob(f"{full}_*.so") if len(p.name) == want and jit.is_own_file(p.name))
        except OSError:
            found = []
        for path in found:
            try:
                os.utime(path)
                return Buffered(ca.external(full, str(path)), f"sc{order}-compiled")
            except (OSError, RuntimeError):  # pruned meanwhile, or unloadable: build below
                continue
        fn = builder(full)
    else:
        fn = builder(name)
    cfn = jit.compiled(fn, enabled=enabled)
    return Buffered(cfn, f"sc{order}-compiled" if cfn is not fn else f"sc{order}")


def chunk_kernels(order: int = DEFAULT_ORDER, cols: int = 2, use_jit: bool | None = None) -> tuple[Buffered, ...]:
    """The (start, small chunk, large chunk) :class:`Buffered` kernels of ``order`` and ``cols``
    (cached, compiled unless ``use_jit`` is False or ``FORMOPT_JIT=0``)."""
    enabled = jit.jit_enabled() if use_jit is None else bool(use_jit)
    key = ("chunk", order, cols, CHUNK_STEPS, CHUNK_BIG_STEPS, enabled)
    with _LOCK:
        kk = _KERNELS.get(key)
        if kk is None:
            kk = (_chunk_compiled(f"sc{order}r_start_c{cols}", lambda n: _start_function(order, cols, n), enabled, order),
                  _chunk_compiled(f"sc{order}r_chunk_c{cols}_{CHUNK_STEPS}",
                                  lambda n: _chunk_function(order, cols, CHUNK_STEPS, n), enabled, order),
                  _chunk_compiled(f"sc{order}r_chunk_c{cols}_{CHUNK_BIG_STEPS}",
                                  lambda n: _chunk_function(order, cols, CHUNK_BIG_STEPS, n), enabled, order))
            _KERNELS[key] = kk
            _CHUNK_BUILDS[0] += 1
        return kk


_CHUNK_BUILDS = [0]  # chunk-kernel sets built in this process (tests: no new kernel per schedule)


def chunk_builds() -> int:
    """How many (start, chunk) kernel sets this process has built (compiled or loaded)."""
    return _CHUNK_BUILDS[0]


def run_uniform(x0: np.ndarray, body_params, h: float, n_steps: int, every: int, order: int = DEFAULT_ORDER,
                cols: int = 2, use_jit: bool | None = None) -> tuple[np.ndarray, str]:
    """States (n_steps // every + 1, 6 cols) at steps 0, every, 2 every, .., n_steps of step h
    (s) from x0 (chief ECI + offsets, relative form), by the fixed-chunk kernels; and the method.

    Row 0 is x0 exactly (as in :func:`build`); ``body_params`` = (mu, re, j2). Large chunks
    while at least CHUNK_BIG_STEPS steps remain, then small ones (at most CHUNK_STEPS - 1 steps
    computed past n_steps and dropped)."""
    n_steps, every = int(n_steps), int(every)
    if n_steps < 1 or every < 1 or n_steps % every:
        raise ValueError(f"n_steps ({n_steps}) must be a positive multiple of every ({every})")
    start, small, big = chunk_kernels(order, cols, use_jit)
    mu, re, j2 = (float(v) for v in body_params)
    h = float(h)
    with start.lock:
        s = start.call(x0, np.array([mu, re, j2]), h)[0].ravel()
    n_big = n_steps // CHUNK_BIG_STEPS
    n_small = -(-(n_steps - n_big * CHUNK_BIG_STEPS) // CHUNK_STEPS)
    Y = np.empty((n_big * CHUNK_BIG_STEPS + n_small * CHUNK_STEPS, 6 * cols))   # every step of the run
    row = 0
    for ker, count, size in ((big, n_big, CHUNK_BIG_STEPS), (small, n_small, CHUNK_STEPS)):
        if not count:
            continue
        with ker.lock:
            sin, (sout, yout) = ker._in[0], ker._out
            ker._in[1][:] = (h * h * mu, re, j2)
            ker._in[2][:] = h
            sin[:] = s
            run = ker._run
            for _ in range(count):
                run()
                sin[:] = sout.ravel()
                Y[row:row + size] = yout
                row += size
            s = sin.copy()
    out = np.empty((n_steps // every + 1, 6 * cols))
    out[0] = x0
    out[1:] = Y[every - 1:n_steps:every]
    return out, start.method


# --------------------------------------------------------------------------- step count
# Measured steps per orbit for a 1 mm max relative-position error over 5 orbits at formation
# scale L = 10 km, circular chief (N_REF), and the fitted exponents; see steps_per_orbit.
N_REF = {8: 80.0, 10: 49.0, 12: 41.0}
RATE_EXPONENT = 7.0      # measured convergence: error ~ N^-7.4 .. N^-8.6 (sc8 .. sc12)
ECC_EXPONENT = 1.15      # N ~ phi(e)^1.15, phi = perigee angular rate / mean motion
SAFETY = 10.0            # target error / SAFETY (the worst measured case is 3x above the fit)
MIN_STEPS = 24.0         # per orbit, times phi(e)^ECC_EXPONENT (stability, start window)


def perigee_rate_factor(e: float) -> float:
    """phi(e) = f'(perigee) / n = sqrt((1 + e) / (1 - e)^3)."""
    return math.sqrt((1.0 + e) / (1.0 - e) ** 3)


def time_factor(orbits: float) -> float:
    """Growth of the error with the span: K/5 below 5 orbits, (K/5)^2 above (measured: the
    circular case grows ~K, the e = 0.3 case ~K^1.7)."""
    k = orbits / 5.0
    return k if k < 1.0 else k * k


def formation_scale(chief: Chief, X0_lvlh: np.ndarray, orbits: float, rate: str = "exact", eci=None) -> float:
    """Largest relative excursion to expect (km): |rho_0| + |rho_0'| / n + 3 pi K |delta a|.

    The truncation error in the relative state scales with the separation; a semi-major-axis
    difference delta a (vis-viva, deputy vs chief) adds an along-track drift of ~3 pi delta a
    per orbit (HCW), so drifting deputies get more steps than bounded ones. ``eci``: the
    deputies' ECI (r, v) if already known.
    """
    X = np.atleast_2d(X0_lvlh)
    rd, vd = eci if eci is not None else _lvlh_to_eci_one_chief(chief, X, rate)
    _, _, a, n, _, _ = _chief_frame(chief, rate)
    a_d = 1.0 / (2.0 / np.sqrt(np.einsum("ij,ij->i", rd, rd)) - np.einsum("ij,ij->i", vd, vd) / chief.body.mu)
    scale = (np.sqrt(np.einsum("ij,ij->i", X[:, :3], X[:, :3])) + np.sqrt(np.einsum("ij,ij->i", X[:, 3:], X[:, 3:])) / n
             + 3.0 * np.pi * orbits * np.abs(a_d - a))
    return float(np.max(scale))


def steps_per_orbit(e: float, orbits: float, scale_km: float, tol_km: float, order: int = DEFAULT_ORDER) -> int:
    """Uniform steps per chief orbit for a max relative-position error ``tol_km`` (km).

    N = N_ref(p) * phi(e)^1.15 * (SAFETY * L * time_factor(K) * 1e-6 km / (10 km * tol))^(1/7),
    L = :func:`formation_scale`, at least MIN_STEPS * phi(e)^1.15. Fitted to this table of
    max LVLH relative-position errors over 5 orbits (mm) against heyoka at tol 1e-15, chief and
    deputy 1 of Ginn Example 1 (L = 21.6 km), that deputy state about an e = 0.3, a = 10000 km
    chief starting at perigee (drifts, L = 444 km), and problems/heo_pair.yaml (e = 0.8,
    L = 36.4 km); the floor is ~1e-3 mm (round-off):

    ======  =====  ======  ======  =====  ======  ======  ======  =======
    case    N/orb  sc8     sc10    sc12   N/orb   sc8     sc10    sc12
    ======  =====  ======  ======  =====  ======  ======  ======  =======
    e=0     40     347     9.7     3.8    80      2.2     0.041   0.0011
    e=0     60     19.7    0.50    0.003  120     0.095   0.0017  0.0013
    e=0.3   100    368     1020    334    150     122     4.3     4.0
    e=0.3   250    3.5     0.097   0.0045
    e=0.8   400    7780    944     4950   800     353     25      1.2
    e=0.8   1600   1.2     0.20    0.043
    ======  =====  ======  ======  =====  ======  ======  ======  =======

    Normalised to L = 10 km, 1 mm needs (sc10) 49, 106 and 1057 steps per orbit at
    phi = 1, 1.95 and 15: N ~ phi^1.15 within 3 %. A further case (tests: a = 10000 km,
    e = 0.3, epoch 29 deg past perigee, L = 40 km) gave 1.49 mm at 142 steps per orbit where
    the fit predicts 0.5 mm: SAFETY = 10 covers that spread (x 1.26 steps, error ~ N^-7).
    """
    if tol_km <= 0:
        raise ValueError(f"tol_km must be > 0, got {tol_km}")
    if order not in N_REF:
        raise ValueError(f"order must be one of {tuple(N_REF)}, got {order}")
    grow = perigee_rate_factor(e) ** ECC_EXPONENT
    ratio = SAFETY * max(scale_km, 1e-3) * time_factor(orbits) * 1e-6 / (10.0 * tol_km)
    n = N_REF[order] * grow * ratio ** (1.0 / RATE_EXPONENT)
    return int(math.ceil(max(n, MIN_STEPS * grow)))


def steps_per_sample(chief: Chief, X0_lvlh, orbits: float, samples: int, tol_km: float,
                     order: int = DEFAULT_ORDER, rate: str = "exact", eci=None, cols: int = 2) -> int:
    """Smallest m such that (samples - 1) m uniform steps meet :func:`steps_per_orbit`; above
    the unrolled block length b = UNROLL_BUDGET // cols, m is rounded up to a multiple of b
    (more steps, never fewer, so the generated loop runs whole blocks)."""
    e = _chief_frame(chief, rate)[4]
    n_orb = steps_per_orbit(e, orbits, formation_scale(chief, X0_lvlh, orbits, rate, eci), tol_km, order)
    m = max(1, int(math.ceil(n_orb * orbits / (samples - 1))))
    b = max(1, UNROLL_BUDGET // cols)
    return m if m <= b else b * int(math.ceil(m / b))


# --------------------------------------------------------------------------- frames
_FRAMES: dict = {}


def _chief_frame(chief: Chief, rate: str):
    """(C, omega, a, n, e, period) of a chief, cached by its state, body and frame rate."""
    key = (chief.r.tobytes(), chief.v.tobytes(), chief.body, rate)
    fr = _FRAMES.get(key)
    if fr is None:
        if len(_FRAMES) > 256:
            _FRAMES.clear()
        fr = (lvlh_dcm(chief.r, chief.v), lvlh_rate(chief.r, chief.v, chief.body, rate),
              chief.a, chief.n, chief.e, chief.period)
        _FRAMES[key] = fr
    return fr


def _lvlh_to_eci_one_chief(chief: Chief, X: np.ndarray, rate: str) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised :func:`formopt.frames.lvlh_to_eci` for many deputies about one chief state:
    r_d = r_c + C^T rho, v_d = v_c + C^T (rho' + omega x rho) (Ginn Eq. 3.32 inverted)."""
    C, w, *_ = _chief_frame(chief, rate)
    rho = X[:, :3]
    wxr = np.stack([w[1] * rho[:, 2] - w[2] * rho[:, 1], w[2] * rho[:, 0] - w[0] * rho[:, 2],
                    w[0] * rho[:, 1] - w[1] * rho[:, 0]], axis=1)
    return chief.r + _rows_times(rho, C), chief.v + _rows_times(X[:, 3:] + wxr, C)


# --------------------------------------------------------------------------- public API
def _check(chief: Chief, orbits: float, samples: int, rate: str, tol_km: float, order: int) -> None:
    if not isinstance(chief, Chief):
        raise ValueError(f"chief must be a formopt.elements.Chief, got {type(chief).__name__}")
    if not (np.isfinite(orbits) and orbits > 0):
        raise ValueError(f"orbits must be a finite number > 0, got {orbits}")
    if int(samples) != samples or samples < 2:
        raise ValueError(f"samples must be an integer >= 2, got {samples}")
    if rate not in RATES:
        raise ValueError(f"rate must be one of {RATES}, got {rate!r}")
    if not (np.isfinite(tol_km) and tol_km > 0):
        raise ValueError(f"tol_km must be a finite number > 0, got {tol_km}")
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order}")


def _params(chief: Chief, orbits: float) -> np.ndarray:
    b = chief.body
    return np.array([b.mu, b.re, b.j2, orbits * _chief_frame(chief, "exact")[5]])


def _deputy_states(X0_lvlh) -> np.ndarray:
    """The deputies' LVLH states as a finite (N, 6) float array, N >= 1 (else ValueError)."""
    X = np.asarray(X0_lvlh, float)
    if X.ndim != 2 or X.shape[1] != 6 or X.shape[0] < 1:
        raise ValueError(f"X0_lvlh must have shape (N, 6) with N >= 1, got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("X0_lvlh must be finite")
    return X


def _lvlh_offsets(chief: Chief, X: np.ndarray, rate: str) -> tuple[np.ndarray, np.ndarray]:
    """Deputy offsets from the chief in ECI, d = C^T rho, d' = C^T (rho' + omega x rho) (Ginn
    Eq. 3.32 inverted, without adding the chief's 7000 km state: no eps |r_c| rounding)."""
    C, w, *_ = _chief_frame(chief, rate)
    rho = X[:, :3]
    wxr = np.stack([w[1] * rho[:, 2] - w[2] * rho[:, 1], w[2] * rho[:, 0] - w[0] * rho[:, 2],
                    w[0] * rho[:, 1] - w[1] * rho[:, 0]], axis=1)
    return _rows_times(rho, C), _rows_times(X[:, 3:] + wxr, C)


def _rows_times(a: np.ndarray, C: np.ndarray) -> np.ndarray:
    """a @ C for a (N, 3) and C (3, 3), written out element by element: the same rounding for
    every N (numpy's matmul hands some shapes to BLAS, whose FMA kernels round differently, so a
    deputy's start state would depend on how many deputies share its batch)."""
    return np.stack([a[:, 0] * C[0, j] + a[:, 1] * C[1, j] + a[:, 2] * C[2, j] for j in range(3)], axis=1)


# --------------------------------------------------------------------------- error control
# A-posteriori estimate of the max relative-position error (step doubling, Richardson): the same
# scheme at twice the step on a subset of the samples; the fine result's truncation error is
# ~ |fine - coarse| / (2^p - 1). p = EST_ORDER = 8 is the LOWEST convergence order measured for
# the relative position (error ratio per halving of h: 2^7.9 .. 2^9.3 on the thesis case and
# e = 0.6 / 0.7 chiefs, notes/propagation_accuracy.md), so the estimate errs high. Step doubling
# does not see round-off; :func:`roundoff_bound_km` adds an empirical bound of it.
EST_ORDER = 8
TARGET_FRACTION = 0.1     # the estimate is driven below TARGET_FRACTION * tol_km
MAX_REFINE = 4            # step-count raises per call before giving up (estimate then reported)
COARSE_SAMPLES = 100      # coarse grid: at most max(COARSE_SAMPLES, 20 K) intervals
EPS = float(np.finfo(float).eps)
# (order, samples, orbits, e, scale class, tol, rate) -> steps per sample; least recently used
# evicted (FORMOPT_STEP_CACHE, default 1024; was cleared whole at 1025 entries)
_STEP_CACHE = register("steps")


def roundoff_bound_km(chief: Chief, orbits: float, total_steps: int) -> float:
    """Round-off of the relative position over the span: eps g_p T^2 / (10 sqrt(N)).

    eps |A| N^1.5 with |A| = h^2 g_p (g_p = mu / r_p^2, the largest acceleration; h = T / N) is
    how a per-step rounding of the offset acceleration grows when integrated twice; the 1/10
    is measured: with the cancellation-free offset force (:func:`twobody_difference`) the
    floors against the 80-bit reference were 0.04-0.9 of this over 10 orbits at e = 0.6 / 0.7
    (4e-6 .. 9e-5 mm) and the thesis case (notes/propagation_accuracy.md)."""
    rp = chief.a * (1.0 - chief.e)
    T = orbits * chief.period
    return EPS * (chief.body.mu / rp ** 2) * T * T / (10.0 * math.sqrt(max(total_steps, 1)))


def richardson_error_km(fine: np.ndarray, coarse: np.ndarray, order: int = EST_ORDER) -> float:
    """max_j |r_fine - r_coarse| / (2^p - 1): the fine result's error when the coarse one used
    twice the step (Richardson extrapolation of an order-p scheme)."""
    return float(np.max(np.linalg.norm(fine[:, :3] - coarse[:, :3], axis=1))) / (2.0 ** order - 1.0)


@functools.lru_cache(maxsize=1024)
def coarse_grid(samples: int, m: int, orbits: float) -> tuple[int, int] | None:
    """(G, mc): G coarse sample intervals (G divides samples - 1) of mc steps each, with
    G mc = (samples - 1) m / 2 (twice the fine step); the largest G up to
    max(COARSE_SAMPLES, 20 K). None when (samples - 1) m is odd."""
    n = (samples - 1) * m
    if n % 2:
        return None
    cap = max(COARSE_SAMPLES, int(math.ceil(20 * orbits)))
    best = None
    for g in range(1, min(samples - 1, cap) + 1):
        if (samples - 1) % g == 0 and (n // 2) % g == 0:
            best = g
    return None if best is None else (best, n // 2 // best)


def _ladder(q: int) -> int:
    """q rounded up to 2^k j with j in 8..15 above 16 (at most 12.5 % more): few distinct step
    counts, so cases of a sweep share compiled kernels (each costs seconds of gcc)."""
    if q <= 16:
        return q
    k = 2 ** (int(math.floor(math.log2(q))) - 3)
    return k * int(math.ceil(q / k))


def _valid_steps(m: int, samples: int, cols: int = 2) -> int:
    """Smallest m' >= m on the step ladder that the kernels accept (a multiple of the unrolled
    block above it, :func:`_ladder` of the block count) and that leaves an even total step count
    (so the coarse run has exactly twice the step)."""
    b = max(1, UNROLL_BUDGET // cols)
    while True:
        mm = m if m <= b else b * _ladder(int(math.ceil(m / b)))
        if ((samples - 1) * mm) % 2 == 0:
            return mm
        m = mm + 1


ENGINES = ("span", "chunk")


def _run_relative(chief: Chief, X0: np.ndarray, orbits: float, samples: int, m: int, order: int,
                  use_jit: bool | None, engine: str = "span"):
    """(samples, 12) [chief, offset] rows and the method: by the span kernel of this structure
    ("span", :func:`kernel`) or the fixed-chunk kernels ("chunk", :func:`run_uniform`: the same
    numbers, no kernel of its own per sample count and step)."""
    p = _params(chief, orbits)
    if engine == "chunk":
        n = (samples - 1) * m
        return run_uniform(X0, p[:3], p[3] / n, n, m, order, 2, use_jit)
    kern = kernel(order, 2, samples, m, use_jit, relative=True)
    return kern(X0, p), kern.method


def _lvlh(chief: Chief, X: np.ndarray, rate: str, Xd: np.ndarray | None = None) -> np.ndarray:
    """LVLH relative states from a relative kernel's output X = [chief, offset] (Xd = the
    deputy's ECI state, chief + offset, when already formed)."""
    return eci_to_lvlh_batch(X[:, :6], X[:, :6] + X[:, 6:] if Xd is None else Xd, chief.body, rate)


def estimate_error(chief: Chief, X0: np.ndarray, orbits: float, samples: int, m: int, fine_lvlh: np.ndarray,
                   rate: str, order: int, use_jit: bool | None, engine: str = "span") -> float:
    """Estimated max relative-position error (km) of the fine run (m steps per sample interval):
    Richardson on the coarse grid (:func:`coarse_grid`) plus :func:`roundoff_bound_km`."""
    g = coarse_grid(samples, m, orbits)
    if g is None:  # pragma: no cover - _valid_steps prevents it
        raise ValueError("odd total step count: no step-doubling estimate")
    G, mc = g
    Xc, _ = _run_relative(chief, X0, orbits, G + 1, mc, order, use_jit, engine)
    stride = (samples - 1) // G
    trunc = richardson_error_km(fine_lvlh[::stride], _lvlh(chief, Xc, rate))
    return trunc + roundoff_bound_km(chief, orbits, (samples - 1) * m)


def _step_key(chief: Chief, x0, orbits: float, samples: int, tol_km: float, order: int, rate: str):
    """The exact inputs of one propagation: the step count it settled on is reused only for the
    same chief, deputy and span, so a result never depends on what the process ran before (a
    class key let one deputy start from another's refined count: sweep rows then differed with
    the order of the cases)."""
    return (order, samples, float(orbits), chief.r.tobytes(), chief.v.tobytes(), chief.body,
            np.asarray(x0, float).tobytes(), float(tol_km), rate)


def propagate_truth(chief: Chief, x0_lvlh, orbits: float = 5.0, samples: int = 1001, rate: str = "exact",
                    tol_km: float = DEFAULT_TOL_KM, order: int = DEFAULT_ORDER, use_jit: bool | None = None,
                    steps: int | None = None, error_control: bool = True, engine: str = "span") -> Trajectory:
    """Truth-model (two-body + J2) trajectory of one deputy, chief and deputy in one system.

    x0_lvlh: deputy LVLH state at epoch [x, y, z, vx, vy, vz] (km, km/s); ``orbits`` chief
    periods sampled at ``samples`` uniform times (t = 0 included); ``rate``: LVLH frame rate
    ("exact" or "ginn", :mod:`formopt.frames`); ``tol_km``: target max relative-position error;
    ``steps``: steps per sample interval, overriding the target; ``use_jit``: False forces the
    uncompiled Function; ``engine``: "span" (a kernel per sample count and step, the fastest
    per call) or "chunk" (the fixed-chunk kernels: the same numbers bit for bit, no kernel
    build for a new span, sample count or step; what verification uses).

    The deputy is integrated as an offset from the chief (the "relative"
    kernels of :func:`build`). ``error_control`` (default): the step count starts from
    :func:`steps_per_sample` (or the count the same inputs needed before) and is raised
    until :func:`estimate_error` <= TARGET_FRACTION * tol_km (at most MAX_REFINE times); the
    estimate is reported as ``integration_error_km`` (with ``steps`` given: estimated, not
    adapted). ``error_control=False``: no estimate (None), the rule's step count.
    Same :class:`formopt.propagate.Trajectory` as :func:`formopt.propagate.propagate`.
    """
    x0 = np.asarray(x0_lvlh, float)
    if x0.shape != (6,):
        raise ValueError(f"x0_lvlh must have 6 components, got shape {x0.shape}")
    if not np.all(np.isfinite(x0)):
        raise ValueError("x0_lvlh must be finite")
    _check(chief, orbits, samples, rate, tol_km, order)
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    samples = int(samples)
    d, dv = _lvlh_offsets(chief, x0[None, :], rate)
    eci = (chief.r + d, chief.v + dv)
    if steps is not None:
        m = int(steps)
        if m < 1:
            raise ValueError(f"steps must be >= 1, got {steps}")
    else:
        key = _step_key(chief, x0, orbits, samples, tol_km, order, rate)
        m = _STEP_CACHE.get(key) or steps_per_sample(chief, x0, orbits, samples, tol_km, order, rate, eci)
        if error_control:
            m = _valid_steps(m, samples)
    X0 = np.concatenate([chief.r, chief.v, d[0], dv[0]])
    target = TARGET_FRACTION * tol_km
    err = None
    for it in range(MAX_REFINE + 1):
        X, method = _run_relative(chief, X0, orbits, samples, m, order, use_jit, engine)
        Xd = X[:, :6] + X[:, 6:]
        lvlh = _lvlh(chief, X, rate, Xd)
        if not error_control or coarse_grid(samples, m, orbits) is None:
            break  # (explicit steps with an odd total: no exact step doubling, err stays None)
        err = estimate_error(chief, X0, orbits, samples, m, lvlh, rate, order, use_jit, engine)
        if steps is not None or err <= target or it == MAX_REFINE:
            break
        # error ~ h^p: the step count that meets the target, 10 % margin, at least 25 % more
        grow = max(1.25, 1.1 * (err / target) ** (1.0 / EST_ORDER))
        m = _valid_steps(int(math.ceil(m * grow)), samples)
    if steps is None and error_control:
        _STEP_CACHE[key] = m
    period = _chief_frame(chief, rate)[5]
    t = np.linspace(0.0, orbits * period, samples)
    X[:, 6:] = Xd
    state = X
    return Trajectory(model="truth", t=t, lvlh=lvlh, state=state, period=period, frame_rate=rate,
                      method=method, eci_chief=state[:, :6], eci_deputy=state[:, 6:], integration_error_km=err,
                      steps_per_orbit=(samples - 1) * m / orbits)


@dataclass
class Batch:
    """Many deputies about one chief: t (S,) s; lvlh (N, S, 6); eci_chief (S, 6); method."""

    t: np.ndarray
    lvlh: np.ndarray
    eci_chief: np.ndarray
    eci_deputies: np.ndarray
    method: str
    steps_per_sample: int


def propagate_batch_grid(chief: Chief, X0_lvlh, orbits: float, samples: int = 2, rate: str = "exact",
                         tol_km: float = DEFAULT_TOL_KM, order: int = DEFAULT_ORDER, use_jit: bool | None = None,
                         steps: int | None = None) -> Batch:
    """Deputies X0_lvlh (N, 6) about one chief, sampled at ``samples`` uniform times.

    Relative form, as :func:`propagate_truth`: each kernel call integrates the chief and
    BATCH_DEPUTIES deputy offsets with the same step sequence (the chief once per group, the
    price of the relative form: 1 + 1/BATCH_DEPUTIES bodies per deputy), so every deputy's
    relative state is the one :func:`propagate_truth` gives with the same steps (no error
    estimate here: Monte Carlo callers pick the step count, e.g. from :func:`steps_per_sample`).
    """
    X = _deputy_states(X0_lvlh)
    _check(chief, orbits, samples, rate, tol_km, order)
    samples = int(samples)
    d, dv = _lvlh_offsets(chief, X, rate)
    m = int(steps) if steps is not None else steps_per_sample(chief, X, orbits, samples, tol_km, order, rate,
                                                                (chief.r + d, chief.v + dv), BATCH_COLUMNS)
    if m < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    N = len(X)
    nd = BATCH_DEPUTIES
    offs = np.hstack([d, dv])
    offs = np.vstack([offs, np.repeat(offs[-1:], -N % nd, axis=0)])
    n_chunks = len(offs) // nd
    xc = np.concatenate([chief.r, chief.v])
    x0 = np.hstack([np.tile(xc, (n_chunks, 1)), offs.reshape(n_chunks, 6 * nd)])
    c = nd + 1
    kern = batch_kernel(order, c, samples, m, n_chunks, use_jit, relative=True)
    Y = kern(x0.ravel(), _params(chief, orbits)).reshape(n_chunks, samples, c, 6)  # (n_chunks samples, 6 c)
    Xc = Y[0, :, 0, :]
    rel = Y[:, :, 1:, :].transpose(0, 2, 1, 3).reshape(n_chunks * nd, samples, 6)[:N]
    Xd = Xc[None, :, :] + rel
    lvlh = eci_to_lvlh_batch(np.tile(Xc, (N, 1)), Xd.reshape(N * samples, 6), chief.body, rate).reshape(N, samples, 6)
    t = np.linspace(0.0, orbits * chief.period, samples)
    return Batch(t=t, lvlh=lvlh, eci_chief=Xc, eci_deputies=Xd, method=kern.method, steps_per_sample=m)


def propagate_batch(chief: Chief, X0_lvlh, orbits: float, rate: str = "exact", tol_km: float = DEFAULT_TOL_KM,
                    order: int = DEFAULT_ORDER, use_jit: bool | None = None, steps: int | None = None) -> np.ndarray:
    """Final LVLH states (N, 6) of deputies X0_lvlh (N, 6) after ``orbits`` chief periods."""
    return propagate_batch_grid(chief, X0_lvlh, orbits, 2, rate, tol_km, order, use_jit, steps).lvlh[:, -1, :]


def _run_batch(chief: Chief, offs: np.ndarray, orbits: float, samples: int, m: int, order: int,
               use_jit: bool | None) -> tuple[np.ndarray, np.ndarray, str]:
    """Chief (samples, 6) and deputy offsets (N, samples, 6) of N offsets [d, d'] (N, 6) on the
    fixed-chunk kernels of 1 + BATCH_DEPUTIES columns (the chief integrated once per group)."""
    N, nd = len(offs), BATCH_DEPUTIES
    padded = np.vstack([offs, np.repeat(offs[-1:], -N % nd, axis=0)])
    p = _params(chief, orbits)
    n = (samples - 1) * m
    xc = np.concatenate([chief.r, chief.v])
    rel, Xc, method = [], None, ""
    for g in range(len(padded) // nd):
        X, method = run_uniform(np.concatenate([xc, padded[g * nd:(g + 1) * nd].ravel()]), p[:3], p[3] / n, n, m,
                                order, nd + 1, use_jit)
        Xc = X[:, :6] if Xc is None else Xc
        rel.append(X[:, 6:].reshape(samples, nd, 6).transpose(1, 0, 2))
    return Xc, np.concatenate(rel)[:N], method


def propagate_truth_batch(chief: Chief, X0_lvlh, orbits: float, samples: int, rate: str = "exact",
                          tol_km: float = DEFAULT_TOL_KM, order: int = DEFAULT_ORDER, use_jit: bool | None = None,
                          steps: int | None = None) -> list[Trajectory]:
    """:func:`propagate_truth` of many deputies X0_lvlh (N, 6) about one chief, batched: one
    :class:`formopt.propagate.Trajectory` per deputy, each with its own step-doubling estimate.

    Every deputy uses one step count: the largest the step rule gives any of them, raised (as in
    :func:`propagate_truth`) until every deputy's estimate is below TARGET_FRACTION * tol_km, so
    each meets the target a single call would. With the same ``steps`` a deputy's trajectory is
    the single call's bit for bit (the deputy columns of a kernel do not interact)."""
    X = _deputy_states(X0_lvlh)
    _check(chief, orbits, samples, rate, tol_km, order)
    samples = int(samples)
    d, dv = _lvlh_offsets(chief, X, rate)
    offs = np.hstack([d, dv])
    if steps is not None:
        m = int(steps)
        if m < 1:
            raise ValueError(f"steps must be >= 1, got {steps}")
    else:
        m = max(_STEP_CACHE.get(_step_key(chief, x, orbits, samples, tol_km, order, rate))
                or steps_per_sample(chief, x, orbits, samples, tol_km, order, rate,
                                    (chief.r[None] + d[i:i + 1], chief.v[None] + dv[i:i + 1]))
                for i, x in enumerate(X))
        m = _valid_steps(m, samples)
    target = TARGET_FRACTION * tol_km
    for it in range(MAX_REFINE + 1):
        Xc, rel, method = _run_batch(chief, offs, orbits, samples, m, order, use_jit)
        Xd = Xc[None] + rel
        lvlh = [eci_to_lvlh_batch(Xc, Xd[i], chief.body, rate) for i in range(len(X))]
        g = coarse_grid(samples, m, orbits)
        if g is None:
            errs = [None] * len(X)
            break
        G, mc = g
        Cc, crel, _ = _run_batch(chief, offs, orbits, G + 1, mc, order, use_jit)
        stride = (samples - 1) // G
        ro = roundoff_bound_km(chief, orbits, (samples - 1) * m)
        errs = [richardson_error_km(lvlh[i][::stride], eci_to_lvlh_batch(Cc, Cc + crel[i], chief.body, rate)) + ro
                for i in range(len(X))]
        worst = max(errs)
        if steps is not None or worst <= target or it == MAX_REFINE:
            break
        grow = max(1.25, 1.1 * (worst / target) ** (1.0 / EST_ORDER))
        m = _valid_steps(int(math.ceil(m * grow)), samples)
    period = _chief_frame(chief, rate)[5]
    t = np.linspace(0.0, orbits * period, samples)
    out = []
    for i in range(len(X)):
        state = np.hstack([Xc, Xd[i]])
        out.append(Trajectory(model="truth", t=t, lvlh=lvlh[i], state=state, period=period, frame_rate=rate,
                              method=method, eci_chief=state[:, :6], eci_deputy=state[:, 6:],
                              integration_error_km=errs[i], steps_per_orbit=(samples - 1) * m / orbits))
    return out
