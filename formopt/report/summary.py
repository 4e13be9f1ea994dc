"""summary.md of a run: the problem, the models and methods with their equation references, the
tables printed on the terminal, the solver statistics and the figures."""
from __future__ import annotations

from datetime import datetime, timezone
from typing import Sequence

import numpy as np

from .. import __version__
from ..problem import Problem


def problem_section(problem: Problem) -> str:
    el = problem.chief.elements
    lines = [
        f"- problem: `{problem.name}`" + (f" ({problem.source})" if problem.source else ""),
        f"- body: `{problem.body.name}` (mu = {problem.body.mu:.10g} km^3/s^2, Re = {problem.body.re:g} km, J2 = {problem.body.j2:.6g})",
        f"- chief (osculating at epoch): a = {el.a:.6f} km, e = {el.e:.6g}, i = {np.degrees(el.i):.4f} deg, "
        f"RAAN = {np.degrees(el.raan):.4f} deg, argp = {np.degrees(el.argp):.4f} deg, f = {np.degrees(el.f):.4f} deg; "
        f"period {problem.chief.period:.3f} s",
        f"- LVLH frame rate: `{problem.frame_rate}`; frame x radial, y along-track, z orbit normal; km, km/s",
        "- deputies (LVLH at epoch):",
    ]
    for d in problem.deputies:
        lines.append(f"  - `{d.name}` (given as {d.frame}): " + ", ".join(f"{v:.9g}" for v in d.lvlh))
    if problem.description:
        lines += ["", problem.description.strip()]
    return "\n".join(lines)


def summary_markdown(title: str, command: str, problem: Problem, sections: Sequence[tuple[str, str]],
                     terminal_text: str, figures: Sequence[str]) -> str:
    out = [f"# {title}", "",
           f"`{command}` — formopt {__version__}, {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}", "",
           "## Problem", "", problem_section(problem), ""]
    for head, body in sections:
        out += [f"## {head}", "", body.strip(), ""]
    out += ["## Terminal output", "", "```", terminal_text.rstrip(), "```", ""]
    if figures:
        out += ["## Figures", ""]
        for f in figures:
            out += [f"![{f}]({f})", ""]
    return "\n".join(out)


AXES = ("radial", "along_track", "cross_track")


def _m(km) -> str:
    return "-" if km is None or not np.isfinite(km) else f"{1e3 * km:.4g}"


def keeping_table(res: dict) -> str:
    """summary.md's "Long keeping" section: one markdown row per long-keeping deputy (those with
    ``dv_per_year_mps``, formopt.design.keeping.keeping_block): Δv over the horizon and per year,
    the J2 lower bound per year (formopt.keeping_bound) and optimized / bound over the horizon,
    the truth box error per axis against the box, the flown separations. "" when there are none."""
    from ..results import dv_text

    deps = [d for d in res.get("deputies", []) if d.get("dv_per_year_mps") is not None]
    if res.get("type") != "keeping" or not deps:
        return ""
    rows = ["| deputy | Δv (horizon) | Δv per year | J2 lower bound per year | optimized / bound | "
            "max box error r / t / n [m] | box r / t / n [m] | min radial/cross-track distance [m] | min distance [m] |",
            "|---|---|---|---|---|---|---|---|---|"]
    for d in deps:
        t = d.get("truth") or {}
        lb = d.get("dv_per_year_lower_bound") or {}
        mx = t.get("max_box_error_km") if isinstance(t.get("max_box_error_km"), dict) else {}
        tol = d.get("tolerance_km")
        box = (" / ".join(_m(tol.get(a)) for a in AXES) if isinstance(tol, dict)
               else (f"{_m(tol)} (3-D)" if isinstance(tol, (int, float)) else "-"))
        ratio = lb.get("ratio")
        gap = (f"{ratio:.4g}" if ratio is not None else
               ("n/a (bound 0 over the horizon)" if lb.get("dv_mps") == 0 else "-"))
        rows.append(f"| {d['name']} | {dv_text(d.get('total_dv_mps'))} | {dv_text(d['dv_per_year_mps'])} | "
                    f"{dv_text(lb.get('dv_per_year_mps'))} | {gap} | {' / '.join(_m(mx.get(a)) for a in AXES)} | {box} | "
                    f"{_m(t.get('min_rn_separation_km'))} | {_m(t.get('min_separation_km'))} |")
    return "\n".join(rows)
