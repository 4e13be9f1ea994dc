"""Model errors against the J2 truth model: hcw, ss, ss2, th, nonlinear (and Ginn's mean-orbit
ss_mean / ss2_mean for contrast), 5 and 30 orbits, SSO case and thesis case.

Each deputy starts from the problem file's own LVLH state in every model (as
``formopt propagate FILE --model M --reference truth``); the error is the per-axis maximum
|model - truth| over the span, sampled 100 times per orbit (the truth samples). Prints a markdown
table (the one in notes/ss_models.md) and, with --json FILE, writes the numbers.

Run: python bench/model_errors.py [--orbits 5 30] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from formopt.metrics import max_axis_error
from formopt.models import get_model
from formopt.problem import load_problem
from formopt.propagate import propagate

ROOT = Path(__file__).resolve().parents[1]
CASES = {"SSO (sso_leo_shooting)": ROOT / "problems" / "sso_leo_shooting.yaml",
         "thesis (ginn_example1)": ROOT / "problems" / "ginn_example1.yaml"}
MODELS = ("hcw", "ss", "ss2", "th", "nonlinear", "ss_mean", "ss2_mean")


def model_errors(path, orbits: float, models=MODELS, samples: int = 100) -> dict:
    """{deputy: {model: [max |dx|, |dy|, |dz|] km}} of each model against truth over ``orbits``."""
    prob = load_problem(path)
    out = {}
    for d in prob.deputies:
        tr = propagate(get_model("truth", rate=prob.frame_rate), prob.chief, d.lvlh, orbits, samples)
        row = {}
        for m in models:
            try:
                mt = propagate(get_model(m), prob.chief, d.lvlh, t_s=tr.t, method="auto")
                row[m] = max_axis_error(mt.lvlh, tr.lvlh).tolist()
            except RuntimeError:  # the quadratic mean-orbit model escapes to infinity (ss2_mean, SSO)
                row[m] = None
        out[d.name] = row
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbits", type=float, nargs="+", default=[5.0, 30.0])
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    res = {}
    print("| case | deputy | orbits | " + " | ".join(MODELS) + " |")
    print("|---|---|---|" + "---|" * len(MODELS))
    for case, path in CASES.items():
        for orb in args.orbits:
            r = model_errors(path, orb)
            res[f"{case} {orb:g}"] = r
            for dep, row in r.items():
                cells = ["diverges" if row[m] is None else
                         " / ".join(f"{1e3 * v:.0f}" if v < 1e3 else f"{v:.3g} km" for v in row[m]) for m in MODELS]
                print(f"| {case} | {dep} | {orb:g} | " + " | ".join(cells) + " |")
    print("\ncells: max radial / along-track / cross-track error against truth, m")
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
