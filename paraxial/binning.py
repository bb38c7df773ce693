"""Fast binning of ray positions onto a square pixel grid: one index pass, one bincount a channel.

Image orientation (DESIGN.md): row 0 is +y (top), column 0 is −x (left), as seen from the
+z side. The grid covers ``|x| <= width/2`` and ``|y| <= width/2``; both edges are inclusive,
and a ray at exactly ``+width/2`` in x (or ``-width/2`` in y) falls into the last
column (row), so every ray on the sensor lands in exactly one pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import positive_int, positive_scalar


@dataclass(frozen=True)
class PixelIndex:
    """Flat pixel index of every ray that fell on the grid.

    Attributes
    ----------
    flat : ndarray of intp
        ``row * n_pixels + col`` for each kept ray.
    keep : ndarray of bool or None
        Which input rays were kept (``None``: all of them).
    n_pixels : int
        Pixels per side.
    """

    flat: NDArray[np.intp]
    keep: NDArray[np.bool_] | None
    n_pixels: int

    @property
    def n_kept(self) -> int:
        """Number of rays that landed on the grid."""
        return int(self.flat.size)

    def accumulate(self, weights: ArrayLike | None = None) -> NDArray[np.float64]:
        """Sum ``weights`` (one per *input* ray; ``None`` counts rays) into an ``(n, n)`` image."""
        n = self.n_pixels
        if weights is not None:
            w = np.asarray(weights)
            if self.keep is not None:
                w = w[self.keep]
            img = np.bincount(self.flat, weights=w, minlength=n * n)
        else:
            img = np.bincount(self.flat, minlength=n * n).astype(np.float64)
        return img.reshape(n, n)


def pixel_index(x: ArrayLike, y: ArrayLike, width: float, n_pixels: int) -> PixelIndex:
    """Compute each ray's pixel on a ``n_pixels × n_pixels`` grid of side ``width`` (m).

    Parameters
    ----------
    x, y : array_like, shape (N,)
        Ray positions (m) at the grid plane; float32 stays float32 during the index pass.
    width : float
        Side length of the square grid (m), centred on the axis.
    n_pixels : int
        Pixels per side.

    Returns
    -------
    PixelIndex
    """
    width = positive_scalar("width", width)
    n = positive_int("n_pixels", n_pixels)
    x = np.asarray(x)
    y = np.asarray(y)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of equal length, got {x.shape} and {y.shape}")
    ftype = np.float32 if (x.dtype == np.float32 and y.dtype == np.float32) else np.float64
    x = x.astype(ftype, copy=False)
    y = y.astype(ftype, copy=False)
    half, scale = ftype(width / 2), ftype(n / width)
    col = (x + half) * scale          # in [0, n] on the grid
    row = (half - y) * scale
    keep = (col >= 0) & (col <= n) & (row >= 0) & (row <= n)
    all_in = bool(keep.all())
    if not all_in:
        col, row = col[keep], row[keep]
    ci = np.minimum(col.astype(np.intp), n - 1)
    ri = np.minimum(row.astype(np.intp), n - 1)
    ri *= n
    ri += ci
    return PixelIndex(flat=ri, keep=None if all_in else keep, n_pixels=n)


def pixel_edges(width: float, n_pixels: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Pixel edges (m): ``x_edges`` rise left to right, ``y_edges`` fall top to bottom."""
    width = positive_scalar("width", width)
    n = positive_int("n_pixels", n_pixels)
    xe = np.linspace(-width / 2, width / 2, n + 1)
    return xe, xe[::-1].copy()
