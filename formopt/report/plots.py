"""Figures of a run, drawn with matplotlib's non-interactive Agg backend (never opens a window).

- ``orbit_figure``: 3-D relative orbit of every deputy with its xy, xz and yz projections (km);
- ``errors_figure``: per-axis position error against a desired/reference orbit over time, one
  panel per axis, the along-track drift per orbit in the legend (Ginn Fig. 4.8, 5.5-5.8 style);
- ``dv_figure``: Δv per strategy (analytical methods vs optimized) with the truth drift per orbit
  written beside each bar.
- ``box_error_figure``: keeping: the per-orbit largest |r - r_ref| per axis over the mission,
  flown in truth, with the box half-sizes;
- ``dv_timeline_figure``: keeping: |Δv| of every manoeuvre on a time line and the cumulative Δv;
- ``keeping_figures``: the two above from a solve document (``result.json``), name -> writer.
Each function takes plain arrays and a path and writes one PNG. Δv axes are in mm/s when the
largest value is below 1 m/s (``dv_unit``); bar and legend texts are written with
formopt.results.dv_text.
"""
from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..results import dv_text  # noqa: E402

DPI = 110


def finish(fig, path: Path, title: str) -> None:
    """Title (wrapped at 90 characters), layout, write at DPI, close: the end of every figure."""
    fig.suptitle(textwrap.fill(title, 90))
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)

def orbit_figure(path: Path, series: Sequence[dict], title: str) -> None:
    """series: [{"label", "lvlh": (N, 6) km}], optionally {"style": "--"}."""
    fig = plt.figure(figsize=(11, 9))
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    axes = [fig.add_subplot(2, 2, k) for k in (2, 3, 4)]
    pairs = [(1, 0, "y along-track [km]", "x radial [km]"), (0, 2, "x radial [km]", "z cross-track [km]"),
             (1, 2, "y along-track [km]", "z cross-track [km]")]
    for s in series:
        X = np.asarray(s["lvlh"])
        style = s.get("style", "-")
        (line,) = ax3.plot(X[:, 1], X[:, 0], X[:, 2], style, lw=1.0, label=s["label"])
        ax3.scatter([X[0, 1]], [X[0, 0]], [X[0, 2]], color=line.get_color(), s=12)
        for ax, (i, j, xl, yl) in zip(axes, pairs):
            ax.plot(X[:, i], X[:, j], style, lw=1.0, color=line.get_color())
            ax.plot(X[0, i], X[0, j], "o", ms=3, color=line.get_color())
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            ax.grid(True, alpha=0.3)
            ax.set_aspect("equal", adjustable="datalim")
    ax3.plot([0], [0], [0], "k+", ms=8)
    ax3.set_xlabel("y [km]")
    ax3.set_ylabel("x [km]")
    ax3.set_zlabel("z [km]")
    ax3.legend(loc="upper left", fontsize=8)
    axes[0].set_title("in-plane (x vs y)")
    axes[1].set_title("radial / cross-track (z vs x)")
    axes[2].set_title("along-track / cross-track (z vs y)")
    finish(fig, path, title)


def errors_figure(path: Path, series: Sequence[dict], title: str) -> None:
    """series: [{"label", "t_orbits": (N,), "error_km": (N, 3), "drift_m_per_orbit": float}]."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    names = ("radial x", "along-track y", "cross-track z")
    for s in series:
        err = np.asarray(s["error_km"]) * 1e3
        d = s.get("drift_m_per_orbit")
        lab = s["label"] + (f" (drift {d:+.3f} m/orbit)" if d is not None and np.isfinite(d) else "")
        for k, ax in enumerate(axes):
            ax.plot(s["t_orbits"], err[:, k], lw=1.0, label=lab if k == 1 else None, ls=s.get("style", "-"))
    for k, ax in enumerate(axes):
        ax.set_ylabel(f"{names[k]} error [m]")
        ax.grid(True, alpha=0.3)
    axes[1].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time [chief orbits]")
    finish(fig, path, title)


def dv_unit(top_mps: float) -> tuple[str, float]:
    """The Δv unit of a figure whose largest value is ``top_mps`` (m/s): mm/s below 1 m/s (as
    formopt.results.dv_text writes numbers), m/s otherwise; (unit, factor from m/s)."""
    return ("mm/s", 1e3) if np.isfinite(top_mps) and top_mps < 1.0 else ("m/s", 1.0)


def dv_figure(path: Path, strategies: Sequence[dict], title: str) -> None:
    """strategies: [{"label", "dv_mps": float, "drift_m_per_orbit": float | None, "passed": bool | None}];
    Δv summed over the deputies, the drift is the largest in magnitude among them. Bars and axis
    in mm/s when the largest Δv is below 1 m/s (dv_unit)."""
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(strategies) + 3), 5))
    labels = [textwrap.fill(s["label"], 22) for s in strategies]
    vals_mps = np.array([s["dv_mps"] if s["dv_mps"] is not None else np.nan for s in strategies], float)
    top_mps = float(np.nanmax(vals_mps)) if np.any(np.isfinite(vals_mps)) else np.nan
    unit, k = dv_unit(top_mps)
    vals = vals_mps * k
    colors = ["tab:green" if s.get("optimized") else "tab:blue" for s in strategies]
    bars = ax.bar(range(len(vals)), vals, color=colors)
    top = top_mps * k if np.isfinite(top_mps) else 1.0
    for b, s in zip(bars, strategies):
        d = s.get("drift_m_per_orbit")
        txt = dv_text(s["dv_mps"]) if s["dv_mps"] is not None else "n/a"
        if d is not None and np.isfinite(d):
            txt += f"\ntruth drift\n{d:+.3g} m/orb"
        if s.get("passed") is not None:
            txt += "\nmeets requirement" if s["passed"] else "\nFAILS requirement"
        h = b.get_height() if np.isfinite(b.get_height()) else 0.0
        ax.text(b.get_x() + b.get_width() / 2, h + 0.02 * top, txt, ha="center", va="bottom", fontsize=8)
    ax.set_xticks(range(len(vals)))
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylabel(f"total Δv over all deputies [{unit}]")
    ax.set_ylim(0, 1.35 * top if top > 0 else 1.0)
    ax.grid(True, axis="y", alpha=0.3)
    ax.set_title(textwrap.fill(title, 70), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


AXES = ("radial", "along_track", "cross_track")


def box_error_figure(path: Path, series: Sequence[dict], title: str) -> None:
    """series: [{"label", "t_days": (N,), "error_km": {axis: (N,)}, "tolerance_km": {axis: float} | float}]
    (axis: radial, along_track, cross_track): one panel per axis, errors in m, log scale."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    for s in series:
        for k, (ax, a) in enumerate(zip(axes, AXES)):
            (line,) = ax.semilogy(s["t_days"], np.maximum(np.asarray(s["error_km"][a]) * 1e3, 1e-6), lw=0.9,
                                  label=s["label"] if k == 0 else None)
            tol = s.get("tolerance_km")
            if tol is not None:
                tv = tol[a] if isinstance(tol, dict) else tol
                ax.axhline(1e3 * tv, color=line.get_color(), ls="--", lw=0.8)
    for ax, a in zip(axes, AXES):
        ax.set_ylabel(f"{a.replace('_', '-')} |error| [m]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    axes[-1].set_xlabel("time [days]  (per chief orbit: the largest error in truth; dashed: box half-size)")
    finish(fig, path, title)


def dv_timeline_figure(path: Path, series: Sequence[dict], title: str) -> None:
    """series: [{"label", "t_days": (K,), "dv_mps": (K,) impulse norms}]: the manoeuvres on a time
    line (top) and the cumulative Δv (bottom), each panel in mm/s when its largest value is below
    1 m/s (dv_unit), else m/s; the legend gives each deputy's total (dv_text)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    data = [(np.asarray(s["t_days"], float), np.asarray(s["dv_mps"], float)) for s in series]
    top1 = max((float(np.max(dv)) for _, dv in data if dv.size), default=np.nan)
    top2 = max((float(np.sum(dv)) for _, dv in data if dv.size), default=np.nan)
    (u1, k1), (u2, k2) = dv_unit(top1), dv_unit(top2)
    for s, (t, dv) in zip(series, data):
        (line,) = a1.plot(t, k1 * dv, ".", ms=2.5, label=s["label"])
        a1.vlines(t, 0, k1 * dv, color=line.get_color(), lw=0.4)
        a2.plot(np.concatenate([[0.0], t]), k2 * np.concatenate([[0.0], np.cumsum(dv)]), drawstyle="steps-post",
                color=line.get_color(), label=f"{s['label']}: {dv_text(float(np.sum(dv)))}")
    a1.set_ylabel(f"Δv per manoeuvre [{u1}]")
    a2.set_ylabel(f"cumulative Δv [{u2}]")
    a2.set_xlabel("time [days]")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    a2.legend(fontsize=8, loc="upper left")
    finish(fig, path, title)


def keeping_figures(res: dict, title: str) -> dict:
    """{"box_errors.png": writer, "dv_timeline.png": writer} from a keeping solve document (the
    deputies' impulses and truth.box_error_envelope); {} for other documents."""
    deps = [d for d in res.get("deputies", []) if d.get("impulses")]
    if res.get("type") != "keeping" or not deps:
        return {}
    T = float(res["chief"]["period_s"])
    dvs = [{"label": d["name"], "t_days": [i["t_s"] / 86400.0 for i in d["impulses"]],
            "dv_mps": [float(np.linalg.norm(i["dv_mps"])) if "dv_mps" in i else 1e3 * float(np.linalg.norm(i["dv_kms"]))
                       for i in d["impulses"]]} for d in deps]
    figs = {"dv_timeline.png": lambda p: dv_timeline_figure(p, dvs, title + ": manoeuvres and cumulative Δv")}
    boxes = []
    for d in deps:
        env = (d.get("truth") or {}).get("box_error_envelope")
        if env:
            boxes.append({"label": d["name"], "t_days": np.asarray(env["t_orbits"]) * T / 86400.0,
                          "error_km": {a: env[f"{a}_km"] for a in AXES},
                          "tolerance_km": d.get("tolerance_km", (d.get("truth") or {}).get("requirement_residual", {})
                                                .get("tolerance_km"))})
    if boxes:
        figs["box_errors.png"] = lambda p: box_error_figure(p, boxes, title + ": box error per axis in truth")
    return figs
