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
- in the process, by key: each distinct Function is loaded once (at most ``FORMOPT_JIT_CACHE``
  loaded libraries, default 64, least recently used dropped: :mod:`formopt.cache`);
- size limit: at most ``FORMOPT_CACHE_MAX_MB`` megabytes (default 500) of libraries; after every
  build the least recently used libraries are deleted until the rest fit (a load touches its
  file, so last use is the modification time). Deleting a library another process has loaded
  is safe on Linux (the mapping stays valid); a process that finds its library deleted between
  the check and the load rebuilds it. Temporaries left by a killed build (older than
  ``STALE_TEMP_S``) are removed too. :func:`disk_info` and :func:`clear_disk` back
  ``formopt cache info|clear``; only files named like formopt's own (:func:`is_own_file`) are
  ever counted or removed.

Compiled NLP oracles (:func:`nlp_key`, :func:`compile_nlp`, :func:`load_nlp_oracle`; used by
``compile:`` in ``configs/solver_*.yaml``, :mod:`formopt.nlp.ipopt`): the derivative Functions
CasADi's nlpsol generates for an NLP (``nlp_grad_f``, ``nlp_jac_g``, ``nlp_hess_l``: exact, the
same as the uncompiled solver's) in one library ``<name>_<key>.so`` of the same cache, keyed by
the serialized problem Function (x, p) -> (f, g) (deterministic across processes, ~0.04 s for
the truth shooting NLP; generating the C itself takes 1-2.5 s, too slow to key a warm build by).
A compile in the background (``python -m formopt.jit nlp ...``, detached) marks itself with a
``<name>_<key>_pending.fn`` file (the serialized problem; removed when done, stale after
``STALE_TEMP_S``) so concurrent processes do not start the same compile twice.

Fallback: with no C compiler on ``PATH`` (``$CC``, then ``cc``, ``gcc``, ``clang``), when the
build fails, or when ``FORMOPT_JIT=0`` is set, ``compiled`` returns ``fn`` itself (CasADi's
virtual machine: same numbers, slower) and warns once per process.
"""
from __future__ import annotations

import hashlib
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Optional

import casadi as ca

from .cache import env_int, register

DEFAULT_FLAGS: tuple[str, ...] = ("-O3", "-fPIC", "-shared")
ENV_SWITCH = "FORMOPT_JIT"
MAX_MB_ENV = "FORMOPT_CACHE_MAX_MB"
DEFAULT_MAX_MB = 500
STALE_TEMP_S = 3600.0  # a build temporary older than this is left over by a killed process
KEY_CHARS = 20         # hex digits of the cache key in a file name
_LIBRARY_RE = re.compile(r"^[A-Za-z0-9_]+_[0-9a-f]{%d}\.so$" % KEY_CHARS)
_TEMP_RE = re.compile(r"^[A-Za-z0-9_]+_[0-9a-f]{%d}_[A-Za-z0-9_]+\.(c|so\.tmp|fn)$" % KEY_CHARS)
_LOADED = register("jit")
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
    if find_compiler() is None:
        _warn_once("no C compiler found (set CC or install gcc)")
        return fn
    source = c_source(fn)  # keyed by its own C source
    out = compiled_keyed(fn.name(), source, lambda: fn, flags, source=source, enabled=True)
    return fn if out is None else out


def compiled_keyed(name: str, key_text: str, make, flags: Sequence[str] = DEFAULT_FLAGS,
                   source: Optional[str] = None, enabled: Optional[bool] = None) -> Optional[ca.Function]:
    """The compiled Function ``name`` whose library is keyed by ``key_text`` (everything the
    generated C depends on, stated by the caller) instead of by its C source, so that a warm load
    neither builds the Function nor generates its C; ``make()`` builds the Function (named
    ``name``) only when the library must be compiled (``source``: its C, if the caller has it).
    None where compiling is off (``enabled`` False, or None and ``FORMOPT_JIT`` off) or fails (the
    caller keeps the uncompiled Function)."""
    if not (jit_enabled() if enabled is None else enabled):
        return None
    compiler = find_compiler()
    if compiler is None:
        return None
    key = cache_key(key_text, compiler, flags)
    loaded = _LOADED.get(key)
    if loaded is not None:
        return loaded
    target = cache_dir() / f"{name}_{key}.so"
    try:
        out = _load_or_build(name, source, target, compiler, flags, make)
    except (OSError, RuntimeError) as exc:
        _warn_once(f"compiling {name} failed ({str(exc).splitlines()[0]})")
        return None
    _LOADED[key] = out
    return out


def _load_or_build(name: str, source: Optional[str], target: Path, compiler: str, flags: Sequence[str],
                   make=None) -> ca.Function:
    """Load ``target`` (touching it: last use), building it first if absent; pruning after a build.
    If another process pruned the library between the check and the load, build it again."""
    for attempt in range(2):
        built = False
        if not target.is_file():
            if source is None:
                source = c_source(make())
            build_library(source, target, compiler, flags)
            built = True
        try:
            os.utime(target)  # last use, for the LRU pruning of the disk cache
            out = ca.external(name, str(target))
        except (OSError, RuntimeError):
            if attempt == 0 and not target.is_file():
                continue  # removed by a concurrent prune or `formopt cache clear`: rebuild
            raise
        if built:
            prune(keep=target)
        return out
    raise RuntimeError(f"{target} vanished twice while loading")  # pragma: no cover


# --------------------------------------------------------------------------- compiled NLP oracles
NLP_FLAGS: tuple[str, ...] = ("-O0", "-fPIC", "-shared")  # -O1 of the truth shooting NLP's 4.6 MB
# of C did not finish in 400 s; -O0 takes 20-35 s (notes/engine.md, "Compiled shooting NLP")


def nlp_oracle_names(hessian: str) -> tuple[str, ...]:
    """The nlpsol derivative Functions a compiled library holds: gradient, constraint Jacobian
    and, with ``hessian_approximation: exact``, the Hessian of the Lagrangian."""
    return ("nlp_grad_f", "nlp_jac_g") + (("nlp_hess_l",) if hessian == "exact" else ())


def nlp_key(problem: ca.Function, names: Sequence[str], compiler: str, flags: Sequence[str] = NLP_FLAGS) -> str:
    """Cache key of an NLP's compiled oracle: the serialized problem Function (x, p) -> (f, g),
    the oracle names, the compiler, flags, CasADi version and machine."""
    return cache_key(problem.serialize() + "\0" + ",".join(names), compiler, flags)


def nlp_library(name: str, key: str) -> Path:
    """Path of the compiled oracle library of NLP ``name`` with ``key``."""
    return cache_dir() / f"{_safe(name)}_{key}.so"


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name) or "nlp"


def compile_nlp(problem: ca.Function, target: Path, names: Sequence[str], compiler: str,
                flags: Sequence[str] = NLP_FLAGS, ipopt_options: Optional[dict] = None) -> None:
    """Generate nlpsol's derivative Functions ``names`` of ``problem`` (an nlpsol on it, as the
    compiled solver will be built: the same exact derivatives), write them as one C file, compile
    it to ``target`` (atomic) and prune the cache."""
    opts = {"ipopt": dict(ipopt_options or {}, print_level=0, sb="yes"), "print_time": False}
    x = ca.MX.sym("x", problem.sparsity_in(0))
    p = ca.MX.sym("p", problem.sparsity_in(1))
    f, g = problem.call([x, p], True, False)  # the expression graph inlined, as nlpsol gets it uncompiled
    base = ca.nlpsol("compile_oracle", "ipopt", {"x": x, "p": p, "f": f, "g": g}, opts)
    cg = ca.CodeGenerator(f"{target.stem}.c", {"with_header": False})
    for fn in names:
        cg.add(base.get_function(fn))
    build_library(cg.dump(), target, compiler, flags)
    prune(keep=target)


def load_nlp_oracle(target: Path, names: Sequence[str]) -> dict:
    """{name: casadi.external} of a compiled oracle library (touching it: last use)."""
    os.utime(target)
    return {fn: ca.external(fn, str(target)) for fn in names}


def pending_marker(target: Path) -> Path:
    """The marker (and serialized problem) of a background compile of ``target``."""
    return target.with_name(f"{target.stem}_pending.fn")


def compile_nlp_in_background(problem: ca.Function, target: Path, names: Sequence[str], compiler: str,
                              flags: Sequence[str] = NLP_FLAGS, ipopt_options: Optional[dict] = None) -> bool:
    """Start ``python -m formopt.jit nlp ...`` detached to compile ``target`` for a later process;
    False if one is already running (a marker younger than ``STALE_TEMP_S``) or it could not start."""
    marker = pending_marker(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        if time.time() - marker.stat().st_mtime < STALE_TEMP_S:
            return False
        marker.unlink()
    except FileNotFoundError:
        pass
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    with os.fdopen(fd, "w") as fh:
        fh.write(problem.serialize())
    spec = json.dumps({"target": str(target), "names": list(names), "compiler": compiler, "flags": list(flags),
                       "ipopt": dict(ipopt_options or {})})
    try:
        subprocess.Popen([sys.executable, "-m", "formopt.jit", "nlp", str(marker), spec], stdin=subprocess.DEVNULL,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                         env=dict(os.environ, FORMOPT_CACHE_DIR=str(target.parent)))
    except OSError:
        _unlink(marker)
        return False
    return True


def _compile_nlp_main(marker: str, spec: str) -> int:
    """Entry of the background compile: read the serialized problem, compile, drop the marker."""
    path = Path(marker)
    try:
        d = json.loads(spec)
        problem = ca.Function.deserialize(path.read_text())
        compile_nlp(problem, Path(d["target"]), d["names"], d["compiler"], d["flags"], d["ipopt"])
        return 0
    except Exception:  # noqa: BLE001 - a background job has nobody to report to; no library is the signal
        return 1
    finally:
        _unlink(path)


# --------------------------------------------------------------------------- disk cache policy
def max_bytes() -> int:
    """The disk-cache limit in bytes (``FORMOPT_CACHE_MAX_MB``, default 500 MB; 0: keep only the
    library just built)."""
    return env_int(MAX_MB_ENV, DEFAULT_MAX_MB) * 1024 * 1024


def is_own_file(name: str) -> bool:
    """True for the files formopt writes in the cache directory: ``<fn>_<key>.so`` libraries and
    the ``<fn>_<key>_<random>.c`` / ``.so.tmp`` build temporaries."""
    return bool(_LIBRARY_RE.match(name) or _TEMP_RE.match(name))


def _own_files(directory: Path) -> tuple[list, list]:
    """([(path, size, last_use)] libraries, [(path, size, mtime)] temporaries) in ``directory``."""
    libs, temps = [], []
    try:
        entries = list(os.scandir(directory))
    except FileNotFoundError:
        return libs, temps
    for e in entries:
        try:
            if not e.is_file(follow_symlinks=False):
                continue
            st = e.stat(follow_symlinks=False)
        except FileNotFoundError:  # removed meanwhile by another process
            continue
        if _LIBRARY_RE.match(e.name):
            libs.append((Path(e.path), st.st_size, max(st.st_mtime, st.st_atime)))
        elif _TEMP_RE.match(e.name):
            temps.append((Path(e.path), st.st_size, st.st_mtime))
    return libs, temps


def _unlink(path: Path) -> bool:
    try:
        path.unlink()
        return True
    except FileNotFoundError:
        return False


def prune(directory: Path | None = None, limit_bytes: int | None = None, keep: Path | None = None) -> list[Path]:
    """Delete the least recently used libraries until the rest fit in ``limit_bytes`` (default
    :func:`max_bytes`), never ``keep``; and build temporaries older than ``STALE_TEMP_S``.
    Returns the removed paths."""
    directory = cache_dir() if directory is None else Path(directory)
    limit = max_bytes() if limit_bytes is None else int(limit_bytes)
    libs, temps = _own_files(directory)
    removed = []
    now = time.time()
    for path, _, mtime in temps:
        if now - mtime > STALE_TEMP_S and _unlink(path):
            removed.append(path)
    total = sum(size for _, size, _ in libs)
    for path, size, _ in sorted(libs, key=lambda t: t[2]):  # least recently used first
        if total <= limit:
            break
        if keep is not None and path == keep:
            continue
        if _unlink(path):
            removed.append(path)
        total -= size
    return removed


def disk_info(directory: Path | None = None) -> dict:
    """Location, number and bytes of formopt's libraries (and build temporaries), and the limit."""
    directory = cache_dir() if directory is None else Path(directory)
    libs, temps = _own_files(directory)
    return {"dir": str(directory), "exists": directory.is_dir(), "libraries": len(libs),
            "bytes": sum(s for _, s, _ in libs), "temporaries": len(temps), "temp_bytes": sum(s for _, s, _ in temps),
            "limit_bytes": max_bytes()}


def clear_disk(directory: Path | None = None, min_temp_age_s: float = 60.0) -> tuple[int, int]:
    """Remove formopt's libraries and build temporaries (not one written in the last
    ``min_temp_age_s`` seconds: a build in progress) from the cache directory; nothing else.
    Returns (files removed, bytes removed)."""
    directory = cache_dir() if directory is None else Path(directory)
    libs, temps = _own_files(directory)
    now = time.time()
    n = nbytes = 0
    for path, size, mtime in libs + [t for t in temps if now - t[2] >= min_temp_age_s]:
        if _unlink(path):
            n += 1
            nbytes += size
    return n, nbytes


if __name__ == "__main__":  # python -m formopt.jit nlp <marker> <json spec>: a background NLP compile
    if len(sys.argv) == 4 and sys.argv[1] == "nlp":
        sys.exit(_compile_nlp_main(sys.argv[2], sys.argv[3]))
    sys.exit("usage: python -m formopt.jit nlp <marker.fn> <json spec> (started by formopt.nlp.ipopt)")
