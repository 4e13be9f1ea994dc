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

The chief enters every symbolic method through a chief-parameter vector (``par``; layout in
:class:`ModelMaps`, symbol ``ModelMaps.cp_sym``, numbers ``ModelMaps.cp_values(chief)``), so an
NLP built once serves any chief of the same model structure; with ``par`` omitted the methods
use the numbers of the maps' own chief (numeric setup, :func:`formopt.nlp.keeping.fly`).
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
CP_TAIL = ("mu", "a", "e", "n", "period", "f0", "slr", "nbar")
"""Chief scalars at the end of the chief-parameter vector (see :class:`ModelMaps`)."""


class ChiefValues:
    """The chief quantities an NLP needs, either numbers (one concrete chief) or slices of a
    symbolic chief-parameter vector (see :meth:`ModelMaps.chief_values`).

    ``p``: the model's parameter vector; ``part0``: the chief's part of the model state at the
    epoch (None for models without one); ``mu, a, e, n, period, f0, slr, nbar``: the chief's
    gravitational parameter, osculating semi-major axis, eccentricity, mean motion, period,
    true anomaly at the epoch, semi-latus rectum a (1 - e^2) and n-bar = n / (1 - e^2)^1.5;
    ``s0`` and ``Ts``: the independent variable at the epoch and over one chief orbit (time
    models: 0 and the period; TH models: f0 and 2 pi, as numbers since they are structural).
    """

    __slots__ = ("p", "part0", "mu", "a", "e", "n", "period", "f0", "slr", "nbar", "s0", "Ts")

    def __init__(self, p, part0, tail, independent: str):
        self.p = p
        self.part0 = part0
        for name, v in zip(CP_TAIL, tail):
            setattr(self, name, v)
        if independent == "t":
            self.s0, self.Ts = 0.0, self.period
        else:
            self.s0, self.Ts = self.f0, 2.0 * np.pi


class ModelMaps:
    """What an NLP needs from a model, whatever its state layout (see module docstring).

    All symbolic methods accept SX or MX arguments. ``s`` is the model's independent variable
    (time in s from the epoch, or the chief's true anomaly in rad for th/th2).

    The chief enters the symbolic methods only through the chief-parameter vector ``par``
    (keyword of every symbolic method): ``None`` (the default) means the numbers of this
    maps' own chief, so the methods can be evaluated numerically for setup; an NLP passes
    :attr:`cp_sym` (or any SX/MX vector of the same layout) so that one built NLP serves every
    chief, with :meth:`cp_values` (chief) as the numeric value at solve time. Layout
    (:attr:`cp_names`, length :attr:`ncp`)::

        [ model params (model.param_names, model.np)
        | chief part of the state at the epoch (truth: r_c, v_c ECI (6); nonlinear:
          r_c, rdot_c, theta_c, thetadot_c (4); other models: none)
        | mu, a, e, n, period, f0, slr, nbar ]            (CP_TAIL, 8)

    Structural data (the model, its state layout, the frame rate, whether the problem is
    Keplerian: J2 = 0 for truth) is fixed per ModelMaps and must be part of an NLP cache key.
    """

    def __init__(self, model: Model, chief: Chief, rate: Optional[str] = None):
        self.model = model
        self.chief = chief
        self.p = np.asarray(model.params(chief), float)
        self.rate = rate or model.extra.get("rate", "exact")
        self.name = model.name
        self.nx = model.nx
        self.layout = model.layout
        self.has_chief_part = bool(model.chief_part)
        self._part = slice(model.chief_part_at, model.chief_part_at + len(model.chief_part))
        el = chief.elements
        self.e = el.e
        self.n = chief.n
        self.mu = chief.body.mu
        if model.independent == "f":
            self.rho0 = float(model.extra["rho0"])
            self.nbar = th_nbar(self.n, self.e)
        # chief-parameter vector: layout, symbol, numbers of this chief
        self.n_part = len(model.chief_part)
        self.cp_names = tuple(f"p_{k}" for k in model.param_names) + tuple(model.chief_part) + CP_TAIL
        self.ncp = len(self.cp_names)
        self.cp_sym = ca.MX.sym(f"cp_{self.name}", self.ncp)
        self._cp = self.cp_values(chief)
        self._num = self._numeric_values()
        # structural: J2 = 0 in truth changes the constraint set (closure vs secular terms)
        if "j2" in model.param_names:  # a J2 model about a body with J2 = 0 is Keplerian
            self._keplerian = bool(model.keplerian) or float(self.p[model.param_names.index("j2")]) == 0.0
        else:
            self._keplerian = bool(model.keplerian)

    # ---------------------------------------------------------------- chief parameters
    def cp_values(self, chief: Optional[Chief] = None) -> np.ndarray:
        """Numeric chief-parameter vector (layout :attr:`cp_names`) of ``chief`` (default: this
        maps' chief). The chief must use the same body model structure (truth: J2 = 0 or not)."""
        if chief is None and getattr(self, "_cp", None) is not None:
            return self._cp.copy()
        chief = self.chief if chief is None else chief
        p = np.asarray(self.model.params(chief), float)
        part = np.zeros(0)
        if self.has_chief_part:
            X0 = self.model.initial_state(chief, np.zeros(6))
            part = np.asarray(X0[self._part], float)
        el = chief.elements
        n = chief.n
        tail = [chief.body.mu, el.a, el.e, n, chief.period, el.f, el.p, th_nbar(n, el.e)]
        return np.concatenate([p, part, np.asarray(tail, float)])

    def _numeric_values(self) -> ChiefValues:
        el = self.chief.elements
        tail = [float(self.mu), float(el.a), float(el.e), float(self.n), float(self.chief.period), float(el.f),
                float(el.p), float(th_nbar(self.n, el.e))]
        return ChiefValues(self.p, self.chief_part0(), tail, self.model.independent)

    def chief_values(self, par=None) -> ChiefValues:
        """The chief quantities as numbers of this chief (``par`` None) or as slices of the
        chief-parameter vector ``par`` (SX/MX, layout :attr:`cp_names`)."""
        if par is None:
            return self._num
        if par.numel() != self.ncp:
            raise ValueError(f"chief-parameter vector of {self.name}: expected {self.ncp} entries, got {par.numel()}")
        npm, nc = self.model.np, self.n_part
        part0 = par[npm : npm + nc] if nc else None
        tail = [par[npm + nc + k] for k in range(len(CP_TAIL))]
        return ChiefValues(par[0:npm], part0, tail, self.model.independent)

    def structure_key(self) -> tuple:
        """What an NLP built from these maps depends on structurally (for cache keys)."""
        return (self.name, id(self.model), self.rate, self.keplerian)

    def compatible(self, other: "ModelMaps") -> bool:
        """True if an NLP built from ``other`` serves this maps' chief (same structure)."""
        return self.structure_key() == other.structure_key()

    def require_compatible(self, built: "ModelMaps", what: str) -> None:
        """ValueError unless an NLP (``what``) built from ``built`` can serve this chief."""
        if not self.compatible(built):
            raise ValueError(f"{what} built for {built.structure_key()} cannot serve "
                             f"{self.structure_key()} (model, frame rate or J2 = 0 differ)")

    # ---------------------------------------------------------------- independent variable
    @property
    def s0(self) -> float:
        """Independent variable at the epoch: 0 s for time models, the chief's true anomaly f0 (rad) for th/th2."""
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
        """Time from the epoch (s) at independent variable ``s`` (inverse of :meth:`s_of_t`; Kepler's
        equation for the true-anomaly models)."""
        if self.model.independent == "t":
            return float(s)
        f0 = self.chief.elements.f
        return float((M_from_f(s, self.e) - M_from_f(f0, self.e)) / self.n)

    def dt_ds(self, s, par=None):
        """dt/ds: 1 for time models, 1 / (n-bar (1 + e cos f)^2) for the TH models."""
        if self.model.independent == "t":
            return 1.0 + 0 * s
        c = self.chief_values(par)
        return 1.0 / (c.nbar * (1 + c.e * ca.cos(s)) ** 2)

    # ---------------------------------------------------------------- states
    def chief_part0(self) -> Optional[np.ndarray]:
        """The chief's part of the model state at the epoch (truth: 6 ECI; nonlinear: 4)."""
        if not self.has_chief_part:
            return None
        X0 = self.model.initial_state(self.chief, np.zeros(6))
        return X0[self._part]

    def chief_split(self, X):
        """The chief's part of a model state (None where the state has none)."""
        return X[self._part] if self.has_chief_part else None

    def to_model(self, xl, s, cp=None, par=None):
        """Model state from the deputy's LVLH state xl at s (cp: the chief part, numeric or
        symbolic; defaults to the epoch value of the chief-parameter vector ``par``)."""
        c = self.chief_values(par)
        if cp is None and self.has_chief_part:
            cp = c.part0
        if self.layout == "eci_pair":
            mu, re, j2 = c.p[0], c.p[1], c.p[2]
            rd, vd = lvlh_to_eci_sx(cp[0:3], cp[3:6], xl, mu, re, j2, self.rate)
            return ca.vertcat(cp, rd, vd)
        if self.layout == "lvlh+chief_polar":
            return ca.vertcat(xl, cp)
        if self.layout == "th":
            return lvlh_to_th_sx(xl, s, c.e, c.n, self.rho0)
        return xl

    def to_lvlh(self, X, s, par=None):
        """Deputy LVLH state (km, km/s) from a model state at s."""
        c = self.chief_values(par)
        if self.layout == "eci_pair":
            mu, re, j2 = c.p[0], c.p[1], c.p[2]
            return eci_to_lvlh_sx(X[0:3], X[3:6], X[6:9], X[9:12], mu, re, j2, self.rate)
        if self.layout == "lvlh+chief_polar":
            return X[0:6]
        if self.layout == "th":
            return th_to_lvlh_sx(X, s, c.e, c.n, self.rho0)
        return X

    def apply_dv(self, X, dv, s, par=None):
        """Model state right after an impulsive velocity change dv (km/s, components along the
        chief's LVLH axes at s; the position is unchanged, so the rotating-frame relative
        velocity changes by the same dv)."""
        c = self.chief_values(par)
        if self.layout == "eci_pair":
            mu, re, j2 = c.p[0], c.p[1], c.p[2]
            C, _ = lvlh_frame_sx(X[0:3], X[3:6], mu, re, j2, self.rate)
            return ca.vertcat(X[0:9], X[9:12] + C.T @ dv)
        if self.layout == "th":
            k = 1 + c.e * ca.cos(s)
            return ca.vertcat(X[0:3], X[3:6] + dv / (self.rho0 * c.nbar * k))
        if self.layout == "lvlh+chief_polar":
            return ca.vertcat(X[0:3], X[3:6] + dv, X[6:10])
        return ca.vertcat(X[0:3], X[3:6] + dv)

    def chief_polar(self, X, s, par=None):
        """(r0, r0dot, th0dot) of the Keplerian chief at s, or None for J2 models."""
        if self.layout == "lvlh+chief_polar":
            return X[6], X[7], X[9]
        c = self.chief_values(par)
        if self.layout == "lvlh" and self.model.keplerian and self.model.circular_chief:
            return c.a + 0 * s, 0 * s, c.n + 0 * s  # a circular Kepler chief (hcw, hcw2)
        if self.layout == "th":
            p = c.slr
            r = p / (1 + c.e * ca.cos(s))
            return r, ca.sqrt(c.mu / p) * c.e * ca.sin(s), ca.sqrt(c.mu * p) / r**2
        return None

    def energy_difference(self, X, s, par=None):
        """Deputy minus chief Keplerian energy (km^2/s^2; book Eq. 4.37 residual), or None
        where the model is not Keplerian (ss, ss2, truth with J2 != 0)."""
        c = self.chief_values(par)
        if self.layout == "eci_pair":
            if not self.keplerian:
                return None
            mu = c.p[0]
            rc, vc, rd, vd = X[0:3], X[3:6], X[6:9], X[9:12]
            return 0.5 * ca.dot(vd, vd) - mu / ca.norm_2(rd) - 0.5 * ca.dot(vc, vc) + mu / ca.norm_2(rc)
        pol = self.chief_polar(X, s, par)
        if pol is None:
            return None
        r0, r0d, th0d = pol
        return energy_difference_sx(self.to_lvlh(X, s, par), r0, r0d, th0d, c.mu)

    @property
    def keplerian(self) -> bool:
        """True when the problem has no J2 anywhere (a Keplerian model, or a J2 model about a body with
        J2 = 0): closure constraints instead of secular-drift ones. Structural (part of the NLP key)."""
        return self._keplerian


__all__ = ["lvlh_frame_sx", "eci_to_lvlh_sx", "lvlh_to_eci_sx", "th_to_lvlh_sx", "lvlh_to_th_sx",
           "energy_difference_sx", "ModelMaps", "ChiefValues", "CP_TAIL"]
