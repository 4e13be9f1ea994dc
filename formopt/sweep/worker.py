"""One sweep case, run in a worker process (local pool or Dask worker).

``run_case(payload)`` never raises: whatever happens becomes the returned record's ``status``
("ok", "failed": the run finished but its own check failed, e.g. a truth check or Ipopt;
"invalid": the case's problem is bad input, e.g. a perigee below the surface; "error": anything
else that raised). Workers keep formopt's caches (CasADi integrators, NLPs) between cases, so a
shape is built once per worker process, not once per case: ``builds`` in the record counts the
NLP builds this case paid for.
"""
from __future__ import annotations

import math
import os
import socket
import time
import traceback

from ..constants import ConfigError
from .spec import get_path

CALL = "formopt.sweep.worker:run_case"   # the case function the executors run (formopt.executors)
FAULT_ENV = "FORMOPT_SWEEP_FAULT"   # tests only: "exit:<case index>" makes that case's first attempt kill its worker


def _scalar(v):
    if v is None or isinstance(v, (bool, int, str)):
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f if math.isfinite(f) else None


def _builds() -> int:
    from ..nlp.ipopt import build_count

    return build_count()


def _record(payload: dict, doc: dict, rec: dict) -> None:
    """Status and metrics of a finished task document into ``rec``."""
    status = doc.get("status", "ok")
    if status != "ok":
        rec["status"] = "failed"
        rec["error"] = "; ".join(doc.get("failures") or [str(status)])[:500]
    missing = []
    for col, path in payload["metrics"].items():
        try:
            rec["metrics"][col] = _scalar(get_path(doc, path))
        except KeyError as exc:
            rec["metrics"][col] = None
            missing.append(str(exc.args[0]))
    if missing and rec["status"] == "ok":
        rec["status"], rec["error"] = "error", "metric path not in the result: " + "; ".join(missing)


def _failed(rec: dict, exc: BaseException) -> None:
    from ..problem import ProblemError

    if isinstance(exc, (ProblemError, ConfigError)):
        rec["status"], rec["error"] = "invalid", " ".join(str(exc).split())[:500]
        return
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno}" if tb else ""
    rec["status"], rec["error"] = "error", f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:480] + where


def _new_record(payload: dict) -> dict:
    return {"index": payload["index"], "key": payload["key"], "status": "ok", "error": "", "metrics": {},
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def case_options(task: str, options: dict) -> dict:
    """A sweep case's task options: a solve case solves once (no second solve from the given
    state to compare warm and cold starts) unless the sweep's options ask for it with
    ``compare_warm_start: true``, and runs the Monte Carlo runs of a receding-horizon design in
    the worker itself (``workers: 1``: a sweep worker is a daemon process, which cannot start a
    pool of its own; the sweep's cases are the parallelism)."""
    options = {k: v for k, v in options.items() if k != "warm_start_from_neighbours"}  # the worker's, not the task's
    if task == "solve" and "compare_warm_start" not in options:
        options = {**options, "compare_warm_start": False}
    if task == "solve" and "workers" not in options and "scheduler" not in options:
        options = {**options, "workers": 1}   # a receding design's Monte Carlo runs stay in this worker (no nested pool)
    return options


def run_case(payload: dict) -> dict:
    """Run one case: {index, key, problem (mapping), base_source, task, options, metrics, attempt};
    or a batch {index, key, batch: [case payloads]} -> {batch: [records]} (:func:`run_batch`);
    or a chunk {index, key, chunk: [case payloads]} -> {chunk: [records]}, one case after another."""
    from ..problem import problem_from_mapping
    from ..tasks import run_task

    if "batch" in payload:
        return run_batch(payload)
    if "chunk" in payload:  # consecutive cases in one task (formopt.sweep.runner.chunked)
        return {"index": payload["index"], "key": payload["key"], "chunk": [run_case(p) for p in payload["chunk"]]}
    fault = os.environ.get(FAULT_ENV, "")
    if fault.startswith("exit:") and int(fault[5:]) == payload["index"] and payload.get("attempt", 1) == 1:
        os._exit(17)  # simulate a worker that dies mid-case (tests/test_sweep.py)
    t0 = time.perf_counter()
    if payload.get("many_solves"):
        from ..nlp.ipopt import expect_many_solves

        expect_many_solves(True)  # this worker solves many cases: expand NLPs whose config says auto
    if payload.get("neighbours"):
        from ..design.shooting import warm_from_neighbours

        warm_from_neighbours(True)  # grid cases arrive in grid order: start from the previous optimum
    n0 = _builds()
    rec = _new_record(payload)
    try:
        problem = problem_from_mapping(payload["problem"], payload.get("base_source"))
        _record(payload, run_task(problem, payload["task"], case_options(payload["task"], payload["options"])), rec)
    except Exception as exc:  # noqa: BLE001 - a case must never take the sweep down
        _failed(rec, exc)
    rec["wall_s"] = time.perf_counter() - t0
    rec["builds"] = _builds() - n0
    return rec


def run_batch(payload: dict) -> dict:
    """Monte Carlo cases that share one chief (task propagate, method fast): every deputy of
    every case in ONE vectorized truth propagation (:func:`formopt.tasks.run_propagate_batch`).
    A case whose problem does not parse is recorded "invalid" and left out of the batch; if the
    batch itself raises, every case gets that error (the runner then retries them one by one)."""
    from ..problem import problem_from_mapping
    from ..tasks import run_propagate_batch

    t0 = time.perf_counter()
    subs = payload["batch"]
    recs = [_new_record(p) for p in subs]
    probs, live = [], []
    for k, p in enumerate(subs):
        try:
            probs.append(problem_from_mapping(p["problem"], p.get("base_source")))
            live.append(k)
        except Exception as exc:  # noqa: BLE001
            _failed(recs[k], exc)
    if probs:
        opts = subs[0]["options"]
        spec = probs[0].propagate
        try:
            docs = run_propagate_batch(probs, float(opts.get("orbits", spec.orbits)), int(opts.get("samples", spec.samples)))
            for k, doc in zip(live, docs):
                _record(subs[k], doc, recs[k])
        except Exception as exc:  # noqa: BLE001
            for k in live:
                _failed(recs[k], exc)
    wall = (time.perf_counter() - t0) / len(subs)
    for r in recs:
        r["wall_s"] = wall        # the batch's wall time shared by its cases
        r["builds"] = 0
    return {"index": payload["index"], "key": payload["key"], "batch": recs}


__all__ = ["run_case", "run_batch", "FAULT_ENV", "CALL"]
