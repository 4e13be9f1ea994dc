"""ss / ss2 as models of the deputy relative to the real J2 chief (issue: ss models).

Ginn's forced Eq. 5.21 / 5.27 (models ss_mean / ss2_mean) describe motion about a mean circular
reference orbit: the chief itself moves there. ss / ss2 are the deputy's motion minus the
chief's. Against the J2 truth model (same LVLH ICs in every model, like
``formopt propagate FILE --model M --reference truth``) their error is of hcw's order.
Errors: max over the span of |model - truth| per axis and of the position-error norm, km.
"""
from pathlib import Path

import numpy as np
import pytest

from formopt.models import get_model
from formopt.models.ss_solution import ss_constants, ss_forced
from formopt.problem import load_problem
from formopt.propagate import propagate

P = Path(__file__).resolve().parents[1] / "problems"
CASES = ("sso_leo_shooting", "ginn_example1")


def _errors(case, orbits, models=("hcw", "ss", "ss2", "ss_mean", "ss2_mean")):
    prob = load_problem(P / f"{case}.yaml")
    out = {}
    for d in prob.deputies:
        tr = propagate(get_model("truth", rate=prob.frame_rate), prob.chief, d.lvlh, orbits, 100)
        row = {}
        for m in models:
            try:
                e = propagate(get_model(m), prob.chief, d.lvlh, t_s=tr.t).lvlh[:, :3] - tr.lvlh[:, :3]
            except RuntimeError:  # ss2_mean escapes over 30 orbits (SSO)
                row[m] = None
                continue
            row[m] = np.r_[np.abs(e).max(axis=0), np.linalg.norm(e, axis=1).max()]
        out[d.name] = row
    return out


def _check_25pct(case, orbits, capsys):
    for dep, row in _errors(case, orbits).items():
        h = row["hcw"]
        with capsys.disabled():
            print(f"\n[{case} {dep} {orbits} orbits] max error vs truth (m) radial/along/cross/norm: "
                  + "; ".join(f"{m} " + ("diverges" if v is None else "/".join(f"{1e3 * a:.0f}" for a in v))
                              for m, v in row.items()))
        for m in ("ss", "ss2"):
            for k in (1, 3):  # along-track and the position-error norm
                assert row[m][k] <= 1.25 * h[k], (m, k, row[m][k], h[k])  # better than hcw is fine
        assert row["ss_mean"][1] > 50 * h[1]  # the mean-orbit forcing against a real J2 chief
    return True


@pytest.mark.parametrize("case", CASES)
def test_ss_error_against_truth_is_hcw_order_5_orbits(case, capsys):
    assert _check_25pct(case, 5, capsys)


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES)
def test_ss_error_against_truth_is_hcw_order_30_orbits(case, capsys):
    assert _check_25pct(case, 30, capsys)


def test_cross_track_mhcw_vs_hcw():
    """Ginn Fig. 6.7 (i = 35 deg): MHCW follows truth cross-track better than HCW; it is not a
    general property: for the SSO chief (i = 98.2 deg, s < 0) MHCW's cross-track error is larger."""
    th = _errors("ginn_example1", 5, ("hcw", "ss"))
    for row in th.values():
        assert row["ss"][2] < 0.8 * row["hcw"][2]
    sso = _errors("sso_leo_shooting", 5, ("hcw", "ss"))["pco1km"]
    assert sso["ss"][2] > 1.5 * sso["hcw"][2]


def test_deputy_at_origin_stays_there_only_in_the_relative_models():
    prob = load_problem(P / "ginn_example1.yaml")
    for m in ("ss", "ss2"):
        tr = propagate(get_model(m), prob.chief, np.zeros(6), 2, 50)
        assert np.abs(tr.lvlh).max() == 0.0
    tr = propagate(get_model("ss_mean"), prob.chief, np.zeros(6), 2, 50)
    assert np.abs(tr.lvlh[:, :3]).max() > 0.1  # km: the chief's own forced motion about the mean orbit


@pytest.mark.parametrize("order", ["", "2"])
def test_relative_model_is_deputy_minus_chief_in_the_mean_model(order):
    """ss = ss_mean(deputy) - ss_mean(chief from the origin): exact (linear); ss2 (Eq. 5.27 without
    the J2 forcing) differs from the difference by the quadratic cross terms eps (2 x_c x, ...)."""
    prob = load_problem(P / "ginn_example1.yaml")
    ch = prob.chief
    x0 = prob.deputies[0].lvlh
    mean, rel = get_model(f"ss{order}_mean"), get_model(f"ss{order}")
    d = propagate(mean, ch, x0, 3, 100, method="integrate")
    c = propagate(mean, ch, np.zeros(6), 3, 100, method="integrate")
    r = propagate(rel, ch, x0, 3, 100, method="integrate")
    err = np.abs(d.lvlh - c.lvlh - r.lvlh)[:, :3].max()
    if order == "":
        assert err < 1e-8
        b = ch.body
        cst = ss_constants(b.mu, b.re, b.j2, ch.a, ch.elements.i)
        assert np.allclose(c.lvlh, ss_forced(c.t, cst, ch.elements.u), rtol=0, atol=1e-8)
    else:
        # the eps (x_c x_d) cross terms of Eq. 5.27 (|x_c| ~ 0.5 km): a few % of the deputy's range
        assert 1e-4 < err < 0.05 * np.abs(r.lvlh[:, :3]).max()
