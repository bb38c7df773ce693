"""One pass over the rays: the 4D ray histogram the model finder works on.

Every ray is propagated to the reference plane ``d*`` (where the rays are most compact,
:func:`~paraxial.lightfield.finder.ray_geometry`) and counted in a cell of
``(θx bin, θy bin, row, column)``: :data:`N_ANGLES` angle bins per axis over the central
angle span, and a spatial grid of :data:`N_PIXELS` pixels across the search window,
enlarged by :data:`MARGIN` so that blurred light stays on it (the spectra are periodic).
One unbuffered add (``np.add.at``) per sub-chunk; the rays are read once, whatever the
number of pictures. Every later step works on this array (``N_ANGLES² · M²`` cells, ~1.6 M
at the defaults).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from ... import limits
from ..._validate import finite_scalar, positive_int
from ...binning import flat_index
from ..refocus import Window
from ..source import RaySource

#: Pixels across the search window: the model's spatial resolution (its DoF is
#: ``window/N_PIXELS/θ_rms``). 64 keeps the stack of ~100 depths under a second on one core;
#: chosen on tuning seeds 1000-1049 against 48 (faint pictures lost) and 96 (3x slower).
N_PIXELS = 64
#: Angle bins per axis. A ray's angle is replaced by its bin centre when the histogram is
#: refocused, which blurs a picture ``|d − d*|`` away by ``|d − d*|·Δθ``; 16 keeps that
#: under ~5 px at the range's end (set a priori from the range's reach, 1.25 spans).
N_ANGLES = 16
#: The spatial grid is the window enlarged by this factor (as the separation's margin,
#: paraxial/lightfield/separate.py).
MARGIN = 1.25
#: Percent of the angles left out at each end per axis (the plan's trim): a few stray
#: angles would otherwise widen every bin.
ANGLE_TRIM = 0.5
#: Pixels binned per histogram pixel and axis. The views are counted this much finer and
#: their spectra cropped to the histogram's band, so that a view holds no aliased detail:
#: a view's fine texture shifted by a fraction of a pixel is then exactly a phase, as the
#: model's shifts assume. With plain pixels the aliased band (above 0.3 cycles/px) held
#: 20-70 % of the model's residual energy (seed 1005, fitted at the true depths); with 2 the
#: aliases reaching the band come from past 1.5 cycles/px, damped by the fine pixels to
#: below 0.3 in amplitude (set a priori from that bound).
OVERSAMPLE = 2
#: Rays binned per add (a bound on the temporaries, not a model constant).
SUB_CHUNK = 1 << 20


@dataclass(frozen=True)
class RayHistogram:
    """Rays counted over ``(θx bin, θy bin, row, column)`` at the reference plane.

    Attributes
    ----------
    counts : ndarray, shape (A, A, G, G)
        Ray counts (float64); rows run from +y down, as a refocus.
    theta_x, theta_y : ndarray, shape (A,)
        Centre angle (rad) of each bin.
    bin_width : (float, float)
        Angle bin widths (rad) in x and y.
    reference : float
        Reference plane ``d*`` (m) the positions were propagated to.
    window : Window
        The search window (m), ``N_PIXELS`` across; the grid is ``G`` pixels of the same pitch.
    n_pixels : int
        Pixels across ``window``.
    n_rays : int
        Rays read (on the grid or not).
    spectra : ndarray of complex, shape (A, A, G, G//2 + 1), optional
        Band-limited spectra of the views (counted :data:`OVERSAMPLE` times finer, cropped
        to the grid's band; single precision); ``None``: the ``rfft2`` of ``counts``.
    """

    counts: NDArray[np.float64]
    theta_x: NDArray[np.float64]
    theta_y: NDArray[np.float64]
    bin_width: tuple[float, float]
    reference: float
    window: Window
    n_pixels: int
    n_rays: int
    spectra: NDArray[np.complexfloating] | None = None

    @property
    def grid(self) -> int:
        """Pixels per side of the (enlarged) grid."""
        return int(self.counts.shape[-1])

    @property
    def pixel(self) -> float:
        """Pixel pitch (m)."""
        return self.window.pixel(self.n_pixels)

    @property
    def n_on_grid(self) -> float:
        """Rays counted on the grid."""
        return float(self.counts.sum())

    @property
    def angle_weights(self) -> NDArray[np.float64]:
        """Fraction of the counted rays in each angle bin, shape (A, A)."""
        w = self.counts.sum(axis=(2, 3))
        return w / max(float(w.sum()), 1.0)


def _edges(theta: NDArray, n: int) -> tuple[float, float]:
    lo, hi = np.percentile(theta, [ANGLE_TRIM, 100 - ANGLE_TRIM])
    if not hi > lo:
        raise ValueError("the rays have no angular spread on one axis; cannot refocus")
    return float(lo), float((hi - lo) / n)


#: Bytes charged against the memory budget per histogram cell (see build_histogram).
HISTOGRAM_BYTES_PER_CELL = 24


def _band(fine: NDArray[np.integer], g: int, max_count: float | None = None
          ) -> NDArray[np.complex64]:
    """The ``rfft2`` of each fine view, cropped to the frequencies of a ``g``-px grid (``g``
    odd, so no Nyquist bin is cut in two), its samples moved from the first fine pixel's
    centre of each histogram pixel to the pixel's own centre.

    The ``rfft2`` as its two passes, the columns' cropped before the rows' transform (which
    then runs on the kept columns only), by scipy.fft (several times numpy's on the
    non-contiguous views); each half of the rows shifted into its place in the output.

    The transforms run in single precision (10x faster here: the fine views are hundreds of
    MB at 32 angle bins). Their error, measured on Poisson views: at most 3e-8 of a view's
    largest coefficient (its ray count n), against a shot noise of √n at every frequency
    (tests/test_lightfield_model.py). The counts are integers, exact in float32 below
    2²⁴ a fine pixel, which a view of fewer rays always is; beyond it they go to float64.
    ``max_count``: a bound on every count if the caller has one (the ray count), else the
    counts' maximum is read.
    """
    gf = fine.shape[-1]
    h = g // 2
    top = float(fine.max(initial=0)) if max_count is None or max_count >= 2 ** 24 else max_count
    fine = fine.astype(np.float32 if top < 2.0 ** 24 else np.float64)
    spec = scipy.fft.fft(scipy.fft.rfft(fine, axis=-1)[..., :h + 1], axis=-2)
    k_row = np.fft.fftfreq(g, 1.0 / g)
    half = (gf // g - 1) / 2                       # fine pixels from first to centre
    shift = np.exp(2j * np.pi * half / gf * (k_row[:, None] + np.arange(h + 1)[None, :]))
    shift = shift.astype(spec.dtype)
    out = np.empty((*fine.shape[:-2], g, h + 1), dtype=spec.dtype)
    np.multiply(spec[..., :h + 1, :], shift[:h + 1], out=out[..., :h + 1, :])
    np.multiply(spec[..., -h:, :], shift[h + 1:], out=out[..., h + 1:, :])
    return out


def _coarsen(fine: NDArray[np.integer], ov: int) -> NDArray[np.integer]:
    """Each ``ov × ov`` block of fine pixels summed into one histogram pixel, as strided
    sums per axis (a reduction over ``(…, g, ov, g, ov)``'s axes 3 and 5 is ~7x slower
    here); the counts are integers, so the order of the sums changes nothing."""
    rows = fine[..., 0::ov, :].copy()
    for i in range(1, ov):
        rows += fine[..., i::ov, :]
    out = rows[..., 0::ov].copy()
    for j in range(1, ov):
        out += rows[..., j::ov]
    return out


def build_histogram(src: RaySource, reference: float, window: Window, *,
                    n_pixels: int = N_PIXELS, n_angles: int = N_ANGLES,
                    pilot: tuple[NDArray, NDArray] | None = None,
                    oversample: int = OVERSAMPLE) -> RayHistogram:
    """Count every ray of ``src`` once into a :class:`RayHistogram` at ``reference`` (m):
    :func:`build_histograms` with one plane."""
    return build_histograms(src, [reference], window, n_pixels=n_pixels, n_angles=n_angles,
                            pilot=pilot, oversample=oversample)[0]


def build_histograms(src: RaySource, references: Sequence[float], window: Window, *,
                     n_pixels: int = N_PIXELS, n_angles: int = N_ANGLES,
                     pilot: tuple[NDArray, NDArray] | None = None,
                     oversample: int = OVERSAMPLE) -> tuple[RayHistogram, ...]:
    """Count every ray of ``src`` into one :class:`RayHistogram` per reference plane, in
    one pass: the same angle bins and grid, the positions propagated to each plane.

    Parameters
    ----------
    src : RaySource
        In memory or streamed (chunks are read once, in order).
    references : sequence of float
        Planes (m) the positions are propagated to before binning (at least one).
    window : Window
        Search window (m).
    n_pixels, n_angles : int
        Pixels across the window; angle bins per axis.
    oversample : int
        Fine pixels per histogram pixel and axis the views are counted in
        (:data:`OVERSAMPLE`; 1: plain counts, no band-limited spectra).
    pilot : (theta_x, theta_y), optional
        Angles of a spread subset, for the angle bins' span (default: 250 k spread rays).
    """
    n = positive_int("n_pixels", n_pixels)
    a = positive_int("n_angles", n_angles)
    ov = positive_int("oversample", oversample)
    refs = [finite_scalar("references", r) for r in references]
    if not refs:
        raise ValueError("references must hold at least one plane, got none")
    # the enlarged grid, odd so that its band has no Nyquist bin (for any n_pixels)
    g = n + 2 * int(np.ceil(n * (MARGIN - 1) / 2))
    g += 1 - g % 2
    width = window.width * g / n
    gf = g * ov
    if pilot is None:
        p = src.spread(250_000)
        pilot = (p.theta_x, p.theta_y)
    (x0, dx), (y0, dy) = (_edges(np.asarray(t, dtype=np.float64), a) for t in pilot)
    cells = gf * gf
    # the integer counts (4 B a cell), their single-precision copy for the band's
    # transforms and the transforms' own outputs (about 8 B a cell), the band's spectra
    # (2 B a fine cell): charged 24 B a cell, as when the counts were float64
    limits.check_memory(f"the model finder's ray histograms ({len(refs)} planes, "
                        f"n_angles={a}: {a}² angle bins, n_pixels={n}: {g}² px with the "
                        f"margin, oversample={ov})",
                        HISTOGRAM_BYTES_PER_CELL * len(refs) * a * a * (cells + 1))
    # integer counts, 4 B a cell where no cell can overflow (fewer rays than 2³¹): half the
    # memory traffic of float64 in the adds, the coarsening and the band's cast
    dtype = np.int32 if len(src) < 2 ** 31 else np.int64
    counts = [np.zeros(a * a * (cells + 1), dtype=dtype) for _ in refs]
    one = np.ones(1, dtype=dtype)       # the adds' fast path: a value of the counts' own type
    # per axis: rays and their summed angle in each bin (the bins' centroids)
    moments = np.zeros((2, 2, a))
    for chunk in src.chunks(color=False):
        for s in range(0, len(chunk), SUB_CHUNK):
            x, y, tx, ty = (v[s:s + SUB_CHUNK] for v in
                            (chunk.x, chunk.y, chunk.theta_x, chunk.theta_y))
            dt = x.dtype.type
            ia = np.floor((tx - dt(x0)) / dt(dx))
            ib = np.floor((ty - dt(y0)) / dt(dy))
            out = (ia < 0) | (ia >= a) | (ib < 0) | (ib >= a)
            keep = ~out
            for k, (i, t) in enumerate(((ia, tx), (ib, ty))):
                ik = i[keep].astype(np.intp)
                moments[k, 0] += np.bincount(ik, minlength=a)
                moments[k, 1] += np.bincount(ik, weights=t[keep].astype(np.float64),
                                             minlength=a)
            ia[out] = 0
            ib[out] = 0
            view = (ia.astype(np.intp) * a + ib.astype(np.intp)) * (cells + 1)
            for ref, cnt in zip(refs, counts, strict=True):
                flat = flat_index(x + dt(ref) * tx - dt(window.center_x),
                                  y + dt(ref) * ty - dt(window.center_y), width, gf)
                flat[out] = cells                # beyond the binned angles: not counted
                flat += view
                # unbuffered adds into the counts: a bincount would allocate and add a
                # whole histogram (16·A² MB) per sub-chunk; the counts are integers, so
                # the order of the adds changes nothing
                np.add.at(cnt, flat, one)
    centres = np.arange(a) + 0.5
    # each bin stands for its rays' mean angle (the bin's centre where it holds none): a
    # peaked angle law fills its central bins unevenly
    cx, cy = (np.where(m[0] > 0, m[1] / np.maximum(m[0], 1.0), o + w * centres)
              for m, o, w in zip(moments, (x0, y0), (dx, dy), strict=True))
    hists = []
    for ref in refs:
        fine = counts.pop(0).reshape(a, a, cells + 1)[:, :, :cells].reshape(a, a, gf, gf)
        hist = _coarsen(fine, ov)
        spectra = _band(fine, g, len(src)) if ov > 1 else None
        del fine
        hists.append(RayHistogram(hist.astype(np.float64), cx, cy, (dx, dy), float(ref),
                                  window, n, len(src), spectra=spectra))
    return tuple(hists)
