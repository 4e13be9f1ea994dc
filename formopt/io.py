"""Safe input and atomic output.

Input: :func:`load_yaml` is the one reader of every YAML file (problems, sweep files, configs):
bounded file size, nesting depth and alias expansion, duplicate keys refused, unreadable /
binary / non-UTF-8 files refused, each with a one-line :class:`~formopt.constants.ConfigError`.
Output: a command's files appear in DIR all together or not at all (:func:`write_outputs`);
:func:`check_out_dir` refuses an unusable ``--out`` before any work.
"""
from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import shutil
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any, Callable, Optional, Union

from .limits import MAX_FILE_BYTES, MAX_MESSAGE_CHARS, MAX_YAML_DEPTH, MAX_YAML_NODES, ConfigError

Content = Union[bytes, str, Callable[[Path], None]]


def _clean(obj):
    """JSON-safe copy: numpy scalars/arrays to Python, NaN/inf to None, typed results (anything
    with ``to_dict()``, e.g. formopt.design.DesignResult) to their document."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if callable(getattr(obj, "to_dict", None)):
        return _clean(obj.to_dict())
    if np is not None and isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def to_json(obj) -> str:
    """``obj`` as indented JSON text: numpy values as Python numbers and lists, NaN and inf as
    null, typed results (``to_dict()``) as their document."""
    return json.dumps(_clean(obj), indent=2, allow_nan=False)


def _write(target: Path, content: Content) -> None:
    """Write str / bytes, or call a writer with the path (plots)."""
    if callable(content):
        content(target)
    elif isinstance(content, bytes):
        target.write_bytes(content)
    else:
        target.write_text(content)


def write_outputs(out_dir: Union[str, Path], files: dict[str, Content]) -> list[Path]:
    """Write every file into a staging folder beside ``out_dir``, then move them in.

    ``files`` maps a file name to its content (str/bytes) or to a callable that writes the file
    at the path it is given (plots). If anything fails, nothing is left in ``out_dir`` (a folder
    this call created is removed again) and the exception propagates.
    """
    out = Path(out_dir)
    created = not out.exists()
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-", dir=out.parent))
    try:
        for name, content in files.items():
            _write(stage / name, content)
        out.mkdir(exist_ok=True)
        written = []
        for name in files:
            os.replace(stage / name, out / name)
            written.append(out / name)
        return written
    except BaseException:
        if created and out.exists():
            shutil.rmtree(out, ignore_errors=True)
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_file_atomic(path: Union[str, Path], content: Content) -> Path:
    """Write one file atomically: a temporary file in the same folder, then ``os.replace``
    (a reader sees the old file or the new one, never half of it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        _write(tmp, content)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
        os.replace(tmp, path)
        return path
    finally:
        if tmp.exists():
            tmp.unlink()


# =========================================================================== messages
def one_line(text: Any, limit: int = MAX_MESSAGE_CHARS) -> str:
    """``text`` on one line (whitespace runs collapsed), cut to ``limit`` characters."""
    s = " ".join(str(text).split())
    return s if len(s) <= limit else s[: limit - 5] + " ..."


def short(value: Any, limit: int = 60) -> str:
    """repr of a value for an error message, cut to ``limit`` characters."""
    try:
        r = repr(value)
    except Exception:  # pragma: no cover - exotic objects
        r = f"<{type(value).__name__}>"
    return one_line(r, limit)


# =========================================================================== safe YAML
class _YamlLimit(Exception):
    """Raised inside the loader; :func:`load_yaml` turns it into a ConfigError."""

    def __init__(self, msg: str, mark=None):
        super().__init__(msg)
        self.mark = mark


def _loader_class():
    import yaml
    from yaml.nodes import MappingNode, ScalarNode, SequenceNode

    class BoundedLoader(yaml.SafeLoader):
        """SafeLoader that counts nodes while composing: nesting depth, expanded size (an alias
        counts as the whole subtree it points to), recursive aliases and duplicate keys."""

        def __init__(self, stream):
            super().__init__(stream)
            self._depth = 0
            self._path: list[str] = []
            self._size: dict[int, int] = {}
            self._keep: list = []  # nodes whose id() is a key of _size stay alive

        def _where(self) -> str:
            return "".join(self._path).lstrip(".") or "(top level)"

        def compose_node(self, parent, index):
            if self.check_event(yaml.events.AliasEvent):
                event = self.peek_event()
                node = self.anchors.get(event.anchor)
                if node is not None and id(node) not in self._size:
                    raise _YamlLimit(f"{self._where()}: recursive alias *{one_line(event.anchor, 40)} "
                                     "(a structure that contains itself)", event.start_mark)
                return super().compose_node(parent, index)
            if isinstance(index, int):
                self._path.append(f"[{index}]")
            elif isinstance(index, ScalarNode):
                self._path.append(f".{one_line(index.value, 40)}")
            else:
                self._path.append("")
            self._depth += 1
            if self._depth > MAX_YAML_DEPTH:
                raise _YamlLimit(f"nested deeper than {MAX_YAML_DEPTH} levels (MAX_YAML_DEPTH)", self.peek_event().start_mark)
            node = super().compose_node(parent, index)
            if isinstance(node, (SequenceNode, MappingNode)):
                kids = node.value if isinstance(node, SequenceNode) else [n for kv in node.value for n in kv]
                size = 1 + sum(self._size.get(id(k), 1) for k in kids)
                if size > MAX_YAML_NODES:
                    raise _YamlLimit(f"{self._where()}: more than {MAX_YAML_NODES} values after alias expansion "
                                     "(MAX_YAML_NODES; an alias bomb?)", node.start_mark)
                if isinstance(node, MappingNode):
                    seen: dict = {}
                    for k, _ in node.value:
                        if isinstance(k, ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                            key = (k.tag, k.value)
                            if key in seen:
                                where = self._where()
                                name = one_line(k.value, 40)
                                raise _YamlLimit(f"{name if where == '(top level)' else where + '.' + name}: duplicate key "
                                                 f"(lines {seen[key] + 1} and {k.start_mark.line + 1})")
                            seen[key] = k.start_mark.line
            else:
                size = 1
            self._size[id(node)] = size
            self._keep.append(node)
            self._depth -= 1
            self._path.pop()
            return node

    return BoundedLoader


def read_text_file(path: Union[str, Path], what: str = "file", max_bytes: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a small file, or a one-line ConfigError (missing, a folder, unreadable,
    too large, binary, not UTF-8)."""
    p = Path(path)
    name = one_line(str(p), 120)
    try:
        if not p.exists():
            raise ConfigError(f"{name}: no such {what}")
        if p.is_dir():
            raise ConfigError(f"{name}: is a folder, not a {what}")
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except ConfigError:
        raise
    except PermissionError:
        raise ConfigError(f"{name}: cannot read the {what} (permission denied)") from None
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read the {what} ({one_line(exc.strerror or exc, 80)})") from None
    if len(data) > max_bytes:
        raise ConfigError(f"{name}: {what} larger than {max_bytes} bytes (MAX_FILE_BYTES)")
    NUL = bytes(1)
    if NUL in data:
        raise ConfigError(f"{name}: not a text {what} (binary data: a NUL byte at offset {data.index(NUL)})")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ConfigError(f"{name}: not UTF-8 text (invalid byte 0x{data[exc.start]:02x} at line {line})") from None


def load_yaml(path: Union[str, Path], what: str = "file") -> Any:
    """Read one YAML file safely (see the module docstring); one-line ConfigError on any problem."""
    import yaml

    text = read_text_file(path, what)
    name = Path(path).name
    loader = _loader_class()(text)
    try:
        return loader.get_single_data()
    except _YamlLimit as exc:
        mark = f" (line {exc.mark.line + 1})" if exc.mark is not None else ""
        raise ConfigError(one_line(f"{name}: {exc}{mark}")) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(one_line(f"{name}: malformed YAML{where}: {getattr(exc, 'problem', None) or exc}")) from None
    except RecursionError:  # pragma: no cover - the depth bound comes first
        raise ConfigError(f"{name}: nested too deeply") from None
    finally:
        loader.dispose()


# =========================================================================== --out
def check_out_dir(out: Optional[Union[str, Path]], flag: str = "--out") -> None:
    """Refuse an ``--out`` folder the run could not write, before the run: an existing file, a
    path below a file, a parent that cannot be created or written."""
    if out is None:
        return
    try:
        _check_out_dir(out, flag)
    except OSError as exc:  # a name too long, a loop of links, ...
        raise ConfigError(f"{flag}: {one_line(str(out), 120)}: unusable path ({one_line(exc.strerror or exc, 80)})") from None


def _check_out_dir(out: Union[str, Path], flag: str) -> None:
    s = str(out)
    if not s.strip() or "\0" in s:
        raise ConfigError(f"{flag}: empty path" if not s.strip() else f"{flag}: a NUL character in the path")
    p = Path(s)
    name = one_line(s, 120)
    if p.exists() and not p.is_dir():
        raise ConfigError(f"{flag}: {name} exists and is not a folder")
    # the nearest existing ancestor must be a writable folder (write_outputs creates the rest)
    anc = p if p.exists() else p.parent
    while not anc.exists():
        if anc == anc.parent:
            break
        anc = anc.parent
    anc = anc if str(anc) else Path(".")
    if anc.exists() and not anc.is_dir():
        raise ConfigError(f"{flag}: {name}: {one_line(str(anc), 120)} is a file, not a folder")
    target = p if p.exists() else anc
    if not os.access(target, os.W_OK | os.X_OK) or _read_only_fs(target):
        raise ConfigError(f"{flag}: {name}: folder {one_line(str(target), 120)} is not writable")


def _read_only_fs(folder: Path) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # pragma: no cover
        return False


# --------------------------------------------------------------------------- native output of C libraries
_CAPTURE = threading.Lock()


@contextlib.contextmanager
def native_stderr(sink: list):
    """Collect what C libraries (cvodes, Ipopt) write to file descriptor 2 while the block runs
    (appended to ``sink`` as one string) instead of letting it reach the user's terminal."""
    if not _CAPTURE.acquire(blocking=False):  # another thread (or an outer block) is capturing already
        yield
        return
    try:
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        try:
            saved = os.dup(2)
        except OSError:  # pragma: no cover - no fd 2
            yield
            return
        yield from _capture_into(saved, sink)
    finally:
        _CAPTURE.release()


def _capture_into(saved: int, sink: list):
    py_err, buf = sys.stderr, io.StringIO()
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        sys.stderr = buf  # CasADi may route its messages through Python's sys.stderr
        try:
            yield
        finally:
            sys.stderr = py_err
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.append(tmp.read(1 << 20).decode("utf-8", "replace") + buf.getvalue())


_CV_CODE = re.compile(r"\b((?:CV|IDA|KIN|ARK)_[A-Z_]+)")


def failure_reason(exc: BaseException) -> str:
    """The short cause of an integrator exception: the SUNDIALS return code if there is one."""
    msg = " ".join(str(exc).split())
    m = _CV_CODE.search(msg)
    if m:
        return m.group(1)
    tail = msg[msg.rfind(":", 0, max(len(msg) - 1, 0)) + 1:].strip() if ":" in msg else msg
    return tail[:160] or type(exc).__name__


