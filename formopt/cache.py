"""Cache policy: bounded (LRU) in-process caches and the size-limited compiled-kernel cache on disk.

In-process caches (one per process; each is an :class:`LRUCache` registered in :data:`CACHES`):

============== ============================ ======= =========================================
name           holds                        default environment variable
============== ============================ ======= =========================================
nlp            built Ipopt solvers          4       ``FORMOPT_NLP_CACHE``
               (:mod:`formopt.nlp.ipopt`)
chain          RK4 step/chain Functions     64      ``FORMOPT_CHAIN_CACHE``
               (:mod:`formopt.nlp.segments`)
integrator     cvodes integrators           256     ``FORMOPT_INTEGRATOR_CACHE``
               (:mod:`formopt.propagate`)
kernel         fast-propagator kernels      32      ``FORMOPT_KERNEL_CACHE``
               (:mod:`formopt.fastprop`)
steps          fast-propagator step counts  1024    ``FORMOPT_STEP_CACHE``
jit            loaded compiled libraries    64      ``FORMOPT_JIT_CACHE``
               (:mod:`formopt.jit`)
chief          chief-alone cvodes           64      ``FORMOPT_CHIEF_CACHE``
               integrators (:mod:`formopt.periods`, once it registers)
============== ============================ ======= =========================================

The defaults come from the memory measured per entry (notes/caches.md, bench/bench_cache.py): a
solver of the shipped shooting problems holds 80-90 MB, so at most 4 are kept. A limit is
read from its environment variable on every insertion (so it can be changed at run time) unless
:meth:`LRUCache.set_limit` fixed it; 0 disables the cache (every request rebuilds). Entries are
evicted least recently used first; a request for an evicted entry rebuilds it (same numbers).

The disk cache (:mod:`formopt.jit`, under :func:`formopt.jit.cache_dir`) is limited to
``FORMOPT_CACHE_MAX_MB`` megabytes (default 500), pruned after every write by last use (a load
touches the file). ``formopt cache info|clear`` reports and clears it.
"""
from __future__ import annotations

import os
import threading
from collections import OrderedDict
from typing import Any, Callable, Hashable, Optional

from .constants import ConfigError

_MISSING = object()


def env_int(var: str, default: int, minimum: int = 0) -> int:
    """Integer value of environment variable ``var`` (``default`` if unset or empty); ConfigError
    (one line, naming the variable) if it is not an integer >= ``minimum``."""
    raw = os.environ.get(var, "").strip()
    if not raw:
        return default
    try:
        val = int(raw)
    except ValueError:
        raise ConfigError(f"{var}: expected an integer >= {minimum}, got {raw[:40]!r}") from None
    if val < minimum:
        raise ConfigError(f"{var}: expected an integer >= {minimum}, got {val}")
    return val


class LRUCache:
    """A thread-safe mapping holding at most :attr:`limit` entries, least recently used evicted.

    ``get`` / ``[]`` / ``get_or_build`` mark an entry as used; ``in`` does not."""

    def __init__(self, name: str, default_limit: int, env_var: str, description: str):
        self.name = name
        self.default_limit = int(default_limit)
        self.env_var = env_var
        self.description = description
        self._data: OrderedDict = OrderedDict()
        self._lock = threading.RLock()
        self._fixed: Optional[int] = None
        self.hits = 0
        self.misses = 0
        self.evictions = 0
        self.on_evict: Optional[Callable[[], None]] = None  # called (outside the lock) after evictions

    # ------------------------------------------------------------------ limit
    @property
    def limit(self) -> int:
        """The entry limit now: the one fixed by :meth:`set_limit`, else the environment variable, else the default."""
        if self._fixed is not None:
            return self._fixed
        return env_int(self.env_var, self.default_limit)

    def set_limit(self, n: Optional[int]) -> None:
        """Fix the limit to ``n`` entries (None: back to the environment variable / default);
        evicts at once if the cache holds more."""
        if n is not None and (isinstance(n, bool) or int(n) != n or n < 0):
            raise ValueError(f"cache limit must be an integer >= 0, got {n!r}")
        with self._lock:
            self._fixed = None if n is None else int(n)
            gone = self._shrink(self.limit)
        self._evicted(gone)

    def _shrink(self, limit: int) -> list:
        """Evict down to ``limit``; returns the evicted values (freed when the caller drops them)."""
        out = []
        while len(self._data) > limit:
            out.append(self._data.popitem(last=False)[1])
            self.evictions += 1
        return out

    def _evicted(self, values: list) -> None:
        if values:
            values.clear()  # the last references: the entries are freed here
            if self.on_evict is not None:
                self.on_evict()

    # ------------------------------------------------------------------ mapping
    def get(self, key: Hashable, default: Any = None) -> Any:
        """The value of ``key`` (marked as most recently used; a hit), else ``default`` (a miss)."""
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                self.hits += 1
                return self._data[key]
            self.misses += 1
            return default

    def __getitem__(self, key: Hashable) -> Any:
        val = self.get(key, _MISSING)
        if val is _MISSING:
            raise KeyError(key)
        return val

    def __setitem__(self, key: Hashable, value: Any) -> None:
        with self._lock:
            limit = self.limit
            if limit <= 0:
                self._data.pop(key, None)
                return
            self._data[key] = value
            self._data.move_to_end(key)
            gone = self._shrink(limit)
        self._evicted(gone)

    def __contains__(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._data

    def __len__(self) -> int:
        return len(self._data)

    def keys(self) -> list:
        """Keys, least recently used first."""
        with self._lock:
            return list(self._data)

    def pop(self, key: Hashable, default: Any = None) -> Any:
        """Remove ``key`` and return its value (``default`` if absent); not counted as an eviction."""
        with self._lock:
            return self._data.pop(key, default)

    def clear(self) -> None:
        """Drop every entry (the counters stay)."""
        with self._lock:
            self._data.clear()

    def get_or_build(self, key: Hashable, builder: Callable[[], Any]) -> Any:
        """The cached value of ``key``, else ``builder()`` stored (the build runs under the
        cache's lock: two threads asking for one key build it once)."""
        with self._lock:
            val = self.get(key, _MISSING)
            if val is _MISSING:
                val = builder()
                self[key] = val
            return val

    def info(self) -> dict:
        """The cache's state: name, entries, limit, environment variable, description, hits, misses, evictions."""
        return {"name": self.name, "entries": len(self._data), "limit": self.limit, "env": self.env_var,
                "description": self.description, "hits": self.hits, "misses": self.misses,
                "evictions": self.evictions}


# name -> (default limit, environment variable, what it holds): the table of the module docstring
SPECS: dict[str, tuple[int, str, str]] = {
    "nlp": (4, "FORMOPT_NLP_CACHE", "built Ipopt solvers (formopt.nlp.ipopt)"),
    "chain": (64, "FORMOPT_CHAIN_CACHE", "RK4 block/segment/chain Functions (formopt.nlp.segments)"),
    "integrator": (256, "FORMOPT_INTEGRATOR_CACHE", "cvodes integrators (formopt.propagate)"),
    "kernel": (32, "FORMOPT_KERNEL_CACHE", "fast-propagator kernels (formopt.fastprop)"),
    "steps": (1024, "FORMOPT_STEP_CACHE", "fast-propagator step counts (formopt.fastprop)"),
    "jit": (64, "FORMOPT_JIT_CACHE", "loaded compiled libraries (formopt.jit)"),
    "chief": (64, "FORMOPT_CHIEF_CACHE", "chief-alone cvodes integrators (formopt.periods)"),
}
CACHES: dict[str, LRUCache] = {}


def register(name: str) -> LRUCache:
    """The process-wide :class:`LRUCache` called ``name`` (one of :data:`SPECS`; created on first call)."""
    if name not in CACHES:
        CACHES[name] = LRUCache(name, *SPECS[name])
    return CACHES[name]


def limit_of(name: str) -> int:
    """The limit that cache ``name`` has (or would have) in this process."""
    if name in CACHES:
        return CACHES[name].limit
    default, env, _ = SPECS[name]
    return env_int(env, default)


def release_memory() -> None:
    """Return freed heap memory to the operating system (glibc ``malloc_trim(0)``; a no-op
    elsewhere). Called after a solver is evicted: without it an evicted 85 MB solver's memory
    stays in the allocator's arenas, fragmented, and the resident size creeps up (notes/caches.md)."""
    global _TRIM
    if _TRIM is None:
        _TRIM = False
        try:
            import ctypes

            _TRIM = ctypes.CDLL("libc.so.6").malloc_trim
        except (OSError, AttributeError):
            pass
    if _TRIM:
        _TRIM(0)


_TRIM = None


def clear_memory() -> None:
    """Empty every in-process cache of this process."""
    for c in CACHES.values():
        c.clear()


def memory_info() -> list[dict]:
    """``info()`` of every in-process cache created so far (``formopt cache info``)."""
    return [c.info() for c in CACHES.values()]


__all__ = ["LRUCache", "CACHES", "SPECS", "register", "limit_of", "clear_memory", "memory_info", "env_int", "release_memory"]
