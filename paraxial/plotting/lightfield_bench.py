"""Figures for three light-field benches: close-pair resolution, speed over the family and
the trade-off frontier (the naive sweep's detections against speed).

Figures only (and the two numbers the speed figure prints): the bench results are read and
summarised in ``compare/parts/light_field/bench_results.py``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ._save import new_figure, save_figure

__all__ = ["plot_frontier", "plot_not_run", "plot_resolution", "plot_speed"]

#: Colours of the finders, in the order given (pass ``colours`` to choose).
PALETTE: tuple[str, ...] = ("tab:blue", "tab:orange", "tab:green", "0.4")
SHARE_STYLES = ("o-", "s--", "^:", "D-.")


def plot_not_run(path: str | os.PathLike[str], title: str, note: str) -> Path:
    """A small figure that says what was not run and how to run it (``note``)."""
    fig = new_figure(figsize=(6.5, 2.4))
    ax = fig.subplots()
    ax.set_axis_off()
    ax.text(0.5, 0.62, "not run", ha="center", va="center", fontsize=16, weight="bold",
            color="tab:red", transform=ax.transAxes)
    ax.text(0.5, 0.3, note, ha="center", va="center", fontsize=11, wrap=True,
            transform=ax.transAxes)
    ax.set_title(title)
    return save_figure(fig, path)


def plot_resolution(path: str | os.PathLike[str], separations: ArrayLike,
                    shares: Sequence[float], resolved: Mapping[str, ArrayLike], *,
                    level: float = 0.9, far: float | None = None, title: str = "",
                    colours: Sequence[str] = PALETTE) -> Path:
    """One panel per finder: fraction of cases resolved against separation, a line per share.

    Parameters
    ----------
    separations : array_like, shape (m,)
        Separations of the two pictures (finest depths of field, > 0).
    shares : sequence of float, length n
        The fainter picture's share of the rays, one per line.
    resolved : mapping of str to array_like, shape (n, m)
        Per finder (the panel's title): the fraction of cases in which both pictures were
        found (NaN for a cell with no case).
    level : float
        The resolved level drawn as a dotted line (fraction).
    far : float, optional
        A separation that is a far reference rather than part of the grid: its tick says so.
    colours : sequence of str
        Matplotlib colours of the panels' lines, in the order of ``resolved`` (cycled).
    """
    s = np.asarray(separations, dtype=np.float64)
    if s.ndim != 1 or s.size == 0 or not np.all(s > 0):
        raise ValueError(f"separations must be a non-empty 1-D array of values > 0, got {s!r}")
    if not resolved:
        raise ValueError("resolved must hold at least one finder, got none")
    fr = {k: np.asarray(v, dtype=np.float64) for k, v in resolved.items()}
    for k, v in fr.items():
        if v.shape != (len(shares), s.size):
            raise ValueError(f"resolved[{k!r}] must have shape ({len(shares)}, {s.size}), "
                             f"got {v.shape}")
    fig = new_figure(figsize=(4.6 * len(fr), 4.3))
    axes = np.atleast_1d(fig.subplots(1, len(fr), sharey=True))
    for k, (ax, (who, f)) in enumerate(zip(axes, fr.items(), strict=True)):
        for i, share in enumerate(shares):
            ax.plot(s, f[i], SHARE_STYLES[i % len(SHARE_STYLES)],
                    color=colours[k % len(colours)], alpha=1.0 - 0.25 * i,
                    label=f"fainter share {share:g}")
        ax.axhline(level, color="0.5", lw=1, ls=":")
        ax.set_xscale("log")
        ax.set_xticks(s, _tick_labels(s, far))
        ax.minorticks_off()
        ax.set_ylim(-0.03, 1.05)
        ax.set_title(who)
        ax.set_xlabel("separation (finest depths of field)")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=10)
    axes[0].set_ylabel("fraction of cases, both found")
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def _tick_labels(s: np.ndarray, far: float | None) -> list[str]:
    """Labels of log-spaced ticks, blank for a tick within a factor 1.3 of the last labelled
    one (they would overlap), ``(far)`` under the far reference."""
    out, last = [], None
    for v in s:
        if far is not None and np.isclose(v, far):
            out.append(f"{v:g}\n(far)")
        elif last is None or v >= 1.3 * last:
            out.append(f"{v:g}")
        else:
            out.append("")
            continue
        last = v
    return out


def plot_speed(path: str | os.PathLike[str], n_rays: ArrayLike,
               speedups: Mapping[str, ArrayLike],
               targets: Sequence[tuple[float, float, float]], *, title: str = "",
               colours: Sequence[str] = PALETTE) -> tuple[Path, dict[str, dict[str, float]]]:
    """Per-field speed-up over naive against ray count, a colour per finder, the targets
    drawn as dashed segments over their ray ranges; each finder's median and worst are
    printed in its legend entry.

    Parameters
    ----------
    n_rays : array_like, shape (k,)
        Rays of each field (> 0).
    speedups : mapping of str to array_like, shape (k,)
        Per finder: naive seconds / finder seconds of each field (> 0).
    targets : sequence of (float, float, float)
        ``(lowest rays, highest rays, least speed-up)``; an infinite highest is drawn to the
        plot's edge.
    colours : sequence of str
        Matplotlib colours of the finders, in the order of ``speedups`` (cycled).

    Returns
    -------
    (Path, dict)
        The figure and, per finder, ``{"median": ..., "worst": ...}`` (speed-up, ×).
    """
    n = np.asarray(n_rays, dtype=np.float64)
    if n.ndim != 1 or n.size == 0 or not np.all(n > 0):
        raise ValueError(f"n_rays must be a non-empty 1-D array of values > 0, got {n!r}")
    stats: dict[str, dict[str, float]] = {}
    fig = new_figure(figsize=(6.9, 4.6))
    ax = fig.subplots()
    for k, (who, q) in enumerate(speedups.items()):
        q = np.asarray(q, dtype=np.float64)
        if q.shape != n.shape or not np.all(q > 0):
            raise ValueError(f"speedups[{who!r}] must be {n.size} values > 0, got {q!r}")
        stats[who] = {"median": float(np.median(q)), "worst": float(q.min())}
        ax.scatter(n, q, s=22, color=colours[k % len(colours)], alpha=0.75,
                   label=f"{who}: median {stats[who]['median']:.1f}×, "
                         f"worst {stats[who]['worst']:.1f}×")
    hi_edge = max(float(n.max()) * 1.3, max(lo for lo, _, _ in targets) * 1.5) \
        if targets else float(n.max()) * 1.3
    for lo, hi, target in targets:
        ax.plot([lo, min(hi, hi_edge)], [target, target], "--", color="tab:red", lw=2)
        ax.annotate(f"target {target:g}×", (lo, target), xytext=(2, 7),
                    textcoords="offset points", color="tab:red", fontsize=10)
    ax.axhline(1.0, color="0.5", lw=1, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(float(n.min()) / 1.3, hi_edge)
    lo_y, hi_y = ax.get_ylim()
    ys = [v for v in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200) if lo_y <= v <= hi_y]
    ax.set_yticks(ys, [f"{v:g}×" for v in ys])
    xs = [v * 1e6 for v in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100)
          if n.min() / 1.3 <= v * 1e6 <= hi_edge]
    ax.set_xticks(xs, [f"{v / 1e6:g} M" for v in xs])
    ax.minorticks_off()
    ax.set_xlabel("rays in the field")
    ax.set_ylabel("speed-up over naive (naive s / finder s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="upper left", fontsize=10)
    if title:
        ax.set_title(title)
    return save_figure(fig, path), stats


#: Markers of the frontier's points, cycled within each kind.
FRONTIER_MARKERS = ("o", "s", "^", "D", "v", "P")


def plot_frontier(path: str | os.PathLike[str],
                  points: Sequence[tuple[str, str, float, float]], *,
                  recall_target: float = 0.99, speed_targets: Sequence[float] = (5.0, 15.0),
                  colours: Mapping[str, str] | None = None, title: str = ""
                  ) -> Path:
    """Each finder or variant as a point: its median speed-up over the reference sweep
    against the share of the sweep's detections it also makes, the targets shaded; the
    legend names each point with its numbers.

    Parameters
    ----------
    points : sequence of (str, str, float, float)
        ``(label, kind, speed-up (× > 0), recall (0-1))``; ``kind`` picks the colour.
    recall_target : float
        Least recall asked (0-1], shaded above.
    speed_targets : sequence of float
        Speed-ups asked (×), drawn as dotted verticals.
    colours : mapping of str to str, optional
        Matplotlib colour per kind (default: :data:`PALETTE` in the order kinds appear).
    """
    if not points:
        raise ValueError("points must hold at least one (label, kind, speed, recall), "
                         "got none")
    for label, _, speed, recall in points:
        if not (np.isfinite(speed) and speed > 0 and 0 <= recall <= 1):
            raise ValueError(f"point {label!r}: speed must be > 0 and recall in [0, 1], got "
                             f"{speed!r} and {recall!r}")
    kinds = list(dict.fromkeys(k for _, k, _, _ in points))
    colours = dict(colours or {})
    for i, k in enumerate(kinds):
        colours.setdefault(k, PALETTE[i % len(PALETTE)])
    fig = new_figure(figsize=(10.4, 4.9))    # wide: the legend beside the axes
    ax = fig.subplots()
    ax.axhspan(100 * recall_target, 100.5, color="0.88", zorder=0)
    for t in speed_targets:
        ax.axvline(t, color="tab:red", ls=":", lw=1.2)
    count: dict[str, int] = {}
    for label, kind, speed, recall in points:
        m = FRONTIER_MARKERS[count.get(kind, 0) % len(FRONTIER_MARKERS)]
        count[kind] = count.get(kind, 0) + 1
        ax.plot(speed, 100 * recall, m, color=colours[kind], ms=8, ls="none",
                label=f"{label}: {100 * recall:.1f} %, {speed:.1f}×")
    lo = min(s for _, _, s, _ in points)
    hi = max(max(s for _, _, s, _ in points), *speed_targets)
    ax.set_xscale("log")
    ax.set_xlim(lo / 1.6, hi * 1.6)
    xs = [v for v in (0.5, 1, 2, 5, 10, 20, 50, 100) if lo / 1.6 <= v <= hi * 1.6]
    ax.set_xticks(xs, [f"{v:g}×" for v in xs])
    ax.minorticks_off()
    low = min(100 * r for _, _, _, r in points)
    ax.set_ylim(max(0.0, low - 6), 100.5)
    ax.text(hi * 1.5, 100 * recall_target - 0.4, f"target ≥ {100 * recall_target:g} %",
            ha="right", va="top", fontsize=10, color="0.25")
    ax.set_xlabel("speed-up over the 200-step sweep, median over fields")
    ax.set_ylabel("the sweep's detections also made (%)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=10, frameon=False)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)
