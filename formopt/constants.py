"""Central bodies: the one place physical constants are defined.

The values live in ``configs/<name>.yaml`` (installed as the ``formopt.configs`` package data);
this module reads them into a :class:`Body`. Default: ``earth_jgm2`` (mu = 398600.4418 km^3/s^2,
Re = 6378.137 km, J2 = 1.082626925638815e-3, JGM-2 as in Ginn 2006, Sec. 3.4).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from importlib import resources
from pathlib import Path

import yaml

DEFAULT_BODY = "earth_jgm2"
BODY_KEYS = {"name", "mu_km3_s2", "re_km", "j2"}


class ConfigError(ValueError):
    """A configuration or problem file is malformed; the message names the field."""


@dataclass(frozen=True)
class Body:
    """A central body with a J2 zonal term. Units: km^3/s^2, km, dimensionless."""

    name: str
    mu: float
    re: float
    j2: float

    def with_j2(self, j2: float) -> "Body":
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


def body_from_mapping(data: dict, where: str = "body") -> Body:
    """Build a Body from ``{mu_km3_s2, re_km, j2[, name]}``, naming any bad field."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping with mu_km3_s2, re_km, j2, got {type(data).__name__}")
    out = {}
    for key, lo in (("mu_km3_s2", 0.0), ("re_km", 0.0), ("j2", None)):
        if key not in data:
            raise ConfigError(f"{where}.{key}: missing")
        val = data[key]
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise ConfigError(f"{where}.{key}: expected a number, got {val!r}")
        if lo is not None and not val > lo:
            raise ConfigError(f"{where}.{key}: expected > {lo:g}, got {val!r}")
        out[key] = float(val)
    unknown = set(data) - BODY_KEYS
    if unknown:
        raise ConfigError(f"{where}.{sorted(unknown)[0]}: unknown field (allowed: name, mu_km3_s2, re_km, j2)")
    return Body(name=str(data.get("name", "inline")), mu=out["mu_km3_s2"], re=out["re_km"], j2=out["j2"])


@lru_cache(maxsize=None)
def load_body(name: str = DEFAULT_BODY) -> Body:
    """Load a shipped body config by name (e.g. ``earth_jgm2``) or from a YAML path."""
    path = Path(name)
    if not path.suffix:
        path = configs_dir() / f"{name}.yaml"
    if not path.is_file():
        avail = sorted(p.stem for p in configs_dir().glob("*.yaml") if _is_body(p))
        raise ConfigError(f"body: unknown config {name!r} (available: {', '.join(avail)})")
    with open(path) as fh:
        data = yaml.safe_load(fh)
    return body_from_mapping(data, where=f"body[{path.name}]")


def _is_body(path: Path) -> bool:
    try:
        with open(path) as fh:
            return "mu_km3_s2" in (yaml.safe_load(fh) or {})
    except Exception:
        return False


def earth() -> Body:
    """The default body (``earth_jgm2``)."""
    return load_body(DEFAULT_BODY)
