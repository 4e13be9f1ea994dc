"""Sweep files -> a :class:`SweepSpec` and its list of cases.

A sweep file names a base problem and what varies::

    name: sengupta_fig8
    base: ../sengupta_fig4.yaml          # a problem file, relative to this file
    set:                                 # optional: fixed overrides of the base (path: value)
      chief.elements: {rp_km: 7100.0, e: 0.0, i_deg: 45.0, f_deg: 0.0}
    grid:                                # optional: Cartesian product of every axis (file order;
      chief.elements.e: [0.0, 0.2, 0.8]  #   the last axis varies fastest)
      deputies[0].th_geometry.rho0_km: [1, 10, 30]
    monte_carlo:                         # optional: n random draws (per grid point)
      n: 100
      seed: 1
      perturb:                           # added to the value at the path:
        deputies[0].lvlh.v_kms[1]: {normal: 1.0e-6}        # N(0, sd), the field's unit
        deputies[0].lvlh.r_km[0]: {uniform: [-0.01, 0.01]}  # U(lo, hi)
    task: correct                        # propagate | correct | solve | compare
    options: {method: sengupta, verify_orbits: 10}   # as the command's flags (snake_case)
    metrics:                             # column name: path into the task's result document
      drift_index_pct: deputies[0].verify.truth.drift_index_pct
    plots:                               # optional; default: every metric against the first axis
      - {x: "deputies[0].th_geometry.rho0_km", y: drift_index_pct, series: chief.elements.e, logy: true, hline: 1.0}

(quote a path with [k] inside a YAML flow mapping {...}.) Paths are dotted field names with ``[k]`` list indices, the same names as in the problem
file (units in the names). Overrides are applied in the order set -> grid -> perturbations.

Determinism: draw j of the Monte Carlo uses ``numpy.random.default_rng([seed, j])`` whatever the
grid point (common random numbers across the grid), so every case's inputs depend only on the
file, never on the order the cases run in or on the executor. Each case has a ``key`` (a hash of
its resolved problem, task and options): finished keys are skipped when a sweep resumes.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from ..constants import MAX_SWEEP_CASES, ConfigError
from ..io import load_yaml, one_line, short
from ..problem import TOP_KEYS, ProblemError, finite_float, problem_from_mapping
from ..tasks import TASKS

SWEEP_KEYS = {"name", "description", "base", "problem", "set", "grid", "monte_carlo", "task", "options", "metrics", "plots"}
MC_KEYS = {"n", "seed", "perturb"}
MAX_CASES = MAX_SWEEP_CASES  # formopt.constants (documented in docs/schema.md)
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+-]{0,99}$")
PLOT_KEYS = {"x", "y", "series", "logx", "logy", "title", "hline"}
_SEG = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


class SweepError(ConfigError):
    """A malformed sweep file (one line naming the field)."""


# --------------------------------------------------------------------------- paths
def parse_path(path: str) -> list:
    """'deputies[0].lvlh.v_kms[1]' -> ['deputies', 0, 'lvlh', 'v_kms', 1]."""
    if not isinstance(path, str) or not path:
        raise SweepError(f"path {path!r}: expected a dotted field name such as chief.elements.e")
    out: list = []
    for seg in path.split("."):
        m = _SEG.match(seg)
        if not m:
            raise SweepError(f"path {path!r}: bad segment {seg!r} (use name or name[index])")
        out.append(m.group(1))
        out.extend(int(k) for k in re.findall(r"\[(\d+)\]", m.group(2)))
    return out


def get_path(doc: Any, path: str) -> Any:
    """The value at ``path`` in nested dicts/lists; KeyError naming the first missing part."""
    cur = doc
    done = ""
    for part in parse_path(path):
        if isinstance(part, int):
            if not isinstance(cur, (list, tuple)) or part >= len(cur):
                raise KeyError(f"{path}: no item [{part}] at {done or '(top)'}")
            cur = cur[part]
            done += f"[{part}]"
        else:
            if not isinstance(cur, dict) or part not in cur:
                have = ", ".join(sorted(map(str, cur))) if isinstance(cur, dict) else type(cur).__name__
                raise KeyError(f"{path}: no field {part!r} at {done or '(top)'} (has: {have})")
            cur = cur[part]
            done += ("." if done else "") + part
    return cur


def set_path(doc: dict, path: str, value: Any) -> None:
    """Set ``path`` in a problem mapping: a missing last field is created, any other part must
    exist (so a typo in a sweep file is an error, not a silently ignored override)."""
    parts = parse_path(path)
    cur = doc
    for k, part in enumerate(parts[:-1]):
        nxt = parts[k + 1]
        try:
            cur = cur[part]
        except (KeyError, IndexError, TypeError):
            raise SweepError(f"{path}: the base problem has no {'item' if isinstance(part, int) else 'field'} "
                             f"{part!r} on the way there") from None
        if isinstance(nxt, int) and not isinstance(cur, list):
            raise SweepError(f"{path}: {part!r} is not a list")
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(cur, list) or last >= len(cur):
            raise SweepError(f"{path}: no item [{last}] in the base problem")
    elif not isinstance(cur, dict):
        raise SweepError(f"{path}: the parent is not a mapping")
    cur[last] = copy.deepcopy(value)


# --------------------------------------------------------------------------- spec
@dataclass
class Perturbation:
    """One perturbed field of ``monte_carlo.perturb``: its path and the distribution added to it
    (``normal``: args (sd,); ``uniform``: args (lo, hi); in the field's own unit)."""

    path: str
    kind: str                  # "normal" (sd) | "uniform" (lo, hi)
    args: tuple


@dataclass
class MonteCarlo:
    """The ``monte_carlo:`` block: n draws per grid point, the seed (draw j uses
    ``default_rng([seed, j])``) and the perturbed fields."""

    n: int
    seed: int
    perturb: list[Perturbation]


@dataclass
class PlotSpec:
    """One entry of ``plots:``: x and y columns of cases.csv, an optional series column, log axes,
    a title and an optional horizontal reference line (in y's unit)."""

    x: str
    y: str
    series: Optional[str] = None
    logx: bool = False
    logy: bool = False
    title: str = ""
    hline: Optional[float] = None   # a horizontal reference line (e.g. a requirement)


@dataclass
class Case:
    """One case of a sweep: its index and key, the inputs it was given (path -> value) and its
    resolved problem mapping."""

    index: int
    key: str
    inputs: dict               # path -> value used (grid axes and perturbed fields)
    problem: dict              # the resolved problem mapping of this case


@dataclass
class SweepSpec:
    """A parsed sweep file (``load_sweep`` / ``sweep_from_mapping``): the base problem mapping after
    ``set``, the task and its options, the grid axes (path, values), the Monte Carlo block, the
    metrics (column -> result path) and the plots."""

    name: str
    description: str
    source: Optional[Path]
    base: dict                 # the base problem mapping (after ``set``)
    base_source: Optional[Path]
    task: str
    options: dict
    grid: list[tuple[str, list]] = field(default_factory=list)
    monte_carlo: Optional[MonteCarlo] = None
    metrics: dict = field(default_factory=dict)     # column -> path in the result document
    plots: list[PlotSpec] = field(default_factory=list)
    sets: dict = field(default_factory=dict)        # the file's ``set`` overrides (path -> value), as given

    def definition(self) -> dict:
        """What decides the cases (JSON-ready): task, options, set, grid, Monte Carlo and the
        base problem after ``set``. Stored beside cases.csv (``sweep.json``) so that a resumed run
        can name the field that changed (:func:`describe_change`)."""
        mc = self.monte_carlo
        return json.loads(json.dumps({
            "task": self.task, "options": self.options, "set": self.sets, "grid": {p: v for p, v in self.grid},
            "monte_carlo": ({"n": mc.n, "seed": mc.seed, "perturb": {q.path: {q.kind: list(q.args)} for q in mc.perturb}}
                            if mc else None),
            "base_problem": self.base}, default=str))

    @property
    def input_columns(self) -> list[str]:
        """The input paths of cases.csv: the grid axes, then the perturbed Monte Carlo fields."""
        cols = [p for p, _ in self.grid]
        if self.monte_carlo:
            cols += [q.path for q in self.monte_carlo.perturb if q.path not in cols]
        return cols

    @property
    def n_cases(self) -> int:
        """Number of cases: the product of the grid axis lengths times the Monte Carlo n."""
        n = math.prod(len(v) for _, v in self.grid)  # Python ints: no overflow for many axes
        return n * (self.monte_carlo.n if self.monte_carlo else 1)

    def cases(self) -> list[Case]:
        """Every case, in file order (grid product outer, Monte Carlo draw inner)."""
        axes = [v for _, v in self.grid]
        points = list(itertools.product(*axes)) if axes else [()]
        draws = self.monte_carlo.n if self.monte_carlo else 1
        out = []
        for point in points:
            for j in range(draws):
                raw, inputs = self.case_problem(point, j)
                key = case_key(raw, self.task, self.options)
                out.append(Case(len(out), key, inputs, raw))
        return out

    def case_problem(self, point: tuple, draw: int = 0, perturb: bool = True) -> tuple[dict, dict]:
        """(problem mapping, inputs) of the case at grid ``point`` (one value per axis) and Monte
        Carlo draw ``draw``: set -> grid -> perturbations (draw j uses default_rng([seed, j]);
        none with ``perturb`` False)."""
        raw = copy.deepcopy(self.base)
        inputs: dict = {}
        for (path, _), value in zip(self.grid, point):
            set_path(raw, path, value)
            inputs[path] = value
        if self.monte_carlo and perturb:
            rng = np.random.default_rng([self.monte_carlo.seed, draw])
            for q in self.monte_carlo.perturb:
                delta = rng.normal(0.0, q.args[0]) if q.kind == "normal" else rng.uniform(q.args[0], q.args[1])
                value = float(get_path(raw, q.path)) + float(delta)
                set_path(raw, q.path, value)
                inputs[q.path] = value
            inputs["draw"] = draw
        return raw, inputs


def _first_difference(old: Any, new: Any, path: str) -> Optional[tuple[str, Any, Any]]:
    """The first (path, old, new) where two JSON-like documents differ, depth first."""
    if isinstance(old, dict) and isinstance(new, dict):
        for k in list(old) + [k for k in new if k not in old]:
            sub = f"{path}.{k}" if path else str(k)
            if k not in new:
                return sub, old[k], "(removed)"
            if k not in old:
                return sub, "(absent)", new[k]
            d = _first_difference(old[k], new[k], sub)
            if d:
                return d
        return None
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        for k, (a, b) in enumerate(zip(old, new)):
            d = _first_difference(a, b, f"{path}[{k}]")
            if d:
                return d
        return None
    return None if old == new else (path, old, new)


def describe_change(old: Optional[dict], new: dict) -> str:
    """One phrase naming what changed between two :meth:`SweepSpec.definition` documents, e.g.
    ``grid.chief.elements.e changed: [0.1, 0.3] -> [0.1, 0.4]``. A grid axis that only gained
    values and a Monte Carlo n that only grew are extensions (their old cases are all still
    there) and named only when nothing else changed."""
    if not isinstance(old, dict):
        return "the task, options, set, grid, Monte Carlo or base problem changed"
    extensions = []
    for section in ("task", "options", "set", "grid", "monte_carlo", "base_problem"):
        a, b = old.get(section), new.get(section)
        if section == "grid" and isinstance(a, dict) and isinstance(b, dict) and list(a) == list(b):
            for axis in a:
                if a[axis] != b[axis]:
                    what = f"grid.{axis} changed: {short(a[axis], 80)} -> {short(b[axis], 80)}"
                    if all(v in b[axis] for v in a[axis]):
                        extensions.append(what)
                        continue
                    return what
            continue
        if (section == "monte_carlo" and isinstance(a, dict) and isinstance(b, dict)
                and {**a, "n": 0} == {**b, "n": 0} and b["n"] >= a["n"]):
            if a["n"] != b["n"]:
                extensions.append(f"monte_carlo.n changed: {a['n']} -> {b['n']}")
            continue
        d = _first_difference(a, b, section)
        if d:
            where = d[0].replace("base_problem.", "base problem: ", 1) if d[0].startswith("base_problem.") else d[0]
            return f"{where} changed: {short(d[1], 80)} -> {short(d[2], 80)}"
    return extensions[0] if extensions else "the cases changed"


def case_key(raw: dict, task: str, options: dict) -> str:
    """The case's identity: 16 hex digits of the SHA-1 of its resolved problem mapping, task and
    options (canonical JSON); a resumed sweep skips the keys already in cases.csv."""
    blob = json.dumps({"problem": raw, "task": task, "options": options}, sort_keys=True, default=str)
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


def _values(v, where: str) -> list:
    if not isinstance(v, list) or not v:
        raise SweepError(f"{where}: expected a non-empty list of values")
    if len(v) > MAX_CASES:
        raise SweepError(f"{where}: {len(v)} values; at most {MAX_CASES} cases per sweep (MAX_SWEEP_CASES)")
    for k, x in enumerate(v):
        _finite_values(x, f"{where}[{k}]")
    return v


def _finite_values(v, where: str) -> None:
    """SweepError if a number anywhere in ``v`` (a value, list or mapping) is NaN or infinite."""
    if isinstance(v, float) and not math.isfinite(v):
        raise SweepError(f"{where}: expected a finite number, got {v!r}")
    if isinstance(v, int) and not isinstance(v, bool) and finite_float(v) is None:
        raise SweepError(f"{where}: number out of range")
    if isinstance(v, list):
        for k, x in enumerate(v):
            _finite_values(x, f"{where}[{k}]")
    elif isinstance(v, dict):
        for k, x in v.items():
            _finite_values(x, f"{where}.{k}")


def sweep_from_mapping(raw: Any, source: Optional[Path] = None) -> SweepSpec:
    """Validate a sweep mapping; SweepError naming the field on the first problem found."""
    if not isinstance(raw, dict):
        raise SweepError("sweep file: expected a mapping of sweep fields")
    unknown = sorted(str(k) for k in raw if k not in SWEEP_KEYS)
    if unknown:
        raise SweepError(f"{short(unknown[0], 40)}: unknown sweep field (allowed: {', '.join(sorted(SWEEP_KEYS))})")
    name = raw.get("name")
    if not isinstance(name, str) or not name:
        raise SweepError("name: missing or not a string")
    if not _NAME.match(name):
        raise SweepError(f"name: expected letters, digits and _ . + - (it names the output folder), got {short(name)}")
    if "description" in raw and not isinstance(raw["description"], str):
        raise SweepError("description: expected a string")
    here = source.parent if source else Path.cwd()
    if ("base" in raw) == ("problem" in raw):
        raise SweepError("base: give exactly one of base (a problem file) or problem (an inline problem mapping)")
    base_source = None
    if "base" in raw:
        if not isinstance(raw["base"], str) or not raw["base"] or "\0" in raw["base"]:
            raise SweepError(f"base: expected a problem file path, got {short(raw['base'])}")
        try:
            base_source = (here / raw["base"]).resolve()
            found = base_source.is_file()
        except (OSError, ValueError):
            found = False
        if not found:
            raise SweepError(f"base: no such problem file {short(raw['base'])} (relative to the sweep file)")
        try:
            base = load_yaml(base_source, "problem file")
        except ConfigError as exc:
            raise SweepError(f"base: {exc}") from None
    else:
        base = copy.deepcopy(raw["problem"])
    if not isinstance(base, dict):
        raise SweepError("base: the problem is not a mapping")
    sets = raw.get("set") or {}
    if not isinstance(sets, dict):
        raise SweepError("set: expected a mapping of path: value")
    for path, value in sets.items():
        _finite_values(value, f"set.{path}")
        set_path(base, str(path), value)
    task = raw.get("task")
    if not isinstance(task, str) or task not in TASKS:
        raise SweepError(f"task: expected one of {', '.join(TASKS)}, got {short(task)}")
    options = raw.get("options") or {}
    if not isinstance(options, dict):
        raise SweepError("options: expected a mapping (the command's options, e.g. {method: sengupta})")
    grid = []
    g = raw.get("grid") or {}
    if not isinstance(g, dict):
        raise SweepError("grid: expected a mapping of path: [values]")
    n_grid = 1
    for path, values in g.items():
        parse_path(str(path))
        grid.append((str(path), _values(values, f"grid.{path}")))
        n_grid *= len(values)
        if n_grid > MAX_CASES:
            raise SweepError(f"grid: more than {MAX_CASES} cases (MAX_SWEEP_CASES; {len(grid)} axes so far): split the sweep")
    mc = None
    if raw.get("monte_carlo") is not None:
        mc = _parse_mc(raw["monte_carlo"])
    if not grid and mc is None:
        raise SweepError("grid: a sweep needs a grid, a monte_carlo section, or both")
    if n_grid * (mc.n if mc else 1) > MAX_CASES:
        raise SweepError(f"grid: {n_grid * (mc.n if mc else 1)} cases; at most {MAX_CASES} per sweep (MAX_SWEEP_CASES): split it")
    _check_options(task, options)
    metrics = raw.get("metrics")
    if metrics is None:
        metrics = {}
    if isinstance(metrics, list):
        metrics = {str(p).replace("[", "").replace("]", "").replace(".", "_"): str(p) for p in metrics}
    if not isinstance(metrics, dict):
        raise SweepError("metrics: expected a mapping of column name: path in the result")
    for col, path in metrics.items():
        if not isinstance(path, str):
            raise SweepError(f"metrics.{short(col, 40)}: expected a path in the result (a string), got {short(path)}")
        parse_path(str(path))
    spec = SweepSpec(name=name, description=" ".join(str(raw.get("description", "")).split()), source=source, base=base,
                     base_source=base_source, task=task, options=dict(options), grid=grid, monte_carlo=mc,
                     metrics={str(k): str(v) for k, v in metrics.items()},
                     sets={str(k): copy.deepcopy(v) for k, v in sets.items()})
    # the base problem must be valid, and so must the first case (paths exist, values parse)
    try:
        problem = problem_from_mapping(base, base_source)
    except ProblemError as exc:
        raise SweepError(one_line(f"base problem: {exc}")) from None
    if not spec.metrics:
        spec.metrics = default_metrics(task, options, [d.name for d in problem.deputies])
    spec.plots = _parse_plots(raw.get("plots"), spec)
    _dry_run(spec)
    if spec.n_cases > MAX_CASES:
        raise SweepError(f"grid: {spec.n_cases} cases; at most {MAX_CASES} per sweep (split it)")
    return spec


def _dry_run(spec: SweepSpec) -> None:
    """Apply every grid axis and perturbation once to a copy of the base: a path that does not
    exist is an error of the sweep file, found before any case runs."""
    raw = copy.deepcopy(spec.base)
    for path, values in spec.grid:
        set_path(raw, path, values[0])
    for q in spec.monte_carlo.perturb if spec.monte_carlo else []:
        where = f"monte_carlo.perturb.{q.path}"
        try:
            v = get_path(raw, q.path)
        except KeyError as exc:
            raise SweepError(f"{where}: {exc.args[0]}") from None
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise SweepError(f"{where}: the base value is not a number ({v!r})")


def _parse_mc(raw) -> MonteCarlo:
    if not isinstance(raw, dict):
        raise SweepError("monte_carlo: expected a mapping {n, seed, perturb}")
    unknown = sorted(set(raw) - MC_KEYS)
    if unknown:
        raise SweepError(f"monte_carlo.{unknown[0]}: unknown field (allowed: n, seed, perturb)")
    n, seed = raw.get("n"), raw.get("seed", 0)
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= MAX_CASES:
        raise SweepError(f"monte_carlo.n: expected an integer in [1, {MAX_CASES}] (MAX_SWEEP_CASES), got {short(n)}")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise SweepError(f"monte_carlo.seed: expected an integer >= 0, got {short(seed)}")
    pert = raw.get("perturb")
    if not isinstance(pert, dict) or not pert:
        raise SweepError("monte_carlo.perturb: expected a mapping path: {normal: sd} or {uniform: [lo, hi]}")
    out = []
    for path, d in pert.items():
        where = f"monte_carlo.perturb.{path}"
        parse_path(str(path))
        if not isinstance(d, dict) or len(d) != 1 or next(iter(d)) not in ("normal", "uniform") or not isinstance(next(iter(d)), str):
            raise SweepError(f"{where}: expected {{normal: sd}} or {{uniform: [lo, hi]}}")
        kind, v = next(iter(d.items()))
        if kind == "normal":
            if finite_float(v) is None or v < 0:
                raise SweepError(f"{where}.normal: expected a finite standard deviation >= 0, got {short(v)}")
            args = (float(v),)
        else:
            if (not isinstance(v, list) or len(v) != 2 or not all(finite_float(a) is not None for a in v) or v[0] > v[1]):
                raise SweepError(f"{where}.uniform: expected [lo, hi] (finite numbers) with lo <= hi, got {short(v)}")
            args = (float(v[0]), float(v[1]))
        out.append(Perturbation(str(path), kind, args))
    return MonteCarlo(n, seed, out)


def _parse_plots(raw, spec: SweepSpec) -> list[PlotSpec]:
    cols = set(spec.input_columns) | set(spec.metrics) | {"draw"}
    if raw is None:
        if not spec.grid:
            return [PlotSpec(x=m, y=m) for m in spec.metrics]  # histograms of a Monte Carlo
        x = spec.grid[0][0]
        series = spec.grid[1][0] if len(spec.grid) > 1 else None
        return [PlotSpec(x=x, y=m, series=series) for m in spec.metrics]
    if not isinstance(raw, list):
        raise SweepError("plots: expected a list of {x, y, series, logx, logy}")
    out = []
    for k, p in enumerate(raw):
        where = f"plots[{k}]"
        if not isinstance(p, dict):
            raise SweepError(f"{where}: expected a mapping")
        unknown = sorted(str(k) for k in p if k not in PLOT_KEYS)
        if unknown:
            raise SweepError(f"{where}.{short(unknown[0], 40)}: unknown field (allowed: {', '.join(sorted(PLOT_KEYS))})")
        for key in ("x", "y", "series"):
            if key in p and (not isinstance(p[key], str) or p[key] not in cols):
                raise SweepError(one_line(f"{where}.{key}: {short(p[key])} is not a swept input or a metric "
                                          f"(have: {', '.join(sorted(cols))})"))
        for key in ("logx", "logy"):
            if key in p and not isinstance(p[key], bool):
                raise SweepError(f"{where}.{key}: expected true or false, got {short(p[key])}")
        if "title" in p and not isinstance(p["title"], str):
            raise SweepError(f"{where}.title: expected a string, got {short(p['title'])}")
        if "x" not in p or "y" not in p:
            raise SweepError(f"{where}: needs x and y")
        hl = p.get("hline")
        if hl is not None and finite_float(hl) is None:
            raise SweepError(f"{where}.hline: expected a finite number, got {short(hl)}")
        out.append(PlotSpec(p["x"], p["y"], p.get("series"), bool(p.get("logx", False)), bool(p.get("logy", False)),
                            str(p.get("title", "")), None if hl is None else float(hl)))
    return out


def default_metrics(task: str, options: dict, deputies: list[str]) -> dict:
    """Metrics collected when a sweep names none: the headline numbers of each task."""
    out: dict = {}
    for k, name in enumerate(deputies):
        pre = f"{name}_" if len(deputies) > 1 else ""
        if task == "propagate":
            out[f"{pre}drift_m_per_orbit"] = f"deputies[{k}].metrics.along_track_drift_m_per_orbit"
            out[f"{pre}drift_index_pct"] = f"deputies[{k}].metrics.drift_index_pct"
        elif task == "correct":
            out[f"{pre}dv_mps"] = f"deputies[{k}].dv_norm_mps"
            if options.get("verify_orbits"):
                out[f"{pre}truth_drift_m_per_orbit"] = f"deputies[{k}].verify.truth.along_track_drift_m_per_orbit"
                out[f"{pre}truth_drift_index_pct"] = f"deputies[{k}].verify.truth.drift_index_pct"
        else:
            out[f"{pre}truth_drift_m_per_orbit"] = f"deputies[{k}].truth.along_track_drift_m_per_orbit"
    if task in ("solve", "compare"):
        out["total_dv_mps"] = "total_dv_mps"
        out["iterations"] = "solver.iterations"
    return out


def load_sweep(path: str | Path) -> SweepSpec:
    """Read (:func:`formopt.io.load_yaml`: bounded, duplicate keys refused) and validate a sweep file."""
    try:
        raw = load_yaml(path, "sweep file")
    except SweepError:
        raise
    except ConfigError as exc:
        raise SweepError(str(exc)) from None
    return sweep_from_mapping(raw, Path(path).resolve())


# --------------------------------------------------------------------------- sweep files in `formopt validate`
SWEEP_MARKERS = SWEEP_KEYS - TOP_KEYS       # top-level fields only a sweep file has (base, grid, task, ...)
PROBLEM_MARKERS = TOP_KEYS - SWEEP_KEYS     # ... and only a problem file has (body, chief, deputies, ...)
MAX_VALIDATE_CASES = 2000                                 # problems built by validate_sweep_file at most


def is_sweep_mapping(raw: Any) -> bool:
    """True if a file's top-level mapping is a sweep file: it has a field only sweep files have
    (base, problem, set, grid, monte_carlo, task, options, metrics, plots) and none that only
    problem files have (body, chief, deputies, ...). False for a problem file or anything else."""
    return isinstance(raw, dict) and bool(SWEEP_MARKERS & set(raw)) and not (PROBLEM_MARKERS & set(raw))


def describe_sweep(spec: SweepSpec) -> str:
    """One line for ``formopt validate``: name, cases, task and where the base problem is."""
    axes = ", ".join(f"{p} x{len(v)}" for p, v in spec.grid)
    mc = f"Monte Carlo n = {spec.monte_carlo.n}" if spec.monte_carlo else ""
    parts = [x for x in (axes, mc) if x]
    base = spec.base_source.name if spec.base_source else "inline problem"
    return f"sweep {spec.name}: {spec.n_cases} cases ({'; '.join(parts)}), task {spec.task}, base {base}"


def validate_sweep_file(path: str | Path) -> list[str]:
    """Check a sweep file as ``formopt sweep`` would before running it, and more: every grid
    value applied to the base problem (the other axes at their first value) must give a valid
    problem, and so must the first Monte Carlo draw. Returns one-line errors naming the field
    (``grid.chief.elements.e[2] = 0.95: chief.elements: perigee ...``); [] when the file is valid.
    Cases that are invalid only in combination are recorded as ``invalid`` when the sweep runs."""
    try:
        spec = load_sweep(path)
    except ConfigError as exc:
        return [one_line(str(exc))]
    errors: list[str] = []
    first = [v[0] for _, v in spec.grid]
    checked = 0

    def check(raw: dict, label: str) -> None:
        try:
            problem_from_mapping(raw, spec.base_source)
        except ProblemError as exc:
            errors.append(one_line(f"{label}: {exc}"))

    for a, (axis, values) in enumerate(spec.grid):
        for k, value in enumerate(values):
            if k == 0 and a > 0:
                continue        # the all-first-values point is checked once (axis 0, k = 0)
            if checked >= MAX_VALIDATE_CASES:
                return errors
            point = tuple(first[:a]) + (value,) + tuple(first[a + 1:])
            checked += 1
            check(spec.case_problem(point, perturb=False)[0], f"grid.{axis}[{k}] = {short(value, 40)}")
    if spec.monte_carlo:
        check(spec.case_problem(tuple(first), 0)[0], "monte_carlo (draw 0)")
    return errors


def _check_options(task: str, options: dict) -> None:
    """The task's options, checked as the matching command checks its flags (before any case runs)."""
    from ..models import MODEL_NAMES
    from ..tasks import CORRECT_METHODS, PROPAGATE_METHODS, SOLVE_FOR, check_orbits_samples

    allowed = {"propagate": {"model", "orbits", "samples", "method", "reference"},
               "correct": {"method", "verify_orbits", "solve_for", "at_orbits", "mean_orbit_term", "verify_models"},
               "solve": {"compare_warm_start", "warm_start_from_neighbours"}, "compare": set()}[task]
    for k in options:
        if k not in allowed:
            raise SweepError(f"options.{str(k)[:40]}: unknown for task {task} (allowed: {', '.join(sorted(allowed)) or 'none'})")
    _finite_values(options, "options")
    for flag in ("compare_warm_start", "warm_start_from_neighbours"):
        if flag in options and not isinstance(options[flag], bool):
            raise SweepError(f"options.{flag}: expected true or false, got {short(options[flag])}")

    def enum(key, names, required=False):
        if key not in options:
            if required:
                raise SweepError(f"options.{key}: missing")
            return
        v = options[key]
        if not isinstance(v, str) or v not in names:
            raise SweepError(f"options.{key}: unknown value {short(v)} (known: {', '.join(names)})")

    try:
        if task == "propagate":
            enum("model", MODEL_NAMES)
            enum("reference", MODEL_NAMES)
            enum("method", PROPAGATE_METHODS)
            if "orbits" in options or "samples" in options:
                check_orbits_samples(options.get("orbits", 1.0), options.get("samples", 200), "options.orbits", "options.samples")
        elif task == "correct":
            enum("method", CORRECT_METHODS, required=True)
            enum("solve_for", SOLVE_FOR)
            vm = options.get("verify_models")
            if vm is not None:
                if not isinstance(vm, list) or not vm or any(not isinstance(m, str) or m not in MODEL_NAMES for m in vm):
                    raise SweepError(f"options.verify_models: expected a list from {', '.join(MODEL_NAMES)}, got {short(vm)}")
            for key, lo_open in (("verify_orbits", True), ("at_orbits", False)):
                if options.get(key) is not None:
                    from ..constants import MAX_ORBITS

                    v = finite_float(options[key])
                    if v is None or v > MAX_ORBITS or v < 0 or (lo_open and v == 0):
                        raise SweepError(f"options.{key}: expected a number in {'(' if lo_open else '['}0, {MAX_ORBITS:g}], "
                                         f"got {short(options[key])}")
            if "mean_orbit_term" in options and not isinstance(options["mean_orbit_term"], bool):
                raise SweepError(f"options.mean_orbit_term: expected true or false, got {short(options['mean_orbit_term'])}")
            if options.get("mean_orbit_term") is True and options.get("method") != "ss":
                raise SweepError(f"options.mean_orbit_term: only with method ss (gives ss_mean), not {short(options.get('method'))}")
            if options.get("solve_for") is not None and options.get("method") != "energy":
                raise SweepError(f"options.solve_for: only with method energy, not {short(options.get('method'))}")
    except SweepError:
        raise
    except ConfigError as exc:
        raise SweepError(str(exc)) from None


__all__ = ["SweepSpec", "SweepError", "Case", "MonteCarlo", "Perturbation", "PlotSpec", "load_sweep", "sweep_from_mapping",
           "parse_path", "get_path", "set_path", "case_key", "default_metrics", "describe_change", "is_sweep_mapping",
           "validate_sweep_file", "describe_sweep"]
