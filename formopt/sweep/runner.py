"""Run a sweep: cases -> executor -> ``DIR/cases.csv`` (appended as cases finish), then
``DIR/summary.json`` and the figures.

Nothing lost:
- every finished case is appended to ``cases.csv`` as one whole row (written, flushed and
  fsync'ed before the next), so an interrupted or killed sweep leaves only whole rows (a torn
  last line from a power cut is cut off on the next start);
- re-running the same command reads ``cases.csv`` and skips every case whose key is there
  (``--retry-failed`` re-runs those that did not end "ok"); a grid that only gained values (or a
  larger Monte Carlo n) reuses every finished case, renumbered; a sweep whose cases changed
  otherwise (a grid value removed or changed, set / options / task / base problem edited) is
  refused before anything is touched, naming the field that changed (``DIR/sweep.json`` keeps
  the definition of the last run), so ``cases.csv`` never mixes rows of two sweeps;
- a case that raises or whose worker dies is retried once (``attempts`` = 2, the first error
  in ``retried_after``), then recorded with its error;
- Ctrl-C / SIGTERM: the executor is closed, ``summary.json`` says "interrupted", the exit code
  is 130, and the next run resumes;
- at the end ``cases.csv`` is rewritten sorted by case number (atomically), so its content
  does not depend on the executor or on the order cases finished (timings and worker aside).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import signal
import statistics
import threading
import time
from pathlib import Path
from typing import Optional

from ..executors import make_executor
from ..io import short, to_json, write_file_atomic
from ..progress import CountBar
from .spec import SweepError, SweepSpec, describe_change
from .worker import CALL

BATCH_SIZE = 250    # Monte Carlo propagate cases per vectorized batch (task propagate, method fast)
MANY_SOLVES_CASES = 100  # cases per worker from which NLPs with expand: auto are expanded (notes/engine.md)
TAIL = ["status", "error", "attempts", "retried_after", "wall_s", "builds", "worker"]
TIMING_COLUMNS = ("wall_s", "builds", "worker")   # differ between runs of the same sweep
MAX_ATTEMPTS = 2


class SweepInterrupted(RuntimeError):
    """Ctrl-C or SIGTERM during a sweep; DIR is consistent and resumable."""


def columns(spec: SweepSpec) -> list[str]:
    """The cases.csv header: case, key, the input columns, draw (Monte Carlo), the metrics, then
    status, error, attempts, retried_after, wall_s, builds, worker."""
    draw = ["draw"] if spec.monte_carlo else []
    return ["case", "key"] + spec.input_columns + draw + list(spec.metrics) + TAIL


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def _row(cols: list[str], case, rec: dict, attempts: int, first_error: str) -> list[str]:
    vals = {"case": case.index, "key": case.key, **case.inputs, **rec.get("metrics", {}), "status": rec["status"],
            "error": rec.get("error", ""), "attempts": attempts, "retried_after": first_error,
            "wall_s": rec.get("wall_s"), "builds": rec.get("builds"), "worker": rec.get("worker", "")}
    return [_fmt(vals.get(c)) for c in cols]


def read_journal(path: Path, cols: list[str]) -> dict[str, dict]:
    """Finished rows of an existing cases.csv, by key (cuts a torn last line)."""
    if not path.exists():
        return {}
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        cut = data.rfind(b"\n") + 1
        with open(path, "r+b") as fh:
            fh.truncate(cut)
        data = data[:cut]
    text = data.decode()
    if not text.strip():
        return {}
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    if header != cols:
        raise SweepError(f"{path}: written by a different sweep (its columns differ); use another --out or delete it")
    done = {}
    for row in reader:
        if len(row) == len(cols):
            rec = dict(zip(cols, row))
            done[rec["key"]] = rec
    return done


class Journal:
    """Append-only cases.csv: one whole row per finished case, durable before the next."""

    def __init__(self, path: Path, cols: list[str]):
        self.path = path
        new = not path.exists() or path.stat().st_size == 0
        self.fh = open(path, "a", newline="")
        self.w = csv.writer(self.fh)
        if new:
            self.w.writerow(cols)
            self._sync()

    def _sync(self) -> None:
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def append(self, row: list[str]) -> None:
        self.w.writerow(row)
        self._sync()

    def close(self) -> None:
        self.fh.close()


def _stats(values: list[float]) -> dict:
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return {"n": 0}
    return {"n": len(v), "min": min(v), "max": max(v), "mean": statistics.fmean(v), "median": statistics.median(v)}


def _float(s: str) -> Optional[float]:
    """A csv cell as a number, or None (empty, text, true/false)."""
    try:
        return float(s)
    except ValueError:
        return None


def run_sweep(spec: SweepSpec, out_dir: str | Path, workers: Optional[int] = None, scheduler: Optional[str] = None,
              quiet: bool = False, retry_failed: bool = False, plots: bool = True, say=print) -> dict:
    """Run every unfinished case of ``spec`` into ``out_dir``; returns the summary document.

    Raises :class:`SweepInterrupted` on Ctrl-C / SIGTERM (after leaving ``out_dir`` consistent)."""
    out = Path(out_dir)
    cols = columns(spec)
    journal_path = out / "cases.csv"
    done = read_journal(journal_path, cols)
    cases = spec.cases()
    keys = {c.key for c in cases}
    check_same_sweep(out, spec, done, keys)
    if retry_failed and done:
        keep = {k: r for k, r in done.items() if r["status"] == "ok"}
        if len(keep) != len(done):
            _rewrite(journal_path, cols, list(keep.values()))
        done = keep
    todo = [c for c in cases if c.key not in done]
    t_start = time.perf_counter()
    ex = make_executor(CALL, workers, scheduler) if todo else None   # a bad --scheduler fails before DIR exists
    out.mkdir(parents=True, exist_ok=True)
    write_file_atomic(out / DEFINITION_FILE, to_json(spec.definition()))
    if not quiet:
        where = ex.description if ex else "nothing to run"
        say(f"sweep {spec.name}: {len(cases)} cases ({spec.task}), {len(cases) - len(todo)} already done, "
            f"{len(todo)} to run on {where}")
    bar = CountBar(len(cases), desc=f"sweep {spec.name}", unit="cases", initial=len(cases) - len(todo),
                   quiet=quiet or not todo)
    journal = Journal(journal_path, cols)
    by_key = {c.key: c for c in todo}
    first_err: dict[str, str] = {}
    interrupted = False
    main_thread = threading.current_thread() is threading.main_thread()   # signals only there
    old_term = signal.getsignal(signal.SIGTERM) if main_thread else None

    def _term(signum, frame):
        raise KeyboardInterrupt

    if main_thread:
        signal.signal(signal.SIGTERM, _term)
    n_run = 0
    try:
        base_source = str(spec.base_source) if spec.base_source else None
        many = len(todo) >= MANY_SOLVES_CASES * max(1, workers or os.cpu_count() or 1)
        units = submission_units(spec, todo, base_source, many_solves=many, neighbours=neighbour_warm_start(spec))
        for unit in chunked(units, getattr(ex, "chunk_target", 0)):
            ex.submit(unit)
        while ex is not None and ex.running:
            got = ex.next_result(0.5)
            if got is None:
                continue
            for payload, rec in _unpack(*got):
                case = by_key[payload["key"]]
                attempt = payload.get("attempt", 1)
                if rec["status"] in ("error", "invalid") and attempt < MAX_ATTEMPTS:
                    first_err[case.key] = rec.get("error", "")
                    ex.submit(_payload(spec, case, base_source, attempt + 1))   # retried on its own
                    continue
                journal.append(_row(cols, case, rec, attempt, first_err.get(case.key, "")))
                n_run += 1
                bar.update(rec["status"] == "ok")
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, old_term)
        bar.close()
        journal.close()
        if ex is not None:
            ex.close(cancel=interrupted)
    wall = time.perf_counter() - t_start
    rows = read_journal(journal_path, cols)
    mine = [rows[c.key] for c in cases if c.key in rows]
    summary = _summary(spec, mine, len(cases), wall, n_run, ex, interrupted, len(cases) - len(todo))
    if interrupted:
        write_file_atomic(out / "summary.json", to_json(summary))
        raise SweepInterrupted(f"interrupted: {len(mine)} of {len(cases)} cases done in {out}; run the same command to resume")
    index = {c.key: c.index for c in cases}
    for r in rows.values():   # a case's number in the current file (a grid value added before it shifts it)
        if r["key"] in index:
            r["case"] = str(index[r["key"]])
    _rewrite(journal_path, cols, sorted(rows.values(), key=lambda r: int(r["case"]) if r["case"] else 0))
    figures = []
    if plots and mine:
        from .figures import sweep_figures

        figures = sweep_figures(spec, mine, out)
    summary["figures"] = [p.name for p in figures]
    write_file_atomic(out / "summary.json", to_json(summary))
    return summary


DEFINITION_FILE = "sweep.json"   # the definition (SweepSpec.definition) of the last run into DIR


def check_same_sweep(out: Path, spec: SweepSpec, done: dict, keys: set) -> None:
    """SweepError (one line, naming the field that changed) if ``cases.csv`` holds finished cases
    that ``spec`` does not have: resuming would mix rows of two sweeps under the same case
    numbers. A grid that only gained values, or a larger Monte Carlo n, keeps every old case and
    passes. Nothing in ``out`` is touched."""
    other = [k for k in done if k not in keys]
    if not other:
        return
    old = None
    try:
        old = json.loads((out / DEFINITION_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        pass            # written by an older formopt, or removed: the change cannot be named
    what = describe_change(old, spec.definition())
    raise SweepError(f"{short(str(out), 120)}: cases.csv holds {len(other)} finished case{'s' if len(other) != 1 else ''} "
                     f"this sweep no longer has ({what}); write to another folder, or delete its cases.csv to start again")


def _batchable(spec: SweepSpec) -> bool:
    model = spec.options.get("model", (spec.base.get("propagate") or {}).get("model", "truth"))
    if spec.task != "propagate" or spec.options.get("method") != "fast" or spec.options.get("reference"):
        return False
    from ..models import MODEL_NAMES, get_model

    return model in MODEL_NAMES and get_model(model).fast_propagation


def neighbour_warm_start(spec: SweepSpec) -> bool:
    """Grid sweeps of the solve task start each case's NLP from the previous case's optimum
    (formopt.design.shooting.warm_from_neighbours; ``options.warm_start_from_neighbours: false``
    turns it off, e.g. to make every case's digits independent of the case before it)."""
    return spec.task == "solve" and bool(spec.grid) and spec.options.get("warm_start_from_neighbours", True)


def submission_units(spec: SweepSpec, cases: list, base_source, many_solves: bool = False,
                     neighbours: bool = False) -> list[dict]:
    """What is sent to the executor: one payload per case, except for Monte Carlo propagate
    sweeps with ``method: fast``, where cases that differ only in their deputies (same chief,
    body, options) go in batches of up to BATCH_SIZE, propagated in one vectorized call.
    ``many_solves``: each worker will solve many cases (at least MANY_SOLVES_CASES), so NLPs
    whose solver config says ``expand: auto`` are expanded there (formopt.nlp.ipopt: a slower
    build paid once per worker, 3-7x faster Ipopt iterations). ``neighbours``: the worker
    warm-starts each case from the previous one (:func:`neighbour_warm_start`)."""
    if not _batchable(spec) or BATCH_SIZE <= 1:
        return [dict(_payload(spec, c, base_source, 1), many_solves=many_solves, neighbours=neighbours) for c in cases]
    groups: dict = {}
    for c in cases:
        rest = {k: v for k, v in c.problem.items() if k != "deputies"}
        groups.setdefault(json.dumps(rest, sort_keys=True, default=str), []).append(c)
    units = []
    for members in groups.values():
        for k in range(0, len(members), BATCH_SIZE):
            chunk = members[k:k + BATCH_SIZE]
            if len(chunk) == 1:
                units.append(_payload(spec, chunk[0], base_source, 1))
            else:
                units.append({"index": chunk[0].index, "key": "batch:" + chunk[0].key, "attempt": 1,
                              "batch": [_payload(spec, c, base_source, 1) for c in chunk]})
    return units


MAX_CHUNK = 50  # cases per task at most when an executor asks for chunks (chunked)


def chunked(units: list[dict], target_tasks: int) -> list[dict]:
    """Consecutive single-case units grouped into ``chunk`` units of up to MAX_CHUNK cases, about
    ``target_tasks`` of them (0: no grouping), each run case after case by one worker
    (formopt.sweep.worker.run_case). For executors with a per-task cost that matters beside a
    case of ~10 ms (Dask: scheduling and serialization, measured in notes/engine.md); grid order
    is kept inside a chunk, so the neighbour warm start still sees the previous case."""
    singles = [u for u in units if "batch" not in u]
    if target_tasks <= 0 or len(singles) <= target_tasks:
        return units
    size = max(1, min(MAX_CHUNK, -(-len(singles) // target_tasks)))
    out = [u for u in units if "batch" in u]
    for k in range(0, len(singles), size):
        part = singles[k:k + size]
        out.append(part[0] if len(part) == 1 else
                   {"index": part[0]["index"], "key": "chunk:" + part[0]["key"], "attempt": 1, "chunk": part})
    return out


def _unpack(payload: dict, rec: dict) -> list[tuple[dict, dict]]:
    """(case payload, record) pairs of a returned unit; a batch or chunk that failed as a whole
    (worker died, Dask error) gives its error to each of its cases."""
    for kind in ("batch", "chunk"):
        if kind in payload:
            if kind in rec:
                return list(zip(payload[kind], rec[kind]))
            return [(p, dict(rec, index=p["index"], key=p["key"])) for p in payload[kind]]
    return [(payload, rec)]


def _payload(spec: SweepSpec, case, base_source, attempt: int) -> dict:
    return {"index": case.index, "key": case.key, "problem": case.problem, "base_source": base_source, "task": spec.task,
            "options": spec.options, "metrics": spec.metrics, "attempt": attempt, "many_solves": False}


def _rewrite(path: Path, cols: list[str], rows: list[dict]) -> None:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow([r.get(c, "") for c in cols])
    write_file_atomic(path, buf.getvalue())


def _summary(spec: SweepSpec, rows: list[dict], n_cases: int, wall: float, n_run: int, ex, interrupted: bool,
             skipped: int) -> dict:
    by_status: dict = {}
    for r in rows:
        by_status[r["status"]] = by_status.get(r["status"], 0) + 1
    ok = [r for r in rows if r["status"] == "ok"]
    builds = [int(r["builds"]) for r in rows if r.get("builds") not in ("", None)]
    return {
        "sweep": spec.name, "description": spec.description, "task": spec.task, "options": spec.options,
        "base": str(spec.base_source) if spec.base_source else None,
        "status": "interrupted" if interrupted else ("ok" if len(ok) == n_cases else "incomplete" if len(rows) < n_cases else "some_failed"),
        "cases": n_cases, "finished": len(rows), "by_status": by_status, "rows_of_other_cases": 0,   # always 0: a changed sweep is refused
        "this_run": {"cases_run": n_run, "skipped_finished": skipped, "wall_s": wall,
                     "cases_per_s": n_run / wall if wall > 0 and n_run else None,
                     "executor": ex.description if ex is not None else None},
        "nlp_builds": sum(builds), "grid": {p: v for p, v in spec.grid},
        "monte_carlo": ({"n": spec.monte_carlo.n, "seed": spec.monte_carlo.seed,
                         "perturb": {q.path: {q.kind: list(q.args)} for q in spec.monte_carlo.perturb}} if spec.monte_carlo else None),
        "metrics": {m: {"path": p, **_stats([_float(r[m]) for r in ok])}
                    for m, p in spec.metrics.items()},
        "failures": [{"case": int(r["case"]), "status": r["status"], "error": r["error"]} for r in rows if r["status"] != "ok"][:50],
    }


__all__ = ["run_sweep", "SweepInterrupted", "columns", "read_journal", "check_same_sweep", "TIMING_COLUMNS", "DEFINITION_FILE"]
