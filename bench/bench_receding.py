"""Receding-horizon keeping against the one plan, in one process (notes/receding.md).

The helix of problems/tandemx_helix_receding.yaml over ``--orbits`` orbits: the one plan (mode
plan, the scp engine over the whole horizon: the baseline), the closed loop with zero errors, and
``--runs`` closed-loop runs with the shipped TanDEM-X-like errors, all in this process
(workers = 1, so the times are CPU of one core), after one warm-up solve. Prints wall time, plans, SCP iterations and the
Δv, with ratios against the baseline.

    python bench/bench_receding.py [--orbits 6] [--runs 3]
"""
from __future__ import annotations

import argparse
import copy
import time
from pathlib import Path

from formopt.design import solve_problem
from formopt.problem import load_problem, problem_from_mapping

ROOT = Path(__file__).resolve().parent.parent


def _variant(orbits: float, mode: str, runs: int = 1, zero: bool = False):
    p = load_problem(ROOT / "problems" / "tandemx_helix_receding.yaml")
    raw = copy.deepcopy(p.raw)
    d = raw["design"]
    d.pop("horizon_days")
    d["horizon_orbits"] = orbits
    if mode == "plan":
        d.pop("mode")
        d.pop("receding")
    else:
        d["receding"]["runs"] = runs
        if zero:
            d["receding"]["errors"] = {}
    return problem_from_mapping(raw, p.source)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbits", type=float, default=6.0)
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args(argv)
    rows = []
    solve_problem(_variant(min(a.orbits, 2.0), "plan"), workers=1)   # warm-up: imports, segment functions
    for label, prob in [("one plan (baseline)", _variant(a.orbits, "plan")),
                        ("receding, zero errors", _variant(a.orbits, "receding", zero=True)),
                        (f"receding, TanDEM-X errors, {a.runs} runs", _variant(a.orbits, "receding", runs=a.runs))]:
        t0 = time.perf_counter()
        doc = solve_problem(prob, workers=1).to_dict()
        wall = time.perf_counter() - t0
        d = doc["deputies"][0]
        s = d["solver"]
        plans = s.get("cycles", 1)
        its = s.get("iterations") if "cycles" in s else d["solver"].get("scp_iterations")
        rows.append((label, wall, plans, its, d["total_dv_mps"], doc["status"]))
    base_wall, base_dv = rows[0][1], rows[0][4]
    print(f"helix, {a.orbits:g} orbits, plan 3 / execute 1 orbits, one process")
    print("| mode | wall s | ratio | plans | SCP iterations | Δv (mm/s, mean over runs) | Δv ratio | status |")
    print("|---|---|---|---|---|---|---|---|")
    for label, wall, plans, its, dv, st in rows:
        print(f"| {label} | {wall:.2f} | {wall / base_wall:.2f} | {plans} | {its} | {1e3 * dv:.6f} | {dv / base_dv:.6f} | {st} |")


if __name__ == "__main__":
    main()
