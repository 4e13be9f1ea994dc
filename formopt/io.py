"""Atomic output: a command's files appear in DIR all together or not at all."""
from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Union

Content = Union[bytes, str, Callable[[Path], None]]


def _clean(obj):
    """JSON-safe copy: numpy scalars/arrays to Python, NaN/inf to None."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if np is not None and isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def to_json(obj) -> str:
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
