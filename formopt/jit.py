"""Compile a CasADi Function to a shared library with the system C compiler, cached on disk.

``compiled(fn)`` returns a ``casadi.Function`` with the same inputs and outputs as ``fn`` that
calls machine code built from CasADi's generated C (``CodeGenerator`` -> ``cc -O3 -shared`` ->
``casadi.external``). Measured in shared/PERFORMANCE.md: a compiled fixed-step chain runs 4-7x
faster than the same chain on CasADi's virtual machine.

Caching:

- on disk, under ``$FORMOPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/formopt``, else
  ``~/.cache/formopt``; the library is named ``<fn name>_<key>.so`` with ``key`` a SHA-256 of
  the generated C source, the compiler, its flags, the CasADi version and the machine, so a
  changed Function, compiler or flag set never reuses a stale library;
- the build writes the source and the library under unique temporary names in the cache
  directory and moves the library into place with ``os.replace`` (atomic on POSIX), so two
  processes building the same key at once both succeed and one of the identical files wins;
- in the process, by key: each distinct Function is loaded once.

Fallback: with no C compiler on ``PATH`` (``$CC``, then ``cc``, ``gcc``, ``clang``), when the
build fails, or when ``FORMOPT_JIT=0`` is set, ``compiled`` returns ``fn`` itself (CasADi's
virtual machine: same numbers, slower) and warns once per process.
"""
from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

DEFAULT_FLAGS: tuple[str, ...] = ("-O3", "-fPIC", "-shared")
ENV_SWITCH = "FORMOPT_JIT"
_LOADED: dict[str, ca.Function] = {}
_WARNED: set[str] = set()


def jit_enabled() -> bool:
    """False when ``FORMOPT_JIT`` is set to 0, false, no or off (forces the uncompiled path)."""
    return os.environ.get(ENV_SWITCH, "1").strip().lower() not in ("0", "false", "no", "off")


def find_compiler() -> str | None:
    """Path of the C compiler: ``$CC`` if set and found, else the first of cc, gcc, clang."""
    names = [os.environ["CC"]] if os.environ.get("CC") else []
    for name in names + ["cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path:
            return path
    return None


def cache_dir() -> Path:
    """Directory of the compiled libraries (created on demand)."""
    if os.environ.get("FORMOPT_CACHE_DIR"):
        return Path(os.environ["FORMOPT_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "formopt"


def c_source(fn: ca.Function) -> str:
    """CasADi's generated C for ``fn`` (one translation unit, no header)."""
    cg = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
    cg.add(fn)
    return cg.dump()


def cache_key(source: str, compiler: str, flags: Sequence[str]) -> str:
    """SHA-256 over everything that determines the library's bytes and ABI."""
    h = hashlib.sha256()
    for part in (source, compiler, " ".join(flags), ca.__version__, platform.machine(), platform.system()):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:20]


def _warn_once(reason: str) -> None:
    if reason not in _WARNED:
        _WARNED.add(reason)
        warnings.warn(f"formopt.jit: {reason}; using the uncompiled CasADi Function (same results, slower)",
                      RuntimeWarning, stacklevel=3)


def build_library(source: str, target: Path, compiler: str, flags: Sequence[str]) -> None:
    """Compile ``source`` to ``target`` atomically (unique temporaries, then ``os.replace``)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, c_path = tempfile.mkstemp(suffix=".c", prefix=target.stem + "_", dir=target.parent)
    so_tmp = c_path[:-2] + ".so.tmp"
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        cmd = [compiler, *flags, c_path, "-o", so_tmp, "-lm"]
        res = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if res.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{res.stderr[-2000:]}")
        os.replace(so_tmp, target)
    finally:
        for p in (c_path, so_tmp):
            try:
                os.unlink(p)
            except FileNotFoundError:
                pass


def compiled(fn: ca.Function, flags: Sequence[str] = DEFAULT_FLAGS, enabled: bool | None = None) -> ca.Function:
    """``fn`` as compiled machine code (see the module docstring), or ``fn`` itself as fallback.

    flags: compiler flags (must build a shared library); part of the cache key.
    enabled: False forces the uncompiled Function (no warning); None follows ``FORMOPT_JIT``.
    """
    if enabled is None:
        enabled = jit_enabled()
    if not enabled:
        return fn
    compiler = find_compiler()
    if compiler is None:
        _warn_once("no C compiler found (set CC or install gcc)")
        return fn
    source = c_source(fn)
    key = cache_key(source, compiler, flags)
    if key in _LOADED:
        return _LOADED[key]
    target = cache_dir() / f"{fn.name()}_{key}.so"
    try:
        if not target.is_file():
            build_library(source, target, compiler, flags)
        out = ca.external(fn.name(), str(target))
    except (OSError, RuntimeError) as exc:
        _warn_once(f"compiling {fn.name()} failed ({str(exc).splitlines()[0]})")
        return fn
    _LOADED[key] = out
    return out
