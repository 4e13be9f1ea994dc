"""A mission study written against formopt's Python API only (formopt.api; issue 13).

Sun-synchronous LEO chief (a = 7078 km, e = 0.001, i = 98.2 deg), three projected-circular
deputies of 0.5, 1 and 2 km:

1. two analytical corrections (Schweighart-Sedwick ``ss`` and ``sengupta``), flown in truth;
2. truth shooting (velocity only, zero secular along-track drift), warm-started from ``ss``,
   Ipopt options given inline (``solver={"max_iter": 200}``);
3. 10-orbit keeping in truth for the 1 km deputy injected with a 10 m radial and 1 cm/s
   along-track error (``Deputy.offset``);
4. a table of optimized vs analytical dv and truth drift, a pandas DataFrame made from the
   results' own tables (``result.to_dataframe()``; needs ``pip install formopt[pandas]``);
5. a formation-size sweep, 0.2 to 5 km, with a matplotlib plot;
6. the same shooting problem through the YAML path (``problem.to_yaml()`` then ``formopt solve
   FILE --out DIR``): the numbers agree to 1e-9 relative.

    python examples/api_mission_study.py [OUT_DIR] [--sizes 0.2 1 5] [--no-sweep]
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import tempfile
import time
from pathlib import Path

from formopt import api

SIZES_KM = (0.5, 1.0, 2.0)
SWEEP_SIZES_KM = (0.2, 1.0, 5.0)
CORRECTIONS = ("ss", "sengupta")
VERIFY_ORBITS = 10


def chief() -> api.Chief:
    return api.Chief.from_elements(a_km=7078.0, e=0.001, i_deg=98.2, raan_deg=0.0, argp_deg=0.0, f_deg=0.0)


def deputies(sizes=SIZES_KM) -> list:
    return [api.Deputy.projected_circular(rho_km=float(r), alpha_deg=0.0, name=f"pco{r:g}km") for r in sizes]


def shooting_problem(sizes=SIZES_KM) -> api.Problem:
    """Truth shooting of every deputy, warm-started from the ss correction, verified over 10 orbits."""
    design = api.Shooting(model="truth", horizon_orbits=2, free=["vx", "vy", "vz"], warm_start="ss",
                          verify_orbits=VERIFY_ORBITS, length_km=1.0, compare_warm_start=False,
                          truth_check={"drift_m_per_orbit": 0.05})
    return api.Problem(chief=chief(), deputies=deputies(sizes), design=design, name="sso_api_study")


def keeping_problem() -> api.Problem:
    """10-orbit keeping in truth of the 1 km deputy with a 10 m radial, 1 cm/s along-track injection error."""
    d = api.Deputy.projected_circular(rho_km=1.0, name="pco1km").offset(dr_km=[0.010, 0.0, 0.0], dv_mps=[0.0, 0.01, 0.0])
    design = api.Keeping(model="truth", warm_start="hcw", horizon_orbits=10, impulses={"count": 2, "times_orbits": [0.0, 0.5]},
                         requirement={"type": "no_drift", "drift_orbits": 2}, truth_check={"drift_m_per_orbit": 0.05})
    return api.Problem(chief=chief(), deputies=[d.named("pco1km_injected")], design=design, name="sso_api_keeping")


def corrections(problem: api.Problem) -> dict:
    """method -> its CorrectionResult (every deputy corrected, flown in truth over VERIFY_ORBITS)."""
    return {m: api.correct(problem, m, verify_orbits=VERIFY_ORBITS, verify_models=["truth"]) for m in CORRECTIONS}


def table(shoot, corr: dict, keep=None):
    """One row per deputy (a pandas DataFrame from the results' own tables, ``to_dataframe()``):
    optimized and analytical dv (m/s) and truth drift (m/orbit)."""
    import pandas as pd

    opt = shoot.to_dataframe("deputies")
    df = pd.DataFrame({"deputy": opt["deputy"], "design": "truth shooting", "dv_opt_mps": opt["total_dv_mps"],
                       "drift_opt_m_per_orbit": opt["truth_drift_m_per_orbit"]})
    for m, res in corr.items():
        c = res.to_dataframe()[["deputy", "dv_norm_mps", "truth_drift_after_m_per_orbit"]]
        df = df.merge(c.rename(columns={"dv_norm_mps": f"dv_{m}_mps", "truth_drift_after_m_per_orbit": f"drift_{m}_m_per_orbit"}),
                      on="deputy", how="left")
    if keep is not None:
        k = keep.to_dataframe("deputies")
        rows = [{"deputy": r["deputy"], "design": "keeping 10 orbits", "dv_opt_mps": r["total_dv_mps"],
                 "drift_opt_m_per_orbit": r["truth_drift_m_per_orbit"], f"dv_{r['analytical_method']}_mps": r["analytical_dv_mps"],
                 f"drift_{r['analytical_method']}_m_per_orbit": r["analytical_truth_drift_m_per_orbit"]}
                for r in k.to_dict(orient="records")]
        df = pd.concat([df, pd.DataFrame(rows)], ignore_index=True)
    return df


def records(df) -> list[dict]:
    """The table's rows as plain dicts, the cells a row does not have (NaN) left out (table.json)."""
    return [{k: (float(v) if isinstance(v, float) else v) for k, v in r.items() if not (isinstance(v, float) and math.isnan(v))}
            for r in df.to_dict(orient="records")]


def size_sweep(out_dir: Path, sizes=SWEEP_SIZES_KM, workers: int = 1) -> list[dict]:
    """Truth shooting of one projected-circular deputy per size (formopt.api.sweep); the rows of cases.csv."""
    base = shooting_problem((1.0,))
    spec = {"name": "sso_api_size_sweep", "problem": base, "task": "solve",
            "grid": {"deputies[0].projected_circular.rho_km": [float(r) for r in sizes]},
            "metrics": {"dv_mps": "total_dv_mps", "truth_drift_m_per_orbit": "deputies[0].truth.along_track_drift_m_per_orbit",
                        "ss_dv_mps": "deputies[0].analytical.total_dv_mps",
                        "ss_drift_m_per_orbit": "deputies[0].analytical.truth.along_track_drift_m_per_orbit"}}
    summary = api.sweep(spec, out_dir, workers=workers, plots=False)
    with open(Path(out_dir) / "cases.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    if summary["by_status"].get("ok", 0) != len(sizes):
        raise RuntimeError(f"sweep: {summary['by_status']}")
    return rows


def plot_sweep(rows: list[dict], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    rho = [float(r["deputies[0].projected_circular.rho_km"]) for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    ax[0].loglog(rho, [1e3 * float(r["dv_mps"]) for r in rows], "o-", label="truth shooting")
    ax[0].loglog(rho, [1e3 * float(r["ss_dv_mps"]) for r in rows], "s--", label="ss correction")
    ax[0].set(xlabel="rho (km)", ylabel="insertion |dv| (mm/s)")
    ax[0].legend()
    ax[1].semilogx(rho, [float(r["truth_drift_m_per_orbit"]) for r in rows], "o-", label="truth shooting")
    ax[1].semilogx(rho, [float(r["ss_drift_m_per_orbit"]) for r in rows], "s--", label="ss correction")
    ax[1].set(xlabel="rho (km)", ylabel="truth drift (m/orbit)")
    ax[1].legend()
    for a in ax:   # label the sizes themselves: the log axis' minor tick labels overlap
        a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        a.set_xticks(rho, [f"{r:g}" for r in rho])
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def via_yaml(problem: api.Problem, out_dir: Path) -> dict:
    """The problem through the YAML path: to_yaml() to a file, ``formopt solve FILE --out DIR``
    (formopt.cli.main, in this process); the result.json document."""
    from formopt.cli import main

    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{problem.name}.yaml"
    problem.to_yaml(path)
    rc = main(["solve", str(path), "--out", str(out_dir / "cli"), "--no-plots", "-q"])
    if rc != 0:
        raise RuntimeError(f"formopt solve {path}: exit {rc}")
    return json.loads((out_dir / "cli" / "result.json").read_text())


def key_numbers(doc) -> dict:
    """The figures compared between the API and the YAML path (name -> float)."""
    out = {"total_dv_mps": doc["total_dv_mps"]}
    for d in doc["deputies"]:
        out[f"{d['name']}.total_dv_mps"] = d["total_dv_mps"]
        out[f"{d['name']}.truth_drift_m_per_orbit"] = d["truth"]["along_track_drift_m_per_orbit"]
        if d.get("analytical"):
            out[f"{d['name']}.analytical_dv_mps"] = d["analytical"]["total_dv_mps"]
    return out


def max_relative_difference(a: dict, b: dict) -> float:
    if set(a) != set(b):
        raise ValueError(f"different figures: {sorted(set(a) ^ set(b))}")
    return max(abs(a[k] - b[k]) / max(abs(a[k]), abs(b[k]), 1e-300) for k in a)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", help="output folder (default: a temporary folder)")
    ap.add_argument("--sizes", type=float, nargs="+", default=list(SWEEP_SIZES_KM), help="sweep sizes rho (km)")
    ap.add_argument("--no-sweep", action="store_true", help="skip the size sweep")
    args = ap.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="formopt_api_study_"))
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    shoot_p = shooting_problem()
    corr = corrections(shoot_p)
    shoot = api.solve(shoot_p, solver={"max_iter": 200})
    keep = api.solve(keeping_problem())
    df = table(shoot, corr, keep)
    print(df.to_string())
    (out / "table.json").write_text(json.dumps(records(df), indent=1))
    if not args.no_sweep:
        srows = size_sweep(out / "sweep", args.sizes)
        print("sweep plot:", plot_sweep(srows, out / "size_sweep.png"))
    cli_doc = via_yaml(shoot_p.replace(design=shoot_p.design.replace(solver={"name": "solver_ipopt", "options": {"max_iter": 200}})),
                       out / "yaml_path")
    diff = max_relative_difference(key_numbers(shoot), key_numbers(cli_doc))
    print(f"API vs YAML + CLI: max relative difference {diff:.3g} ({'ok' if diff <= 1e-9 else 'MISMATCH'})")
    print(f"status: shooting {shoot.status}, keeping {keep.status}; {time.perf_counter() - t0:.1f} s; outputs in {out}")
    return 0 if diff <= 1e-9 and shoot.status == "ok" and keep.status == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
