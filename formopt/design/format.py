"""Text summaries of a design result: the terminal lines and the compare table (Δv written with
:func:`formopt.results.dv_text`, the one formatter of human output: below 1 m/s in mm/s)."""
from __future__ import annotations

import numpy as np

from ..results import dv_text


def format_result(doc) -> str:
    """A few lines for the terminal: status, formulation, per-deputy Δv, truth residuals, Ipopt.
    ``doc``: the result document (or the :class:`DesignResult`, which reads like it)."""
    s = doc["solver"]
    lines = [f"{doc['problem']}: {doc['type']} in {doc['model']} -- {doc.get('formulation', '')}",
             f"status {doc['status']}; Ipopt {s['status']}, {s['iterations']} iterations, {s['wall_s']:.3f} s "
             f"(build {doc.get('build_s', float('nan')):.2f} s); warm start: {', '.join(doc.get('warm_start_used', []))}"]
    for d in doc["deputies"]:
        tr = d["truth"]
        res = ", ".join(f"{k} {fmt(v)}" for k, v in tr["requirement_residual"].items())
        a = d.get("analytical") or {}
        lb = d.get("lower_bound") or {}
        lines.append(f"  {d['name']}: dv {dv_text(d['total_dv_mps'])} in {len(d['impulses'])} impulse(s); truth "
                     f"{'passed' if tr['passed'] else 'FAILED'} ({res})")
        lines.append(f"    analytical ({short(a.get('method'))}): dv {dv_text(a.get('total_dv_mps'))}, truth drift "
                     f"{fmt((a.get('truth') or {}).get('along_track_drift_m_per_orbit'))} m/orbit"
                     + (f"; optimality gap {lb['label']}" if lb.get("available") else ""))
    for f in doc.get("failures", []):
        lines.append(f"  failure: {f}")
    return "\n".join(lines)


def short(m):
    """A method name cut to 40 characters for a table cell."""
    if isinstance(m, str) and len(m) > 40:
        return m[:37] + "..."
    return m


RESIDUAL_KEYS = ("final_position_error_km", "box_max_error_km", "closure_residual_km")  # headline residuals, by priority


def residual_key(doc) -> "str | None":
    """The headline requirement residual of a result (a key of ``truth.requirement_residual``
    with its unit in the name; None when the drift column is the whole requirement)."""
    for k in RESIDUAL_KEYS:
        for d in doc["deputies"]:
            if k in ((d.get("truth") or {}).get("requirement_residual") or {}):
                return k
    return None


def residual(tr, key: "str | None"):
    """The number ``key`` of a truth block's requirement residual (None when absent)."""
    if not tr or key is None:
        return None
    v = (tr.get("requirement_residual") or {}).get(key)
    return None if isinstance(v, bool) or not isinstance(v, (int, float)) else float(v)


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        return "nan" if not np.isfinite(v) else f"{v:.6g}"
    return str(v)


def _is_dv(col: str) -> bool:
    return col.endswith("dv_mps")


def table(cols, rows) -> str:
    """A text table; Δv columns (``*dv_mps``) are written with :func:`dv_text` under their name
    without the unit (``total_dv``)."""
    head = [c[:-4] if _is_dv(c) else c for c in cols]
    cells = [head] + [[dv_text(v) if _is_dv(cols[i]) and not isinstance(v, str) else fmt(v) for i, v in enumerate(r)]
                      for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(cols))]
    lines = ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in cells]
    lines.insert(1, "  ".join("-" * x for x in w))
    return "\n".join(lines)


COMPARE_COLUMNS = ["deputy", "design", "method", "total_dv_mps", "truth_drift_m_per_orbit", "truth_passed",
                   "ipopt_status", "iterations", "lb_ratio", "note"]


def compare_columns(res) -> list:
    """The compare table's columns: :data:`COMPARE_COLUMNS` with the result's headline residual
    (:func:`residual_key`, a number in its unit) after the drift column. Every cell is a number,
    a bool, None or a name; free text goes in ``note`` only."""
    cols = list(COMPARE_COLUMNS)
    key = residual_key(res)
    if key is not None:
        cols.insert(cols.index("truth_drift_m_per_orbit") + 1, key)
    return cols


def compare_rows(res, methods: dict) -> list:
    """The compare table (:func:`compare_columns`): per deputy every analytical method, the warm
    start, the single impulse (keeping) and the optimized design."""
    cols = compare_columns(res)
    key = residual_key(res)

    def row(**kw):
        return [kw.get(c) for c in cols]

    rows = []
    for d in res["deputies"]:
        for m in methods.get(d["name"], []):
            rows.append(row(deputy=d["name"], design="analytical", method=m["method"], total_dv_mps=m["total_dv_mps"],
                            truth_drift_m_per_orbit=m["truth_drift_m_per_orbit"], note=m.get("note")))
        a = d.get("analytical") or {}
        at = a.get("truth") or {}
        rows.append(row(deputy=d["name"], design="warm start", method=short(a.get("method")), total_dv_mps=a.get("total_dv_mps"),
                        truth_drift_m_per_orbit=at.get("along_track_drift_m_per_orbit"), truth_passed=at.get("passed"),
                        **({key: residual(at, key)} if key else {}), note=a.get("note")))
        if d.get("single_impulse"):
            s = d["single_impulse"]
            rows.append(row(deputy=d["name"], design="single impulse", method="1 impulse at t=0 (model)",
                            total_dv_mps=s["total_dv_mps"], truth_drift_m_per_orbit=s["truth"]["along_track_drift_m_per_orbit"],
                            truth_passed=s["truth"]["passed"], ipopt_status=s["solver"]["status"],
                            iterations=s["solver"]["iterations"], **({key: residual(s["truth"], key)} if key else {})))
        lb = d.get("lower_bound") or {}
        rows.append(row(deputy=d["name"], design="optimized", method=f"Ipopt ({res['model']})", total_dv_mps=d["total_dv_mps"],
                        truth_drift_m_per_orbit=d["truth"]["along_track_drift_m_per_orbit"], truth_passed=d["truth"]["passed"],
                        ipopt_status=d["solver"]["status"], iterations=d["solver"]["iterations"],
                        lb_ratio=lb.get("ratio") if lb.get("available") else None,
                        **({key: residual(d["truth"], key)} if key else {})))
    return rows


def compare_heading(res: dict) -> str:
    return (f"{res['problem']}: {res['type']} in {res['model']} ({res.get('formulation', '')}); status {res['status']}; "
            f"Ipopt {res['solver']['status']}, {res['solver']['iterations']} iterations, {res['solver']['wall_s']:.3f} s")


__all__ = ["dv_text", "format_result", "compare_columns", "compare_rows", "compare_heading", "table", "fmt", "short", "residual",
           "residual_key", "RESIDUAL_KEYS", "COMPARE_COLUMNS"]
