"""The ``design:`` section: parse and validate it into a :class:`DesignSpec`.

The fields every problem type reads are parsed here (:data:`COMMON_KEYS`); each type's own
fields by its module's ``parse`` (formopt.design.registry). Every error names its field
(``design.impulses.count: expected an integer >= 1, got 0``); all errors of a section are
collected and raised together as one :class:`formopt.problem.ProblemError`.

Model capabilities come from the model (``formopt.models``: ``keplerian``; the structural
Keplerian flag of the NLP maps, which is the model's about a J2 = 0 body) and the per-model
tables ``formopt.models.DEFAULT_WARM_START`` and ``formopt.nlp.shooting.DEFAULT_STEPS``: no
model name is tested here.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from ..constants import (MAX_HORIZON_ORBITS, MAX_NLP_STEPS, MAX_SCP_HORIZON_ORBITS, MAX_SCP_STEPS, MAX_STEPS_PER_ORBIT,
                         ConfigError)
from ..fields import F
from ..io import load_yaml, short
from ..models import DEFAULT_WARM_START, MODEL_NAMES, get_model
from ..nlp.ipopt import DEFAULT_SOLVER, check_ipopt_options, inline_solver_name, load_solver_config
from ..nlp.keeping import ImpulsePlan, Requirement
from ..nlp.shooting import DEFAULT_STEPS
from ..problem import Collector, Problem, ProblemError, finite_float, state_block
from .common import maps_for
from .registry import TYPES, problem_type

DEFAULT_WARM = DEFAULT_WARM_START  # measured per model (formopt.models, notes/warm_start.md)


def _warm_start_methods() -> tuple:
    from ..corrections import METHODS

    return tuple(METHODS)


WARM_START_METHODS = _warm_start_methods()  # formopt.corrections.METHODS: the analytical corrections
COMMON_KEYS = {"type", "model", "warm_start", "horizon_orbits", "horizon_days", "solver", "transcription", "steps_per_orbit",
               "joint", "min_separation_km", "separation_samples_per_orbit", "length_km", "truth_check", "description"}


# the schema rows of the common design fields (formopt.schema; each type's own are its module's SCHEMA)
SCHEMA: tuple = (
    F("design", "-", "-", "mapping", "what `formopt solve` / `compare` do (formopt/design/)"),
    F("design.type", "-", "(required)", " | ".join(TYPES), "problem type (formopt/design/registry.py)"),
    F("design.description", "-", "''", "string", "free text"),
    F("design.model", "-", "truth", " | ".join(MODEL_NAMES), "model of the NLP"),
    F("design.warm_start", "-", "per model (measured, notes/warm_start.md): " + ", ".join(f"{m}: {w}" for m, w in DEFAULT_WARM_START.items()),
      " | ".join(WARM_START_METHODS) + " | none", "initial guess of the NLP"),
    F("design.horizon_orbits", "chief orbits", "shooting: 1 (Keplerian) / 2 (J2); else required",
      f"> 0, <= {MAX_HORIZON_ORBITS:g} (whole for shooting); x steps_per_orbit <= MAX_NLP_STEPS; keeping on the scp "
      f"engine <= {MAX_SCP_HORIZON_ORBITS:g}, x steps_per_orbit <= MAX_SCP_STEPS", "horizon"),
    F("design.horizon_days", "days", "-", "> 0 (keeping only; not with horizon_orbits)",
      "keeping horizon in days (86400 s), converted to chief orbits (osculating period at the epoch)"),
    F("design.solver", "-", "solver_ipopt", "configs/solver_*.yaml name, a path (relative: to the problem file's folder) "
      "or a mapping {name, options}", "Ipopt settings"),
    F("design.solver.name", "-", "solver_ipopt", "as design.solver", "the solver config the options override"),
    F("design.solver.options", "-", "{}", "mapping of Ipopt options (name: number or string)",
      "Ipopt options over the config's ipopt block"),
    F("design.transcription", "-", "single", "single | multiple", "shooting transcription"),
    F("design.steps_per_orbit", "-", "per model", f"integer in [8, {MAX_STEPS_PER_ORBIT}]", "RK4 steps per orbit inside the NLP"),
    F("design.joint", "-", "false", "bool", "solve all deputies in one NLP"),
    F("design.min_separation_km", "km", "none", ">= 0", "joint: minimum distance between every pair at sampled times"),
    F("design.separation_samples_per_orbit", "per orbit", "20", "integer >= 1", "separation sampling"),
    F("design.length_km", "km", "formation size", "> 0", "scale of the NLP variables and tolerances"),
    F("design.truth_check", "-", "-", "mapping", "pass criteria of the truth verification"),
    F("design.truth_check.drift_m_per_orbit", "m/orbit", "0.1 x L[km]", "> 0", "allowed secular drift"),
    F("design.truth_check.position_km", "km", "1e-3 x L", "> 0", "allowed closure / target position error"),
)


def design_fields() -> tuple:
    """The schema rows of the design section: the common ones, then each registered type's own
    (its module's ``SCHEMA``, which includes the fields of the modes and cores it parses), each
    path once, in registry order."""
    rows, seen = [], set()
    for row in SCHEMA + tuple(r for t in TYPES for r in problem_type(t).SCHEMA):
        if row.path not in seen:
            seen.add(row.path)
            rows.append(row)
    return tuple(rows)


def design_keys() -> set:
    """Every field of the design section: the common ones and each registered type's own."""
    keys = set(COMMON_KEYS)
    for t in TYPES:
        keys |= set(problem_type(t).KEYS)
    return keys


@dataclass
class TruthCheck:
    """The design's ``truth_check`` tolerances: along-track drift (m/orbit) and position (km);
    None = the default of the problem type."""

    drift_m_per_orbit: Optional[float] = None
    position_km: Optional[float] = None


@dataclass
class DesignSpec:
    """The validated ``design:`` section (docs/schema.md lists every field)."""

    type: str
    model: str = "truth"
    warm_start: Optional[str] = None        # resolved default per model; "none" -> None
    warm_start_given: bool = False
    horizon_orbits: float = 2.0
    solver: str = DEFAULT_SOLVER
    free: tuple = ("vx", "vy", "vz")
    objective: str = "geometry"
    weights: Optional[tuple] = None
    secular: tuple = ("along_track",)
    closure: str = "along_track"
    transcription: str = "single"
    integrator: str = "rk4"
    nodes_per_orbit: int = 1
    impulses: Optional[ImpulsePlan] = None
    requirement: Optional[Requirement] = None
    targets: dict = field(default_factory=dict)   # deputy name -> LVLH (6,) at the epoch
    max_dv_mps: Optional[float] = None
    joint: bool = False
    min_separation_km: Optional[float] = None
    separation_samples_per_orbit: int = 20
    steps_per_orbit: Optional[int] = None
    length_km: Optional[float] = None
    verify_orbits: Optional[float] = None
    truth_check: TruthCheck = field(default_factory=TruthCheck)
    compare_warm_start: bool = True
    epigraph: str = "sqrt"
    horizon_days: Optional[float] = None    # given instead of horizon_orbits (keeping)
    engine: str = "full_nlp"                # keeping: full_nlp (formopt.nlp.keeping) | scp (formopt.nlp.keeping_scp)
    engine_given: str = "auto"
    min_rn_separation_km: Optional[float] = None  # keeping: design.safety.min_rn_separation_km
    mode: str = "plan"                      # keeping: plan (one NLP over the horizon) | receding (formopt.design.receding)
    receding: Any = None                    # keeping, mode receding: formopt.design.receding.RecedingSpec

    @property
    def nlp_steps_per_orbit(self) -> int:
        """RK4 steps per orbit inside the NLP: the design's, else the model's default."""
        return self.steps_per_orbit or DEFAULT_STEPS.get(self.model, 200)


@dataclass
class ParseContext:
    """What a type's parser may need beyond the raw mapping."""

    problem: Optional[Problem]
    keplerian: bool           # the model about this problem's body has no J2 anywhere
    names: list               # deputy names (empty without a problem)


class DesignCollector(Collector):
    """The problem file's error collector (add, unknown, vector, mapping: every message starts
    with the field path), with the design section's optional-field readers: a missing or bad
    value gives the default (bad ones also an error)."""

    def number(self, d, key, path, lo=None, lo_open=False, hi=None, default=None):
        """A finite number at ``d[key]`` within [lo, hi] (lo excluded with ``lo_open``), or ``default``; an error at ``path.key`` otherwise."""
        if key not in d:
            return default
        v = d[key]
        if finite_float(v) is None:
            self.add(f"{path}.{key}", f"expected a finite number, got {short(v)}")
            return default
        if lo is not None and (v < lo or (lo_open and v == lo)):
            self.add(f"{path}.{key}", f"expected a number {'>' if lo_open else '>='} {lo:g}, got {v!r}")
            return default
        if hi is not None and v > hi:
            self.add(f"{path}.{key}", f"expected a number <= {hi:g}, got {v!r}")
            return default
        return float(v)

    def integer(self, d, key, path, lo=1, default=None, hi=None):
        """An integer at ``d[key]`` within [lo, hi], or ``default``; an error at ``path.key`` otherwise."""
        if key not in d:
            return default
        v = d[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            self.add(f"{path}.{key}", f"expected an integer >= {lo}, got {short(v)}")
            return default
        if hi is not None and v > hi:
            self.add(f"{path}.{key}", f"expected an integer <= {hi} (documented limit), got {short(v)}")
            return default
        return int(v)

    def choice(self, d, key, path, options, default=None):
        """One of ``options`` at ``d[key]``, or ``default``; an error naming them otherwise."""
        if key not in d:
            return default
        v = d[key]
        if not isinstance(v, str) or v not in options:
            self.add(f"{path}.{key}", f"expected one of {', '.join(options)}, got {short(v)}")
            return default
        return v

    def boolean(self, d, key, path, default=False):
        """True or False at ``d[key]``, or ``default``; an error at ``path.key`` otherwise."""
        if key not in d:
            return default
        v = d[key]
        if not isinstance(v, bool):
            self.add(f"{path}.{key}", f"expected true or false, got {short(v)}")
            return default
        return v


def lvlh_block(c: DesignCollector, raw, path) -> Optional[np.ndarray]:
    """``{lvlh: {r_km: [3], v_kms: [3]}}`` -> the LVLH state (6,), or None (with the error)."""
    if not isinstance(raw, dict):
        c.add(path, "expected {lvlh: {r_km: [3], v_kms: [3]}}")
        return None
    c.unknown(raw, {"lvlh"}, path)
    if "lvlh" not in raw:
        c.add(f"{path}.lvlh", "missing")
        return None
    rv = state_block(c, raw["lvlh"], f"{path}.lvlh")
    return None if rv is None else np.concatenate(rv)


def _keplerian(model: str, problem: Optional[Problem]) -> bool:
    """The model's declared capability; about a problem's body, the NLP maps' structural flag
    (a J2 model whose J2 comes from the body is Keplerian about a J2 = 0 body)."""
    m = get_model(model)
    if problem is None or m.keplerian or not m.has_j2:
        return bool(m.keplerian)
    return bool(maps_for(problem, model).keplerian)


def parse_design(raw: Any, problem: Optional[Problem] = None) -> DesignSpec:
    """Validate the ``design:`` mapping into a :class:`DesignSpec`.

    Raises :class:`formopt.problem.ProblemError` (a ConfigError) listing every error, each
    naming its field, e.g. ``design.impulses.count: expected an integer >= 1, got 0``.
    """
    c = DesignCollector()
    P = "design"
    if raw is None:
        raise ProblemError([f"{P}: missing (a design section is needed to solve a problem)"])
    if not isinstance(raw, dict):
        raise ProblemError([f"{P}: expected a mapping, got {type(raw).__name__}"])
    c.unknown(raw, design_keys(), P)
    typ = raw.get("type")
    if not isinstance(typ, str) or typ not in TYPES:
        c.add(f"{P}.type", "missing" if typ is None else f"expected one of {', '.join(TYPES)}, got {short(typ)}")
        raise ProblemError(c.errors)
    kind = problem_type(typ)
    model = c.choice(raw, "model", P, MODEL_NAMES, "truth")
    spec = DesignSpec(type=typ, model=model)
    # structural: a J2 model zeroes the secular drift instead of closing the orbit
    keplerian = _keplerian(model, problem)
    _parse_warm_start(c, raw, spec)
    _parse_solver(c, raw, spec, problem)
    spec.steps_per_orbit = c.integer(raw, "steps_per_orbit", P, lo=8, hi=MAX_STEPS_PER_ORBIT)
    spec.length_km = c.number(raw, "length_km", P, lo=0.0, lo_open=True)
    spec.transcription = c.choice(raw, "transcription", P, ("single", "multiple"), "single")
    spec.joint = c.boolean(raw, "joint", P, False)
    spec.min_separation_km = c.number(raw, "min_separation_km", P, lo=0.0)
    spec.separation_samples_per_orbit = c.integer(raw, "separation_samples_per_orbit", P, lo=1, default=20, hi=MAX_STEPS_PER_ORBIT)
    tc = raw.get("truth_check", {})
    if not isinstance(tc, dict):
        c.add(f"{P}.truth_check", "expected a mapping {drift_m_per_orbit, position_km}")
    else:
        c.unknown(tc, {"drift_m_per_orbit", "position_km"}, f"{P}.truth_check")
        spec.truth_check = TruthCheck(c.number(tc, "drift_m_per_orbit", f"{P}.truth_check", lo=0.0, lo_open=True),
                                      c.number(tc, "position_km", f"{P}.truth_check", lo=0.0, lo_open=True))
    # horizon (keeping may be long: the long-horizon engine's limits, checked again per engine by the type)
    default_h = kind.default_horizon(keplerian)
    long_ok = typ == "keeping"
    h_max = MAX_SCP_HORIZON_ORBITS if long_ok else MAX_HORIZON_ORBITS
    if "horizon_days" in raw:
        if not long_ok:
            c.add(f"{P}.horizon_days", f"only used by type keeping, not {typ} (give horizon_orbits)")
        elif "horizon_orbits" in raw:
            c.add(f"{P}.horizon_days", "give horizon_orbits or horizon_days, not both")
        else:
            spec.horizon_days = c.number(raw, "horizon_days", P, lo=0.0, lo_open=True)
            if spec.horizon_days is not None and problem is not None and problem.chief is not None:
                h = spec.horizon_days * 86400.0 / problem.chief.period
                if h > h_max:
                    c.add(f"{P}.horizon_days", f"{spec.horizon_days:g} days = {h:.6g} chief orbits: at most {h_max:g} "
                                               f"(MAX_SCP_HORIZON_ORBITS)")
                else:
                    spec.horizon_orbits = h
    elif "horizon_orbits" not in raw and default_h is None:
        c.add(f"{P}.horizon_orbits", "missing (chief periods of the keeping / reconfiguration window)")
    if "horizon_days" not in raw or not long_ok:
        spec.horizon_orbits = c.number(raw, "horizon_orbits", P, lo=0.0, lo_open=True, hi=h_max, default=default_h or 1.0)
    spo_nlp = spec.nlp_steps_per_orbit
    steps_max = MAX_SCP_STEPS if long_ok else MAX_NLP_STEPS
    if spec.horizon_orbits * spo_nlp > steps_max:
        c.add(f"{P}.horizon_orbits", f"horizon_orbits x steps_per_orbit = {spec.horizon_orbits * spo_nlp:.6g} steps: at most "
                                     f"{steps_max} ({'MAX_SCP_STEPS' if long_ok else 'MAX_NLP_STEPS'})")
    names = [d.name for d in problem.deputies] if problem is not None else []
    kind.parse(c, raw, spec, ParseContext(problem=problem, keplerian=keplerian, names=names))
    if spec.joint and problem is not None and len(problem.deputies) < 2:
        c.add(f"{P}.joint", "needs at least two deputies")
    if c.errors:
        raise ProblemError(c.errors)
    return spec


def _parse_warm_start(c: DesignCollector, raw: dict, spec: DesignSpec) -> None:
    P = "design"
    if "warm_start" in raw:
        ws = raw["warm_start"]
        if ws is None or ws is False or ws == "none":
            spec.warm_start = None
        elif isinstance(ws, str) and ws in WARM_START_METHODS:
            spec.warm_start = ws
        else:
            c.add(f"{P}.warm_start", f"expected one of {', '.join(WARM_START_METHODS)} or none, got {short(ws)}")
        spec.warm_start_given = True
    else:
        spec.warm_start = DEFAULT_WARM.get(spec.model)


def _parse_solver(c: DesignCollector, raw: dict, spec: DesignSpec, problem: Optional[Problem] = None) -> None:
    """``design.solver``: a config name, a path (a relative one is read from the problem file's
    folder) or ``{name, options}`` (the named config with Ipopt options overridden). The spec
    keeps one string: the name or absolute path, ``NAME+{json}`` with options
    (formopt.nlp.ipopt.inline_solver_name)."""
    P = "design"
    given = raw.get("solver", DEFAULT_SOLVER)
    spec.solver = DEFAULT_SOLVER
    where, options = f"{P}.solver", {}
    if isinstance(given, dict):
        c.unknown(given, {"name", "options"}, where)
        options = given.get("options", {})
        if not isinstance(options, dict):
            c.add(f"{where}.options", f"expected a mapping of Ipopt options, got {short(options)}")
            return
        given, where = given.get("name", DEFAULT_SOLVER), f"{where}.name"
    if not isinstance(given, str) or len(given) > 255 or "\0" in given or not given.strip():
        c.add(where, f"expected a solver config name, got {short(given)}")
        return
    name = given
    base_dir = Path(problem.source).parent if problem is not None and problem.source else None  # (a str in sweep workers)
    if Path(name).suffix and not Path(name).is_absolute() and base_dir is not None:
        name = str((base_dir / name).resolve())  # relative to the problem file, not the current directory
    try:
        _precheck_solver_file(name, where)
        load_solver_config(name)
        if options:
            check_ipopt_options(options, f"{P}.solver.options")
    except ConfigError as exc:
        msg = str(exc)
        c.errors.append(msg if msg.startswith(where) or where == f"{P}.solver" else msg.replace(f"{P}.solver:", f"{where}:", 1))
        return
    except (OSError, UnicodeError, ValueError) as exc:  # formopt.nlp.ipopt reads the file itself
        c.add(where, f"cannot read the solver config ({type(exc).__name__})")
        return
    spec.solver = inline_solver_name(name, options)


def _precheck_solver_file(name: str, where: str = "design.solver") -> None:
    """A solver config given as a path goes through the bounded reader first (size, binary, UTF-8,
    depth, aliases, duplicate keys) before formopt.nlp.ipopt parses it."""
    path = Path(name)
    if path.suffix and path.exists():
        if not path.is_file():
            raise ConfigError(f"{where}: {short(name)} is not a regular file")
        load_yaml(path, "solver config")


def resolved_design(problem: Problem) -> Optional[dict]:
    """The problem's design section with every default filled in (``formopt show``), or None."""
    if "design" not in problem.sections:
        return None
    return asdict(parse_design(problem.sections["design"], problem))


__all__ = ["DesignSpec", "TruthCheck", "ParseContext", "DesignCollector", "parse_design", "lvlh_block", "design_keys",
           "resolved_design", "COMMON_KEYS", "DEFAULT_WARM", "WARM_START_METHODS", "SCHEMA", "design_fields"]
