"""Relative-dynamics models as CasADi functions, one module per model family.

==========  ===================================================  =====================
name        model                                                module
==========  ===================================================  =====================
truth       ECI two-body + J2, chief and deputy (12 states)      models/truth.py
nonlinear   full differential gravity, eccentric chief (10)      models/nonlinear.py
hcw         Hill-Clohessy-Wiltshire (+ closed-form STM)          models/hcw.py
hcw2        second-order nonlinear HCW                           models/hcw.py
th          Tschauner-Hempel in true anomaly (+ YA STM)          models/th.py
th2         TH with the O(eps) quadratic term                    models/th.py
ss          Schweighart-Sedwick MHCW relative to the J2 chief    models/ss.py
            (homogeneous Eq. 5.21, + closed-form STM)
ss2         ss + quadratic differential gravity (Eq. 5.27        models/ss.py
            without its J2 forcing)
ss_mean     Ginn's forced MHCW about the mean circular           models/ss.py
            reference orbit (Eq. 5.21, + closed form)
ss2_mean    Ginn's perturbed forced MHCW (Eq. 5.27)              models/ss.py
==========  ===================================================  =====================

``get_model(name, **options)`` builds a model once and caches it.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from functools import lru_cache

from .base import LVLH_NAMES, Model


@dataclass(frozen=True)
class ModelEntry:
    """One registered model: where its builder lives and what the NLP layer defaults to for it.

    ``module`` / ``builder``: ``formopt.models.<module>.<builder>(*args, **options)`` builds it
    (``options``: the build options it takes, e.g. truth ``rate``, th ``rho0``);
    ``default_steps``: fixed RK4 steps per orbit inside NLPs (notes/optimization.md);
    ``warm_start``: the default analytical warm start (a name of formopt.corrections.METHODS): the
    method with the smallest measured drift in that model over a reference set of chiefs (circular
    and eccentric, i = 28.5-98.2 deg) and deputies (bench/warm_start_table.py, notes/warm_start.md)."""

    module: str
    builder: str
    default_steps: int
    warm_start: str
    args: tuple = ()
    options: tuple = ()


# Adding a model: its module (a builder returning a Model with its capabilities declared) and one line here.
REGISTRY: dict[str, ModelEntry] = {
    "truth": ModelEntry("truth", "build", 200, "j2_drift_free", options=("rate",)),
    "nonlinear": ModelEntry("nonlinear", "build", 400, "energy"),
    "hcw": ModelEntry("hcw", "build_hcw", 100, "hcw"),
    "hcw2": ModelEntry("hcw", "build_hcw2", 100, "vaddi"),
    "th": ModelEntry("th", "build_th", 200, "th", options=("rho0",)),
    "th2": ModelEntry("th", "build_th2", 200, "sengupta", options=("rho0",)),
    "ss": ModelEntry("ss", "build", 100, "ss", args=("ss",)),
    "ss2": ModelEntry("ss", "build", 100, "ss2", args=("ss2",)),
    "ss_mean": ModelEntry("ss", "build", 100, "ss_mean", args=("ss_mean",)),
    "ss2_mean": ModelEntry("ss", "build", 100, "ss2_mean", args=("ss2_mean",)),
}
MODEL_NAMES = tuple(REGISTRY)
DEFAULT_WARM_START = {name: e.warm_start for name, e in REGISTRY.items()}
DEFAULT_STEPS = {name: e.default_steps for name, e in REGISTRY.items()}


@lru_cache(maxsize=None)
def _build(name: str, options: tuple) -> Model:
    entry = REGISTRY[name]
    return getattr(importlib.import_module(f".{entry.module}", __name__), entry.builder)(*entry.args, **dict(options))


def get_model(name: str, **options) -> Model:
    """The model ``name`` (one of MODEL_NAMES). Options: truth ``rate`` ("exact" | "ginn"),
    th/th2 ``rho0`` (km)."""
    if name not in MODEL_NAMES:
        raise ValueError(f"unknown model {name!r} (known: {', '.join(MODEL_NAMES)})")
    # options a model does not take (e.g. rate for hcw) are ignored, so they never split its cache
    return _build(name, tuple(sorted((k, v) for k, v in options.items() if k in REGISTRY[name].options)))


__all__ = ["get_model", "Model", "ModelEntry", "REGISTRY", "MODEL_NAMES", "LVLH_NAMES", "DEFAULT_WARM_START",
           "DEFAULT_STEPS"]
