"""Mission problems (problems/leo_cluster_keeping.yaml, problems/heo_pair.yaml) and the sweep example.

The mission tests run the user's path, ``formopt solve FILE --out DIR``, and assert the numbers
docs/missions.md reports: exit code 0 / status ok, the secular along-track drift in truth over
30 days within the problem's bound, the analytical design beside it failing that bound by orders
of magnitude, and the insertion dv. (The optimized dv is *above* the analytical one in both
missions: the analytical corrections are cheaper because they do not meet the J2 requirement, so
"optimized dv below analytical" is not a property of these problems; see docs/missions.md.)
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from formopt.cli import main
from formopt.problem import load_problem

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"
DAY = 86400.0


def _solve(name: str, tmp_path) -> tuple:
    out = tmp_path / name
    rc = main(["solve", str(PROBLEMS / f"{name}.yaml"), "--out", str(out), "-q"])
    doc = json.loads((out / "result.json").read_text())
    return rc, doc, out


def test_mission_problems_validate():
    for name in ("leo_cluster_keeping", "heo_pair"):
        assert main(["validate", str(PROBLEMS / f"{name}.yaml")]) == 0


def test_heo_pair_orbit_is_mms_like():
    p = load_problem(PROBLEMS / "heo_pair.yaml")
    re = p.body.re
    assert p.chief.e == pytest.approx(0.8)
    assert p.chief.a * (1 + p.chief.e) / re == pytest.approx(12.0, abs=1e-3)   # apogee 12 Re
    rp = p.chief.a * (1 - p.chief.e)
    assert rp > re and rp / re == pytest.approx(4.0 / 3.0, abs=1e-3)         # perigee 1.33 Re
    assert p.body.j2 > 0                                                     # designed with J2


@pytest.mark.slow
def test_leo_cluster_keeping_30_days(tmp_path):
    rc, doc, out = _solve("leo_cluster_keeping", tmp_path)
    assert rc == 0 and doc["status"] == "ok", doc.get("failures")
    assert {p.name for p in out.iterdir()} >= {"result.json", "orbit.png", "errors.png", "dv.png", "summary.md"}
    T = doc["chief"]["period_s"]
    assert len(doc["deputies"]) == 4
    for d in doc["deputies"]:
        tr, an = d["truth"], d["analytical"]
        assert tr["verify_orbits"] * T >= 30 * DAY
        assert tr["passed"]
        assert abs(tr["along_track_drift_m_per_orbit"]) <= 0.05            # measured 0.0068 ... 0.0194
        assert not an["truth"]["passed"]
        assert abs(an["truth"]["along_track_drift_m_per_orbit"]) > 2.0     # ss: -23.5, -7.6, +67.6, -2.8
        assert d["total_dv_mps"] < 4e-3                                      # measured 0.16 ... 3.31 mm/s
        assert d["solver"]["status"] == "Solve_Succeeded"
    assert doc["total_dv_mps"] == pytest.approx(5.0625e-3, rel=0.02)


@pytest.mark.slow
def test_heo_pair_30_days(tmp_path):
    rc, doc, _ = _solve("heo_pair", tmp_path)
    assert rc == 0 and doc["status"] == "ok", doc.get("failures")
    (d,) = doc["deputies"]
    tr, an = d["truth"], d["analytical"]
    assert tr["verify_orbits"] * doc["chief"]["period_s"] >= 30 * DAY
    assert abs(tr["along_track_drift_m_per_orbit"]) <= 0.1                  # measured -0.022
    assert an["method"] == "sengupta"
    assert an["truth"]["along_track_drift_m_per_orbit"] < -100.0            # measured -129.4 (J2)
    assert an["total_dv_mps"] == pytest.approx(0.6207e-3, rel=0.01)
    assert d["total_dv_mps"] == pytest.approx(3.079e-3, rel=0.02)
    assert d["total_dv_mps"] < 5e-3


def test_sweep_example_reduced(tmp_path):
    png = tmp_path / "sweep.png"
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "sweep_formation_size.py"), str(png), "--sizes", "0.5", "1.0"],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    head = next(i for i, l in enumerate(lines) if l.split()[:1] == ["rho_km"])
    cols = lines[head].split()
    rows = [dict(zip(cols, l.split())) for l in lines[head + 2: head + 4]]
    assert [float(r["rho_km"]) for r in rows] == [0.5, 1.0]
    assert all(r["status"] == "ok" for r in rows)
    for r in rows:
        assert abs(float(r["drift_opt_m_orb"])) < 0.05
        assert abs(float(r["drift_ss_m_orb"])) > 10.0
    dv = [float(r["dv_opt_mm_s"]) for r in rows]
    assert dv[1] == pytest.approx(2.3504, rel=0.01)                           # notes/optimization.md: 2.350 mm/s
    assert dv[1] / dv[0] == pytest.approx(2.0, rel=0.05)                     # linear in the size
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 10_000
    assert np.isfinite(float(rows[0]["wall_s"]))
