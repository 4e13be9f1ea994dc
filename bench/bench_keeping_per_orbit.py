"""Issue 11's scaling check: keeping with one impulse per orbit in truth (problems/
keeping_truth_10orbits.yaml with ``impulses: {every_orbits: 1}``, requirement no_drift over the
last 2 orbits) over 10, 40, 100 and 438 orbits (30 days), each in a fresh process, on the
engine the design picks (scp for periodic schedules) and, for the horizons where it finishes,
the full NLP. Prints a Markdown table: horizon, engine, build s (scp: the grid and the lazily
built CasADi segment functions; full NLP: the NLP build), solve s (the solver's wall time less
that build), solve_problem's wall time (with the truth flight), iterations (scp: SCP
iterations; full NLP: Ipopt iterations), peak RSS of the child process, total Δv, truth drift
after the last impulse, status.

    python bench/bench_keeping_per_orbit.py [--orbits 10,40,100,438] [--full-nlp 10]
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def child(orbits: float, engine: str) -> dict:
    import yaml

    from formopt.design import solve_problem
    from formopt.nlp import keeping_scp
    from formopt.problem import problem_from_mapping

    # the scp engine builds its CasADi segment functions lazily (one per segment shape, cached),
    # inside its first linearization: timed here so that "build" is grid + functions
    fn_s = [0.0]
    seg = keeping_scp.segment_jacobian

    def timed(*a, **k):
        t = time.perf_counter()
        try:
            return seg(*a, **k)
        finally:
            fn_s[0] += time.perf_counter() - t

    keeping_scp.segment_jacobian = timed
    raw = yaml.safe_load((ROOT / "problems" / "keeping_truth_10orbits.yaml").read_text())
    raw["design"]["horizon_orbits"] = orbits
    raw["design"]["impulses"] = {"every_orbits": 1} if engine == "scp" else {
        "count": int(orbits), "times_orbits": [float(k) for k in range(int(orbits))]}
    raw["design"]["engine"] = engine
    t0 = time.perf_counter()
    doc = solve_problem(problem_from_mapping(raw)).to_dict()
    wall = time.perf_counter() - t0
    d = doc["deputies"][0]
    sv = d["solver"]
    build = (doc.get("build_s") or 0.0) + fn_s[0]
    return {"orbits": orbits, "engine": engine, "build_s": build, "wall_s": wall,
            "solve_s": (sv.get("wall_s") or 0.0) - fn_s[0],
            "iterations": sv.get("scp_iterations", sv.get("iterations")),
            "status": doc["status"], "solver_status": sv.get("status"), "impulses": len(d["impulses"]),
            "total_dv_mps": doc["total_dv_mps"], "drift": (d.get("truth") or {}).get("along_track_drift_m_per_orbit"),
            "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbits", default="10,40,100,438")
    ap.add_argument("--full-nlp", default="", help="horizons also solved with the full NLP (e.g. 10)")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(child(float(a.child[0]), a.child[1])))
        return 0
    runs = [(float(o), "scp") for o in a.orbits.split(",") if o]
    runs += [(float(o), "full_nlp") for o in a.full_nlp.split(",") if o]
    print("| orbits | engine | impulses | build s | solve s | solve_problem wall s | iterations | peak RSS MB | Δv m/s | truth drift m/orbit | status |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for orbits, engine in runs:
        out = subprocess.run([sys.executable, __file__, "--child", str(orbits), engine], capture_output=True, text=True,
                             timeout=3600, cwd=ROOT)
        if out.returncode != 0:
            print(f"| {orbits:g} | {engine} | failed: {out.stderr.strip().splitlines()[-1][:120] if out.stderr else out.returncode} |")
            continue
        r = json.loads(out.stdout.strip().splitlines()[-1])
        drift = "-" if r["drift"] is None else f"{r['drift']:.4f}"
        print(f"| {orbits:g} | {engine} | {r['impulses']} | {r['build_s']:.2f} | {r['solve_s']:.1f} | {r['wall_s']:.1f} | "
              f"{r['iterations']} | {r['rss_mb']:.0f} | {r['total_dv_mps']:.7f} | {drift} | {r['status']} ({r['solver_status']}) |",
              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
