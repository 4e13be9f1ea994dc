"""The import structure of formopt (shared/ARCHITECTURE.md): no import cycle, no private name
imported across modules, and the arrows point down: cli -> sweep / report / schema -> tasks ->
design -> problem -> nlp -> propagation -> corrections -> models -> core.

Imports are read from the source with ``ast`` (module level and inside functions alike: a lazy
import is still an arrow). ``from pkg import sub`` counts as an arrow to the submodule. The
implicit import of a parent package (importing formopt.design.spec runs formopt/design/__init__)
is not counted, as import-linter does not count it. Dynamic imports by name (the problem-type
registry, ``importlib``) are not arrows: the registry points down by construction.
"""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "formopt"

# rank: an import may point to the same or a lower rank only (first matching prefix wins)
LAYERS = [
    ("formopt.cli", 9),
    ("formopt.api", 8), ("formopt.sweep", 8), ("formopt.report", 8), ("formopt.schema", 8),
    ("formopt.tasks", 7), ("formopt.refly", 7),
    ("formopt.design", 6),
    ("formopt.problem", 5),
    ("formopt.nlp", 4),
    ("formopt.propagate", 3), ("formopt.fastprop", 3), ("formopt.trajectory", 3), ("formopt.flight", 3), ("formopt.truth_check", 3),
    ("formopt.metrics", 3), ("formopt.periods", 3), ("formopt.reference", 3), ("formopt.lowerbound", 3),
    ("formopt.keeping_bound", 3),
    ("formopt.corrections", 2),
    ("formopt.models", 1),
    ("formopt.constants", 0), ("formopt.elements", 0), ("formopt.frames", 0), ("formopt.io", 0), ("formopt.cache", 0),
    ("formopt.meanelements", 0), ("formopt.roe", 0), ("formopt.limits", 0), ("formopt.results", 0),
    ("formopt.jit", 0), ("formopt.progress", 0), ("formopt.executors", 0), ("formopt.fields", 0),
    ("formopt", 0),  # the package itself: __version__ only
]

# Known cycles and arrows in modules this test's author does not own, each with the change that
# removes it (notes/layout.md, "What is left"). The tests fail on anything new, and on an entry
# that is no longer true (so the list only shrinks).
KNOWN_CYCLES: set = set()
KNOWN_PRIVATE: set = set()
KNOWN_UPWARD = {
    ("formopt.flight", "formopt.nlp.shooting"),   # flight (propagation) reads nlp.shooting.DEFAULT_STEPS
    ("formopt.flight", "formopt.nlp.lvlh_sx"),    # flight builds ModelMaps
}


def rank(mod: str) -> int:
    for prefix, r in LAYERS:
        if mod == prefix or mod.startswith(prefix + "."):
            return r
    raise KeyError(f"{mod}: no layer (add it to LAYERS)")


def _modules() -> dict:
    out = {}
    for p in PKG.rglob("*.py"):
        parts = list(p.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def imports(mods: dict) -> dict:
    """module -> {(imported module, name or None)} for every formopt import in its source."""
    out = {}
    for m, p in mods.items():
        pkg = m if p.name == "__init__.py" else m.rpartition(".")[0]
        found = set()
        for n in ast.walk(ast.parse(p.read_text(), str(p))):
            if isinstance(n, ast.ImportFrom):
                if n.level:
                    base = pkg.split(".")[: len(pkg.split(".")) - (n.level - 1)]
                    src = ".".join(base + ([n.module] if n.module else []))
                else:
                    src = n.module or ""
                if src.split(".")[0] != "formopt":
                    continue
                for a in n.names:
                    sub = f"{src}.{a.name}"
                    found.add((sub, None) if sub in mods else (src, a.name))
            elif isinstance(n, ast.Import):
                found |= {(a.name, None) for a in n.names if a.name.split(".")[0] == "formopt"}
        out[m] = {(t, name) for t, name in found if t != m and t in mods}
    return out


def cycles(graph: dict) -> list:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(frozenset(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


@pytest.fixture(scope="module")
def graph():
    mods = _modules()
    return imports(mods)


def test_the_checks_can_fail():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset("abc")]
    assert cycles({"a": {"b"}, "b": set()}) == []
    assert rank("formopt.design.spec") > rank("formopt.nlp.keeping") > rank("formopt.models.hcw")


def test_no_import_cycle(graph):
    found = set(cycles({m: {t for t, _ in e} for m, e in graph.items()}))
    assert found - KNOWN_CYCLES == set()
    assert {c for c in KNOWN_CYCLES - found if c <= set(graph)} == set(), "a known cycle is gone: remove it from KNOWN_CYCLES"


def test_design_and_problem_import_each_other_no_more(graph):
    down = {t for m, e in graph.items() if m == "formopt.problem" for t, _ in e}
    assert not any(t.startswith("formopt.design") for t in down)


def test_no_private_name_imported_across_modules(graph):
    bad = {f"{m}: from {t} import {name}" for m, e in graph.items() for t, name in e
           if name and name.startswith("_") and not name.startswith("__")}
    assert bad - KNOWN_PRIVATE == set()
    assert KNOWN_PRIVATE - bad == set(), "a known private import is gone: remove it from KNOWN_PRIVATE"


def test_arrows_point_down(graph):
    up = {(m, t) for m, e in graph.items() for t, _ in e if rank(t) > rank(m)}
    assert up - KNOWN_UPWARD == set(), sorted(up - KNOWN_UPWARD)
    gone = {(m, t) for m, t in KNOWN_UPWARD - up if m in graph and t in graph}
    assert gone == set(), "a known upward arrow is gone: remove it from KNOWN_UPWARD"


def test_design_reads_capabilities_not_model_names():
    """No ``model == "truth"``-style test in formopt/design/ or formopt/nlp/ (capabilities come from
    the model: Model.layout, chief_part, keplerian, circular_chief, has_j2, ...)."""
    import re

    pat = re.compile(r"""(model|name|model_name)\s*(==|!=|\bin\b)\s*\(?\s*["'](truth|nonlinear|hcw2?|th2?|ss2?(_mean)?)["']""")
    files = [*(PKG / "design").glob("*.py"), *(PKG / "nlp").glob("*.py")]
    hits = [f"{p.parent.name}/{p.name}:{i}" for p in files
            for i, line in enumerate(p.read_text().splitlines(), 1) if pat.search(line)]
    assert hits == []
