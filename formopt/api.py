"""Typed problem objects and calls for mission-analysis scripts (issue 13, items 1-2).

The objects are thin builders over the YAML problem mapping: every field has the YAML name (units
in the names) and every check is the problem file's (``formopt.problem.problem_from_mapping``,
``formopt.design.parse_design``), so a script and a YAML file are validated by one path and give
the same numbers::

    from formopt import api

    chief = api.Chief.from_elements(a_km=7078.0, e=0.001, i_deg=98.2)
    d1 = api.Deputy.projected_circular(rho_km=1.0, name="pco1")
    d2 = d1.offset(dr_km=[0.01, 0, 0], dv_mps=[0, 0.01, 0]).named("pco1_err")   # injection error
    p = api.Problem(chief=chief, deputies=[d1, d2], name="study",
                    design=api.Shooting(model="truth", horizon_orbits=2, warm_start="ss", verify_orbits=10))
    res = api.solve(p, solver={"max_iter": 200})   # DesignResult; res.to_dict() is result.json
    res.to_dataframe()                             # one row per deputy (pandas extra); "strategies", "impulses"
    t, r, v = res.trajectory("pco1", model="truth", orbits=10)   # the design flown: s, km (n, 3), km/s (n, 3)
    open("study.yaml", "w").write(p.to_yaml())     # the same problem for `formopt solve study.yaml`

Results: :func:`solve` / :func:`compare` return :class:`formopt.design.DesignResult`,
:func:`propagate` :class:`formopt.tasks.PropagationResult`, :func:`correct`
:class:`formopt.tasks.CorrectionResult`; each reads like its result.json (a read-only Mapping),
with ``to_dict()``, ``to_dataframe(table)`` and ``trajectory(deputy, model=, orbits=)``. Units
everywhere: Δv m/s (``dv_mps``, a 3-vector where it is a vector; ``dv_norm_mps``,
``total_dv_mps``), positions km, velocities km/s, drift m/orbit, times s.

Bad input raises :class:`InputError` (a ``formopt.limits.ConfigError``, also importable from formopt.constants; a
``formopt.problem.ProblemError`` with ``.errors``), its message starting with the field path
(``deputies[0].projected_circular.rho_km: expected >= 0, got -1``) or the argument name
(``orbits: expected a number > 0 ...``, ``solver.max_itr: unknown Ipopt option``), never a
CLI flag.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any, Callable, Iterable, Optional, Union


from .constants import DEFAULT_BODY, Body, ConfigError
from .io import load_yaml, one_line, short
from .problem import Problem as ParsedProblem
from .problem import ProblemError, plain_data, problem_from_mapping

PathLike = Union[str, Path]


class InputError(ProblemError):
    """Bad input to a formopt.api object or call; the message starts with the field path or the
    argument name (``errors``: every message, as ProblemError)."""

    def __init__(self, errors):
        super().__init__([errors] if isinstance(errors, str) else list(errors))


def _input_error(exc: BaseException, renames: Iterable[tuple[str, str]] = ()) -> InputError:
    """A ConfigError of the parsers as an InputError naming the argument (``options.orbits`` ->
    ``orbits``, ``--model`` -> ``model``, and the caller's renames)."""
    msgs = list(getattr(exc, "errors", None) or [str(exc)])
    out = []
    for m in msgs:
        m = one_line(m)
        for old, new in renames:
            if m.startswith(old):
                m = new + m[len(old):]
                break
        m = re.sub(r"^options\.", "", m)
        m = re.sub(r"^--([a-z][a-z0-9-]*)", lambda g: g.group(1).replace("-", "_"), m)
        m = re.sub(r"(?<![\w-])--([a-z][a-z0-9-]*)", lambda g: "argument " + g.group(1).replace("-", "_"), m)
        out.append(m)
    return InputError(out)


def _given(**kw) -> dict:
    """The keyword arguments that were given (not None), as plain YAML data."""
    return {k: plain_data(v) for k, v in kw.items() if v is not None}


# --------------------------------------------------------------------------- chief
class Chief:
    """The chief at the epoch: ``chief:`` of the problem file (``eci`` or ``elements``) and the
    problem's ``body`` (a config name such as ``earth_jgm2``, a mapping ``{mu_km3_s2, re_km, j2,
    name}`` or a :class:`formopt.constants.Body`; None: the default, not written)."""

    def __init__(self, block: dict, body: Any = None):
        if not isinstance(block, dict) or len(block) != 1 or next(iter(block)) not in ("eci", "elements"):
            raise InputError("chief: expected {elements: {...}} or {eci: {...}} (Chief.from_elements / Chief.from_eci)")
        self._block = copy.deepcopy(block)
        if isinstance(body, Body):
            body = {"name": body.name, "mu_km3_s2": body.mu, "re_km": body.re, "j2": body.j2}
        self.body = copy.deepcopy(body)

    @classmethod
    def from_elements(cls, *, a_km: Optional[float] = None, e: Optional[float] = None, i_deg: Optional[float] = None,
                      raan_deg: Optional[float] = None, argp_deg: Optional[float] = None, f_deg: Optional[float] = None,
                      E_deg: Optional[float] = None, M_deg: Optional[float] = None, rp_km: Optional[float] = None,
                      body: Any = DEFAULT_BODY) -> "Chief":
        """Osculating elements at the epoch (``chief.elements``). raan_deg and argp_deg default to 0;
        exactly one anomaly (f_deg, E_deg or M_deg; none given: f_deg = 0) and one of a_km, rp_km."""
        if f_deg is None and E_deg is None and M_deg is None:
            f_deg = 0.0
        return cls({"elements": _given(a_km=a_km, rp_km=rp_km, e=e, i_deg=i_deg, raan_deg=raan_deg, argp_deg=argp_deg,
                                       f_deg=f_deg, E_deg=E_deg, M_deg=M_deg)}, body)._checked()

    @classmethod
    def from_eci(cls, *, r_km=None, v_kms=None, body: Any = DEFAULT_BODY) -> "Chief":
        """ECI state at the epoch (``chief.eci``): position r_km [3] (km), velocity v_kms [3] (km/s)."""
        return cls({"eci": _given(r_km=r_km, v_kms=v_kms)}, body)._checked()

    def _checked(self) -> "Chief":
        """Validate now (the problem file's checks on a problem with this chief), so a bad chief
        fails where it is made, its message naming the field (``chief.elements.e: ...``)."""
        Problem(self, [Deputy.lvlh(r_km=[0.0, 0.0, 0.0], v_kms=[0.0, 0.0, 0.0], name="check")], name="chief_check")
        return self

    def to_mapping(self) -> dict:
        """The ``chief:`` block."""
        return copy.deepcopy(self._block)

    def __repr__(self) -> str:
        form, block = next(iter(self._block.items()))
        return f"Chief.from_{form}({', '.join(f'{k}={v!r}' for k, v in block.items())}, body={self.body!r})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Chief) and self._block == other._block and self.body == other.body


# --------------------------------------------------------------------------- deputies
DEPUTY_GEOMETRIES = ("eci", "lvlh", "hcw_geometry", "projected_circular", "general_circular", "th_geometry", "th_state")


class Deputy:
    """A deputy of ``deputies:``: its name, the one form it is given in (the YAML's field names)
    and an optional ``offset`` (an injection error on the LVLH state). Immutable:
    :meth:`offset` and :meth:`named` return new deputies."""

    def __init__(self, form: str, block: dict, name: Optional[str] = None, offset: Optional[dict] = None):
        if form not in DEPUTY_GEOMETRIES:
            raise InputError(f"form: unknown deputy form {short(form)} (known: {', '.join(DEPUTY_GEOMETRIES)})")
        self.form = form
        self._block = copy.deepcopy(block)
        self.name = name
        self._offset = copy.deepcopy(offset)

    # the forms of the problem file (same field names)
    @classmethod
    def projected_circular(cls, *, rho_km=None, alpha_deg=None, name: Optional[str] = None) -> "Deputy":
        """Projected-circular relative orbit of radius rho_km (km), phase alpha_deg (default 0): Ginn Example 3."""
        return cls("projected_circular", _given(rho_km=rho_km, alpha_deg=alpha_deg), name)

    @classmethod
    def general_circular(cls, *, rho_km=None, alpha_deg=None, name: Optional[str] = None) -> "Deputy":
        """General-circular relative orbit (A = rho/2, B = sqrt(3) rho/2)."""
        return cls("general_circular", _given(rho_km=rho_km, alpha_deg=alpha_deg), name)

    @classmethod
    def hcw(cls, *, A_km=None, alpha_deg=None, B_km=None, beta_deg=None, x_off_km=None, y_off_km=None,
            name: Optional[str] = None) -> "Deputy":
        """HCW geometry at t = 0 (``hcw_geometry``, Ginn Eq. 4.15)."""
        return cls("hcw_geometry", _given(A_km=A_km, alpha_deg=alpha_deg, B_km=B_km, beta_deg=beta_deg,
                                          x_off_km=x_off_km, y_off_km=y_off_km), name)

    @classmethod
    def th(cls, *, rho0_km=None, rho1=None, rho2=None, rho3=None, alpha_deg=None, beta_deg=None,
           name: Optional[str] = None) -> "Deputy":
        """Tschauner-Hempel periodic geometry at the chief's f (``th_geometry``, Sengupta Eq. 21)."""
        return cls("th_geometry", _given(rho0_km=rho0_km, rho1=rho1, rho2=rho2, rho3=rho3, alpha_deg=alpha_deg,
                                         beta_deg=beta_deg), name)

    @classmethod
    def th_state(cls, *, rho0_km=None, state=None, name: Optional[str] = None) -> "Deputy":
        """Nondimensional TH state [6] with scale rho0_km (``th_state``, Sengupta Eq. 10-11)."""
        return cls("th_state", _given(rho0_km=rho0_km, state=state), name)

    @classmethod
    def lvlh(cls, *, r_km=None, v_kms=None, name: Optional[str] = None) -> "Deputy":
        """State in the chief LVLH frame (x radial, y along-track, z normal): km, km/s."""
        return cls("lvlh", _given(r_km=r_km, v_kms=v_kms), name)

    @classmethod
    def eci(cls, *, r_km=None, v_kms=None, name: Optional[str] = None) -> "Deputy":
        """ECI state at the epoch: km, km/s."""
        return cls("eci", _given(r_km=r_km, v_kms=v_kms), name)

    @classmethod
    def from_mapping(cls, item: Any) -> "Deputy":
        """One entry of ``deputies:`` (the one form checked when the problem is built)."""
        if not isinstance(item, dict):
            raise InputError(f"deputy: expected a mapping, got {type(item).__name__}")
        forms = [f for f in DEPUTY_GEOMETRIES if f in item]
        extra = sorted(set(item) - set(DEPUTY_GEOMETRIES) - {"name", "offset"})
        if len(forms) != 1 or extra:
            raise InputError(f"deputy: give exactly one of {', '.join(DEPUTY_GEOMETRIES)}"
                             + (f" (unknown: {', '.join(map(str, extra))})" if extra else ""))
        return cls(forms[0], item[forms[0]], item.get("name"), item.get("offset"))

    def offset(self, *, dr_km=None, dv_mps=None) -> "Deputy":
        """A new deputy: this one with ``dr_km`` [3] (km) and ``dv_mps`` [3] (m/s) added to its LVLH
        state at the epoch (added to any offset it already has)."""
        new = _given(dr_km=dr_km, dv_mps=dv_mps)
        for k, v in new.items():
            if not isinstance(v, (list, tuple)) or len(v) != 3 or any(isinstance(a, bool) or not isinstance(a, (int, float))
                                                                      for a in v):
                raise InputError(f"{k}: expected 3 numbers, got {short(v)}")
        off = copy.deepcopy(self._offset) or {}
        for k, v in new.items():
            if k in off and isinstance(off[k], list) and len(off[k]) == 3:
                off[k] = [float(a) + float(b) for a, b in zip(off[k], v)]
            else:
                off[k] = [float(a) for a in v]
        return Deputy(self.form, self._block, self.name, off or None)

    def named(self, name: str) -> "Deputy":
        """A new deputy: this one under another name."""
        return Deputy(self.form, self._block, name, self._offset)

    def to_mapping(self) -> dict:
        """The entry of ``deputies:``."""
        out: dict = {}
        if self.name is not None:
            out["name"] = self.name
        out[self.form] = copy.deepcopy(self._block)
        if self._offset is not None:
            out["offset"] = copy.deepcopy(self._offset)
        return out

    def __repr__(self) -> str:
        return f"Deputy({self.to_mapping()!r})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Deputy) and self.to_mapping() == other.to_mapping()


# --------------------------------------------------------------------------- designs
class Design:
    """The ``design:`` section: ``type`` and its fields as keyword arguments (the YAML names, units
    in the names: ``horizon_orbits``, ``max_dv_mps``, ``truth_check={"drift_m_per_orbit": 0.05}``).
    Unknown names are refused at once; values are checked with the problem (formopt.design.parse_design)."""

    type: str = ""

    def __init__(self, **fields):
        from .design.registry import problem_type
        from .design.spec import COMMON_KEYS

        allowed = (set(COMMON_KEYS) | set(problem_type(self.type).KEYS)) - {"type"}
        bad = sorted(k for k in fields if k not in allowed)
        if bad:
            raise InputError(f"{bad[0]}: unknown {type(self).__name__} field (allowed: {', '.join(sorted(allowed))})")
        self.fields = {k: plain_data(v) for k, v in fields.items() if v is not None}

    @staticmethod
    def from_mapping(raw: Any) -> "Design":
        """The ``design:`` mapping as its typed object (the one for its ``type``)."""
        if not isinstance(raw, dict):
            raise InputError(f"design: expected a mapping, got {type(raw).__name__}")
        kinds = {c.type: c for c in (Shooting, Keeping, Reconfiguration)}
        typ = raw.get("type")
        if typ not in kinds:
            raise InputError(f"design.type: expected one of {', '.join(kinds)}, got {short(typ)}")
        try:
            return kinds[typ](**{k: v for k, v in raw.items() if k != "type"})
        except InputError as exc:
            raise InputError([f"design.{m}" for m in exc.errors]) from None

    def to_mapping(self) -> dict:
        """The ``design:`` block: ``type`` followed by the fields given (YAML names and units)."""
        return {"type": self.type, **copy.deepcopy(self.fields)}

    def replace(self, **fields) -> "Design":
        """A new design of the same type with these fields changed (None removes a field)."""
        merged = dict(self.fields)
        for k, v in fields.items():
            if v is None:
                merged.pop(k, None)
            else:
                merged[k] = v
        return type(self)(**merged)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.fields.items())})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Design) and self.to_mapping() == other.to_mapping()


class Shooting(Design):
    """``design.type: shooting`` (drift-free initial conditions by shooting in the design model)."""

    type = "shooting"


class Keeping(Design):
    """``design.type: keeping`` (impulses that meet a requirement over the horizon)."""

    type = "keeping"


class Reconfiguration(Design):
    """``design.type: reconfiguration`` (impulses to reach target states at the horizon)."""

    type = "reconfiguration"


# --------------------------------------------------------------------------- the problem
class Problem:
    """A problem: chief, deputies, optional design, as the YAML problem file. Validated when made
    (:class:`InputError` naming the field); :attr:`parsed` is the validated
    ``formopt.problem.Problem`` the engine runs. ``to_mapping()`` / ``to_yaml()`` give the file,
    ``Problem.from_yaml(path)`` reads one; the round trip is exact."""

    def __init__(self, chief: Chief, deputies: list, design: Optional[Design] = None, name: str = "problem", *,
                 description: Optional[str] = None, frame_rate: Optional[str] = None, propagate: Optional[dict] = None,
                 correct: Optional[dict] = None, report: Optional[dict] = None, source: Optional[PathLike] = None):
        if not isinstance(chief, Chief):
            raise InputError(f"chief: expected a formopt.api.Chief (Chief.from_elements / from_eci), got {type(chief).__name__}")
        if isinstance(deputies, Deputy) or not isinstance(deputies, (list, tuple)):
            raise InputError("deputies: expected a list of formopt.api.Deputy")
        for k, d in enumerate(deputies):
            if not isinstance(d, Deputy):
                raise InputError(f"deputies[{k}]: expected a formopt.api.Deputy, got {type(d).__name__}")
        if design is not None and not isinstance(design, Design):
            raise InputError(f"design: expected Shooting(...), Keeping(...) or Reconfiguration(...), got {type(design).__name__}")
        self.name, self.chief, self.deputies, self.design = name, chief, list(deputies), design
        self.description, self.frame_rate = description, frame_rate
        self.propagate, self.correct, self.report = (copy.deepcopy(x) for x in (propagate, correct, report))
        self.source = Path(source) if source is not None else None
        self.parsed = _validated(self.to_mapping(), self.source)

    @classmethod
    def from_mapping(cls, raw: Any, source: Optional[PathLike] = None) -> "Problem":
        """A problem from its YAML mapping (as ``yaml.safe_load`` gives it)."""
        if not isinstance(raw, dict):
            raise InputError(f"(top level): expected a mapping of problem fields, got {type(raw).__name__}")
        try:
            problem_from_mapping(raw, Path(source) if source else None)  # the file's own errors first, all of them
        except ProblemError as exc:
            raise InputError(exc.errors) from None
        design = Design.from_mapping(raw["design"]) if "design" in raw else None
        return cls(Chief(raw["chief"], raw.get("body")), [Deputy.from_mapping(d) for d in raw["deputies"]], design,
                   raw["name"], description=raw.get("description"), frame_rate=raw.get("frame_rate"),
                   propagate=raw.get("propagate"), correct=raw.get("correct"), report=raw.get("report"), source=source)

    @classmethod
    def from_yaml(cls, path: PathLike) -> "Problem":
        """Read a problem file (relative paths in it, such as a solver config, are the file's)."""
        try:
            raw = load_yaml(path, "problem file")
        except ConfigError as exc:
            raise InputError(str(exc)) from None
        return cls.from_mapping(raw, Path(path))

    def to_mapping(self) -> dict:
        """The problem file as plain data (the fields given, in the file's order)."""
        out: dict = {"name": self.name}
        if self.description is not None:
            out["description"] = self.description
        if self.chief.body is not None:
            out["body"] = copy.deepcopy(self.chief.body)
        out["chief"] = self.chief.to_mapping()
        out["deputies"] = [d.to_mapping() for d in self.deputies]
        for key in ("frame_rate", "propagate", "correct", "report"):
            if getattr(self, key) is not None:
                out[key] = copy.deepcopy(getattr(self, key))
        if self.design is not None:
            out["design"] = self.design.to_mapping()
        return plain_data(out)

    def to_yaml(self, path: Optional[PathLike] = None) -> str:
        """The problem file's text (floats written exactly); written to ``path`` when given."""
        import yaml

        text = yaml.safe_dump(self.to_mapping(), sort_keys=False, default_flow_style=None, width=110)
        if path is not None:
            Path(path).write_text(text)
        return text

    def replace(self, **fields) -> "Problem":
        """A new problem with some of chief, deputies, design, name, description, frame_rate,
        propagate, correct, report changed."""
        kw = {k: getattr(self, k) for k in ("chief", "deputies", "design", "name", "description", "frame_rate",
                                            "propagate", "correct", "report", "source")}
        bad = sorted(set(fields) - set(kw))
        if bad:
            raise InputError(f"{bad[0]}: not a Problem field (fields: {', '.join(kw)})")
        kw.update(fields)
        return Problem(**kw)

    def __repr__(self) -> str:
        return f"Problem(name={self.name!r}, deputies={[d.name for d in self.deputies]}, design={self.design!r})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Problem) and self.to_mapping() == other.to_mapping()


def _validated(raw: dict, source: Optional[Path]) -> ParsedProblem:
    """The one validation path: the problem file's parser, then the design section's."""
    try:
        parsed = problem_from_mapping(raw, source)
        if "design" in parsed.sections:
            from .design import parse_design

            parse_design(parsed.sections["design"], parsed)
    except ProblemError as exc:
        raise InputError(exc.errors) from None
    except ConfigError as exc:
        raise InputError(str(exc)) from None
    return parsed


def _problem(problem: Any, arg: str = "problem") -> ParsedProblem:
    """A Problem, a formopt.problem.Problem or a problem file path -> the validated problem."""
    if isinstance(problem, Problem):
        return problem.parsed
    if isinstance(problem, ParsedProblem):
        return problem
    if isinstance(problem, (str, Path)):
        return Problem.from_yaml(problem).parsed
    raise InputError(f"{arg}: expected a formopt.api.Problem or a problem file path, got {type(problem).__name__}")


def _with_solver(problem: ParsedProblem, solver: Any) -> ParsedProblem:
    """The problem with ``design.solver`` overridden by the ``solver`` argument: a config name or
    path (str), Ipopt options (a mapping: over the design's config and options), or the YAML
    form ``{name, options}``."""
    if solver is None:
        return problem
    raw = copy.deepcopy(problem.raw)
    if "design" not in raw or not isinstance(raw["design"], dict):
        raise InputError("solver: the problem has no design section to solve")
    current = raw["design"].get("solver", None)
    base_name = current.get("name") if isinstance(current, dict) else current
    base_opts = dict(current.get("options") or {}) if isinstance(current, dict) else {}
    if isinstance(solver, str):
        raw["design"]["solver"] = solver
    elif isinstance(solver, dict):
        if "options" in solver and set(solver) <= {"name", "options"}:
            if not isinstance(solver["options"], dict):
                raise InputError(f"solver.options: expected a mapping of Ipopt options, got {short(solver['options'])}")
            new = {"name": solver.get("name", base_name), "options": {**base_opts, **solver["options"]}}
        else:
            new = {"name": base_name, "options": {**base_opts, **solver}}
        if new["name"] is None:
            new.pop("name")
        raw["design"]["solver"] = plain_data(new)
    else:
        raise InputError(f"solver: expected a config name or a mapping of Ipopt options, got {short(solver)}")
    try:
        return _validated(raw, problem.source)
    except InputError as exc:
        raise _input_error(exc, [("design.solver.options", "solver"), ("design.solver.name", "solver"),
                                 ("design.solver", "solver")]) from None


def _flag(value: Any, arg: str, none_ok: bool = False) -> None:
    if not (isinstance(value, bool) or (none_ok and value is None)):
        raise InputError(f"{arg}: expected True or False{' or None' if none_ok else ''}, got {short(value)}")


# --------------------------------------------------------------------------- calls
def propagate(problem: Any, *, model: Optional[str] = None, orbits: Optional[float] = None, samples: Optional[int] = None,
              method: Optional[str] = None, reference: Optional[str] = None):
    """Propagate every deputy (defaults: the problem's ``propagate:`` section); a
    :class:`formopt.tasks.PropagationResult`: reads like ``formopt propagate``'s result.json
    (``to_dict()``; the document of ``formopt.tasks.run_task(problem, "propagate", ...)``:
    {problem, model, orbits, t_s, status, failures, deputies: [{name, lvlh, metrics}]}, metrics:
    drift in m/orbit and the rest), ``to_dataframe()`` (one row per deputy), ``trajectory()``."""
    from .tasks import PropagationResult

    opts = _given(model=model, orbits=orbits, samples=samples, method=method, reference=reference)
    return PropagationResult(_task(problem, "propagate", opts), _problem(problem))


def correct(problem: Any, method: Optional[str] = None, *, verify_orbits: Optional[float] = None,
            solve_for: Optional[str] = None, at_orbits: Optional[float] = None, mean_orbit_term: Optional[bool] = None,
            verify_models: Optional[list] = None):
    """Apply the analytical correction ``method`` (formopt.corrections.METHODS) to every deputy and
    verify it; a :class:`formopt.tasks.CorrectionResult`: reads like ``formopt correct``'s
    result.json (``to_dict()``; per deputy ``before``/``after`` (km, km/s), ``dv_mps`` (3, m/s),
    ``dv_norm_mps``, ``predicted``, ``verify``), ``to_dataframe()``, ``trajectory()`` (the
    corrected state flown)."""
    from .tasks import CorrectionResult

    if method is None:
        raise InputError("method: missing (the correction to apply, e.g. 'ss')")
    opts = _given(method=method, verify_orbits=verify_orbits, solve_for=solve_for, at_orbits=at_orbits,
                  mean_orbit_term=mean_orbit_term, verify_models=list(verify_models) if verify_models is not None else None)
    return CorrectionResult(_task(problem, "correct", opts), _problem(problem))


def solve(problem: Any, *, solver: Any = None, compare_warm_start: Optional[bool] = None, verify: bool = True,
          progress: Optional[Callable[[str], None]] = None, workers: Optional[int] = None, scheduler: Optional[str] = None):
    """Solve the design section and verify it in truth; returns the
    :class:`formopt.design.DesignResult` (``.to_dict()`` is ``formopt solve``'s result.json).

    ``solver``: Ipopt options over the design's solver config (``{"max_iter": 200}``), a config
    name or path, or ``{"name": ..., "options": {...}}``. ``compare_warm_start``: None = as the
    design says. ``workers`` / ``scheduler``: where a receding-horizon keeping design's Monte
    Carlo runs go (local processes, default the number of cores; a Dask scheduler address or
    "local"). A failed solve is a result with ``status == "failed"``, never an exception."""
    from .design import solve_problem

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise _input_error(ConfigError(f"workers: expected a positive integer, got {workers!r}"))

    _flag(compare_warm_start, "compare_warm_start", none_ok=True)
    _flag(verify, "verify")
    p = _with_solver(_problem(problem), solver)
    _needs_design(p)
    try:
        return solve_problem(p, progress, compare_warm_start=compare_warm_start, verify=verify, workers=workers,
                             scheduler=scheduler)
    except ConfigError as exc:
        raise _input_error(exc) from None


def compare(problem: Any, *, solver: Any = None, progress: Optional[Callable[[str], None]] = None):
    """Solve, then fly every analytical correction in truth beside the design (``formopt
    compare``): the :class:`formopt.design.DesignResult` with ``analytical_methods`` (per deputy:
    method, total_dv_mps, truth_drift_m_per_orbit) and ``comparison`` {columns, rows}
    (``to_dict()`` is ``formopt compare``'s result.json: the solve document plus those keys;
    ``to_dataframe("strategies")`` the table)."""
    from .design import compare_problem

    p = _with_solver(_problem(problem), solver)
    _needs_design(p)
    try:
        return compare_problem(p, progress)["result"]
    except ConfigError as exc:
        raise _input_error(exc) from None


def sweep(spec: Any, out_dir: PathLike, *, workers: Optional[int] = None, scheduler: Optional[str] = None,
          retry_failed: bool = False, plots: bool = True, quiet: bool = True) -> dict:
    """Run a sweep (``formopt sweep``) into ``out_dir``: ``spec`` is a sweep file path or its
    mapping, whose ``problem:`` may be a :class:`Problem` (``base:`` paths of a mapping are read
    from the current directory). Returns the summary document (summary.json). Workers are spawned
    processes that import the calling script: call it under ``if __name__ == "__main__":``."""
    from .sweep import load_sweep, run_sweep
    from .sweep.spec import sweep_from_mapping

    _flag(retry_failed, "retry_failed")
    _flag(plots, "plots")
    _flag(quiet, "quiet")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers: expected an integer >= 1, got {short(workers)}")
    try:
        if isinstance(spec, (str, Path)):
            parsed = load_sweep(spec)
        elif isinstance(spec, dict):
            raw = dict(spec)
            if isinstance(raw.get("problem"), Problem):
                raw["problem"] = raw["problem"].to_mapping()
            parsed = sweep_from_mapping(plain_data(raw))
        else:
            raise InputError(f"spec: expected a sweep file path or a sweep mapping, got {type(spec).__name__}")
        return run_sweep(parsed, out_dir, workers=workers, scheduler=scheduler, quiet=quiet, retry_failed=retry_failed,
                         plots=plots, say=(lambda *a, **k: None) if quiet else print)
    except InputError:
        raise
    except ConfigError as exc:
        raise _input_error(exc) from None


def _task(problem: Any, task: str, options: dict) -> dict:
    from .tasks import run_task

    p = _problem(problem)
    try:
        return run_task(p, task, options)
    except ConfigError as exc:
        raise _input_error(exc) from None


def _needs_design(p: ParsedProblem) -> None:
    if "design" not in p.sections:
        raise InputError("problem: no design section to solve (Problem(..., design=Shooting(...)))")


__all__ = ["InputError", "Chief", "Deputy", "Design", "Shooting", "Keeping", "Reconfiguration", "Problem", "propagate",
           "correct", "solve", "compare", "sweep", "DEPUTY_GEOMETRIES"]
