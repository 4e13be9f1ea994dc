"""--out DIR: result.json against its documented JSON schema, figures not blank, summary.md,
all-or-nothing writes."""
import json
from pathlib import Path

import jsonschema
import numpy as np
from matplotlib.image import imread

from formopt.cli import main
from formopt.report.result_schema import SCHEMAS

ROOT = Path(__file__).resolve().parent.parent
P = ROOT / "problems"


def check_png(path: Path, min_w=500, min_h=350):
    img = imread(path)
    h, w = img.shape[:2]
    assert w >= min_w and h >= min_h, (path.name, w, h)
    rgb = img[..., :3]
    # not blank: many distinct colours and a real spread of intensities
    assert rgb.std() > 0.02, path.name
    assert len(np.unique((rgb.reshape(-1, 3) * 255).astype(int), axis=0)) > 50, path.name
    assert (rgb.mean(axis=2) < 0.5).mean() > 0.002, path.name  # there are dark (drawn) pixels


def run(argv, out):
    rc = main(argv + ["--out", str(out)])
    return rc, json.loads((out / "result.json").read_text()) if (out / "result.json").exists() else None


def test_propagate_outputs(tmp_path):
    out = tmp_path / "prop"
    rc, doc = run(["propagate", str(P / "ginn_example1.yaml"), "--orbits", "2", "--samples", "50", "--reference", "hcw"], out)
    assert rc == 0
    jsonschema.validate(doc, SCHEMAS["propagate"])
    assert sorted(p.name for p in out.iterdir()) == ["errors.png", "orbit.png", "result.json", "summary.md"]
    check_png(out / "orbit.png")
    check_png(out / "errors.png")
    md = (out / "summary.md").read_text()
    for s in ("## Problem", "## Model", "## Terminal output", "![orbit.png](orbit.png)", "Ginn Eq. 3.20", "deputy1"):
        assert s in md


def test_correct_outputs(tmp_path):
    out = tmp_path / "corr"
    rc, doc = run(["correct", str(P / "ginn_example4.yaml"), "--method", "vaddi", "--verify-orbits", "2"], out)
    assert rc == 0
    jsonschema.validate(doc, SCHEMAS["correct"])
    check_png(out / "orbit.png")
    check_png(out / "errors.png")
    assert "Ginn Eq. 4.20-4.32" in (out / "summary.md").read_text()


def test_solve_and_compare_outputs(tmp_path):
    for cmd in ("solve", "compare"):
        out = tmp_path / cmd
        rc, doc = run([cmd, str(P / "hcw_reconfig_1to2km.yaml")], out)
        assert rc == 0
        jsonschema.validate(doc, SCHEMAS[cmd])
        for f in ("orbit.png", "errors.png", "dv.png"):
            check_png(out / f)
        md = (out / "summary.md").read_text()
        assert "## Solver" in md and "Ipopt" in md and "![dv.png](dv.png)" in md


def test_no_plots(tmp_path):
    out = tmp_path / "np"
    assert main(["propagate", str(P / "ginn_example1.yaml"), "--orbits", "1", "--samples", "20", "--out", str(out), "--no-plots"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["result.json", "summary.md"]


def test_failure_while_writing_leaves_nothing(tmp_path, monkeypatch, capsys):
    import formopt.report.plots as plots

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(plots, "errors_figure", boom)
    out = tmp_path / "never"
    assert main(["propagate", str(P / "ginn_example1.yaml"), "--orbits", "1", "--samples", "20", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "writing the results failed, nothing written (RuntimeError: disk full)" in err
    assert not out.exists()
    assert not any(tmp_path.iterdir())  # no staging folder left either


def test_bad_problem_leaves_no_dir(tmp_path):
    out = tmp_path / "bad"
    assert main(["solve", str(ROOT / "tests" / "bad_problems" / "e_ge_1.yaml"), "--out", str(out)]) == 2
    assert not out.exists()


def test_existing_dir_keeps_old_files_on_failure(tmp_path, monkeypatch):
    import formopt.report.plots as plots

    out = tmp_path / "keep"
    out.mkdir()
    (out / "result.json").write_text("{}")
    monkeypatch.setattr(plots, "orbit_figure", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("x")))
    assert main(["propagate", str(P / "ginn_example1.yaml"), "--orbits", "1", "--samples", "20", "--out", str(out)]) == 1
    assert [p.name for p in out.iterdir()] == ["result.json"] and (out / "result.json").read_text() == "{}"


def test_list_and_show(capsys):
    assert main(["list"]) == 0
    listing = capsys.readouterr().out.splitlines()
    assert len(listing) == len(list(P.glob("*.yaml"))) + len(list(P.glob("sweeps/*.yaml")))
    assert any(l.startswith("ginn_example1.yaml") for l in listing)
    assert main(["show", str(P / "ginn_example4.yaml")]) == 0
    import yaml

    shown = yaml.safe_load(capsys.readouterr().out)
    assert shown["body"]["mu_km3_s2"] == 398600.4418 and shown["frame_rate"] == "exact"
    assert shown["deputies"][0]["given_as"] == "hcw_geometry" and len(shown["deputies"][0]["lvlh"]["r_km"]) == 3
    assert shown["propagate"] == {"model": "nonlinear", "orbits": 5.0, "samples": 200}


def test_quiet_prints_nothing(capsys):
    assert main(["propagate", str(P / "ginn_example1.yaml"), "--orbits", "1", "--samples", "20", "-q"]) == 0
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err == ""


def _drawn(monkeypatch, draw):
    """The figure a plots function drew (plt.close captured, the PNG still written)."""
    import formopt.report.plots as plots

    figs = []
    monkeypatch.setattr(plots.plt, "close", figs.append)
    draw(plots)
    assert len(figs) == 1
    return figs[0]


def test_dv_figure_in_mm_per_s_below_1_m_per_s(tmp_path, monkeypatch):
    strategies = [{"label": "ss", "dv_mps": 0.0123, "drift_m_per_orbit": 1.5},
                  {"label": "optimized", "dv_mps": 0.00707, "optimized": True, "passed": True}]
    fig = _drawn(monkeypatch, lambda p: p.dv_figure(tmp_path / "dv.png", strategies, "t"))
    ax = fig.axes[0]
    assert ax.get_ylabel() == "total Δv over all deputies [mm/s]"
    np.testing.assert_allclose([b.get_height() for b in ax.patches], [12.3, 7.07], rtol=1e-12)
    texts = [t.get_text() for t in ax.texts]
    assert texts[0].startswith("12.3 mm/s\ntruth drift") and texts[1] == "7.07 mm/s\nmeets requirement"
    np.testing.assert_allclose(ax.get_ylim()[1], 1.35 * 12.3, rtol=1e-12)
    assert (tmp_path / "dv.png").stat().st_size > 5_000
    strategies[0]["dv_mps"] = 1.25  # the largest >= 1 m/s: m/s
    ax = _drawn(monkeypatch, lambda p: p.dv_figure(tmp_path / "dv2.png", strategies, "t")).axes[0]
    assert ax.get_ylabel() == "total Δv over all deputies [m/s]"
    np.testing.assert_allclose([b.get_height() for b in ax.patches], [1.25, 0.00707], rtol=1e-12)
    assert [t.get_text().split("\n")[0] for t in ax.texts] == ["1.25 m/s", "7.07 mm/s"]


def test_dv_timeline_units_follow_the_largest_value(tmp_path, monkeypatch):
    series = [{"label": "a", "t_days": [0.0, 0.5, 1.0], "dv_mps": [0.002, 0.0005, 0.001]}]
    a1, a2 = _drawn(monkeypatch, lambda p: p.dv_timeline_figure(tmp_path / "tl.png", series, "t")).axes
    assert a1.get_ylabel() == "Δv per manoeuvre [mm/s]" and a2.get_ylabel() == "cumulative Δv [mm/s]"
    np.testing.assert_allclose(a2.lines[0].get_ydata(), [0.0, 2.0, 2.5, 3.5])
    assert a2.get_legend().get_texts()[0].get_text() == "a: 3.5 mm/s"
    series = [{"label": "b", "t_days": [0.0, 1.0, 2.0], "dv_mps": [0.4, 0.5, 0.3]}]  # each < 1 m/s, total 1.2 m/s
    a1, a2 = _drawn(monkeypatch, lambda p: p.dv_timeline_figure(tmp_path / "tl2.png", series, "t")).axes
    assert a1.get_ylabel() == "Δv per manoeuvre [mm/s]" and a2.get_ylabel() == "cumulative Δv [m/s]"
    np.testing.assert_allclose(a1.lines[0].get_ydata(), [400.0, 500.0, 300.0])
    np.testing.assert_allclose(a2.lines[0].get_ydata(), [0.0, 0.4, 0.9, 1.2])
    assert a2.get_legend().get_texts()[0].get_text() == "b: 1.2 m/s"
