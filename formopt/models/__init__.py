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

from functools import lru_cache

from .base import LVLH_NAMES, Model

MODEL_NAMES = ("truth", "nonlinear", "hcw", "hcw2", "th", "th2", "ss", "ss2", "ss_mean", "ss2_mean")
# Each model's default analytical warm start (a name of formopt.corrections.METHODS): the method
# with the smallest measured drift in that model over a reference set of chiefs (circular and
# eccentric, i = 28.5-98.2 deg) and deputies; bench/warm_start_table.py, table in notes/warm_start.md.
DEFAULT_WARM_START = {"truth": "sengupta", "nonlinear": "energy", "hcw": "hcw", "hcw2": "vaddi", "th": "th",
                      "th2": "sengupta", "ss": "ss", "ss2": "ss2", "ss_mean": "ss_mean", "ss2_mean": "ss2_mean"}


@lru_cache(maxsize=None)
def _build(name: str, options: tuple) -> Model:
    opts = dict(options)
    if name == "truth":
        from .truth import build

        return build(**opts)
    if name == "nonlinear":
        from .nonlinear import build

        return build()
    if name in ("hcw", "hcw2"):
        from . import hcw

        return hcw.build_hcw() if name == "hcw" else hcw.build_hcw2()
    if name in ("th", "th2"):
        from . import th

        return th.build_th(**opts) if name == "th" else th.build_th2(**opts)
    if name in ("ss", "ss2", "ss_mean", "ss2_mean"):
        from . import ss

        return ss.build(name)
    raise KeyError(name)


def get_model(name: str, **options) -> Model:
    """The model ``name`` (one of MODEL_NAMES). Options: truth ``rate`` ("exact" | "ginn"),
    th/th2 ``rho0`` (km)."""
    if name not in MODEL_NAMES:
        raise ValueError(f"unknown model {name!r} (known: {', '.join(MODEL_NAMES)})")
    return _build(name, tuple(sorted(options.items())))


__all__ = ["get_model", "Model", "MODEL_NAMES", "LVLH_NAMES", "DEFAULT_WARM_START"]
