"""Closed-form Δv lower bounds for impulsive formation reconfiguration and keeping.

Frame, units, assumptions
-------------------------
- States are deputy states in the chief's LVLH frame (x radial, y along-track, z orbit normal;
  velocities are rotating-frame derivatives, as in :mod:`formopt.frames`), in km and km/s.
- Relative orbital elements (ROE) are the quasi-nonsingular set of D'Amico, divided by the
  chief's semi-major axis a (dimensionless), in the order ``ROE_NAMES``:
  (δa, δλ, δe_x, δe_y, δi_x, δi_y).
- The LVLH <-> ROE map is the *linear* (Hill-Clohessy-Wiltshire) one for a circular chief: the
  ROE are exactly the integration constants of the HCW solution, so the map is exact for
  :func:`formopt.models.hcw.hcw_stm` states and first-order accurate for a real deputy about a
  near-circular chief (errors O(ρ/a) relative, O(e) from the chief's eccentricity).
- Phase-angle convention: ``u`` is the chief's argument of latitude at the instant of the
  state (rad). For the HCW model u(t) = u0 + n t. The thesis' chief starts at the ascending node,
  u0 = 0. With u = 0 for a chief that is not at the node, δe and δi are simply referred to the
  chief's epoch position instead of the node: the vectors are rotated by -u, while δa, δλ and
  every norm (hence every bound) are unchanged.

  With X = x/a, Y = y/a, Z = z/a, V = v/(n a) and c = cos u, s = sin u::

      X  = δa - δe_x c - δe_y s          δa   = 4 X + 2 V_y
      Y  = δλ + 2 δe_x s - 2 δe_y c      δλ   = Y - 2 V_x
      Z  = δi_x s - δi_y c               δe_x = (3 X + 2 V_y) c + V_x s
      Vx = δe_x s - δe_y c               δe_y = (3 X + 2 V_y) s - V_x c
      Vy = -3/2 δa + 2 δe_x c + 2 δe_y s δi_x = Z s + V_z c
      Vz = δi_x c + δi_y s               δi_y = -Z c + V_z s

- Keplerian free motion (:func:`roe_stm`): only δλ drifts, δλ(t) = δλ(0) - 3/2 n t δa.
- Control influence (near-circular Gauss variational equations, Chernick & D'Amico 2018 /
  Gaias & D'Amico 2015): an impulse (Δv_r, Δv_t, Δv_n) at phase u, with time τ left to t_f,
  changes, in units of 1/(n a): δa by 2 Δv_t; δλ(t_f) by -2 Δv_r - 3 n τ Δv_t; δe by
  Δv_r (sin u, -cos u) + 2 Δv_t (cos u, sin u); δi by Δv_n (cos u, sin u).

Bounds (see /work/shared/LOWERBOUND.md and notes/lowerbound.md)
---------------------------------------------------------------
The change to pay for is Δδα = δα_target(t_f) - Φ(t_f) δα(t_0) (free drift first). For 2-norm
impulses, total Δv >= sqrt(B_in^2 + B_out^2), B_out = n a ||Δδi|| and

- ``variant="published"`` (Gaias & D'Amico, JGCD 38(6) 2015; Chernick & D'Amico, JGCD 41(2)
  2018, e -> 0): B_in = n a max(|Δδa|/2, ||Δδe||/2, |Δδλ| / (3 n T)). Its δλ term counts only
  drift from tangential burns; a radial burn moves δλ directly, so for short flights it is NOT a
  bound (it exceeds the true optimum by 46 % at T = 0.1 orbit).
- ``variant="valid"`` (default): the δλ term replaced by the larger of the two terms valid for
  any time of flight, |Δδλ| / sqrt(4 + 9 (n T)^2) and
  |Δδλ + 3/4 n T Δδa| / sqrt(4 + 9/4 (n T)^2). Each term is |λ·Δδα| for a fixed λ with
  max over τ in [0, T] of the per-unit-Δv gain equal to 1, so it is a strict lower bound for any
  number and timing of impulses in [0, T] in the linear Keplerian (HCW) model.

What the bound is not: it is not the optimum (mixed changes are typically 1.2-1.6 above it even
at the true optimum), it ignores J2/drag/nonlinearity and the chief's eccentricity, and it
says nothing about path constraints (which can only raise the optimum).
"""
from __future__ import annotations

import warnings

import numpy as np

from .elements import Chief

ROE_NAMES = ("da", "dlambda", "dex", "dey", "dix", "diy")
VARIANTS = ("valid", "published")
E_WARN = 1e-2  # chief eccentricity above which the near-circular bound is flagged


# --------------------------------------------------------------------------- ROE <-> LVLH
def roe_to_lvlh_matrix(n: float, a: float, u) -> np.ndarray:
    """Linear map (6, 6) [or (..., 6, 6) for array u] from ROE/a to the LVLH state (km, km/s).

    Circular chief, HCW integration constants; ``u`` = chief argument of latitude (rad) at the
    state's instant. Sources: D'Amico (2010) thesis; Gaias & D'Amico (2015); Chernick & D'Amico
    (2018).
    """
    u = np.asarray(u, float)
    c, s = np.cos(u), np.sin(u)
    T = np.zeros(u.shape + (6, 6))
    T[..., 0, 0], T[..., 0, 2], T[..., 0, 3] = 1.0, -c, -s
    T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = 1.0, 2 * s, -2 * c
    T[..., 2, 4], T[..., 2, 5] = s, -c
    T[..., 3, 2], T[..., 3, 3] = s, -c
    T[..., 4, 0], T[..., 4, 2], T[..., 4, 3] = -1.5, 2 * c, 2 * s
    T[..., 5, 4], T[..., 5, 5] = c, s
    scale = np.array([a, a, a, n * a, n * a, n * a])
    return scale[:, None] * T


def lvlh_to_roe_matrix(n: float, a: float, u) -> np.ndarray:
    """Inverse of :func:`roe_to_lvlh_matrix` in closed form: chief-LVLH state (km, km/s) -> ROE/a.

    Same circular-chief HCW assumptions, phase convention and sources (D'Amico 2010; Gaias &
    D'Amico 2015; Chernick & D'Amico 2018).
    """
    u = np.asarray(u, float)
    c, s = np.cos(u), np.sin(u)
    S = np.zeros(u.shape + (6, 6))  # acting on (X, Y, Z, Vx, Vy, Vz) normalised
    S[..., 0, 0], S[..., 0, 4] = 4.0, 2.0
    S[..., 1, 1], S[..., 1, 3] = 1.0, -2.0
    S[..., 2, 0], S[..., 2, 4], S[..., 2, 3] = 3 * c, 2 * c, s
    S[..., 3, 0], S[..., 3, 4], S[..., 3, 3] = 3 * s, 2 * s, -c
    S[..., 4, 2], S[..., 4, 5] = s, c
    S[..., 5, 2], S[..., 5, 5] = -c, s
    inv_scale = 1.0 / np.array([a, a, a, n * a, n * a, n * a])
    return S * inv_scale


def lvlh_to_roe(x_lvlh, n: float, a: float, u: float = 0.0) -> np.ndarray:
    """LVLH state(s) [x, y, z, vx, vy, vz] (km, km/s; shape (6,) or (N, 6)) -> ROE/a
    (δa, δλ, δe_x, δe_y, δi_x, δi_y), dimensionless.

    ``n`` mean motion (rad/s), ``a`` chief semi-major axis (km), ``u`` chief argument of latitude
    at the state's instant (rad; scalar or (N,)). Linear HCW map for a circular chief (exact for
    HCW states). Sources: D'Amico (2010); Gaias & D'Amico (2015); Chernick & D'Amico (2018).
    """
    x = np.asarray(x_lvlh, float)
    M = lvlh_to_roe_matrix(n, a, u)
    return np.einsum("...ij,...j->...i", M, x)


def roe_to_lvlh(roe, n: float, a: float, u: float = 0.0) -> np.ndarray:
    """ROE/a (δa, δλ, δe_x, δe_y, δi_x, δi_y) (shape (6,) or (N, 6)) -> LVLH state (km, km/s).

    Inverse of :func:`lvlh_to_roe` (same frame, units, phase convention and sources).
    """
    r = np.asarray(roe, float)
    M = roe_to_lvlh_matrix(n, a, u)
    return np.einsum("...ij,...j->...i", M, r)


def roe_stm(n: float, tof) -> np.ndarray:
    """Keplerian ROE state transition matrix Φ(t0 + tof, t0) for a circular chief.

    Identity except δλ -> δλ - 3/2 n tof δa (δa, δe, δi are constants of unperturbed motion).
    With the phase convention of this module (u advances as u0 + n t), it is the HCW STM in ROE
    coordinates: lvlh_to_roe(hcw_stm(t, n) x, n, a, u0 + n t) = roe_stm(n, t) lvlh_to_roe(x, n, a, u0).
    ``tof`` in s, scalar -> (6, 6) or array (N,) -> (N, 6, 6). Source: Gaias & D'Amico (2015);
    Chernick & D'Amico (2018).
    """
    tof = np.asarray(tof, float)
    P = np.broadcast_to(np.eye(6), tof.shape + (6, 6)).copy()
    P[..., 1, 0] = -1.5 * n * tof
    return P


def control_matrix(n: float, a: float, u: float, tau: float) -> np.ndarray:
    """Effect (6, 3) of an impulse (Δv_r, Δv_t, Δv_n) (km/s, LVLH) applied at phase ``u`` (rad) on
    the ROE/a at t_f, ``tau`` (s) before t_f: near-circular Gauss variational equations plus the
    Keplerian drift of δλ (Chernick & D'Amico 2018; Gaias & D'Amico 2015)."""
    c, s = np.cos(u), np.sin(u)
    G = np.array(
        [
            [0.0, 2.0, 0.0],
            [-2.0, -3.0 * n * tau, 0.0],
            [s, 2 * c, 0.0],
            [-c, 2 * s, 0.0],
            [0.0, 0.0, c],
            [0.0, 0.0, s],
        ]
    )
    return G / (n * a)


# --------------------------------------------------------------------------- bounds
def _check(variant: str, tof_s: float) -> None:
    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
    if not np.isfinite(tof_s) or tof_s <= 0:
        raise ValueError(f"tof_s must be a positive finite time of flight (s), got {tof_s!r}")


def _as_mask_tol(mask, tol) -> tuple[np.ndarray, dict]:
    m = np.ones(6, bool) if mask is None else np.asarray(mask, bool)
    t = {"da": 0.0, "dlambda": 0.0, "de": 0.0, "di": 0.0}
    if tol:
        unknown = set(tol) - set(t)
        if unknown:
            raise ValueError(f"tol: unknown key {sorted(unknown)[0]!r} (allowed: {sorted(t)})")
        for k, v in tol.items():
            if not v >= 0:
                raise ValueError(f"tol[{k!r}] must be >= 0, got {v!r}")
            t[k] = float(v)
    return m, t


def roe_lower_bound(delta_roe, n: float, a: float, tof_s: float, variant: str = "valid", *, mask=None, tol=None) -> dict:
    """Δv lower bound for achieving the ROE change ``delta_roe`` = δα_target(t_f) - Φ δα(t_0).

    ``delta_roe``: ROE/a change (δa, δλ, δe_x, δe_y, δi_x, δi_y), dimensionless; ``n`` rad/s,
    ``a`` km, ``tof_s`` s. ``mask``: 6 booleans, the components actually required (others free;
    default all); a term is kept only if all ROE it uses are required (δe, δi: the norm of the
    required components). ``tol``: optional dead-band half-widths {"da", "dlambda", "de", "di"}
    (dimensionless; radii for the δe, δi vectors): each term is then evaluated on the distance
    to the dead band, e.g. max(|Δδa| - tol_da, 0)/2.

    Returns {"dv_kms", "dv_mps", "variant", "terms"}; terms (km/s): da, de, di,
    dlambda_published, dlambda_any_tof_1, dlambda_any_tof_2, in_plane, out_of_plane, active (the
    binding term's name), plus delta_roe. Near-circular Keplerian (HCW) model, impulsive 2-norm Δv;
    Gaias & D'Amico (2015), Chernick & D'Amico (2018), any-time-of-flight δλ terms from
    /work/shared/LOWERBOUND.md.
    """
    _check(variant, tof_s)
    d = np.asarray(delta_roe, float).reshape(6)
    m, t = _as_mask_tol(mask, tol)
    na = n * a
    nT = n * tof_s
    dz = np.where(m, d, 0.0)
    da, dl = dz[0], dz[1]
    de = np.hypot(dz[2], dz[3])
    di = np.hypot(dz[4], dz[5])
    pos = lambda v: max(float(v), 0.0)  # noqa: E731

    terms: dict = {}
    terms["da"] = na * pos(abs(da) - t["da"]) / 2 if m[0] else 0.0
    terms["de"] = na * pos(de - t["de"]) / 2 if (m[2] or m[3]) else 0.0
    terms["di"] = na * pos(di - t["di"]) if (m[4] or m[5]) else 0.0
    if m[1]:
        terms["dlambda_published"] = na * pos(abs(dl) - t["dlambda"]) / (3 * nT)
        terms["dlambda_any_tof_1"] = na * pos(abs(dl) - t["dlambda"]) / np.sqrt(4 + 9 * nT**2)
    else:
        terms["dlambda_published"] = terms["dlambda_any_tof_1"] = 0.0
    if m[0] and m[1]:
        c = 0.75 * nT
        terms["dlambda_any_tof_2"] = na * pos(abs(dl + c * da) - t["dlambda"] - c * t["da"]) / np.sqrt(4 + 2.25 * nT**2)
    else:
        terms["dlambda_any_tof_2"] = 0.0

    inplane_keys = ["da", "de"] + (["dlambda_published"] if variant == "published" else ["dlambda_any_tof_1", "dlambda_any_tof_2"])
    inplane = max(terms[k] for k in inplane_keys)
    out = terms["di"]
    dv = float(np.hypot(inplane, out))
    active_in = max(inplane_keys, key=lambda k: terms[k])
    if dv == 0.0:
        active = "none"
    elif out == 0.0:
        active = active_in
    elif inplane == 0.0:
        active = "di"
    else:
        active = f"{active_in}+di"
    terms["in_plane"] = float(inplane)
    terms["out_of_plane"] = float(out)
    terms["active"] = active
    terms["delta_roe"] = d.copy()
    return {"dv_kms": dv, "dv_mps": 1e3 * dv, "variant": variant, "terms": terms}


def _chief_n_a_u(chief: Chief, u) -> tuple[float, float, float]:
    if chief.e > E_WARN:
        warnings.warn(
            f"chief eccentricity {chief.e:.3g} > {E_WARN:g}: the closed-form bound assumes a near-circular"
            " chief (e -> 0) and is only approximate here",
            RuntimeWarning,
            stacklevel=3,
        )
    return chief.n, chief.a, (chief.elements.u if u is None else float(u))


def reconfiguration_lower_bound(chief: Chief, x_from_lvlh, x_to_lvlh, tof_s: float, variant: str = "valid", *, u=None) -> dict:
    """Δv lower bound (2-norm impulses) to move a deputy from one relative orbit to another.

    ``x_from_lvlh``: deputy LVLH state at the epoch (km, km/s). ``x_to_lvlh``: the target
    relative orbit's LVLH state *at the epoch*; the target drifts freely too, so the deputy must
    be on Φ(t_f) x_to at t_f = epoch + ``tof_s``. The change paid for is
    Δδα = Φ(t_f) (δα_to - δα_from) (Keplerian ROE STM, :func:`roe_stm`). ``u``: chief argument of
    latitude at epoch (rad), default the chief's osculating argp + f (it only rotates the reported
    δe, δi; the bound does not depend on it). n = chief.n, a = chief.a.

    Returns the dict of :func:`roe_lower_bound` plus "roe_from", "roe_to" (ROE/a at epoch),
    "tof_orbits". Assumes a near-circular chief, Keplerian (HCW) linear relative motion, impulses
    anywhere in [epoch, epoch + tof]. Sources: Gaias & D'Amico, JGCD 2015; Chernick & D'Amico,
    JGCD 2018; any-time-of-flight δλ terms ("valid") from /work/shared/LOWERBOUND.md.
    """
    _check(variant, tof_s)
    n, a, u0 = _chief_n_a_u(chief, u)
    r0 = lvlh_to_roe(x_from_lvlh, n, a, u0)
    r1 = lvlh_to_roe(x_to_lvlh, n, a, u0)
    delta = roe_stm(n, tof_s) @ (r1 - r0)
    out = roe_lower_bound(delta, n, a, tof_s, variant)
    out.update(roe_from=r0, roe_to=r1, tof_orbits=tof_s * n / (2 * np.pi))
    return out


KEEPING_PRESETS = ("no_drift", "hold")


def keeping_lower_bound(
    chief: Chief,
    x_lvlh,
    tof_s: float,
    target="no_drift",
    variant: str = "valid",
    *,
    tol=None,
    x_free_tf_lvlh=None,
    u=None,
) -> dict:
    """Δv lower bound for a keeping window: the requirement is a target ROE set at t_f.

    Definition. The deputy starts at ``x_lvlh`` (LVLH at epoch, km, km/s); the requirement is
    that at t_f = epoch + ``tof_s`` the components listed in ``target`` equal given values (ROE/a),
    within an optional dead band ``tol`` ({"da", "dlambda", "de", "di"}, dimensionless, radii for
    the δe/δi vectors); components not listed are free. The change paid for is
    Δδα_j = target_j - δα_free,j(t_f) for the required j, δα_free(t_f) = Φ(t_f) δα(t_0) (Keplerian).
    ``target``:

    - ``"no_drift"``: δa(t_f) = 0, everything else free -> Δδa = -δa; bound n a |δa| / 2.
    - ``"hold"``: at t_f the epoch's relative orbit with its drift removed: δa = 0 and δλ, δe, δi
      equal to their epoch values (Keplerian: Δδa = -δa, Δδλ = 3/2 n T δa, Δδe = Δδi = 0).
    - a mapping {name: value} with names from ``ROE_NAMES`` (ROE/a at t_f, same phase convention),
      or a length-6 array with NaN for free components.

    ``x_free_tf_lvlh``: optional uncontrolled deputy LVLH state at t_f from your own propagator
    (e.g. with J2 or drag); it replaces the Keplerian free drift. The control-effect terms stay
    the near-circular Keplerian ones, so with a perturbed free drift the result is a first-order
    estimate, not a strict bound. A requirement that must also hold *during* the window can only
    raise the optimum, so the end-point bound stays a (looser) lower bound.

    Returns the dict of :func:`roe_lower_bound` plus "target_roe" (NaN = free), "roe_free_tf".
    Sources: Gaias & D'Amico, JGCD 2015; Chernick & D'Amico, JGCD 2018; /work/shared/LOWERBOUND.md.
    """
    _check(variant, tof_s)
    n, a, u0 = _chief_n_a_u(chief, u)
    r0 = lvlh_to_roe(x_lvlh, n, a, u0)
    if x_free_tf_lvlh is None:
        rf = roe_stm(n, tof_s) @ r0
    else:
        rf = lvlh_to_roe(x_free_tf_lvlh, n, a, u0 + n * tof_s)
    tgt = np.full(6, np.nan)
    if isinstance(target, str):
        if target == "no_drift":
            tgt[0] = 0.0
        elif target == "hold":
            tgt[:] = r0
            tgt[0] = 0.0
        else:
            raise ValueError(f"target preset must be one of {KEEPING_PRESETS}, got {target!r}")
    elif isinstance(target, dict):
        for k, v in target.items():
            if k not in ROE_NAMES:
                raise ValueError(f"target: unknown ROE {k!r} (allowed: {ROE_NAMES})")
            tgt[ROE_NAMES.index(k)] = float(v)
    else:
        arr = np.asarray(target, float).reshape(6)
        tgt[:] = arr
    mask = ~np.isnan(tgt)
    delta = np.where(mask, np.nan_to_num(tgt) - rf, 0.0)
    out = roe_lower_bound(delta, n, a, tof_s, variant, mask=mask, tol=tol)
    out.update(target_roe=tgt, roe_free_tf=rf, roe_t0=r0, tof_orbits=tof_s * n / (2 * np.pi))
    return out


def bound_ratio(dv_opt_kms: float, bound: dict) -> dict:
    """Optimized Δv / lower bound, with the bound variant named, for reports.

    ``dv_opt_kms``: total optimized Δv (km/s, 2-norm impulses); ``bound``: a dict from
    :func:`reconfiguration_lower_bound`, :func:`keeping_lower_bound` or :func:`roe_lower_bound`
    (near-circular Keplerian bound of Gaias & D'Amico 2015 / Chernick & D'Amico 2018).

    Returns {"ratio", "label"}; label like "1.23 x LB(valid)". A ratio near 1 proves near-optimality;
    a ratio of 1.2-1.6 does NOT prove sub-optimality (the true optimum can sit there).
    """
    lb = float(bound["dv_kms"])
    ratio = float(dv_opt_kms) / lb if lb > 0 else (np.inf if dv_opt_kms > 0 else 1.0)
    return {"ratio": ratio, "label": f"{ratio:.3f} x LB({bound['variant']})"}
