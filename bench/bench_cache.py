"""Memory of repeated solves with varying NLP structure: are the in-process caches bounded?

Solves one problem ``--n`` times in one process, with ``design.steps_per_orbit`` stepping through
``--spo-from`` .. ``--spo-from + --spo-span - 1`` and wrapping around (with a span larger than the
NLP cache limit every solve is a new NLP structure: a new Ipopt build, new RK4 chains; the
wrap-around keeps the size of one structure bounded, as issue 11's 100..200), and prints after each solve its wall time,
the resident set size (VmRSS from /proc/self/status: no psutil) and the entries of every in-process
cache (formopt.cache). The line at the end is the RSS growth from solve 5 to the last one, the
number issue 11 bounds (<= 150 MB at the default limits for 1000 solves).

Examples (each solve of the HCW problem takes ~0.1-0.3 s, of sso_leo_shooting ~3.7 s)::

    python bench/bench_cache.py                                       # 200 HCW solves, spo 100..200, 100..
    python bench/bench_cache.py --problem problems/sso_leo_shooting.yaml --n 30 --verify-orbits 2
    FORMOPT_NLP_CACHE=1000 FORMOPT_CHAIN_CACHE=100000 python bench/bench_cache.py --n 60   # unbounded
"""
from __future__ import annotations

import argparse
import copy
import gc
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rss_mb() -> float:
    """Resident set size of this process in MB (VmRSS, /proc/self/status)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "hcw_reconfig_1to2km.yaml"))
    ap.add_argument("--n", type=int, default=200, help="solves")
    ap.add_argument("--spo-from", type=int, default=100, help="first steps_per_orbit")
    ap.add_argument("--spo-span", type=int, default=101, help="distinct steps_per_orbit values, then wraps "
                    "(default 101: 100..200, the range of issue 11)")
    ap.add_argument("--verify-orbits", type=float, help="override design.verify_orbits (shooting problems)")
    ap.add_argument("--every", type=int, default=10, help="print every k-th solve (and the first 10)")
    args = ap.parse_args(argv)

    import yaml

    import formopt.fastprop  # noqa: F401 - registers its caches (kernel, steps, jit) for the table
    from formopt.cache import CACHES
    from formopt.design import solve_problem
    from formopt.nlp import ipopt
    from formopt.problem import problem_from_mapping

    raw = yaml.safe_load(Path(args.problem).read_text())
    if args.verify_orbits is not None:
        raw["design"]["verify_orbits"] = args.verify_orbits
    print(f"# {Path(args.problem).name}: {args.n} solves, steps_per_orbit {args.spo_from}.."
          f"{args.spo_from + min(args.n, args.spo_span) - 1}; limits: "
          + ", ".join(f"{c.name}={c.limit}" for c in CACHES.values()))
    print(f"# start RSS {rss_mb():.0f} MB")
    names = list(CACHES)
    print(f"{'solve':>5} {'spo':>5} {'status':>7} {'wall_s':>7} {'RSS_MB':>7} {'builds':>6} " + " ".join(f"{n:>6}" for n in names))
    rss = []
    t_all = time.perf_counter()
    for i in range(1, args.n + 1):
        r = copy.deepcopy(raw)
        spo = args.spo_from + (i - 1) % args.spo_span
        r["design"]["steps_per_orbit"] = spo
        t0 = time.perf_counter()
        doc = solve_problem(problem_from_mapping(r, Path(args.problem)))
        wall = time.perf_counter() - t0
        gc.collect()
        rss.append(rss_mb())
        if i <= 10 or i % args.every == 0 or i == args.n:
            print(f"{i:>5} {spo:>5} {doc['status']:>7} {wall:>7.2f} {rss[-1]:>7.0f} {ipopt.build_count():>6} "
                  + " ".join(f"{len(CACHES[n]):>6}" for n in names), flush=True)
    k = min(5, len(rss))
    print(f"# RSS growth solve {k} -> {len(rss)}: {rss[-1] - rss[k - 1]:+.0f} MB (max {max(rss):.0f} MB); "
          f"{time.perf_counter() - t_all:.0f} s total; FORMOPT_NLP_CACHE={os.environ.get('FORMOPT_NLP_CACHE', '(default)')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
