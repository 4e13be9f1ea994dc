"""Frames: ECI <-> chief LVLH (Hill) relative states, J2 acceleration, Tschauner-Hempel scaling.

LVLH axes (Ginn Eq. 3.1, 3.3; book Eq. 4.97, 4.99): x = r_c/|r_c| (radial), z = h_c/|h_c|
(orbit normal), y = z x x (along-track). Relative velocities are rotating-frame derivatives
(transport theorem, Ginn Eq. 3.32): v_L = C (v_d - v_c) - omega x rho_L.

Frame angular velocity, in LVLH components:
- ``rate="exact"`` (default): omega = (r_c a_h / h, 0, h / r_c^2), a_h the orbit-normal component
  of the chief's perturbing (J2) acceleration. This is what differentiating book Eq. 4.97 gives
  (Eq. 4.98 carries it through h-dot); the x component is the roll of the orbit plane under J2.
- ``rate="ginn"``: omega = r_c x v_c / r_c^2 (Ginn Eq. 3.33), which drops the roll term. With J2
  it differs from the exact rate by up to ~9 mm/s in relative velocity for a 10 km formation
  in the thesis' orbit; identical when J2 = 0 or the chief is at a node.
"""
from __future__ import annotations

import numpy as np

from .constants import Body

RATES = ("exact", "ginn")


def j2_accel(r: np.ndarray, body: Body) -> np.ndarray:
    """J2 perturbing acceleration in ECI (Ginn Eq. 3.20; book Eq. 4.93), km/s^2."""
    r = np.asarray(r, float)
    rn2 = r @ r
    rn = np.sqrt(rn2)
    k = -1.5 * body.mu * body.j2 * body.re**2 / rn**5
    z2 = 5.0 * r[2] ** 2 / rn2
    return k * np.array([r[0] * (1.0 - z2), r[1] * (1.0 - z2), r[2] * (3.0 - z2)])


def gravity_accel(r: np.ndarray, body: Body) -> np.ndarray:
    """Two-body + J2 acceleration in ECI (Ginn Eq. 3.27-3.28)."""
    r = np.asarray(r, float)
    return -body.mu * r / np.linalg.norm(r) ** 3 + j2_accel(r, body)


def lvlh_dcm(rc: np.ndarray, vc: np.ndarray) -> np.ndarray:
    """[ON]: rows are the LVLH unit vectors in ECI (Ginn Eq. 3.3). rho_L = C @ rho_N."""
    xh = rc / np.linalg.norm(rc)
    h = np.cross(rc, vc)
    zh = h / np.linalg.norm(h)
    yh = np.cross(zh, xh)
    return np.vstack([xh, yh, zh])


def lvlh_rate(rc: np.ndarray, vc: np.ndarray, body: Body | None, rate: str = "exact") -> np.ndarray:
    """Angular velocity of the LVLH frame w.r.t. ECI, in LVLH components (rad/s)."""
    if rate not in RATES:
        raise ValueError(f"rate must be one of {RATES}, got {rate!r}")
    rn = np.linalg.norm(rc)
    hvec = np.cross(rc, vc)
    h = np.linalg.norm(hvec)
    wx = 0.0
    if rate == "exact" and body is not None and body.j2 != 0.0:
        a_h = j2_accel(rc, body) @ (hvec / h)
        wx = rn * a_h / h
    return np.array([wx, 0.0, h / rn**2])


def eci_to_lvlh(rc, vc, rd, vd, body: Body | None = None, rate: str = "exact") -> np.ndarray:
    """Deputy ECI state -> deputy state in the chief's LVLH frame, [x, y, z, vx, vy, vz]."""
    rc, vc, rd, vd = (np.asarray(a, float) for a in (rc, vc, rd, vd))
    C = lvlh_dcm(rc, vc)
    w = lvlh_rate(rc, vc, body, rate)
    rho = C @ (rd - rc)
    vel = C @ (vd - vc) - np.cross(w, rho)
    return np.concatenate([rho, vel])


def lvlh_to_eci_batch(Xc: np.ndarray, X_lvlh: np.ndarray, body: Body | None = None, rate: str = "exact") -> np.ndarray:
    """Vectorised :func:`lvlh_to_eci` over rows: (N, 6) chief ECI + (N, 6) LVLH -> (N, 6) deputy ECI."""
    Xc = np.atleast_2d(Xc)
    X = np.atleast_2d(X_lvlh)
    out = np.empty_like(X, dtype=float)
    for k in range(X.shape[0]):
        rd, vd = lvlh_to_eci(Xc[k, :3], Xc[k, 3:], X[k], body, rate)
        out[k, :3], out[k, 3:] = rd, vd
    return out


def lvlh_to_eci(rc, vc, x_lvlh, body: Body | None = None, rate: str = "exact") -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`eci_to_lvlh`: chief ECI state + LVLH relative state -> deputy ECI r, v."""
    rc, vc = np.asarray(rc, float), np.asarray(vc, float)
    x = np.asarray(x_lvlh, float)
    C = lvlh_dcm(rc, vc)
    w = lvlh_rate(rc, vc, body, rate)
    rd = rc + C.T @ x[:3]
    vd = vc + C.T @ (x[3:] + np.cross(w, x[:3]))
    return rd, vd


def _cross_cols(a, b):
    """Cross product of component tuples (each entry an (N,) array): plain arithmetic, no np.cross."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def eci_to_lvlh_batch(Xc: np.ndarray, Xd: np.ndarray, body: Body | None = None, rate: str = "exact") -> np.ndarray:
    """Vectorised :func:`eci_to_lvlh` over rows of (N, 6) chief and deputy ECI states.

    Written component by component ((N,) arrays, no np.cross / einsum): 1001 rows cost ~0.1 ms
    instead of ~0.55 ms, which matters beside the 0.26 ms compiled propagation (notes/performance.md)."""
    if rate not in RATES:
        raise ValueError(f"rate must be one of {RATES}, got {rate!r}")
    Xc = np.atleast_2d(np.asarray(Xc, float))
    Xd = np.atleast_2d(np.asarray(Xd, float))
    rc = (Xc[:, 0], Xc[:, 1], Xc[:, 2])
    vc = (Xc[:, 3], Xc[:, 4], Xc[:, 5])
    rn2 = rc[0] * rc[0] + rc[1] * rc[1] + rc[2] * rc[2]
    rn = np.sqrt(rn2)
    xh = (rc[0] / rn, rc[1] / rn, rc[2] / rn)
    hv = _cross_cols(rc, vc)
    h = np.sqrt(hv[0] * hv[0] + hv[1] * hv[1] + hv[2] * hv[2])
    zh = (hv[0] / h, hv[1] / h, hv[2] / h)
    yh = _cross_cols(zh, xh)
    wz = h / rn2
    wx = np.zeros_like(rn)
    if rate == "exact" and body is not None and body.j2 != 0.0:
        k = -1.5 * body.mu * body.j2 * body.re**2 / (rn2 * rn2 * rn)
        z2 = 5.0 * rc[2] * rc[2] / rn2
        a_h = k * ((1 - z2) * (rc[0] * zh[0] + rc[1] * zh[1]) + (3 - z2) * rc[2] * zh[2])
        wx = rn * a_h / h
    dr = (Xd[:, 0] - rc[0], Xd[:, 1] - rc[1], Xd[:, 2] - rc[2])
    dv = (Xd[:, 3] - vc[0], Xd[:, 4] - vc[1], Xd[:, 5] - vc[2])
    out = np.empty((Xc.shape[0], 6))
    for j, ax in enumerate((xh, yh, zh)):
        out[:, j] = ax[0] * dr[0] + ax[1] * dr[1] + ax[2] * dr[2]
        out[:, 3 + j] = ax[0] * dv[0] + ax[1] * dv[1] + ax[2] * dv[2]
    # rotating-frame velocity: v_rel - w x rho with w = (wx, 0, wz) in LVLH
    x, y, z = out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy()
    out[:, 3] -= -wz * y
    out[:, 4] -= wz * x - wx * z
    out[:, 5] -= wx * y
    return out


# --------------------------------------------------------------------------- Tschauner-Hempel scaling
def th_nbar(n: float, e: float) -> float:
    """n-bar = n / (1 - e^2)^(3/2) (Sengupta, after Eq. 6b)."""
    return n / (1.0 - e**2) ** 1.5


def lvlh_to_th(x_lvlh, f, e: float, n: float, rho0: float) -> np.ndarray:
    """Dimensional LVLH state at true anomaly f -> nondimensional TH state [x,y,z,x',y',z'].

    rho = varrho (1 + e cos f) / rho0 (Sengupta Eq. 10); rho' = d rho / df (Eq. 11a) with
    d/dt = f-dot d/df, f-dot = n-bar (1 + e cos f)^2. Inverse of :func:`th_to_lvlh` (Eq. 36).
    """
    x = np.asarray(x_lvlh, float)
    f = np.asarray(f, float)[..., None]
    k = 1.0 + e * np.cos(f)
    nb = th_nbar(n, e)
    pos = x[..., :3] * k / rho0
    vel = (x[..., 3:] / (rho0 * nb) - e * np.sin(f) * pos) / k
    return np.concatenate([pos, vel], axis=-1)


def th_to_lvlh(s_th, f, e: float, n: float, rho0: float) -> np.ndarray:
    """Nondimensional TH state at true anomaly f -> dimensional LVLH state (Sengupta Eq. 36,
    with the position half varrho = rho0 rho / (1 + e cos f) restored, see ERRATA)."""
    s = np.asarray(s_th, float)
    f = np.asarray(f, float)[..., None]
    k = 1.0 + e * np.cos(f)
    nb = th_nbar(n, e)
    pos = rho0 * s[..., :3] / k
    vel = rho0 * nb * (k * s[..., 3:] + e * np.sin(f) * s[..., :3])
    return np.concatenate([pos, vel], axis=-1)
