"""examples/: every script is run by a test, answers --help, and docs/tutorial.md quotes the
mission study's real numbers (the slow test runs it with --no-sweep and compares)."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _runs_script(name: str) -> list[str]:
    """Test files (other than this one) that run ``examples/<name>`` in a subprocess or import it."""
    stem = name[:-3]
    out = []
    for f in sorted((ROOT / "tests").glob("test_*.py")):
        if f.name == Path(__file__).name:
            continue
        text = f.read_text()
        if re.search(rf'"examples"\s*/\s*"{re.escape(name)}"|examples/{re.escape(name)}', text) or \
                re.search(rf"^\s*import {stem}\b|^\s*from {stem} import", text, re.M):
            out.append(f.name)
    return out


def test_there_are_examples():
    assert {p.name for p in EXAMPLES} >= {"api_mission_study.py", "sweep_formation_size.py"}


@pytest.mark.parametrize("script", [p.name for p in EXAMPLES])
def test_every_example_is_run_by_a_test(script):
    assert _runs_script(script), f"examples/{script} is not run by any test in tests/"


@pytest.mark.parametrize("script", [p.name for p in EXAMPLES])
def test_every_example_answers_help(script):
    run = subprocess.run([sys.executable, str(ROOT / "examples" / script), "--help"], capture_output=True,
                         text=True, timeout=120, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("usage:") and "Traceback" not in run.stderr


def _tutorial_table() -> list[dict]:
    """The rows of the table in step 6 of docs/tutorial.md (Δv in mm/s, drift in m/orbit)."""
    text = (ROOT / "docs" / "tutorial.md").read_text()
    section = text.split("## 6.")[1].split("## 7.")[0]
    lines = [l for l in section.splitlines() if l.startswith("| pco")]
    keys = ["deputy", "design", "dv_opt_mps", "drift_opt_m_per_orbit", "dv_ss_mps", "drift_ss_m_per_orbit",
            "dv_sengupta_mps", "drift_sengupta_m_per_orbit", "dv_hcw_mps", "drift_hcw_m_per_orbit"]
    rows = []
    for line in lines:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        row = {}
        for k, c in zip(keys, cells):
            if k in ("deputy", "design"):
                row[k] = c
            elif c:
                row[k] = float(c) * (1e-3 if k.startswith("dv_") else 1.0)
        rows.append(row)
    return rows


def _tutorial_printed_frame() -> list[dict]:
    """The DataFrame the study printed, as quoted in step 6 of docs/tutorial.md (m/s, m/orbit; NaN
    cells left out): {column: value} per row, "deputy" and "design" as text."""
    text = (ROOT / "docs" / "tutorial.md").read_text()
    section = text.split("## 6.")[1].split("## 7.")[0]
    block = next(b for b in section.split("```")[1::2] if b.strip().startswith("deputy"))
    lines = [l for l in block.splitlines() if l.strip()]
    cols = lines[0].split()
    rows = []
    for line in lines[1:]:
        m = re.match(r"\s*\d+\s+(\S+)\s+(truth shooting|keeping 10 orbits)\s+(.*)$", line)
        assert m, line
        values = m.group(3).split()
        assert len(values) == len(cols) - 2, line
        row = {"deputy": m.group(1), "design": m.group(2)}
        row.update({k: float(v) for k, v in zip(cols[2:], values) if v != "NaN"})
        rows.append(row)
    return rows


STALE_NAMES = ("as_dataframe", '["dv_norm"]', "dv_kms", "km/s  |dv|", "schema_version \"1\"")


def test_tutorial_uses_no_removed_names():
    """Names and output forms gone with schema_version 2 (issue 13) are not quoted any more."""
    text = (ROOT / "docs" / "tutorial.md").read_text()
    assert not [s for s in STALE_NAMES if s in text]


def test_tutorial_printed_frame_parses():
    rows = _tutorial_printed_frame()
    assert [r["deputy"] for r in rows] == ["pco0.5km", "pco1km", "pco2km", "pco1km_injected"]
    assert rows[1]["dv_opt_mps"] == 0.002350 and "dv_hcw_mps" not in rows[1] and rows[3]["dv_hcw_mps"] == 0.031205


def _digits(key: str) -> float:
    """Relative tolerance of a tutorial cell: half a unit of its last printed digit (4-5 significant
    digits; the optimized drifts, 1e-4 m/orbit and below, with 2)."""
    return 0.05 if key.startswith("drift_opt") else 5e-4


def test_tutorial_table_parses():
    rows = _tutorial_table()
    assert [r["deputy"] for r in rows] == ["pco0.5km", "pco1km", "pco2km", "pco1km_injected"]
    assert rows[1]["dv_opt_mps"] == pytest.approx(2.3504e-3) and rows[3]["dv_hcw_mps"] == pytest.approx(31.205e-3)


@pytest.mark.slow
def test_mission_study_matches_the_tutorial(tmp_path):
    """~25 s: the study without the sweep; its table.json is the tutorial's table at the printed digits."""
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "api_mission_study.py"), str(tmp_path), "--no-sweep"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "(ok)" in run.stdout and "status: shooting ok, keeping ok" in run.stdout
    got = json.loads((tmp_path / "table.json").read_text())
    want = _tutorial_table()
    assert [g["deputy"] for g in got] == [w["deputy"] for w in want]
    for g, w in zip(got, want):
        assert g["design"] == w["design"]
        numeric = [k for k in w if k not in ("deputy", "design")]
        assert set(numeric) == {k for k in g if k not in ("deputy", "design")}
        for k in numeric:
            assert g[k] == pytest.approx(w[k], rel=_digits(k)), (g["deputy"], k)
    printed = _tutorial_printed_frame()     # the quoted DataFrame: 6 decimals, so half a unit of 1e-6
    assert [p["deputy"] for p in printed] == [g["deputy"] for g in got]
    for g, p in zip(got, printed):
        assert set(p) == set(g), g["deputy"]
        for k in set(p) - {"deputy", "design"}:
            assert g[k] == pytest.approx(p[k], abs=5e-7), (g["deputy"], k)
