"""Sweep throughput: a 1000-case sweep on the local process pool vs the same cases run one after
another in this process (the baseline, measured in the same run).

Case: Sengupta's TH geometry (rho0 = 1 km, rho1 = 0.5, rho2 = 0.1, rho3 = 1.2) on a two-body chief
with r_p = 7100 km, the second-order correction (Eq. 40) and one orbit of truth verification
(before/after, 100 samples): a grid of 10 eccentricities x a Monte Carlo of 100 draws of rho1.
Prints a Markdown table: cases, wall time, cases/s, ratio to the in-process loop.
Run: python bench/bench_sweep.py [--cases N] [--workers W]
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import tempfile
import time

import casadi
import numpy as np

from formopt.sweep import run_sweep, sweep_from_mapping
from formopt.sweep.runner import _payload
from formopt.sweep.worker import run_case

BASE = {
    "name": "bench_base",
    "body": "earth_twobody",
    "chief": {"elements": {"rp_km": 7100.0, "e": 0.1, "i_deg": 45.0, "f_deg": 0.0}},
    "deputies": [{"name": "d", "th_geometry": {"rho0_km": 1.0, "rho1": 0.5, "rho2": 0.1, "rho3": 1.2, "alpha_deg": 0.0, "beta_deg": 0.0}}],
}


def sweep_dict(n_cases: int) -> dict:
    n_e = 10
    return {
        "name": "bench_sweep",
        "problem": BASE,
        "grid": {"chief.elements.e": [float(e) for e in np.linspace(0.0, 0.5, n_e)]},
        "monte_carlo": {"n": max(1, n_cases // n_e), "seed": 1, "perturb": {"deputies[0].th_geometry.rho1": {"normal": 0.02}}},
        "task": "correct",
        "options": {"method": "sengupta", "verify_orbits": 1, "verify_models": ["truth"]},
        "metrics": {"drift_pct": "deputies[0].verify.truth.drift_index_th_nominal_pct", "dv_mps": "deputies[0].dv_norm_mps"},
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--baseline-cases", type=int, default=200, help="cases timed in the in-process loop (a strided subset, scaled)")
    args = ap.parse_args()
    print(f"machine: {platform.platform()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"casadi {casadi.__version__}, numpy {np.__version__}")
    spec = sweep_from_mapping(sweep_dict(args.cases))
    cases = spec.cases()
    # baseline: the same run_case calls in this process, one after another (warm caches)
    run_case(_payload(spec, cases[0], None, 1))
    k = min(args.baseline_cases, len(cases))
    sample = cases[:: max(1, len(cases) // k)][:k]   # every grid point represented (cost grows with e)
    k = len(sample)
    t0 = time.perf_counter()
    for c in sample:
        rec = run_case(_payload(spec, c, None, 1))
        assert rec["status"] == "ok", rec
    loop_rate = k / (time.perf_counter() - t0)
    rows = [("in-process loop, one after another (baseline)", f"{k} (strided, of {len(cases)})", k / loop_rate, loop_rate, 1.0)]
    for label, sched in (("local pool", None), ("Dask LocalCluster", "local")):
        if sched == "local":
            try:
                import dask.distributed  # noqa: F401
            except ImportError:
                continue
        out = tempfile.mkdtemp(prefix="bench_sweep_")
        try:
            t0 = time.perf_counter()
            s = run_sweep(spec, out, workers=args.workers, scheduler=sched, quiet=True, plots=False)
            wall = time.perf_counter() - t0
        finally:
            shutil.rmtree(out, ignore_errors=True)
        assert s["by_status"].get("ok") == len(cases), s["by_status"]
        rate = len(cases) / wall
        rows.append((f"{label}, {args.workers} workers (incl. start-up)", str(len(cases)), wall, rate, rate / loop_rate))
    print()
    print("| executor | cases | wall (s) | cases/s | vs loop |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.2f} | {r[3]:.1f} | {r[4]:.2f} |")


if __name__ == "__main__":
    main()
