"""Central bodies: the one place physical constants are defined.

The values live in ``configs/<name>.yaml`` (installed as the ``formopt.configs`` package data);
this module reads them into a :class:`Body`. Default: ``earth_jgm2`` (mu = 398600.4418 km^3/s^2,
Re = 6378.137 km, J2 = 1.082626925638815e-3, JGM-2 as in Ginn 2006, Sec. 3.4). Shipped bodies
(:func:`body_catalogue`): the Earth configs, ``moon``, ``mars``, ``venus`` (each file cites its
sources in its ``source:`` field and header) and ``normalized``; a problem names one
(``body: mars``) or gives ``{mu_km3_s2, re_km, j2}`` inline.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from importlib import resources
from pathlib import Path

import math

from .limits import MAX_FILE_BYTES, MAX_MESSAGE_CHARS, MAX_YAML_DEPTH, MAX_YAML_NODES, ConfigError  # noqa: F401 (re-exported)

DEFAULT_BODY = "earth_jgm2"
BODY_KEYS = {"name", "mu_km3_s2", "re_km", "j2"}
CONFIG_ONLY_KEYS = {"source"}   # allowed in a shipped/config body file, not inline in a problem


@dataclass(frozen=True)
class Body:
    """A central body with a J2 zonal term. Units: km^3/s^2, km, dimensionless."""

    name: str
    mu: float
    re: float
    j2: float
    source: str = field(default="", compare=False)   # where the constants come from (config files)

    @property
    def radius(self) -> float:
        """Equatorial radius, km (the reference radius of J2)."""
        return self.re

    def with_j2(self, j2: float) -> "Body":
        """The same body with another J2 (dimensionless), named after it (e.g. a two-body run: j2 = 0)."""
        return replace(self, j2=float(j2), name=f"{self.name}(j2={j2:g})")


def shipped_dir(kind: str) -> Path:
    """Directory of shipped ``configs`` or ``problems``.

    In a source checkout (editable install, or running from the clone) this is the repo's
    top-level folder; in a built wheel the same files are the ``formopt.<kind>`` package data.
    """
    repo = Path(__file__).resolve().parent.parent / kind
    if repo.is_dir():
        return repo
    return Path(str(resources.files(f"formopt.{kind}")))


def configs_dir() -> Path:
    """Directory holding the shipped configs."""
    return shipped_dir("configs")


def body_from_mapping(data: dict, where: str = "body", config_file: bool = False) -> Body:
    """Build a Body from ``{mu_km3_s2, re_km, j2[, name]}``, naming any bad field
    (``config_file``: a body config, which may also carry ``source``, a string)."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping with mu_km3_s2, re_km, j2, got {type(data).__name__}")
    out = {}
    for key, lo in (("mu_km3_s2", 0.0), ("re_km", 0.0), ("j2", None)):
        if key not in data:
            raise ConfigError(f"{where}.{key}: missing")
        val = data[key]
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise ConfigError(f"{where}.{key}: expected a number, got {_short(val)}")
        try:
            fval = float(val)
        except OverflowError:
            fval = math.inf
        if not math.isfinite(fval):
            raise ConfigError(f"{where}.{key}: expected a finite number, got {_short(val)}")
        if lo is not None and not fval > lo:
            raise ConfigError(f"{where}.{key}: expected > {lo:g}, got {_short(val)}")
        out[key] = fval
    allowed = BODY_KEYS | (CONFIG_ONLY_KEYS if config_file else set())
    unknown = sorted(str(k) for k in data if k not in allowed)
    if unknown:
        raise ConfigError(f"{where}.{_short(unknown[0], 40)}: unknown field (allowed: {', '.join(sorted(allowed))})")
    if abs(out["j2"]) >= 1.0:
        raise ConfigError(f"{where}.j2: expected |j2| < 1 (a small zonal term), got {out['j2']:g}")
    name = data.get("name", "inline")
    if not isinstance(name, str):
        raise ConfigError(f"{where}.name: expected a string, got {_short(name)}")
    source = data.get("source", "")
    if not isinstance(source, str):
        raise ConfigError(f"{where}.source: expected a string, got {_short(source)}")
    return Body(name=name, mu=out["mu_km3_s2"], re=out["re_km"], j2=out["j2"], source=" ".join(source.split()))


def _short(v, n: int = 60) -> str:
    s = " ".join(repr(v).split())
    return s if len(s) <= n else s[: n - 4] + " ..."


@lru_cache(maxsize=None)
def load_body(name: str = DEFAULT_BODY) -> Body:
    """Load a shipped body config by name (e.g. ``earth_jgm2``) or from a YAML path."""
    from .io import load_yaml

    ok = isinstance(name, str) and 0 < len(name) <= 255 and "\0" not in name
    path = Path(name) if ok else None
    if path is not None and not path.suffix:
        path = configs_dir() / f"{name}.yaml"
    if path is None or not path.is_file():
        avail = sorted(p.stem for p in configs_dir().glob("*.yaml") if _is_body(p))
        raise ConfigError(f"body: unknown config {_short(name)} (available: {', '.join(avail)})")
    data = load_yaml(path, "body config")
    body = body_from_mapping(data, where=f"body[{_short(path.name, 40)}]", config_file=True)
    if not body.source:
        body = replace(body, source=_header_comment(path))
    return body


def _header_comment(path: Path) -> str:
    """The leading ``#`` comment lines of a config file, joined (the source of a config that has
    no ``source:`` field)."""
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return " ".join(" ".join(lines).split())


def body_catalogue() -> dict[str, Body]:
    """Every shipped body config by name (``configs/*.yaml`` holding ``mu_km3_s2``), sorted:
    {name: Body with mu (km^3/s^2), radius / re (km), j2 and source}. Each name loads with
    :func:`load_body` and in a problem (``body: mars``)."""
    out = {}
    for p in sorted(configs_dir().glob("*.yaml")):
        if _is_body(p):
            out[p.stem] = load_body(p.stem)
    return out


def _is_body(path: Path) -> bool:
    from .io import load_yaml

    try:
        data = load_yaml(path, "config")
        return isinstance(data, dict) and "mu_km3_s2" in data
    except ConfigError:
        return False


def earth() -> Body:
    """The default body (``earth_jgm2``)."""
    return load_body(DEFAULT_BODY)


# --------------------------------------------------------------------------- documented size limits
# The one place the sizes formopt accepts are defined; ``formopt validate`` and every command's
# flags check them before any work, and docs/schema.md lists them (generated from formopt/schema.py).
MAX_ORBITS = 1000.0               # propagate.orbits, --orbits, --verify-orbits, --at-orbits, design.verify_orbits
MAX_SAMPLES_PER_ORBIT = 20_000    # propagate.samples, --samples
MAX_SAMPLES_TOTAL = 2_000_000     # orbits x samples per orbit of one propagation (memory: ~100 B per sample)
MAX_DEPUTIES = 1000               # deputies of one problem
MAX_HORIZON_ORBITS = 200.0        # design.horizon_orbits (NLP size)
MAX_SCP_HORIZON_ORBITS = 2000.0   # design.horizon_orbits / horizon_days of keeping on the long-horizon engine (scp):
                                  # its cost is linear in the horizon (90 days of a 6892 km LEO = 1366 orbits)
MAX_SCP_STEPS = 600_000           # keeping on the scp engine: horizon_orbits x steps_per_orbit (numeric passes, memory)
MAX_SCP_IMPULSES = 6000           # keeping on the scp engine: impulses (periodic schedules: every_orbits)
MAX_STEPS_PER_ORBIT = 5000        # design.steps_per_orbit
MAX_NLP_STEPS = 20_000            # design.horizon_orbits x steps_per_orbit (NLP size: memory)
MAX_IMPULSES = 200                # design.impulses.count
MAX_SWEEP_CASES = 1_000_000       # grid cases x (Monte Carlo n or 1) of one sweep file
MAX_WORKERS = 256                 # formopt sweep --workers

LIMITS = {
    "MAX_FILE_BYTES": (MAX_FILE_BYTES, "bytes of one problem, sweep or config YAML file"),
    "MAX_YAML_DEPTH": (MAX_YAML_DEPTH, "nesting levels of mappings and lists in one YAML file"),
    "MAX_YAML_NODES": (MAX_YAML_NODES, "YAML nodes after alias expansion (refuses alias bombs)"),
    "MAX_ORBITS": (MAX_ORBITS, "orbits of one propagation: propagate.orbits, --orbits, --verify-orbits, --at-orbits, "
                               "design.verify_orbits"),
    "MAX_SAMPLES_PER_ORBIT": (MAX_SAMPLES_PER_ORBIT, "propagate.samples, --samples"),
    "MAX_SAMPLES_TOTAL": (MAX_SAMPLES_TOTAL, "orbits x samples per orbit of one propagation"),
    "MAX_DEPUTIES": (MAX_DEPUTIES, "deputies of one problem"),
    "MAX_HORIZON_ORBITS": (MAX_HORIZON_ORBITS, "design.horizon_orbits (shooting, reconfiguration, keeping on the full NLP)"),
    "MAX_SCP_HORIZON_ORBITS": (MAX_SCP_HORIZON_ORBITS, "design.horizon_orbits / horizon_days of keeping on the long-horizon "
                                                       "engine (design.engine scp)"),
    "MAX_STEPS_PER_ORBIT": (MAX_STEPS_PER_ORBIT, "design.steps_per_orbit"),
    "MAX_NLP_STEPS": (MAX_NLP_STEPS, "design.horizon_orbits x steps per orbit (NLP size)"),
    "MAX_SCP_STEPS": (MAX_SCP_STEPS, "design.horizon_orbits x steps per orbit of keeping on the long-horizon engine"),
    "MAX_IMPULSES": (MAX_IMPULSES, "design.impulses.count (full NLP)"),
    "MAX_SCP_IMPULSES": (MAX_SCP_IMPULSES, "impulses of keeping on the long-horizon engine (every_orbits schedules)"),
    "MAX_SWEEP_CASES": (MAX_SWEEP_CASES, "cases of one sweep file (grid cases x Monte Carlo n)"),
    "MAX_WORKERS": (MAX_WORKERS, "formopt sweep --workers"),
}
