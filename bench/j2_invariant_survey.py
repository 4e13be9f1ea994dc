"""Truth evidence for the J2-invariant correction (notes/j2_invariant.md).

1. Per chief (SSO, circular i = 45 deg, e = 0.1 at i = 63 deg, e = 0.3 at i = 50 deg) and seeded
   random 0.5-5 km deputy states: the truth along-track drift (m/orbit, per-orbit mean of y over
   30 orbits, what ``correct --verify-orbits 30`` reports) and the growth of the cross-track
   amplitude over 30 days (a_c max |z / r_c| over the last orbit minus over the first, m) of the hcw, ss,
   ss2 and j2_invariant corrected states; median and max over the states, and Δv.
2. The drift-free condition alone (j2_invariant's ``conditions="along_track"``: mean relative
   longitude rate zero) against ss and ss2 on bench/model_errors.py's 48 random 1-10 km states
   about six circular J2 chiefs (5 orbits, the same seeds and estimator as its --survey).

Run: python bench/j2_invariant_survey.py [--states 8] [--days 30] [--json out.json] [--part 1|2]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from formopt import fastprop
from formopt.constants import load_body
from formopt.corrections import CorrectionError, apply
from formopt.corrections.j2_invariant import j2_invariant_correct
from formopt.elements import Chief, Elements
from formopt.propagate import propagate
from formopt.models import get_model
from formopt.truth_check import trajectory_metrics, verify_in_truth

sys.path.insert(0, str(Path(__file__).resolve().parent))

CHIEFS = {  # name: (a km, e, i deg, argp deg, f deg)
    "SSO e=0.001 i=98.2": (7078.0, 0.001, 98.2, 0.0, 0.0),
    "circular i=45 u=30": (6900.0, 0.0, 45.0, 0.0, 30.0),
    "e=0.1 i=63": (7600.0, 0.1, 63.0, 30.0, 20.0),
    "e=0.3 i=50": (9500.0, 0.3, 50.0, 60.0, 200.0),
}
METHODS = ("hcw", "ss", "ss2", "sengupta", "j2_invariant")


def make_chief(a, e, i, w, f, body=None) -> Chief:
    return Chief.from_elements(body or load_body(), Elements(a=a, e=e, i=np.radians(i), raan=0.3, argp=np.radians(w),
                                                               f=np.radians(f)))


def random_states(chief: Chief, n: int, seed: int = 7, lo: float = 0.5, hi: float = 5.0) -> np.ndarray:
    """n seeded LVLH states, position size uniform in [lo, hi] km (random direction), velocity
    of the HCW scale n rho (random direction)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        rho = rng.uniform(lo, hi)
        d = rng.normal(size=3)
        v = rng.normal(size=3)
        out.append(np.r_[rho * d / np.linalg.norm(d), rho * chief.n * v / np.linalg.norm(v)])
    return np.array(out)


def cross_track_growth_m(chief: Chief, x, days: float, per_orbit: int = 40) -> float:
    """Growth of the cross-track amplitude over a truth flight of ``days`` (m): a_c times
    (max |z / r_c| over the last orbit minus over the first). z / r_c = di sin theta - sin i draan
    cos theta to first order, so the amplitude is not changed by the chief's perigee rotating
    (an eccentric chief's max |z| alone would move with r_c at the latitude of the extremum)."""
    orbits = days * 86400.0 / chief.period
    K = int(np.ceil(orbits))
    tr = fastprop.propagate_truth(chief, x, orbits=K, samples=K * per_orbit + 1, engine="chunk")
    z = np.abs(tr.lvlh[:, 2]) / np.linalg.norm(tr.eci_chief[:, :3], axis=1)
    return float((z[-per_orbit - 1:].max() - z[:per_orbit + 1].max()) * chief.a * 1e3)


def corrected(method: str, chief: Chief, x):
    if method == "j2_invariant_along_track":
        after, _ = j2_invariant_correct(chief, x, "along_track")
        return after
    return apply(method, chief, x).after


def part1(states: int, days: float) -> dict:
    res = {}
    for name, el in CHIEFS.items():
        ch = make_chief(*el)
        X = random_states(ch, states)
        rows = {m: {"drift": [], "growth": [], "dv": []} for m in METHODS + ("j2_invariant_along_track",)}
        failures = 0
        for x in X:
            for m in rows:
                try:
                    xa = corrected(m, ch, x)
                except (CorrectionError, ValueError) as exc:
                    failures += 1
                    print(f"  {name} {m}: {exc}", file=sys.stderr)
                    continue
                _, met = verify_in_truth(ch, xa, 30)
                rows[m]["drift"].append(met["along_track_drift_m_per_orbit"])
                rows[m]["growth"].append(cross_track_growth_m(ch, xa, days))
                rows[m]["dv"].append(float(np.linalg.norm(xa[3:] - x[3:]) * 1e3))
        res[name] = {"rows": rows, "failures": failures, "states": len(X)}
    return res


def part2() -> dict:
    from model_errors import SURVEY_CHIEFS

    body = load_body()
    rng = np.random.default_rng(1)  # model_errors.truth_survey's states, same order
    out = {m: [] for m in ("ss", "ss2", "j2_invariant_along_track", "j2_invariant")}
    for inc, a, u in SURVEY_CHIEFS:
        ch = Chief.from_elements(body, Elements(a=a, e=0.0, i=np.radians(inc), raan=0.3, argp=0.0, f=np.radians(u)))
        for k in range(8):
            rho = (1.0, 3.0, 10.0)[k % 3]
            x = np.r_[rng.uniform(-1, 1, 3) * rho, rng.uniform(-1, 1, 3) * rho * ch.n]
            for m in out:
                try:
                    xa = corrected(m, ch, x)
                except (CorrectionError, ValueError):
                    out[m].append(np.nan)
                    continue
                tr = propagate(get_model("truth"), ch, xa, 5, 100)
                out[m].append(abs(trajectory_metrics(tr, ch)["along_track_drift_m_per_orbit"]))
    return {m: np.array(v) for m, v in out.items()}


def _stats(v) -> str:
    v = np.abs(np.asarray(v, float))
    return f"{np.median(v):.4g} / {np.max(v):.4g}" if v.size else "-"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=8)
    ap.add_argument("--days", type=float, default=30.0)
    ap.add_argument("--part", type=int, choices=(1, 2))
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    dump = {}
    t0 = time.time()
    if args.part in (None, 1):
        r = part1(args.states, args.days)
        print(f"| chief | method | drift m/orbit (30 orbits) median / max of abs | cross-track growth m ({args.days:g} days) "
              f"median / max of abs | Δv m/s median / max |")
        print("|---|---|---|---|---|")
        for name, d in r.items():
            for m, row in d["rows"].items():
                print(f"| {name} | {m} | {_stats(row['drift'])} | {_stats(row['growth'])} | {_stats(row['dv'])} |")
            if d["failures"]:
                print(f"| {name} | (not applicable) | {d['failures']} of {d['states']} state-method pairs | | |")
        dump["part1"] = {k: {m: {q: list(map(float, w)) for q, w in row.items()} for m, row in d["rows"].items()}
                         for k, d in r.items()}
    if args.part in (None, 2):
        r2 = part2()
        n = len(r2["ss"])
        print(f"\n48 random 1-10 km states, six circular J2 chiefs (bench/model_errors.py --survey), |truth drift| m/orbit, 5 orbits")
        print("| method | median | mean | max | not applicable |")
        print("|---|---|---|---|---|")
        for m, v in r2.items():
            ok = v[np.isfinite(v)]
            print(f"| {m} | {np.median(ok):.4g} | {np.mean(ok):.4g} | {np.max(ok):.4g} | {n - ok.size} |")
        at, ss, ss2 = r2["j2_invariant_along_track"], r2["ss"], r2["ss2"]
        print(f"ss2 <= ss in {int(np.sum(ss2 <= ss))} of {n}; along-track j2 < ss in {int(np.sum(at < ss))}, "
              f"< ss2 in {int(np.sum(at < ss2))} of {n}")
        dump["part2"] = {m: v.tolist() for m, v in r2.items()}
    print(f"\n({time.time() - t0:.1f} s)")
    if args.json:
        args.json.write_text(json.dumps(dump, indent=1))


if __name__ == "__main__":
    main()
