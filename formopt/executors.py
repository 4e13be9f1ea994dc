"""Where many independent cases run: a local process pool (default) or a Dask distributed cluster.

The cases of a sweep (formopt.sweep.worker.run_case) and the Monte Carlo runs of a
receding-horizon keeping design (formopt.design.receding.run_payload) go through here. An
executor runs ONE case function named ``"module:function"`` (``call``; imported by name in each
worker process: this module imports no formopt layer above the constants), which takes a payload
dict with ``index`` and ``key`` and returns a record dict; it must not raise (an exception in it
becomes an "error" record here too). Both executors have the same small interface, so a caller
does not care which it drives:
``submit(payload)``; ``next_result(timeout)`` -> (payload, record) or None when nothing finished
in ``timeout`` seconds; ``running`` (cases submitted and not yet returned); ``close(cancel)``.

LocalPool: ``workers`` processes (spawn start method: no state copied from the parent), each
fed through its own pipe with at most ``DEPTH`` = 2 cases in flight (the next case is already
there when one finishes, so a worker never waits for the runner writing its journal). Results
come back in the order sent, so the pool always knows which case a worker is running: the
first in flight. A worker that dies (killed, out of memory, segfault) is noticed through its
process sentinel: the case it was running comes back as an "error" record ("worker died ..."),
the cases queued behind it go back to the queue unharmed, and a fresh worker takes its place. Workers ignore SIGINT: Ctrl-C reaches the runner, which closes the pool.

DaskExecutor: ``scheduler`` = "tcp://host:port" of a running ``dask scheduler`` (workers
started with ``dask worker tcp://host:port``), or "local" for a ``LocalCluster`` of ``workers``
single-threaded processes (testing, or one machine without setting up services). Needs the
optional extra ``pip install "formopt[dask]"``. Dask re-runs a task whose worker died on
another worker by itself; a task that raises comes back as an "error" record.
"""
from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import time
from collections import deque
from multiprocessing.connection import wait
from typing import Optional


def resolve(call: str):
    """The case function of ``"module:function"``."""
    import importlib

    mod, _, fn = call.partition(":")
    return getattr(importlib.import_module(mod), fn)


def run_named(call: str, payload: dict) -> dict:
    """Run the case function ``call`` on ``payload``; an exception becomes an "error" record."""
    try:
        return resolve(call)(payload)
    except Exception as exc:  # noqa: BLE001 - a case must never take the pool down
        return {"index": payload.get("index"), "key": payload.get("key"), "status": "error", "metrics": {},
                "error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:500], "wall_s": float("nan"),
                "worker": "", "builds": 0}


def _worker_main(conn, call: str) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    while True:
        try:
            payload = conn.recv()
        except (EOFError, OSError):
            return
        if payload is None:
            return
        conn.send(run_named(call, payload))


DEPTH = 2


class LocalPool:
    """``workers`` spawned worker processes (default: the number of cores), each fed through its own
    pipe, at most DEPTH cases in flight per worker; a dead worker's case comes back as an error
    record and a fresh worker replaces it (module docstring)."""

    kind = "local"

    def __init__(self, call: str, workers: Optional[int] = None):
        self.call = call
        self.n = max(1, int(workers or os.cpu_count() or 1))
        self.ctx = mp.get_context("spawn")
        self.queue: deque = deque()
        self.slots: list[dict] = []          # {proc, conn, inflight: deque of payloads, first = running}
        self.deaths = 0
        self.results = 0                     # results returned by workers that have since died
        for _ in range(self.n):
            self.slots.append(self._start())

    @property
    def description(self) -> str:
        """One line naming the executor and its size (for the sweep's first line and summary.json)."""
        return f"local process pool, {self.n} workers"

    def _start(self) -> dict:
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker_main, args=(child, self.call), daemon=True)
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "inflight": deque(), "done": 0}

    @property
    def running(self) -> int:
        """Cases submitted and not yet returned (queued or in flight)."""
        return len(self.queue) + sum(len(s["inflight"]) for s in self.slots)

    def submit(self, payload: dict) -> None:
        """Queue one case payload (sent to a worker by :meth:`next_result`)."""
        self.queue.append(payload)

    def _dispatch(self) -> None:
        for s in self.slots:
            if not s["inflight"] and self.queue and not s["proc"].is_alive():   # died while idle
                self._restart(s)
            while len(s["inflight"]) < DEPTH and self.queue and s["proc"].is_alive():
                payload = self.queue.popleft()
                s["inflight"].append(payload)
                try:
                    s["conn"].send(payload)
                except OSError:  # the worker is gone: its sentinel reports it on the next wait
                    break

    def next_result(self, timeout: float = 0.5):
        """(payload, record) of a finished case, waiting at most ``timeout`` s; None when none finished.
        Dispatches queued cases first; a worker found dead yields an ``error`` record for its case."""
        self._dispatch()
        busy = [s for s in self.slots if s["inflight"]]
        if not busy:
            return None
        ready = wait([s["conn"] for s in busy] + [s["proc"].sentinel for s in busy], timeout)
        for s in busy:
            if s["conn"] in ready:
                try:
                    rec = s["conn"].recv()
                except (EOFError, OSError):
                    rec = None
                if rec is not None:
                    s["done"] += 1
                    return s["inflight"].popleft(), rec
            if s["conn"] in ready or s["proc"].sentinel in ready:
                if not s["proc"].is_alive():
                    return self._replace(s)
        return None

    def _replace(self, s: dict):
        s["proc"].join(1.0)
        code = s["proc"].exitcode
        how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit code {code}"
        self.deaths += 1
        self.results += s["done"]
        if s["done"] == 0 and self.results == 0 and self.deaths >= 3 * self.n:
            raise RuntimeError(f"worker processes exit before running any case ({how}); in a script, start the "
                               "sweep or the Monte Carlo runs under `if __name__ == '__main__':` (processes are spawned)")
        payload = s["inflight"].popleft()
        self.queue.extendleft(reversed(s["inflight"]))   # not started: back to the queue, no attempt spent
        s["inflight"].clear()
        self._restart(s)
        rec = {"index": payload["index"], "key": payload["key"], "status": "error", "metrics": {},
               "error": f"worker died ({how}) while running the case", "wall_s": float("nan"), "worker": "", "builds": 0}
        return payload, rec

    def _restart(self, s: dict) -> None:
        try:
            s["conn"].close()
        except OSError:
            pass
        s.update(self._start())

    def close(self, cancel: bool = False) -> None:
        """Stop the workers: ask them to exit after their case, or terminate them at once (``cancel``)."""
        for s in self.slots:
            try:
                if cancel:
                    s["proc"].terminate()
                else:
                    s["conn"].send(None)
            except (OSError, ValueError):
                pass
        for s in self.slots:
            s["proc"].join(5.0)
            if s["proc"].is_alive():
                s["proc"].kill()
                s["proc"].join(1.0)
            try:
                s["conn"].close()
            except OSError:
                pass
        self.slots = []
        self.queue.clear()


CHUNK_TASKS_PER_WORKER = 8  # Dask: about this many tasks per worker (load balance vs per-task cost)
# A LocalCluster's workers run one case after another on cores they share with nothing else: the
# sampling profiler (every 10 ms, it takes the GIL), the 20 ms event-loop tick and the 100 ms
# memory monitor cost 7-10 % of a 15 ms shooting case (measured: 2 x 200 cases, 3.88-4.16 s with
# Dask's defaults, 3.58-3.87 s with these, 3.73-3.76 s on a multiprocessing pool).
QUIET_WORKERS = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                 "distributed.worker.memory.monitor-interval": "1s", "distributed.admin.system-monitor.interval": "5s"}


class DaskExecutor:
    """Cases as Dask futures on the cluster at ``scheduler`` ("tcp://host:port", ...) or on a
    ``LocalCluster`` of ``workers`` single-threaded processes (``scheduler="local"``); needs the
    ``dask`` extra (a ConfigError otherwise, or when the scheduler cannot be reached in 10 s)."""

    kind = "dask"

    def __init__(self, call: str, scheduler: str, workers: Optional[int] = None):
        self.call = call
        try:
            from dask.distributed import Client, LocalCluster, as_completed
        except ImportError:
            from .constants import ConfigError

            raise ConfigError('--scheduler: Dask is not installed (pip install "formopt[dask]")') from None
        self._as_completed = as_completed
        self.cluster = None
        if scheduler == "local":
            import dask

            n = max(1, int(workers or os.cpu_count() or 1))
            with dask.config.set(QUIET_WORKERS):  # our own cluster: its workers without the sampling profiler
                self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                            silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            self.where = f"Dask LocalCluster, {n} worker processes"
        else:
            try:
                self.client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as exc:
                from .constants import ConfigError

                raise ConfigError(f"--scheduler: cannot reach the Dask scheduler at {scheduler} ({exc})") from None
            nw = len(self.client.scheduler_info().get("workers", {}))
            self.where = f"Dask cluster at {scheduler}, {nw} workers"
        n_workers = n if scheduler == "local" else max(1, nw)
        # tasks to group cases into (formopt.sweep.runner.chunked): a Dask task costs ~10-20 ms of
        # scheduling and serialization, as much as a shooting case (notes/engine.md)
        self.chunk_target = CHUNK_TASKS_PER_WORKER * n_workers
        self.futures: dict = {}
        self.ac = as_completed()
        self.ready: deque = deque()   # finished futures not yet handed out (next_batch returns several)

    @property
    def description(self) -> str:
        """One line naming the cluster and its number of workers."""
        return self.where

    @property
    def running(self) -> int:
        """Cases submitted and not yet returned."""
        return len(self.futures)

    def submit(self, payload: dict) -> None:
        """Submit one case payload as a Dask task (not pure: a retried case runs again)."""
        fut = self.client.submit(run_named, self.call, payload, pure=False, key=f"formopt-case-{payload['key']}-{payload.get('attempt', 1)}")
        self.futures[fut.key] = (fut, payload)
        self.ac.add(fut)

    def next_result(self, timeout: float = 0.5):
        """(payload, record) of a finished case, else None after at most ``timeout`` s; a task that raised
        (or whose worker was lost) comes back as an ``error`` record."""
        if not self.futures:
            return None
        if not self.ready:
            self.ready.extend(self.ac.next_batch(block=False) or [])
        if not self.ready:
            time.sleep(min(timeout, 0.05))
            return None
        fut = self.ready.popleft()
        _, payload = self.futures.pop(fut.key)
        try:
            rec = fut.result()
        except Exception as exc:  # noqa: BLE001 - KilledWorker, CancelledError, a worker-side crash
            rec = {"index": payload["index"], "key": payload["key"], "status": "error", "metrics": {},
                   "error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:500], "wall_s": float("nan"),
                   "worker": "", "builds": 0}
        return payload, rec

    def close(self, cancel: bool = False) -> None:
        """Close the client (cancelling unfinished cases if ``cancel``) and a LocalCluster it started."""
        try:
            if cancel and self.futures:
                self.client.cancel([f for f, _ in self.futures.values()])
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()
        self.futures.clear()


def make_executor(call: str, workers: Optional[int] = None, scheduler: Optional[str] = None):
    """The executor of the case function ``call`` ("module:function"): LocalPool by default;
    DaskExecutor for --scheduler local | tcp://host:port."""
    if scheduler:
        if scheduler != "local" and not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
            from .constants import ConfigError

            raise ConfigError(f"--scheduler: expected 'local' or an address like tcp://host:8786, got {scheduler!r}")
        return DaskExecutor(call, scheduler, workers)
    return LocalPool(call, workers)


__all__ = ["LocalPool", "DaskExecutor", "make_executor", "resolve", "run_named"]
