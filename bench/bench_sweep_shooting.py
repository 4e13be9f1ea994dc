"""Issue 11: the 1000-case truth-shooting sweep end to end (`formopt sweep`, wall clock of the
command), on the local process pool and on a Dask LocalCluster, against the baseline solver
measured in the same run.

The sweep: problems/sweeps/leo_shooting_trade.yaml with its grid made finer (25 inclinations
28.5-98.2 deg x 40 formation sizes 0.2-5 km = 1000 cases; every case solved once and verified in
truth over 10 orbits, the ss correction verified beside it). Baseline: the same sweep with
``design.solver: solver_ipopt_expanded`` (CasADi's derivatives of the SX-expanded NLP: what a
sweep worker used before formopt.nlp.taylor). Checks in the output: every case ok with a truth
drift, and the optimized |dv| of the modes against each other.

    python bench/bench_sweep_shooting.py [--workers 2] [--modes taylor,baseline,dask]
"""
from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent


def sweep_file(folder: Path, solver: str | None) -> Path:
    spec = yaml.safe_load((ROOT / "problems" / "sweeps" / "leo_shooting_trade.yaml").read_text())
    spec["name"] = "leo_shooting_1000"
    spec["base"] = str(ROOT / "problems" / "sso_leo_shooting.yaml")
    spec["grid"] = {"chief.elements.i_deg": [round(float(v), 6) for v in np.linspace(28.5, 98.2, 25)],
                    "deputies[0].projected_circular.rho_km": [round(float(v), 6) for v in np.linspace(0.2, 5.0, 40)]}
    spec.pop("plots", None)
    if solver:
        spec["set"]["design.solver"] = solver
    path = folder / f"sweep_{solver or 'default'}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def run(path: Path, out: Path, workers: int, scheduler: str | None) -> dict:
    cmd = [sys.executable, "-m", "formopt.cli", "sweep", str(path), "--no-plots", "-q", "--out", str(out),
           "--workers", str(workers)] + (["--scheduler", scheduler] if scheduler else [])
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    rows = list(csv.DictReader((out / "cases.csv").open())) if (out / "cases.csv").is_file() else []
    ok = [r for r in rows if r.get("status") == "ok"]
    drift = [float(r["truth_drift_m_per_orbit"]) for r in ok if r.get("truth_drift_m_per_orbit") not in (None, "")]
    return {"wall": wall, "rc": res.returncode, "cases": len(rows), "ok": len(ok), "verified": len(drift),
            "max_drift": max(np.abs(drift)) if drift else float("nan"),
            "dv": {r["case"]: float(r["dv_mps"]) for r in ok if r.get("dv_mps")}, "err": res.stderr.strip()[-300:]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--modes", default="taylor,baseline,dask")
    a = ap.parse_args(argv)
    modes = a.modes.split(",")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for mode in modes:
            solver = "solver_ipopt_expanded" if mode == "baseline" else None
            path = sweep_file(tmp, solver)
            results[mode] = run(path, tmp / f"out_{mode}", a.workers, "local" if mode == "dask" else None)
    ref = results.get("baseline")
    print(f"{a.workers} workers; wall clock of `formopt sweep FILE --workers {a.workers} --no-plots -q` (1000 cases)\n")
    print("| mode | wall s | cases/s | ok / cases | verified in truth | max truth drift m/orbit | vs baseline (time) | max rel. diff of dv vs baseline |")
    print("|---|---|---|---|---|---|---|---|")
    for mode, r in results.items():
        ratio = f"{r['wall'] / ref['wall']:.2f}" if ref else "-"
        diff = "-"
        if ref and mode != "baseline":
            common = [k for k in r["dv"] if k in ref["dv"]]
            diff = f"{max(abs(r['dv'][k] / ref['dv'][k] - 1) for k in common):.1e}" if common else "-"
        name = {"taylor": "default (taylor derivatives), local pool", "baseline": "baseline: solver_ipopt_expanded, local pool",
                "dask": "default, Dask LocalCluster"}.get(mode, mode)
        print(f"| {name} | {r['wall']:.1f} | {r['cases'] / r['wall']:.1f} | {r['ok']}/{r['cases']} | {r['verified']} | "
              f"{r['max_drift']:.4f} | {ratio} | {diff} |")
        if r["rc"] != 0:
            print(f"  ({mode} exited {r['rc']}: {r['err']})")
    if "taylor" in results and "dask" in results:
        print(f"\nDask LocalCluster / local pool: {results['dask']['wall'] / results['taylor']['wall']:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
