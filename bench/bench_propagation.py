"""Propagation benchmark: formopt's cached cvodes propagation vs baselines run in the same process.

Case: Ginn Example 1 (chief + deputy 1) in the J2 truth model, 5 orbits, 500 samples.
Accuracy: final relative-position error against a converged RK4 chain (20000 steps/orbit).
Prints a table of median wall times with ratios to the scipy DOP853 baseline (numpy RHS).
Run: python bench/bench_propagation.py [--repeat N]
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from formopt.frames import eci_to_lvlh_batch, gravity_accel
from formopt.models import get_model
from formopt.nlp.transcription import rk4_segment
from formopt.problem import load_problem
from formopt.propagate import propagate

ROOT = Path(__file__).resolve().parent.parent


def timed(fn, repeat):
    fn()  # warm-up (builds and caches CasADi objects)
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()
    P = load_problem(ROOT / "problems" / "ginn_example1.yaml")
    ch, x0, body = P.chief, P.deputies[0].lvlh, P.body
    truth = get_model("truth")
    orbits, spo = 5, 100
    T = orbits * ch.period
    X0 = truth.initial_state(ch, x0)

    seg = rk4_segment(truth, 20000 * orbits)
    xref = np.array(seg(X0, [0, 0, 0], truth.params(ch), 0.0, T)).ravel()
    ref = truth.to_lvlh(ch, None, xref[None])[0][:3]

    def scipy_dop853():
        def f(t, y):
            return np.concatenate([y[3:6], gravity_accel(y[0:3], body), y[9:12], gravity_accel(y[6:9], body)])
        sol = solve_ivp(f, (0, T), X0, method="DOP853", rtol=5e-10, atol=1e-12, t_eval=np.linspace(0, T, orbits * spo + 1))
        return eci_to_lvlh_batch(sol.y[:6].T, sol.y[6:].T, body)[-1, :3]

    cases = [
        ("scipy DOP853, numpy RHS (baseline)", "rtol 5e-10", scipy_dop853),
        ("formopt propagate, cvodes Adams", "tol 1e-12", lambda: propagate(truth, ch, x0, orbits, spo, rtol=1e-12, atol=1e-12).lvlh[-1, :3]),
        ("formopt propagate, cvodes Adams (default)", "tol 1e-13", lambda: propagate(truth, ch, x0, orbits, spo).lvlh[-1, :3]),
        ("RK4 chain (mapaccum), 500 steps/orbit", "fixed step", lambda: truth.to_lvlh(ch, None, np.array(rk4_segment(truth, 500 * orbits)(X0, [0, 0, 0], truth.params(ch), 0.0, T)).ravel()[None])[0][:3]),
        ("formopt propagate hcw, closed-form STM", "analytic", lambda: propagate(get_model("hcw"), ch, x0, orbits, spo, method="analytic").lvlh[-1, :3]),
    ]
    rows = []
    base = None
    for name, setting, fn in cases:
        t, out = timed(fn, args.repeat)
        base = base or t
        err = np.linalg.norm(np.asarray(out) - ref) * 1e6 if "hcw" not in name else float("nan")
        rows.append((name, setting, t * 1e3, t / base, err))
    print(f"Ginn Example 1, deputy 1, truth (J2), {orbits} orbits, {orbits * spo + 1} samples; median of {args.repeat}")
    print(f"| {'method':<44} | {'setting':<10} | {'time ms':>8} | {'vs baseline':>11} | {'error mm':>9} |")
    print(f"|{'-' * 46}|{'-' * 12}|{'-' * 10}|{'-' * 13}|{'-' * 11}|")
    for name, setting, ms, ratio, err in rows:
        print(f"| {name:<44} | {setting:<10} | {ms:>8.2f} | {ratio:>11.3f} | {err:>9.4f} |")


if __name__ == "__main__":
    main()
