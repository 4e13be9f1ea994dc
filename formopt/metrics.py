"""Metrics of a relative trajectory: drift index, along-track drift, errors, a and energy mismatch.

Every function is pure (numpy). Definitions, stated with each output:

- Drift index (Sengupta Eq. 50): delta(t) = sqrt( (1/t) int_0^t (rho - rho_p)^2 dt ), with
  rho = |relative position| and rho_p = |nominal|; in km, and in % of the relative-orbit size.
  The nominal is given by the caller (e.g. the periodic TH solution, Sengupta Eq. 21); by
  default it is the trajectory's own first orbit, closed and repeated (:func:`periodic_reference`),
  which measures the departure from periodic motion in any model.
- Along-track drift per chief orbit, two estimators:
  ``mean_y``: least-squares slope of the per-orbit time mean of y against the orbit index
  (the secular drift: insensitive to the phase of the periodic motion);
  ``y_at_periods``: least-squares slope of y sampled at whole periods t = k T.
  T is the caller's unit of "one orbit" (:func:`formopt.periods.orbit_period`: the anomalistic
  period of an eccentric J2 chief, else the osculating period at the epoch). When the samples
  fall on every t0 + k T (the uniform grids of propagate over whole orbits of the same unit),
  the windows are cut at samples and the means are trapezoid sums; otherwise y is interpolated
  (cubic Hermite with vy = dy/dt when given, :class:`Hermite` in numpy, else scipy's cubic
  spline) and the window means are exact integrals of the interpolant.
- Per-axis maximum error against a reference trajectory.
- Osculating semi-major-axis difference a_D - a_C and energy mismatch E_D - E_C
  (Keplerian energies v^2/2 - mu/r, book Eq. 4.36-4.37).
"""
from __future__ import annotations

import numpy as np

# Cubic Hermite interpolation is done here in numpy (:class:`Hermite`, the piecewise cubic of
# scipy.interpolate.CubicHermiteSpline, agreeing with it to rounding: tests/test_metrics.py), so the
# solve / verify path never imports scipy.interpolate (0.4-1.6 s measured). Only a derivative-free
# cubic spline (an unaligned grid without vy) still imports scipy, inside :func:`_interpolant`.


class Hermite:
    """Piecewise cubic Hermite interpolant of values y and derivatives dy at increasing knots t
    (y, dy: (n,) or (n, m)). On [t_i, t_i+1], with s = x - t_i, dx = t_i+1 - t_i and slope
    q = (y_i+1 - y_i) / dx: p(s) = y_i + dy_i s + c1 s^2 + c0 s^3, w = (dy_i + dy_i+1 - 2 q) / dx,
    c0 = w / dx, c1 = (q - dy_i) / dx - w (the coefficients CubicHermiteSpline builds); outside
    [t_0, t_n-1] the end polynomials are extended."""

    def __init__(self, t, y, dy):
        self.t = np.asarray(t, float)
        y, dy = np.asarray(y, float), np.asarray(dy, float)
        dx = np.diff(self.t).reshape((-1,) + (1,) * (y.ndim - 1))
        q = np.diff(y, axis=0) / dx
        w = (dy[:-1] + dy[1:] - 2.0 * q) / dx
        self.c = (w / dx, (q - dy[:-1]) / dx - w, dy[:-1], y[:-1])   # s^3, s^2, s, 1
        self.dx = dx

    def _locate(self, x):
        x = np.asarray(x, float)
        i = np.clip(np.searchsorted(self.t, x, side="right") - 1, 0, len(self.t) - 2)
        s = (x - self.t[i]).reshape(x.shape + (1,) * (self.c[0].ndim - 1))
        return i, s

    def __call__(self, x, nu: int = 0):
        """Values (nu = 0) or first derivatives (nu = 1) at x."""
        i, s = self._locate(x)
        c0, c1, c2, c3 = (c[i] for c in self.c)
        if nu == 0:
            return c3 + c2 * s + c1 * (s * s) + c0 * (s * s * s)
        if nu == 1:
            return c2 + 2.0 * c1 * s + 3.0 * c0 * (s * s)
        raise ValueError(f"nu must be 0 or 1, got {nu}")

    def integral(self, x):
        """int_{t_0}^{x} p (exact for the piecewise cubic)."""
        i, s = self._locate(x)
        c0, c1, c2, c3 = self.c
        d = self.dx
        whole = c3 * d + c2 * (d * d) / 2.0 + c1 * (d * d * d) / 3.0 + c0 * (d * d * d * d) / 4.0
        cum = np.concatenate([np.zeros((1,) + whole.shape[1:]), np.cumsum(whole, axis=0)])
        part = c3[i] * s + c2[i] * (s * s) / 2.0 + c1[i] * (s * s * s) / 3.0 + c0[i] * (s * s * s * s) / 4.0
        return cum[i] + part

DRIFT_DEFINITIONS = {
    "mean_y": "least-squares slope of the per-orbit time mean of y vs orbit index (secular drift)",
    "y_at_periods": "least-squares slope of y sampled at whole chief periods t = kT",
}


def _trapz(y, x):
    return np.trapezoid(y, x) if hasattr(np, "trapezoid") else np.trapz(y, x)


def cumulative_trapz(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Running trapezoidal integral of y over x (same length as y, 0 at x[0]; unit of y times x)."""
    out = np.zeros_like(np.asarray(y, float))
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))
    return out


def drift_index(t: np.ndarray, rho: np.ndarray, rho_p: np.ndarray) -> np.ndarray:
    """delta(t) of Sengupta Eq. 50 (same unit as rho), for position rows (N,3) or norms (N,).

    delta(0) is set to |rho(0) - rho_p(0)| (the limit t -> 0).
    """
    rho = np.asarray(rho, float)
    rho_p = np.asarray(rho_p, float)
    r = np.linalg.norm(rho, axis=1) if rho.ndim == 2 else rho
    rp = np.linalg.norm(rho_p, axis=1) if rho_p.ndim == 2 else rho_p
    d2 = (r - rp) ** 2
    integ = cumulative_trapz(d2, t)
    out = np.empty_like(d2)
    out[0] = np.sqrt(d2[0])
    out[1:] = np.sqrt(integ[1:] / (t[1:] - t[0]))
    return out


def periodic_reference(t: np.ndarray, lvlh: np.ndarray, period: float) -> np.ndarray:
    """A periodic nominal from a trajectory's first orbit: (N, 6) LVLH reference.

    The first orbit (cubic Hermite interpolation in position and velocity) is closed by removing
    the linear trend of its end-point mismatch, p_ref(tau) = p(tau) - (tau / T) (p(T) - p(0)),
    and repeated with the chief period T. The reference is then continuous, and the error
    against it shows the secular departure (drift, phase slip) growing smoothly instead of the
    jumps a plain repetition of a non-closed orbit has. Needs samples covering [t0, t0 + T].
    """
    t = np.asarray(t, float) - t[0]
    if t[-1] < period * (1 - 1e-9):
        raise ValueError("periodic_reference needs at least one full orbit of samples")
    m = int(np.searchsorted(t, period * (1 - 1e-12))) + 1  # samples up to and including the first at/after T
    tt, keep = np.unique(t[:m], return_index=True)
    spline = Hermite(tt, lvlh[:m][keep, :3], lvlh[:m][keep, 3:])
    gap = spline(period) - spline(0.0)
    tau = np.mod(t, period)
    tau[np.isclose(tau, period)] = 0.0
    return np.hstack([spline(tau) - np.outer(tau / period, gap), spline(tau, 1) - gap / period])


def orbit_boundaries(t: np.ndarray, period: float) -> np.ndarray:
    """Indices of the samples at whole chief periods (t = t0 + kT), for uniform per-orbit grids."""
    k = (np.asarray(t) - t[0]) / period
    idx = np.where(np.abs(k - np.round(k)) < 1e-9)[0]
    return idx


def whole_orbits(t: np.ndarray, period: float) -> int:
    """Number of whole orbits of length ``period`` in [t0, t_end]."""
    return int(np.floor((t[-1] - t[0]) / period + 1e-9))


def aligned(t: np.ndarray, period: float) -> bool:
    """True if a sample falls on every t0 + kT, k = 0..whole_orbits."""
    return len(orbit_boundaries(t, period)) == whole_orbits(t, period) + 1


def _interpolant(t: np.ndarray, y: np.ndarray, dy: np.ndarray | None):
    """(value, integral from t_0) callables of the interpolant of y: :class:`Hermite` with dy,
    else scipy's not-a-knot cubic spline (imported here only)."""
    t = np.asarray(t, float)
    tt, keep = np.unique(t, return_index=True)
    if dy is not None:
        sp = Hermite(tt, np.asarray(y, float)[keep], np.asarray(dy, float)[keep])
        return sp, sp.integral
    from scipy.interpolate import CubicSpline

    sp = CubicSpline(tt, np.asarray(y, float)[keep])
    return sp, sp.antiderivative()


def orbit_values_and_means(t: np.ndarray, y: np.ndarray, period: float, dy: np.ndarray | None = None):
    """(y at t0 + kT for k = 0..K, time means of y over [t0 + kT, t0 + (k+1) T] for k < K), K the
    whole orbits: at the samples (trapezoid means) when the grid is aligned, else from the
    interpolant (module docstring)."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    K = whole_orbits(t, period)
    if aligned(t, period):
        idx = orbit_boundaries(t, period)
        means = np.array([_trapz(y[a : b + 1], t[a : b + 1]) / (t[b] - t[a]) for a, b in zip(idx[:-1], idx[1:])])
        return y[idx], means
    tb = t[0] + period * np.arange(K + 1)
    tb[-1] = min(tb[-1], t[-1])
    sp, anti = _interpolant(t, y, dy)
    I = anti(tb)
    return sp(tb), np.diff(I) / np.diff(tb)


def along_track_drift(t: np.ndarray, y: np.ndarray, period: float, vy: np.ndarray | None = None) -> dict:
    """Along-track drift per orbit of length ``period`` in km/orbit, both estimators (see module
    doc); ``vy`` = dy/dt (LVLH rotating-frame rate) for the Hermite interpolant of an unaligned grid.

    Returns {"mean_y": slope or nan, "y_at_periods": slope or nan, "orbits": whole orbits}.
    """
    K = whole_orbits(t, period)
    out = {"mean_y": float("nan"), "y_at_periods": float("nan"), "orbits": int(max(K, 0))}
    if K < 1:
        return out
    yk, means = orbit_values_and_means(t, y, period, vy)
    out["y_at_periods"] = float(np.polyfit(np.arange(len(yk)), yk, 1)[0])
    if len(means) >= 2:
        out["mean_y"] = float(np.polyfit(np.arange(len(means)), means, 1)[0])
    return out


def max_axis_error(lvlh: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per-axis maximum |position error| (km), (3,)."""
    return np.max(np.abs(np.asarray(lvlh)[:, :3] - np.asarray(ref)[:, :3]), axis=0)


def keplerian_energy(X: np.ndarray, mu: float) -> np.ndarray:
    """v^2/2 - mu/r for rows of ECI states (N, 6)."""
    X = np.atleast_2d(X)
    return 0.5 * np.sum(X[:, 3:] ** 2, axis=1) - mu / np.linalg.norm(X[:, :3], axis=1)


def energy_mismatch(Xc: np.ndarray, Xd: np.ndarray, mu: float) -> np.ndarray:
    """E_D - E_C (km^2/s^2), book Eq. 4.36-4.37 (Keplerian energies)."""
    return keplerian_energy(Xd, mu) - keplerian_energy(Xc, mu)


def sma_difference(Xc: np.ndarray, Xd: np.ndarray, mu: float) -> np.ndarray:
    """Osculating a_D - a_C (km) from vis-viva."""
    return -mu / (2 * keplerian_energy(Xd, mu)) + mu / (2 * keplerian_energy(Xc, mu))
