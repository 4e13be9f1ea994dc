"""formopt: design and optimization of spacecraft formations.

Pipeline (one module or subpackage per stage):
constants/elements/frames -> models (CasADi) -> corrections (analytic ICs)
-> nlp (transcription, Ipopt) -> propagate/metrics (verify in truth) -> report/cli.

Units everywhere inside the package: km, s, rad. LVLH (Hill) frame of the chief:
x radial, y along-track, z orbit normal. ECI: inertial, Earth-centred.

Start with :mod:`formopt.api` (``Chief``, ``Deputy``, ``Shooting``, ``Keeping``,
``Reconfiguration``, ``Problem``; ``propagate``, ``correct``, ``solve``, ``compare``, ``sweep``)
and docs/tutorial.md. ``formopt.Chief`` ... ``formopt.InputError``, ``formopt.correct``,
``formopt.solve`` and ``formopt.compare`` are formopt.api's; ``formopt.verify`` is
:func:`formopt.refly.verify_result` (with ``VerifyResult`` and ``ResultFileError``); each is
imported on first use.
"""
__version__ = "0.1.0"

# The public API, imported on first use (PEP 562) so that `import formopt.<module>` stays light:
# formopt.Chief, formopt.solve(...), formopt.verify(result) ... (`formopt.api`, `formopt.refly`).
# formopt.propagate and formopt.sweep stay the module and package of those names; their calls are
# formopt.api.propagate / formopt.api.sweep.
_LAZY = {name: "api" for name in ("Chief", "Deputy", "Shooting", "Keeping", "Reconfiguration", "Problem",
                                  "InputError", "correct", "solve", "compare")}
_LAZY.update({"verify": "refly:verify_result", "VerifyResult": "refly", "ResultFileError": "refly"})


def __getattr__(name):
    where = _LAZY.get(name)
    if where is None:
        raise AttributeError(f"module 'formopt' has no attribute {name!r}")
    import importlib

    module, _, attr = where.partition(":")
    value = getattr(importlib.import_module(f".{module}", __name__), attr or name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
