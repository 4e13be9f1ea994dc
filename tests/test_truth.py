"""The truth model: integrals of motion and the drift of the thesis' HCW deputies."""
import numpy as np

from formopt.models import get_model
from formopt.propagate import propagate
from formopt.verify import trajectory_metrics


def j2_hamiltonian(X, body):
    """Book Eq. 4.94 (v^2/2 - mu/r {1 - J2/2 (Re/r)^2 (3 Z^2/r^2 - 1)}) for rows of ECI states."""
    r = np.linalg.norm(X[:, :3], axis=1)
    Z = X[:, 2]
    pot = -body.mu / r * (1 - 0.5 * body.j2 * (body.re / r) ** 2 * (3 * Z**2 / r**2 - 1))
    return 0.5 * np.sum(X[:, 3:] ** 2, axis=1) + pot


def polar_momentum(X):
    """Book Eq. 4.95: h . K = X Ydot - Y Xdot."""
    return X[:, 0] * X[:, 4] - X[:, 1] * X[:, 3]


def test_truth_conserves_j2_integrals(ginn):
    tr = propagate(get_model("truth"), ginn.chief, ginn.deputies[0].lvlh, 5, 200)
    for X in (tr.eci_chief, tr.eci_deputy):
        H = j2_hamiltonian(X, ginn.body)
        hK = polar_momentum(X)
        assert np.abs(H / H[0] - 1).max() < 1e-10
        assert np.abs(hK / hK[0] - 1).max() < 1e-10


def test_truth_drift_of_thesis_deputies(ginn):
    """Thesis Sec. 3.5: deputy 1 with its HCW ICs 'drifts about 155 m per orbit' (measure not
    defined, ERRATA). Measured here over 5 orbits with both definitions (see formopt.metrics):
    the secular drift (slope of the per-orbit mean of y) is -184.7 m/orbit; y sampled at whole
    periods drifts -248.9 m/orbit (it also sees the growing periodic part)."""
    out = {}
    for d in ginn.deputies:
        tr = propagate(get_model("truth"), ginn.chief, d.lvlh, 5, 200)
        out[d.name] = trajectory_metrics(tr, ginn.chief)
    m1 = out["deputy1"]
    assert abs(m1["along_track_drift_m_per_orbit"] - (-184.68)) < 0.1
    assert abs(m1["along_track_drift_m_per_orbit_at_periods"] - (-248.9)) < 0.5
    assert abs(out["deputy2"]["along_track_drift_m_per_orbit"] - (-143.54)) < 0.1
    assert m1["lvlh_frame_rate"] == "exact"
    # the drift is a real energy (semi-major axis) mismatch of the linear ICs
    assert m1["sma_difference_m"] > 1.0
