"""The body catalogue (configs/*.yaml): Moon, Mars, Venus with their cited constants, every body
by name in a problem, and a Mars chief problem that validates, propagates and corrects with the
Mars mu / Re / J2 reaching both the analytical model and the truth propagation."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from formopt.cli import main
from formopt.constants import ConfigError, body_catalogue, body_from_mapping, load_body
from formopt.problem import load_problem, problem_from_mapping
from formopt.tasks import run_task

# the values cited in each config file's header (source: field): mu km^3/s^2, equatorial radius km, J2
CITED = {
    "mars": (42828.37362, 3396.19, 1960.45e-6),     # JPL SSD (MAR097); JPL SSD / IAU WGCCRE; NSSDC fact sheet
    "venus": (324858.592, 6051.8, 4.458e-6),        # JPL Horizons (DE440/441); JPL SSD / IAU WGCCRE; NSSDC fact sheet
    "moon": (4902.800, 1738.1, 2.0272e-4),          # JPL SSD (DE440); NSSDC fact sheet; Gapcynski et al. 1975
    "earth_jgm2": (398600.4418, 6378.137, 1.082626925638815e-3),
}

MARS_PROBLEM = {
    "name": "mars_pair",
    "body": "mars",
    "chief": {"elements": {"a_km": 3796.19, "e": 0.001, "i_deg": 45.0, "raan_deg": 0.0, "argp_deg": 0.0, "f_deg": 0.0}},
    "deputies": [{"name": "d1", "projected_circular": {"rho_km": 1.0, "alpha_deg": 0.0}}],
    "propagate": {"model": "truth", "orbits": 3, "samples": 100},
}


def test_catalogue_lists_every_shipped_body_with_its_source():
    cat = body_catalogue()
    assert {"moon", "mars", "venus", "earth_jgm2", "earth_twobody", "earth_ginn_thesis", "normalized"} <= set(cat)
    assert not any(k.startswith("solver_") for k in cat)          # solver configs are not bodies
    for name, (mu, re, j2) in CITED.items():
        b = cat[name]
        assert (b.name, b.mu, b.radius, b.re, b.j2) == (name, mu, re, re, j2)
    for name in ("moon", "mars", "venus"):
        src = cat[name].source
        assert "mu " in src and "re " in src and "j2 " in src    # each constant names where it comes from
    assert "JGM-2" in cat["earth_jgm2"].source                   # no source: field -> the file's header comment
    for b in cat.values():
        assert b.source and "\n" not in b.source


@pytest.mark.parametrize("name", sorted(CITED) + ["normalized"])
def test_every_body_loads_by_name_in_a_problem(name):
    b = load_body(name)
    a = 1.1 * b.re if name != "normalized" else 1.0
    raw = {"name": f"p_{name}", "body": name, "chief": {"elements": {"a_km": a, "e": 0.0, "i_deg": 30.0, "f_deg": 0.0}},
           "deputies": [{"lvlh": {"r_km": [0.001, 0.0, 0.0], "v_kms": [0.0, 0.0, 0.0]}}]}
    p = problem_from_mapping(raw)
    assert p.body == b and p.body.name == name
    # the chief's Keplerian period uses the body's mu: T = 2 pi sqrt(a^3 / mu)
    assert p.chief.period == pytest.approx(2 * math.pi * math.sqrt(a**3 / b.mu), rel=1e-12)


def test_unknown_body_names_the_catalogue():
    with pytest.raises(ConfigError, match=r"body: unknown config 'pluto' \(available: .*mars.*moon.*venus"):
        load_body("pluto")


def test_source_is_a_config_field_not_an_inline_body_field():
    inline = {"mu_km3_s2": 42828.37362, "re_km": 3396.19, "j2": 1.96045e-3}
    assert body_from_mapping(inline).source == ""
    with pytest.raises(ConfigError, match=r"body\.'source': unknown field \(allowed: j2, mu_km3_s2, name, re_km\)"):
        body_from_mapping(dict(inline, source="my notes"))
    assert body_from_mapping(dict(inline, source="my   notes"), config_file=True).source == "my notes"
    with pytest.raises(ConfigError, match=r"body\.source: expected a string"):
        body_from_mapping(dict(inline, source=3), config_file=True)


@pytest.fixture(scope="module")
def mars_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("mars") / "mars_pair.yaml"
    p.write_text(yaml.safe_dump(MARS_PROBLEM, sort_keys=False))
    return p


def test_mars_problem_validates_and_propagates_on_the_cli(mars_file, capsys):
    assert main(["validate", str(mars_file)]) == 0
    assert "mars_pair: chief a = 3796.190 km" in capsys.readouterr().out
    assert main(["propagate", str(mars_file), "--no-plots"]) == 0
    out = capsys.readouterr().out
    T = 2 * math.pi * math.sqrt(3796.19**3 / CITED["mars"][0])      # 7101.27 s
    assert f"span 3 orbits = {3 * load_problem(mars_file).chief.period:.1f} s" in out
    assert load_problem(mars_file).chief.period == pytest.approx(T, rel=1e-9)   # e = 0.001: osculating a given
    assert "d1" in out


def test_mars_j2_reaches_the_ss_correction_and_the_truth_model(mars_file):
    """The ss correction (Ginn Eq. 5.13, 5.19) with the cited Mars J2 and Re: ydot0 = -2 n sqrt(1 + s) x0;
    flown in truth, the drift it removes is the one the ss model predicts (the J2 of the truth
    propagation is the same Mars J2). With J2 = 0 the correction would be zero."""
    mu, re, j2 = CITED["mars"]
    problem = load_problem(mars_file)
    doc = run_task(problem, "correct", {"method": "ss", "verify_orbits": 3, "verify_models": ["truth"]})
    d = doc["deputies"][0]
    a, i = problem.chief.a, math.radians(45.0)
    n = math.sqrt(mu / a**3)
    s = 3 * j2 * re**2 * (1 + 3 * math.cos(2 * i)) / (8 * a**2)
    x0 = np.asarray(d["before"])[0]
    assert np.asarray(d["after"])[4] == pytest.approx(-2 * n * math.sqrt(1 + s) * x0, rel=1e-12)
    assert d["dv_norm_mps"] == pytest.approx(2.603e-4, abs=5e-7)       # 0.26 mm/s: Mars' J2 is 1.8x Earth's
    assert d["dv_mps"] == pytest.approx([0.0, -d["dv_norm_mps"], 0.0], abs=1e-15)   # the LVLH vector: along-track only
    truth = d["verify"]["truth"]
    removed = truth["before"]["along_track_drift_m_per_orbit"] - truth["along_track_drift_m_per_orbit"]
    predicted = d["predicted"]["drift_before_m_per_orbit"]           # -5.55 m/orbit in ss
    assert predicted == pytest.approx(-5.553, abs=0.005)
    assert removed == pytest.approx(predicted, rel=0.01)
