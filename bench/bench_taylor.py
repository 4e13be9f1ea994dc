"""Exact derivatives by formopt.nlp.taylor against CasADi's AD, on the shipped problems' NLPs: build
(fresh process, warm kernel cache), solve, iterations and optimum, ratios in the same run.

NLPs: problems/ginn_example1_shooting.yaml (truth shooting, 3 free, 2 orbits x 200 steps) and
problems/keeping_truth_10orbits.yaml (truth keeping, 2 impulses at 0 and 0.5 orbit, no drift over
the 2 orbits after the last, 200 steps per orbit; its two-stage smoothed solve). Each
(NLP, derivatives) pair runs in ``--repeats`` fresh processes; the solve is the second of two in
the process (the first warms Ipopt's allocations); medians are printed.

    python bench/bench_taylor.py [--repeats 3]
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def child(nlp_name: str, derivatives: str) -> dict:
    import numpy as np

    from formopt.design.common import maps_for
    from formopt.nlp import ipopt
    from formopt.problem import load_problem

    cfg = ipopt.load_solver_config("solver_ipopt")
    cfg.expand = False  # what expand: auto resolves to in a command
    cfg.derivatives = derivatives
    if nlp_name == "shooting":
        import formopt.nlp.shooting as S

        S.load_solver_config = lambda name: cfg
        prob = load_problem(ROOT / "problems/ginn_example1_shooting.yaml")
        maps = maps_for(prob, "truth")
        L = max(float(np.linalg.norm(d.lvlh[:3])) for d in prob.deputies)
        t0 = time.perf_counter()
        nlp = S.ShootingNLP(maps, horizon_orbits=2, free=("vx", "vy", "vz"), steps_per_orbit=200, length_km=L)
        build = time.perf_counter() - t0
        walls, its, dv = [], [], []
        for rep in range(2):
            for d in prob.deputies:
                o = nlp.solve(d.lvlh)
                if rep:
                    walls.append(o.solve.wall_s)
                    its.append(o.solve.iterations)
                    dv.append(float(np.linalg.norm(o.x0_lvlh[3:] - d.lvlh[3:])))
        return {"build_s": build, "solve_s": statistics.median(walls), "iterations": its, "dv_kms": dv,
                "derivatives": nlp.derivatives}
    import formopt.nlp.keeping as K

    K.load_solver_config = lambda name: cfg
    prob = load_problem(ROOT / "problems/keeping_truth_10orbits.yaml")
    maps = maps_for(prob, "truth")
    x0 = np.asarray(prob.deputies[0].lvlh, float)
    t0 = time.perf_counter()
    nlp = K.ImpulsiveNLP(maps, kind="keeping", horizon_orbits=10, plan=K.ImpulsePlan(count=2, times_orbits=[0.0, 0.5]),
                         requirement=K.Requirement("no_drift", drift_orbits=2), steps_per_orbit=200,
                         length_km=float(np.linalg.norm(x0[:3])))
    build = time.perf_counter() - t0
    for _ in range(2):
        (o,), r, _ = nlp.solve([x0], [np.zeros((2, 3))])
    return {"build_s": build, "solve_s": r.wall_s, "iterations": [r.iterations], "dv_kms": [o.total_dv_kms],
            "derivatives": nlp.derivatives}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--child", nargs=2)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(child(*a.child)))
        return 0
    rows = {}
    for nlp_name in ("shooting", "keeping"):
        for der in ("casadi", "taylor"):
            runs = []
            for _ in range(a.repeats):
                out = subprocess.run([sys.executable, __file__, "--child", nlp_name, der], capture_output=True, text=True,
                                     cwd=ROOT)
                runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
            rows[(nlp_name, der)] = runs
    print(f"medians of {a.repeats} fresh processes (warm kernel cache); ratios against casadi in this run\n")
    print("| NLP | derivatives | build s | solve s | iterations | optimum dv (m/s) | rel. diff vs casadi | build ratio | solve ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (nlp_name, der), runs in rows.items():
        base = rows[(nlp_name, "casadi")]
        b = statistics.median(r["build_s"] for r in runs)
        s = statistics.median(r["solve_s"] for r in runs)
        b0 = statistics.median(r["build_s"] for r in base)
        s0 = statistics.median(r["solve_s"] for r in base)
        dv, dv0 = runs[0]["dv_kms"], base[0]["dv_kms"]
        diff = max(abs(x / y - 1) for x, y in zip(dv, dv0))
        print(f"| {nlp_name} | {runs[0]['derivatives']} | {b:.3f} | {s:.4f} | {','.join(map(str, runs[0]['iterations']))} | "
              f"{', '.join(f'{1e3 * v:.10g}' for v in dv)} | {diff:.1e} | {b / b0:.2f} | {s / s0:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
