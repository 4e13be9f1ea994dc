"""Text and figures of a receding-horizon keeping result (formopt.design.receding).

- ``receding_lines(deputy)``: the Monte Carlo summary lines of one deputy (Δv per day mean and
  95th percentile, per-axis box error rms / max, runs, replanning cycles);
- ``distribution_figure``: per run, Δv per day and the largest / rms box error per axis
  (histograms, the box half-size dashed);
- ``envelope_figure``: per chief orbit, the largest error per axis over the mission: the median
  over the runs and the band between the 5th and 95th percentiles;
- ``receding_figures(res, title)``: both from a solve document, name -> writer ({} otherwise).
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from ..results import dv_text

AXES = ("radial", "along_track", "cross_track")


def _m(km: Optional[float]) -> str:
    return f"{1e3 * km:.4g} m" if km is not None and np.isfinite(km) else "-"


def receding_lines(d: dict) -> list:
    """The receding-horizon lines of a deputy block ([] for other deputies)."""
    if d.get("mode") != "receding":
        return []
    runs = d.get("runs") or []
    ok = [r for r in runs if r.get("status") == "ok"]
    pd = d.get("dv_per_day_mps") or {}
    lines = [f"  receding horizon: {len(ok)} of {len(runs)} run(s) flown to the horizon; Δv per day mean "
             f"{dv_text(pd.get('mean'))}, 95th percentile {dv_text(pd.get('p95'))}; "
             f"{sum(r.get('cycles', 0) for r in runs)} plans, {sum(r.get('cycles_not_converged', 0) for r in runs)} not converged"]
    box = d.get("box_error_km")
    tol = d.get("tolerance_km")
    if box:
        parts = []
        for a in AXES:
            tv = tol.get(a) if isinstance(tol, dict) else None
            parts.append(f"{a.replace('_', '-')} rms {_m(box[a]['rms'])}, max {_m(box[a]['max'])}"
                         + (f" (box {_m(tv)})" if tv is not None else ""))
        lines.append("  box error in truth over the runs: " + "; ".join(parts))
        frac = d.get("box_exceedance_fraction")
        if frac is not None:
            lines.append(f"  samples outside the box: {100 * frac:.3g} %")
    return lines


def distribution_figure(path: Path, runs: list, tol, days: float, title: str) -> None:
    """Histograms over the runs: Δv per day, and per axis the largest and the rms box error."""
    from .plots import finish, dv_unit, plt

    ok = [r for r in runs if r.get("status") == "ok" and r.get("box_error_km")]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    per_day = np.array([r["total_dv_mps"] / days for r in ok])
    unit, k = dv_unit(float(per_day.max()) if per_day.size else np.nan)
    ax = axes[0, 0]
    ax.hist(k * per_day, bins=max(5, min(30, len(ok) // 3 or 1)), color="tab:blue", alpha=0.8)
    if per_day.size:
        ax.axvline(k * per_day.mean(), color="k", lw=1, label=f"mean {dv_text(float(per_day.mean()))}")
        ax.axvline(k * np.percentile(per_day, 95), color="k", ls="--", lw=1,
                   label=f"95th percentile {dv_text(float(np.percentile(per_day, 95)))}")
        ax.legend(fontsize=8)
    ax.set_xlabel(f"Δv per day [{unit}/day]")
    ax.set_ylabel("runs")
    for ax, a in zip([axes[0, 1], axes[1, 0], axes[1, 1]], AXES):
        mx = np.array([1e3 * r["box_error_km"][a]["max"] for r in ok])
        rms = np.array([1e3 * r["box_error_km"][a]["rms"] for r in ok])
        hi = max(float(mx.max()) if mx.size else 1.0, 1e-6)
        bins = np.linspace(0.0, 1.05 * hi, max(6, min(31, len(ok) // 3 + 1)))
        ax.hist(rms, bins=bins, alpha=0.7, label="rms per run")
        ax.hist(mx, bins=bins, alpha=0.6, label="max per run")
        tv = tol.get(a) if isinstance(tol, dict) else None
        if tv is not None:
            ax.axvline(1e3 * tv, color="k", ls="--", lw=0.8, label="box half-size")
        ax.set_xlabel(f"{a.replace('_', '-')} |r - r_ref| in truth [m]")
        ax.set_ylabel("runs")
        ax.legend(fontsize=8)
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
    finish(fig, path, title)


def envelope_figure(path: Path, runs: list, tol, period_s: float, title: str) -> None:
    """Per chief orbit, the largest |r - r_ref| per axis: median over the runs, 5-95 % band."""
    from .plots import finish, plt

    envs = [r["box_error_envelope"] for r in runs if r.get("status") == "ok" and r.get("box_error_envelope")]
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    n = min(len(e["t_orbits"]) for e in envs) if envs else 0
    t = np.asarray(envs[0]["t_orbits"][:n], float) * period_s / 86400.0 if envs else np.zeros(0)
    for ax, a in zip(axes, AXES):
        if n:
            E = 1e3 * np.array([e[f"{a}_km"][:n] for e in envs])
            ax.fill_between(t, np.percentile(E, 5, axis=0), np.percentile(E, 95, axis=0), step="post", alpha=0.3,
                            label=f"5-95 % of {len(envs)} run(s)")
            ax.step(t, np.median(E, axis=0), where="post", lw=1.0, label="median")
        tv = tol.get(a) if isinstance(tol, dict) else None
        if tv is not None:
            ax.axhline(1e3 * tv, color="k", ls="--", lw=0.8, label="box half-size")
        ax.set_ylabel(f"{a.replace('_', '-')} [m]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [days]  (per chief orbit: the largest |r - r_ref| flown in truth)")
    finish(fig, path, title)


def receding_figures(res: dict, title: str) -> dict:
    """{"receding_distributions.png", "receding_envelope.png"} writers from a solve document of a
    receding-horizon keeping design; {} otherwise."""
    figs = {}
    T = float(res.get("chief", {}).get("period_s", 0.0) or 0.0)
    days = float(res.get("horizon_orbits", 0.0)) * T / 86400.0
    for d in res.get("deputies", []):
        if d.get("mode") != "receding" or not d.get("runs"):
            continue
        runs, tol, nm = d["runs"], d.get("tolerance_km"), d["name"]
        sfx = "" if len(res["deputies"]) == 1 else f"_{nm}"
        figs[f"receding_distributions{sfx}.png"] = (lambda p, runs=runs, tol=tol, nm=nm: distribution_figure(
            p, runs, tol, days, f"{title}: {nm}, receding horizon over {len(runs)} run(s): Δv per day and box error"))
        figs[f"receding_envelope{sfx}.png"] = (lambda p, runs=runs, tol=tol, nm=nm: envelope_figure(
            p, runs, tol, T, f"{title}: {nm}, receding horizon: box error per axis per orbit"))
    return figs


__all__ = ["receding_lines", "distribution_figure", "envelope_figure", "receding_figures"]
