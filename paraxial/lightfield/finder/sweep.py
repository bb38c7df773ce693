"""Sweeping: ray subsets, split-half focus curves, their noise, and region sweeps.

Every subset is spread evenly over the whole source (no assumption that it is shuffled; a
file read in chunks works too), copied once and centred on the window ("trace once, refocus
many"). A split sweep scores two disjoint halves of a subset at every distance: their mean
is the curve, half their difference a model-free handle on its noise (:func:`noise`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter1d

from ...bundle import RayBundle
from ..dither import OFFSETS, dithered_images, mean_score_sd
from ..refocus import Window, refocused_images
from ..source import RaySource
from .records import Progress
from .texture import TextureDifference, texture_test

#: Half-width (samples) of the running r.m.s. of the half-difference (a local noise estimate
#: over 7 samples: long enough to average, short next to a peak's ~10-sample support).
NOISE_HALF_WINDOW = 3


def centred(b: RayBundle, center: tuple[float, float]) -> RayBundle:
    """``b`` (fresh arrays) with positions shifted by ``-center`` in place."""
    dt = b.x.dtype.type
    if center[0]:
        b.x[...] -= dt(center[0])
    if center[1]:
        b.y[...] -= dt(center[1])
    return b


def halves(src: RaySource, n: int,
           center: tuple[float, float] = (0.0, 0.0)) -> tuple[RayBundle, RayBundle]:
    """Two disjoint subsets of ``min(n, len(src)) // 2`` rays each, interleaved over the file."""
    both = src.spread(2 * (min(n, len(src)) // 2))
    a, b = (centred(RayBundle._unchecked(
        *(np.ascontiguousarray(v[k::2]) for v in (both.x, both.y, both.theta_x, both.theta_y)),
        None), center) for k in (0, 1))
    return a, b


class Passes:
    """Counts refocus passes and reports them to an optional ``progress(done, total)``."""

    def __init__(self, progress: Progress | None = None) -> None:
        self.done = 0
        self.total = 0
        self._progress = progress

    def expect(self, n: int) -> None:
        """Announce ``n`` more passes."""
        self.total += int(n)
        self._report()

    def add(self, n: int = 1) -> None:
        """Count ``n`` passes made."""
        self.done += int(n)
        self.total = max(self.total, self.done)
        self._report()

    def _report(self) -> None:
        if self._progress is not None:
            self._progress(self.done, self.total)


@dataclass(frozen=True)
class SplitCurve:
    """A split sweep: distances (m), score of both halves, half-difference, model σ."""

    d: NDArray[np.float64]
    score: NDArray[np.float64]
    delta: NDArray[np.float64]
    model_sd: NDArray[np.float64]

    def join(self, other: SplitCurve) -> SplitCurve:
        """Both sweeps as one, sorted by distance."""
        parts = [np.concatenate([a, b]) for a, b in zip(
            (self.d, self.score, self.delta, self.model_sd),
            (other.d, other.score, other.delta, other.model_sd), strict=True)]
        order = np.argsort(parts[0], kind="stable")
        return SplitCurve(*(p[order] for p in parts))

    def distinct(self, tol: float) -> NDArray[np.bool_]:
        """Which samples to keep so that each depth counts once: the first, and each more
        than ``tol`` (m) past the one before (joined sweeps share their end samples)."""
        return np.concatenate([[True], np.diff(self.d) > tol])

    def noise(self, floor: float | None = None) -> NDArray[np.float64]:
        """Noise σ of the score at each sample (:func:`noise`)."""
        return noise(self.delta, self.model_sd,
                     robust_sigma([self.delta]) if floor is None else floor)


Measure = Callable[[NDArray[np.float64]], float]


Terms = Callable[[NDArray[np.float64]], tuple[float, float]]


class SplitSweeper:
    """Scores two fixed disjoint halves of a subset at any distances, on one level's grid.

    With ``terms`` (the measure's two variance parts,
    :data:`~paraxial.lightfield.focus.FOCUS_NOISE_TERMS`) every score is the mean over the
    four half-pixel-shifted grids of :mod:`paraxial.lightfield.dither`, from one binning pass,
    and its σ that of the mean (:func:`~paraxial.lightfield.dither.mean_score_sd`)."""

    def __init__(self, pair: tuple[RayBundle, RayBundle], window: Window, n_pixels: int,
                 measure: Measure, model: Measure | None, passes: Passes,
                 terms: Terms | None = None) -> None:
        self.pair, self.window, self.n_pixels = pair, window, n_pixels
        self.measure, self.model, self.passes = measure, model, passes
        self.terms = terms
        self.n_rays = len(pair[0]) + len(pair[1])

    def __call__(self, ds: NDArray[np.float64]) -> SplitCurve:
        """The split curve at ``ds`` (m)."""
        ds = np.asarray(ds, dtype=np.float64)
        full, delta = np.empty(ds.size), np.empty(ds.size)
        sd = np.full(ds.size, np.nan)
        for i, d in enumerate(ds):
            if self.terms is None:
                full[i], delta[i], sd[i] = self._one_grid(float(d))
            else:
                full[i], delta[i], sd[i] = self._dithered(float(d), self.terms)
            self.passes.add()
        return SplitCurve(ds, full, delta, sd)

    def texture_difference(self, d_a: float, d_b: float) -> TextureDifference:
        """How differently the pictures in focus at ``d_a`` and ``d_b`` (m) are textured, from
        all of this subset's rays (:func:`~paraxial.lightfield.finder.texture.texture_test`:
        ``q`` about 0 for one picture either side of its focus, about 1 for two, with its
        shot noise). Counted as eight refocus passes (two depths on each of the four
        half-pixel grids)."""
        test = texture_test(self.pair, d_a, d_b, self.window, self.n_pixels)
        self.passes.add(2 * len(OFFSETS))
        return test

    def _one_grid(self, d: float) -> tuple[float, float, float]:
        (ca,) = refocused_images(self.pair[0], d, self.window, self.n_pixels)
        (cb,) = refocused_images(self.pair[1], d, self.window, self.n_pixels)
        delta = (self.measure(ca) - self.measure(cb)) / 2
        ca += cb
        return (self.measure(ca), delta,
                float("nan") if self.model is None else self.model(ca))

    def _dithered(self, d: float, terms: Terms) -> tuple[float, float, float]:
        grids = zip(dithered_images(self.pair[0], d, self.window, self.n_pixels),
                    dithered_images(self.pair[1], d, self.window, self.n_pixels), strict=True)
        full, delta, parts = [], [], []
        for ca, cb in grids:
            delta.append((self.measure(ca) - self.measure(cb)) / 2)
            ca += cb
            full.append(self.measure(ca))
            parts.append(terms(ca))
        nn, sn = zip(*parts, strict=True)
        return float(np.mean(full)), float(np.mean(delta)), mean_score_sd(nn, sn)


def noise(delta: NDArray, model_sd: NDArray, delta_floor: float,
          half_window: int = NOISE_HALF_WINDOW) -> NDArray:
    """Noise standard deviation of the full score at each sample.

    ``delta`` is half the difference of the two half-ray scores; for Poisson counts its
    variance lies between 1 and 2 times that of the full score. Where the measure has a
    Poisson model (``model_sd``), that model gives σ at each sample, scaled up by the
    over-dispersion the halves show over the whole curve,
    ``φ = robust r.m.s.(delta / model_sd) / √2`` (at most 1 for Poisson counts, also for the
    sub-Poisson counts of stratified files; above 1 for duplicated or correlated rays), so
    such rays cannot fool the model and a strong peak's noise does not spill onto its
    neighbours. Without a model: the local r.m.s. of ``delta`` over ``2·half_window + 1``
    samples, floored by ``delta_floor`` (the robust value over all sweeps).
    """
    if np.all(np.isnan(model_sd)):
        local = np.sqrt(uniform_filter1d(delta**2, size=2 * half_window + 1, mode="nearest"))
        return np.maximum(local, delta_floor)
    sd = np.nan_to_num(model_sd)
    ok = sd > 0
    if not np.any(ok):
        return np.maximum(sd, delta_floor)
    ratio = delta[ok] / sd[ok]
    phi = 1.4826 * float(np.median(np.abs(ratio))) / np.sqrt(2.0)
    return sd * max(1.0, phi)


def robust_sigma(deltas: list[NDArray]) -> float:
    """MAD-based σ of the pooled half-differences (r.m.s. if the MAD is 0)."""
    allv = np.concatenate(deltas) if deltas else np.zeros(1)
    s = 1.4826 * float(np.median(np.abs(allv)))
    return s if s > 0 else float(np.sqrt(np.mean(allv**2)))
