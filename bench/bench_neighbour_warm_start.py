"""Issue 11 item 3: shooting cases of a grid sweep started from the previous case's optimum
(formopt.design.shooting.warm_from_neighbours) against started from the analytical state only,
in ONE process: the grid of problems/sweeps/leo_shooting_trade.yaml made finer (25 inclinations
28.5-98.2 deg x 40 sizes 0.2-5 km, sizes inner), the first N cases run through the sweep worker
(expanded NLP, as a sweep worker with many cases builds it), each mode after the same 10 warm-up
cases. Prints a table with the ratios.

    python bench/bench_neighbour_warm_start.py [--cases 200]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _units(n: int) -> list:
    from formopt.sweep import load_sweep
    from formopt.sweep.runner import submission_units

    spec = load_sweep(ROOT / "problems" / "sweeps" / "leo_shooting_trade.yaml")
    spec.grid = [("chief.elements.i_deg", [float(v) for v in np.linspace(28.5, 98.2, 25)]),
                 ("deputies[0].projected_circular.rho_km", [float(v) for v in np.linspace(0.2, 5.0, 40)])]
    return submission_units(spec, spec.cases()[: n + 10], str(spec.base_source), many_solves=True)


def _run(units: list, neighbours: bool) -> dict:
    from formopt.design import shooting as design_shooting
    from formopt.nlp import shooting as nlp_shooting
    from formopt.sweep.worker import run_case

    stats = []
    orig = nlp_shooting.ShootingNLP.solve

    def solve(self, *args, **kw):
        out = orig(self, *args, **kw)
        stats.append((out.solve.iterations, out.solve.wall_s))
        return out

    nlp_shooting.ShootingNLP.solve = solve
    try:
        design_shooting.warm_from_neighbours(neighbours)
        for u in units[:10]:
            run_case(u)
        stats.clear()
        t0 = time.perf_counter()
        recs = [run_case(u) for u in units[10:]]
        wall = time.perf_counter() - t0
    finally:
        nlp_shooting.ShootingNLP.solve = orig
        design_shooting.warm_from_neighbours(False)
    it = np.array([s[0] for s in stats], float)
    return {"case_ms": 1e3 * wall / len(recs), "iterations": float(it.mean()), "solve_ms": 1e3 * float(np.mean([s[1] for s in stats])),
            "ok": sum(r["status"] == "ok" for r in recs), "n": len(recs),
            "dv": np.array([float(r["metrics"]["dv_mps"]) for r in recs])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=200)
    a = ap.parse_args(argv)
    units = _units(a.cases)
    base = _run(units, False)
    nb = _run(units, True)
    rel = float(np.max(np.abs(nb["dv"] / base["dv"] - 1)))
    print(f"| mode | cases ok | Ipopt iterations / case | Ipopt solve ms / case | whole case ms | ratio (case) |")
    print("|---|---|---|---|---|---|")
    for name, r in (("analytical start (baseline)", base), ("neighbour's optimum", nb)):
        print(f"| {name} | {r['ok']}/{r['n']} | {r['iterations']:.2f} | {r['solve_ms']:.1f} | {r['case_ms']:.1f} | "
              f"{r['case_ms'] / base['case_ms']:.2f} |")
    print(f"\nlargest relative difference of the optimized |dv| between the modes: {rel:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
