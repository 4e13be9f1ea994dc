"""What `formopt correct` prints as the predicted drift equals what its own `--verify-orbits` check
shows in the model the method names (issue: "what it prints as predicted equals what that
propagation shows"), for every method on shipped problems, and the correction leaves at most 1 %
of the drift it had there plus 5 cm/orbit.

The prediction over an N-orbit check is ``drift_after_m_per_orbit`` plus N times
``drift_growth_m_per_orbit_per_orbit`` (the second-order models' own along-track acceleration),
exactly what the CLI prints and stores as ``predicted.drift_after_over_verify_m_per_orbit``.
"""
import pytest

from formopt.corrections import DERIVED_FOR, predicted_drift_m_per_orbit
from formopt.corrections import Correction
from formopt.problem import load_problem
from formopt.tasks import run_correct

ORBITS = 5.0
CASES = [  # (problem, method): every method on a problem inside its domain
    ("ginn_example1.yaml", "hcw"), ("ginn_example1.yaml", "vaddi"), ("ginn_example1.yaml", "ss"),
    ("ginn_example1.yaml", "ss2"), ("sso_leo_shooting.yaml", "ss"), ("sso_leo_shooting.yaml", "ss2"),
    ("ginn_example5.yaml", "ss_mean"), ("ginn_example6.yaml", "ss2_mean"),
    ("sengupta_fig4.yaml", "th"), ("sengupta_fig4.yaml", "sengupta"), ("book_example4_2.yaml", "energy"),
]


def _pred(entry) -> float:
    c = Correction(method="", before=entry["before"], after=entry["after"], predicted=entry["predicted"])
    return predicted_drift_m_per_orbit(c, ORBITS)


@pytest.mark.parametrize("problem,method", CASES)
def test_printed_prediction_is_the_verification(problem, method):
    p = load_problem(f"problems/{problem}")
    model = DERIVED_FOR[method]
    deps = run_correct(p, method, ORBITS, verify_models=(model,))
    for entry, _ in deps:
        v = entry["verify"][model]
        before, after = v["before"]["along_track_drift_m_per_orbit"], v["along_track_drift_m_per_orbit"]
        assert abs(after) <= 0.01 * abs(before) + 0.05, (entry["name"], before, after)
        pred = _pred(entry)
        assert pred is not None
        assert abs(pred - after) <= 0.01 * abs(before) + 0.05, (entry["name"], pred, after)
