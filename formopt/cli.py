"""Command-line interface: ``formopt list [--bodies] | show | validate | propagate | correct | solve | compare | verify | sweep | cache``.

``formopt verify RESULT.json [--orbits N] [--out DIR]`` flies a solve (or compare) result again in
truth from the result alone (:mod:`formopt.refly`): exit 0 when every stored truth figure is
reproduced to 1e-6 relative, 1 when one is not, 2 for a file that is not a re-flyable result.

Exit codes: 0 success; 1 a run that failed (Ipopt failure, failed truth check; for a sweep:
a case that did not end ok); 130 a sweep interrupted (resumable); 2 bad input
(malformed problem file, wrong units or values, unknown model or method): one line on stderr
naming the field. With ``--out DIR`` a command writes ``result.json``, the figures
(``orbit.png``, ``errors.png``, ``dv.png`` for solve/compare, and ``box_errors.png``,
``dv_timeline.png`` for keeping; not with ``--no-plots``) and
``summary.md``, atomically: all files or none.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Optional

import numpy as np

from . import __version__
from .constants import MAX_WORKERS, ConfigError, shipped_dir
from .io import check_out_dir, one_line, to_json, write_outputs
from .metrics import periodic_reference
from .models import MODEL_NAMES
from .problem import Problem, ProblemError, load_problem
from .progress import Progress
from .propagate import Trajectory
from .report.receding import receding_lines
from .results import dv_text
from .tasks import (CORRECT_METHODS, SOLVE_FOR, IntegrationFailure, TaskFailure, correct_document, native_stderr,
                    propagate_document, run_correct, run_propagate)
from .truth_check import trajectory_metrics

EXIT_OK, EXIT_FAIL, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
MAX_VALIDATE_LINES = 20  # formopt validate prints at most this many errors (then a count of the rest)


class RunFailure(RuntimeError):
    """A run that did not succeed (e.g. Ipopt failure, failed truth check): exit code 1."""


class Terminal:
    """Prints lines (unless quiet) and keeps them for summary.md."""

    def __init__(self, quiet: bool = False):
        self.quiet = quiet
        self.lines: list[str] = []

    def __call__(self, text: str = "") -> None:
        for line in str(text).splitlines() or [""]:
            self.lines.append(line)
            if not self.quiet:
                print(line)

    @property
    def text(self) -> str:
        return "\n".join(self.lines)


def fmt(x, spec: str = ".3f") -> str:
    return "nan" if x is None or not np.isfinite(x) else format(x, spec)


def _error_series(label: str, tr: Trajectory, ref_lvlh: Optional[np.ndarray], drift: Optional[float], style="-") -> dict:
    ref = periodic_reference(tr.t, tr.lvlh, tr.period) if ref_lvlh is None else ref_lvlh
    return {"label": label, "t_orbits": tr.t / tr.period, "error_km": tr.lvlh[:, :3] - ref[:, :3],
            "drift_m_per_orbit": drift, "style": style}


def emit(args, out: Terminal, problem: Problem, command: str, doc: dict, figures: dict, sections: list) -> None:
    """Write result.json, figures and summary.md to --out DIR (atomically), if asked."""
    if not getattr(args, "out", None):
        return
    files: dict = {"result.json": to_json(doc)}
    figs = {} if args.no_plots else figures
    files.update(figs)
    from .report.summary import summary_markdown

    out(f"wrote {Path(args.out)}/: " + ", ".join(list(files) + ["summary.md"]))
    files["summary.md"] = summary_markdown(f"formopt {command}: {problem.name}", " ".join(["formopt", command] + args.argv_rest),
                                           problem, sections, out.text, list(figs))
    try:
        write_outputs(args.out, files)
    except Exception as exc:  # noqa: BLE001 - disk full, a figure that cannot be drawn: write_outputs left nothing
        raise RunFailure(f"--out {one_line(args.out, 120)}: writing the results failed, nothing written "
                         f"({type(exc).__name__}: {one_line(exc, 120)})") from None


def _load(path) -> Problem:
    """The problem file, validated whole (its design section too) before any command works on it."""
    p = load_problem(path)
    if "design" in p.sections:
        from .design import parse_design

        parse_design(p.sections["design"], p)
    return p


def _plots():
    from .report import plots

    return plots


# --------------------------------------------------------------------------- list / show / validate
def cmd_list(args) -> int:
    if getattr(args, "bodies", False):
        return _list_bodies()
    folder = shipped_dir("problems")
    for p in sorted(folder.glob("*.yaml")):
        try:
            prob = load_problem(p)
            desc = " ".join(prob.description.split())
            kind = prob.sections.get("design", {}).get("type", "propagate")
            print(f"{p.name:<34} [{kind:<15}] {desc[:100]}")
        except ProblemError as exc:
            print(f"{p.name:<34} [invalid] {one_line(exc, 100)}")
    from .sweep import SweepError, load_sweep

    for p in sorted((folder / "sweeps").glob("*.yaml")):
        try:
            sw = load_sweep(p)
            print(f"{'sweeps/' + p.name:<34} [sweep {sw.task:<9}] {sw.n_cases} cases: {sw.description[:90]}")
        except SweepError as exc:
            print(f"{'sweeps/' + p.name:<34} [invalid] {one_line(exc, 100)}")
    return EXIT_OK


def _list_bodies() -> int:
    """``formopt list --bodies``: every shipped body config (formopt.constants.body_catalogue)."""
    from . import constants

    if not hasattr(constants, "body_catalogue"):
        raise ConfigError("list --bodies: this formopt has no body catalogue (formopt.constants.body_catalogue)")
    print(f"{'name':<20} {'mu_km3_s2':>16} {'re_km':>12} {'j2':>14}  source")
    for name, b in constants.body_catalogue().items():
        print(f"{name:<20} {b.mu:>16.10g} {b.radius:>12.6g} {b.j2:>14.8g}  {one_line(getattr(b, 'source', ''), 80)}")
    return EXIT_OK


def cmd_show(args) -> int:
    import yaml

    from .design import resolved_design
    from .problem import resolved_mapping

    problem = _load(args.file)
    print(yaml.safe_dump(resolved_mapping(problem, _own_fields(resolved_design(problem))), sort_keys=False,
                         default_flow_style=None, width=110), end="")
    return EXIT_OK


def _own_fields(design: Optional[dict]) -> Optional[dict]:
    """The resolved design section with the fields of its own problem type only (the common
    fields and the type's KEYS, formopt.design.registry): a keeping problem shows no shooting
    fields. ``targets`` is the resolved form of ``target``."""
    if design is None:
        return None
    from .design.registry import problem_type
    from .design.spec import COMMON_KEYS

    own = set(COMMON_KEYS) | set(problem_type(design["type"]).KEYS) | {"type"}
    if "target" in own:
        own.add("targets")
    return {k: v for k, v in design.items() if k in own}


def _is_sweep_file(path) -> bool:
    """True for a file that reads as a sweep (fields only sweeps have, none only problems have)."""
    from .io import load_yaml
    from .problem import TOP_KEYS
    from .sweep.spec import SWEEP_KEYS

    try:
        raw = load_yaml(path, "file")
    except ConfigError:  # reported by the problem reader below, as before
        return False
    return (isinstance(raw, dict) and any(k in SWEEP_KEYS - TOP_KEYS for k in raw)
            and not any(k in TOP_KEYS - SWEEP_KEYS for k in raw))


def _validate_sweep(path) -> int:
    """``formopt validate SWEEP.yaml``: the sweep checked as ``formopt sweep`` checks it (its base
    problem and every case's inputs), one line per error."""
    from .sweep import SweepError, load_sweep

    try:
        sw = load_sweep(path)
    except SweepError as exc:
        name = one_line(path, 120)
        print(one_line(f"{name}: {exc}"), file=sys.stderr)
        return EXIT_INPUT
    print(f"{path}: ok (sweep {sw.name}: {sw.n_cases} case{'' if sw.n_cases == 1 else 's'} of task {sw.task})")
    return EXIT_OK


def cmd_validate(args) -> int:
    if _is_sweep_file(args.file):
        return _validate_sweep(args.file)
    try:
        p = load_problem(args.file)
        if "design" in p.sections:
            from .design import parse_design

            parse_design(p.sections["design"], p)
    except ProblemError as exc:
        name = one_line(args.file, 120)
        for e in exc.errors[:MAX_VALIDATE_LINES]:
            print(one_line(e if e.startswith(name) else f"{name}: {e}"), file=sys.stderr)
        if len(exc.errors) > MAX_VALIDATE_LINES:
            print(f"{name}: ... and {len(exc.errors) - MAX_VALIDATE_LINES} more errors", file=sys.stderr)
        return EXIT_INPUT
    print(f"{args.file}: ok ({p.name}: chief a = {p.chief.a:.3f} km, e = {p.chief.e:.6f}, "
          f"{len(p.deputies)} deput{'y' if len(p.deputies) == 1 else 'ies'})")
    return EXIT_OK


# --------------------------------------------------------------------------- propagate
def _report_failures(failures: list) -> None:
    """One line on stderr for a run's failures: the first, and how many more."""
    if failures:
        more = f" (and {len(failures) - 1} more failure{'s' if len(failures) > 2 else ''})" if len(failures) > 1 else ""
        print(one_line(f"formopt: failed: {failures[0]}", 400) + more, file=sys.stderr)


def cmd_propagate(args) -> int:
    check_out_dir(args.out)
    problem = _load(args.file)
    spec = problem.propagate
    model = args.model or spec.model
    orbits = args.orbits if args.orbits is not None else spec.orbits
    samples = args.samples if args.samples is not None else spec.samples
    prog = Progress(args.quiet)
    res = run_propagate(problem, model, orbits, samples, args.method, args.reference, prog)
    prog.done()
    out = Terminal(args.quiet)
    ok = [d for d in res["deputies"] if d["traj"] is not None]
    tr0 = ok[0]["traj"] if ok else None
    desc = res["model_description"].split(" -- ")
    out(f"{problem.name}: model {res['model']} ({desc[1] if len(desc) > 1 else desc[0]})")
    if tr0 is not None:
        err = getattr(tr0, "integration_error_km", None)
        est = "" if err is None else f" (estimated integration error {err * 1e6:.3g} mm)"
        out(f"span {orbits:g} orbits = {tr0.t[-1]:.1f} s, {len(tr0.t)} samples, LVLH rate: {tr0.frame_rate}, "
            f"method: {tr0.method}{est}")
    else:
        out(f"span {orbits:g} orbits: every deputy failed")
    hdr = f"{'deputy':<12} {'x_km':>10} {'y_km':>10} {'z_km':>10} {'drift_m/orb':>12} {'drift@T_m/orb':>14} {'delta_km':>10} {'delta_%':>8}"
    out(hdr)
    out("-" * len(hdr))
    for d in res["deputies"]:
        m, fin = d["metrics"], d["metrics"]["final_lvlh"]
        if d["traj"] is None:
            out(f"{d['name']:<12} FAILED: {m.get('error')}")
            continue
        out(f"{d['name']:<12} {fin[0]:>10.4f} {fin[1]:>10.4f} {fin[2]:>10.4f} "
            f"{fmt(m['along_track_drift_m_per_orbit'], '.2f'):>12} {fmt(m['along_track_drift_m_per_orbit_at_periods'], '.2f'):>14} "
            f"{fmt(m.get('drift_index_km'), '.4f'):>10} {fmt(m.get('drift_index_pct'), '.3f'):>8}")
    out("drift_m/orb: slope of the per-orbit mean of y (secular); drift@T: slope of y at whole periods;"
        " delta: drift index (Sengupta Eq. 50) vs the first orbit (closed) repeated")
    if args.reference:
        for d in res["deputies"]:
            if not d["metrics"].get("max_error_vs_reference_km"):
                continue
            ex, ey, ez = d["metrics"]["max_error_vs_reference_km"]
            out(f"{d['name']}: max |{res['model']} - {args.reference}| per axis: x {ex:.4f} km, y {ey:.4f} km, z {ez:.4f} km")
    doc = propagate_document(res)   # the document of formopt.tasks.run_task / formopt.api.propagate
    figures = {}
    if args.out and not args.no_plots and ok:
        plots = _plots()
        ref_name = f"the {args.reference} model" if args.reference else "each trajectory's own first orbit (closed) repeated"
        series = [{"label": d["name"], "lvlh": d["traj"].lvlh} for d in ok]
        errs = [_error_series(d["name"], d["traj"], d["reference_traj"].lvlh if d["reference_traj"] is not None else None,
                              d["metrics"]["along_track_drift_m_per_orbit"]) for d in ok
                if not (args.reference and d["reference_traj"] is None)]
        figures = {
            "orbit.png": lambda p: plots.orbit_figure(p, series, f"{problem.name}: {res['model']}, {orbits:g} orbits (LVLH, km)"),
            "errors.png": lambda p: plots.errors_figure(p, errs, f"{problem.name}: {res['model']} position minus {ref_name}"),
        }
    sections = [("Model", res["model_description"])]
    for f in res["failures"]:
        out(f"FAILED: {f}")
    emit(args, out, problem, "propagate", doc, figures, sections)
    _report_failures(res["failures"])
    return EXIT_FAIL if res["failures"] else EXIT_OK


# --------------------------------------------------------------------------- correct
def cmd_correct(args) -> int:
    from .corrections import DERIVED_FOR, EQUATIONS

    check_out_dir(args.out)
    problem = _load(args.file)
    model = DERIVED_FOR["ss_mean" if (args.method == "ss" and args.mean_orbit_term) else args.method]
    plot = bool(args.out) and not args.no_plots
    verify_orbits = (5.0 if plot else None) if args.verify_orbits is None else args.verify_orbits  # run_correct checks > 0
    prog = Progress(args.quiet)
    deps = run_correct(problem, args.method, verify_orbits, args.solve_for, args.at_orbits, args.mean_orbit_term, prog,
                       report_verify=bool(args.verify_orbits))
    prog.done()
    out = Terminal(args.quiet)
    out(f"{problem.name}: method {args.method} ({EQUATIONS[args.method]}); derived for model '{model}'"
        + (f"; applied after {args.at_orbits:g} orbits of coasting in truth" if args.at_orbits else ""))
    for e, _ in deps:
        out(f"{e['name']}:")
        out("  before  " + " ".join(f"{v: .9e}" for v in e["before"]))
        out("  after   " + " ".join(f"{v: .9e}" for v in e["after"]))
        out(f"  dv      {dv_text(e['dv_mps'])} (LVLH)  |dv| = {dv_text(e['dv_norm_mps'])}")
        p = e["predicted"]
        if "roots" in p:
            out(f"  real roots of energy matching for {p['solve_for']}: " + ", ".join(f"{r:.10g}" for r in p["roots"]))
        for k in ("periodicity_residual_before", "energy_mismatch_before", "energy_mismatch_after", "Delta", "eps"):
            if k in p:
                out(f"  {k} = {p[k]:.6g}")
        if "drift_after_m_per_orbit" in p:
            n_orb = args.verify_orbits or 5.0
            grow = p.get("drift_growth_m_per_orbit_per_orbit", 0.0) * n_orb  # the model's own O(eps^2) acceleration
            if "drift_before_m_per_orbit" in p:
                out(f"  predicted drift before (in {model}, {n_orb:g} orbits) = {p['drift_before_m_per_orbit'] + grow:.6g} m/orbit")
            pa = p["drift_after_m_per_orbit"] + grow
            out(f"  predicted drift after (in {model}, {n_orb:g} orbits) = {pa:.6g} m/orbit")
        if "verify" in e:
            out(f"  verify over {args.verify_orbits:g} orbits  {'model':<10} {'state':<7} {'drift_m/orb':>12} {'drift@T_m/orb':>14} {'delta_%':>9}")
            for mname, m in e["verify"].items():
                for label, mm in (("before", m["before"]), ("after", m)):
                    if mm.get("failed"):
                        out(f"  {'':<26}{mname:<10} {label:<7} FAILED: {mm.get('reason')} "
                            f"(t = {fmt(mm.get('failed_at_t_s'), '.6g')} s)")
                        continue
                    out(f"  {'':<26}{mname:<10} {label:<7} {fmt(mm.get('along_track_drift_m_per_orbit'), '.3f'):>12} "
                        f"{fmt(mm.get('along_track_drift_m_per_orbit_at_periods'), '.3f'):>14} {fmt(mm.get('drift_index_pct'), '.3f'):>9}")
    doc = correct_document(problem, args.method, deps, at_orbits=args.at_orbits, verify_orbits=args.verify_orbits,
                           mean_orbit_term=args.mean_orbit_term)   # the document of run_task / formopt.api.correct
    figures = {}
    if plot:
        plots = _plots()
        series, errs = [], []
        for e, tj in deps:
            tj = tj or {}
            if ("truth", "after") in tj:
                series.append({"label": f"{e['name']} corrected ({args.method})", "lvlh": tj[("truth", "after")].lvlh})
            if ("truth", "before") in tj:
                series.append({"label": f"{e['name']} before", "lvlh": tj[("truth", "before")].lvlh, "style": "--"})
            for label, style in (("after", "-"), ("before", "--")):
                if (model, label) not in tj or ("truth", label) not in tj:  # a failed propagation (reported in verify)
                    continue
                tt, tm = tj[("truth", label)], tj[(model, label)]
                drift = trajectory_metrics(tt, problem.chief)["along_track_drift_m_per_orbit"]
                errs.append(_error_series(f"{e['name']} {label}", tt, tm.lvlh, drift, style))
        figures = {
            "orbit.png": lambda p: plots.orbit_figure(p, series, f"{problem.name}: truth, {args.method} ICs vs before"),
            "errors.png": lambda p: plots.errors_figure(p, errs, f"{problem.name}: truth minus the {model} solution from the same ICs"),
        }
    sections = [("Method", f"`{args.method}`: {EQUATIONS[args.method]}; derived for the `{model}` model. "
                           f"Verification in `truth` (two-body + J2, LVLH rate `{problem.frame_rate}`) and in `{model}`.")]
    failures = doc["failures"]
    for f in failures:
        out(f"FAILED: {f}")
    if plot and not series:
        figures = {}
    emit(args, out, problem, "correct", doc, figures, sections)
    _report_failures(failures)
    return EXIT_FAIL if failures else EXIT_OK


# --------------------------------------------------------------------------- solve / compare
def _flights(problem: Problem, res: dict):
    """The optimized design of every deputy flown in truth over the horizon and 3 more orbits (shooting:
    over the verification span)."""
    from .flight import fly

    T = problem.chief.period
    H = float(res.get("horizon_orbits") or 1.0)
    span = max(H + 3.0, float(res.get("verify_orbits") or 0.0))  # shooting: the whole verification span
    spo = 100 if problem.chief.e < 0.1 else 1000  # uniform in time: resolve the perigee pass of eccentric chiefs
    out = []
    for d in res["deputies"]:
        imps = [(i["t_s"], np.asarray(i["dv_mps"]) * 1e-3) for i in d.get("impulses", [])]
        try:
            with native_stderr([]):
                fl = fly("truth", problem.chief, d["initial_lvlh"], imps, span * T, tail_orbits=3, samples_per_orbit=spo,
                         rate=problem.frame_rate)
        except (RuntimeError, ArithmeticError, ValueError):  # reported by the truth check already; no figure
            continue
        out.append((d["name"], fl))
    return out


def _solve_figures(problem: Problem, res: dict, strategies: list) -> dict:
    plots = _plots()
    flights = _flights(problem, res)
    series = [{"label": f"{name} optimized", "lvlh": fl.lvlh} for name, fl in flights]
    errs = []
    for name, fl in flights:
        # from the last impulse on: the steady orbit the design settles on, against its first orbit repeated
        k = int(np.searchsorted(fl.t, fl.t_last, side="right")) - 1 if fl.t_last > 0 else 0
        tr = Trajectory(model="truth", t=fl.t[k:], lvlh=fl.lvlh[k:], state=fl.X[k:], period=problem.chief.period,
                        frame_rate=problem.frame_rate, method=fl.propagation_method)
        drift = next((d["truth"].get("along_track_drift_m_per_orbit") for d in res["deputies"] if d["name"] == name), None)
        try:
            errs.append(_error_series(name, tr, None, drift))
        except ValueError:
            pass
    title = f"{problem.name}: {res['type']} in {res['model']}"
    figs = {"orbit.png": lambda p: plots.orbit_figure(p, series, title + " (optimized design flown in truth)"),
            "dv.png": lambda p: plots.dv_figure(p, strategies, title + ": Δv per strategy")}
    if errs:
        figs["errors.png"] = lambda p: plots.errors_figure(
            p, errs, title + ": truth position after the last impulse minus its first orbit (closed) repeated")
    figs.update(plots.keeping_figures(res, title))  # box_errors.png, dv_timeline.png ({} otherwise)
    from .report.receding import receding_figures

    figs.update(receding_figures(res, title))  # receding_distributions.png, receding_envelope.png
    return figs


def _worst(values) -> Optional[float]:
    vals = [v for v in values if v is not None and np.isfinite(v)]
    return float(max(vals, key=abs)) if vals else None


def _strategies(res: dict) -> list:
    out = []
    per_dep = res.get("analytical_methods") or {}
    if per_dep:  # compare: every analytical method as one impulse at t = 0, summed over the deputies
        from .corrections import METHODS

        for m in METHODS:
            rows = [r for rows in per_dep.values() for r in rows if r["method"] == m]
            if rows and all(r["total_dv_mps"] is not None for r in rows):
                out.append({"label": m, "dv_mps": float(sum(r["total_dv_mps"] for r in rows)),
                            "drift_m_per_orbit": _worst(r["truth_drift_m_per_orbit"] for r in rows)})
    an = res.get("analytical") or {}
    if an.get("total_dv_mps") is not None:
        m = an.get("method")
        passed = (an.get("truth") or {}).get("passed") or []
        out.append({"label": "analytical (warm start): " + (", ".join(m) if isinstance(m, list) else str(m)),
                    "dv_mps": an["total_dv_mps"], "passed": all(passed) if passed else None,
                    "drift_m_per_orbit": _worst((an.get("truth") or {}).get("along_track_drift_m_per_orbit", []))})
    out.append({"label": f"optimized ({res['model']})", "dv_mps": res.get("total_dv_mps"), "optimized": True,
                "passed": all(d["truth"].get("passed") for d in res["deputies"]),
                "drift_m_per_orbit": _worst(d["truth"].get("along_track_drift_m_per_orbit") for d in res["deputies"])})
    return out


MAX_IMPULSE_LINES = 20  # a deputy with more impulses prints its SHOWN_IMPULSES largest, then a count of the rest
SHOWN_IMPULSES = 5
AXIS_NAMES = {"radial": "radial", "along_track": "along-track", "cross_track": "cross-track"}


def _solver_label(s: dict) -> str:
    """The solver summary's own name (an Ipopt config, or ``scp (clarabel subproblems)``)."""
    return str(s.get("name") or "solver")


def _shown_impulses(imps: list) -> tuple[list, int]:
    """All impulses when there are at most MAX_IMPULSE_LINES; else the SHOWN_IMPULSES largest in |dv|
    (in time order) and how many are left out."""
    if len(imps) <= MAX_IMPULSE_LINES:
        return list(imps), 0
    norms = [float(np.linalg.norm(i["dv_mps"])) for i in imps]
    keep = sorted(sorted(range(len(imps)), key=lambda k: -norms[k])[:SHOWN_IMPULSES])
    return [imps[k] for k in keep], len(imps) - len(keep)


def _m(km) -> str:
    return f"{fmt(1e3 * km, '.4g')} m" if km is not None else "-"


def _box_lines(d: dict) -> list:
    """The truth box error per axis against the box (a per-axis box: half-sizes; a scalar one:
    the 3-D distance), for a keeping deputy flown in truth."""
    t = d.get("truth") or {}
    mx = t.get("max_box_error_km")
    if not isinstance(mx, dict):
        return []
    tol = d.get("tolerance_km", (t.get("requirement_residual") or {}).get("tolerance_km"))
    if isinstance(tol, dict):
        parts = [f"{AXIS_NAMES.get(a, a)} {_m(v)} of {_m(tol.get(a))}" for a, v in mx.items()]
        return ["  truth max box error per axis: " + ", ".join(parts)]
    parts = [f"{AXIS_NAMES.get(a, a)} {_m(v)}" for a, v in mx.items()]
    dist = (t.get("requirement_residual") or {}).get("box_max_error_km")
    return ["  truth max box error per axis: " + ", ".join(parts)
            + (f"; 3-D {_m(dist)} of {_m(tol)}" if tol is not None and dist is not None else "")]


def _long_keeping_lines(d: dict, min_rn_km: Optional[float] = None) -> list:
    """A long-keeping deputy (formopt.design.keeping.keeping_block): Δv per year and the J2 lower
    bound (formopt.keeping_bound), the truth box error per axis, the flown separations."""
    lines = []
    if d.get("dv_per_year_mps") is not None:
        line = f"  dv per year {dv_text(d['dv_per_year_mps'])}"
        lb = d.get("dv_per_year_lower_bound")
        if isinstance(lb, dict) and lb.get("dv_per_year_mps") is not None:
            r = lb.get("ratio")
            gap = (f"optimized / bound {fmt(r, '.4g')}" if r is not None
                   else f"optimized / bound n/a: the bound over the horizon is {dv_text(lb.get('dv_mps'))}")
            line += f"; J2 lower bound {dv_text(lb['dv_per_year_mps'])} per year ({gap})"
        lines.append(line)
    lines += _box_lines(d)
    t = d.get("truth") or {}
    if t.get("min_rn_separation_km") is not None or t.get("min_separation_km") is not None:
        req = f" (required >= {_m(min_rn_km)})" if min_rn_km is not None else ""
        lines.append(f"  truth min radial/cross-track distance {_m(t.get('min_rn_separation_km'))}{req}; "
                     f"min distance {_m(t.get('min_separation_km'))}")
    return lines


def _solve_lines(out: Terminal, res: dict, min_rn_km: Optional[float] = None) -> None:
    """The solve / compare text (also summary.md's terminal output). ``min_rn_km``: the problem's
    design.safety.min_rn_separation_km, printed beside the flown value."""
    s = res["solver"]
    out(f"{res['problem']}: {res['type']} in model {res['model']}" + (f" ({res['formulation']})" if res.get("formulation") else ""))
    out(f"{_solver_label(s)}: {s['status']}, {s['iterations']} iterations, {s['wall_s']:.3f} s over {s.get('solves', 1)} solve(s)")
    for d in res["deputies"]:
        t = d.get("truth", {})
        drift = t.get("along_track_drift_m_per_orbit")
        what = "mean over the runs" if d.get("mode") == "receding" else ""
        out(f"{d['name']}: total dv {dv_text(d.get('total_dv_mps'))}{' (' + what + ')' if what else ''}; "
            + (f"truth drift {fmt(drift, '.4f')} m/orbit; " if drift is not None else "") + f"passed: {t.get('passed')}")
        out("  initial LVLH " + " ".join(f"{v: .9e}" for v in d["initial_lvlh"]))
        imps = d.get("impulses", [])
        if d.get("mode") == "receding" and imps:
            out("  the first run's executed impulses (every run: result.json runs[]):")
        shown, rest = _shown_impulses(imps)
        for imp in shown:
            out(f"  impulse at t = {imp['t_s']:.3f} s: dv = {dv_text(imp['dv_mps'])}")
        if rest:
            out(f"  ... {rest} more (result.json): {len(imps)} impulses, the {len(shown)} largest shown")
        for line in _long_keeping_lines(d, min_rn_km) if res.get("type") == "keeping" else []:
            out(line)
        for line in receding_lines(d):
            out(line)
        a = d.get("analytical")
        if a:
            out(f"  analytical ({a.get('method')}): dv {dv_text(a.get('total_dv_mps'))}; truth drift "
                f"{fmt((a.get('truth') or {}).get('along_track_drift_m_per_orbit'), '.4f')} m/orbit")
        lb = d.get("lower_bound")
        if lb and lb.get("available"):
            out(f"  lower bound ({lb.get('variant')}): {dv_text(lb['dv_mps'])}; optimized / bound = {fmt(lb.get('ratio'), '.4f')}")
    for f in res.get("failures", []):
        out(f"FAILED: {f}")
    out(f"status: {res['status']}")


def _solver_section_name(s: dict) -> str:
    """summary.md's Solver section: the scp engine by its own name, an Ipopt run by its config."""
    name = _solver_label(s)
    return name if name.startswith("scp") else f"Ipopt (config `{name}`)"


def _min_rn_required(problem: Problem) -> Optional[float]:
    """design.safety.min_rn_separation_km of a keeping problem (validated by parse_design), else None."""
    sf = (problem.sections.get("design") or {}).get("safety")
    v = sf.get("min_rn_separation_km") if isinstance(sf, dict) else None
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _run_design(args, command: str) -> int:
    from .design import compare_problem, solve_problem

    if command == "solve" and args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise ConfigError(f"--workers: expected an integer in [1, {MAX_WORKERS}], got {args.workers}")
    check_out_dir(args.out)
    problem = _load(args.file)
    if "design" not in problem.sections:
        raise ConfigError("design: missing (the problem has no design section to solve)")
    prog = Progress(args.quiet)
    if args.verbose:
        from .nlp.ipopt import set_print_level

        set_print_level(5)
    cmp = compare_problem(problem, prog) if command == "compare" else None
    kw = {"workers": args.workers, "scheduler": args.scheduler} if command == "solve" else {}
    res = (cmp["result"] if cmp else solve_problem(problem, prog, **kw)).to_dict()  # compare: + analytical_methods, comparison
    prog.done()
    out = Terminal(args.quiet)
    _solve_lines(out, res, _min_rn_required(problem))
    if cmp:
        out("")
        out(cmp["text"])
    doc = res   # one document shape: formopt verify reads a compare result.json as a solve one
    figures = _solve_figures(problem, res, _strategies(res)) if args.out and not args.no_plots else {}
    s = res["solver"]
    sections = [("Design", f"type `{res['type']}`, model `{res['model']}`; {res.get('formulation', '')}"),
                ("Solver", f"{_solver_section_name(s)}: status {s['status']}, {s['iterations']} iterations, "
                           f"{s['wall_s']:.3f} s in {s.get('solves', 1)} solve(s)")]
    from .report.summary import keeping_table

    table = keeping_table(res)   # long keeping: Δv per year against the J2 bound, the box in truth
    if table:
        sections.append(("Long keeping", table + "\n\nΔv per year: over the horizon, scaled to 365.25 days; J2 lower bound: "
                         "formopt.keeping_bound (the secular J2 node drift, per year at zero tolerance); "
                         "optimized / bound: over the horizon (n/a when the bound is 0: a box wide enough for the "
                         "horizon's drift); box error: the largest |r - r_ref| per axis flown in truth."))
    emit(args, out, problem, command, doc, figures, sections)
    if res["status"] != "ok":
        raise RunFailure(f"{problem.name}: " + "; ".join(res.get("failures") or ["run failed"]))
    return EXIT_OK


def cmd_solve(args) -> int:
    return _run_design(args, "solve")


def cmd_compare(args) -> int:
    return _run_design(args, "compare")


# --------------------------------------------------------------------------- sweep
def cmd_sweep(args) -> int:
    from .sweep import SweepInterrupted, load_sweep, run_sweep

    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise ConfigError(f"--workers: expected an integer in [1, {MAX_WORKERS}], got {args.workers}")
    check_out_dir(args.out)
    spec = load_sweep(args.file)
    out_dir = Path(args.out) if args.out else Path("out") / "sweeps" / spec.name
    check_out_dir(out_dir)
    out = Terminal(args.quiet)
    try:
        summary = run_sweep(spec, out_dir, args.workers, args.scheduler, quiet=args.quiet, retry_failed=args.retry_failed,
                            plots=not args.no_plots, say=out)
    except SweepInterrupted as exc:
        print(f"formopt: {exc}", file=sys.stderr)
        return EXIT_INTERRUPTED
    run = summary["this_run"]
    rate = f", {run['cases_per_s']:.2f} cases/s" if run["cases_per_s"] else ""
    out(f"{summary['finished']}/{summary['cases']} cases finished ({', '.join(f'{k} {v}' for k, v in sorted(summary['by_status'].items()))}); "
        f"this run {run['cases_run']} in {run['wall_s']:.1f} s{rate}")
    for m, st in summary["metrics"].items():
        if st.get("n"):
            num = dv_text if m.endswith("dv_mps") else (lambda v: format(v, ".6g"))   # a Δv metric (m/s): mm/s below 1 m/s
            out(f"  {m:<28} min {num(st['min'])}  median {num(st['median'])}  max {num(st['max'])}  (n={st['n']})")
    for f in summary["failures"][:5]:
        out(f"  case {f['case']}: {f['status']}: {f['error']}")
    out(f"wrote {out_dir}/: cases.csv, summary.json" + "".join(f", {n}" for n in summary["figures"]))
    if summary["status"] != "ok":
        bad = {k: v for k, v in summary["by_status"].items() if k != "ok"}
        first = summary["failures"][0] if summary["failures"] else None
        print(one_line(f"formopt: failed: {spec.name}: {sum(bad.values())} of {summary['cases']} cases did not end ok ("
                       + ", ".join(f"{k} {v}" for k, v in sorted(bad.items())) + ")"
                       + (f"; first: case {first['case']}: {first['status']}: {first['error']}" if first else ""), 400),
              file=sys.stderr)
        return EXIT_FAIL
    return EXIT_OK


# --------------------------------------------------------------------------- cache
def cmd_cache(args) -> int:
    """``formopt cache info|clear``: the compiled-kernel cache on disk (formopt.jit) and the limits
    of the in-process caches (formopt.cache). Errors (an unusable cache directory, a malformed
    limit variable): one line, exit 2."""
    from . import jit
    from .cache import SPECS, limit_of

    try:
        if args.action == "clear":
            d = jit.cache_dir()
            n, nbytes = jit.clear_disk(d)
            print(f"removed {n} file(s), {nbytes / 1e6:.1f} MB of formopt's compiled libraries and build "
                  f"temporaries from {d} (other files left alone)")
            print("in-process caches live only inside a running formopt process: nothing to clear here")
            return EXIT_OK
        info = jit.disk_info()
        limit_mb = info["limit_bytes"] / 2 ** 20
        print(f"disk cache (compiled kernels, formopt.jit): {info['dir']}"
              + ("" if info["exists"] else " (not created yet)"))
        print(f"  {info['libraries']} librar{'y' if info['libraries'] == 1 else 'ies'}, {info['bytes'] / 2 ** 20:.1f} MB"
              f" of a {limit_mb:.0f} MB limit ({jit.MAX_MB_ENV}; least recently used pruned after each build)")
        if info["temporaries"]:
            print(f"  {info['temporaries']} build temporar{'y' if info['temporaries'] == 1 else 'ies'}, "
                  f"{info['temp_bytes'] / 2 ** 20:.1f} MB (a build in progress, or left by a killed one)")
        print("in-process caches (per process: each formopt process has its own, emptied when it exits):")
        for name, (_, env, desc) in SPECS.items():
            print(f"  {name:<11} at most {limit_of(name):>5} entries ({env}): {desc}")
        return EXIT_OK
    except OSError as exc:
        where = f": {one_line(exc.filename, 120)}" if getattr(exc, "filename", None) else ""
        raise ConfigError(f"cache {args.action}: {exc.strerror or type(exc).__name__}{where}") from None


def cmd_verify(args) -> int:
    """``formopt verify RESULT.json``: re-fly the result's designs in truth (formopt.refly), print
    stored vs recomputed figures per deputy, write DIR/verify.json with --out."""
    from .refly import ResultFileError, verify_lines, verify_result

    check_out_dir(args.out)
    try:
        res = verify_result(args.file, orbits=args.orbits)
    except ResultFileError as exc:
        msg = str(exc)
        raise ResultFileError("--" + msg if msg.startswith("orbits:") else msg) from None
    out = Terminal(args.quiet)
    for line in verify_lines(res):
        out(line)
    if args.out:
        write_outputs(args.out, {"verify.json": to_json(res.to_dict())})
        out(f"wrote {Path(args.out)}/verify.json")
    if not res.agree:
        m = res.max_rel_diff
        raise RunFailure(f"{res.problem}: the re-flown truth figures differ from the stored ones (largest relative "
                         f"difference {'n/a' if m is None else format(m, '.3g')} > {res.rtol:g})")
    return EXIT_OK


# --------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="formopt", description="Spacecraft formation design and optimization.")
    ap.add_argument("--version", action="version", version=f"formopt {__version__}")
    common = _Parser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    common.add_argument("-v", "--verbose", action="store_true", help="show Ipopt's own log")
    outp = _Parser(add_help=False)
    outp.add_argument("--out", help="write result.json, figures and summary.md to DIR (all or nothing)")
    outp.add_argument("--no-plots", action="store_true", help="skip the figures")
    sub = ap.add_subparsers(dest="command", required=True)

    s = sub.add_parser("list", help="the shipped problems, one line each", parents=[common])
    s.add_argument("--bodies", action="store_true", help="the shipped central bodies (mu, radius, J2, source) instead")
    s.set_defaults(func=cmd_list)
    s = sub.add_parser("show", help="print the fully resolved problem (defaults filled in) as YAML", parents=[common])
    s.add_argument("file")
    s.set_defaults(func=cmd_show)
    v = sub.add_parser("validate", help="check a problem or sweep file and report every error with its field path",
                       parents=[common])
    v.add_argument("file")
    v.set_defaults(func=cmd_validate)

    p = sub.add_parser("propagate", help="propagate every deputy with a model and print drift metrics", parents=[common, outp])
    p.add_argument("file")
    p.add_argument("--model", help=f"one of {', '.join(MODEL_NAMES)} (default: the problem's propagate.model)")
    p.add_argument("--orbits", type=float, help="span in chief orbits (default: propagate.orbits)")
    p.add_argument("--samples", type=int, help="samples per chief orbit (default: propagate.samples)")
    p.add_argument("--method", choices=["auto", "integrate", "cvodes", "analytic", "fast"], default=None,
                   help="default: the model's own (truth: compiled Stoermer-Cowell with error control, "
                        "formopt.fastprop; other models: cvodes); integrate / cvodes, analytic (closed form), "
                        "auto (closed form where the model has one), fast (truth)")
    p.add_argument("--reference", help="a second model: report the per-axis max error against it")
    p.set_defaults(func=cmd_propagate)

    c = sub.add_parser("correct", help="apply an analytical initial-condition correction to every deputy", parents=[common, outp])
    c.add_argument("file")
    c.add_argument("--method", required=True, choices=CORRECT_METHODS)
    c.add_argument("--verify-orbits", type=float, help="propagate before/after in truth and in the method's model")
    c.add_argument("--solve-for", choices=SOLVE_FOR,
                   help="energy: solve the matching condition for this component (all real roots)")
    c.add_argument("--at-orbits", type=float, default=0.0, help="coast this many orbits in truth before correcting")
    c.add_argument("--mean-orbit-term", action="store_true", help="ss: include Example 5's mean-orbit J2 term "
                   "(the same as --method ss_mean)")
    c.set_defaults(func=cmd_correct)

    so = sub.add_parser("solve", help="solve the problem's design section with Ipopt and verify in truth", parents=[common, outp])
    so.add_argument("file")
    so.add_argument("--workers", type=int, help="receding-horizon keeping: processes for the Monte Carlo runs (default: the cores)")
    so.add_argument("--scheduler", help="receding-horizon keeping: run the Monte Carlo runs on Dask (tcp://HOST:PORT or 'local')")
    so.set_defaults(func=cmd_solve)
    co = sub.add_parser("compare", help="analytical vs optimized: dv and truth drift per orbit", parents=[common, outp])
    co.add_argument("file")
    co.set_defaults(func=cmd_compare)

    ve = sub.add_parser("verify", help="fly a solve result.json again in truth from the file alone and compare its truth figures",
                        parents=[common])
    ve.add_argument("file", help="a result.json written by formopt solve or compare")
    ve.add_argument("--orbits", type=float, help="shooting: verification span in orbits (default: the result's verify_orbits)")
    ve.add_argument("--out", help="write verify.json (stored and recomputed figures, relative differences) to DIR")
    ve.set_defaults(func=cmd_verify)

    sw = sub.add_parser("sweep", help="run many cases of a base problem (grid / Monte Carlo) on a local pool or Dask",
                        parents=[common])
    sw.add_argument("file", help="a sweep file (see problems/sweeps/)")
    sw.add_argument("--workers", type=int, help="worker processes (default: the number of cores)")
    sw.add_argument("--scheduler", help="run on Dask: tcp://HOST:PORT of a running scheduler, or 'local' for a LocalCluster")
    sw.add_argument("--out", help="results folder (default: out/sweeps/<sweep name>); re-running resumes it")
    sw.add_argument("--no-plots", action="store_true", help="skip the figures")
    sw.add_argument("--retry-failed", action="store_true", help="re-run the cases that did not end ok")
    sw.set_defaults(func=cmd_sweep)

    ca_ = sub.add_parser("cache", help="the compiled-kernel cache on disk: info (location, size, limits) or clear",
                         parents=[common])
    ca_.add_argument("action", choices=["info", "clear"])
    ca_.set_defaults(func=cmd_cache)
    return ap


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block): ``formopt: error: ...``, exit code 2."""

    def error(self, message):
        self.exit(EXIT_INPUT, one_line(f"formopt: error: {self.prog}: {message}", 400) + "\n")


def main(argv=None) -> int:
    """The ``formopt`` command. Never lets a Python traceback reach the user: bad input -> one line,
    exit code 2; a run that failed -> one line, exit code 1; anything unexpected -> one line
    "internal error: ... (please report)", exit code 1 (``FORMOPT_DEBUG=1`` re-raises it)."""
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        args = build_parser().parse_args(argv)
        args.argv_rest = argv[1:] if argv else []
        from .progress import is_quiet, set_quiet

        was_quiet = is_quiet()
        set_quiet(was_quiet or bool(getattr(args, "quiet", False)))  # -q: no progress lines from any layer
        try:
            return args.func(args)
        finally:
            set_quiet(was_quiet)  # a library caller's setting outlives the command
    except SystemExit:
        raise
    except ConfigError as exc:
        print(one_line(f"formopt: error: {exc}", 400), file=sys.stderr)
        return EXIT_INPUT
    except (RunFailure, TaskFailure, IntegrationFailure) as exc:
        print(one_line(f"formopt: failed: {exc}", 400), file=sys.stderr)
        return EXIT_FAIL
    except KeyboardInterrupt:
        print("formopt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except MemoryError:
        print("formopt: failed: out of memory", file=sys.stderr)
        return EXIT_FAIL
    except BrokenPipeError:  # e.g. formopt show x | head
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:  # pragma: no cover
            pass
        return EXIT_FAIL
    except OSError as exc:
        where = f": {one_line(exc.filename, 120)}" if getattr(exc, "filename", None) else ""
        print(one_line(f"formopt: failed: {exc.strerror or type(exc).__name__}{where}", 400), file=sys.stderr)
        return EXIT_FAIL
    except Exception as exc:  # noqa: BLE001 - the last guard: never a traceback
        if os.environ.get("FORMOPT_DEBUG"):
            raise
        print(one_line(f"formopt: internal error: {type(exc).__name__}: {exc} (please report)", 400), file=sys.stderr)
        return EXIT_FAIL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
