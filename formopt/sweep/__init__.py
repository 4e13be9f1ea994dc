"""Design sweeps: many cases of one base problem, on a local process pool or a Dask cluster.

Pipeline: :mod:`.spec` (sweep file -> cases, deterministic) -> :mod:`.executors` (local pool |
Dask) running :func:`.worker.run_case` -> :mod:`.runner` (cases.csv journal, resume, retry,
summary.json) -> :mod:`.figures`. CLI: ``formopt sweep SWEEP.yaml [--workers N]
[--scheduler ADDRESS] [--out DIR]``.
"""
from .runner import SweepInterrupted, run_sweep
from .spec import SweepError, SweepSpec, load_sweep, sweep_from_mapping

__all__ = ["SweepSpec", "SweepError", "SweepInterrupted", "load_sweep", "sweep_from_mapping", "run_sweep"]
