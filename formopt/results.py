"""What every typed result shares (issue 13), pure: the result.json document's version, the one Δv
formatter of human output, a read-only Mapping over a document with tables as lists of dicts or
pandas DataFrames, and the trajectory record.

- :data:`SCHEMA_VERSION`: the version of every result.json (solve, compare, propagate, correct,
  verify); raised when a key changes meaning or is removed.
- :func:`dv_text`: a Δv for people, below 1 m/s in mm/s ("0.43 mm/s", "12.3 mm/s",
  "1.234 m/s"); JSON stays m/s. Used by the CLI, summary.md, the design text and ``formopt verify``.
- :class:`ResultDocument`: the base of :class:`formopt.tasks.PropagationResult` and
  :class:`formopt.tasks.CorrectionResult` (``doc["deputies"]`` keeps working; ``to_dict()`` is the
  result.json document, a copy) and the table machinery of :class:`formopt.design.DesignResult`.
- :func:`dataframe`: rows -> ``pandas.DataFrame``; pandas is an optional extra, imported only
  here and only when asked (``pip install formopt[pandas]``); without it
  :class:`MissingExtraError`, a one-line ConfigError.
- :class:`LvlhTrajectory`: (t_s (n,), r_km (n, 3), v_kms (n, 3)) in LVLH; the flying itself is
  :func:`formopt.design.tables.fly_lvlh` (propagation layer).

Units (the whole API): Δv m/s (``dv_mps``, a 3-vector where it is a vector; norms
``dv_norm_mps``, sums ``total_dv_mps``), positions km, velocities (states) km/s, drift m/orbit,
times s. This module imports only formopt.constants (the bottom layer), so ``import
formopt.cli`` stays light.
"""
from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any, Callable, NamedTuple, Optional, Sequence

import numpy as np

from .constants import MAX_ORBITS, MAX_SAMPLES_PER_ORBIT, MAX_SAMPLES_TOTAL, ConfigError

SCHEMA_VERSION = "2"  # the result.json documents' version: raised when a key changes meaning or is removed
# 2: compare writes the solve document at top level with "comparison" {columns, rows} (was {..., "result"}), its
#    table's residual column is a number named by its key (was text); correct: deputies[].dv_mps is the LVLH
#    vector in m/s and dv_norm_mps its norm (were dv_kms, dv_mps = the norm, dv_norm in the body's unit);
#    propagate / correct documents carry schema_version


def _dv_unit(scale_mps: float) -> tuple[str, float]:
    """(unit, factor from m/s) for a Δv of magnitude ``scale_mps``: mm/s below 1 m/s."""
    return ("mm/s", 1e3) if abs(scale_mps) < 1.0 else ("m/s", 1.0)


def dv_text(dv_mps, digits: int = 4) -> str:
    """A Δv (m/s) for people: "0.43 mm/s", "12.3 mm/s", "1.234 m/s" (``digits`` significant
    digits; below 1 m/s in mm/s); None -> "-", non-finite -> "nan". A 3-vector is written with
    one unit for its components, chosen by the largest: "[0.43, -12.3, 0] mm/s"."""
    if dv_mps is None:
        return "-"
    if isinstance(dv_mps, (list, tuple, np.ndarray)):
        v = np.asarray(dv_mps, float).ravel()
        if not np.all(np.isfinite(v)):
            return "[" + ", ".join(f"{x:g}" for x in v) + "] m/s"
        unit, k = _dv_unit(float(np.max(np.abs(v))) if v.size else 0.0)
        return "[" + ", ".join(f"{x * k:.{digits}g}" for x in v) + f"] {unit}"
    x = float(dv_mps)
    if not math.isfinite(x):
        return "nan"
    unit, k = _dv_unit(x)
    return f"{x * k:.{digits}g} {unit}"


PANDAS_MISSING = "pandas is not installed: pip install formopt[pandas]"


class MissingExtraError(ConfigError):
    """An optional extra (pandas) that a call needs is not installed; one line saying what to install."""


class LvlhTrajectory(NamedTuple):
    """A deputy flown in a model: ``t_s`` (n,) s from the epoch, ``r_km`` (n, 3) and ``v_kms``
    (n, 3) in the chief's LVLH frame (x radial, y along-track, z normal). An impulse time appears
    twice (the state before and after it). Unpacks as ``t, r, v = result.trajectory()``."""

    t_s: np.ndarray
    r_km: np.ndarray
    v_kms: np.ndarray


def dataframe(rows: Sequence[dict]):
    """``pandas.DataFrame(rows)`` (pandas imported here, lazily); :class:`MissingExtraError`
    when pandas is not installed."""
    try:
        import pandas as pd
    except ImportError:
        raise MissingExtraError(PANDAS_MISSING) from None
    return pd.DataFrame(list(rows))


def scalar(v) -> Any:
    """A table cell: numbers as float, None / bool / str as they are, anything else None."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, float, np.integer, np.floating)):
        return float(v)
    return None


def check_span(orbits, samples_per_orbit) -> tuple[float, int]:
    """(orbits, samples_per_orbit) of a trajectory call, within formopt.constants' limits, or a
    ConfigError naming the argument."""
    if isinstance(orbits, bool) or not isinstance(orbits, (int, float)) or not math.isfinite(orbits) or not 0 < orbits <= MAX_ORBITS:
        raise ConfigError(f"orbits: expected a number in (0, {MAX_ORBITS:g}] (MAX_ORBITS), got {orbits!r}"[:160])
    if (isinstance(samples_per_orbit, bool) or not isinstance(samples_per_orbit, (int, np.integer))
            or not 4 <= samples_per_orbit <= MAX_SAMPLES_PER_ORBIT):
        raise ConfigError(f"samples_per_orbit: expected an integer in [4, {MAX_SAMPLES_PER_ORBIT}], got {samples_per_orbit!r}"[:160])
    if orbits * samples_per_orbit > MAX_SAMPLES_TOTAL:
        raise ConfigError(f"orbits x samples_per_orbit = {orbits * samples_per_orbit:.6g}: at most {MAX_SAMPLES_TOTAL} (MAX_SAMPLES_TOTAL)")
    return float(orbits), int(samples_per_orbit)


def pick_deputy(names: Sequence[str], deputy) -> int:
    """The index of ``deputy`` (a name or an index) among ``names``; None: the only deputy."""
    if deputy is None:
        if len(names) == 1:
            return 0
        raise ConfigError(f"deputy: the result has {len(names)} deputies ({', '.join(map(str, names))[:100]}): name one")
    if isinstance(deputy, (int, np.integer)) and not isinstance(deputy, bool):
        if -len(names) <= deputy < len(names):
            return int(deputy) % len(names)
        raise ConfigError(f"deputy: index {deputy} out of range ({len(names)} deputies)")
    if isinstance(deputy, str) and deputy in names:
        return list(names).index(deputy)
    raise ConfigError(f"deputy: unknown deputy {deputy!r} (deputies: {', '.join(map(str, names))[:100]})"[:200])


class ResultDocument(Mapping):
    """A typed result over its JSON-ready document: reads like the document (a read-only
    Mapping), ``to_dict()`` returns a copy of it (the result.json), ``table(name)`` its tables as
    lists of dicts and ``to_dataframe(name)`` as DataFrames. Subclasses name their tables in
    ``TABLES`` ({name: method name}; the first is the default)."""

    TABLES: dict = {}

    def __init__(self, doc: dict):
        self._doc = doc

    def to_dict(self) -> dict:
        """The result.json document: a copy, numpy arrays as lists (``formopt.io.to_json`` of it
        is the file, NaN written as null)."""
        return _plain(copy.deepcopy(self._doc))

    def table(self, name: Optional[str] = None) -> list:
        """The rows (dicts of numbers and names) of table ``name`` (default: the first of TABLES)."""
        key = next(iter(self.TABLES)) if name is None else name
        if key not in self.TABLES:
            raise ConfigError(f"table: expected one of {', '.join(self.TABLES)}, got {name!r}"[:160])
        fn: Callable = getattr(self, self.TABLES[key])
        return fn()

    def to_dataframe(self, table: Optional[str] = None):
        """Table ``table`` (default: the first of TABLES) as a pandas DataFrame (needs the pandas
        extra: :class:`MissingExtraError` otherwise)."""
        return dataframe(self.table(table))

    def deputy_names(self) -> list:
        """The deputies' names, in the document's order."""
        return [d.get("name") for d in self._doc.get("deputies") or []]

    def __getitem__(self, key):
        return self._doc[key]

    def __iter__(self):
        return iter(self._doc)

    def __len__(self):
        return len(self._doc)

    def __eq__(self, other):
        """Equal to another result or mapping with the same document."""
        if isinstance(other, ResultDocument):
            other = other._doc
        return isinstance(other, Mapping) and _plain(self._doc) == _plain(dict(other))

    __hash__ = None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(problem={self._doc.get('problem')!r}, deputies={self.deputy_names()!r})"


def _plain(x):
    """Numpy arrays and scalars as lists and floats (for comparing documents)."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    return x



__all__ = ["SCHEMA_VERSION", "dv_text", "PANDAS_MISSING", "MissingExtraError", "LvlhTrajectory", "dataframe", "scalar",
           "check_span", "pick_deputy", "ResultDocument"]
