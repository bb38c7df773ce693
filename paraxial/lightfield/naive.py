"""The naive baseline finder: every ray, full resolution, equal steps, one noise test.

:func:`naive_sweep` refocuses all the rays at ``n_steps`` equal steps over a range, on an
``n_pixels`` × ``n_pixels`` grid, and scores each with the same noise-corrected Laplacian energy
as the finder, together with its Poisson noise σ
(:func:`~paraxial.lightfield.focus.laplacian_energy_std`).
:func:`naive_detect` reports every local maximum whose prominence above the higher of its two
bases exceeds ``k·hypot(σ_peak, σ_base)``. The threshold ``k`` is the one-sided Gaussian
quantile at a family-wise false-alarm rate ``α`` over the sweep's samples, times the scale
:func:`calibrate_noise_scale` measures on pure-noise light fields (the spread of the noise
z-scores, 1 when the Poisson model is exact).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks
from scipy.stats import norm

from .._validate import positive_int
from ..bundle import RayBundle
from ..limits import check_rays
from .io import LightField, as_bundle
from .refocus import Window, refocused_images

if TYPE_CHECKING:                               # records import this module's package
    from .finder.records import FocusCurve

#: Steps and pixels per side of the baseline (the issue's "plain 200-step sweep at 200² px").
NAIVE_STEPS = 200
NAIVE_PIXELS = 200


@dataclass(frozen=True)
class NaivePeak:
    """One detection of the naive sweep: distance (m, parabola vertex), significance (σ)."""

    distance: float
    significance: float


def naive_curve(lf: LightField | RayBundle, d_range: tuple[float, float], window: Window, *,
                n_steps: int = NAIVE_STEPS, n_pixels: int = NAIVE_PIXELS,
                measure: str = "laplacian", full_noise: bool = False,
                progress: Callable[[int, int], None] | None = None) -> FocusCurve:
    """Score every ray at ``n_steps`` equal steps over ``d_range`` (m), ``n_pixels`` px square.

    Returns a :class:`~paraxial.lightfield.finder.FocusCurve` of level ``"naive"``: the score
    and its Poisson σ. The σ (which costs several binning passes at 200² px) is computed only
    at the local maxima and their bases — all that :func:`naive_detect` reads — by refocusing
    those steps again, NaN elsewhere; ``full_noise`` computes it at every step. Its depth of
    field is the pixel over the robust r.m.s. angle (half the 15.9-84.1 % quantile span,
    pooled over both axes). ``progress(done, total)`` is called after each step.
    """
    from .finder.records import FocusCurve
    from .focus import FOCUS_NOISE, focus_measure

    fm, model = focus_measure(measure), FOCUS_NOISE.get(measure)
    b = as_bundle(lf)
    n_steps = positive_int("n_steps", n_steps)
    n_pixels = positive_int("n_pixels", n_pixels)
    check_rays(f"n_steps={n_steps} refocusing {len(b)} rays: rays binned", n_steps * len(b))
    ds = np.linspace(float(d_range[0]), float(d_range[1]), n_steps)
    score, noise = np.empty(n_steps), np.full(n_steps, np.nan)
    for i, d in enumerate(ds):
        (c,) = refocused_images(b, float(d), window, n_pixels)
        score[i] = fm(c)
        if model is not None and full_noise:
            noise[i] = model(c)
        if progress is not None:
            progress(i + 1, n_steps)
    if model is not None and not full_noise:
        for i in _peaks_and_bases(score):
            (c,) = refocused_images(b, float(ds[i]), window, n_pixels)
            noise[i] = model(c)
    stride = max(1, len(b) // 250_000)
    tx, ty = (a[::stride].astype(np.float64) for a in (b.theta_x, b.theta_y))
    q = np.percentile(np.concatenate([tx - np.median(tx), ty - np.median(ty)]), [15.87, 84.13])
    rms = float(q[1] - q[0]) / 2
    dof = window.pixel(n_pixels) / rms if rms > 0 else float("inf")
    return FocusCurve("naive", ds, score, noise, n_pixels, len(b), dof)


def _peaks_and_bases(score: NDArray) -> list[int]:
    """Indices of the local maxima of ``score`` and of their two bases."""
    peaks, props = find_peaks(score, prominence=0.0)
    return sorted({int(i) for i in np.concatenate([peaks, props["left_bases"],
                                                   props["right_bases"]])})


def peak_bases(score: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Local maxima of ``score``, the higher of the two bases :func:`scipy.signal.find_peaks`
    finds for each, and their prominences (indices, indices, score units)."""
    peaks, props = find_peaks(score, prominence=0.0)
    if peaks.size == 0:
        return peaks, peaks, np.zeros(0)
    lb, rb = props["left_bases"], props["right_bases"]
    return peaks, np.where(score[lb] >= score[rb], lb, rb), props["prominences"]


def peak_z(score: NDArray, noise: NDArray) -> tuple[NDArray, NDArray]:
    """Local maxima of ``score`` and their prominence over ``hypot(σ_peak, σ_base)``, the base
    being the higher of the two bases :func:`scipy.signal.find_peaks` finds (``noise`` is
    read at those indices only)."""
    peaks, base, prominences = peak_bases(score)
    if peaks.size == 0:
        return peaks, np.zeros(0)
    sd = np.hypot(noise[peaks], noise[base])
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(sd > 0, prominences / sd, np.inf)
    return peaks, z


def threshold(alpha: float, n_samples: int, scale: float = 1.0) -> float:
    """``scale·Φ⁻¹(1 − α/m)``: the one-sided Bonferroni threshold over ``m`` samples."""
    return scale * float(norm.isf(alpha / max(int(n_samples), 1)))


def naive_detect(curve: FocusCurve, k: float) -> list[NaivePeak]:
    """Peaks of ``curve`` more than ``k`` σ prominent, each placed at the vertex of the
    parabola through it and its two neighbours."""
    from .finder.detect import parabola_vertex  # the package imports this module

    peaks, z = peak_z(curve.score, curve.noise)
    return [NaivePeak(parabola_vertex(curve.distance, curve.score, int(p))[0], float(zi))
            for p, zi in zip(peaks, z, strict=True) if zi > k]


def calibrate_noise_scale(curves: Iterable[FocusCurve]) -> float:
    """Spread of the noise z-scores on pure-noise sweeps (made with ``full_noise``): the
    robust (MAD) standard deviation of ``score/σ`` over all their samples (1 when the Poisson
    model of σ is exact; a scale above 1 widens the threshold so the false-alarm rate still
    holds)."""
    z = np.concatenate([c.score / np.where(c.noise > 0, c.noise, np.inf) for c in curves])
    z = z[np.isfinite(z)]
    if z.size == 0:
        raise ValueError("curves must not be empty")
    return float(1.4826 * np.median(np.abs(z - np.median(z))))



def naive_sweep(lf: LightField | RayBundle, d_range: tuple[float, float], window: Window, *,
                n_steps: int = NAIVE_STEPS, n_pixels: int = NAIVE_PIXELS,
                measure: str = "laplacian", progress: bool = False) -> FocusCurve:
    """:func:`naive_curve` under the finder's older name (``progress`` accepted, unused)."""
    del progress
    return naive_curve(lf, d_range, window, n_steps=n_steps, n_pixels=n_pixels,
                       measure=measure)
