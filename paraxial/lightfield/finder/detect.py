"""Detection: significant peaks of a focus curve, the stretches worth a finer sweep, and the
candidates (peaks with their dips) handed to refinement."""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks
from scipy.stats import norm

from .records import Candidate, HalfWidths
from .sweep import SplitCurve, robust_sigma

#: Fraction of a peak's prominence above its base at which its support ends (the stretch a
#: survey peak hands to detection): a quarter keeps the flanks of merged neighbours inside.
SUPPORT_FRACTION = 0.25


@dataclass(frozen=True)
class Peak(HalfWidths):
    """A significant local maximum of a sampled curve."""

    index: int
    distance: float
    prominence: float
    noise: float
    left_base: int
    right_base: int
    support: tuple[float, float]
    half_widths: tuple[float, float]


def bonferroni_k(alpha: float, m: int) -> float:
    """One-sided Gaussian threshold at family-wise rate ``alpha`` over ``m`` tests."""
    return float(norm.isf(alpha / max(m, 1)))


def _crossing(d: NDArray, score: NDArray, p: int, level: float, side: int) -> float:
    """Distance (m) from sample ``p`` to where ``score`` first falls to ``level`` on ``side``,
    linearly interpolated between samples (to the curve's end if it never does)."""
    i = p
    while 0 < i < score.size - 1 and score[i + side] > level:
        i += side
    j = i + side
    if not 0 <= j < score.size:
        return abs(float(d[i] - d[p]))
    frac = (score[i] - level) / (score[i] - score[j]) if score[i] != score[j] else 0.0
    return abs(float(d[i] + frac * (d[j] - d[i]) - d[p]))


def _support(d: NDArray, score: NDArray, p: int, prom: float,
             fraction: float = SUPPORT_FRACTION) -> tuple[float, float]:
    """Distances (m) of the first samples either side of ``p`` where the peak has fallen to
    ``fraction`` of its prominence above its base."""
    level = score[p] - (1 - fraction) * prom
    i, j = p, p
    while i > 0 and score[i] > level:
        i -= 1
    while j < score.size - 1 and score[j] > level:
        j += 1
    return float(d[i]), float(d[j])


def significant(d: NDArray, score: NDArray, sigma: NDArray, k: float,
                floor: float = -np.inf) -> list[Peak]:
    """Local maxima whose prominence exceeds ``k·hypot(σ_peak, σ_base)``, base = higher of the
    two bases, counted from no lower than ``floor`` (a base below it is the constant
    ``floor``, and the noise ``σ_peak`` alone); each placed at the vertex of the parabola
    through it and its neighbours."""
    peaks, props = find_peaks(score, prominence=0.0)
    out = []
    for j, p in enumerate(peaks):
        lb, rb = int(props["left_bases"][j]), int(props["right_bases"][j])
        base = lb if score[lb] >= score[rb] else rb
        floored = score[p] - floor < props["prominences"][j]
        prom = float(score[p] - floor if floored else props["prominences"][j])
        noise = float(sigma[p] if floored else np.hypot(sigma[p], sigma[base]))
        if not prom > k * noise:
            continue
        level = score[p] - 0.5 * prom
        half = (_crossing(d, score, p, level, -1), _crossing(d, score, p, level, 1))
        out.append(Peak(int(p), parabola_vertex(d, score, int(p))[0], prom, noise, lb, rb,
                        _support(d, score, p, prom), half))
    return out


def parabola_vertex(d: NDArray, y: NDArray, p: int) -> tuple[float, float]:
    """Distance and value at the vertex of the parabola through samples ``p - 1 .. p + 1``
    (a peak or a dip), moved at most half a step from ``d[p]``; ``d[p], y[p]`` at an end of
    the curve or where the three samples lie on a line."""
    if not 0 < p < y.size - 1:
        return float(d[p]), float(y[p])
    y0, y1, y2 = y[p - 1], y[p], y[p + 1]
    den = y0 - 2 * y1 + y2
    if den == 0:
        return float(d[p]), float(y1)
    shift = float(np.clip(0.5 * (y0 - y2) / den, -0.5, 0.5))
    return float(d[p] + shift * (d[p + 1] - d[p])), float(y1 - 0.25 * (y0 - y2) * shift)


def active_regions(d: NDArray, score: NDArray, sigma: NDArray, k: float, pad: float,
                   peaks: list[Peak]) -> list[tuple[float, float]]:
    """Stretches of ``d`` where a survey curve stands above 0, padded by ``pad``, merged.

    0 is what the noise-corrected score of a structureless image averages to. A sample is
    active when it exceeds 0 by ``k·σ``; each run of active samples, and the support of each
    significant peak that itself stands above 0 by ``k·σ``, is widened by ``pad`` (m) on both
    sides; overlapping stretches are merged.
    """
    spans = active_spans(d, score > k * sigma)
    spans.extend(p.support for p in peaks if score[p.index] > k * sigma[p.index])
    return merge_spans(spans, pad, (float(d[0]), float(d[-1])))


def active_spans(d: NDArray, active: NDArray) -> list[tuple[float, float]]:
    """``(first, last)`` distances (m) of each run of consecutive ``active`` samples."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], active.astype(np.int8), [0]])))
    return [(float(d[a]), float(d[b - 1])) for a, b in zip(edges[::2], edges[1::2],
                                                            strict=True)]


def merge_spans(spans: list[tuple[float, float]], pad: float,
                limits: tuple[float, float]) -> list[tuple[float, float]]:
    """``spans`` widened by ``pad`` on both sides, clipped to ``limits``, overlaps merged."""
    lo, hi = limits
    merged: list[list[float]] = []
    for a, b in sorted((max(lo, a - pad), min(hi, b + pad)) for a, b in spans):
        if merged and a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return [(a, b) for a, b in merged]


def sweep_regions(regions: list[tuple[float, float]], sweep: Callable[[NDArray], SplitCurve],
                  step: float, d_range: tuple[float, float], n_ext: int,
                  k: float) -> list[SplitCurve]:
    """Sweep each region on a grid of ``step``; while a region's end still stands more than
    ``k·σ`` above 0, extend it by ``n_ext`` samples (within ``d_range``), absorbing any
    region it reaches.

    The survey hands over where *it* saw structure; a weak picture next to a strong one can
    stay below its noise there while the better-fed detection curve is still high at the
    stretch's edge.
    """
    lo, hi = d_range
    if not regions:
        return []
    origin = regions[0][0]                      # the grid: origin + i·step

    def at(i: int) -> float:
        return origin + i * step

    def index(v: float) -> int:
        return round((v - origin) / step)

    todo = sorted({index(v) for a, b in regions for v in np.arange(a, b + step / 2, step)})
    done: set[int] = set()
    curves: list[SplitCurve] = []
    while todo:
        new = np.array([i for i in todo if i not in done], dtype=np.int64)
        if new.size == 0:
            break
        curves.append(sweep(np.array([at(int(i)) for i in new])))
        done.update(int(i) for i in new)
        todo = []
        for run in _runs(joined(curves), step, origin):
            sig = run.noise(robust_sigma([run.delta]))
            for edge, side in ((0, -1), (-1, 1)):
                if run.score[edge] > k * sig[edge]:
                    first = index(run.d[edge])
                    todo.extend(first + side * j for j in range(1, n_ext + 1)
                                if lo <= at(first + side * j) <= hi)
    return _runs(joined(curves), step, origin)


def joined(curves: list[SplitCurve]) -> SplitCurve:
    """All of ``curves`` as one, sorted by distance."""
    out = curves[0]
    for c in curves[1:]:
        out = out.join(c)
    return out


def _runs(c: SplitCurve, step: float, origin: float) -> list[SplitCurve]:
    """Split a sorted curve into runs of consecutive grid samples."""
    idx = np.round((c.d - origin) / step).astype(np.int64)
    cuts = np.flatnonzero(np.diff(idx) > 1) + 1
    bounds = [0, *cuts.tolist(), idx.size]
    return [SplitCurve(c.d[a:b], c.score[a:b], c.delta[a:b], c.model_sd[a:b])
            for a, b in itertools.pairwise(bounds)]


def candidates(curve_d: NDArray, score: NDArray, sigma: NDArray, k: float,
               region: int) -> list[Candidate]:
    """The peaks of one detection run more than ``k`` σ prominent, with their dips: the
    lowest sample between neighbouring peaks, the outer bases at the ends."""
    if curve_d.size < 3:
        return []
    peaks = sorted(significant(curve_d, score, sigma, k), key=lambda q: q.index)
    if not peaks:
        return []
    dips = [float(curve_d[peaks[0].left_base])]
    for p1, p2 in itertools.pairwise(peaks):
        dips.append(float(curve_d[p1.index + int(np.argmin(score[p1.index:p2.index + 1]))]))
    dips.append(float(curve_d[peaks[-1].right_base]))
    out = []
    for i, p in enumerate(peaks):
        # half-widths within the peak's own dips: a neighbour standing above the half level
        # is its own candidate, not part of this peak's width
        hw = (min(p.half_widths[0], p.distance - dips[i]),
              min(p.half_widths[1], dips[i + 1] - p.distance))
        out.append(Candidate(p.distance, p.prominence, p.noise, dips[i], dips[i + 1], region,
                             score=float(score[p.index]), sd=float(sigma[p.index]),
                             half_widths=hw, support=p.support))
    return out
