"""Propagation of any model from a relative initial state; returns a :class:`Trajectory`.

One call: ``propagate(model, chief, x0_lvlh, orbits, samples_per_orbit)``. Time-domain models
are sampled uniformly in time from the epoch (t = 0) over ``orbits`` chief periods (the
osculating Keplerian period at epoch); the Tschauner-Hempel models uniformly in the chief's
true anomaly over ``orbits`` revolutions, with the matching times from Kepler's equation.

Truth model (default, and ``method="auto"`` / ``"fast"``): :func:`formopt.fastprop.propagate_truth`,
the compiled Stoermer-Cowell order-10 propagator with error control (step doubling; the
estimated max relative-position error is ``Trajectory.integration_error_km``, driven below
0.1 mm for the default 1 mm target). Measured against an 80-bit Taylor reference (heyoka,
notes/propagation_accuracy.md): < 1 mm for e <= 0.7 over 100 orbits and a LEO pair over 30 days,
where cvodes at 1e-13 was off by up to metres. Explicit non-uniform sample times ``t_s`` and a
control ``u`` fall back to cvodes (below), with its own estimate.

Other models, and ``method="integrate"`` (alias ``"cvodes"``): CasADi's cvodes (Adams,
rtol = atol = 1e-13 by default) on the model's own ``rhs`` Function; the error estimate
(:func:`_cvodes_error`) is, for the truth model, the distance to the fast propagator plus its
estimate, else the difference from a second run at 10x the tolerances (not a bound: it
under-estimated cvodes' truth error at e = 0.7 by up to 2.4x); ``estimate_error=False`` skips
it, then ``integration_error_km`` is None.
Each integrator is built once per (model, number of samples, tolerances) and cached: the span
enters as a parameter through the time scaling s = s0 + S tau, tau in [0, 1], so the same
integrator serves every span, chief and deputy. Closed-form solutions (HCW STM,
Schweighart-Sedwick solution, Yamanaka-Ankersen STM) are evaluated directly with
``method="analytic"`` (integration_error_km = 0.0: no integration).
"""
from __future__ import annotations

from typing import Optional

import casadi as ca
import numpy as np

from .cache import register
from .elements import Chief, M_from_f, f_from_M
from .frames import lvlh_to_th
from .models import Model
from .trajectory import Trajectory

DEFAULT_RTOL = 1e-13
DEFAULT_ATOL = 1e-13
DEFAULT_TOL_KM = 1e-6      # truth: target max relative-position error (1 mm)
CVODES_CHECK_FACTOR = 10.0  # the cvodes error estimate: a second run at 10x the tolerances
METHODS = ("auto", "fast", "integrate", "cvodes", "analytic")
# cvodes integrators by (model, outputs, tolerances), least recently used evicted
# (formopt.cache: FORMOPT_INTEGRATOR_CACHE, default 256; was insertion-order eviction at 257)
_INTEGRATORS = register("integrator")


def integrator(model: Model, n_out, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> ca.Function:
    """Cached cvodes integrator of ``model.rhs`` on tau in [0, 1].

    ``n_out``: number of uniform outputs (tau_k = k/(n_out-1)), or an increasing array of tau
    values in [0, 1] starting at 0. Call as ``I(x0=X0, p=vertcat(p, u, s0, S))``; ``xf`` holds
    the states at every output but the first.
    """
    if np.isscalar(n_out):
        grid = np.linspace(0.0, 1.0, int(n_out))
        key = (id(model), int(n_out), rtol, atol)
    else:
        grid = np.asarray(n_out, float)
        key = (id(model), grid.tobytes(), rtol, atol)
    cached = _INTEGRATORS.get(key)
    if cached is not None:
        return cached
    x = ca.SX.sym("x", model.nx)
    p = ca.SX.sym("p", model.np)
    u = ca.SX.sym("u", 3)
    s0 = ca.SX.sym("s0")
    S = ca.SX.sym("S")
    tau = ca.SX.sym("tau")
    ode = S * model.rhs(s0 + S * tau, x, u, p)
    dae = {"x": x, "p": ca.vertcat(p, u, s0, S), "t": tau, "ode": ode}
    grid = grid[1:]
    opts = {
        "abstol": atol,
        "reltol": rtol,
        "linear_multistep_method": "adams",
        "max_num_steps": 200000,
    }
    fn = ca.integrator(f"I_{model.name}_{len(grid) + 1}", "cvodes", dae, 0.0, list(grid), opts)
    _INTEGRATORS[key] = fn
    return fn


def integrate(model: Model, chief: Chief, X0, s0: float, s1: float, n_out, u=None,
              rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL) -> np.ndarray:
    """Model states (n_out, nx) at n_out uniform samples of [s0, s1] (inclusive), or at the
    samples s0 + (s1 - s0) tau for an array ``n_out`` of tau values (0 first)."""
    fn = integrator(model, n_out, rtol, atol)
    uu = np.zeros(3) if u is None else np.asarray(u, float)
    pp = np.concatenate([model.params(chief), uu, [s0, s1 - s0]])
    res = fn(x0=np.asarray(X0, float), p=pp)
    xf = np.array(res["xf"]).T
    return np.vstack([np.asarray(X0, float)[None, :], xf])


def sample_grid(model: Model, chief: Chief, orbits: float, samples_per_orbit: int) -> tuple[np.ndarray, np.ndarray | None, int]:
    """(t, f or None, n) for ``orbits`` chief periods at ``samples_per_orbit`` per orbit."""
    if orbits <= 0:
        raise ValueError(f"orbits must be > 0, got {orbits}")
    if samples_per_orbit < 4:
        raise ValueError(f"samples_per_orbit must be >= 4, got {samples_per_orbit}")
    n = int(round(orbits * samples_per_orbit)) + 1
    s0, s1 = model.span(chief, orbits)
    s = np.linspace(s0, s1, n)
    if model.independent == "t":
        return s, None, n
    el = chief.elements
    M0 = M_from_f(el.f, el.e)
    t = np.array([(M_from_f(fk, el.e) - M0) / chief.n for fk in s])
    return t, s, n


def times_grid(model: Model, chief: Chief, t_s) -> tuple[np.ndarray, np.ndarray | None]:
    """(t, f or None) for given times from the epoch (s); f from Kepler's equation for TH models."""
    t = np.asarray(t_s, float)
    if t.ndim != 1 or len(t) < 2 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
        raise ValueError("t_s must be an increasing array starting at 0 with at least 2 entries")
    if model.independent == "t":
        return t, None
    el = chief.elements
    M0 = M_from_f(el.f, el.e)
    return t, np.array([f_from_M(M0 + chief.n * tk, el.e) for tk in t])


def _cvodes_error(model: Model, chief: Chief, x0, X0, s, t, n, u, lvlh, rtol, atol, tol_km) -> float:
    """Estimated max relative-position error (km) of a cvodes run.

    Truth model, no control, uniform samples: |cvodes - fastprop| + fastprop's own estimate (an
    independent propagator 10^3-10^5 times more accurate here; measured: the 10x-looser-run
    difference below under-estimates cvodes' error at e = 0.7 by up to 2.4x,
    notes/propagation_accuracy.md). Otherwise: the difference from a second run at
    CVODES_CHECK_FACTOR times the tolerances."""
    if model.fast_propagation and u is None and _uniform(t):
        from . import fastprop

        ref = fastprop.propagate_truth(chief, x0, float(t[-1] / chief.period), len(t),
                                       rate=model.extra.get("rate", "exact"), tol_km=tol_km)
        return float(np.max(np.linalg.norm(ref.lvlh[:, :3] - lvlh[:, :3], axis=1))) + ref.integration_error_km
    k = CVODES_CHECK_FACTOR
    Xl = integrate(model, chief, X0, s[0], s[-1], n, u, rtol * k, atol * k)
    return float(np.max(np.linalg.norm(model.to_lvlh(chief, s, Xl)[:, :3] - lvlh[:, :3], axis=1)))


def _uniform(t: np.ndarray) -> bool:
    """True when t is (to 1e-12 of the span) the uniform grid linspace(0, t[-1], len(t))."""
    return bool(np.max(np.abs(t - np.linspace(0.0, t[-1], len(t)))) <= 1e-12 * t[-1])


def resolve_method(model: Model, method: Optional[str], u=None) -> str:
    """The method a call runs: "fast", "integrate" or "analytic" (see :func:`propagate`)."""
    if method is None:
        return "fast" if (model.fast_propagation and u is None) else "integrate"
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "auto":
        if model.analytic is not None and u is None:
            return "analytic"
        return "fast" if (model.fast_propagation and u is None) else "integrate"
    if method == "fast":
        if not model.fast_propagation:
            raise ValueError(f"method 'fast' is for the truth model only, not {model.name!r}")
        if u is not None:
            raise ValueError("method 'fast' has no control input (u): use method='integrate'")
    return "integrate" if method == "cvodes" else method


def propagate(model: Model, chief: Chief, x0_lvlh, orbits: float = 1.0, samples_per_orbit: int = 200,
              method: Optional[str] = None, u=None, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
              t_s=None, tol_km: float = DEFAULT_TOL_KM, estimate_error: bool = True) -> Trajectory:
    """Propagate ``model`` from the deputy's LVLH state at epoch over ``orbits`` chief periods.

    method: None (default: "fast" for the truth model without control, else "integrate"),
    "fast" (truth only: :func:`formopt.fastprop.propagate_truth` with error control, target
    ``tol_km``), "integrate" / "cvodes" (cvodes on the CasADi model, ``rtol`` / ``atol``),
    "analytic" (closed form; hcw, ss, th), or "auto" (analytic where the model has one and u is
    None, else as the default).
    u: constant LVLH control acceleration (km/s^2) over the span, or None.
    t_s: optional explicit sample times (s from the epoch, increasing, starting at 0) instead of
    the uniform grid of ``orbits`` x ``samples_per_orbit``; a uniform t_s runs "fast" too, a
    non-uniform one falls back to cvodes (its error estimated as for "integrate").
    estimate_error: False skips the error estimate of cvodes runs (integration_error_km None).
    """
    x0 = np.asarray(x0_lvlh, float)
    if x0.shape != (6,):
        raise ValueError(f"x0_lvlh must have 6 components, got shape {x0.shape}")
    if t_s is None:
        t, f, n = sample_grid(model, chief, orbits, samples_per_orbit)
        s = t if f is None else f
    else:
        t, f = times_grid(model, chief, t_s)
        s = t if f is None else f
        n = (s - s[0]) / (s[-1] - s[0])
    method = resolve_method(model, method, u)
    if method == "fast" and t_s is not None and not _uniform(t):
        method = "integrate"
    if method == "fast":
        from . import fastprop  # lazy: fastprop's kernels are built on first use

        rate = model.extra.get("rate", "exact")
        K = float(t[-1] / chief.period)
        return fastprop.propagate_truth(chief, x0, K, len(t), rate=rate, tol_km=tol_km)
    err = None
    if method == "analytic":
        if model.analytic is None:
            raise ValueError(f"model {model.name!r} has no closed-form solution")
        lvlh = np.asarray(model.analytic(chief, x0, s))
        if model.independent == "f":
            el = chief.elements
            X = lvlh_to_th(lvlh, s, el.e, chief.n, model.extra["rho0"])
        else:
            X = lvlh
        used = "analytic"
        err = 0.0
    else:
        X0 = model.initial_state(chief, x0)
        X = integrate(model, chief, X0, s[0], s[-1], n, u, rtol, atol)
        lvlh = model.to_lvlh(chief, s, X)
        used = "cvodes"
        if estimate_error:
            err = _cvodes_error(model, chief, x0, X0, s, t, n, u, lvlh, rtol, atol, tol_km)
    eci_c = eci_d = None
    if model.eci is not None and used == "cvodes":
        eci_c, eci_d = model.eci(chief, s, X)
    rate = model.extra.get("rate", "model")
    return Trajectory(model=model.name, t=t, lvlh=lvlh, state=X, period=chief.period, frame_rate=rate,
                      method=used, f=f, eci_chief=eci_c, eci_deputy=eci_d, integration_error_km=err)
