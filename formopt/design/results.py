"""Typed results of a design run; ``to_dict()`` gives the result.json document.

:class:`DesignResult` is what :func:`formopt.design.solve_problem` returns. It reads like the
document too (``res["deputies"][0]["truth"]["passed"]``: a read-only Mapping over ``to_dict()``),
so callers that index it keep working. The summary blocks of the document (``status``,
``solver``, ``analytical``, ``total_dv_mps``, ``lower_bound``) are computed from the typed parts,
never stored twice. The trajectories kept for the separation check (:attr:`TruthResult.positions`)
stay out of the document. Tables (``table(name)`` / ``to_dataframe(name)``: "deputies",
"strategies", "impulses") and ``trajectory(deputy, model=..., orbits=...)`` come from
:mod:`formopt.results` and :mod:`formopt.design.tables`.

Document (units in the names; "m" and "m/s" are 1e-3 of the body config's distance unit):
{"problem", "type", "model", "status" ("ok" | "failed"), "failures", "horizon_orbits",
"verify_orbits", "length_scale_km", "units", "body", "chief", "formulation", "build_s",
"warm_start", "warm_start_used", ["independent", "min_separation_model_km", "joint"],
"deputies": [{"name", "initial_lvlh" (the state at t = 0 before the impulses; shooting also
"given_lvlh", "designed_lvlh", "position_change_km", "model_residual"), "impulses": [{"t_s",
"dv_mps" (3, LVLH), impulsive: "t_orbits", "dv_norm_mps"}], "total_dv_mps", "solver", "truth",
"analytical", impulsive: "lower_bound", ["target_lvlh", "single_impulse"]}],
["warm_start_comparison"], ["min_separation_truth_km"], "solver": {"name", "status", "success",
"iterations", "wall_s", "solves", "runs"}, "analytical": {"method", "total_dv_mps", "truth"},
"total_dv_mps", "lower_bound", "wall_s_total", [compare: "analytical_methods", "comparison" {"columns", "rows"}],
"schema_version",
[self-contained (:func:`problem_header`): "body_constants" {"name", "mu_km3_s2", "re_km", "j2"},
"frame_rate", "chief" also {"r_eci_km", "v_eci_kms", "elements"}, impulsive: "requirement"]}
(build_s: the NLP build time this call paid; 0 when a cached build of the same shape was reused).
Box keeping's analytical block also names the reference its truth check flew ("reference_lvlh").

With the header a result re-flies itself without the problem file (:mod:`formopt.refly`,
``formopt verify RESULT.json``): the chief from its ECI state at the epoch (written with
``repr`` precision, so it is the same Chief bit for bit), the body from its constants.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np


class _Absent:
    """Marks an optional document key that is left out (distinct from a key whose value is null)."""

    def __repr__(self):
        return "ABSENT"

    def __bool__(self):
        return False


ABSENT: Any = _Absent()

from ..results import SCHEMA_VERSION  # noqa: E402 (one version for every result.json; re-exported)

UNITS = {"dv_mps": "m/s (1e-3 of the body's distance unit per its time unit)", "t_s": "s from the epoch",
         "lvlh": "km, km/s; chief LVLH (x radial, y along-track, z normal)"}


def _put(d: dict, key: str, value) -> None:
    if value is not ABSENT:
        d[key] = value


@dataclass(eq=False)
class Impulse:
    """One impulse: time (s from the epoch), LVLH dv (km/s); ``t_orbits`` given for the impulses of
    keeping / reconfiguration designs (their document rows also carry ``dv_norm_mps``)."""

    t_s: float
    dv_kms: np.ndarray
    t_orbits: Optional[float] = None

    def to_dict(self) -> dict:
        """The impulse's document row: ``t_s`` (s), ``dv_mps`` (LVLH, m/s); with ``t_orbits`` also
        ``t_orbits`` and ``dv_norm_mps`` (m/s)."""
        dv = np.asarray(self.dv_kms, float)
        if self.t_orbits is None:
            return {"t_s": self.t_s, "dv_mps": (1e3 * dv).tolist()}
        return {"t_s": self.t_s, "t_orbits": self.t_orbits, "dv_mps": (1e3 * dv).tolist(),
                "dv_norm_mps": 1e3 * float(np.linalg.norm(dv))}


@dataclass
class TruthResult:
    """A design flown in truth and checked against its requirement.

    ``kind``: "shooting" (re-propagated over verify_orbits), "flight" (the impulses flown over
    the horizon), "failed" (the flight failed: numbers null, ``error`` the one-line reason) or
    "skipped" (not verified: ``solve_problem(..., verify=False)``)."""

    kind: str
    passed: bool
    tolerances: dict
    along_track_drift_m_per_orbit: Optional[float] = None
    requirement_residual: Optional[dict] = None
    final_lvlh: Optional[list] = None
    verify_orbits: Optional[float] = None
    drift_window_orbits: Optional[int] = None
    propagation_method: Optional[str] = None
    integration_error_km: Optional[float] = None
    error: Optional[str] = None
    positions: Optional[tuple] = field(default=None, repr=False, compare=False)  # (t (N,), r (N, 3)); not in the document
    flown: dict = field(default_factory=dict)  # flights: min_rn_separation_km, min_separation_km, [max_box_error_km per axis]

    @property
    def failed(self) -> bool:
        """True when the truth flight itself failed (integration error: the numbers are null)."""
        return self.kind == "failed"

    def to_dict(self) -> dict:
        """The ``truth`` block of result.json: drift (m/orbit), the requirement residual, the
        tolerances, ``passed`` and the propagator with its error estimate (km); the flown
        separations and box errors (km) where the design has them."""
        a = self.along_track_drift_m_per_orbit
        if self.kind == "skipped":
            return {"verified": False, "along_track_drift_m_per_orbit": None, "requirement_residual": {}, "passed": None}
        if self.kind == "failed":
            return {"along_track_drift_m_per_orbit": a, "requirement_residual": self.requirement_residual,
                    "passed": self.passed, "failed": True, "error": self.error, "tolerances": self.tolerances,
                    "final_lvlh": self.final_lvlh}
        if self.kind == "shooting":
            return {"along_track_drift_m_per_orbit": a, "verify_orbits": self.verify_orbits,
                    "requirement_residual": self.requirement_residual, "tolerances": self.tolerances,
                    "passed": self.passed, "final_lvlh": self.final_lvlh, "propagation_method": self.propagation_method,
                    "integration_error_km": self.integration_error_km}
        return {"along_track_drift_m_per_orbit": a, "drift_window_orbits": self.drift_window_orbits,
                "requirement_residual": self.requirement_residual, "propagation_method": self.propagation_method,
                "integration_error_km": self.integration_error_km, "tolerances": self.tolerances, "passed": self.passed,
                "final_lvlh": self.final_lvlh, **self.flown}


@dataclass(eq=False)
class AlternativeDesign:
    """A design beside the optimized one: the analytical warm start, or keeping's single impulse
    at t = 0 solved in the model. ``reference`` (box keeping: the relative orbit the box is
    centred on) is used by the truth check, not written."""

    method: Optional[str]
    impulses: list = field(default_factory=list)         # [Impulse]
    total_dv_mps: Optional[float] = None
    truth: Any = ABSENT                                   # TruthResult | ABSENT
    designed_lvlh: Any = ABSENT                           # shooting: the corrected state (list)
    solver: Any = ABSENT                                  # single impulse: the Ipopt run (dict)
    extra: dict = field(default_factory=dict)             # note, gve_periapsis, reference_is
    reference: Optional[np.ndarray] = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The design's document block (``analytical`` / ``single_impulse`` of a deputy): method,
        total_dv_mps (m/s), its impulses, its truth flight, and ``reference_lvlh`` (km, km/s) for box keeping."""
        d: dict = {"method": self.method}
        _put(d, "designed_lvlh", self.designed_lvlh)
        d["total_dv_mps"] = self.total_dv_mps
        d.update(self.extra)
        _put(d, "solver", self.solver)
        if self.truth is not ABSENT:
            d["truth"] = self.truth.to_dict()
        d["impulses"] = [i.to_dict() for i in self.impulses]
        if self.reference is not None:   # box keeping: the relative orbit its truth check flew
            d["reference_lvlh"] = np.asarray(self.reference, float).tolist()
        return d


@dataclass(eq=False)
class DeputyResult:
    """One deputy's optimized design, its truth check and the designs beside it."""

    name: str
    initial_lvlh: list
    impulses: list                  # [Impulse]
    total_dv_mps: float
    solver: dict                    # the Ipopt run (SolveResult.as_dict())
    truth: TruthResult
    analytical: Optional[AlternativeDesign] = None
    given_lvlh: Any = ABSENT        # shooting
    designed_lvlh: Any = ABSENT     # shooting
    position_change_km: Any = ABSENT  # shooting
    model_residual: Any = ABSENT    # shooting
    target_lvlh: Any = ABSENT       # reconfiguration
    single_impulse: Any = ABSENT    # keeping (AlternativeDesign)
    lower_bound: Any = ABSENT       # keeping / reconfiguration (dict or None)
    keeping: Any = ABSENT           # long keeping (formopt.design.keeping): dv_per_year_mps, reference_lvlh, engine, ...

    def to_dict(self) -> dict:
        """The deputy's block of result.json: its states (LVLH km, km/s), impulses (m/s), total Δv
        (m/s), solver and truth blocks, the analytical alternative and the keeping extras."""
        d: dict = {"name": self.name}
        _put(d, "given_lvlh", self.given_lvlh)
        d["initial_lvlh"] = self.initial_lvlh
        _put(d, "designed_lvlh", self.designed_lvlh)
        _put(d, "position_change_km", self.position_change_km)
        d["impulses"] = [i.to_dict() for i in self.impulses]
        d["total_dv_mps"] = self.total_dv_mps
        _put(d, "model_residual", self.model_residual)
        d["solver"] = self.solver
        _put(d, "target_lvlh", self.target_lvlh)
        d["truth"] = self.truth.to_dict()
        d["analytical"] = None if self.analytical is None else self.analytical.to_dict()
        if self.single_impulse is not ABSENT:
            d["single_impulse"] = self.single_impulse.to_dict()
        _put(d, "lower_bound", self.lower_bound)
        if self.keeping is not ABSENT:
            d.update(self.keeping)
        return d


def solver_summary(name: str, runs: list) -> dict:
    """The document's ``solver`` block from the Ipopt runs that make the design."""
    ok = all(r.success for r in runs)
    return {"name": name, "status": "Solve_Succeeded" if ok else next(r.status for r in runs if not r.success),
            "success": ok, "iterations": int(sum(r.iterations for r in runs)), "wall_s": float(sum(r.wall_s for r in runs)),
            "solves": len(runs), "runs": [r.as_dict() for r in runs]}


@dataclass(eq=False)
class DesignResult(Mapping):
    """The result of :func:`formopt.design.solve_problem` (``to_dict()``: result.json)."""

    problem: str
    type: str
    model: str
    horizon_orbits: float
    verify_orbits: Optional[float]
    length_scale_km: float
    body: str
    chief: dict
    formulation: str = ""
    build_s: float = 0.0
    warm_start: str = "none"
    warm_start_used: list = field(default_factory=list)
    deputies: list = field(default_factory=list)        # [DeputyResult]
    failures: list = field(default_factory=list)
    solver: dict = field(default_factory=dict)          # solver_summary(...)
    independent: Any = ABSENT                           # joint: the independent solves
    min_separation_model_km: Any = ABSENT               # joint
    joint: Any = ABSENT                                 # joint: True
    warm_start_comparison: Any = ABSENT                 # shooting: the cold solve beside the warm one
    min_separation_truth_km: Any = ABSENT               # several deputies
    wall_s_total: Optional[float] = None
    analytical_methods: Any = ABSENT                    # compare
    comparison: Any = ABSENT                            # compare: {"columns", "rows"} (formopt.design.format)
    header: Any = ABSENT                                # problem_header(problem, spec): what re-flies it
    receding: Any = ABSENT                              # keeping, mode receding: settings, runs flown, executor
    chief_obj: Any = field(default=None, repr=False)    # the problem's Chief (describe()); not in the document

    # ------------------------------------------------------------ derived blocks
    @property
    def status(self) -> str:
        """``"ok"`` when ``failures`` is empty (no deputy's Ipopt run, truth flight or truth check
        failed, and the truth separation met ``min_separation_km``), else ``"failed"``."""
        return "ok" if not self.failures else "failed"

    @property
    def total_dv_mps(self) -> float:
        """The optimized Δv of the formation, m/s: the sum of the deputies' ``total_dv_mps``."""
        return float(sum(d.total_dv_mps for d in self.deputies))

    def analytical_summary(self) -> dict:
        """The document's ``analytical`` block: the analytical designs beside the optimized one
        (method, total Δv in m/s, per-deputy truth drift in m/orbit, residuals, verdicts)."""
        an = [d.analytical for d in self.deputies if d.analytical is not None]
        tot = [a.total_dv_mps for a in an]
        methods = sorted({a.method for a in an})
        tr = [a.truth if a.truth is not ABSENT else None for a in an]
        return {"method": methods[0] if len(methods) == 1 else (methods or None),
                "total_dv_mps": float(sum(t for t in tot if t is not None)) if tot and all(t is not None for t in tot) else None,
                "truth": {"along_track_drift_m_per_orbit": [t.along_track_drift_m_per_orbit if t else None for t in tr],
                          "requirement_residual": [t.requirement_residual if t else None for t in tr],
                          "passed": [t.passed if t else None for t in tr]}}

    def lower_bound_summary(self) -> Optional[dict]:
        """The optimality gap of the whole design against formopt.lowerbound (None for shooting)."""
        lbs = [d.lower_bound for d in self.deputies if d.lower_bound is not ABSENT]
        if not lbs or not any(b and b.get("available") for b in lbs):
            return None if not lbs or all(b is None for b in lbs) else {"available": False, "deputies": lbs}
        tot = sum(b["dv_mps"] for b in lbs if b and b.get("available"))
        return {"available": True, "variant": sorted({b["variant"] for b in lbs if b and b.get("available")}),
                "dv_mps": tot, "ratio": self.total_dv_mps / tot if tot > 0 else None, "deputies": lbs}

    # ------------------------------------------------------------ the document
    def to_dict(self) -> dict:
        """The result document (result.json of ``formopt solve`` / ``compare``, schema_version "2")."""
        d: dict = {"problem": self.problem, "type": self.type, "model": self.model, "status": self.status,
                   "failures": list(self.failures), "horizon_orbits": self.horizon_orbits, "verify_orbits": self.verify_orbits,
                   "length_scale_km": self.length_scale_km, "units": dict(UNITS), "body": self.body,
                   "chief": dict(self.chief, **(self.header["chief"] if self.header is not ABSENT else {})),
                   "formulation": self.formulation, "build_s": self.build_s, "warm_start": self.warm_start,
                   "warm_start_used": list(self.warm_start_used)}
        _put(d, "independent", self.independent)
        _put(d, "min_separation_model_km", self.min_separation_model_km)
        _put(d, "joint", self.joint)
        d["deputies"] = [x.to_dict() for x in self.deputies]
        _put(d, "warm_start_comparison", self.warm_start_comparison)
        _put(d, "min_separation_truth_km", self.min_separation_truth_km)
        _put(d, "receding", self.receding)
        d["solver"] = self.solver
        d["analytical"] = self.analytical_summary()
        d["total_dv_mps"] = self.total_dv_mps
        d["lower_bound"] = self.lower_bound_summary()
        d["wall_s_total"] = self.wall_s_total
        _put(d, "analytical_methods", self.analytical_methods)
        _put(d, "comparison", self.comparison)
        d["schema_version"] = SCHEMA_VERSION
        if self.header is not ABSENT:
            d["body_constants"] = dict(self.header["body_constants"])
            d["frame_rate"] = self.header["frame_rate"]
            _put(d, "requirement", self.header.get("requirement", ABSENT))
        return d

    def describe(self, problem, spec=None) -> "DesignResult":
        """Make the document self-contained (:func:`problem_header`; ``spec`` the parsed design,
        needed for the requirement of impulsive designs); returns self."""
        self.header = problem_header(problem, spec)
        self.chief_obj = problem.chief
        return self

    # ------------------------------------------------------------ tables and trajectories (formopt.design.tables)
    TABLES = {"deputies": "deputies_table", "strategies": "strategies_table", "impulses": "impulses_table"}

    def table(self, name: Optional[str] = None) -> list:
        """Rows (dicts) of table ``name``: "deputies" (default: one row per deputy: Δv, truth
        drift, requirement residuals, Ipopt, analytical warm start, bound ratio), "strategies"
        (the compare table: every analytical method (compare only), the warm start, the single
        impulse, the optimized design) or "impulses" (one row per impulse: t_s, dv_x/y/z_mps,
        dv_norm_mps)."""
        from ..results import ResultDocument

        return ResultDocument.table(self, name)

    def to_dataframe(self, table: Optional[str] = None):
        """:meth:`table` as a pandas DataFrame (the pandas extra; a one-line error without it)."""
        from ..results import dataframe

        return dataframe(self.table(table))

    def deputies_table(self) -> list:
        """The "deputies" table: one row per deputy (Δv m/s, truth drift m/orbit, the numeric
        requirement residuals by their keys, Ipopt, the analytical warm start, the bound ratio)."""
        from ..results import scalar

        rows = []
        for d in self.to_dict()["deputies"]:
            tr, a, lb = d["truth"], d.get("analytical") or {}, d.get("lower_bound") or {}
            row = {"deputy": d["name"], "total_dv_mps": scalar(d["total_dv_mps"]), "impulses": len(d["impulses"]),
                   "truth_drift_m_per_orbit": scalar(tr.get("along_track_drift_m_per_orbit")), "truth_passed": tr.get("passed")}
            for k, v in (tr.get("requirement_residual") or {}).items():
                if k == "along_track_drift_m_per_orbit":
                    continue
                if isinstance(v, dict):   # per-axis figures: one column per axis ("max_box_error_km.x")
                    row.update({f"{k}.{a}": scalar(x) for a, x in v.items() if not isinstance(x, (dict, list))})
                elif not isinstance(v, list):
                    row[k] = scalar(v)
            row.update(ipopt_status=d["solver"].get("status"), iterations=d["solver"].get("iterations"),
                       analytical_method=a.get("method"), analytical_dv_mps=scalar(a.get("total_dv_mps")),
                       analytical_truth_drift_m_per_orbit=scalar((a.get("truth") or {}).get("along_track_drift_m_per_orbit")),
                       lb_ratio=scalar(lb.get("ratio")) if lb.get("available") else None)
            rows.append(row)
        return rows

    def strategies_table(self) -> list:
        """The "strategies" table: the compare rows (formopt.design.format.compare_rows) as dicts."""
        from .format import compare_columns, compare_rows

        doc = self.to_dict()
        if self.comparison is not ABSENT:
            cols, rows = self.comparison["columns"], self.comparison["rows"]
        else:
            cols, rows = compare_columns(doc), compare_rows(doc, {})
        return [dict(zip(cols, r)) for r in rows]

    def impulses_table(self) -> list:
        """The "impulses" table: one row per impulse (deputy, t_s, dv_x/y/z_mps, dv_norm_mps)."""
        rows = []
        for d in self.to_dict()["deputies"]:
            for k, i in enumerate(d["impulses"]):
                dv = np.asarray(i["dv_mps"], float)
                rows.append({"deputy": d["name"], "impulse": k, "t_s": float(i["t_s"]), "dv_x_mps": float(dv[0]),
                             "dv_y_mps": float(dv[1]), "dv_z_mps": float(dv[2]), "dv_norm_mps": float(np.linalg.norm(dv))})
        return rows

    def trajectory(self, deputy=None, *, model: str = "truth", orbits: Optional[float] = None, samples_per_orbit: int = 100):
        """The designed state of ``deputy`` (name or index; None: the only one) flown in ``model``
        (:func:`formopt.design.tables.fly_lvlh`): shooting the designed initial state, keeping /
        reconfiguration the initial state with the optimized impulses. ``orbits``: default the
        verification span (shooting) or the horizon. Returns
        :class:`~formopt.design.tables.LvlhTrajectory` (t_s, r_km (n, 3), v_kms (n, 3), LVLH)."""
        from ..results import pick_deputy
        from .tables import chief_from_header, fly_lvlh

        doc = self.to_dict()
        k = pick_deputy([d["name"] for d in doc["deputies"]], deputy)
        d = doc["deputies"][k]
        chief = self.chief_obj
        if chief is None:
            if self.header is ABSENT:
                raise ValueError("trajectory: this result has no chief (not made by solve_problem)")
            chief = chief_from_header(self.header["body_constants"], self.header["chief"])
        rate = self.header["frame_rate"] if self.header is not ABSENT else "exact"
        if self.type == "shooting":
            x0, imps = d["designed_lvlh"], []
            span = orbits if orbits is not None else (self.verify_orbits or self.horizon_orbits)
        else:
            x0, imps = d["initial_lvlh"], [(i["t_s"], i["dv_mps"]) for i in d["impulses"]]
            span = orbits if orbits is not None else self.horizon_orbits
        return fly_lvlh(chief, x0, model=model, orbits=span, rate=rate, impulses_mps=imps, samples_per_orbit=samples_per_orbit)

    # ------------------------------------------------------------ read like the document
    def __getitem__(self, key):
        return self.to_dict()[key]

    def __iter__(self):
        return iter(self.to_dict())

    def __len__(self):
        return len(self.to_dict())

    def __eq__(self, other):
        """Equal to another result or mapping with the same document."""
        if isinstance(other, DesignResult):
            other = other.to_dict()
        return isinstance(other, Mapping) and self.to_dict() == dict(other)

    __hash__ = None  # a mutable record


def body_constants(body) -> dict:
    """The body block of a self-contained result: {"name", "mu_km3_s2", "re_km", "j2"}."""
    return {"name": body.name, "mu_km3_s2": float(body.mu), "re_km": float(body.re), "j2": float(body.j2)}


def chief_state(chief) -> dict:
    """The chief's full state at the epoch: ECI r (km), v (km/s) (what the chief is rebuilt from)
    and its osculating elements (km, rad; for reading: rebuilt they would round differently)."""
    el = chief.elements
    return {"r_eci_km": np.asarray(chief.r, float).tolist(), "v_eci_kms": np.asarray(chief.v, float).tolist(),
            "elements": {"a_km": float(el.a), "e": float(el.e), "i_rad": float(el.i), "raan_rad": float(el.raan),
                         "argp_rad": float(el.argp), "f_rad": float(el.f)}}


def problem_header(problem, spec=None) -> dict:
    """What a result needs to be flown again without its problem file: the body constants, the
    chief's state, the LVLH frame rate and (impulsive designs) the requirement the truth check
    judged. ``spec``: the parsed design (formopt.design.spec.DesignSpec; without it no requirement)."""
    out = {"body_constants": body_constants(problem.body), "frame_rate": problem.frame_rate,
           "chief": chief_state(problem.chief)}
    req = getattr(spec, "requirement", None) if spec is not None else None
    if req is not None:
        out["requirement"] = {"type": req.type, "tolerance_km": req.tolerance_km, "samples_per_orbit": req.samples_per_orbit,
                              "from_orbits": req.from_orbits, "drift_orbits": req.drift_orbits}
        d_rn = getattr(spec, "min_rn_separation_km", None)
        if d_rn:   # the passive-safety bound the truth check judged (formopt verify needs it)
            out["requirement"]["min_rn_separation_km"] = float(d_rn)
    return out


__all__ = ["ABSENT", "UNITS", "SCHEMA_VERSION", "body_constants", "chief_state", "problem_header", "Impulse", "TruthResult", "AlternativeDesign", "DeputyResult", "DesignResult", "solver_summary"]
