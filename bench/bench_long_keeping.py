"""Long-horizon keeping (formopt.nlp.keeping_scp): build and solve times, SCP iterations and
peak RSS of the helix problem (problems/tandemx_helix_90d.yaml) over several horizons, each in
a fresh process (build times include no cache of the process; peak RSS is the child's
ru_maxrss). Run by hand; prints a Markdown table (notes/long_keeping.md).

    python bench/bench_long_keeping.py                 # 10, 30, 90 days
    python bench/bench_long_keeping.py --days 90       # the shipped problem only
    python bench/bench_long_keeping.py --days 1,10 --no-safety

Columns: build = the engine's grid + the chief's truth argument-of-latitude rate (the nominal
curve) and the reference at the samples and nodes; solve = KeepingSCP.solve (linearizations,
including the one-time SX expansion of the segment Functions, subproblem assembly, Clarabel); truth = the plan flown in truth with
formopt.flight.fly (error-controlled) and the box errors there.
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


def child(days: float, safety: bool) -> dict:
    import copy

    import numpy as np
    import yaml

    from formopt.design import keeping as kind
    from formopt.design.common import maps_for
    from formopt.design.spec import parse_design
    from formopt.design.truth import truth_flight
    from formopt.nlp.keeping_scp import Box, KeepingSCP
    from formopt.problem import problem_from_mapping

    raw = copy.deepcopy(yaml.safe_load(open(ROOT / "problems" / "tandemx_helix_90d.yaml")))
    raw["design"]["horizon_days"] = days
    if not safety:
        raw["design"].pop("safety")
    p = problem_from_mapping(raw)
    spec = parse_design(p.sections["design"], p)
    d = p.deputies[0]
    req, plan = spec.requirement, spec.impulses
    t0 = time.perf_counter()
    maps = maps_for(p, spec.model)
    ref = kind.nominal_reference(p, d, spec.horizon_orbits * p.chief.period)
    scp = KeepingSCP(maps, spec.horizon_orbits, plan.times_orbits, box=Box(req.tolerance_km, req.samples_per_orbit,
                     req.from_orbits), steps_per_orbit=spec.nlp_steps_per_orbit, length_km=float(np.linalg.norm(d.lvlh[:3])),
                     min_rn_km=spec.min_rn_separation_km, flow=kind.scp_flow(spec, maps))
    ref_pos = ref.model_positions(scp)
    nodes = ref.node_states(scp)
    build = time.perf_counter() - t0
    out = scp.solve(d.lvlh, None, ref_positions=ref_pos, node_guess=nodes)
    t1 = time.perf_counter()
    imps = [(float(t), dv) for t, dv in zip(out.times_s, out.dv_kms)]
    tr = truth_flight(p, spec, d.lvlh, imps, 1.0, kind.check_flight, reference=ref.for_truth())
    truth_s = time.perf_counter() - t1
    years = spec.horizon_orbits * p.chief.period / (365.25 * 86400)
    return {"days": days, "orbits": spec.horizon_orbits, "impulses": scp.K, "samples": len(ref_pos), "safety": safety,
            "build_s": build, "solve_s": out.wall_s, "scp_iterations": out.iterations, "success": out.success,
            "max_defect_km": out.max_defect_km, "timings_s": out.timings, "truth_s": truth_s,
            "dv_mps": 1e3 * out.total_dv_kms, "dv_per_year_mps": 1e3 * out.total_dv_kms / years,
            "truth_passed": tr.passed, "max_box_error_km": tr.flown.get("max_box_error_km"),
            "min_rn_separation_km": tr.flown.get("min_rn_separation_km"),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", default="10,30,90")
    ap.add_argument("--no-safety", action="store_true")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        print(json.dumps(child(float(a.days), not a.no_safety)))
        return
    rows = []
    for days in [float(x) for x in a.days.split(",")]:
        cmd = [sys.executable, __file__, "--child", "--days", str(days)] + (["--no-safety"] if a.no_safety else [])
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if r.returncode != 0:
            print(f"{days} days: failed: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}")
            continue
        rows.append(json.loads(r.stdout.strip().splitlines()[-1]))
    print("| days | orbits | impulses | box samples | build s | solve s | SCP its | linearize s | subproblem build s | "
          "Clarabel s | truth flight s | peak RSS MB | dv m/s | dv/year m/s | max box error radial / along / cross m | "
          "min rn m | truth |")
    print("|" + "---|" * 17)
    for r in rows:
        t = r["timings_s"]
        e = r["max_box_error_km"] or {}
        print(f"| {r['days']:g} | {r['orbits']:.1f} | {r['impulses']} | {r['samples']} | {r['build_s']:.1f} | "
              f"{r['solve_s']:.1f} | {r['scp_iterations']} | {t['linearize']:.1f} | {t['subproblem_build']:.1f} | "
              f"{t['subproblem_solve']:.1f} | {r['truth_s']:.1f} | {r['peak_rss_mb']:.0f} | {r['dv_mps']:.4f} | "
              f"{r['dv_per_year_mps']:.3f} | {1e3 * e.get('radial', float('nan')):.2f} / "
              f"{1e3 * e.get('along_track', float('nan')):.2f} / {1e3 * e.get('cross_track', float('nan')):.2f} | "
              f"{1e3 * r['min_rn_separation_km']:.1f} | {'pass' if r['truth_passed'] else 'FAIL'} |")


if __name__ == "__main__":
    main()
