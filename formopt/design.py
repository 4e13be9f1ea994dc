"""Design problems (the ``design:`` section): parse and validate, solve with Ipopt, verify in truth.

Schema (contract keys first; the others are additions). Units in the names; km, s, rad inside.

    design:
      type: shooting | keeping | reconfiguration           # required
      model: truth                                         # any of formopt.models.MODEL_NAMES
      warm_start: ss                                       # analytical method name, or none
      horizon_orbits: 2                                    # chief periods
      solver: solver_ipopt                                 # configs/<name>.yaml
      # shooting
      free: [vx, vy, vz]                                   # components of the initial LVLH state
      objective: geometry | insertion_dv
      weights: [1, 1, 1, 1, 1, 1]                          # geometry objective (x..vz, scaled)
      secular: [along_track]                               # J2 models: + radial, cross_track
      closure: along_track | full                          # Keplerian models
      transcription: single | multiple
      integrator: rk4 | cvodes                             # single shooting
      nodes_per_orbit: 1                                   # multiple shooting
      # keeping / reconfiguration
      impulses: {count: 2, times_orbits: [0, 0.5]}         # or {count: 2, free_times: true,
                                                           #     window_orbits: [0, 1], min_gap_orbits: 0}
      requirement: {type: energy_match | no_drift | box, tolerance_km: 0.05,
                    samples_per_orbit: 20, from_orbits: 1.0, drift_orbits: 2}
      target: {lvlh: {r_km: [3], v_kms: [3]}}              # reconfiguration (box: the reference)
      targets: {deputy1: {lvlh: {...}}, ...}               # one target per deputy
      max_dv_mps: 5.0                                      # per impulse
      epigraph: sqrt | square                              # smooth form of |dv| (nlp/keeping.py)
      # several deputies
      joint: false
      min_separation_km: 0.1
      separation_samples_per_orbit: 20
      # common
      steps_per_orbit: 200                                 # RK4 steps per orbit inside the NLP
      length_km: 10                                        # scale L (default: formation size)
      verify_orbits: 30                                    # truth re-propagation span (shooting)
      truth_check: {drift_m_per_orbit: 0.05, position_km: 0.01}
      compare_warm_start: true                             # shooting: also solve from the given state

Result document: {"type", "model", "status" ("ok" | "failed"), "failures", "formulation",
"deputies": [{"name", "initial_lvlh" (6: the state at t = 0 before the impulses; flying it with
"impulses" reproduces the design; shooting also gives "given_lvlh" and "designed_lvlh"),
"impulses": [{"t_s", "dv_mps" (3, LVLH)}], "total_dv_mps", "truth": {"along_track_drift_m_per_orbit",
"requirement_residual", "passed", ...}, "analytical": {...}, "solver": {...}, "lower_bound"}],
"analytical": {"method", "total_dv_mps", "truth"}, "solver": {"status", "iterations", "wall_s",
"solves", "runs"}, "lower_bound": {...} | null, "warm_start", "warm_start_used", "build_s"}
(build_s: the NLP build time this call paid; 0 when a cached build of the same shape was reused).

``solve_problem(problem, progress=None)`` returns the JSON-serializable result document;
``compare_problem(problem)`` adds the analytical-vs-optimized table. A run's ``status`` is "ok"
only when every Ipopt solve succeeded and every truth check passed, else "failed" (with the
reasons in ``failures``). "m" and "m/s" fields are 1e-3 of the body config's distance unit (for
``configs/normalized.yaml`` that is 1e-3 a0).

Truth checks (pass criteria): the optimized design is flown in ``truth`` (cvodes, the problem's
LVLH frame rate). Shooting: |secular along-track drift| (formopt.verify, slope of the per-orbit
mean of y over ``verify_orbits``) <= drift_m_per_orbit, and for Keplerian models the truth
closure |r(NT) - r(0)| <= position_km. Keeping energy_match / no_drift: |drift| over the whole
orbits after the last impulse (at least 2) <= drift_m_per_orbit. Box: max |r - r_ref| after
t_keep, r_ref the reference flown in truth, <= tolerance_km + position_km. Reconfiguration:
|r(H) - r_target(H)| <= position_km, the target relative orbit flown in truth. Defaults scale
with the formation size L: drift_m_per_orbit = 0.1 L[km] m/orbit, position_km = 1e-3 L.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import numpy as np

from .constants import (MAX_HORIZON_ORBITS, MAX_IMPULSES, MAX_NLP_STEPS, MAX_ORBITS, MAX_STEPS_PER_ORBIT, ConfigError)
from .io import short
from .elements import Chief
from .metrics import along_track_drift, energy_mismatch
from .models import DEFAULT_WARM_START, MODEL_NAMES, get_model
from .nlp.ipopt import DEFAULT_SOLVER, build_count, load_solver_config
from .nlp.keeping import ImpulsePlan, Requirement, fly, impulsive_solver
from .nlp.lvlh_sx import ModelMaps
from .nlp.shooting import DEFAULT_STEPS, FREE_NAMES, SECULAR_TERMS, shooting_solver
from .periods import orbit_definition, orbit_period
from .problem import Problem, ProblemError, _Collector, _state_block, finite_float
from .verify import verify_in_truth

TYPES = ("shooting", "keeping", "reconfiguration")
KEEP_REQUIREMENTS = ("energy_match", "no_drift", "box")
DEFAULT_WARM = DEFAULT_WARM_START  # measured per model (formopt.models, notes/warm_start.md)
def _warm_start_methods() -> tuple:
    from .corrections import METHODS

    return tuple(METHODS)


WARM_START_METHODS = _warm_start_methods()  # formopt.corrections.METHODS: the analytical corrections
DESIGN_KEYS = {
    "type", "model", "warm_start", "horizon_orbits", "impulses", "requirement", "target", "targets", "free",
    "min_separation_km", "solver", "objective", "weights", "secular", "closure", "transcription", "integrator",
    "nodes_per_orbit", "steps_per_orbit", "max_dv_mps", "joint", "separation_samples_per_orbit", "length_km",
    "verify_orbits", "truth_check", "compare_warm_start", "description", "epigraph",
}


# =========================================================================== spec
@dataclass
class TruthCheck:
    drift_m_per_orbit: Optional[float] = None
    position_km: Optional[float] = None


@dataclass
class DesignSpec:
    """The validated ``design:`` section (see the module docstring for every field)."""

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


class _C(_Collector):
    """The problem file's error collector (add, unknown, vector, mapping: every message starts
    with the field path), with the design section's optional-field readers: a missing or bad
    value gives the default (bad ones also an error)."""

    def number(self, d, key, path, lo=None, lo_open=False, hi=None, default=None):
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
        if key not in d:
            return default
        v = d[key]
        if not isinstance(v, str) or v not in options:
            self.add(f"{path}.{key}", f"expected one of {', '.join(options)}, got {short(v)}")
            return default
        return v

    def boolean(self, d, key, path, default=False):
        if key not in d:
            return default
        v = d[key]
        if not isinstance(v, bool):
            self.add(f"{path}.{key}", f"expected true or false, got {short(v)}")
            return default
        return v


def _lvlh_block(c: _C, raw, path) -> Optional[np.ndarray]:
    if not isinstance(raw, dict):
        c.add(path, "expected {lvlh: {r_km: [3], v_kms: [3]}}")
        return None
    c.unknown(raw, {"lvlh"}, path)
    if "lvlh" not in raw:
        c.add(f"{path}.lvlh", "missing")
        return None
    rv = _state_block(c, raw["lvlh"], f"{path}.lvlh")
    return None if rv is None else np.concatenate(rv)


def parse_design(raw: Any, problem: Optional[Problem] = None) -> DesignSpec:
    """Validate the ``design:`` mapping into a :class:`DesignSpec`.

    Raises :class:`formopt.problem.ProblemError` (a ConfigError) listing every error, each
    naming its field, e.g. ``design.impulses.count: expected an integer >= 1, got 0``.
    """
    c = _C()
    P = "design"
    if raw is None:
        raise ProblemError([f"{P}: missing (a design section is needed to solve a problem)"])
    if not isinstance(raw, dict):
        raise ProblemError([f"{P}: expected a mapping, got {type(raw).__name__}"])
    c.unknown(raw, DESIGN_KEYS, P)
    typ = raw.get("type")
    if not isinstance(typ, str) or typ not in TYPES:
        c.add(f"{P}.type", "missing" if typ is None else f"expected one of {', '.join(TYPES)}, got {short(typ)}")
        raise ProblemError(c.errors)
    model = c.choice(raw, "model", P, MODEL_NAMES, "truth")
    spec = DesignSpec(type=typ, model=model)
    j2_body = problem is not None and problem.body.j2 != 0.0
    # structural: a J2 model, or truth about a J2 body, zeroes the secular drift instead of closing the orbit
    # (the model's declared capability; the truth model is Keplerian about a body with J2 = 0)
    keplerian = get_model(model).keplerian or (model == "truth" and problem is not None and not j2_body)
    # warm start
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
        spec.warm_start = DEFAULT_WARM.get(model)
    # solver
    spec.solver = raw.get("solver", DEFAULT_SOLVER)
    if not isinstance(spec.solver, str):
        c.add(f"{P}.solver", f"expected a solver config name, got {short(spec.solver)}")
        spec.solver = DEFAULT_SOLVER
    elif len(spec.solver) > 255 or "\0" in spec.solver or not spec.solver.strip():
        c.add(f"{P}.solver", f"expected a solver config name, got {short(spec.solver)}")
        spec.solver = DEFAULT_SOLVER
    else:
        try:
            _precheck_solver_file(spec.solver)
            load_solver_config(spec.solver)
        except ConfigError as exc:
            c.errors.append(str(exc))
        except (OSError, UnicodeError, ValueError) as exc:  # formopt.nlp.ipopt reads the file itself
            c.add(f"{P}.solver", f"cannot read the solver config ({type(exc).__name__})")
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
    # horizon
    default_h = {"shooting": 1.0 if keplerian else 2.0}.get(typ)
    if "horizon_orbits" not in raw and default_h is None:
        c.add(f"{P}.horizon_orbits", "missing (chief periods of the keeping / reconfiguration window)")
    spec.horizon_orbits = c.number(raw, "horizon_orbits", P, lo=0.0, lo_open=True, hi=MAX_HORIZON_ORBITS, default=default_h or 1.0)
    spo_nlp = spec.steps_per_orbit or DEFAULT_STEPS.get(model, 200)
    if spec.horizon_orbits * spo_nlp > MAX_NLP_STEPS:
        c.add(f"{P}.horizon_orbits", f"horizon_orbits x steps_per_orbit = {spec.horizon_orbits * spo_nlp:.6g} steps: at most "
                                     f"{MAX_NLP_STEPS} (MAX_NLP_STEPS)")
    names = [d.name for d in problem.deputies] if problem is not None else []
    if typ == "shooting":
        _parse_shooting(c, raw, spec, keplerian)
    else:
        _parse_impulsive(c, raw, spec, keplerian, names)
    if spec.joint and problem is not None and len(problem.deputies) < 2:
        c.add(f"{P}.joint", "needs at least two deputies")
    if c.errors:
        raise ProblemError(c.errors)
    return spec


def _precheck_solver_file(name: str) -> None:
    """A solver config given as a path goes through the bounded reader first (size, binary, UTF-8,
    depth, aliases, duplicate keys) before formopt.nlp.ipopt parses it."""
    from pathlib import Path

    from .io import load_yaml

    path = Path(name)
    if path.suffix and path.exists():
        if not path.is_file():
            raise ConfigError(f"design.solver: {short(name)} is not a regular file")
        load_yaml(path, "solver config")


def _parse_shooting(c: _C, raw, spec: DesignSpec, keplerian: bool) -> None:
    P = "design"
    for k in ("impulses", "requirement", "max_dv_mps", "epigraph"):
        if k in raw:
            c.add(f"{P}.{k}", "not used by type shooting (keeping / reconfiguration only)")
    if spec.horizon_orbits != int(spec.horizon_orbits):
        c.add(f"{P}.horizon_orbits", f"shooting needs a whole number of orbits, got {spec.horizon_orbits:g}")
    elif not keplerian and spec.horizon_orbits < 2:
        c.add(f"{P}.horizon_orbits", f"J2 models need >= 2 orbits (slope of per-orbit means), got {spec.horizon_orbits:g}")
    free = raw.get("free", list(spec.free))
    if (not isinstance(free, list) or not free or any(not isinstance(f, str) or f not in FREE_NAMES for f in free)
            or len(set(free)) != len(free)):
        c.add(f"{P}.free", f"expected a non-empty list of distinct components from {', '.join(FREE_NAMES)}, got {short(free)}")
        free = ["vy"]
    spec.free = tuple(free)
    spec.objective = c.choice(raw, "objective", P, ("geometry", "insertion_dv"), "geometry")
    if spec.objective == "insertion_dv" and any(f in ("x", "y", "z") for f in spec.free):
        c.add(f"{P}.free", f"objective insertion_dv changes velocities only, got position components in {list(spec.free)}")
    if "weights" in raw:
        w = raw["weights"]
        if not isinstance(w, list) or len(w) != 6 or any(finite_float(a) is None or a <= 0 for a in w):
            c.add(f"{P}.weights", f"expected 6 positive numbers (finite; x, y, z, vx, vy, vz), got {short(w)}")
        else:
            spec.weights = tuple(float(a) for a in w)
    sec = raw.get("secular", list(spec.secular))
    if (not isinstance(sec, list) or not sec or any(not isinstance(s, str) or s not in SECULAR_TERMS for s in sec)
            or len(set(sec)) != len(sec)):
        c.add(f"{P}.secular", f"expected a non-empty list from {', '.join(SECULAR_TERMS)}, got {short(sec)}")
    else:
        spec.secular = tuple(sec)
        if not keplerian and len(sec) > len(spec.free):
            c.add(f"{P}.secular", f"{len(sec)} secular constraints need at least as many free components, got {len(spec.free)}")
    spec.closure = c.choice(raw, "closure", P, ("along_track", "full"), "along_track")
    if spec.closure == "full" and len(spec.free) < 6:
        c.add(f"{P}.closure", "full closure (6 equations) needs all six components in design.free")
    spec.integrator = c.choice(raw, "integrator", P, ("rk4", "cvodes"), "rk4")
    if spec.integrator == "cvodes" and spec.transcription != "single":
        c.add(f"{P}.integrator", "cvodes is offered with single shooting only")
    spec.nodes_per_orbit = c.integer(raw, "nodes_per_orbit", P, lo=1, default=1, hi=MAX_STEPS_PER_ORBIT)
    spo = spec.steps_per_orbit or DEFAULT_STEPS.get(spec.model, 200)
    if spo % spec.nodes_per_orbit:
        c.add(f"{P}.nodes_per_orbit", f"must divide steps_per_orbit ({spo}), got {spec.nodes_per_orbit}")
    spec.verify_orbits = c.number(raw, "verify_orbits", P, lo=2.0, hi=MAX_ORBITS, default=max(10.0, spec.horizon_orbits))
    spec.compare_warm_start = c.boolean(raw, "compare_warm_start", P, True)
    for k in ("target", "targets"):
        if k in raw:
            c.add(f"{P}.{k}", "not used by type shooting")


def _parse_impulsive(c: _C, raw, spec: DesignSpec, keplerian: bool, names: list) -> None:
    P = "design"
    for k in ("free", "objective", "weights", "secular", "closure", "integrator", "nodes_per_orbit", "compare_warm_start"):
        if k in raw:
            c.add(f"{P}.{k}", f"only used by type shooting, not {spec.type}")
    H = spec.horizon_orbits
    imp = raw.get("impulses")
    if imp is None:
        c.add(f"{P}.impulses", "missing ({count, times_orbits: [...]} or {count, free_times: true})")
    elif not isinstance(imp, dict):
        c.add(f"{P}.impulses", f"expected a mapping, got {type(imp).__name__}")
    else:
        Q = f"{P}.impulses"
        c.unknown(imp, {"count", "times_orbits", "free_times", "window_orbits", "min_gap_orbits"}, Q)
        if "count" not in imp:
            c.add(f"{Q}.count", "missing")
        count = c.integer(imp, "count", Q, lo=1, hi=MAX_IMPULSES)
        free = c.boolean(imp, "free_times", Q, False)
        times = imp.get("times_orbits")
        plan = None
        if count is not None:
            if free and times is not None:
                c.add(Q, "give either times_orbits or free_times: true, not both")
            elif not free and times is None:
                c.add(f"{Q}.times_orbits", "missing (or set free_times: true)")
            elif not free:
                if not isinstance(times, list) or len(times) != count or any(finite_float(t) is None for t in times):
                    c.add(f"{Q}.times_orbits", f"expected {count} numbers (finite, one per impulse), got {short(times)}")
                elif any(t < 0 or t > H for t in times):
                    c.add(f"{Q}.times_orbits", f"expected times inside [0, horizon_orbits = {H:g}], got {short(times)}")
                elif any(b < a for a, b in zip(times, times[1:])):
                    c.add(f"{Q}.times_orbits", f"expected non-decreasing times, got {short(times)}")
                elif len(set(times)) != len(times):
                    c.add(f"{Q}.times_orbits", f"two impulses at the same time, got {short(times)} (merge them)")
                else:
                    plan = ImpulsePlan(count=count, times_orbits=[float(t) for t in times])
            else:
                win = imp.get("window_orbits", [0.0, H])
                if (not isinstance(win, list) or len(win) != 2 or any(finite_float(t) is None for t in win)
                        or not 0 <= win[0] < win[1] <= H):
                    c.add(f"{Q}.window_orbits", f"expected [t_min, t_max] with 0 <= t_min < t_max <= {H:g}, got {short(win)}")
                    win = [0.0, H]
                gap = c.number(imp, "min_gap_orbits", Q, lo=0.0, default=0.0)
                if gap * (count - 1) > win[1] - win[0]:
                    c.add(f"{Q}.min_gap_orbits", f"{count} impulses {gap:g} orbits apart do not fit the window {win}")
                plan = ImpulsePlan(count=count, free_times=True, window_orbits=(float(win[0]), float(win[1])), min_gap_orbits=gap)
        spec.impulses = plan
    # requirement
    req = raw.get("requirement")
    if spec.type == "keeping":
        if req is None:
            c.add(f"{P}.requirement", "missing ({type: energy_match | no_drift | box})")
        elif not isinstance(req, dict):
            c.add(f"{P}.requirement", f"expected a mapping, got {type(req).__name__}")
        else:
            Q = f"{P}.requirement"
            c.unknown(req, {"type", "tolerance_km", "samples_per_orbit", "from_orbits", "drift_orbits"}, Q)
            rt = req.get("type")
            if not isinstance(rt, str) or rt not in KEEP_REQUIREMENTS:
                c.add(f"{Q}.type", "missing" if rt is None else f"expected one of {', '.join(KEEP_REQUIREMENTS)}, got {short(rt)}")
            else:
                r = Requirement(type=rt)
                if rt == "energy_match" and not keplerian:
                    c.add(f"{Q}.type", f"energy_match needs a Keplerian model (hcw, hcw2, nonlinear, th, th2, or truth "
                                       f"with a J2 = 0 body), got model {spec.model}")
                if rt == "box":
                    if "tolerance_km" not in req:
                        c.add(f"{Q}.tolerance_km", "missing (box half-size, km)")
                    r.tolerance_km = c.number(req, "tolerance_km", Q, lo=0.0, lo_open=True, default=1.0)
                    r.samples_per_orbit = c.integer(req, "samples_per_orbit", Q, lo=1, default=20, hi=MAX_STEPS_PER_ORBIT)
                    r.from_orbits = c.number(req, "from_orbits", Q, lo=0.0, hi=H)
                    if spec.impulses is not None and spec.impulses.free_times:
                        if r.from_orbits is None:
                            c.add(f"{Q}.from_orbits", "missing: box with free impulse times needs the time from which the box holds")
                        elif r.from_orbits < spec.impulses.window_orbits[1]:
                            c.add(f"{Q}.from_orbits", f"the impulse window must end by from_orbits ({r.from_orbits:g}); "
                                                     f"set impulses.window_orbits accordingly")
                    elif spec.impulses is not None and r.from_orbits is not None and r.from_orbits < max(spec.impulses.times_orbits):
                        c.add(f"{Q}.from_orbits", f"expected >= the last impulse time {max(spec.impulses.times_orbits):g}, got {r.from_orbits:g}")
                    if (r.from_orbits if r.from_orbits is not None else (max(spec.impulses.times_orbits) if spec.impulses and spec.impulses.times_orbits else 0.0)) >= H:
                        c.add(f"{Q}.from_orbits", "the box must hold over part of the horizon (keep time < horizon_orbits)")
                if rt == "no_drift":
                    r.drift_orbits = c.integer(req, "drift_orbits", Q, lo=2, default=2, hi=int(MAX_HORIZON_ORBITS))
                spec.requirement = r
    else:
        if req is not None:
            c.add(f"{P}.requirement", "not used by type reconfiguration (the requirement is the target)")
        spec.requirement = Requirement(type="reconfiguration")
    # targets
    if "target" in raw and "targets" in raw:
        c.add(f"{P}.target", "give target (one deputy) or targets (per deputy), not both")
    if "target" in raw:
        t = _lvlh_block(c, raw["target"], f"{P}.target")
        if t is not None:
            if len(names) > 1:
                c.add(f"{P}.target", f"the problem has {len(names)} deputies: give design.targets: {{name: {{lvlh: ...}}}}")
            else:
                spec.targets = {names[0] if names else "deputy1": t}
    if "targets" in raw:
        tt = raw["targets"]
        if not isinstance(tt, dict):
            c.add(f"{P}.targets", "expected a mapping deputy name -> {lvlh: {r_km, v_kms}}")
        else:
            for k, v in tt.items():
                if names and k not in names:
                    c.add(f"{P}.targets.{k}", f"no deputy named {k!r} (deputies: {', '.join(names)})")
                    continue
                t = _lvlh_block(c, v, f"{P}.targets.{k}")
                if t is not None:
                    spec.targets[k] = t
    if spec.type == "reconfiguration":
        missing = [n for n in names if n not in spec.targets]
        if not spec.targets or missing:
            c.add(f"{P}.target", "missing: reconfiguration needs a target relative orbit"
                  + (f" for {', '.join(missing)}" if missing and spec.targets else ""))
    spec.max_dv_mps = c.number(raw, "max_dv_mps", P, lo=0.0, lo_open=True)
    spec.epigraph = c.choice(raw, "epigraph", P, ("sqrt", "square"), "sqrt")
    if "verify_orbits" in raw:
        c.add(f"{P}.verify_orbits", "only used by type shooting (keeping / reconfiguration verify the horizon)")


# =========================================================================== helpers
def _maps(problem: Problem, model_name: str) -> ModelMaps:
    model = get_model(model_name, rate=problem.frame_rate) if model_name == "truth" else get_model(model_name)
    return ModelMaps(model, problem.chief, problem.frame_rate if model_name == "truth" else None)


def formation_length(problem: Problem, spec: DesignSpec) -> float:
    """Scale L (km): design.length_km, else the largest deputy / target position norm."""
    if spec.length_km:
        return spec.length_km
    vals = [float(np.linalg.norm(d.lvlh[:3])) for d in problem.deputies]
    vals += [float(np.linalg.norm(t[:3])) for t in spec.targets.values()]
    L = max(vals) if vals else 0.0
    return L if L > 0 else 1e-3 * problem.chief.a


def _tolerances(spec: DesignSpec, L: float) -> tuple[float, float]:
    drift = spec.truth_check.drift_m_per_orbit or 0.1 * L
    pos = spec.truth_check.position_km or 1e-3 * L
    return drift, pos


def _built(nlp, builds_before: int) -> float:
    """Build time this call paid: the NLP's build time if it was built now, 0 if a cached build
    (same model and shape, any chief) was reused."""
    return float(nlp.solver.build_s) if build_count() > builds_before else 0.0


def _say(progress, msg):
    if progress is not None:
        progress(msg)


def warm_state(method: Optional[str], chief: Chief, x0) -> tuple[np.ndarray, np.ndarray, str]:
    """(state after the analytical correction, its LVLH impulse km/s, name of what was used).

    Calls ``formopt.corrections.apply(method, chief, x0)``; if that is not available or fails,
    falls back to the HCW no-drift correction vy = -2 n x (and says so in the name)."""
    x0 = np.asarray(x0, float)
    if method is None:
        return x0.copy(), np.zeros(3), "none"
    reason = ""
    try:
        from .corrections import apply as corr_apply  # provided by the lead

        res = corr_apply(method, chief, x0)
        after = np.asarray(res.after, float).reshape(6)
        dv = np.asarray(getattr(res, "dv_kms", after[3:] - x0[3:]), float).reshape(3)
        return after, dv, method
    except ImportError:
        reason = "formopt.corrections.apply not available"
    except Exception as exc:  # an unknown method name or a method that does not apply here
        reason = f"{method}: {type(exc).__name__}: {exc}"
    out = x0.copy()
    out[4] = -2.0 * chief.n * x0[0]
    return out, out[3:] - x0[3:], f"hcw_no_drift (fallback; {reason})"


def deputy_periapsis_times(chief: Chief, x_lvlh, rate: str, t_min: float, t_max: float) -> list:
    """Times (s from the epoch) of the deputy's two-body periapsis passages inside [t_min, t_max],
    from its osculating elements at the epoch."""
    from .elements import M_from_f, rv_to_coe
    from .frames import lvlh_to_eci

    mu = chief.body.mu
    rd, vd = lvlh_to_eci(chief.r, chief.v, x_lvlh, chief.body, rate)
    el = rv_to_coe(rd, vd, mu)
    if el.e <= 0.0:
        return []
    n1 = math.sqrt(mu / el.a**3)
    M = M_from_f(el.f, el.e) % (2 * math.pi)
    t = -M / n1  # last periapsis at or before the epoch
    P = 2 * math.pi / n1
    k = math.ceil((t_min - t) / P - 1e-12)
    out = []
    tk = t + k * P
    while tk <= t_max + 1e-9:
        out.append(tk)
        tk += P
    return out


def _chief_polar_numeric(maps: ModelMaps, X, s) -> tuple[float, float, float]:
    import casadi as ca

    vals = maps.chief_polar(ca.DM(X), s)
    return tuple(float(ca.evalf(ca.DM(v)) if not isinstance(v, float) else v) for v in vals)


def _lower_bound(kind: str, problem: Problem, spec: DesignSpec, x_from, x_to, dv_opt_kms: float, req_type: str = "") -> Optional[dict]:
    """Optimality gap against formopt.lowerbound (near-circular chief), or None if unavailable."""
    try:
        from . import lowerbound as lb
    except ImportError:
        return None
    chief = problem.chief
    if chief.e > 0.01:
        return {"available": False, "reason": f"chief e = {chief.e:.3g} > 0.01: the bound assumes a near-circular chief"}
    import warnings

    tof = spec.horizon_orbits * chief.period
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if kind == "reconfiguration":
                b = lb.reconfiguration_lower_bound(chief, x_from, x_to, tof)
                what = "to the target relative orbit"
            elif req_type in ("no_drift", "energy_match") and hasattr(lb, "keeping_lower_bound"):
                b = lb.keeping_lower_bound(chief, x_from, tof, target="no_drift")
                what = "keeping: delta a -> 0 (Keplerian no-drift) within the horizon"
            else:
                b = lb.reconfiguration_lower_bound(chief, x_from, x_to, tof)
                what = "to the optimized post-maneuver relative orbit (a bound for that orbit, not for the box)"
    except Exception as exc:
        return {"available": False, "reason": f"{type(exc).__name__}: {exc}"}
    dv_lb = float(b["dv_kms"])
    ratio = dv_opt_kms / dv_lb if dv_lb > 0 else float("inf")
    out = {"available": True, "variant": b.get("variant"), "dv_mps": 1e3 * dv_lb, "ratio": ratio,
           "label": f"{ratio:.3f} x LB({b.get('variant')})", "bound": what,
           "model_note": "Keplerian near-circular linear (HCW) bound; J2 and nonlinearity are not in it"}
    return out


# =========================================================================== truth checks
def _truth_failed(spec: DesignSpec, L: float, what: str, exc: BaseException) -> dict:
    """The truth check of a design whose flight in truth failed (integrator error, divergence):
    the numbers null, ``passed`` false, and the one-line reason."""
    from .tasks import failure_reason

    drift_tol, pos_tol = _tolerances(spec, L)
    t = getattr(exc, "t_s", None)
    msg = f"truth check ({what}): integration failed" + (f" at t = {t:.6g} s" if t is not None else "") + f": {failure_reason(exc)}"
    return {"along_track_drift_m_per_orbit": None, "requirement_residual": None, "passed": False, "failed": True,
            "error": msg, "tolerances": {"drift_m_per_orbit": drift_tol, "position_km": pos_tol}, "final_lvlh": None}


def _guarded_truth(check, spec: DesignSpec, L: float, what: str, *args, **kw) -> dict:
    """Run a truth check with cvodes' console output kept off the terminal; a failure becomes a
    failed check (reported, never raised)."""
    from .tasks import native_stderr

    try:
        with native_stderr([]):
            out = check(*args, **kw)
    except (RuntimeError, ArithmeticError, ValueError) as exc:
        return _truth_failed(spec, L, what, exc)
    fin = out.get("final_lvlh")
    if fin is not None and not np.all(np.isfinite(fin)):
        out = _truth_failed(spec, L, what, RuntimeError("the state became non-finite (diverged)"))
    return out


def _truth_shooting(problem: Problem, spec: DesignSpec, x0, keplerian: bool, L: float) -> dict:
    return _guarded_truth(_truth_shooting_run, spec, L, "shooting", problem, spec, x0, keplerian, L)


def _truth_impulsive(problem: Problem, spec: DesignSpec, xg, impulses, L: float, reference=None, target=None) -> dict:
    return _guarded_truth(_truth_impulsive_run, spec, L, spec.type, problem, spec, xg, impulses, L, reference, target)


def _truth_shooting_run(problem: Problem, spec: DesignSpec, x0, keplerian: bool, L: float) -> dict:
    drift_tol, pos_tol = _tolerances(spec, L)
    orbits = spec.verify_orbits or max(10.0, spec.horizon_orbits)
    traj, m = verify_in_truth(problem.chief, x0, orbits, samples_per_orbit=100, rate=problem.frame_rate)
    drift = m["along_track_drift_m_per_orbit"]
    out = {"along_track_drift_m_per_orbit": drift, "verify_orbits": orbits,
           "requirement_residual": {"along_track_drift_m_per_orbit": drift}}
    ok = bool(np.isfinite(drift) and abs(drift) <= drift_tol)
    if keplerian:
        k = int(round(spec.horizon_orbits * 100))
        clo = float(np.linalg.norm(traj.lvlh[k, :3] - np.asarray(x0)[:3]))
        out["requirement_residual"]["closure_residual_km"] = clo
        ok = ok and clo <= pos_tol
    out["tolerances"] = {"drift_m_per_orbit": drift_tol, "position_km": pos_tol if keplerian else None}
    out["passed"] = ok
    out["final_lvlh"] = traj.lvlh[-1].tolist()
    out["propagation_method"] = traj.method
    out["integration_error_km"] = m.get("integration_error_km")
    out["_positions"] = (traj.t, traj.lvlh[:, :3])
    return out


def _truth_impulsive_run(problem: Problem, spec: DesignSpec, xg, impulses, L: float, reference=None, target=None) -> dict:
    """Fly impulses [(t_s, dv_kms)] in truth and evaluate the requirement there."""
    chief = problem.chief
    T = chief.period
    H = spec.horizon_orbits
    drift_tol, pos_tol = _tolerances(spec, L)
    req = spec.requirement
    t_last = max([t for t, _ in impulses], default=0.0)
    tail = max(2, int(math.floor(H - t_last / T + 1e-9)))
    fl = fly("truth", chief, xg, impulses, H * T, tail_orbits=tail, rate=problem.frame_rate)
    dr = along_track_drift(fl.tail_t - fl.tail_t[0], fl.tail_lvlh[:, 1], fl.tail_period, fl.tail_lvlh[:, 4])["mean_y"] * 1e3
    res = {"along_track_drift_m_per_orbit": dr}
    out = {"along_track_drift_m_per_orbit": dr, "drift_window_orbits": tail, "requirement_residual": res,
           # impulsive flights are flown piecewise with cvodes (formopt.nlp.keeping.fly): no error estimate yet
           "propagation_method": "cvodes", "integration_error_km": None}
    mu = chief.body.mu
    Xa = fl.after_last_X
    res["energy_mismatch_after_last_km2_s2"] = float(energy_mismatch(Xa[None, :6], Xa[None, 6:], mu)[0])
    zero = [(t, np.zeros(3)) for t, _ in impulses]
    if spec.type == "reconfiguration":
        ft = fly("truth", chief, target, zero, H * T, tail_orbits=2, rate=problem.frame_rate)
        e_r = float(np.linalg.norm(fl.lvlh[-1, :3] - ft.lvlh[-1, :3]))
        e_v = float(np.linalg.norm(fl.lvlh[-1, 3:] - ft.lvlh[-1, 3:]))
        res["final_position_error_km"] = e_r
        res["final_velocity_error_mps"] = 1e3 * e_v
        ok = e_r <= pos_tol
    elif req.type == "box":
        t_keep = (req.from_orbits if req.from_orbits is not None else t_last / T) * T
        fr = fly("truth", chief, reference, zero, H * T, tail_orbits=2, rate=problem.frame_rate)
        sel = fl.t >= t_keep - 1e-6
        err = np.linalg.norm(fl.lvlh[sel, :3] - fr.lvlh[sel, :3], axis=1)
        res["box_max_error_km"] = float(err.max())
        res["tolerance_km"] = req.tolerance_km
        ok = float(err.max()) <= req.tolerance_km + pos_tol
    else:
        ok = bool(np.isfinite(dr) and abs(dr) <= drift_tol)
    out["tolerances"] = {"drift_m_per_orbit": drift_tol, "position_km": pos_tol}
    out["passed"] = bool(ok)
    out["final_lvlh"] = fl.lvlh[-1].tolist()
    out["_positions"] = (fl.t, fl.lvlh[:, :3])
    return out


# =========================================================================== solve
def solve_problem(problem: Problem, progress: Optional[Callable[[str], None]] = None) -> dict:
    """Solve the problem's ``design:`` section and verify it in truth; returns the result document.

    Never raises for a solver failure or a failed truth check: those give ``status: failed``
    (with ``failures``). Raises ConfigError for a malformed design section."""
    spec = parse_design(problem.sections.get("design"), problem)
    t_start = time.perf_counter()
    if spec.type == "shooting":
        doc = _solve_shooting(problem, spec, progress)
    else:
        doc = _solve_impulsive(problem, spec, progress)
    doc["wall_s_total"] = time.perf_counter() - t_start
    for d in doc["deputies"]:
        d.get("truth", {}).pop("_positions", None)
        if d.get("analytical"):
            d["analytical"].get("truth", {}).pop("_positions", None)
        if d.get("single_impulse"):
            d["single_impulse"].get("truth", {}).pop("_positions", None)
    return doc


def _base_doc(problem: Problem, spec: DesignSpec, L: float) -> dict:
    return {"problem": problem.name, "type": spec.type, "model": spec.model, "status": "ok", "failures": [],
            "horizon_orbits": spec.horizon_orbits, "verify_orbits": spec.verify_orbits, "length_scale_km": L, "units": {
                "dv_mps": "m/s (1e-3 of the body's distance unit per its time unit)", "t_s": "s from the epoch",
                "lvlh": "km, km/s; chief LVLH (x radial, y along-track, z normal)"},
            "body": problem.body.name, "chief": {"a_km": problem.chief.a, "e": problem.chief.e, "period_s": problem.chief.period,
                                                 "orbit_period_s": orbit_period(problem.chief, get_model(spec.model).has_j2),
                                                 "orbit_definition": orbit_definition(problem.chief, get_model(spec.model).has_j2)}}


def _solve_shooting(problem: Problem, spec: DesignSpec, progress) -> dict:
    maps = _maps(problem, spec.model)
    keplerian = maps.keplerian
    L = formation_length(problem, spec)
    doc = _base_doc(problem, spec, L)
    chief = problem.chief
    kw = dict(horizon_orbits=int(spec.horizon_orbits), free=tuple(spec.free), objective=spec.objective,
              transcription=spec.transcription, integrator=spec.integrator, steps_per_orbit=spec.steps_per_orbit,
              nodes_per_orbit=spec.nodes_per_orbit, weights=spec.weights, secular=tuple(spec.secular),
              length_km=L, solver=spec.solver, closure=spec.closure)
    joint = spec.joint and len(problem.deputies) > 1
    _say(progress, f"building shooting NLP ({spec.model}, {spec.transcription} shooting, {int(spec.horizon_orbits)} orbits)")
    b0 = build_count()
    nlp = shooting_solver(maps, **kw)
    doc["formulation"] = nlp.formulation
    doc["build_s"] = _built(nlp, b0)
    warms = [warm_state(spec.warm_start, chief, d.lvlh) for d in problem.deputies]
    doc["warm_start"] = spec.warm_start or "none"
    doc["warm_start_used"] = sorted({w[2] for w in warms})
    runs = []
    results = []
    for d, w in zip(problem.deputies, warms):
        _say(progress, f"solving {d.name}" + (" (independently, to warm-start the joint solve)" if joint else ""))
        out = nlp.solve(d.lvlh, w[0])
        runs.append(out.solve)
        results.append((d, out, out.solve))
    if joint:
        doc["independent"] = {"total_dv_mps": [1e3 * float(np.linalg.norm(o.x0_lvlh[3:] - d.lvlh[3:])) for d, o, _ in results],
                              "status": [o.solve.status for _, o, _ in results]}
        _say(progress, f"building the joint NLP ({len(problem.deputies)} deputies, min separation {spec.min_separation_km} km)")
        b0 = build_count()
        jnlp = shooting_solver(maps, **kw, n_deputies=len(problem.deputies), min_separation_km=spec.min_separation_km,
                               separation_samples_per_orbit=spec.separation_samples_per_orbit)
        doc["build_s"] += _built(jnlp, b0)
        outs, res, sep = jnlp.solve_joint([d.lvlh for d in problem.deputies], [o.x0_lvlh for _, o, _ in results])
        runs = [res]
        results = list(zip(problem.deputies, outs, [res] * len(outs)))
        doc["min_separation_model_km"] = sep
        doc["joint"] = True
    deputies = []
    ws_cmp = []
    for (d, out, res), w in zip(results, warms):
        x0 = out.x0_lvlh
        dv = x0[3:] - d.lvlh[3:]
        # initial_lvlh is the state at t = 0 before the impulses (as for keeping): the optimized
        # position with the given velocity; the insertion impulse at t = 0 gives designed_lvlh
        entry = {"name": d.name, "given_lvlh": d.lvlh.tolist(),
                 "initial_lvlh": np.concatenate([x0[:3], d.lvlh[3:]]).tolist(), "designed_lvlh": x0.tolist(),
                 "position_change_km": (x0[:3] - d.lvlh[:3]).tolist(),
                 "impulses": [{"t_s": 0.0, "dv_mps": (1e3 * dv).tolist()}] if np.any(dv != 0) else [],
                 "total_dv_mps": 1e3 * float(np.linalg.norm(dv)), "model_residual": out.model_residual,
                 "solver": res.as_dict()}
        _say(progress, f"verifying {d.name} in truth")
        entry["truth"] = _truth_shooting(problem, spec, x0, keplerian, L)
        if not res.success:
            doc["failures"].append(f"{d.name}: Ipopt {res.status}")
        if not entry["truth"]["passed"]:
            doc["failures"].append(f"{d.name}: " + (entry["truth"]["error"] if entry["truth"].get("failed") else
                                                    f"truth check failed ({entry['truth']['requirement_residual']})"))
        # analytical design beside it
        xa, dva, used = w
        entry["analytical"] = {"method": used, "designed_lvlh": xa.tolist(),
                               "impulses": [{"t_s": 0.0, "dv_mps": (1e3 * (xa[3:] - d.lvlh[3:])).tolist()}],
                               "total_dv_mps": 1e3 * float(np.linalg.norm(xa[3:] - d.lvlh[3:])),
                               "truth": _truth_shooting(problem, spec, xa, keplerian, L)}
        if spec.compare_warm_start and not joint:
            cold = nlp.solve(d.lvlh, None)
            ws_cmp.append({"name": d.name, "iterations_from_given_state": cold.solve.iterations,
                           "status_from_given_state": cold.solve.status,
                           "iterations_from_warm_start": res.iterations, "warm_start": used,
                           "wall_s_from_given_state": cold.solve.wall_s, "wall_s_from_warm_start": res.wall_s})
        deputies.append(entry)
    doc["deputies"] = deputies
    if ws_cmp:
        doc["warm_start_comparison"] = ws_cmp
    _check_separation(doc, deputies, spec, joint)
    _finish(doc, runs, deputies, spec)
    return doc


def _solve_impulsive(problem: Problem, spec: DesignSpec, progress) -> dict:
    maps = _maps(problem, spec.model)
    chief = problem.chief
    L = formation_length(problem, spec)
    doc = _base_doc(problem, spec, L)
    plan, req = spec.impulses, spec.requirement
    H = spec.horizon_orbits
    T = chief.period
    joint = spec.joint and len(problem.deputies) > 1
    kw = dict(kind=spec.type, horizon_orbits=H, plan=plan, requirement=req, steps_per_orbit=spec.steps_per_orbit,
              length_km=L, transcription=spec.transcription,
              max_dv_kms=(spec.max_dv_mps * 1e-3 if spec.max_dv_mps else None), solver=spec.solver,
              epigraph=spec.epigraph)
    _say(progress, f"building {spec.type} NLP ({spec.model}, {plan.count} impulse(s), {H:g} orbits)")
    b0 = build_count()
    nlp = impulsive_solver(maps, **kw)
    doc["formulation"] = nlp.formulation
    doc["build_s"] = _built(nlp, b0)
    part = nlp.parts[0]
    # analytical designs and warm starts, per deputy
    analyticals, guesses, tguess, refs, tgts = [], [], [], [], []
    used_names = set()
    for d in problem.deputies:
        a = _analytical_impulsive(problem, spec, maps, part, d.lvlh, spec.targets.get(d.name))
        used_names.add(a["method"])
        analyticals.append(a)
        g, tg = _impulse_guess(plan, a["impulses"], T)
        guesses.append(g)
        tguess.append(tg)
        refs.append(a.get("reference"))
        tgts.append(spec.targets.get(d.name))
    doc["warm_start"] = spec.warm_start or "none"
    doc["warm_start_used"] = sorted(used_names)
    runs, results = [], []
    for i, d in enumerate(problem.deputies):
        _say(progress, f"solving {d.name}" + (" (independently, to warm-start the joint solve)" if joint else ""))
        outs, res, _ = nlp.solve([d.lvlh], [guesses[i]], [tgts[i]], [refs[i]], [tguess[i]])
        runs.append(res)
        results.append((d, outs[0]))
    if joint:
        doc["independent"] = {"total_dv_mps": [1e3 * o.total_dv_kms for _, o in results],
                              "status": [o.solve.status for _, o in results]}
        _say(progress, f"building the joint NLP ({len(problem.deputies)} deputies, min separation {spec.min_separation_km} km)")
        b0 = build_count()
        jnlp = impulsive_solver(maps, **kw, n_deputies=len(problem.deputies), min_separation_km=spec.min_separation_km,
                                separation_samples_per_orbit=spec.separation_samples_per_orbit)
        doc["build_s"] += _built(jnlp, b0)
        jg = [o.dv_kms for _, o in results]
        jt = [list(o.times_s / T) if plan.free_times else None for _, o in results]
        outs, res, sep = jnlp.solve([d.lvlh for d in problem.deputies], jg, tgts, refs, jt)
        runs = [res]
        results = list(zip(problem.deputies, outs))
        doc["min_separation_model_km"] = sep
        doc["joint"] = True
    deputies = []
    for i, (d, out) in enumerate(results):
        res = out.solve
        imps = [(float(t), dv) for t, dv in zip(out.times_s, out.dv_kms)]
        entry = {"name": d.name, "initial_lvlh": d.lvlh.tolist(),
                 "impulses": [{"t_s": t, "t_orbits": t / T, "dv_mps": (1e3 * dv).tolist(), "dv_norm_mps": 1e3 * float(np.linalg.norm(dv))}
                              for t, dv in imps],
                 "total_dv_mps": 1e3 * out.total_dv_kms, "solver": res.as_dict()}
        if spec.type == "reconfiguration":
            entry["target_lvlh"] = tgts[i].tolist()
        _say(progress, f"verifying {d.name} in truth")
        tr = _truth_impulsive(problem, spec, d.lvlh, imps, L, reference=refs[i], target=tgts[i])
        entry["truth"] = tr
        if not res.success:
            doc["failures"].append(f"{d.name}: Ipopt {res.status}")
        if not tr["passed"]:
            doc["failures"].append(f"{d.name}: " + (tr["error"] if tr.get("failed") else
                                                    f"truth check failed ({ {k: v for k, v in tr['requirement_residual'].items()} })"))
        a = analyticals[i]
        if a["impulses"]:
            a["truth"] = _truth_impulsive(problem, spec, d.lvlh, a["impulses"], L, reference=refs[i], target=tgts[i])
        entry["analytical"] = {k: v for k, v in a.items() if k not in ("impulses", "reference")}
        entry["analytical"]["impulses"] = [{"t_s": t, "dv_mps": (1e3 * np.asarray(dv)).tolist()} for t, dv in a["impulses"]]
        # single impulse at t = 0 solved in the model for the same requirement (keeping)
        if spec.type == "keeping" and req.type in ("no_drift", "box") and not (plan.count == 1 and not plan.free_times and plan.times_orbits[0] == 0.0):
            entry["single_impulse"] = _single_impulse(problem, spec, maps, L, d.lvlh, a, refs[i])
        # lower bound
        x_to = tgts[i] if spec.type == "reconfiguration" else _post_state_at_epoch(maps, d.lvlh, imps)
        entry["lower_bound"] = _lower_bound(spec.type, problem, spec, d.lvlh, x_to, out.total_dv_kms, req.type)
        deputies.append(entry)
    doc["deputies"] = deputies
    _check_separation(doc, deputies, spec, joint)
    _finish(doc, runs, deputies, spec)
    return doc


def _impulse_guess(plan: ImpulsePlan, imps, T: float):
    """Warm start (dv (K, 3), times in orbits or None) from analytical impulses [(t_s, dv)]:
    each analytical impulse goes to the nearest slot (fixed times) or takes a slot's time
    (free times; the others spread uniformly over the window)."""
    K = plan.count
    g = np.zeros((K, 3))
    if not plan.free_times:
        for t, dv in imps:
            k = int(np.argmin(np.abs(np.array(plan.times_orbits) * T - t)))
            g[k] += dv
        return g, None
    lo, hi = plan.window_orbits
    tg = list(lo + (hi - lo) * (np.arange(K) + 0.5) / K)
    used = set()
    for t, dv in imps:
        to = min(max(t / T, lo), hi)
        free = [k for k in range(K) if k not in used]
        if not free:
            break
        k = min(free, key=lambda j: abs(tg[j] - to))
        used.add(k)
        tg[k], g[k] = to, dv
    order = np.argsort(tg, kind="stable")
    return g[order], [float(tg[k]) for k in order]


def _check_separation(doc: dict, deputies, spec: DesignSpec, joint: bool) -> None:
    """Minimum truth separation between the deputies (reported whenever there are several;
    a failure when a joint solve required min_separation_km and truth dips below it)."""
    if len(deputies) < 2:
        return
    sep = _truth_separation(deputies)
    doc["min_separation_truth_km"] = sep
    if joint and spec.min_separation_km and sep is not None and sep < spec.min_separation_km * (1 - 1e-3):
        doc["failures"].append(f"truth separation {sep:.6g} km < min_separation_km {spec.min_separation_km:g}")


def _truth_separation(deputies) -> Optional[float]:
    pos = [d["truth"].get("_positions") for d in deputies]
    if any(p is None for p in pos):
        return None
    best = np.inf
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            ti, ri = pos[i]
            tj, rj = pos[j]
            if len(ti) != len(tj) or np.max(np.abs(ti - tj)) > 1e-6:
                rj = np.column_stack([np.interp(ti, tj, rj[:, k]) for k in range(3)])
            best = min(best, float(np.min(np.linalg.norm(ri - rj, axis=1))))
    return best


def _post_state_at_epoch(maps: ModelMaps, xg, imps) -> np.ndarray:
    """The post-maneuver relative orbit referred back to the epoch with the HCW STM (for the
    lower bound of a keeping design: the orbit the design ends on)."""
    from .models.hcw import hcw_stm

    n = maps.n
    x = np.asarray(xg, float).copy()
    # linear (HCW) model of the maneuvers: x_end(epoch-referred) = x0 + sum Phi(-t_k) B dv_k
    for t, dv in imps:
        x = x + hcw_stm(-t, n) @ np.concatenate([np.zeros(3), dv])
    return x


def _analytical_impulsive(problem: Problem, spec: DesignSpec, maps: ModelMaps, part, xg, target) -> dict:
    """The analytical design for the same problem: dict(method, impulses [(t_s, dv)], total_dv_mps,
    reference (box), note)."""
    chief = problem.chief
    T = chief.period
    plan, req = spec.impulses, spec.requirement
    out: dict = {"impulses": []}
    if spec.type == "reconfiguration":
        from .models.hcw import hcw_stm

        n = chief.n
        if plan.free_times:
            t1, t2 = plan.window_orbits[0] * T, plan.window_orbits[1] * T
        else:
            t1, t2 = plan.times_orbits[0] * T, plan.times_orbits[-1] * T
        tf = spec.horizon_orbits * T
        out["method"] = "hcw two-impulse (HCW STM, Ginn after Eq. 4.28)"
        if plan.count < 2 or abs(t2 - t1) < 1e-9:
            out["note"] = "needs two distinct impulse times"
            out["total_dv_mps"] = None
            return out
        B = np.vstack([np.zeros((3, 3)), np.eye(3)])
        A = np.hstack([hcw_stm(tf - t1, n) @ B, hcw_stm(tf - t2, n) @ B])
        rhs = hcw_stm(tf, n) @ (np.asarray(target) - np.asarray(xg))
        if np.linalg.cond(A) > 1e12:
            out["note"] = "HCW two-impulse system singular for these times"
            out["total_dv_mps"] = None
            return out
        sol = np.linalg.solve(A, rhs).reshape(2, 3)
        out["impulses"] = [(t1, sol[0]), (t2, sol[1])]
        out["total_dv_mps"] = 1e3 * float(np.sum(np.linalg.norm(sol, axis=1)))
        return out
    if req.type == "energy_match":
        from .corrections.impulse import optimal_impulse

        # book Eq. 4.55 at the first fixed impulse time; with free times at the deputy's first
        # periapsis in the window (the GVE optimum, book Eq. 4.71-4.73; two-body, from its
        # osculating elements), else at the window start
        method = "energy-matching impulse (book Eq. 4.55)"
        sa = part.s0 + (plan.window_orbits[0] if plan.free_times else plan.times_orbits[0]) * part.Ts
        if plan.free_times:
            tp = deputy_periapsis_times(chief, xg, problem.frame_rate, plan.window_orbits[0] * T, plan.window_orbits[1] * T)
            if tp:
                sa = maps.s_of_t(tp[0])
                method = "energy-matching impulse (book Eq. 4.55) at the deputy's periapsis (GVE, Eq. 4.71-4.73)"
        Xm = part._model_state_full(xg, sa)
        X = np.array(part._lvlh(Xm, sa)).ravel()
        r0, r0d, th0d = _chief_polar_numeric(maps, Xm, sa)
        dv = optimal_impulse(X, r0, r0d, th0d, chief.body.mu, chief.a).dv
        out.update(method=method, impulses=[(maps.t_of_s(sa), dv)], total_dv_mps=1e3 * float(np.linalg.norm(dv)))
        if plan.free_times:
            try:
                from .corrections.impulse import gve_optimal_impulse
                from .frames import lvlh_to_eci

                rd, vd = lvlh_to_eci(chief.r, chief.v, xg, chief.body, problem.frame_rate)
                gp = gve_optimal_impulse(rd, vd, chief.a, chief.body.mu)
                out["gve_periapsis"] = {"time_to_periapsis_s": gp.time_to_periapsis, "dv_gve_mps": 1e3 * gp.magnitude,
                                        "dv_exact_at_periapsis_mps": 1e3 * abs(gp.dv_exact),
                                        "equations": "book Eq. 4.71-4.73 (first order) and vis-viva at periapsis"}
            except Exception as exc:  # the corrections module is owned elsewhere
                out["gve_periapsis"] = {"available": False, "reason": str(exc)}
        return out
    # no_drift / box: the analytical correction at t = 0
    after, dv, used = warm_state(spec.warm_start or "hcw", chief, xg)
    out.update(method=used, impulses=[(0.0, dv)], total_dv_mps=1e3 * float(np.linalg.norm(dv)))
    if req.type == "box":
        out["reference"] = np.asarray(target if target is not None else after, float)
        out["reference_is"] = "design.target" if target is not None else f"the given state corrected by {used}"
    return out


def _single_impulse(problem: Problem, spec: DesignSpec, maps: ModelMaps, L: float, xg, analytical: dict, reference) -> dict:
    """Minimum-norm single impulse at t = 0 for the same requirement, solved in the model (the
    exact version of the analytical one-impulse correction; the K-impulse optimum can never
    be above it when its impulse times include t = 0)."""
    req = spec.requirement
    plan = ImpulsePlan(count=1, times_orbits=[0.0])
    r = Requirement(type=req.type, tolerance_km=req.tolerance_km, samples_per_orbit=req.samples_per_orbit,
                    from_orbits=(req.from_orbits if req.from_orbits is not None else
                                 (max(spec.impulses.times_orbits) if spec.impulses.times_orbits else spec.impulses.window_orbits[1]))
                    if req.type == "box" else None,
                    drift_orbits=req.drift_orbits)
    nlp = impulsive_solver(maps, kind="keeping", horizon_orbits=spec.horizon_orbits, plan=plan, requirement=r,
                           steps_per_orbit=spec.steps_per_orbit, length_km=L, transcription="single",
                           max_dv_kms=None, solver=spec.solver, epigraph=spec.epigraph)
    g = np.asarray(analytical["impulses"][0][1], float)[None, :] if analytical["impulses"] else np.zeros((1, 3))
    outs, res, _ = nlp.solve([xg], [g], None, [reference], None)
    o = outs[0]
    imps = [(0.0, o.dv_kms[0])]
    sp = DesignSpec(**{**spec.__dict__, "requirement": r, "impulses": plan})
    return {"method": "one impulse at t = 0, minimum norm, solved in the design model for the same requirement",
            "impulses": [{"t_s": 0.0, "dv_mps": (1e3 * o.dv_kms[0]).tolist()}], "total_dv_mps": 1e3 * o.total_dv_kms,
            "solver": res.as_dict(), "truth": _truth_impulsive(problem, sp, xg, imps, L, reference=reference)}


def _finish(doc: dict, runs, deputies, spec: DesignSpec) -> None:
    ok_runs = all(r.success for r in runs)
    doc["solver"] = {"name": spec.solver, "status": "Solve_Succeeded" if ok_runs else next(r.status for r in runs if not r.success),
                     "success": ok_runs, "iterations": int(sum(r.iterations for r in runs)),
                     "wall_s": float(sum(r.wall_s for r in runs)), "solves": len(runs),
                     "runs": [r.as_dict() for r in runs]}
    an = [d.get("analytical") for d in deputies]
    tot = [a.get("total_dv_mps") for a in an if a]
    methods = sorted({a["method"] for a in an if a})
    doc["analytical"] = {
        "method": methods[0] if len(methods) == 1 else (methods or None),
        "total_dv_mps": float(sum(t for t in tot if t is not None)) if tot and all(t is not None for t in tot) else None,
        "truth": {"along_track_drift_m_per_orbit": [a.get("truth", {}).get("along_track_drift_m_per_orbit") for a in an if a],
                  "requirement_residual": [a.get("truth", {}).get("requirement_residual") for a in an if a],
                  "passed": [a.get("truth", {}).get("passed") for a in an if a]},
    }
    doc["total_dv_mps"] = float(sum(d["total_dv_mps"] for d in deputies))
    lbs = [d.get("lower_bound") for d in deputies]
    if spec.type == "shooting" or not any(b and b.get("available") for b in lbs):
        doc["lower_bound"] = None if spec.type == "shooting" or all(b is None for b in lbs) else {"available": False, "deputies": lbs}
    else:
        tot_lb = sum(b["dv_mps"] for b in lbs if b and b.get("available"))
        doc["lower_bound"] = {"available": True, "variant": sorted({b["variant"] for b in lbs if b and b.get("available")}),
                              "dv_mps": tot_lb, "ratio": doc["total_dv_mps"] / tot_lb if tot_lb > 0 else None, "deputies": lbs}
    doc["status"] = "ok" if not doc["failures"] else "failed"


# =========================================================================== compare
def compare_problem(problem: Problem, progress: Optional[Callable[[str], None]] = None) -> dict:
    """Solve the problem and tabulate the analytical design against the optimized one:
    Δv, truth drift, requirement residual, Ipopt iterations, optimality gap. Returns
    {"problem", "type", "model", "status", "columns", "rows", "text", "result"}."""
    res = solve_problem(problem, progress)
    spec = parse_design(problem.sections.get("design"), problem)
    cols = ["deputy", "design", "method", "total_dv_mps", "truth_drift_m_per_orbit", "requirement_residual", "truth_passed",
            "ipopt_status", "iterations", "lb_ratio"]
    rows = []
    methods = analytical_methods(problem, spec, progress)
    res["analytical_methods"] = methods
    for d in res["deputies"]:
        for m in methods.get(d["name"], []):
            rows.append([d["name"], "analytical", m["method"], m["total_dv_mps"], m["truth_drift_m_per_orbit"],
                         m.get("note"), None, None, None, None])
        a = d.get("analytical") or {}
        rows.append([d["name"], "warm start", _short(a.get("method")), a.get("total_dv_mps"),
                     (a.get("truth") or {}).get("along_track_drift_m_per_orbit"), _resid(a.get("truth")),
                     (a.get("truth") or {}).get("passed"), None, None, None])
        if d.get("single_impulse"):
            s = d["single_impulse"]
            rows.append([d["name"], "single impulse", "1 impulse at t=0 (model)", s["total_dv_mps"],
                         s["truth"]["along_track_drift_m_per_orbit"], _resid(s["truth"]), s["truth"]["passed"],
                         s["solver"]["status"], s["solver"]["iterations"], None])
        lb = d.get("lower_bound") or {}
        rows.append([d["name"], "optimized", f"Ipopt ({res['model']})", d["total_dv_mps"],
                     d["truth"]["along_track_drift_m_per_orbit"], _resid(d["truth"]), d["truth"]["passed"],
                     d["solver"]["status"], d["solver"]["iterations"], lb.get("ratio") if lb.get("available") else None])
    text = _table(cols, rows)
    head = (f"{res['problem']}: {res['type']} in {res['model']} ({res.get('formulation', '')}); status {res['status']}; "
            f"Ipopt {res['solver']['status']}, {res['solver']['iterations']} iterations, {res['solver']['wall_s']:.3f} s")
    return {"problem": res["problem"], "type": res["type"], "model": res["model"], "status": res["status"],
            "columns": cols, "rows": rows, "text": head + "\n" + text, "result": res}


def analytical_methods(problem: Problem, spec: DesignSpec, progress=None) -> dict:
    """Every analytical correction that applies, as one impulse at the epoch (formopt.corrections):
    its Δv and the secular along-track drift in truth over the verification span (shooting) or
    the horizon (keeping). Reconfiguration has no single-impulse analytical method (its analytical
    design is the model's two-impulse solution, reported as "analytical"). Methods that cannot be
    applied to a deputy's state (e.g. vaddi on an uncentred state) are listed with the reason."""
    from .corrections import METHODS, CorrectionError, apply

    if spec.type == "reconfiguration":
        return {}
    orbits = max(2.0, float(spec.verify_orbits or spec.horizon_orbits))
    out: dict = {}
    for d in problem.deputies:
        rows = []
        for m in METHODS:
            _say(progress, f"analytical {m} for {d.name} in truth over {orbits:g} orbits")
            try:
                c = apply(m, problem.chief, d.lvlh)
            except (CorrectionError, ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
                rows.append({"method": m, "total_dv_mps": None, "truth_drift_m_per_orbit": None, "note": f"n/a: {exc}"[:60]})
                continue
            try:
                from .tasks import native_stderr

                with native_stderr([]):
                    _, met = verify_in_truth(problem.chief, c.after, orbits, 60, rate=problem.frame_rate)
            except (RuntimeError, ArithmeticError) as exc:  # reported in the row, never raised
                from .tasks import failure_reason

                rows.append({"method": m, "total_dv_mps": c.dv_norm_kms * 1e3, "truth_drift_m_per_orbit": None,
                             "note": f"truth integration failed: {failure_reason(exc)}"[:60]})
                continue
            rows.append({"method": m, "total_dv_mps": c.dv_norm_kms * 1e3,
                         "truth_drift_m_per_orbit": met["along_track_drift_m_per_orbit"], "note": f"1 impulse at t=0, {orbits:g} orbits"})
        out[d.name] = rows
    return out


def format_result(doc: dict) -> str:
    """A few lines for the terminal: status, formulation, per-deputy Δv, truth residuals, Ipopt."""
    s = doc["solver"]
    lines = [f"{doc['problem']}: {doc['type']} in {doc['model']} -- {doc.get('formulation', '')}",
             f"status {doc['status']}; Ipopt {s['status']}, {s['iterations']} iterations, {s['wall_s']:.3f} s "
             f"(build {doc.get('build_s', float('nan')):.2f} s); warm start: {', '.join(doc.get('warm_start_used', []))}"]
    for d in doc["deputies"]:
        tr = d["truth"]
        res = ", ".join(f"{k} {_fmt(v)}" for k, v in tr["requirement_residual"].items())
        a = d.get("analytical") or {}
        lb = d.get("lower_bound") or {}
        lines.append(f"  {d['name']}: dv {d['total_dv_mps']:.6g} m/s in {len(d['impulses'])} impulse(s); truth "
                     f"{'passed' if tr['passed'] else 'FAILED'} ({res})")
        lines.append(f"    analytical ({_short(a.get('method'))}): dv {_fmt(a.get('total_dv_mps'))} m/s, truth drift "
                     f"{_fmt((a.get('truth') or {}).get('along_track_drift_m_per_orbit'))} m/orbit"
                     + (f"; optimality gap {lb['label']}" if lb.get("available") else ""))
    for f in doc.get("failures", []):
        lines.append(f"  failure: {f}")
    return "\n".join(lines)


def _short(m):
    if isinstance(m, str) and len(m) > 40:
        return m[:37] + "..."
    return m


def _resid(tr):
    if not tr:
        return None
    r = tr.get("requirement_residual") or {}
    for k in ("final_position_error_km", "box_max_error_km", "closure_residual_km", "along_track_drift_m_per_orbit"):
        if k in r:
            return f"{k}={r[k]:.4g}"
    return None


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        return "nan" if not np.isfinite(v) else f"{v:.6g}"
    return str(v)


def _table(cols, rows) -> str:
    cells = [cols] + [[_fmt(v) for v in r] for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(cols))]
    lines = ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in cells]
    lines.insert(1, "  ".join("-" * x for x in w))
    return "\n".join(lines)


__all__ = ["DesignSpec", "TruthCheck", "parse_design", "solve_problem", "compare_problem", "format_result", "warm_state",
           "deputy_periapsis_times", "formation_length", "TYPES"]
