"""Issue 12 item 2: the Δv per year to keep (a) the HCW design, (b) the truth-shooting design and
(c) the J2-invariant design of the LEO cluster's deputies in the SAME box (1 % of the relative
orbit about the deputy's nominal curve, problems/leo_cluster_keeping_30d.yaml) on the scp engine.

Each design is the deputy's projected-circular state with the design's insertion impulse as an
``offset`` (so the box's nominal reference stays the projected-circular curve); the insertion
Δv is reported beside the keeping Δv.

    python bench/keeping_designs.py [--days 10] [--deputies pco0.5km_a0 pco1.5km_a180]
"""
from __future__ import annotations

import argparse
import copy
import time

import numpy as np
import yaml

from formopt.corrections import apply
from formopt.design import solve_problem
from formopt.problem import problem_from_mapping

BASE = "problems/leo_cluster_keeping_30d.yaml"
SHOOT = "problems/leo_cluster_keeping.yaml"   # the truth-shooting design of the same cluster


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=float, default=10.0)
    ap.add_argument("--deputies", nargs="+", default=["pco0.5km_a0", "pco1.5km_a180"])
    a = ap.parse_args(argv)
    raw = yaml.safe_load(open(BASE))
    raw["design"]["horizon_days"] = a.days
    shoot = solve_problem(problem_from_mapping(yaml.safe_load(open(SHOOT)))).to_dict()
    shoot_dv = {d["name"]: np.asarray(d["impulses"][0]["dv_mps"]) if d["impulses"] else np.zeros(3)
                for d in shoot["deputies"]}
    prob = problem_from_mapping(raw)
    print(f"| deputy | design | insertion Δv (m/s) | keeping Δv over {a.days:g} days (m/s) | keeping Δv per year (m/s) | "
          f"max box error r / t / n (m) | box (m) | solve s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in a.deputies:
        dep = next(d for d in prob.deputies if d.name == name)
        designs = {"hcw (as given)": np.zeros(3), "truth shooting": shoot_dv[name]}
        try:
            designs["j2_invariant"] = 1e3 * (apply("j2_invariant", prob.chief, dep.lvlh).after[3:] - dep.lvlh[3:])
        except Exception as exc:  # noqa: BLE001 - a refused correction is a row
            print(f"| {name} | j2_invariant | refused: {exc} | | | | | |")
        for label, dv in designs.items():
            r = copy.deepcopy(raw)
            d = next(x for x in r["deputies"] if x["name"] == name)
            if np.any(dv != 0):
                d["offset"] = {"dv_mps": [float(v) for v in dv]}
            r["deputies"] = [d]
            t0 = time.perf_counter()
            doc = solve_problem(problem_from_mapping(r)).to_dict()
            wall = time.perf_counter() - t0
            e = doc["deputies"][0]
            tr = e["truth"]
            err = tr.get("max_box_error_km") or {}
            tol = e.get("tolerance_km") or {}
            print(f"| {name} | {label} | {np.linalg.norm(dv):.6f} | {e['total_dv_mps']:.6f} | {e['dv_per_year_mps']:.4f} | "
                  f"{' / '.join(f'{1e3 * err[k]:.2f}' for k in ('radial', 'along_track', 'cross_track')) if err else '-'} | "
                  f"{' / '.join(f'{1e3 * tol[k]:.1f}' for k in ('radial', 'along_track', 'cross_track')) if isinstance(tol, dict) else tol} | "
                  f"{wall:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
