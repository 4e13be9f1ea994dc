"""Ipopt through CasADi's ``nlpsol``: solver configs, a build-once cache, honest status reports.

Solver settings live in ``configs/solver_<name>.yaml`` (found through
:func:`formopt.constants.configs_dir`)::

    name: solver_ipopt
    expand: auto            # expand MX graphs to SX before solving: true | false | auto
                            # (auto: only where the process solves many NLPs, expect_many_solves)
    ipopt: {tol: 1.0e-10, max_iter: 500, ...}   # any Ipopt option

:class:`NLPSolver` builds ``nlpsol`` once for an NLP structure (decision vector x, parameter
vector p, objective f, constraints g) and is called many times with new parameter values,
bounds and warm starts. :func:`cached_solver` keeps one solver per structural key, so solving the
same problem type for several deputies (or again for the analytical comparison) reuses the
build (at most ``FORMOPT_NLP_CACHE`` solvers, default 4, least recently used evicted:
:mod:`formopt.cache`); the NLPs of :mod:`formopt.nlp.shooting` and :mod:`formopt.nlp.keeping` take the chief and
the formation scale as parameters, so their keys hold only the structure and one build serves
a whole sweep over chiefs. :func:`build_count` counts nlpsol builds (all, cached or not) and
:func:`cache_size` the cached solvers, to check reuse. A solve returns a :class:`SolveResult` whose ``success`` is true only if Ipopt reported
success *and* the returned point satisfies the bounds and constraints to ``feas_tol``; a
non-converged point is kept in the result (``x``) for debugging, never reported as a success.
"""
from __future__ import annotations

import dataclasses
import io
import json
import os
import re
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import casadi as ca
import numpy as np

from ..cache import register, release_memory
from ..constants import ConfigError, configs_dir
from ..io import load_yaml

DEFAULT_SOLVER = "solver_ipopt"
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
_CONFIG_KEYS = {"name", "expand", "ipopt", "feas_tol", "description"}
# built solvers by structural key, least recently used evicted (formopt.cache: FORMOPT_NLP_CACHE,
# default 4: a shooting solver of the shipped problems holds 80-90 MB, notes/caches.md)
_SOLVERS = register("nlp")
_SOLVERS.on_evict = release_memory  # an evicted solver's memory goes back to the OS (malloc_trim)
_BUILDS = [0]  # nlpsol builds in this process (NLPSolver instances)
PRINT_LEVEL_ENV = "FORMOPT_IPOPT_PRINT_LEVEL"  # overrides ipopt.print_level when set (CLI --verbose)


_MANY_SOLVES = [False]
_CONFIGS: dict = {}  # parsed solver configs by (path, mtime)  # set by expect_many_solves (a sweep worker)


def expect_many_solves(flag: bool = True) -> None:
    """Tell the NLP layer that this process will solve many NLPs of the same structures (a sweep
    worker): solver configs with ``expand: auto`` then expand the NLP to SX, a build several
    times slower paid once for 3-7x faster Ipopt iterations (notes/engine.md)."""
    _MANY_SOLVES[0] = bool(flag)


def resolve_expand(expand) -> bool:
    """A config's ``expand`` as a bool: ``auto`` -> expanded only after :func:`expect_many_solves`."""
    return _MANY_SOLVES[0] if expand == "auto" else bool(expand)


@dataclass
class SolverConfig:
    """A solver config (``configs/solver_*.yaml``): its name, ``expand`` (True, False or "auto":
    :func:`resolve_expand`), the Ipopt options and the scaled constraint violation accepted as
    feasible in the final check."""

    name: str
    expand: bool | str = "auto"  # True | False | "auto" (resolve_expand)
    ipopt: dict = field(default_factory=dict)
    feas_tol: float = 1e-7  # scaled-constraint violation accepted as feasible in the final check


_CHECKED_OPTIONS: set = set()  # Ipopt option sets check_ipopt_options accepted (canonical JSON)
INLINE_MARK = "+"  # NAME+{json}: the config NAME with Ipopt options overridden (inline_solver_name)


def inline_solver_name(name: str, options: dict) -> str:
    """The one string naming a solver config with Ipopt options overridden (``design.solver:
    {name, options}``): ``NAME+{"max_iter":200}`` (sorted keys), hashable for the solver cache
    and read back by :func:`load_solver_config`. No options: ``NAME`` itself."""
    if not options:
        return name
    return name + INLINE_MARK + json.dumps(options, sort_keys=True, separators=(",", ":"))


def split_solver_name(name: str) -> tuple[str, dict]:
    """``NAME+{json}`` -> (NAME, options); any other string -> (string, {})."""
    k = name.find(INLINE_MARK + "{")
    if k > 0 and name.endswith("}"):
        try:
            opts = json.loads(name[k + 1:])
        except ValueError:
            return name, {}
        if isinstance(opts, dict):
            return name[:k], opts
    return name, {}


def check_ipopt_options(options: dict, where: str = "design.solver.options") -> None:
    """Refuse Ipopt options Ipopt would refuse (unknown name, wrong type, invalid value), naming the
    option: a one-variable NLP is built and solved with them (a few ms), Ipopt's complaints
    captured from file descriptor 1 instead of reaching the terminal."""
    for k, v in options.items():
        if not isinstance(k, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", k):
            raise ConfigError(f"{where}: {k!r} is not an Ipopt option name")
        ok = (isinstance(v, str) and len(v) <= 255) or (isinstance(v, (int, float)) and not isinstance(v, bool)
                                                          and np.isfinite(float(v)))
        if not ok:
            raise ConfigError(f"{where}.{k}: expected a number or a string, got {v!r}"[:300])
    key = json.dumps(options, sort_keys=True)
    if key in _CHECKED_OPTIONS:  # a sweep parses the same design for every case
        return
    x = ca.MX.sym("x")
    opts = {"ipopt": {**options, "print_level": 0, "sb": "yes"}, "print_time": False, "error_on_fail": False}
    captured = ""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    saved = os.dup(1)
    try:
        with tempfile.TemporaryFile() as tmp:
            os.dup2(tmp.fileno(), 1)
            py_out, buf = sys.stdout, io.StringIO()
            sys.stdout = buf  # CasADi may route Ipopt's messages through Python's sys.stdout
            try:
                solver = ca.nlpsol("option_check", "ipopt", {"x": x, "f": x ** 2}, opts)
                solver(x0=1.0)
                status = str(solver.stats().get("return_status", ""))
                err = None
            except RuntimeError as exc:
                err, status = str(exc), ""
            finally:
                sys.stdout = py_out
                os.dup2(saved, 1)
                tmp.seek(0)
                captured = tmp.read(1 << 16).decode("utf-8", "replace") + buf.getvalue()
    finally:
        os.close(saved)
    if err is None and status != "Invalid_Option":
        if len(_CHECKED_OPTIONS) > 256:
            _CHECKED_OPTIONS.clear()
        _CHECKED_OPTIONS.add(key)
        return
    text = " ".join(((err or "") + " " + captured).split())
    m = re.search(r"No such IPOPT option: (\w+)", text)
    if m:
        raise ConfigError(f"{where}.{m.group(1)}: unknown Ipopt option")
    named = [w for w in re.findall(r"[Oo]ption:?\s*\"?(\w+)", captured) if w in options]
    bad = named[0] if named else None
    if bad is None and "type mismatch" in text and len(options) == 1:
        bad = next(iter(options))
    label = f"{where}.{bad}" if bad else where
    reason = "wrong type for this Ipopt option" if "type mismatch" in text else "invalid value (Ipopt refused it)"
    raise ConfigError(f"{label}: {reason}")


def load_solver_config(name: str | dict = DEFAULT_SOLVER, base_dir: Optional[Path] = None) -> SolverConfig:
    """Read ``configs/<name>.yaml`` (or a path) into a :class:`SolverConfig`; errors name the field.

    ``name`` may also be ``NAME+{json}`` (:func:`inline_solver_name`) or a mapping ``{name,
    options}``: the named config with its ``ipopt`` options overridden. A relative path is read
    from ``base_dir`` when given (the problem file's folder), else from the current directory.
    """
    if isinstance(name, dict):
        name = inline_solver_name(name.get("name", DEFAULT_SOLVER), dict(name.get("options") or {}))
    base, overrides = split_solver_name(name)
    if overrides:
        cfg = load_solver_config(base, base_dir)
        cfg.ipopt.update(overrides)
        return cfg
    path = Path(name)
    if path.suffix and not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if not path.suffix:
        path = configs_dir() / f"{name}.yaml"
    if not path.is_file():
        avail = sorted(p.stem for p in configs_dir().glob("solver_*.yaml"))
        raise ConfigError(f"design.solver: unknown solver config {name!r} (available: {', '.join(avail)})")
    try:
        stamp = (str(path.resolve()), path.stat().st_mtime_ns)
    except OSError:
        stamp = None
    hit = _CONFIGS.get(stamp) if stamp else None
    if hit is not None:  # a sweep reads the same config for every case
        return dataclasses.replace(hit, ipopt=dict(hit.ipopt))
    cfg = _read_solver_config(path)
    if stamp:
        if len(_CONFIGS) > 64:
            _CONFIGS.clear()
        _CONFIGS[stamp] = cfg
    return dataclasses.replace(cfg, ipopt=dict(cfg.ipopt))


def _read_solver_config(path: Path) -> SolverConfig:
    data = load_yaml(path, "solver config") or {}
    where = f"solver[{path.name}]"
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping")
    for k in data:
        if k not in _CONFIG_KEYS:
            raise ConfigError(f"{where}.{k}: unknown field (allowed: {', '.join(sorted(_CONFIG_KEYS))})")
    ip = data.get("ipopt", {}) or {}
    if not isinstance(ip, dict):
        raise ConfigError(f"{where}.ipopt: expected a mapping of Ipopt options")
    expand = data.get("expand", "auto")
    if not isinstance(expand, bool) and expand != "auto":
        raise ConfigError(f"{where}.expand: expected true, false or auto, got {expand!r}")
    feas = data.get("feas_tol", 1e-7)
    if isinstance(feas, bool) or not isinstance(feas, (int, float)) or not feas > 0:
        raise ConfigError(f"{where}.feas_tol: expected a number > 0, got {feas!r}")
    return SolverConfig(name=str(data.get("name", path.stem)), expand=expand, ipopt=dict(ip), feas_tol=float(feas))


@dataclass
class SolveResult:
    """Outcome of one Ipopt solve. ``x`` is kept even when ``success`` is false."""

    success: bool
    status: str          # Ipopt return_status, or "infeasible_point" if the final check failed
    iterations: int
    wall_s: float        # the nlpsol call only (the build is in NLPSolver.build_s)
    x: np.ndarray
    f: float
    g: np.ndarray
    lam_g: np.ndarray
    max_violation: float
    ipopt_status: str = ""
    lam_x: Optional[np.ndarray] = None
    stages: list = field(default_factory=list)  # for multi-stage solves: per-stage (status, iterations)

    def as_dict(self) -> dict:
        """The solver block of result.json: status, Ipopt status, success, iterations, wall_s, objective,
        max_constraint_violation (and the per-stage statuses of a multi-stage solve)."""
        out = {"status": self.status, "ipopt_status": self.ipopt_status, "success": self.success,
               "iterations": self.iterations, "wall_s": self.wall_s, "objective": self.f,
               "max_constraint_violation": self.max_violation}
        if self.stages:
            out["stages"] = self.stages
        return out


class NLPSolver:
    """nlpsol built once; call :meth:`solve` with parameters, bounds and a warm start."""

    def __init__(self, x: ca.MX, f, g, p: Optional[ca.MX] = None, config: SolverConfig | str = DEFAULT_SOLVER,
                 options: Optional[dict] = None, expand: Optional[bool] = None, name: str = "nlp"):
        cfg = load_solver_config(config) if isinstance(config, str) else config
        self.config = cfg
        nlp = {"x": x, "f": f, "g": g if g is not None else ca.MX(0, 1)}
        if p is not None:
            nlp["p"] = p
        self.nx = int(x.numel())
        self.ng = int(nlp["g"].numel())
        self.np = int(p.numel()) if p is not None else 0
        ipopt_opts = dict(cfg.ipopt)
        ipopt_opts.setdefault("print_level", 0)
        ipopt_opts.setdefault("sb", "yes")  # no Ipopt banner on stdout
        if os.environ.get(PRINT_LEVEL_ENV):  # `formopt solve -v` shows Ipopt's own log
            ipopt_opts["print_level"] = int(os.environ[PRINT_LEVEL_ENV])
        if options:
            ipopt_opts.update(options)
        opts = {"ipopt": ipopt_opts, "print_time": False, "expand": resolve_expand(cfg.expand) if expand is None else bool(expand),
                "error_on_fail": False}
        t0 = time.perf_counter()
        self.solver = ca.nlpsol(name, "ipopt", nlp, opts)
        self.build_s = time.perf_counter() - t0
        _BUILDS[0] += 1
        self.solves = 0

    def solve(self, x0, p=None, lbx=None, ubx=None, lbg=None, ubg=None, lam_g0=None) -> SolveResult:
        """One Ipopt solve from ``x0`` with parameters ``p`` and bounds (default: x free, g = 0),
        optionally warm-started multipliers ``lam_g0``; never raises for a failed solve (``success``
        false, ``status`` says why; ``infeasible_point`` when the final violation exceeds ``feas_tol``)."""
        args = {"x0": np.asarray(x0, float)}
        if p is not None:
            args["p"] = np.asarray(p, float)
        args["lbx"] = -np.inf * np.ones(self.nx) if lbx is None else np.asarray(lbx, float)
        args["ubx"] = np.inf * np.ones(self.nx) if ubx is None else np.asarray(ubx, float)
        args["lbg"] = np.zeros(self.ng) if lbg is None else np.asarray(lbg, float)
        args["ubg"] = np.zeros(self.ng) if ubg is None else np.asarray(ubg, float)
        if lam_g0 is not None:
            args["lam_g0"] = lam_g0
        t0 = time.perf_counter()
        try:
            sol = self.solver(**args)
            err = None
        except RuntimeError as exc:  # evaluation errors (NaN in the model) end up here
            sol, err = None, str(exc)
        wall = time.perf_counter() - t0
        self.solves += 1
        stats = self.solver.stats()
        ip_status = str(stats.get("return_status", "unknown")) if err is None else f"exception: {err[:200]}"
        iters = int(stats.get("iter_count", 0)) if stats else 0
        if ip_status in ("Not_Enough_Degrees_Of_Freedom", "Invalid_Problem_Definition", "Invalid_Option") or iters < 0:
            iters = 0  # Ipopt did not iterate (the counter is not set)
        if sol is None:
            return SolveResult(False, ip_status, iters, wall, np.asarray(x0, float), float("nan"),
                               np.full(self.ng, np.nan), np.zeros(self.ng), float("inf"), ip_status)
        x = np.array(sol["x"]).ravel()
        g = np.array(sol["g"]).ravel()
        viol = 0.0
        if self.ng:
            viol = float(max(np.max(np.maximum(args["lbg"] - g, 0.0)), np.max(np.maximum(g - args["ubg"], 0.0))))
        viol = max(viol, float(np.max(np.maximum(args["lbx"] - x, 0.0), initial=0.0)),
                   float(np.max(np.maximum(x - args["ubx"], 0.0), initial=0.0)))
        ok = bool(stats.get("success", False)) and ip_status in SUCCESS_STATUSES and bool(np.all(np.isfinite(x)))
        status = ip_status
        if ok and viol > self.config.feas_tol:
            ok, status = False, "infeasible_point"
        return SolveResult(ok, status, iters, wall, x, float(sol["f"]), g, np.array(sol["lam_g"]).ravel(), viol, ip_status,
                           lam_x=np.array(sol["lam_x"]).ravel())


def cached_solver(key, builder) -> NLPSolver:
    """One :class:`NLPSolver` per structural ``key``; ``builder()`` makes it the first time.
    (The print-level override is part of the key: a verbose run gets its own build.)"""
    key = (key, os.environ.get(PRINT_LEVEL_ENV), _MANY_SOLVES[0])
    solver = _SOLVERS.get(key)
    if solver is None:  # (built outside the cache's lock: a build takes seconds)
        solver = builder()
        _SOLVERS[key] = solver  # may evict the least recently used solver (FORMOPT_NLP_CACHE)
    return solver


def clear_cache() -> None:
    """Drop every cached solver (the next request rebuilds)."""
    _SOLVERS.clear()


def set_cache_limit(n: Optional[int]) -> None:
    """At most ``n`` cached solvers (None: ``FORMOPT_NLP_CACHE`` or the default, 4)."""
    _SOLVERS.set_limit(n)


def build_count() -> int:
    """Number of nlpsol builds (:class:`NLPSolver` instances) made in this process."""
    return _BUILDS[0]


def cache_size() -> int:
    """Number of solvers held by :func:`cached_solver`."""
    return len(_SOLVERS)


__all__ = ["expect_many_solves", "resolve_expand", "SolverConfig", "load_solver_config", "inline_solver_name", "split_solver_name",
           "check_ipopt_options", "NLPSolver", "SolveResult", "cached_solver", "clear_cache",
           "set_cache_limit", "build_count", "cache_size", "DEFAULT_SOLVER"]
