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
