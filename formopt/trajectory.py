"""The sampled relative trajectory every propagator returns (:class:`Trajectory`).

Its own module so that the propagators (:mod:`formopt.propagate`, :mod:`formopt.fastprop`) can
both return it without importing each other at module level.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass
class Trajectory:
    """Sampled relative trajectory of one deputy.

    t: (N,) s from the epoch; f: (N,) chief true anomaly (rad) for the TH models, else None;
    lvlh: (N, 6) deputy LVLH state (km, km/s); state: (N, nx) model state;
    eci_chief / eci_deputy: (N, 6) ECI states where the model has them (truth, nonlinear);
    period: the chief's osculating period at epoch (s), the unit of "orbits";
    frame_rate: how LVLH velocities were formed ("exact" / "ginn" for ECI models, "model" when
    the model is written in LVLH); method: "sc10-compiled" / "sc10" (formopt.fastprop),
    "cvodes" or "analytic";
    integration_error_km: estimated max relative-position integration error over the span
    (km; fastprop: step doubling + round-off bound; cvodes: difference from a 10x looser run;
    analytic: 0.0), None when not estimated; steps_per_orbit: fixed-step methods only.
    """

    model: str
    t: np.ndarray
    lvlh: np.ndarray
    state: np.ndarray
    period: float
    frame_rate: str
    method: str
    f: Optional[np.ndarray] = None
    eci_chief: Optional[np.ndarray] = None
    eci_deputy: Optional[np.ndarray] = None
    integration_error_km: Optional[float] = None
    steps_per_orbit: Optional[float] = None

    @property
    def orbits(self) -> np.ndarray:
        """Sample times in chief orbits, t / period (N,)."""
        return self.t / self.period


__all__ = ["Trajectory"]
