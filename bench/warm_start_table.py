"""Which analytical correction is the best default warm start for each NLP model?

For every model an NLP can be posed in, every analytical method is applied to a reference set of
deputy states about a reference set of chiefs (circular and eccentric, several inclinations), the
corrected state is flown in that model (in truth for ``truth``) and its secular along-track drift
is measured the way every result reports it (``formopt.truth_check.trajectory_metrics``). The default
warm start of a model is the method with the smallest geometric-mean |drift| over the chiefs the
model applies to (circular-chief models: the circular chiefs only); methods that refuse a state or whose
model diverges count as failures for that case and cannot be chosen unless every method fails.

    python bench/warm_start_table.py [--orbits 10] [--models truth ...] [--markdown FILE]

Prints one table per model (geometric mean, median and max |drift| in m/orbit, failures) and the chosen default.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from formopt.constants import load_body
from formopt.corrections import METHODS, CorrectionError, apply
from formopt.corrections.hcw import projected_circular
from formopt.elements import Chief, Elements
from formopt.models import MODEL_NAMES, get_model
from formopt.propagate import propagate
from formopt.truth_check import trajectory_metrics

# (label, a_km, e, i_deg, argp_deg, f_deg): perigee >= 6878 km for every chief
CHIEFS = [
    ("LEO i=28.5 circ", 6878.0, 0.0, 28.5, 0.0, 0.0),
    ("LEO i=45 circ", 6900.0, 0.0, 45.0, 0.0, 0.0),
    ("SSO i=98.2 e=.001", 7078.0, 0.001, 98.2, 0.0, 0.0),
    ("LEO i=63.4 circ", 7178.0, 0.0, 63.4, 0.0, 30.0),
    ("e=0.1 i=45", 7700.0, 0.1, 45.0, 30.0, 0.0),
    ("e=0.4 i=63.4", 11500.0, 0.4, 63.4, 270.0, 0.0),
    ("e=0.7 i=28.5", 23000.0, 0.7, 28.5, 0.0, 180.0),
]
CIRCULAR_E = 0.01
SIZES_KM = (0.5, 2.0)
PHASES_DEG = (0.0, 90.0)
NLP_MODELS = list(MODEL_NAMES)


def deputies(chief: Chief):
    """Projected-circular HCW states (sizes x phases) and one leader-follower state."""
    n = chief.n
    out = [(f"pco {r} km {p:g} deg", projected_circular(r, np.radians(p), n)) for r in SIZES_KM for p in PHASES_DEG]
    out.append(("leader-follower 1 km", np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])))
    return out


def drift(model_name: str, chief: Chief, x: np.ndarray, orbits: float) -> float:
    model = get_model("truth") if model_name == "truth" else get_model(model_name)
    tr = propagate(model, chief, x, orbits, 100)
    d = trajectory_metrics(tr, chief)["along_track_drift_m_per_orbit"]
    if d is None or not np.isfinite(d):
        raise RuntimeError("no finite drift")
    return float(d)


def run(orbits: float, models=None) -> dict:
    body = load_body()
    table = {}
    for model_name in models or NLP_MODELS:
        circ_only = get_model(model_name).circular_chief
        rows = {m: [] for m in METHODS}
        fails = {m: 0 for m in METHODS}
        for label, a, e, i, w, f in CHIEFS:
            if circ_only and e > CIRCULAR_E:
                continue
            chief = Chief.from_elements(body, Elements(a, e, np.radians(i), 0.0, np.radians(w), np.radians(f)))
            for _dl, x in deputies(chief):
                for m in METHODS:
                    try:
                        xc = apply(m, chief, x).after
                        rows[m].append(abs(drift(model_name, chief, xc, orbits)))
                    except (CorrectionError, RuntimeError, ValueError):
                        fails[m] += 1
        table[model_name] = {m: (gmean(v), np.median(v) if v else np.nan, np.max(v) if v else np.nan, fails[m], len(v))
                             for m, v in rows.items()}
    return table


def gmean(v) -> float:
    """Geometric mean of |drift| (floored at 1 um/orbit): scale-free across formation sizes and
    chiefs, so neither the largest formation nor the most eccentric chief alone decides."""
    return float(np.exp(np.mean(np.log(np.maximum(v, 1e-6))))) if v else np.nan


def choose(stats: dict) -> str:
    """The method with the smallest geometric-mean |drift| among those that never failed."""
    ok = {m: s for m, s in stats.items() if s[3] == 0 and s[4] > 0}
    pool = ok or {m: s for m, s in stats.items() if s[4] > 0}
    return min(pool, key=lambda m: (pool[m][0], pool[m][2]))


def markdown(table: dict, orbits: float) -> str:
    lines = [f"Reference set: {len(CHIEFS)} chiefs x {len(SIZES_KM) * len(PHASES_DEG) + 1} deputies, "
             f"{orbits:g} orbits, |secular along-track drift| in m/orbit (geometric mean / median / max), failures.", ""]
    for model_name, stats in table.items():
        lines += [f"### {model_name}: default warm start `{choose(stats)}`", "",
                  "| method | geometric mean | median | max | failed |", "|---|---|---|---|---|"]
        for m, (gm, med, mx, nf, _n) in stats.items():
            lines.append(f"| {m} | {gm:.4g} | {med:.4g} | {mx:.4g} | {nf} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbits", type=float, default=10.0)
    ap.add_argument("--markdown", help="also write the tables to this file")
    ap.add_argument("--models", nargs="+", choices=NLP_MODELS, help="only these models (default: every NLP model)")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    table = run(a.orbits, a.models)
    text = markdown(table, a.orbits)
    print(text)
    print({m: choose(s) for m, s in table.items()})
    print(f"({time.perf_counter() - t0:.1f} s)", file=sys.stderr)
    if a.markdown:
        with open(a.markdown, "w") as fh:
            fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
