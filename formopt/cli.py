"""Command-line interface: ``formopt validate | propagate ...``.

Exit codes: 0 success; 1 a run that failed (solver failure, failed truth check);
2 bad input (malformed problem file, wrong units or values, unknown model): one line on stderr
naming the field. Result files are written atomically (all or nothing) with ``--out DIR``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .constants import ConfigError
from .io import to_json, write_outputs
from .models import MODEL_NAMES, get_model
from .problem import Problem, ProblemError, load_problem
from .propagate import propagate
from .metrics import max_axis_error
from .verify import trajectory_metrics

EXIT_OK, EXIT_FAIL, EXIT_INPUT = 0, 1, 2


class RunFailure(RuntimeError):
    """A run that did not succeed (e.g. Ipopt failure, failed truth check): exit code 1."""


def _model_for(problem: Problem, name: str):
    if name not in MODEL_NAMES:
        raise ConfigError(f"--model: unknown model {name!r} (known: {', '.join(MODEL_NAMES)})")
    return get_model(name, rate=problem.frame_rate) if name == "truth" else get_model(name)


def fmt(x: float, spec: str = ".3f") -> str:
    return "nan" if x is None or not np.isfinite(x) else format(x, spec)


def cmd_validate(args) -> int:
    try:
        p = load_problem(args.file)
    except ProblemError as exc:
        for e in exc.errors:
            print(f"{args.file}: {e}", file=sys.stderr)
        return EXIT_INPUT
    print(f"{args.file}: ok ({p.name}: chief a = {p.chief.a:.3f} km, e = {p.chief.e:.6f}, "
          f"{len(p.deputies)} deput{'y' if len(p.deputies) == 1 else 'ies'})")
    return EXIT_OK


def run_propagate(problem: Problem, model_name: str, orbits: float, samples: int, method: str = "auto",
                  reference: str | None = None) -> dict:
    """Propagate every deputy; with ``reference`` (a model name) also the per-axis max error of
    ``model`` against ``reference`` at the same instants (e.g. --model truth --reference hcw:
    the thesis' "model errors from truth" figures)."""
    model = _model_for(problem, model_name)
    ref_model = _model_for(problem, reference) if reference else None
    deps = []
    for d in problem.deputies:
        tr = propagate(model, problem.chief, d.lvlh, orbits, samples, method=method)
        metrics = trajectory_metrics(tr, problem.chief)
        entry = {"name": d.name, "traj": tr, "metrics": metrics}
        if ref_model is not None:
            rt = propagate(ref_model, problem.chief, d.lvlh, t_s=tr.t, method="auto")
            metrics["reference_model"] = ref_model.name
            metrics["max_error_vs_reference_km"] = max_axis_error(tr.lvlh, rt.lvlh).tolist()
            entry["reference_traj"] = rt
        deps.append(entry)
    return {"problem": problem.name, "model": model.name, "model_description": model.describe(),
            "orbits": orbits, "samples_per_orbit": samples, "deputies": deps}


def cmd_propagate(args) -> int:
    problem = load_problem(args.file)
    spec = problem.propagate
    model = args.model or spec.model
    orbits = args.orbits if args.orbits is not None else spec.orbits
    samples = args.samples if args.samples is not None else spec.samples
    if orbits <= 0:
        raise ConfigError(f"--orbits: expected > 0, got {orbits}")
    if samples < 4:
        raise ConfigError(f"--samples: expected an integer >= 4, got {samples}")
    res = run_propagate(problem, model, orbits, samples, args.method, args.reference)
    tr0 = res["deputies"][0]["traj"]
    print(f"{problem.name}: model {res['model']} ({res['model_description'].split(' -- ')[1]})")
    print(f"span {orbits:g} orbits = {tr0.t[-1]:.1f} s, {len(tr0.t)} samples, LVLH rate: {tr0.frame_rate}, method: {tr0.method}")
    hdr = f"{'deputy':<12} {'x_km':>10} {'y_km':>10} {'z_km':>10} {'drift_m/orb':>12} {'drift@T_m/orb':>14} {'delta_km':>10} {'delta_%':>8}"
    print(hdr)
    print("-" * len(hdr))
    for d in res["deputies"]:
        m, fin = d["metrics"], d["metrics"]["final_lvlh"]
        print(f"{d['name']:<12} {fin[0]:>10.4f} {fin[1]:>10.4f} {fin[2]:>10.4f} "
              f"{fmt(m['along_track_drift_m_per_orbit'], '.2f'):>12} {fmt(m['along_track_drift_m_per_orbit_at_periods'], '.2f'):>14} "
              f"{fmt(m.get('drift_index_km'), '.4f'):>10} {fmt(m.get('drift_index_pct'), '.3f'):>8}")
    print("drift_m/orb: slope of the per-orbit mean of y (secular); drift@T: slope of y at whole periods;"
          " delta: drift index (Sengupta Eq. 50) vs the first orbit repeated")
    if args.reference:
        for d in res["deputies"]:
            ex, ey, ez = d["metrics"]["max_error_vs_reference_km"]
            print(f"{d['name']}: max |{res['model']} - {args.reference}| per axis: x {ex:.4f} km, y {ey:.4f} km, z {ez:.4f} km")
    if args.out:
        doc = {
            "problem": res["problem"], "model": res["model"], "model_description": res["model_description"],
            "units": {"t_s": "s", "lvlh": "km, km/s (chief LVLH: x radial, y along-track, z normal)"},
            "lvlh_frame_rate": tr0.frame_rate, "t_s": tr0.t,
            "deputies": [{"name": d["name"], "lvlh": d["traj"].lvlh, "metrics": d["metrics"],
                          **({"f_rad": d["traj"].f} if d["traj"].f is not None else {})} for d in res["deputies"]],
        }
        write_outputs(args.out, {"result.json": to_json(doc)})
        print(f"wrote {Path(args.out) / 'result.json'}")
    return EXIT_OK


def _coast(problem: Problem, x0, orbits: float):
    """Coast chief and deputy in truth for ``orbits``; return (chief at t_i, deputy LVLH at t_i)."""
    from .elements import Chief

    if orbits <= 0:
        return problem.chief, np.asarray(x0, float)
    tr = propagate(get_model("truth", rate=problem.frame_rate), problem.chief, x0, orbits, 400)
    return Chief.from_eci(problem.body, tr.eci_chief[-1, :3], tr.eci_chief[-1, 3:]), tr.lvlh[-1]


def _verify_pair(chief, before, after, model_name: str, orbits: float, rate: str) -> dict:
    out = {}
    for name in ("truth", model_name):
        model = get_model("truth", rate=rate) if name == "truth" else get_model(name)
        res = {}
        for label, x in (("after", after), ("before", before)):
            tr = propagate(model, chief, x, orbits, 100)
            m = trajectory_metrics(tr, chief)
            res[label] = {k: m[k] for k in ("along_track_drift_m_per_orbit", "along_track_drift_m_per_orbit_at_periods",
                                            "drift_index_km", "drift_index_pct", "sma_difference_m") if k in m}
        out[name] = dict(res["after"], before=res["before"])
        if name == model_name:
            break
    return out


def cmd_correct(args) -> int:
    from .corrections import DERIVED_FOR, CorrectionError, apply

    problem = load_problem(args.file)
    if args.verify_orbits is not None and args.verify_orbits <= 0:
        raise ConfigError(f"--verify-orbits: expected > 0, got {args.verify_orbits}")
    if args.at_orbits < 0:
        raise ConfigError(f"--at-orbits: expected >= 0, got {args.at_orbits}")
    if args.solve_for and args.method != "energy":
        raise ConfigError("--solve-for: only with --method energy")
    deps = []
    for d in problem.deputies:
        chief, x = _coast(problem, d.lvlh, args.at_orbits)
        try:
            c = apply(args.method, chief, x, solve_for=args.solve_for, mean_orbit_term=args.mean_orbit_term, rho0=d.rho0_km)
        except CorrectionError as exc:
            raise ConfigError(f"deputies[{d.name}]: {exc}") from None
        entry = {"name": d.name, "before": c.before, "after": c.after, "dv_kms": c.dv_kms, "predicted": c.predicted}
        if args.verify_orbits:
            entry["verify"] = _verify_pair(chief, c.before, c.after, DERIVED_FOR[args.method], args.verify_orbits, problem.frame_rate)
        deps.append(entry)
    model = DERIVED_FOR[args.method]
    print(f"{problem.name}: method {args.method} ({c.equations}); derived for model '{model}'"
          + (f"; applied after {args.at_orbits:g} orbits of coasting in truth" if args.at_orbits else ""))
    for e in deps:
        print(f"{e['name']}:")
        print("  before  " + " ".join(f"{v: .9e}" for v in e["before"]))
        print("  after   " + " ".join(f"{v: .9e}" for v in e["after"]))
        dv = np.asarray(e["dv_kms"])
        print(f"  dv      {dv[0]: .9e} {dv[1]: .9e} {dv[2]: .9e} km/s  |dv| = {np.linalg.norm(dv) * 1e3:.6f} m/s = {np.linalg.norm(dv):.8g} km/s")
        p = e["predicted"]
        if "roots" in p:
            print(f"  real roots of energy matching for {p['solve_for']}: " + ", ".join(f"{r:.10g}" for r in p["roots"]))
        for k in ("hcw_drift_before_m_per_orbit", "ss_drift_before_m_per_orbit", "periodicity_residual_before",
                  "energy_mismatch_before", "energy_mismatch_after", "Delta", "eps"):
            if k in p:
                print(f"  {k} = {p[k]:.6g}")
        if "verify" in e:
            print(f"  verify over {args.verify_orbits:g} orbits  {'model':<10} {'state':<7} {'drift_m/orb':>12} {'drift@T_m/orb':>14} {'delta_%':>9}")
            for mname, m in e["verify"].items():
                for label, mm in (("before", m["before"]), ("after", m)):
                    print(f"  {'':<26}{mname:<10} {label:<7} {fmt(mm['along_track_drift_m_per_orbit'], '.3f'):>12} "
                          f"{fmt(mm['along_track_drift_m_per_orbit_at_periods'], '.3f'):>14} {fmt(mm.get('drift_index_pct'), '.3f'):>9}")
    if args.out:
        doc = {"method": args.method, "equations": c.equations, "model_derived_for": model, "problem": problem.name,
               "units": "LVLH km, km/s at the problem's epoch (or after --at-orbits of coasting)",
               "at_orbits": args.at_orbits, "lvlh_frame_rate": problem.frame_rate, "deputies": deps}
        write_outputs(args.out, {"result.json": to_json(doc)})
        print(f"wrote {Path(args.out) / 'result.json'}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="formopt", description="Spacecraft formation design and optimization.")
    ap.add_argument("--version", action="version", version=f"formopt {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    v = sub.add_parser("validate", help="check a problem file and report every error with its field path")
    v.add_argument("file")
    v.set_defaults(func=cmd_validate)
    p = sub.add_parser("propagate", help="propagate every deputy with a model and print drift metrics")
    p.add_argument("file")
    p.add_argument("--model", help=f"one of {', '.join(MODEL_NAMES)} (default: the problem's propagate.model)")
    p.add_argument("--orbits", type=float, help="span in chief orbits (default: propagate.orbits)")
    p.add_argument("--samples", type=int, help="samples per chief orbit (default: propagate.samples)")
    p.add_argument("--method", choices=["auto", "integrate", "analytic"], default="integrate",
                   help="integrate (cvodes) or the closed form where the model has one")
    p.add_argument("--reference", help="a second model: report the per-axis max error against it")
    p.add_argument("--out", help="write DIR/result.json")
    p.set_defaults(func=cmd_propagate)
    c = sub.add_parser("correct", help="apply an analytical initial-condition correction to every deputy")
    c.add_argument("file")
    c.add_argument("--method", required=True, choices=["hcw", "vaddi", "ss", "ss2", "th", "sengupta", "energy"])
    c.add_argument("--verify-orbits", type=float, help="propagate before/after in truth and in the method's model")
    c.add_argument("--solve-for", choices=["x", "y", "z", "vx", "vy", "vz"],
                   help="energy: solve the matching condition for this component (all real roots)")
    c.add_argument("--at-orbits", type=float, default=0.0, help="coast this many orbits in truth before correcting")
    c.add_argument("--mean-orbit-term", action="store_true", help="ss: include Example 5's mean-orbit J2 term")
    c.add_argument("--out", help="write DIR/result.json")
    c.set_defaults(func=cmd_correct)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"formopt: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except RunFailure as exc:
        print(f"formopt: failed: {exc}", file=sys.stderr)
        return EXIT_FAIL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
