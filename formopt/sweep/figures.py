"""Figures of a sweep: each metric against a swept input, one line per value of a second input
(e.g. Sengupta Fig. 8: drift index against rho0 for each e), or a histogram for a Monte Carlo
metric (``x`` = ``y``). Only cases with status "ok" are drawn; each file is written atomically."""
from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io import write_file_atomic  # noqa: E402
from .spec import PlotSpec, SweepSpec  # noqa: E402

DPI = 110


def _short(path: str) -> str:
    """A readable label of a path: 'deputies[0].th_geometry.rho0_km' -> 'rho0_km'."""
    return path.rsplit(".", 1)[-1]


def _f(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return np.nan


def file_name(p: PlotSpec) -> str:
    """The figure's file name: ``<y>_vs_<x>.png`` (``<y>.png`` for a histogram, x = y), the last part
    of a path for x, characters outside [A-Za-z0-9_.-] replaced by ``_``."""
    stem = p.y if p.x == p.y else f"{p.y}_vs_{_short(p.x)}"
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", stem).strip("_") + ".png"


def plot_one(path: Path, spec: SweepSpec, p: PlotSpec, rows: list[dict]) -> None:
    """Draw plot ``p`` of the cases.csv ``rows`` into ``path`` (PNG): y against x, one line per
    series value (points only for Monte Carlo draws), or a histogram of y when x = y."""
    fig, ax = plt.subplots(figsize=(8, 5.2))
    if p.x == p.y:
        v = np.array([_f(r[p.y]) for r in rows])
        v = v[np.isfinite(v)]
        ax.hist(v, bins=max(10, min(60, int(np.sqrt(len(v))) * 2)), color="tab:blue", alpha=0.8)
        ax.set_xlabel(p.y)
        ax.set_ylabel("cases")
        if len(v):
            ax.axvline(np.mean(v), color="k", ls="--", lw=1, label=f"mean {np.mean(v):.4g}, sd {np.std(v):.3g} (n={len(v)})")
            ax.legend()
    else:
        groups: dict = {}
        for r in rows:
            groups.setdefault(r[p.series] if p.series else "", []).append(r)
        for g in sorted(groups, key=lambda g: (not np.isfinite(_f(g)), _f(g) if np.isfinite(_f(g)) else 0.0, str(g))):
            rr = groups[g]
            x = np.array([_f(r[p.x]) for r in rr])
            y = np.array([_f(r[p.y]) for r in rr])
            order = np.argsort(x)
            x, y = x[order], y[order]
            good = np.isfinite(x) & np.isfinite(y) & ((y > 0) if p.logy else True)
            label = f"{_short(p.series)} = {g}" if p.series else None
            many = spec.monte_carlo is not None or len(set(x[good])) < len(x[good])  # random draws: scatter
            if many:
                ax.plot(x[good], y[good], "o", ms=3, alpha=0.6, label=label)
            else:
                ax.plot(x[good], y[good], "o-", ms=4, label=label)
        ax.set_xlabel(_short(p.x))
        ax.set_ylabel(p.y)
        if p.logx:
            ax.set_xscale("log")
        if p.logy:
            ax.set_yscale("log")
        if p.hline is not None:
            ax.axhline(p.hline, color="k", ls=":", lw=1, label=f"{p.hline:g}")
        if p.series or p.hline is not None:
            ax.legend(fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(p.title or f"{spec.name}: {p.y}" + (f" vs {_short(p.x)}" if p.x != p.y else f" ({len(rows)} cases)"), fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def sweep_figures(spec: SweepSpec, rows: list[dict], out: Path) -> list[Path]:
    """Write every plot of ``spec`` from the rows with status ok into ``out`` (each file atomically;
    a plot whose values a figure cannot show is left out); returns the paths written."""
    ok = [r for r in rows if r["status"] == "ok"]
    written: list[Path] = []
    skipped: list[str] = []
    for p in spec.plots:
        if not ok:
            break
        target = out / file_name(p)
        try:
            write_file_atomic(target, lambda path, p=p: plot_one(path, spec, p, ok))
        except (ValueError, TypeError, OverflowError, KeyError) as exc:  # values a figure cannot show: no figure
            plt.close("all")
            skipped.append(f"{file_name(p)}: {' '.join(str(exc).split())[:120]}")
            continue
        written.append(target)
    return written


__all__ = ["sweep_figures", "plot_one", "file_name"]
