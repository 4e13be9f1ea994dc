"""CLI contract: bad input -> one-line error naming the field, exit code 2; result.json shape."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from formopt.cli import main

ROOT = Path(__file__).resolve().parent.parent
BAD = sorted((ROOT / "tests" / "bad_problems").glob("*.yaml"))


def expected_field(path: Path) -> str:
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: ")
    return first[len("# expect: "):].strip()


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
@pytest.mark.parametrize("command", ["validate", "propagate"])
def test_bad_problem_one_line_error_exit_2(path, command, capsys):
    rc = main([command, str(path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1, err
    assert expected_field(path) in err[0]


def test_bad_problems_cover_the_issue_cases():
    names = {p.stem for p in BAD}
    for case in ("missing_name", "wrong_type_a", "e_ge_1", "perigee_below", "unknown_model"):
        assert case in names


def test_unknown_model_option_exit_2(capsys):
    rc = main(["propagate", str(ROOT / "problems" / "ginn_example1.yaml"), "--model", "hill3"])
    assert rc == 2 and "--model" in capsys.readouterr().err


def test_validate_every_shipped_problem(capsys):
    for p in sorted((ROOT / "problems").glob("*.yaml")):
        assert main(["validate", str(p)]) == 0, p


def test_propagate_writes_result_json(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["propagate", str(ROOT / "problems" / "ginn_example1.yaml"), "--orbits", "3", "--samples", "50", "--out", str(out)])
    assert rc == 0
    doc = json.loads((out / "result.json").read_text())
    assert doc["problem"] == "ginn_example1" and doc["model"] == "truth"
    assert len(doc["t_s"]) == 151 and len(doc["deputies"]) == 2
    d1 = doc["deputies"][0]
    assert d1["name"] == "deputy1" and len(d1["lvlh"]) == 151 and len(d1["lvlh"][0]) == 6
    assert abs(d1["metrics"]["along_track_drift_m_per_orbit"] - (-184.7)) < 1.0
    assert {"drift_index_km", "drift_index_pct", "sma_difference_m", "energy_mismatch_km2_s2"} <= set(d1["metrics"])
    assert sorted(p.name for p in out.iterdir()) == ["errors.png", "orbit.png", "result.json", "summary.md"]
    table = capsys.readouterr().out
    assert "deputy1" in table and "drift" in table


@pytest.mark.parametrize("model", ["nonlinear", "hcw", "hcw2", "th", "th2", "ss", "ss2"])
def test_propagate_every_model(model, capsys):
    assert main(["propagate", str(ROOT / "problems" / "ginn_example1.yaml"), "--model", model, "--orbits", "2", "--samples", "40"]) == 0
    assert model in capsys.readouterr().out


def test_bad_input_leaves_no_output_dir(tmp_path):
    out = tmp_path / "never"
    assert main(["propagate", str(BAD[0]), "--out", str(out)]) == 2
    assert not out.exists()


def test_console_script_exit_code():
    r = subprocess.run([sys.executable, "-m", "formopt.cli", "validate", str(ROOT / "tests" / "bad_problems" / "e_ge_1.yaml")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "chief.elements.e" in r.stderr


def test_solve_that_fails_its_truth_check_exits_1(tmp_path, capsys):
    """A shooting design in HCW flown in J2 truth with a 5 cm/orbit tolerance fails the truth
    check: exit code 1, the reason on stderr, and result.json says status failed."""
    import yaml

    raw = yaml.safe_load((ROOT / "problems" / "sso_leo_shooting.yaml").read_text())
    raw["design"].update(model="hcw", horizon_orbits=1)
    f = tmp_path / "fail.yaml"
    f.write_text(yaml.safe_dump(raw))
    out = tmp_path / "out"
    rc = main(["solve", str(f), "--out", str(out), "--no-plots"])
    assert rc == 1
    assert "failed" in capsys.readouterr().err
    assert json.loads((out / "result.json").read_text())["status"] == "failed"
