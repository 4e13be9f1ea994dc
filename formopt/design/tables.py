"""Flying a result's designed state (issue 13): :func:`fly_lvlh` with the existing propagators
(:func:`formopt.propagate.propagate` without impulses, :func:`formopt.flight.fly` with them) and
:func:`chief_from_header` (the chief of a self-contained document). The typed results'
``trajectory()`` methods (:class:`formopt.design.DesignResult`, :class:`formopt.tasks.PropagationResult`,
:class:`formopt.tasks.CorrectionResult`) call these; the pure table machinery is :mod:`formopt.results`.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from ..constants import ConfigError
from ..results import LvlhTrajectory, check_span


def fly_lvlh(chief, x0_lvlh, *, model: str = "truth", orbits: float, rate: str = "exact",
             impulses_mps: Sequence[tuple[float, Any]] = (), samples_per_orbit: int = 100, t0_s: float = 0.0) -> LvlhTrajectory:
    """Fly the LVLH state ``x0_lvlh`` (km, km/s, at the chief's epoch) in ``model`` for ``orbits``
    chief periods, with the impulses [(t_s, dv_mps (3, LVLH, m/s))] inside that span applied
    (formopt.flight.fly; without impulses formopt.propagate.propagate, the commands' own
    propagators). ``t0_s`` is added to the times (a state given after a coast). With impulses
    (a keeping or reconfiguration design over its horizon) the span may be as long as the scp
    engine's horizons (:func:`flight_span`). Bad arguments, an unknown model or a failed
    integration: ConfigError / RuntimeError with one line."""
    from ..models import MODEL_NAMES, get_model

    if not isinstance(model, str) or model not in MODEL_NAMES:
        raise ConfigError(f"model: unknown model {model!r} (known: {', '.join(MODEL_NAMES)})"[:200])
    orbits, spo = flight_span(orbits, samples_per_orbit, bool(len(impulses_mps)))
    x0 = np.asarray(x0_lvlh, float)
    span = orbits * chief.period
    imps = [(float(t), 1e-3 * np.asarray(dv, float)) for t, dv in impulses_mps if float(t) <= span * (1 + 1e-12)]
    if not imps:
        from ..propagate import propagate

        tr = propagate(get_model(model, rate=rate), chief, x0, orbits, spo)
        t, lv = np.asarray(tr.t, float), np.asarray(tr.lvlh, float)
    else:
        from ..flight import fly

        m = get_model(model, rate=rate)
        if m.independent != "t":
            raise ConfigError(f"model: {model} is written in the chief's true anomaly; fly impulses in a time-domain model "
                              "(truth, nonlinear, hcw, hcw2, ss, ...)")
        fl = fly(model, chief, x0, imps, span, tail_orbits=1, samples_per_orbit=spo, rate=rate)
        t, lv = np.asarray(fl.t, float), np.asarray(fl.lvlh, float)
    if not np.all(np.isfinite(lv)):
        raise RuntimeError(f"model {model}: the state became non-finite (diverged)")
    return LvlhTrajectory(t + float(t0_s), lv[:, :3].copy(), lv[:, 3:].copy())


def flight_span(orbits, samples_per_orbit, impulsive: bool) -> tuple[float, int]:
    """(orbits, samples_per_orbit) of :func:`fly_lvlh`: formopt.results.check_span's limits; a
    flight with impulses may last up to MAX_SCP_HORIZON_ORBITS orbits (a long-keeping design
    flown over its horizon: 90 days of a 6892 km LEO are 1366 orbits, above MAX_ORBITS), within
    MAX_SAMPLES_TOTAL samples."""
    from ..constants import MAX_ORBITS, MAX_SAMPLES_TOTAL, MAX_SCP_HORIZON_ORBITS

    long_ok = (impulsive and not isinstance(orbits, bool) and isinstance(orbits, (int, float)) and math.isfinite(orbits)
               and MAX_ORBITS < orbits <= MAX_SCP_HORIZON_ORBITS)
    if not long_ok:
        return check_span(orbits, samples_per_orbit)
    _, spo = check_span(1.0, samples_per_orbit)  # the samples argument alone
    if orbits * spo > MAX_SAMPLES_TOTAL:
        raise ConfigError(f"orbits x samples_per_orbit = {orbits * spo:.6g}: at most {MAX_SAMPLES_TOTAL} (MAX_SAMPLES_TOTAL)")
    return float(orbits), spo


def chief_from_header(body_constants: dict, chief: dict):
    """The chief rebuilt from a self-contained document's ``body_constants`` and ``chief``
    (``r_eci_km``, ``v_eci_kms``: repr precision, the same Chief bit for bit)."""
    from ..constants import body_from_mapping
    from ..elements import Chief

    body = body_from_mapping(body_constants, "body_constants")
    return Chief.from_eci(body, np.asarray(chief["r_eci_km"], float), np.asarray(chief["v_eci_kms"], float))



__all__ = ["fly_lvlh", "flight_span", "chief_from_header"]
