"""formopt solve --out DIR on a long-keeping problem (scp engine): summary.md states Δv per year
against the J2 lower bound, the truth box error per axis against the box, the flown separations,
at most 5 impulses (+ one count line) for a deputy with more than 20, and the keeping figures
(box_errors.png, dv_timeline.png) are written. A 1-day TanDEM-X-like helix (every 0.5 orbit:
31 impulses, per-axis box about the nominal reference), about 8 s."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from formopt.cli import MAX_IMPULSE_LINES, SHOWN_IMPULSES, Terminal, _solve_lines, main
from formopt.results import dv_text

ROOT = Path(__file__).resolve().parent.parent
HELIX = yaml.safe_load((ROOT / "problems" / "tandemx_helix_90d.yaml").read_text())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    raw = copy.deepcopy(HELIX)
    raw["name"] = "helix_1d"
    raw["design"].update(horizon_days=1, impulses={"every_orbits": 0.5})
    d = tmp_path_factory.mktemp("long_keeping")
    (d / "helix_1d.yaml").write_text(yaml.safe_dump(raw))
    out = d / "out"
    rc = main(["solve", str(d / "helix_1d.yaml"), "--out", str(out), "-q"])
    doc = json.loads((out / "result.json").read_text())
    return rc, out, doc, (out / "summary.md").read_text()


def m(km) -> str:
    return f"{1e3 * km:.4g} m"


def test_solve_exits_0_and_writes_the_keeping_figures(run):
    rc, out, doc, md = run
    assert rc == 0 and doc["status"] == "ok", doc["failures"]
    names = sorted(p.name for p in out.iterdir())
    assert names == ["box_errors.png", "dv.png", "dv_timeline.png", "errors.png", "orbit.png", "result.json", "summary.md"]
    for f in ("box_errors.png", "dv_timeline.png"):
        assert (out / f).stat().st_size > 10_000
        assert f"![{f}]({f})" in md


def test_summary_states_dv_per_year_the_bound_and_the_box(run):
    _, _, doc, md = run
    dep = doc["deputies"][0]
    lb = dep["dv_per_year_lower_bound"]
    line = next(l for l in md.splitlines() if l.startswith("  dv per year "))
    assert line.startswith(f"  dv per year {dv_text(dep['dv_per_year_mps'])}; J2 lower bound {dv_text(lb['dv_per_year_mps'])} per year")
    assert dv_text(lb["dv_per_year_mps"]).endswith(" mm/s")  # the bound is sub-m/s: written in mm/s
    if lb["ratio"] is None:  # 1 day inside a 5 m cross-track box: the J2 node drift needs no Δv yet
        assert lb["dv_mps"] == 0.0 and "optimized / bound n/a" in line
    else:
        assert f"optimized / bound {lb['ratio']:.4g}" in line
    tr, tol = dep["truth"], dep["tolerance_km"]
    box = next(l for l in md.splitlines() if l.startswith("  truth max box error per axis: "))
    for axis, name in (("radial", "radial"), ("along_track", "along-track"), ("cross_track", "cross-track")):
        assert f"{name} {m(tr['max_box_error_km'][axis])} of {m(tol[axis])}" in box
    assert "radial 5 m" not in box and "of 30 m" in box and "of 5 m" in box
    sep = next(l for l in md.splitlines() if l.startswith("  truth min radial/cross-track distance "))
    assert sep == (f"  truth min radial/cross-track distance {m(tr['min_rn_separation_km'])} (required >= 150 m); "
                   f"min distance {m(tr['min_separation_km'])}")
    assert 0.150 <= tr["min_rn_separation_km"] <= tr["min_separation_km"]
    s = doc["solver"]
    assert f"\n{s['name']}: {s['status']}, " in md and s["name"].startswith("scp (")  # not "Ipopt:"
    assert "\nIpopt: " not in md and f"## Solver\n\n{s['name']}: status" in md


def test_more_than_20_impulses_print_the_5_largest_and_a_count(run):
    _, _, doc, md = run
    imps = doc["deputies"][0]["impulses"]
    assert len(imps) == 31 > MAX_IMPULSE_LINES
    lines = md.splitlines()
    shown = [l for l in lines if l.startswith("  impulse at t = ")]
    assert len(shown) == SHOWN_IMPULSES == 5
    norms = np.array([np.linalg.norm(i["dv_mps"]) for i in imps])
    largest = sorted(np.argsort(-norms)[:5])
    assert shown == [f"  impulse at t = {imps[k]['t_s']:.3f} s: dv = {dv_text(imps[k]['dv_mps'])}" for k in largest]
    k = lines.index(shown[-1])
    assert lines[k + 1] == "  ... 26 more (result.json): 31 impulses, the 5 largest shown"


def _doc(n_imp: int, ratio, tol):
    imps = [{"t_s": 100.0 * k, "dv_mps": [0.0, 1e-3 * (k + 1), 0.0]} for k in range(n_imp)]
    return {"problem": "p", "type": "keeping", "model": "truth", "status": "ok", "failures": [],
            "solver": {"name": "solver_ipopt", "status": "Solve_Succeeded", "iterations": 3, "wall_s": 0.1, "solves": 1},
            "deputies": [{"name": "d", "total_dv_mps": 0.021, "initial_lvlh": [0.0] * 6, "impulses": imps,
                          "dv_per_year_mps": 2.5, "tolerance_km": tol,
                          "dv_per_year_lower_bound": {"dv_per_year_mps": 0.5, "dv_mps": 0.0 if ratio is None else 0.004, "ratio": ratio,
                                                      "variant": "j2_node_drift"},
                          "truth": {"passed": True, "max_box_error_km": {"radial": 0.001, "along_track": 0.002, "cross_track": 0.0005},
                                    "requirement_residual": {"box_max_error_km": 0.0021, "tolerance_km": tol},
                                    "min_rn_separation_km": 0.2, "min_separation_km": 0.25}}]}


def test_solve_lines_with_a_bound_ratio_a_scalar_box_and_few_impulses():
    out = Terminal(quiet=True)
    _solve_lines(out, _doc(20, 5.25, 0.003))
    lines = out.lines
    assert lines[1] == "solver_ipopt: Solve_Succeeded, 3 iterations, 0.100 s over 1 solve(s)"
    assert sum(l.startswith("  impulse at t = ") for l in lines) == 20 and not any("more (result.json)" in l for l in lines)
    assert "  dv per year 2.5 m/s; J2 lower bound 500 mm/s per year (optimized / bound 5.25)" in lines
    assert "  truth max box error per axis: radial 1 m, along-track 2 m, cross-track 0.5 m; 3-D 2.1 m of 3 m" in lines
    assert "  truth min radial/cross-track distance 200 m; min distance 250 m" in lines
    out = Terminal(quiet=True)
    _solve_lines(out, _doc(21, None, {"radial": 0.005, "along_track": 0.03, "cross_track": 0.005}))
    shown = [l for l in out.lines if l.startswith("  impulse at t = ")]
    assert shown[0] == "  impulse at t = 1600.000 s: dv = [0, 17, 0] mm/s" and len(shown) == 5  # the 5 largest: 17..21 mm/s
    assert "  ... 16 more (result.json): 21 impulses, the 5 largest shown" in out.lines
    assert ("  dv per year 2.5 m/s; J2 lower bound 500 mm/s per year (optimized / bound n/a: the bound over the "
            "horizon is 0 mm/s)") in out.lines
    assert "  truth max box error per axis: radial 1 m of 5 m, along-track 2 m of 30 m, cross-track 0.5 m of 5 m" in out.lines


def test_summary_long_keeping_table(run):
    _, _, doc, md = run
    dep = doc["deputies"][0]
    tr, lb, tol = dep["truth"], dep["dv_per_year_lower_bound"], dep["tolerance_km"]
    assert "## Long keeping\n\n| deputy | Δv (horizon) | Δv per year | J2 lower bound per year |" in md
    row = next(l for l in md.splitlines() if l.startswith(f"| {dep['name']} |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    gap = "n/a (bound 0 over the horizon)" if lb["ratio"] is None else f"{lb['ratio']:.4g}"
    ax = ("radial", "along_track", "cross_track")
    assert cells == [dep["name"], dv_text(dep["total_dv_mps"]), dv_text(dep["dv_per_year_mps"]), dv_text(lb["dv_per_year_mps"]),
                     gap, " / ".join(f"{1e3 * tr['max_box_error_km'][a]:.4g}" for a in ax), "5 / 30 / 5",
                     f"{1e3 * tr['min_rn_separation_km']:.4g}", f"{1e3 * tr['min_separation_km']:.4g}"]
    H_s = doc["horizon_orbits"] * doc["chief"]["period_s"]
    assert dep["dv_per_year_mps"] == pytest.approx(dep["total_dv_mps"] * 365.25 * 86400 / H_s, rel=1e-12)
    assert dep["total_dv_mps"] == pytest.approx(sum(np.linalg.norm(i["dv_mps"]) for i in dep["impulses"]), rel=1e-9)


def test_keeping_table_only_for_long_keeping():
    from formopt.report.summary import keeping_table

    doc = _doc(3, 2.0, 0.003)
    assert keeping_table(doc).splitlines()[2] == "| d | 21 mm/s | 2.5 m/s | 500 mm/s | 2 | 1 / 2 / 0.5 | 3 (3-D) | 200 | 250 |"
    del doc["deputies"][0]["dv_per_year_mps"]   # a short keeping run on the full NLP: no per-year figures
    assert keeping_table(doc) == ""
    assert keeping_table({**_doc(3, 2.0, 0.003), "type": "impulsive"}) == ""
