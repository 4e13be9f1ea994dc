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


def run_case(payload: dict) -> dict:
    """Run one case: {index, key, problem (mapping), base_source, task, options, metrics, attempt}."""
    from ..problem import ProblemError, problem_from_mapping
    from ..tasks import run_task

    fault = os.environ.get(FAULT_ENV, "")
    if fault.startswith("exit:") and int(fault[5:]) == payload["index"] and payload.get("attempt", 1) == 1:
        os._exit(17)  # simulate a worker that dies mid-case (tests/test_sweep.py)
    t0 = time.perf_counter()
    n0 = _builds()
    rec = {"index": payload["index"], "key": payload["key"], "status": "ok", "error": "", "metrics": {},
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        problem = problem_from_mapping(payload["problem"], payload.get("base_source"))
        doc = run_task(problem, payload["task"], payload["options"])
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
    except (ProblemError, ConfigError) as exc:
        rec["status"], rec["error"] = "invalid", " ".join(str(exc).split())[:500]
    except Exception as exc:  # noqa: BLE001 - a case must never take the sweep down
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno}" if tb else ""
        rec["status"], rec["error"] = "error", f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:480] + where
    rec["wall_s"] = time.perf_counter() - t0
    rec["builds"] = _builds() - n0
    return rec


__all__ = ["run_case", "FAULT_ENV"]
