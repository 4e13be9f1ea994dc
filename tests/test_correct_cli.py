"""`formopt correct`: the worked examples of the seeds through the CLI and the library registry."""
import json
from pathlib import Path

import numpy as np
import pytest

from formopt.cli import main
from formopt.corrections import METHODS, apply
from formopt.frames import lvlh_to_th
from formopt.problem import load_problem

ROOT = Path(__file__).resolve().parent.parent
P = ROOT / "problems"


def run(tmp_path, *argv):
    out = tmp_path / "out"
    assert main(["correct", *map(str, argv), "--out", str(out)]) == 0
    return json.loads((out / "result.json").read_text())


def test_book_example_4_1_roots(tmp_path):
    doc = run(tmp_path, P / "book_example4_1.yaml", "--method", "energy", "--solve-for", "x")
    roots = doc["deputies"][0]["predicted"]["roots"]
    assert [round(r, 5) for r in roots] == [-1.80587, -0.01127]
    assert round(roots[0], 4) == -1.8059 and abs(doc["deputies"][0]["after"][0] - roots[1]) < 1e-15


def test_book_example_4_2_impulse_after_one_period(tmp_path):
    doc = run(tmp_path, P / "book_example4_2.yaml", "--method", "energy", "--at-orbits", "1")
    d = doc["deputies"][0]
    before = np.array(d["before"])
    printed = [-0.015374, -0.084596, 0.109547, 0.00994, 0.021792, 0.011765]  # Eq. 4.58
    for v, p in zip(before, printed):  # within one unit of the last printed digit (x prints truncated: -0.0153748)
        assert abs(v - p) <= 10.0 ** -len(str(p).split(".")[1]), (v, p)
    dv = 1e-3 * np.array(d["dv_mps"])   # "m/s": 1e-3 of the normalized body's distance unit per its time unit
    assert d["dv_norm_mps"] == pytest.approx(np.linalg.norm(d["dv_mps"]), rel=1e-15)
    assert np.allclose(dv, [-0.00037144, -0.00361606, -0.00003838], atol=6e-9)
    assert round(float(np.linalg.norm(dv)), 7) == 0.0036353


def test_sengupta_fig2_th_and_second_order(tmp_path):
    prob = load_problem(P / "sengupta_fig2.yaml")
    ch = prob.chief
    th = apply("th", ch, prob.deputies[0].lvlh)
    s = lvlh_to_th(th.after, ch.e and ch.elements.f, ch.e, ch.n, 10.0)
    assert round(s[3], 3) == 0.762 and round(s[4], 3) == -1.331
    doc = run(tmp_path, P / "sengupta_fig2.yaml", "--method", "sengupta")
    assert round(doc["deputies"][0]["predicted"]["Delta"], 3) == -2.386


def test_ginn_example4_vaddi_removes_second_order_drift(tmp_path):
    """The corrected ICs leave < 1 % of the HCW ICs' secular along-track drift in the model the
    correction was derived for (second-order HCW, Eq. 4.20)."""
    doc = run(tmp_path, P / "ginn_example4.yaml", "--method", "vaddi", "--verify-orbits", "5")
    assert doc["model_derived_for"] == "hcw2"
    for d in doc["deputies"]:
        v = d["verify"]["hcw2"]
        assert abs(v["along_track_drift_m_per_orbit"]) < 0.01 * abs(v["before"]["along_track_drift_m_per_orbit"])
        assert "along_track_drift_m_per_orbit" in d["verify"]["truth"] and "drift_index_pct" in d["verify"]["truth"]


def test_ginn_example5_mhcw_reduces_cross_track_error_against_truth():
    """Ginn Fig. 6.7: the MHCW prediction from the MHCW ICs follows the truth cross-track motion
    better than the HCW prediction from the HCW ICs."""
    from formopt.models import get_model
    from formopt.propagate import propagate

    prob = load_problem(P / "ginn_example5.yaml")
    ch = prob.chief
    for d in prob.deputies:
        ss_ic = apply("ss", ch, d.lvlh).after
        hcw_ic = apply("hcw", ch, d.lvlh).after
        tr_ss = propagate(get_model("truth"), ch, ss_ic, 5, 100)
        tr_h = propagate(get_model("truth"), ch, hcw_ic, 5, 100)
        pred_ss = propagate(get_model("ss"), ch, ss_ic, t_s=tr_ss.t, method="analytic").lvlh
        pred_h = propagate(get_model("hcw"), ch, hcw_ic, t_s=tr_h.t, method="analytic").lvlh
        e_ss = np.abs(tr_ss.lvlh[:, 2] - pred_ss[:, 2]).max()
        e_h = np.abs(tr_h.lvlh[:, 2] - pred_h[:, 2]).max()
        print(f"{d.name}: max cross-track error vs truth over 5 orbits: MHCW {e_ss * 1e3:.1f} m, HCW {e_h * 1e3:.1f} m")
        assert e_ss < 0.8 * e_h, (d.name, e_ss, e_h)


@pytest.mark.parametrize("method", [m for m in METHODS if m != "energy"])
def test_every_method_on_the_thesis_deputies(method):
    prob = load_problem(P / "ginn_example1.yaml")
    for d in prob.deputies:
        c = apply(method, prob.chief, d.lvlh)
        assert c.after.shape == (6,) and np.all(np.isfinite(c.after))
        assert np.allclose(c.after[:3], c.before[:3])  # velocity-only corrections
        if method in ("ss_mean", "ss2_mean"):
            # Ginn's mean-orbit states: the J2 term (alpha_2, beta_2 motion of the mean frame)
            # is ~1.2 m/s for this chief; they are not corrections of a real-chief LVLH state
            assert 1e-3 < c.dv_norm_kms < 2e-3
        elif method == "j2_invariant" and d is prob.deputies[1]:
            # deputy 2's cross-track motion is an inclination difference at the node: equal mean
            # node rates need di ~ 0, i.e. its vz removed (notes/j2_invariant.md): 8.83 m/s
            assert 8.8e-3 < c.dv_norm_kms < 8.9e-3
        elif method in ("j2_invariant", "j2_drift_free"):
            assert c.dv_norm_kms < 3e-5      # 21.0 mm/s: the mean-element drift-free condition of a 10 km state
        else:
            assert c.dv_norm_kms < 2e-5


def test_correct_rejects_bad_options(capsys):
    f = str(P / "ginn_example1.yaml")
    assert main(["correct", f, "--method", "th", "--solve-for", "x"]) == 2
    assert "--solve-for" in capsys.readouterr().err
    assert main(["correct", f, "--method", "th", "--verify-orbits", "-1"]) == 2
    capsys.readouterr()
    assert main(["correct", f, "--method", "hcw", "--mean-orbit-term"]) == 2
    assert "--mean-orbit-term: only with --method ss" in capsys.readouterr().err  # the flag, not apply()'s argument


def test_energy_infeasible_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "far.yaml"
    bad.write_text("""name: far
body: normalized
chief: {elements: {a_km: 1.0, e: 0.0, i_deg: 10, f_deg: 0}}
deputies: [{name: d, lvlh: {r_km: [1.5, 0, 0], v_kms: [0, 0, 0]}}]
""")
    assert main(["correct", str(bad), "--method", "energy"]) == 2
    assert "2 a0" in capsys.readouterr().err


def test_correct_document_carries_the_mean_roe(tmp_path):
    """Each deputy of a correct result carries D'Amico's ROE of the mean elements before and after.
    SSO 1 km PCO: the mean δa before is the truth drift's source (-3 pi δa per orbit: -41.7 m/orbit
    <-> 4.43 m), j2_drift_free zeroes it and leaves the e / i vectors (0.5 / 1.0 km) as they were."""
    out = tmp_path / "o"
    assert main(["correct", str(P / "sso_leo_shooting.yaml"), "--method", "j2_drift_free", "--out", str(out), "-q"]) == 0
    dep = json.loads((out / "result.json").read_text())["deputies"][0]
    before, after = dep["roe"]["before"], dep["roe"]["after"]
    drift = dep["predicted"]["drift_before_m_per_orbit"]
    assert -3 * np.pi * before["da_km"] * 1e3 == pytest.approx(drift, rel=0.01)
    assert abs(after["da_km"]) < 1e-5 < abs(before["da_km"])
    assert after["di_km"] == pytest.approx(before["di_km"], rel=1e-4) == pytest.approx(1.0, rel=2e-3)
    assert after["de_km"] == pytest.approx(0.5, rel=2e-2)
