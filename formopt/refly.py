"""A solve result flown again in truth from the result alone (``formopt verify RESULT.json``).

:func:`verify_result` reads a ``formopt solve`` or ``formopt compare`` result.json (the same
document; compare adds ``comparison``), rebuilds the body from ``body_constants`` and the chief from its ECI state at the
epoch (``chief.r_eci_km``, ``chief.v_eci_kms``: repr precision, the same Chief bit for bit), and
flies every deputy's optimized design with the very code of the solve's truth check
(:mod:`formopt.design.truth`):

- shooting: ``designed_lvlh`` propagated in truth over ``verify_orbits`` (or ``orbits``), drift
  and (Keplerian designs: the stored residual has it) the closure |r(H) - r(0)|;
- keeping / reconfiguration: ``initial_lvlh`` with its impulses over the horizon and the drift
  window after the last impulse, the problem type's requirement judged as in the solve
  (``check_flight``: reconfiguration against ``target_lvlh``; box keeping against the nominal
  curve of ``reference_lvlh`` (long keeping, formopt.design.references.reference_curve_from_document:
  its rate and curve parameters) or else the coasting state ``analytical.reference_lvlh``, with
  the deputy's own ``tolerance_km`` (the per-axis box the design used; a size fraction made km)
  and the passive-safety bound ``requirement.min_rn_separation_km`` (or
  ``design.safety.min_rn_separation_km``) when the solve judged one).

Each deterministic figure of the truth block (drift, the numeric requirement residuals and their
per-axis entries, the final LVLH state, the integration-error estimate, the flown distances
min_rn_separation_km / min_separation_km, the box errors per axis and per orbit; a nominal
reference: its stored samples against the rebuilt curve; several deputies: the minimum
separation) is reported stored vs recomputed with its relative difference |a - b| / max(|a|, |b|)
(vectors: the norm of the difference over the larger norm; 0 when both are 0). The result agrees
when every difference is <= ``rtol`` (1e-6) and the verdict is the same. A document that is not
a solve result, or lacks what re-flying needs, raises :class:`ResultFileError` naming the field
(the CLI's exit 2).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Optional

import numpy as np

from .constants import Body, ConfigError, body_from_mapping
from .elements import Chief
from .frames import RATES

RTOL = 1e-6
IMPULSIVE = ("keeping", "reconfiguration")


class ResultFileError(ConfigError):
    """A file that is not a re-flyable solve result; the message names the field."""


@dataclass
class Figure:
    """One truth figure: stored, recomputed, relative difference (None when not comparable)."""

    name: str
    stored: Any
    recomputed: Any
    rel_diff: Optional[float]

    def agrees(self, rtol: float) -> bool:
        """True when the relative difference is known and at most ``rtol``."""
        return self.rel_diff is not None and self.rel_diff <= rtol

    def to_dict(self) -> dict:
        """``{stored, recomputed, rel_diff}`` (the figure's entry in verify.json; an array of more
        than ``LONG`` numbers, e.g. a 90-day reference curve, is written as {n, norm})."""
        return {"stored": _compact(self.stored), "recomputed": _compact(self.recomputed), "rel_diff": self.rel_diff}


LONG = 24


def _compact(v):
    """``v``, or {n: its size, norm: its 2-norm} for a numeric array of more than LONG numbers."""
    if not isinstance(v, (list, tuple)):
        return v
    try:
        x = np.asarray(v, float)
    except (TypeError, ValueError):
        return v
    return {"n": int(x.size), "norm": float(np.linalg.norm(x))} if x.size > LONG else v


@dataclass
class DeputyVerification:
    """One deputy flown again: its figures (:class:`Figure`), the truth check's verdict stored and
    recomputed, and the one-line errors of a flight that failed now (``error``) or in the solve
    (``stored_error``)."""

    name: str
    kind: str                               # "shooting" | "flight"
    figures: list = field(default_factory=list)   # [Figure]
    passed_stored: Optional[bool] = None
    passed_recomputed: Optional[bool] = None
    error: Optional[str] = None             # the flight failed now (one line)
    stored_error: Optional[str] = None      # the solve's truth flight had failed (its reason)

    def agrees(self, rtol: float) -> bool:
        """Every figure within ``rtol`` and the same verdict; a failed flight agrees only with a
        stored failed flight."""
        if self.error is not None or self.stored_error is not None:   # a failed flight reproduces as a failed flight
            return self.error is not None and self.stored_error is not None
        return all(f.agrees(rtol) for f in self.figures) and self.passed_stored == self.passed_recomputed

    def to_dict(self, rtol: float) -> dict:
        """The deputy's entry in verify.json (``agree`` judged at ``rtol``)."""
        return {"name": self.name, "kind": self.kind, "agree": self.agrees(rtol), "error": self.error,
                "stored_error": self.stored_error,
                "passed": {"stored": self.passed_stored, "recomputed": self.passed_recomputed},
                "figures": {f.name: f.to_dict() for f in self.figures}}


@dataclass
class VerifyResult:
    """What :func:`verify_result` returns; ``to_dict()`` is verify.json."""

    problem: str
    type: str
    source: Optional[str]
    orbits: Optional[float]
    rtol: float
    deputies: list = field(default_factory=list)     # [DeputyVerification]
    figures: list = field(default_factory=list)      # whole-document figures (min separation)

    @property
    def agree(self) -> bool:
        """Every deputy and every whole-document figure agrees at ``rtol`` (``formopt verify`` exits 0)."""
        return all(d.agrees(self.rtol) for d in self.deputies) and all(f.agrees(self.rtol) for f in self.figures)

    @property
    def max_rel_diff(self) -> Optional[float]:
        """The largest relative difference of all comparable figures (None if there is none)."""
        v = [f.rel_diff for d in self.deputies for f in d.figures if f.rel_diff is not None]
        v += [f.rel_diff for f in self.figures if f.rel_diff is not None]
        return max(v) if v else None

    def to_dict(self) -> dict:
        """verify.json: the run's settings, ``agree``, ``max_rel_diff`` and every figure."""
        from .design.results import SCHEMA_VERSION

        return {"schema_version": SCHEMA_VERSION, "command": "verify", "problem": self.problem, "type": self.type,
                "source": self.source, "orbits": self.orbits, "rtol": self.rtol, "agree": self.agree,
                "max_rel_diff": self.max_rel_diff, "deputies": [d.to_dict(self.rtol) for d in self.deputies],
                "figures": {f.name: f.to_dict() for f in self.figures}}


# --------------------------------------------------------------------------- comparison
def rel_diff(a, b) -> Optional[float]:
    """|a - b| / max(|a|, |b|) (vectors: norms); 0 when both are 0; None when either is missing
    or not finite, or the shapes differ."""
    if a is None or b is None:
        return None
    try:
        x, y = np.asarray(a, float), np.asarray(b, float)
    except (TypeError, ValueError):
        return None
    if x.shape != y.shape or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return None
    scale = max(float(np.linalg.norm(x)), float(np.linalg.norm(y)))
    d = float(np.linalg.norm(x - y))
    return 0.0 if d == 0.0 else d / scale


# --------------------------------------------------------------------------- reading the document
def _field(d: Any, key: str, path: str):
    if not isinstance(d, dict) or key not in d:
        raise ResultFileError(f"{path}.{key}: missing" if path else f"{key}: missing")
    return d[key]


def _vector(d: Any, key: str, path: str, n: int) -> np.ndarray:
    v = _field(d, key, path)
    try:
        x = np.asarray(v, float)
    except (TypeError, ValueError):
        x = None
    if x is None or x.shape != (n,) or not np.all(np.isfinite(x)):
        raise ResultFileError(f"{path}.{key}: expected {n} finite numbers")
    return x


def _number(d: Any, key: str, path: str) -> float:
    v = _field(d, key, path)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ResultFileError(f"{path}.{key}: expected a finite number, got {v!r}"[:120])
    return float(v)


def load_document(doc_or_path) -> tuple[dict, Optional[str]]:
    """(the solve document, its file or None): a path is read as JSON. A compare document is a
    solve document (plus ``comparison``); one of schema_version 1 wrapped it under ``result``,
    still read."""
    source = None
    if isinstance(doc_or_path, (str, Path)):
        source = str(doc_or_path)
        try:
            text = Path(doc_or_path).read_text()
        except OSError as exc:
            raise ResultFileError(f"{source}: cannot read ({exc.strerror or exc})") from None
        try:
            doc = json.loads(text)
        except ValueError as exc:
            raise ResultFileError(f"{source}: not JSON ({exc})") from None
    elif hasattr(doc_or_path, "to_dict"):
        doc = doc_or_path.to_dict()
    else:
        doc = doc_or_path
    if not isinstance(doc, dict):
        raise ResultFileError("result: expected a JSON object (a formopt solve result.json)")
    if "result" in doc and "columns" in doc:        # formopt compare
        doc = doc["result"]
        if not isinstance(doc, dict):
            raise ResultFileError("result: expected the solve document")
    return doc, source


def body_from_document(doc: dict) -> Body:
    """The body from ``body_constants`` (inline bodies too)."""
    bc = _field(doc, "body_constants", "")
    try:
        return body_from_mapping(bc, "body_constants")
    except ConfigError as exc:
        raise ResultFileError(str(exc)) from None


def chief_from_document(doc: dict) -> tuple[Chief, str]:
    """(chief, LVLH frame rate) rebuilt from the document alone."""
    from .design.registry import TYPES

    t = _field(doc, "type", "")
    if t not in TYPES:
        raise ResultFileError(f"type: expected a solve result of type {', '.join(TYPES)}, got {t!r}"[:160])
    body = body_from_document(doc)
    ch = _field(doc, "chief", "")
    r, v = _vector(ch, "r_eci_km", "chief", 3), _vector(ch, "v_eci_kms", "chief", 3)
    rate = _field(doc, "frame_rate", "")
    if rate not in RATES:
        raise ResultFileError(f"frame_rate: expected one of {', '.join(RATES)}, got {rate!r}"[:120])
    chief = Chief.from_eci(body, r, v)
    try:
        chief.validate("chief")
    except ConfigError as exc:
        raise ResultFileError(str(exc)) from None
    return chief, rate


def _impulses(dep: dict, path: str) -> list:
    imps = _field(dep, "impulses", path)
    if not isinstance(imps, list):
        raise ResultFileError(f"{path}.impulses: expected a list")
    out = []
    for k, i in enumerate(imps):
        q = f"{path}.impulses[{k}]"
        out.append((_number(i, "t_s", q), 1e-3 * _vector(i, "dv_mps", q, 3)))
    return out


# --------------------------------------------------------------------------- flying
AXES = ("radial", "along_track", "cross_track")


def _tolerance(v: Any, path: str):
    """A box tolerance as the truth check takes it: a number (3-D distance) or the per-axis
    (radial, along-track, cross-track) km from {radial, along_track, cross_track} or a list of 3."""
    if isinstance(v, dict):
        missing = [a for a in AXES if a not in v]
        if missing:
            raise ResultFileError(f"{path}.{missing[0]}: missing")
        return tuple(_number(v, a, path) for a in AXES)
    if isinstance(v, (list, tuple)):
        try:
            x = np.asarray(v, float)
        except (TypeError, ValueError):
            x = None
        if x is None or x.shape != (3,) or not np.all(np.isfinite(x)):
            raise ResultFileError(f"{path}: expected a number or 3 finite numbers (radial, along-track, cross-track km)")
        return tuple(float(a) for a in x)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ResultFileError(f"{path}: expected a number or {{radial, along_track, cross_track}} (km), got {v!r}"[:160])
    return float(v)


def safety_bound(doc: dict) -> Optional[float]:
    """The passive-safety bound the truth check judged (design.safety.min_rn_separation_km of the
    problem, km): ``requirement.min_rn_separation_km`` or ``design.safety.min_rn_separation_km``
    of the document; None when it stores neither."""
    r = doc.get("requirement")
    if isinstance(r, dict) and r.get("min_rn_separation_km") is not None:
        return _number(r, "min_rn_separation_km", "requirement")
    sf = (doc.get("design") or {}).get("safety") if isinstance(doc.get("design"), dict) else None
    if isinstance(sf, dict) and sf.get("min_rn_separation_km") is not None:
        return _number(sf, "min_rn_separation_km", "design.safety")
    return None


def _spec(doc: dict, truth: dict, path: str, verify_orbits: Optional[float] = None, dep: Optional[dict] = None):
    """The fields of the design the truth check reads (formopt.design.truth / check_flight),
    from the document: type, horizon, verify span, tolerances, requirement, passive-safety bound.
    A box is judged against the deputy's own ``tolerance_km`` when it has one (long keeping: the
    tolerance as the design used it, e.g. a size fraction made per-axis km), else the
    requirement's."""
    from .nlp.keeping import Requirement

    tol = _field(truth, "tolerances", f"{path}.truth")
    tc = SimpleNamespace(drift_m_per_orbit=tol.get("drift_m_per_orbit") if isinstance(tol, dict) else None,
                         position_km=tol.get("position_km") if isinstance(tol, dict) else None)
    req = None
    d_rn = None
    if doc["type"] == "keeping":
        r = _field(doc, "requirement", "")
        if not isinstance(r, dict) or "type" not in r:
            raise ResultFileError("requirement.type: missing")
        req = Requirement(**{k: r[k] for k in ("type", "tolerance_km", "samples_per_orbit", "from_orbits", "drift_orbits")
                             if k in r})
        if req.type == "box":
            if isinstance(dep, dict) and dep.get("tolerance_km") is not None:
                req.tolerance_km = _tolerance(dep["tolerance_km"], f"{path}.tolerance_km")
            else:
                req.tolerance_km = _tolerance(_field(r, "tolerance_km", "requirement"), "requirement.tolerance_km")
        d_rn = safety_bound(doc)
        if d_rn is None and "min_rn_separation_km" in (truth.get("requirement_residual") or {}):
            raise ResultFileError("requirement.min_rn_separation_km: missing (the truth check judged a passive-safety "
                                  "bound, design.safety, that the result does not store)")
    elif doc["type"] == "reconfiguration":
        req = Requirement(type="reconfiguration")
    return SimpleNamespace(type=doc["type"], horizon_orbits=_number(doc, "horizon_orbits", ""), verify_orbits=verify_orbits,
                           truth_check=tc, requirement=req, min_rn_separation_km=d_rn)


def _box_reference(dep: dict, chief: Chief, path: str):
    """The box reference the design's truth check flew against, from the deputy block alone: the
    nominal curve of ``reference_lvlh`` (formopt.design.references.reference_curve_from_document),
    else the coasting LVLH state ``analytical.reference_lvlh``."""
    from .design.references import reference_curve_from_document

    try:
        curve = reference_curve_from_document(dep, chief)
        if curve is not None:
            r0 = np.asarray(curve(np.array([0.0])), float)
            if r0.shape != (1, 3) or not np.all(np.isfinite(r0)):
                raise ValueError("not a finite curve")
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ResultFileError(f"{path}.reference_lvlh: a nominal reference needs rate_rad_s and th_params / rho0_km or "
                              f"through_lvlh / hcw_mean_motion_rad_s ({type(exc).__name__}: {exc})"[:200]) from None
    if curve is not None:
        return curve
    return _vector(_field(dep, "analytical", path), "reference_lvlh", f"{path}.analytical", 6)


def _numeric_figures(prefix: str, stored: dict, now: dict, skip=()) -> list:
    """One figure per number of ``stored`` (a truth block or its requirement_residual), and per
    number of its mappings (per-axis figures: ``max_box_error_km.radial``) and numeric lists
    (``box_error_envelope.radial_km``: one vector figure); booleans and text are not figures."""
    out = []
    now = now if isinstance(now, dict) else {}
    for k, v in (stored or {}).items():
        if k in skip or isinstance(v, bool) or isinstance(v, str) or v is None:
            continue
        w = now.get(k)
        if isinstance(v, (int, float)):
            out.append(Figure(f"{prefix}{k}", v, w, rel_diff(v, w)))
        elif isinstance(v, dict):
            w = w if isinstance(w, dict) else {}
            for a, x in v.items():
                if isinstance(x, bool) or x is None or isinstance(x, str):
                    continue
                if isinstance(x, (int, float)) or isinstance(x, list):
                    y = w.get(a)
                    out.append(Figure(f"{prefix}{k}.{a}", x, y, rel_diff(x, y)))
    return out


def _residual_figures(stored: dict, now: dict) -> list:
    return _numeric_figures("requirement_residual.", stored, now, skip=("along_track_drift_m_per_orbit",))


FLOWN = ("min_rn_separation_km", "min_separation_km", "max_box_error_km", "box_error_envelope")


def _flown_figures(truth: dict, flown: dict) -> list:
    """The flight's own figures of an impulsive truth block (formopt.design.truth.flown_separations
    and the box errors): those the stored block has (older results have none)."""
    return _numeric_figures("", {k: truth[k] for k in FLOWN if k in truth}, flown or {})


def _reference_figure(dep: dict, curve) -> Optional[Figure]:
    """A nominal reference: its stored samples (reference_lvlh.r_km at t_s) against the curve
    rebuilt from the stored parameters."""
    ref = dep.get("reference_lvlh")
    if not callable(curve) or not isinstance(ref, dict) or "t_s" not in ref or "r_km" not in ref:
        return None
    try:
        t = np.asarray(ref["t_s"], float)
        now = np.asarray(curve(t), float).tolist()
    except (TypeError, ValueError):
        now = None
    return Figure("reference_lvlh.r_km", ref["r_km"], now, rel_diff(ref["r_km"], now))


def _fly_deputy(doc: dict, k: int, chief: Chief, rate: str, orbits: Optional[float]):
    from .design.registry import problem_type
    from .design.truth import truth_flight, truth_shooting

    path = f"deputies[{k}]"
    dep = doc["deputies"][k]
    name = _field(dep, "name", path)
    truth = _field(dep, "truth", path)
    if dep.get("mode") == "receding":
        return _verify_receding(doc, k, chief, rate)
    if not isinstance(truth, dict) or truth.get("verified") is False:
        raise ResultFileError(f"{path}.truth: the result was solved without verification (nothing stored to compare)")
    L = _number(doc, "length_scale_km", "")
    problem = SimpleNamespace(chief=chief, frame_rate=rate)
    stored_res = truth.get("requirement_residual") or {}
    if doc["type"] == "shooting":
        x0 = _vector(dep, "designed_lvlh", path, 6)
        span = float(orbits) if orbits is not None else (truth.get("verify_orbits") or doc.get("verify_orbits"))
        if span is None:
            raise ResultFileError(f"{path}.truth.verify_orbits: missing")
        spec = _spec(doc, truth, path, verify_orbits=float(span))
        keplerian = "closure_residual_km" in stored_res
        now = truth_shooting(problem, spec, x0, keplerian, L)
        kind = "shooting"
    else:
        x0 = _vector(dep, "initial_lvlh", path, 6)
        imps = _impulses(dep, path)
        spec = _spec(doc, truth, path, dep=dep)
        ref = target = None
        if doc["type"] == "reconfiguration":
            target = _vector(dep, "target_lvlh", path, 6)
        elif spec.requirement.type == "box":
            ref = _box_reference(dep, chief, path)
        check = problem_type(doc["type"]).check_flight
        now = truth_flight(problem, spec, x0, imps, L, check, reference=ref, target=target, as_stored=False)
        kind = "flight"
    v = DeputyVerification(name=name, kind=kind, passed_stored=truth.get("passed"), passed_recomputed=now.passed,
                           stored_error=(str(truth.get("error")) if truth.get("failed") else None))
    if now.failed or v.stored_error is not None:
        v.error = now.error
        return v, None
    a, b = truth.get("along_track_drift_m_per_orbit"), now.along_track_drift_m_per_orbit
    v.figures.append(Figure("along_track_drift_m_per_orbit", a, b, rel_diff(a, b)))
    v.figures += _residual_figures(stored_res, now.requirement_residual)
    v.figures.append(Figure("final_lvlh", truth.get("final_lvlh"), now.final_lvlh, rel_diff(truth.get("final_lvlh"), now.final_lvlh)))
    a, b = truth.get("integration_error_km"), now.integration_error_km
    if a is not None or b is not None:
        v.figures.append(Figure("integration_error_km", a, b, rel_diff(a, b)))
    if kind == "flight":
        v.figures += _flown_figures(truth, now.flown)
        f = _reference_figure(dep, ref)
        if f is not None:
            v.figures.append(f)
    return v, now.positions


def _nested_figures(prefix: str, stored: dict, now: dict) -> list:
    """One figure per number or numeric list of ``stored``, at any depth of mappings
    (``box_error_km.radial.rms``)."""
    out = []
    now = now if isinstance(now, dict) else {}
    for k, v in (stored or {}).items():
        if isinstance(v, bool) or isinstance(v, str) or v is None:
            continue
        w = now.get(k)
        if isinstance(v, dict):
            out += _nested_figures(f"{prefix}{k}.", v, w)
        elif isinstance(v, (int, float, list)):
            out.append(Figure(f"{prefix}{k}", v, w, rel_diff(v, w)))
    return out


RECEDING_RUN_FIGURES = ("total_dv_mps", "box_error_km", "box_exceedance_fraction", "min_rn_separation_km",
                        "min_separation_km", "final_lvlh")


def _verify_receding(doc: dict, k: int, chief: Chief, rate: str):
    """A receding-horizon keeping deputy (formopt.design.receding): every run's executed impulses
    flown again over its stored windows (formopt.design.receding.refly_run), its figures, the
    distribution over the runs (summarize_runs) and the verdict (judge) recomputed."""
    from .design import closed_loop as cl, receding as rh, references

    path = f"deputies[{k}]"
    dep = doc["deputies"][k]
    name, truth = dep["name"], dep["truth"]
    runs = _field(dep, "runs", path)
    x0 = _vector(dep, "initial_lvlh", path, 6)
    T = chief.period
    H = _number(doc, "horizon_orbits", "")
    problem = SimpleNamespace(chief=chief, frame_rate=rate, body=chief.body)
    try:
        curve = references.curve_from_document(dep, problem, H * T)
    except (KeyError, TypeError, ValueError) as exc:
        raise ResultFileError(f"{path}.reference_lvlh: {exc}") from None
    tol = _tolerance(dep.get("tolerance_km"), f"{path}.tolerance_km")
    tol_d = {a: float(v) for a, v in zip(AXES, tol)} if np.ndim(tol) == 1 else float(tol)
    t_from = _number(dep, "box_from_s", path)
    rec = doc.get("receding") or {}
    zero = all(float(v) == 0.0 for v in (rec.get("errors") or {}).values())
    v = DeputyVerification(name=name, kind="receding", passed_stored=truth.get("passed"))
    now_runs = []
    for j, r in enumerate(runs):
        if r.get("status") != "ok":
            now_runs.append(r)
            continue
        if "windows" not in r:
            raise ResultFileError(f"{path}.runs[{j}].windows: missing")
        try:
            now = cl.refly_run(problem, x0, r, curve, t_from, tol)
        except (RuntimeError, ArithmeticError, ValueError) as exc:
            v.error = f"run {j}: truth flight failed: {exc}"[:300]
            return v, None
        v.figures += _nested_figures(f"runs[{j}].", {key: r.get(key) for key in RECEDING_RUN_FIGURES}, now)
        now_runs.append({**r, **now})
    days = H * T / 86400.0
    st = rh.summarize_runs(now_runs, days)
    stored = {key: dep.get(key) for key in ("dv_per_day_mps", "dv_per_year_mps", "box_error_km", "box_exceedance_fraction")}
    v.figures += _nested_figures("", stored, st)
    pos_tol = float((truth.get("tolerances") or {}).get("position_km", 0.0))
    v.passed_recomputed = not rh.judge(name, st, now_runs, tol_d, pos_tol, zero, safety_bound(doc))
    f = _reference_figure(dep, curve)
    if f is not None:
        v.figures.append(f)
    return v, None


def verify_result(doc_or_path, orbits: Optional[float] = None, rtol: float = RTOL) -> VerifyResult:
    """Fly a solve result (a path to result.json, its dict, or a DesignResult) again in truth
    from the document alone and compare every deterministic truth figure (module docstring).

    ``orbits``: shooting only, the verification span instead of the stored ``verify_orbits``
    (the figures then differ from the stored ones by design). Raises :class:`ResultFileError`
    (naming the field) for a document that is not a re-flyable solve result."""
    doc, source = load_document(doc_or_path)
    if "deputies" not in doc or "type" not in doc:
        raise ResultFileError("type: missing (not a formopt solve result.json)" if "type" not in doc
                              else "deputies: missing (not a formopt solve result.json)")
    chief, rate = chief_from_document(doc)
    deps = doc["deputies"]
    if not isinstance(deps, list) or not deps:
        raise ResultFileError("deputies: expected a non-empty list")
    if orbits is not None:
        if doc["type"] in IMPULSIVE:
            raise ResultFileError(f"orbits: applies to shooting results (a {doc['type']} design is flown over its horizon "
                                  "and the stored drift window)")
        if isinstance(orbits, bool) or not isinstance(orbits, (int, float)) or not math.isfinite(orbits) or orbits < 2:
            raise ResultFileError(f"orbits: expected a number >= 2, got {orbits!r}")
    out = VerifyResult(problem=str(doc.get("problem", "")), type=doc["type"], source=source,
                       orbits=None if orbits is None else float(orbits), rtol=float(rtol))
    positions = []
    for k in range(len(deps)):
        v, pos = _fly_deputy(doc, k, chief, rate, orbits)
        out.deputies.append(v)
        positions.append(pos)
    if len(deps) > 1 and "min_separation_truth_km" in doc:
        from .design.common import truth_separation

        a, b = doc["min_separation_truth_km"], truth_separation(positions)
        out.figures.append(Figure("min_separation_truth_km", a, b, rel_diff(a, b)))
    return out


def verify_lines(res: VerifyResult) -> list:
    """The human report: per deputy, stored vs recomputed figures and their relative difference."""
    from .results import dv_text

    lines = [f"verify {res.problem} ({res.type}) in truth from the result alone"
             + (f", {res.orbits:g} orbits" if res.orbits is not None else "") + f": rtol {res.rtol:g}"]

    def row(f: Figure) -> str:
        s, r = f.stored, f.recomputed
        if isinstance(s, list) or isinstance(r, list):
            return f"    {f.name:<48} |diff|/|x| = " + ("n/a" if f.rel_diff is None else f"{f.rel_diff:.2e}")
        num = (lambda x: dv_text(x, 10)) if f.name.endswith("_mps") else (lambda x: f"{x:.10g}")  # a velocity: mm/s below 1 m/s
        fs = "null" if s is None else num(s)
        fr = "null" if r is None else num(r)
        return f"    {f.name:<48} stored {fs:>18}  now {fr:>18}  rel {('n/a' if f.rel_diff is None else f'{f.rel_diff:.2e}')}"

    for d in res.deputies:
        lines.append(f"  {d.name} ({d.kind}): " + ("agrees" if d.agrees(res.rtol) else "DIFFERS")
                     + f"; passed stored {d.passed_stored}, now {d.passed_recomputed}")
        if d.stored_error:
            lines.append(f"    flight had failed in the solve: {d.stored_error}")
        if d.error:
            lines.append(f"    flight failed now: {d.error}")
        lines += [row(f) for f in d.figures]
    for f in res.figures:
        lines.append(row(f).replace("    ", "  ", 1))
    m = res.max_rel_diff
    lines.append(("all figures agree" if res.agree else "figures DIFFER") + f" (largest relative difference "
                 + ("n/a" if m is None else f"{m:.2e}") + f", tolerance {res.rtol:g})")
    return lines


__all__ = ["RTOL", "ResultFileError", "Figure", "DeputyVerification", "VerifyResult", "rel_diff", "load_document",
           "body_from_document", "chief_from_document", "safety_bound", "verify_result", "verify_lines"]
