"""Figure of a run's wall time against the number of workers (modelled and measured).

Figures only: the modelled times come from :func:`compare.tasks.modelled_seconds` and are
passed in.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from ._save import new_figure, save_figure

__all__ = ["plot_rays_scaling", "plot_worker_scaling"]


def plot_worker_scaling(path: str | os.PathLike[str], workers: Sequence[int],
                        modelled: Sequence[float], *, ideal: Sequence[float],
                        measured: Mapping[int, float] | None = None,
                        floor: float | None = None, title: str = "") -> Path:
    """Seconds against workers (log x, linear y from 0): the modelled schedule, perfect
    scaling (``ideal``), the longest task plus serial work (``floor``) and measured points."""
    fig = new_figure(figsize=(6.5, 4.2))
    ax = fig.add_subplot()
    ax.semilogx(workers, modelled, "o-", ms=3, label="modelled: measured task durations, "
                                                   "longest first to the least-loaded worker")
    ax.semilogx(workers, ideal, "--", color="grey", label="perfect scaling of the task time")
    if floor is not None:
        ax.axhline(floor, color="tab:red", lw=0.8, ls=":",
                   label="longest task + serial work (no more speed-up)")
    if measured:
        ks = sorted(measured)
        ax.semilogx(ks, [measured[k] for k in ks], "ks", label="measured")
    ax.set_xlabel("workers")
    ax.set_ylabel("wall time (s)")
    ax.set_title(title)
    ax.set_ylim(0, None)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    return save_figure(fig, path)


def plot_rays_scaling(path: str | os.PathLike[str], n_rays: Sequence[int],
                      seconds: Sequence[float], peak_bytes: Sequence[float], *,
                      parts: Mapping[str, Sequence[float]] | None = None,
                      title: str = "") -> Path:
    """Two panels against rays: wall time on log-log axes (total, its ``parts`` and the
    linear trend through the last point) and peak resident memory."""
    fig = new_figure(figsize=(9.0, 3.8))
    ax_t, ax_m = fig.subplots(1, 2)
    ax_t.loglog(n_rays, seconds, "o-", color="k", label="total")
    for name, values in (parts or {}).items():
        ax_t.loglog(n_rays, values, ".-", lw=1, label=name)
    ax_t.loglog(n_rays, [seconds[-1] * n / n_rays[-1] for n in n_rays], "--", color="grey",
                label="linear in rays")
    ax_t.set_xlabel("rays")
    ax_t.set_ylabel("wall time (s)")
    ax_t.legend()
    ax_m.semilogx(n_rays, [b / 1e9 for b in peak_bytes], "s-", color="tab:green")
    ax_m.axhline(2.0, color="tab:red", ls=":", label="2 GB target")
    ax_m.set_ylim(0, None)
    ax_m.set_xlabel("rays")
    ax_m.set_ylabel("peak resident memory (GB)")
    ax_m.legend()
    for ax in (ax_t, ax_m):
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title)
    return save_figure(fig, path)
