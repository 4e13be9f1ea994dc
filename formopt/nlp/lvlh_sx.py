"""Symbolic (CasADi SX/MX) frame maps used inside NLPs, and a per-model adapter.

The numeric references are :mod:`formopt.frames` (ECI <-> chief LVLH with the exact or Ginn
frame rate, Tschauner-Hempel scaling) and book Eq. 4.34-4.37 (Keplerian energy of the deputy
from its relative state). Every function here takes and returns CasADi expressions (SX or MX)
and agrees with its numpy twin to round-off (tests/test_nlp_shooting.py checks 1e-12).

Frames and units: ECI (km, km/s); chief LVLH (x radial, y along-track, z orbit normal), relative
velocities are rotating-frame derivatives (transport theorem, Ginn Eq. 3.32):
v_L = C (v_d - v_c) - omega x rho_L, with omega = (r_c a_h / h, 0, h / r_c^2) for
``rate="exact"`` (a_h the orbit-normal J2 acceleration of the chief) or (0, 0, h / r_c^2) for
``rate="ginn"`` (Ginn Eq. 3.33).

:class:`ModelMaps` gives, for one model and chief, what the NLPs need independently of the
model's own state layout: model state <-> deputy LVLH state, an impulsive LVLH velocity change
applied to a model state, the deputy-minus-chief Keplerian energy, dt/ds for models whose
independent variable s is the chief's true anomaly, and the chief's part of the state (truth,
nonlinear) at given nodes, so that multiple-shooting nodes can be written in LVLH.
"""
from __future__ import annotations

from typing import Optional

import casadi as ca
import numpy as np

from ..elements import Chief, M_from_f, f_from_M
from ..frames import th_nbar
from ..models import Model


# --------------------------------------------------------------------------- ECI <-> LVLH
def lvlh_frame_sx(rc, vc, mu, re, j2, rate: str = "exact"):
    """(C, omega): C (3x3) rows = LVLH unit vectors in ECI (Ginn Eq. 3.3), omega (3) the frame
    rate in LVLH components (rad/s). ``rate``: "exact" (with the J2 roll term) or "ginn"."""
    if rate not in ("exact", "ginn"):
        raise ValueError(f"rate must be exact or ginn, got {rate!r}")
    rn = ca.norm_2(rc)
    hv = ca.cross(rc, vc)
    h = ca.norm_2(hv)
    xh = rc / rn
    zh = hv / h
    yh = ca.cross(zh, xh)
    C = ca.horzcat(xh, yh, zh).T
    wz = h / rn**2
    if rate == "exact":
        r2 = rn**2
        z2 = 5 * rc[2] ** 2 / r2
        k = -1.5 * mu * j2 * re**2 / rn**5
        aj2 = k * ca.vertcat(rc[0] * (1 - z2), rc[1] * (1 - z2), rc[2] * (3 - z2))
        wx = rn * ca.dot(aj2, zh) / h
    else:
        wx = 0 * wz
    return C, ca.vertcat(wx, 0 * wz, wz)


def eci_to_lvlh_sx(rc, vc, rd, vd, mu, re, j2, rate: str = "exact"):
    """Deputy ECI state -> [x, y, z, vx, vy, vz] in the chief's LVLH frame (numeric twin:
    :func:`formopt.frames.eci_to_lvlh`)."""
    C, w = lvlh_frame_sx(rc, vc, mu, re, j2, rate)
    rho = C @ (rd - rc)
    vel = C @ (vd - vc) - ca.cross(w, rho)
    return ca.vertcat(rho, vel)


def lvlh_to_eci_sx(rc, vc, x, mu, re, j2, rate: str = "exact"):
    """Inverse of :func:`eci_to_lvlh_sx`: (r_d, v_d) in ECI (numeric twin:
    :func:`formopt.frames.lvlh_to_eci`)."""
    C, w = lvlh_frame_sx(rc, vc, mu, re, j2, rate)
    rd = rc + C.T @ x[0:3]
    vd = vc + C.T @ (x[3:6] + ca.cross(w, x[0:3]))
    return rd, vd


# --------------------------------------------------------------------------- Tschauner-Hempel
def th_to_lvlh_sx(s, f, e, n, rho0):
    """Nondimensional TH state at true anomaly f -> dimensional LVLH (twin of
    :func:`formopt.frames.th_to_lvlh`; Sengupta Eq. 10-11, 36 as corrected in ERRATA)."""
    k = 1 + e * ca.cos(f)
    nb = n / (1 - e**2) ** 1.5
    pos = rho0 * s[0:3] / k
    vel = rho0 * nb * (k * s[3:6] + e * ca.sin(f) * s[0:3])
    return ca.vertcat(pos, vel)


def lvlh_to_th_sx(x, f, e, n, rho0):
    """Dimensional LVLH at true anomaly f -> nondimensional TH state (twin of
    :func:`formopt.frames.lvlh_to_th`)."""
    k = 1 + e * ca.cos(f)
    nb = n / (1 - e**2) ** 1.5
    pos = x[0:3] * k / rho0
    vel = (x[3:6] / (rho0 * nb) - e * ca.sin(f) * pos) / k
    return ca.vertcat(pos, vel)


# --------------------------------------------------------------------------- energy (book Eq. 4.34-4.37)
def energy_difference_sx(x, r0, r0dot, th0dot, mu):
    """E_deputy - E_chief (km^2/s^2) from the deputy's LVLH state x and the chief's radius r0,
    radial rate r0dot and orbital rate th0dot (book Eq. 4.34 with ERRATA, 4.35 as
    E_0 = (r0dot^2 + r0^2 th0dot^2)/2 - mu/r0, the chief's own Keplerian energy; Eq. 4.37
    is this difference set to zero). Inertial velocity components along the LVLH axes:
    Eq. 4.41-4.43."""
    vxi = x[3] - th0dot * x[1] + r0dot
    vyi = x[4] + th0dot * (x[0] + r0)
    vzi = x[5]
    r1 = ca.sqrt((r0 + x[0]) ** 2 + x[1] ** 2 + x[2] ** 2)
    e1 = 0.5 * (vxi**2 + vyi**2 + vzi**2) - mu / r1
    e0 = 0.5 * (r0dot**2 + (r0 * th0dot) ** 2) - mu / r0
    return e1 - e0


# --------------------------------------------------------------------------- adapter
class ModelMaps:
    """What an NLP needs from a model, whatever its state layout (see module docstring).

    All symbolic methods accept SX or MX arguments. ``s`` is the model's independent variable
    (time in s from the epoch, or the chief's true anomaly in rad for th/th2).
    """

    def __init__(self, model: Model, chief: Chief, rate: Optional[str] = None):
        self.model = model
        self.chief = chief
        self.p = np.asarray(model.params(chief), float)
        self.rate = rate or model.extra.get("rate", "exact")
        self.name = model.name
        self.nx = model.nx
        self.has_chief_part = model.name in ("truth", "nonlinear")
        el = chief.elements
        self.e = el.e
        self.n = chief.n
        self.mu = chief.body.mu
        if model.independent == "f":
            self.rho0 = float(model.extra["rho0"])
            self.nbar = th_nbar(self.n, self.e)

    # ---------------------------------------------------------------- independent variable
    @property
    def s0(self) -> float:
        return self.model.span(self.chief, 1.0)[0]

    def s_per_orbit(self) -> float:
        """Independent-variable length of one chief orbit (s: the period; f: 2 pi)."""
        return self.chief.period if self.model.independent == "t" else 2.0 * np.pi

    def s_of_t(self, t: float) -> float:
        """Independent variable at time t (s from the epoch)."""
        if self.model.independent == "t":
            return float(t)
        f0 = self.chief.elements.f
        return float(f_from_M(M_from_f(f0, self.e) + self.n * t, self.e))

    def t_of_s(self, s: float) -> float:
        if self.model.independent == "t":
            return float(s)
        f0 = self.chief.elements.f
        return float((M_from_f(s, self.e) - M_from_f(f0, self.e)) / self.n)

    def dt_ds(self, s):
        """dt/ds: 1 for time models, 1 / (n-bar (1 + e cos f)^2) for the TH models."""
        if self.model.independent == "t":
            return 1.0 + 0 * s
        return 1.0 / (self.nbar * (1 + self.e * ca.cos(s)) ** 2)

    # ---------------------------------------------------------------- states
    def chief_part0(self) -> Optional[np.ndarray]:
        """The chief's part of the model state at the epoch (truth: 6 ECI; nonlinear: 4)."""
        if not self.has_chief_part:
            return None
        X0 = self.model.initial_state(self.chief, np.zeros(6))
        return X0[:6] if self.name == "truth" else X0[6:]

    def chief_split(self, X):
        if self.name == "truth":
            return X[0:6]
        if self.name == "nonlinear":
            return X[6:10]
        return None

    def to_model(self, xl, s, cp=None):
        """Model state from the deputy's LVLH state xl at s (cp: the chief part, numeric or
        symbolic; defaults to the epoch value)."""
        if cp is None and self.has_chief_part:
            cp = self.chief_part0()
        if self.name == "truth":
            mu, re, j2 = self.p
            rd, vd = lvlh_to_eci_sx(cp[0:3], cp[3:6], xl, mu, re, j2, self.rate)
            return ca.vertcat(cp, rd, vd)
        if self.name == "nonlinear":
            return ca.vertcat(xl, cp)
        if self.model.independent == "f":
            return lvlh_to_th_sx(xl, s, self.e, self.n, self.rho0)
        return xl

    def to_lvlh(self, X, s):
        """Deputy LVLH state (km, km/s) from a model state at s."""
        if self.name == "truth":
            mu, re, j2 = self.p
            return eci_to_lvlh_sx(X[0:3], X[3:6], X[6:9], X[9:12], mu, re, j2, self.rate)
        if self.name == "nonlinear":
            return X[0:6]
        if self.model.independent == "f":
            return th_to_lvlh_sx(X, s, self.e, self.n, self.rho0)
        return X

    def apply_dv(self, X, dv, s):
        """Model state right after an impulsive velocity change dv (km/s, components along the
        chief's LVLH axes at s; the position is unchanged, so the rotating-frame relative
        velocity changes by the same dv)."""
        if self.name == "truth":
            mu, re, j2 = self.p
            C, _ = lvlh_frame_sx(X[0:3], X[3:6], mu, re, j2, self.rate)
            return ca.vertcat(X[0:9], X[9:12] + C.T @ dv)
        if self.model.independent == "f":
            k = 1 + self.e * ca.cos(s)
            return ca.vertcat(X[0:3], X[3:6] + dv / (self.rho0 * self.nbar * k))
        if self.name == "nonlinear":
            return ca.vertcat(X[0:3], X[3:6] + dv, X[6:10])
        return ca.vertcat(X[0:3], X[3:6] + dv)

    def chief_polar(self, X, s):
        """(r0, r0dot, th0dot) of the Keplerian chief at s, or None for J2 models."""
        if self.name == "nonlinear":
            return X[6], X[7], X[9]
        if self.name in ("hcw", "hcw2"):
            a = self.chief.a
            return a + 0 * s, 0 * s, self.n + 0 * s
        if self.model.independent == "f":
            el = self.chief.elements
            p = el.p
            r = p / (1 + self.e * ca.cos(s))
            return r, ca.sqrt(self.mu / p) * self.e * ca.sin(s), ca.sqrt(self.mu * p) / r**2
        return None

    def energy_difference(self, X, s):
        """Deputy minus chief Keplerian energy (km^2/s^2; book Eq. 4.37 residual), or None
        where the model is not Keplerian (ss, ss2, truth with J2 != 0)."""
        if self.name == "truth":
            mu, _, j2 = self.p
            if j2 != 0.0:
                return None
            rc, vc, rd, vd = X[0:3], X[3:6], X[6:9], X[9:12]
            return 0.5 * ca.dot(vd, vd) - mu / ca.norm_2(rd) - 0.5 * ca.dot(vc, vc) + mu / ca.norm_2(rc)
        pol = self.chief_polar(X, s)
        if pol is None:
            return None
        r0, r0d, th0d = pol
        return energy_difference_sx(self.to_lvlh(X, s), r0, r0d, th0d, self.mu)

    @property
    def keplerian(self) -> bool:
        if self.name == "truth":
            return float(self.p[2]) == 0.0
        return self.name in ("nonlinear", "hcw", "hcw2", "th", "th2")


__all__ = ["lvlh_frame_sx", "eci_to_lvlh_sx", "lvlh_to_eci_sx", "th_to_lvlh_sx", "lvlh_to_th_sx",
           "energy_difference_sx", "ModelMaps"]
