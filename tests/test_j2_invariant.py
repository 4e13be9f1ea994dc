"""The j2_invariant correction (formopt.corrections.j2_invariant) in the truth model.

Truth evidence (numbers in notes/j2_invariant.md, bench/j2_invariant_survey.py): the corrected
state's truth along-track drift (per-orbit mean of y, 30 orbits, as `correct --verify-orbits`)
and the growth of its cross-track amplitude over 30 days against hcw, ss and ss2; the drift-free
condition alone against ss / ss2 on bench/model_errors.py's random states (issue 10).
"""
import numpy as np
import pytest

from formopt import fastprop
from formopt.cli import main
from formopt.constants import load_body
from formopt.corrections import REGISTRY, CorrectionError, apply
from formopt.corrections.j2_invariant import PERIGEE_E_MIN, _Problem, j2_invariant_correct, orbit_unit
from formopt.elements import Chief, Elements
from formopt.models import get_model
from formopt.periods import PERIGEE_E_MIN as PERIODS_E_MIN
from formopt.periods import orbit_period
from formopt.problem import load_problem
from formopt.propagate import propagate
from formopt.truth_check import trajectory_metrics, verify_in_truth
from tests.conftest import PROBLEMS as P

BODY = load_body()


def _chief(a, e, i, w, f):
    return Chief.from_elements(BODY, Elements(a, e, np.radians(i), 0.3, np.radians(w), np.radians(f)))


def _states(ch, n, seed=7, lo=0.5, hi=5.0):
    """bench/j2_invariant_survey.random_states: size uniform in [lo, hi] km, HCW-scale velocity."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        rho = rng.uniform(lo, hi)
        d, v = rng.normal(size=3), rng.normal(size=3)
        out.append(np.r_[rho * d / np.linalg.norm(d), rho * ch.n * v / np.linalg.norm(v)])
    return np.array(out)


def _drift(ch, x, orbits=30):
    return verify_in_truth(ch, x, orbits)[1]["along_track_drift_m_per_orbit"]


def _growth_m(ch, x, days=30.0, per_orbit=40):
    """a_c (max |z / r_c| over the last orbit - over the first) of a truth flight of ``days``, m."""
    K = int(np.ceil(days * 86400.0 / ch.period))
    tr = fastprop.propagate_truth(ch, x, orbits=K, samples=K * per_orbit + 1, engine="chunk")
    z = np.abs(tr.lvlh[:, 2]) / np.linalg.norm(tr.eci_chief[:, :3], axis=1)
    return float((z[-per_orbit - 1:].max() - z[:per_orbit + 1].max()) * ch.a * 1e3)


def test_registry_entry():
    e = REGISTRY["j2_invariant"]
    assert e.derived_for == "truth" and "Schaub & Alfriend" in e.equations and "0.7" in e.domain


def test_sso_problem_in_truth(capsys):
    """sso_leo_shooting's 1 km PCO: truth drift -41.75 m/orbit with its HCW velocities, -0.0054
    after the j2_invariant impulse (2.36 mm/s); the prediction is the verification."""
    prob = load_problem(P / "sso_leo_shooting.yaml")
    ch, x = prob.chief, prob.deputies[0].lvlh
    c = apply("j2_invariant", ch, x)
    assert c.model == "truth" and np.array_equal(c.after[:3], x[:3])
    assert 2.3 < c.dv_norm_kms * 1e6 < 2.4                              # mm/s
    before, after = _drift(ch, x), _drift(ch, c.after)
    p = c.predicted
    assert p["drift_before_m_per_orbit"] == pytest.approx(before, rel=2e-3)
    assert abs(p["drift_after_m_per_orbit"]) < 1e-6
    assert abs(after) < 0.02 < 40.0 < abs(before)
    assert abs(p["cross_track_growth_after_m_per_orbit"]) < 1e-6
    assert p["mean_roe_after"]["da_km"] == pytest.approx(p["mean_da_after_m"] * 1e-3)
    assert main(["correct", str(P / "sso_leo_shooting.yaml"), "--method", "j2_invariant", "--verify-orbits", "30"]) == 0
    out = capsys.readouterr().out
    assert "derived for model 'truth'" in out and "-0.005" in out


CASES = {  # (a, e, i, argp, f), states
    "i45_u30": ((6900.0, 0.0, 45.0, 0.0, 30.0), 3),
    "e01_i63": ((7600.0, 0.1, 63.0, 30.0, 20.0), 3),
    "sso": ((7078.0, 0.001, 98.2, 0.0, 0.0), 2),
}


@pytest.mark.parametrize("case", list(CASES))
def test_truth_drift_and_cross_track_growth_beat_hcw_and_ss(case, capsys):
    """Random 0.5-5 km states: j2_invariant's truth drift and 30-day cross-track growth against
    hcw and ss (their worst / best over the states)."""
    el, n = CASES[case]
    ch = _chief(*el)
    res = {m: ([], []) for m in ("hcw", "ss", "j2_invariant")}
    for x in _states(ch, n):
        for m in res:
            xa = apply(m, ch, x).after
            res[m][0].append(abs(_drift(ch, xa)))
            res[m][1].append(abs(_growth_m(ch, xa)))
    with capsys.disabled():
        print(f"\n[{case}] " + "; ".join(f"{m}: drift max {max(d):.3g} m/orbit, growth max {max(g):.3g} m"
                                        for m, (d, g) in res.items()))
    jd, jg = res["j2_invariant"]
    for m in ("hcw", "ss"):
        assert max(jd) < 0.01 * min(res[m][0])
        assert max(jg) < 0.02 * min(res[m][1])
    assert max(jd) < 0.2 and max(jg) < 10.0


def test_minimum_norm_and_converged():
    """The Newton fixed point: both residuals zero and dv orthogonal to the null space of the
    constraint Jacobian (the Lagrange condition of min |dv|)."""
    ch = _chief(7600.0, 0.1, 63.0, 30.0, 20.0)
    x = _states(ch, 1, seed=11)[0]
    after, pred = j2_invariant_correct(ch, x)
    dv = after[3:] - x[3:]
    prob = _Problem(ch, x, "both", "exact")
    assert np.max(np.abs(prob.residual(dv))) < 1e-9
    J = prob.jacobian(dv)
    null = np.linalg.svd(J)[2][-1]
    assert abs(null @ dv) < 1e-6 * np.linalg.norm(dv)
    assert pred["newton_iterations"] <= 8


def test_schaub_alfriend_pair_leaves_mean_y_drift_for_eccentric_chief():
    """e = 0.3: equal mean rates of M + argp (Schaub & Alfriend) leave a (eta - 1 - e^2/2) dM_dot
    of mean-y drift; predicted -2.15, truth -2.17 m/orbit for this state; the default condition
    (zero mean-y rate) leaves 0.02."""
    ch = _chief(9500.0, 0.3, 50.0, 60.0, 200.0)
    x = _states(ch, 1)[0]
    sa, p_sa = j2_invariant_correct(ch, x, "schaub_alfriend")
    both, p_both = j2_invariant_correct(ch, x, "both")
    d_sa, d_both = _drift(ch, sa), _drift(ch, both)
    assert abs(p_sa["drift_after_m_per_orbit"]) > 1.0
    assert d_sa == pytest.approx(p_sa["drift_after_m_per_orbit"], rel=0.03)
    assert abs(p_sa["mean_dl_drift_after_m_per_orbit"]) < 1e-6       # what it solved for
    assert abs(d_both) < 0.05


def test_orbit_unit_is_the_truth_orbit_period():
    assert PERIGEE_E_MIN == PERIODS_E_MIN
    for el in ((7078.0, 0.001, 98.2, 0.0, 0.0), (7600.0, 0.1, 63.0, 30.0, 20.0), (9500.0, 0.3, 50.0, 60.0, 200.0)):
        ch = _chief(*el)
        T = orbit_period(ch, True)   # perigee to perigee in truth for e >= 0.01
        assert orbit_unit(ch) == pytest.approx(T, rel=2e-6)   # 2 pi / M_dot of the MEAN elements
        if ch.e >= 0.01:
            assert abs(ch.period / T - 1) > 1e-4                 # the osculating period is not


def test_unreachable_node_condition_is_a_clear_error(tmp_path, capsys):
    ch = _chief(6900.0, 0.0, 45.0, 0.0, 89.8)
    x = np.array([0.5, 0.0, 1.0, 0.0, -0.0011, 0.0])
    with pytest.raises(CorrectionError, match="node-rate condition not reachable"):
        apply("j2_invariant", ch, x)
    after, _ = j2_invariant_correct(ch, x, "along_track")     # the drift-free condition alone is
    assert np.linalg.norm(after[3:] - x[3:]) < 1e-5
    f = tmp_path / "u90.yaml"
    f.write_text("name: u90\nchief:\n  elements: {a_km: 6900.0, e: 0.0, i_deg: 45.0, f_deg: 89.8}\n"
                 "deputies:\n  - name: d1\n    lvlh: {r_km: [0.5, 0.0, 1.0], v_kms: [0.0, -0.0011, 0.0]}\n")
    assert main(["correct", str(f), "--method", "j2_invariant"]) == 2
    err = capsys.readouterr().err.strip()
    assert "node-rate condition not reachable" in err and "\n" not in err and "Traceback" not in err


def _survey_states(per_chief):
    """bench/model_errors.py --survey's states (same seed and order), the first per_chief per chief."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("model_errors", P.parent / "bench" / "model_errors.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    SURVEY_CHIEFS = mod.SURVEY_CHIEFS

    rng = np.random.default_rng(1)
    for inc, a, u in SURVEY_CHIEFS:
        ch = Chief.from_elements(BODY, Elements(a=a, e=0.0, i=np.radians(inc), raan=0.3, argp=0.0, f=np.radians(u)))
        for k in range(8):
            rho = (1.0, 3.0, 10.0)[k % 3]
            x = np.r_[rng.uniform(-1, 1, 3) * rho, rng.uniform(-1, 1, 3) * rho * ch.n]
            if k < per_chief:
                yield ch, x


def _survey(per_chief):
    out = {"ss": [], "ss2": [], "mean": []}
    for ch, x in _survey_states(per_chief):
        for m in out:
            xa = j2_invariant_correct(ch, x, "along_track")[0] if m == "mean" else apply(m, ch, x).after
            tr = propagate(get_model("truth"), ch, xa, 5, 100)
            out[m].append(abs(trajectory_metrics(tr, ch)["along_track_drift_m_per_orbit"]))
    return {m: np.array(v) for m, v in out.items()}


def _check_survey(r, capsys):
    with capsys.disabled():
        print("\n" + "; ".join(f"{m}: median {np.median(v):.3g} max {np.max(v):.3g} m/orbit" for m, v in r.items()))
    assert np.all(r["mean"] < r["ss"]) and np.all(r["mean"] < r["ss2"])
    assert np.median(r["mean"]) < 0.02 * min(np.median(r["ss"]), np.median(r["ss2"]))


def test_drift_free_condition_alone_beats_ss_and_ss2(capsys):
    """Issue 10: the mean-element drift-free condition on 12 of model_errors' 48 states."""
    _check_survey(_survey(2), capsys)


@pytest.mark.slow
def test_drift_free_condition_alone_beats_ss_and_ss2_all_48(capsys):
    _check_survey(_survey(8), capsys)
