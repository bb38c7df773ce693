"""Refocusing a light field: free-space propagation by ``d`` and binning on a fixed window.

``x' = x + d·θx`` and ``y' = y + d·θy`` (the free-space ABCD matrix), then one pixel-index
pass and one ``bincount`` per channel (:mod:`paraxial.binning`). A positive ``d`` looks
beyond the recording plane, a negative ``d`` back toward the source: a picture that lay a
distance ``D`` *before* the recording plane comes into focus at ``d = −D``.

Image orientation as everywhere (DESIGN.md): row 0 is +y, column 0 is −x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._validate import finite_scalar, positive_int, positive_scalar
from ..binning import PixelIndex, pixel_index
from ..bundle import RayBundle
from .io import LightField, as_bundle


@dataclass(frozen=True)
class Window:
    """A square refocus window: centre ``(center_x, center_y)`` and side ``width`` (m)."""

    center_x: float
    center_y: float
    width: float

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` in metres (matplotlib ``imshow`` order)."""
        h = self.width / 2
        return (self.center_x - h, self.center_x + h, self.center_y - h, self.center_y + h)

    def pixel(self, n_pixels: int) -> float:
        """Pixel pitch (m) for ``n_pixels`` per side."""
        return self.width / n_pixels


def refocused_index(rays: RayBundle, d: float, window: Window, n_pixels: int) -> PixelIndex:
    """Pixel index of every ray after propagating by ``d`` (m): the shared cheap pass.

    Works in the rays' own dtype (float32 for light fields); allocates two temporaries.
    """
    dt = rays.x.dtype.type
    xd = rays.theta_x * dt(d)
    xd += rays.x
    yd = rays.theta_y * dt(d)
    yd += rays.y
    if window.center_x:
        xd -= dt(window.center_x)
    if window.center_y:
        yd -= dt(window.center_y)
    return pixel_index(xd, yd, window.width, n_pixels)


def refocus(lf: LightField | RayBundle, d: float, width: float, n_pixels: int, *,
            color: bool = True, center: tuple[float, float] = (0.0, 0.0)) -> NDArray[np.float32]:
    """Image of the light field refocused at distance ``d``.

    Parameters
    ----------
    lf : LightField or RayBundle
        The rays at the recording plane.
    d : float
        Refocus distance (m), either sign.
    width : float
        Side of the square window (m).
    n_pixels : int
        Pixels per side.
    color : bool
        ``True``: ``(n, n, 3)`` linear RGB sums (grey rays give three equal channels);
        ``False``: ``(n, n)`` ray counts (one bincount).
    center : (float, float)
        Window centre (m).

    Returns
    -------
    ndarray of float32, shape (n, n, 3) or (n, n)
        Linear sums per pixel (no display scaling).

    Examples
    --------
    >>> lf = LightField.from_arrays([0.0, 1e-3], [0.0, 0.0], [0.0, -0.01], [0.0, 0.0])
    >>> refocus(lf, 0.1, 4e-3, 4, color=False)   # both rays meet at x = 0 after 0.1 m
    array([[0., 0., 0., 0.],
           [0., 0., 0., 0.],
           [0., 0., 2., 0.],
           [0., 0., 0., 0.]], dtype=float32)
    """
    b = as_bundle(lf)
    d = finite_scalar("d", d)
    width = positive_scalar("width", width)
    n = positive_int("n_pixels", n_pixels)
    cx = finite_scalar("center[0]", center[0])
    cy = finite_scalar("center[1]", center[1])
    idx = refocused_index(b, d, Window(cx, cy, width), n)
    if not color:
        return idx.accumulate().astype(np.float32)
    if b.color is None:
        g = idx.accumulate().astype(np.float32)
        return np.repeat(g[:, :, None], 3, axis=2)
    out = np.empty((n, n, 3), dtype=np.float32)
    for k in range(3):
        out[:, :, k] = idx.accumulate(b.color[k])
    return out
