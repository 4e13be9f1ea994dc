"""Every public function, class and public method reachable from the public modules has a docstring.

Public modules: ``docs/build_api.py``'s PUBLIC_MODULES (the modules of the API reference). Reachable:
the module's ``__all__`` when it has one, else every name without a leading underscore; kept when
the object is a function or class defined in a formopt module (its ``__module__``), plus, for each
such class, the functions, class/static methods and (cached) properties its own body defines (no leading
underscore). A docstring is missing when it is absent or blank; for a class also when it is the
signature that ``dataclasses`` / ``NamedTuple`` write in its place (``Name(field, ...)``).
"""
from __future__ import annotations

import functools
import importlib
import importlib.util
import inspect
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Missing docstrings in files that other engineers are editing (the lead fills them); each entry
# is "module.qualname" of the object's definition. Remove a line when its docstring is written
# (`python tests/test_docstrings.py --stale` lists the entries documented or gone since). No test
# fails on a stale entry, because one file can be documented in one engineer's working tree and
# not in another's. formopt/api.py, refly.py, tasks.py, corrections/__init__.py and the
# DesignResult / Impulse / AlternativeDesign classes of design/results.py have no entry left.
ALLOWED_MISSING: frozenset = frozenset()


def public_modules() -> tuple[str, ...]:
    """PUBLIC_MODULES of docs/build_api.py (loaded from its file: docs/ is not a package)."""
    spec = importlib.util.spec_from_file_location("formopt_build_api", ROOT / "docs" / "build_api.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return tuple(mod.PUBLIC_MODULES)


def _is_formopt(obj) -> bool:
    return (getattr(obj, "__module__", None) or "").split(".")[0] == "formopt"


def _public_names(module) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return list(names)


def _doc_missing(obj) -> bool:
    doc = obj.__dict__.get("__doc__") if inspect.isclass(obj) else getattr(obj, "__doc__", None)
    if not doc or not doc.strip():
        return True
    if inspect.isclass(obj) and doc.strip().startswith(f"{obj.__name__}("):  # dataclass / NamedTuple filler
        return True
    return False


def _members(cls):
    """(name, object) of the public functions, class/static methods and properties ``cls`` defines."""
    for name, raw in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(raw, (classmethod, staticmethod)):
            yield name, raw.__func__
        elif isinstance(raw, (property, functools.cached_property)):
            yield name, raw
        elif inspect.isfunction(raw):
            yield name, raw


def public_objects(modules=None) -> dict[str, object]:
    """key "defining_module.qualname" -> object, for everything the check covers."""
    found: dict[str, object] = {}
    for modname in modules or public_modules():
        module = importlib.import_module(modname)
        for name in _public_names(module):
            obj = getattr(module, name)
            obj = inspect.unwrap(obj) if callable(obj) and not inspect.isclass(obj) else obj
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or not _is_formopt(obj):
                continue
            found[f"{obj.__module__}.{obj.__qualname__}"] = obj
            if inspect.isclass(obj):
                for mname, member in _members(obj):
                    found[f"{obj.__module__}.{obj.__qualname__}.{mname}"] = member
    return found


def missing_docstrings(modules=None) -> list[str]:
    """Sorted keys of the objects of :func:`public_objects` with no docstring."""
    return sorted(k for k, obj in public_objects(modules).items() if _doc_missing(obj))


def test_the_check_sees_the_public_api():
    objs = public_objects()
    for key in ("formopt.api.Chief", "formopt.api.Chief.from_elements", "formopt.api.Deputy.projected_circular",
                "formopt.api.solve", "formopt.api.InputError", "formopt.refly.verify_result",
                "formopt.corrections.apply", "formopt.models.get_model", "formopt.fastprop.propagate_truth",
                "formopt.design.api.solve_problem", "formopt.problem.load_problem"):
        assert key in objs, key
    assert not any(k.split(".")[-1].startswith("_") for k in objs)
    assert len(objs) > 250


def test_the_check_can_fail():
    """A function and a dataclass without docstrings are caught; documented ones are not."""
    import dataclasses

    def f():
        pass

    @dataclasses.dataclass
    class D:
        x: float = 0.0

    def g():
        """Documented."""

    assert _doc_missing(f) and _doc_missing(D) and not _doc_missing(g)
    assert D.__doc__.startswith("D(")


def test_every_public_object_has_a_docstring():
    missing = missing_docstrings()
    new = [k for k in missing if k not in ALLOWED_MISSING]
    assert not new, f"{len(new)} public objects without a docstring:\n" + "\n".join(new)


def stale_allowances() -> list[str]:
    """ALLOWED_MISSING entries whose object now has a docstring or no longer exists."""
    objs = public_objects()
    return sorted(k for k in ALLOWED_MISSING if k not in objs or not _doc_missing(objs[k]))


if __name__ == "__main__":  # python tests/test_docstrings.py [--stale]: the missing (or stale) keys
    import sys

    for key in (stale_allowances() if "--stale" in sys.argv[1:] else missing_docstrings()):
        print(key)
