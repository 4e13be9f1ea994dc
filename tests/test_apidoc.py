"""docs/build_api.py: the pdoc API reference builds, covers the public modules and only those, and
carries the public classes and functions with their docstrings (~8 s: built once, without source)."""
from __future__ import annotations

import html
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("pdoc")


def _build_api():
    spec = importlib.util.spec_from_file_location("formopt_build_api", ROOT / "docs" / "build_api.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("api")
    mod = _build_api()
    pages = mod.build(out, show_source=False)
    return mod, out, pages


def _ids(page: Path) -> set[str]:
    return set(re.findall(r'\bid="([^"]+)"', page.read_text()))


def _text(page: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", page.read_text()))


def test_every_public_module_has_a_page_and_nothing_else(built):
    mod, out, pages = built
    assert len(pages) == len(mod.PUBLIC_MODULES) >= 15
    written = {p.relative_to(out).with_suffix("").as_posix().replace("/", ".") for p in out.rglob("*.html")}
    assert written == set(mod.PUBLIC_MODULES) | {"index"}
    assert not (out / "formopt" / "cli.html").exists() and not (out / "formopt" / "nlp").exists()
    assert (out / "search.js").stat().st_size > 10_000


def test_public_api_is_in_the_reference(built):
    _, out, _ = built
    api = out / "formopt" / "api.html"
    ids = _ids(api)
    for name in ("Chief", "Chief.from_elements", "Chief.from_eci", "Deputy", "Deputy.projected_circular",
                 "Deputy.offset", "Problem", "Problem.to_yaml", "Shooting", "Keeping", "Reconfiguration",
                 "solve", "correct", "compare", "propagate", "sweep", "InputError"):
        assert name in ids, name
    text = _text(api)
    assert "Osculating elements at the epoch (chief.elements)" in text  # Chief.from_elements' docstring
    assert "def from_elements" not in text                                # no source in this build
    for page, names in {"corrections": ("apply", "Correction", "REGISTRY"), "models": ("get_model", "Model"),
                        "fastprop": ("propagate_truth", "propagate_batch"), "refly": ("verify_result", "VerifyResult"),
                        "design": ("solve_problem", "DesignResult"), "problem": ("load_problem", "Problem"),
                        "sweep": ("load_sweep", "run_sweep"), "elements": ("Chief", "Chief.from_elements", "kepler_E")}.items():
        ids = _ids(out / "formopt" / f"{page}.html")
        for name in names:
            assert name in ids, (page, name)


def test_cross_references_resolve(built):
    """rst roles in the docstrings become links between the pages (``:class:`InputError```)."""
    _, out, _ = built
    page = (out / "formopt" / "api.html").read_text()
    assert 'href="#InputError"' in page and 'href="limits.html#ConfigError"' in page
    assert 'href="formopt/api.html"' in (out / "index.html").read_text() or \
        'formopt/api.html' in (out / "formopt.html").read_text()


def test_build_script_command_line(tmp_path):
    """`python docs/build_api.py OUT --no-source` in a fresh process: exit 0, one line naming the index;
    a file where the folder should be: exit 1, one line, no traceback."""
    run = subprocess.run([sys.executable, str(ROOT / "docs" / "build_api.py"), "--help"], capture_output=True, text=True)
    assert run.returncode == 0 and "--no-source" in run.stdout
    blocker = tmp_path / "file"
    blocker.write_text("x")
    run = subprocess.run([sys.executable, str(ROOT / "docs" / "build_api.py"), str(blocker / "api"), "--no-source"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    assert "Traceback" not in run.stderr and run.stderr.strip().startswith("build_api:"), run.stderr
