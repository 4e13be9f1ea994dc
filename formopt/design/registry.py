"""The problem types of the ``design:`` section: name -> the module that parses and solves it.

Adding a problem type is one module in ``formopt/design/`` plus one entry here; the schema's
``design.type`` enum (``formopt.schema``, docs/schema.md) and the parser's error messages read
:data:`TYPES`. This module imports nothing of formopt (the schema reads it cheaply); a type's
module is imported when it is first used.

A problem-type module provides:

- ``KEYS``: the design fields only this type reads (a set; the common fields are in
  :data:`formopt.design.spec.COMMON_KEYS`);
- ``default_horizon(keplerian) -> float | None``: ``horizon_orbits`` when the file gives none
  (None: required);
- ``parse(c, raw, spec, ctx)``: validate the type's own fields into the :class:`DesignSpec`
  (``c`` the error collector, ``ctx`` a :class:`formopt.design.spec.ParseContext`);
- ``solve(problem, spec, progress, options) -> DesignResult``;
- ``analytical_methods_apply``: whether ``formopt compare`` lists every one-impulse
  analytical correction beside the optimized design.

A type may have *modes* (``design.mode``, parsed by the type): another way to solve the same
problem, one module each with ``solve(problem, spec, progress, options)``, named in ``modes``
(keeping: ``receding``, formopt.design.receding). :func:`solver_of` picks the module.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class ProblemType:
    name: str
    module: str        # formopt.design.<module>
    description: str   # one line (docs/schema.md)
    modes: tuple = ()  # ((mode, formopt.design.<module>), ...): design.mode values solved by another module


REGISTRY: dict[str, ProblemType] = {
    "shooting": ProblemType("shooting", "formopt.design.shooting",
                            "drift-free / periodic initial conditions by shooting (one insertion impulse at t = 0)"),
    "keeping": ProblemType("keeping", "formopt.design.keeping",
                           "minimum-dv impulses that meet a keeping requirement (energy_match, no_drift, box)",
                           modes=(("receding", "formopt.design.receding"),)),
    "reconfiguration": ProblemType("reconfiguration", "formopt.design.reconfiguration",
                                   "minimum-dv impulses to a target relative orbit at the end of the horizon"),
}

TYPES: tuple[str, ...] = tuple(REGISTRY)


def problem_type(name: str) -> ModuleType:
    """The module of problem type ``name`` (one of :data:`TYPES`)."""
    return importlib.import_module(REGISTRY[name].module)


def solver_of(spec) -> ModuleType:
    """The module whose ``solve`` solves the parsed design ``spec``: its mode's, else its type's."""
    modes = dict(REGISTRY[spec.type].modes)
    mode = getattr(spec, "mode", None)
    return importlib.import_module(modes[mode]) if mode in modes else problem_type(spec.type)


__all__ = ["ProblemType", "REGISTRY", "TYPES", "problem_type", "solver_of"]
