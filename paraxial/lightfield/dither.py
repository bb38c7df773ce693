"""Dithered binning: one refocus pass, four pixel grids offset by half a pixel.

A focus score computed on one pixel grid carries two kinds of noise: the shot noise of the
rays, and which pixel each ray happens to fall in. The second changes completely when the
grid moves by half a pixel, while a picture's texture does not, so the mean score of the four
grids offset by ``(0 or ½, 0 or ½)`` pixel holds the same signal with less noise, from the
same rays.

The four grids cost one binning pass: the rays are binned once on a grid of half-pixel cells
(one cell more on each side), and each grid's pixels are sums of 2×2 cells
(:func:`dithered_images`).

How much noise the mean keeps follows from the stencil (:func:`noise_correlation`). For the
shot-noise corrected Laplacian energy of :mod:`paraxial.lightfield.focus` the variance has
two parts. The noise×noise part of two grids half a pixel apart along one axis correlates by
0.204, and along the diagonal by 0.034. The mean of the four grids therefore keeps
:data:`NOISE_NOISE_FACTOR` = 0.361 of that part's variance: its σ is 0.60 of one grid's, as
measured on pure-noise family fields (0.596 and 0.612; ``docs/lightfield_search.md``). The
signal×noise part depends on the picture, and near a bright picture it correlated by about
0.5 between grids. :func:`mean_score_sd` keeps all of it, which is the bound a correlation of
1 gives.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..bundle import RayBundle
from ..limits import REFOCUS_BYTES_PER_PIXEL, Limits, check_memory
from .refocus import Window, refocused_images

#: Offsets of the four grids, in half pixels (rows, columns).
OFFSETS: tuple[tuple[int, int], ...] = ((0, 0), (0, 1), (1, 0), (1, 1))

#: The 5-point Laplacian of :mod:`paraxial.lightfield.focus`.
_STENCIL = np.array([[0.0, -1.0, 0.0], [-1.0, 4.0, -1.0], [0.0, -1.0, 0.0]])


def check_dithered(n_pixels: int, limits: Limits | None = None) -> None:
    """Refuse ``n_pixels`` whose dithered binning (:func:`dithered_images`) is past the memory
    budget: it holds ``(2·n_pixels + 2)``² half-pixel cells and two box-sum arrays of that
    size (float64), about 7 times the budget of one plain ``n_pixels``² refocus. The message
    names ``n_pixels``, the caller's parameter, not the cell count."""
    cells = 2 * int(n_pixels) + 2
    check_memory(f"n_pixels={int(n_pixels)} (a dithered level bins {cells}² half-pixel cells)",
                 float(cells) ** 2 * (REFOCUS_BYTES_PER_PIXEL / 3 + 16), limits)


def dithered_images(rays: RayBundle, d: float, window: Window,
                    n_pixels: int) -> list[NDArray[np.float64]]:
    """Counts of ``rays`` refocused at ``d`` (m) on the four grids of :data:`OFFSETS`.

    Each is ``n_pixels``² px of ``window``'s pixel size. Grid ``(0, 0)`` is ``window``
    itself, and the others are shifted by half a pixel down the rows, along the columns, or
    both (rows run from +y to −y, columns from −x to +x, as in
    :func:`paraxial.binning.flat_index`). All four come from one binning pass on half-pixel
    cells.

    Returns
    -------
    list of ndarray, shape (n_pixels, n_pixels), float64
        In the order of :data:`OFFSETS`.
    """
    n = int(n_pixels)
    check_dithered(n)
    wide = Window(window.center_x, window.center_y, window.width * (n + 1) / n)
    (cells,) = refocused_images(rays, d, wide, 2 * n + 2)
    pairs = cells[:, :-1] + cells[:, 1:]
    boxes = pairs[:-1] + pairs[1:]            # every 2×2 sum of cells, at every cell offset
    return [np.ascontiguousarray(boxes[1 + oy:1 + oy + 2 * n:2, 1 + ox:1 + ox + 2 * n:2])
            for oy, ox in OFFSETS]


@functools.cache
def _cell_autocorrelation() -> NDArray[np.float64]:
    """Autocorrelation, on the half-pixel cell lattice, of the stencil as a function of
    where in a pixel a ray lands (each stencil weight spread over its pixel's 2×2 cells;
    computed once, read-only)."""
    k = np.kron(_STENCIL, np.ones((2, 2)))
    n = k.shape[0]
    out = np.zeros((2 * n - 1, 2 * n - 1))
    for dy, dx in itertools.product(range(-n + 1, n), repeat=2):
        a = k[max(0, dy):n + min(0, dy), max(0, dx):n + min(0, dx)]
        b = k[max(0, -dy):n + min(0, -dy), max(0, -dx):n + min(0, -dx)]
        out[dy + n - 1, dx + n - 1] = float(np.vdot(a, b))
    out.flags.writeable = False
    return out


def noise_correlation(shift: tuple[int, int]) -> float:
    """Correlation of the noise×noise part of the Laplacian energy between two grids
    ``shift`` half pixels apart (rows, columns), for Poisson rays of slowly varying density.

    The Laplacian responses of the two grids at pixel offset ``o`` covary in proportion to
    the cell autocorrelation ``C(2o + shift)``. The energy's noise×noise part is quadratic in
    them, so its covariance is ``2·Σ_o C(2o + shift)²`` against ``2·Σ_o C(2o)²`` on one grid.
    """
    c = _cell_autocorrelation()
    lag = np.arange(c.shape[0]) - c.shape[0] // 2

    def total(sy: int, sx: int) -> float:
        return float(np.sum(c[np.ix_(lag % 2 == sy % 2, lag % 2 == sx % 2)] ** 2))

    return total(*(int(s) for s in shift)) / total(0, 0)


def _mean_correlation(offsets: Sequence[tuple[int, int]]) -> float:
    pairs = [(a, b) for a in offsets for b in offsets]
    return float(np.mean([noise_correlation((abs(a[0] - b[0]), abs(a[1] - b[1])))
                          for a, b in pairs]))


#: Share of the noise×noise variance of one grid that the mean of the four grids keeps,
#: ``(1/16)·Σ_jk ρ_jk`` (from :func:`noise_correlation`; 0.361).
NOISE_NOISE_FACTOR: float = _mean_correlation(OFFSETS)


def mean_score_sd(noise_noise: Sequence[float], signal_noise: Sequence[float]) -> float:
    """σ of the mean score of the four grids, from each grid's two variance parts.

    Computed as ``sqrt(NOISE_NOISE_FACTOR·mean(noise_noise) + mean(signal_noise))``. The
    signal×noise part is kept whole, since a correlation of 1 between grids bounds it.
    """
    return float(np.sqrt(max(NOISE_NOISE_FACTOR * float(np.mean(noise_noise))
                             + float(np.mean(signal_noise)), 0.0)))
