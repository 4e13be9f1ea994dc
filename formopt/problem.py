"""YAML design problems -> plain dataclasses, with errors that name the field.

Schema (the keys are a contract: add, don't rename). Units are in the field names.

    name: ginn_example1                 # required, string
    description: ...                    # optional
    body: earth_jgm2                    # config name (configs/<name>.yaml) or
                                        # {mu_km3_s2, re_km, j2}; default earth_jgm2
    chief:                              # exactly one of eci / elements (osculating, at epoch)
      eci: {r_km: [3], v_kms: [3]}
      elements: {a_km, e, i_deg, raan_deg, argp_deg, f_deg}   # or E_deg / M_deg for f_deg;
                                        # rp_km (periapsis radius) instead of a_km: a = rp/(1-e)
    deputies:                           # list, >= 1
      - name: deputy1                   # exactly one of:
        eci:  {r_km: [3], v_kms: [3]}
        lvlh: {r_km: [3], v_kms: [3]}   # chief LVLH (x radial, y along-track, z normal)
        hcw_geometry: {A_km, alpha_deg, B_km, beta_deg, x_off_km: 0, y_off_km: 0}  # Ginn Eq. 4.15 at t = 0
        projected_circular: {rho_km, alpha_deg}     # B = 2A, beta = alpha, A = rho/2 (Ginn Example 3)
        general_circular: {rho_km, alpha_deg}       # A = rho/2, B = sqrt(3) rho/2
        th_geometry: {rho0_km, rho1, rho2, rho3, alpha_deg, beta_deg}  # Sengupta Eq. 21 at the chief's f
        th_state: {rho0_km, state: [6]}             # nondimensional TH state (Sengupta Eq. 10-11)
        offset: {dr_km: [3], dv_mps: [3]}           # optional, with any form: an injection error added
                                                    # to the LVLH state at the epoch (each default 0)
    frame_rate: exact                   # LVLH frame rate for ECI <-> LVLH: exact | ginn
    propagate: {model: truth, orbits: 5, samples: 200}   # samples per chief orbit

Sections read by later stages are kept as plain mappings here (``correct``, ``design``, ``report``)
and validated by the stage that uses them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
from .constants import (DEFAULT_BODY, MAX_DEPUTIES, MAX_ORBITS, MAX_SAMPLES_PER_ORBIT, MAX_SAMPLES_TOTAL, Body, ConfigError,
                        body_from_mapping, load_body)
from .elements import Chief, Elements, f_from_E, f_from_M
from .frames import RATES, eci_to_lvlh, lvlh_to_eci
from .io import load_yaml, one_line, short
from .models import MODEL_NAMES

TOP_KEYS = {"name", "description", "body", "chief", "deputies", "frame_rate", "propagate", "correct", "design", "report"}
PROPAGATE_DEFAULTS = {"model": "truth", "orbits": 5.0, "samples": 200}


class ProblemError(ConfigError):
    """One or more problems in a problem file; ``errors`` lists them all, str() gives the first."""

    def __init__(self, errors: list[str]):
        self.errors = [one_line(e) for e in errors]
        msg = self.errors[0] + (f" (and {len(self.errors) - 1} more)" if len(self.errors) > 1 else "")
        super().__init__(msg)


@dataclass
class Deputy:
    """A deputy at the epoch: its state in the frame it was given in, and in LVLH."""

    name: str
    frame: str  # how it was given: one of DEPUTY_FORMS (r_km, v_kms: ECI for "eci", else LVLH)
    r_km: np.ndarray
    v_kms: np.ndarray
    lvlh: np.ndarray  # (6,) deputy state in the chief LVLH frame at epoch (km, km/s)
    rho0_km: Optional[float] = None  # TH scale when given by th_geometry / th_state (Sengupta Eq. 9-10)
    th_params: Optional[tuple] = None  # (rho1, rho2, rho3, alpha, beta) [-, rad] when given by th_geometry

    def eci(self, chief: Chief, rate: str = "exact") -> tuple[np.ndarray, np.ndarray]:
        """The deputy's ECI state (r km, v km/s) at the epoch about ``chief``; an LVLH state is
        mapped with the frame rate ``rate`` (``exact`` or ``ginn``), an ECI one returned as given."""
        if self.frame == "eci":
            return self.r_km.copy(), self.v_kms.copy()
        return lvlh_to_eci(chief.r, chief.v, self.lvlh, chief.body, rate)


@dataclass
class PropagateSpec:
    """The ``propagate:`` section: the model, the span in chief orbits and the samples per orbit."""

    model: str = "truth"
    orbits: float = 5.0
    samples: int = 200  # per chief orbit


@dataclass
class Problem:
    """A parsed, validated problem file (``load_problem`` / ``problem_from_mapping``): the body, the
    chief, the deputies (LVLH at the epoch), the frame rate, the ``propagate:`` defaults, the other
    sections as raw mappings (``sections``), the source path and the raw mapping."""

    name: str
    body: Body
    chief: Chief
    deputies: list[Deputy]
    frame_rate: str = "exact"
    propagate: PropagateSpec = field(default_factory=PropagateSpec)
    description: str = ""
    sections: dict = field(default_factory=dict)  # correct / design / report, raw
    source: Optional[Path] = None
    raw: dict = field(default_factory=dict)

    def deputy(self, name: str) -> Deputy:
        """The deputy called ``name`` (KeyError if there is none)."""
        for d in self.deputies:
            if d.name == name:
                return d
        raise KeyError(name)


# --------------------------------------------------------------------------- validation helpers
def finite_float(v: Any) -> Optional[float]:
    """float(v) for a finite int/float (not bool), else None (NaN, inf, ints past float range)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        return None
    try:
        f = float(v)
    except (OverflowError, ValueError):
        return None
    return f if np.isfinite(f) else None


class Collector:
    """Collects validation errors, each starting with its field path (``deputies[1].lvlh.r_km:
    expected 3 numbers, got 2``); the one collector of the problem file and the design section."""

    def __init__(self):
        self.errors: list[str] = []

    def add(self, path: str, msg: str) -> None:
        """Record the error ``path: msg`` (one line)."""
        self.errors.append(one_line(f"{path}: {msg}"))

    def number(self, d: dict, key: str, path: str, *, lo=None, hi=None, lo_open=False, hi_open=False,
               default=None, required=True) -> Optional[float]:
        """``d[key]`` as a finite float within [lo, hi] (bounds open with lo_open / hi_open);
        ``default`` when absent (an error if required and there is no default); None after an error."""
        if key not in d:
            if required and default is None:
                self.add(f"{path}.{key}", "missing")
            return default
        v = d[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.add(f"{path}.{key}", f"expected a number, got {short(v)}")
            return None
        v = finite_float(v)
        if v is None:
            self.add(f"{path}.{key}", f"expected a finite number, got {short(d[key])}")
            return None
        if lo is not None and (v < lo or (lo_open and v == lo)):
            self.add(f"{path}.{key}", f"expected {'>' if lo_open else '>='} {lo:g}, got {v:g}")
            return None
        if hi is not None and (v > hi or (hi_open and v == hi)):
            self.add(f"{path}.{key}", f"expected {'<' if hi_open else '<='} {hi:g}, got {v:g}")
            return None
        return v

    def vector(self, d: dict, key: str, path: str, n: int = 3) -> Optional[np.ndarray]:
        """``d[key]`` as an array of ``n`` finite floats; None after an error (missing, wrong length,
        not numbers; the bad component's index in the path)."""
        if key not in d:
            self.add(f"{path}.{key}", "missing")
            return None
        v = d[key]
        if not isinstance(v, (list, tuple)):
            self.add(f"{path}.{key}", f"expected {n} numbers, got {short(v)}")
            return None
        if len(v) != n:
            self.add(f"{path}.{key}", f"expected {n} numbers, got {len(v)}")
            return None
        if any(isinstance(a, bool) or not isinstance(a, (int, float)) for a in v):
            self.add(f"{path}.{key}", f"expected {n} numbers, got {short(v)}")
            return None
        vals = [finite_float(a) for a in v]
        if None in vals:
            k = vals.index(None)
            self.add(f"{path}.{key}[{k}]", f"expected a finite number, got {short(v[k])}")
            return None
        return np.array(vals, float)

    def one_of(self, value: Any, path: str, options, what: str = "value") -> bool:
        """True if ``value`` is one of ``options``; else an error naming them (hashable-safe)."""
        try:
            ok = isinstance(value, str) and value in options
        except TypeError:
            ok = False
        if not ok:
            self.add(path, f"unknown {what} {short(value)} (known: {', '.join(options)})")
        return ok

    def mapping(self, d: Any, path: str) -> Optional[dict]:
        """``d`` if it is a mapping, else None after an error."""
        if not isinstance(d, dict):
            self.add(path, f"expected a mapping, got {type(d).__name__}")
            return None
        return d

    def unknown(self, d: dict, allowed: set, path: str) -> None:
        """An error for every key of ``d`` not in ``allowed`` (the message lists the allowed ones)."""
        for k in d:
            if k not in allowed:
                self.add(f"{path}.{k}" if path else str(k), f"unknown field (allowed: {', '.join(sorted(allowed))})")


def state_block(c: Collector, d: Any, path: str) -> Optional[tuple[np.ndarray, np.ndarray]]:
    """A ``{r_km: [3], v_kms: [3]}`` block as (r km, v km/s) arrays; None after an error in ``c``."""
    d = c.mapping(d, path)
    if d is None:
        return None
    c.unknown(d, {"r_km", "v_kms"}, path)
    r = c.vector(d, "r_km", path)
    v = c.vector(d, "v_kms", path)
    if r is None or v is None:
        return None
    return r, v


DEPUTY_FORMS = ("eci", "lvlh", "hcw_geometry", "projected_circular", "general_circular", "th_geometry", "th_state")


def _geometry_block(c: Collector, form: str, d: Any, path: str, chief: Optional[Chief]):
    """Deputy given by relative-orbit geometry -> LVLH (r, v) at the epoch."""
    from .corrections.hcw import HCWGeometry, general_circular, hcw_ics, projected_circular
    from .corrections.th import th_periodic_state
    from .frames import th_to_lvlh

    d = c.mapping(d, path)
    if d is None or chief is None:
        return None
    n = chief.n
    if form == "hcw_geometry":
        c.unknown(d, {"A_km", "alpha_deg", "B_km", "beta_deg", "x_off_km", "y_off_km"}, path)
        vals = [c.number(d, k, path, lo=0.0 if k.endswith("_km") and k[0] in "AB" else None)
                for k in ("A_km", "alpha_deg", "B_km", "beta_deg")]
        xo = c.number(d, "x_off_km", path, default=0.0, required=False)
        yo = c.number(d, "y_off_km", path, default=0.0, required=False)
        if None in vals or xo is None or yo is None:
            return None
        x = hcw_ics(HCWGeometry(vals[0], np.radians(vals[1]), vals[2], np.radians(vals[3]), xo, yo), n)
    elif form in ("projected_circular", "general_circular"):
        c.unknown(d, {"rho_km", "alpha_deg"}, path)
        rho = c.number(d, "rho_km", path, lo=0.0)
        al = c.number(d, "alpha_deg", path, default=0.0, required=False)
        if rho is None or al is None:
            return None
        x = (projected_circular if form == "projected_circular" else general_circular)(rho, np.radians(al), n)
    else:
        el = chief.elements
        keys = {"rho0_km", "rho1", "rho2", "rho3", "alpha_deg", "beta_deg"} if form == "th_geometry" else {"rho0_km", "state"}
        c.unknown(d, keys, path)
        rho0 = c.number(d, "rho0_km", path, lo=0.0, lo_open=True)
        if form == "th_geometry":
            vals = [c.number(d, k, path, default=0.0, required=False) for k in ("rho1", "rho2", "rho3", "alpha_deg", "beta_deg")]
            if rho0 is None or None in vals:
                return None
            s_th = th_periodic_state((vals[0], vals[1], vals[2], np.radians(vals[3]), np.radians(vals[4])), el.f, el.e)
        else:
            s_th = c.vector(d, "state", path, 6)
            if rho0 is None or s_th is None:
                return None
        x = th_to_lvlh(s_th, el.f, el.e, chief.n, rho0)
    return x[:3], x[3:]


def _parse_body(c: Collector, raw: Any) -> Optional[Body]:
    if raw is None:
        return load_body(DEFAULT_BODY)
    try:
        if isinstance(raw, str):
            return load_body(raw)
        return body_from_mapping(raw, "body")
    except ConfigError as exc:
        c.errors.append(str(exc))
        return None


def _parse_chief(c: Collector, raw: Any, body: Optional[Body]) -> Optional[Chief]:
    d = c.mapping(raw, "chief")
    if d is None:
        return None
    c.unknown(d, {"eci", "elements"}, "chief")
    if ("eci" in d) == ("elements" in d):
        c.add("chief", "give exactly one of eci or elements")
        return None
    chief = None
    if "eci" in d:
        rv = state_block(c, d["eci"], "chief.eci")
        if rv is None or body is None:
            return None
        r, v = rv
        if np.linalg.norm(r) <= body.re:
            c.add("chief.eci.r_km", f"|r| = {np.linalg.norm(r):.6g} km is at or below the body surface (re = {body.re:g} km)")
            return None
        if np.linalg.norm(np.cross(r, v)) <= 1e-12 * np.linalg.norm(r) * max(np.linalg.norm(v), 1e-300):
            c.add("chief.eci", "rectilinear orbit (v = 0 or parallel to r): no orbital plane")
            return None
        chief = _chief_or_error(c, "chief.eci", lambda: Chief.from_eci(body, r, v))
        if chief is None:
            return None
    else:
        p = "chief.elements"
        el = c.mapping(d["elements"], p)
        if el is None:
            return None
        anomalies = [k for k in ("f_deg", "E_deg", "M_deg") if k in el]
        c.unknown(el, {"a_km", "rp_km", "e", "i_deg", "raan_deg", "argp_deg", "f_deg", "E_deg", "M_deg"}, p)
        if ("a_km" in el) == ("rp_km" in el):
            c.add(p, "give exactly one of a_km or rp_km")
            return None
        size = "a_km" if "a_km" in el else "rp_km"
        a = c.number(el, size, p, lo=0.0, lo_open=True)
        e = c.number(el, "e", p, lo=0.0, hi=1.0, hi_open=True)
        if size == "rp_km" and a is not None and e is not None:
            a = a / (1.0 - e)  # periapsis radius -> semi-major axis (Sengupta's sweeps keep r_p fixed)
        i = c.number(el, "i_deg", p, lo=0.0, hi=180.0)
        raan = c.number(el, "raan_deg", p, default=0.0, required=False)
        argp = c.number(el, "argp_deg", p, default=0.0, required=False)
        if len(anomalies) != 1:
            c.add(p, "give exactly one anomaly: f_deg, E_deg or M_deg")
            return None
        anom = c.number(el, anomalies[0], p)
        if None in (a, e, i, raan, argp, anom) or body is None:
            return None
        ang = np.radians(anom)
        chief = _chief_or_error(c, p, lambda: Chief.from_elements(body, Elements(
            a, e, np.radians(i), np.radians(raan), np.radians(argp),
            {"f_deg": lambda: ang, "E_deg": lambda: f_from_E(ang, e), "M_deg": lambda: f_from_M(ang, e)}[anomalies[0]]())))
        if chief is None:
            return None
    try:
        chief.validate("chief.eci" if "eci" in d else "chief.elements")
    except ConfigError as exc:
        c.errors.append(one_line(exc))
        return None
    except (ValueError, ArithmeticError) as exc:
        c.add("chief", f"not a usable orbit ({one_line(exc, 80)})")
        return None
    if not (np.all(np.isfinite(chief.r)) and np.all(np.isfinite(chief.v)) and np.isfinite(chief.period) and chief.period > 0):
        c.add("chief", "not a usable orbit (non-finite state or period: a value too large?)")
        return None
    return chief


def _chief_or_error(c: Collector, path: str, make) -> Optional[Chief]:
    """``make()`` or an error naming ``path`` (degenerate orbits raise in the element conversions)."""
    try:
        with np.errstate(all="raise"):
            return make()
    except ConfigError as exc:
        c.errors.append(one_line(exc))
    except (ValueError, ArithmeticError) as exc:
        c.add(path, f"not a usable orbit ({one_line(exc, 80) or type(exc).__name__})")
    return None


def _parse_deputies(c: Collector, raw: Any, chief: Optional[Chief], rate: str) -> list[Deputy]:
    if not isinstance(raw, list) or not raw:
        c.add("deputies", "expected a non-empty list of deputies")
        return []
    if len(raw) > MAX_DEPUTIES:
        c.add("deputies", f"{len(raw)} deputies: at most {MAX_DEPUTIES} (MAX_DEPUTIES)")
        return []
    out: list[Deputy] = []
    names = set()
    for k, item in enumerate(raw):
        p = f"deputies[{k}]"
        d = c.mapping(item, p)
        if d is None:
            continue
        c.unknown(d, {"name", "offset"} | set(DEPUTY_FORMS), p)
        name = d.get("name", f"deputy{k + 1}")
        if not isinstance(name, str) or not name.strip():
            c.add(f"{p}.name", f"expected a non-empty string, got {short(name)}")
            continue
        if name in names:
            c.add(f"{p}.name", f"duplicate deputy name {name!r}")
        names.add(name)
        frames = [f for f in DEPUTY_FORMS if f in d]
        if len(frames) != 1:
            c.add(p, f"give exactly one of {', '.join(DEPUTY_FORMS)}")
            continue
        try:
            with np.errstate(all="raise"):
                rv = _deputy_state(c, frames[0], d[frames[0]], p, chief, rate)
        except (ValueError, ArithmeticError) as exc:
            c.add(f"{p}.{frames[0]}", f"cannot convert to LVLH ({one_line(exc, 80) or type(exc).__name__})")
            continue
        off = _parse_offset(c, d["offset"], f"{p}.offset") if "offset" in d else None
        if rv is None or ("offset" in d and off is None):
            continue
        r, v, x, rd = rv
        if off is not None:
            x, r, v, rd = _apply_offset(frames[0], x, off, chief, rate)
        if not np.all(np.isfinite(x)):
            c.add(f"{p}.{frames[0]}", "the LVLH state is not finite (values too large?)")
            continue
        if rd <= chief.body.re:
            c.add(f"{p}.{frames[0]}.r_km", f"deputy is below the body surface (|r| = {rd:.3f} km)")
            continue
        rho0 = d[frames[0]].get("rho0_km") if frames[0].startswith("th_") else None
        thp = None
        if frames[0] == "th_geometry":
            g = d[frames[0]]
            thp = (float(g.get("rho1", 0.0)), float(g.get("rho2", 0.0)), float(g.get("rho3", 0.0)),
                   float(np.radians(g.get("alpha_deg", 0.0))), float(np.radians(g.get("beta_deg", 0.0))))
        out.append(Deputy(name=name, frame=frames[0], r_km=r, v_kms=v, lvlh=x, rho0_km=rho0, th_params=thp))
    return out


def _deputy_state(c: Collector, form: str, block: Any, p: str, chief: Optional[Chief], rate: str):
    """(r, v as given, LVLH state, |r| in ECI) of one deputy, or None after an error."""
    if form in ("eci", "lvlh"):
        rv = state_block(c, block, f"{p}.{form}")
    else:
        rv = _geometry_block(c, form, block, f"{p}.{form}", chief)
    if rv is None or chief is None:
        return None
    r, v = rv
    if form == "eci":
        x = eci_to_lvlh(chief.r, chief.v, r, v, chief.body, rate)
        rd = np.linalg.norm(r)
    else:
        x = np.concatenate([r, v])
        rd = np.linalg.norm(lvlh_to_eci(chief.r, chief.v, x, chief.body, rate)[0])
        r, v = x[:3], x[3:]
    return r, v, x, rd


def _parse_offset(c: Collector, raw: Any, path: str) -> Optional[np.ndarray]:
    """``offset: {dr_km: [3], dv_mps: [3]}`` -> the LVLH offset (6,) in km, km/s (each part default 0)."""
    d = c.mapping(raw, path)
    if d is None:
        return None
    c.unknown(d, {"dr_km", "dv_mps"}, path)
    if not d:
        c.add(path, "give dr_km and/or dv_mps")
        return None
    dr = c.vector(d, "dr_km", path) if "dr_km" in d else np.zeros(3)
    dv = c.vector(d, "dv_mps", path) if "dv_mps" in d else np.zeros(3)
    if dr is None or dv is None:
        return None
    return offset_state(dr, dv)


def offset_state(dr_km, dv_mps) -> np.ndarray:
    """The LVLH state offset (6,) [km, km/s] of a position offset [km] and a velocity offset [m/s]."""
    return np.concatenate([np.asarray(dr_km, float), 1e-3 * np.asarray(dv_mps, float)])


def _apply_offset(form: str, x: np.ndarray, off: np.ndarray, chief: Chief, rate: str):
    """The deputy's LVLH state plus the offset; (LVLH, r, v in the deputy's frame, |r| in ECI)."""
    x = x + off
    r_eci, v_eci = lvlh_to_eci(chief.r, chief.v, x, chief.body, rate)
    if form == "eci":
        return x, r_eci, v_eci, float(np.linalg.norm(r_eci))
    return x, x[:3].copy(), x[3:].copy(), float(np.linalg.norm(r_eci))


def _parse_propagate(c: Collector, raw: Any) -> PropagateSpec:
    if raw is None:
        return PropagateSpec()
    d = c.mapping(raw, "propagate")
    if d is None:
        return PropagateSpec()
    c.unknown(d, {"model", "orbits", "samples"}, "propagate")
    model = d.get("model", PROPAGATE_DEFAULTS["model"])
    if not c.one_of(model, "propagate.model", MODEL_NAMES, "model"):
        model = "truth"
    orbits = c.number(d, "orbits", "propagate", lo=0.0, lo_open=True, hi=MAX_ORBITS, default=PROPAGATE_DEFAULTS["orbits"],
                      required=False)
    samples = d.get("samples", PROPAGATE_DEFAULTS["samples"])
    if isinstance(samples, bool) or not isinstance(samples, int) or not 4 <= samples <= MAX_SAMPLES_PER_ORBIT:
        c.add("propagate.samples", f"expected an integer in [4, {MAX_SAMPLES_PER_ORBIT}] (samples per orbit; "
                                   f"MAX_SAMPLES_PER_ORBIT), got {short(samples)}")
        samples = PROPAGATE_DEFAULTS["samples"]
    elif orbits is not None and orbits * samples > MAX_SAMPLES_TOTAL:
        c.add("propagate", f"orbits x samples = {orbits * samples:.6g} samples: at most {MAX_SAMPLES_TOTAL} (MAX_SAMPLES_TOTAL)")
    return PropagateSpec(model=model, orbits=orbits or PROPAGATE_DEFAULTS["orbits"], samples=samples)


def problem_from_mapping(raw: Any, source: Optional[Path] = None) -> Problem:
    """Validate a parsed YAML mapping; raise :class:`ProblemError` listing every error found."""
    c = Collector()
    if not isinstance(raw, dict):
        raise ProblemError([f"(top level): expected a mapping of problem fields, got {type(raw).__name__}"])
    c.unknown(raw, TOP_KEYS, "")
    name = raw.get("name")
    if not isinstance(name, str) or not name:
        c.add("name", "missing" if name is None else f"expected a non-empty string, got {short(name)}")
    rate = raw.get("frame_rate", "exact")
    if not c.one_of(rate, "frame_rate", tuple(RATES), "frame rate"):
        rate = "exact"
    body = _parse_body(c, raw.get("body"))
    chief = _parse_chief(c, raw["chief"], body) if "chief" in raw else None
    if "chief" not in raw:
        c.add("chief", "missing")
    deputies = _parse_deputies(c, raw.get("deputies"), chief, rate)
    prop = _parse_propagate(c, raw.get("propagate"))
    if "description" in raw and not isinstance(raw["description"], str):
        c.add("description", f"expected a string, got {type(raw['description']).__name__}")
    for key in ("correct", "design", "report"):
        if key in raw and not isinstance(raw[key], dict):
            c.add(key, f"expected a mapping, got {type(raw[key]).__name__}")
    if c.errors:
        raise ProblemError(c.errors)
    return Problem(
        name=name, body=body, chief=chief, deputies=deputies, frame_rate=rate, propagate=prop,
        description=str(raw.get("description", "")), sections={k: raw[k] for k in ("correct", "design", "report") if k in raw},
        source=source, raw=raw,
    )


def load_problem(path: str | Path) -> Problem:
    """Read (:func:`formopt.io.load_yaml`: bounded, duplicate keys refused) and validate a YAML problem file."""
    try:
        raw = load_yaml(path, "problem file")
    except ConfigError as exc:
        raise ProblemError([str(exc)]) from None
    return problem_from_mapping(raw, Path(path))


def resolved_mapping(problem: Problem, design: Optional[dict] = None) -> dict:
    """The problem with every default filled in, as plain YAML-ready data (``formopt show``).

    The chief is given both ways (ECI and osculating elements), each deputy in LVLH at the
    epoch with the form it was given in, the body with its constants; ``design``: the resolved
    design section (:func:`formopt.design.resolved_design`), given by the caller (this module
    sits below formopt.design and does not import it).
    """
    el = problem.chief.elements
    out = {
        "name": problem.name,
        "description": " ".join(problem.description.split()),
        "body": {"name": problem.body.name, "mu_km3_s2": problem.body.mu, "re_km": problem.body.re, "j2": problem.body.j2},
        "chief": {
            "eci": {"r_km": problem.chief.r.tolist(), "v_kms": problem.chief.v.tolist()},
            "elements": {"a_km": el.a, "e": el.e, "i_deg": float(np.degrees(el.i)), "raan_deg": float(np.degrees(el.raan)),
                         "argp_deg": float(np.degrees(el.argp)), "f_deg": float(np.degrees(el.f))},
            "period_s": problem.chief.period,
        },
        "deputies": [{"name": d.name, "given_as": d.frame, "lvlh": {"r_km": d.lvlh[:3].tolist(), "v_kms": d.lvlh[3:].tolist()},
                      **({"rho0_km": d.rho0_km} if d.rho0_km else {})} for d in problem.deputies],
        "frame_rate": problem.frame_rate,
        "propagate": {"model": problem.propagate.model, "orbits": problem.propagate.orbits, "samples": problem.propagate.samples},
    }
    for key in ("correct", "report"):
        if key in problem.sections:
            out[key] = problem.sections[key]
    if design is not None:
        out["design"] = design
    return plain_data(out)


def plain_data(obj):
    """Plain YAML data: numpy arrays and scalars as lists and Python numbers, tuples as lists."""
    if isinstance(obj, dict):
        return {str(k): plain_data(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain_data(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float):
        return float(obj)
    return obj
