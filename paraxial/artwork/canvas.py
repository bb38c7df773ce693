"""The drawing primitives shared by the test pictures: an antialiased RGBA canvas and helpers.

Coordinates and the coverage rule are described in :mod:`paraxial.artwork`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import positive_int

MIN_TEXELS = 16
"""Fewest texels across that the drawings accept."""

Color = tuple[float, float, float]
#: A canvas window: (row slice, column slice), texel-centre x (1, w) and y (h, 1) in drawing units.
_Window = tuple[tuple[slice, slice], NDArray[np.float64], NDArray[np.float64]]


class Canvas:
    """An RGBA raster with 'over' compositing of antialiased primitives.

    Colour is accumulated premultiplied; :meth:`rgba` returns straight colour.
    """

    def __init__(self, n: int, aspect: float) -> None:
        self.w = n
        self.h = max(1, round(n * aspect))
        self.px = 1.0 / n
        self.top = self.h / n
        self.prem = np.zeros((self.h, self.w, 3), dtype=np.float64)
        self.alpha = np.zeros((self.h, self.w), dtype=np.float64)
        self._clip: NDArray[np.float64] | None = None

    # --- coordinates -------------------------------------------------------------------
    def _window(self, x0: float, x1: float, y0: float, y1: float) -> _Window | None:
        """Pixel index window covering the box (with a one-texel margin) and its centres."""
        pad = 2.0 * self.px
        j0 = max(0, int(np.floor((x0 - pad) * self.w)))
        j1 = min(self.w, int(np.ceil((x1 + pad) * self.w)))
        i0 = max(0, int(np.floor((self.top - y1 - pad) * self.w)))
        i1 = min(self.h, int(np.ceil((self.top - y0 + pad) * self.w)))
        if j0 >= j1 or i0 >= i1:
            return None
        xs = (np.arange(j0, j1) + 0.5) * self.px
        ys = self.top - (np.arange(i0, i1) + 0.5) * self.px
        return (slice(i0, i1), slice(j0, j1)), xs[None, :], ys[:, None]

    def _cover(self, d: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip(0.5 - d / self.px, 0.0, 1.0)

    # --- compositing -------------------------------------------------------------------
    def _paint(self, win: _Window, cov: NDArray[np.float64], color: Color,
               opacity: float) -> None:
        sl = win[0]
        a = cov * opacity
        if self._clip is not None:
            a = a * self._clip[sl]
        c = np.asarray(color, dtype=np.float64)
        self.prem[sl] = self.prem[sl] * (1.0 - a[..., None]) + c * a[..., None]
        self.alpha[sl] = self.alpha[sl] * (1.0 - a) + a

    def set_clip(self, cov: NDArray[np.float64] | None) -> None:
        """Restrict painting to ``cov`` (full-canvas coverage) or lift the restriction."""
        self._clip = cov

    def coverage_disk(self, cx: float, cy: float, r: float) -> NDArray[np.float64]:
        """Full-canvas coverage of a disk (for clipping)."""
        xs = (np.arange(self.w) + 0.5) * self.px
        ys = self.top - (np.arange(self.h) + 0.5) * self.px
        d = np.hypot(xs[None, :] - cx, ys[:, None] - cy) - r
        return self._cover(d)

    # --- primitives --------------------------------------------------------------------
    def ellipse(self, cx: float, cy: float, rx: float, ry: float, color: Color, *,
                angle: float = 0.0, opacity: float = 1.0) -> None:
        """Filled ellipse with semi-axes ``rx``, ``ry`` turned by ``angle`` (rad)."""
        r = max(rx, ry)
        win = self._window(cx - r, cx + r, cy - r, cy + r)
        if win is None:
            return
        _, xs, ys = win
        c, s = np.cos(angle), np.sin(angle)
        u = (xs - cx) * c + (ys - cy) * s
        v = -(xs - cx) * s + (ys - cy) * c
        k = np.hypot(u / rx, v / ry)
        # first-order distance to the ellipse: (k - 1) / |grad k|
        gx = u / rx**2
        gy = v / ry**2
        g = np.hypot(gx, gy)
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(k > 1e-9, (k - 1.0) * k / np.maximum(g, 1e-12), -min(rx, ry))
        self._paint(win, self._cover(d), color, opacity)

    def circle(self, cx: float, cy: float, r: float, color: Color, *,
               opacity: float = 1.0) -> None:
        """Filled disk."""
        win = self._window(cx - r, cx + r, cy - r, cy + r)
        if win is None:
            return
        _, xs, ys = win
        self._paint(win, self._cover(np.hypot(xs - cx, ys - cy) - r), color, opacity)

    def ring(self, cx: float, cy: float, r: float, width: float, color: Color, *,
             opacity: float = 1.0) -> None:
        """A circle drawn as a line of the given width."""
        win = self._window(cx - r - width, cx + r + width, cy - r - width, cy + r + width)
        if win is None:
            return
        _, xs, ys = win
        d = np.abs(np.hypot(xs - cx, ys - cy) - r) - width / 2
        self._paint(win, self._cover(d), color, opacity)

    def polyline(self, pts: Sequence[tuple[float, float]], width: float, color: Color, *,
                 opacity: float = 1.0) -> None:
        """Connected line segments with round caps, ``width`` across."""
        p = np.asarray(pts, dtype=np.float64)
        hw = width / 2
        win = self._window(p[:, 0].min() - hw, p[:, 0].max() + hw,
                           p[:, 1].min() - hw, p[:, 1].max() + hw)
        if win is None:
            return
        _, xs, ys = win
        d = np.full(np.broadcast_shapes(xs.shape, ys.shape), np.inf)
        for (ax, ay), (bx, by) in itertools.pairwise(p):
            d = np.minimum(d, _segment_distance(xs, ys, ax, ay, bx, by))
        self._paint(win, self._cover(d - hw), color, opacity)

    def line(self, x0: float, y0: float, x1: float, y1: float, width: float, color: Color, *,
             opacity: float = 1.0) -> None:
        """One segment with round caps."""
        self.polyline([(x0, y0), (x1, y1)], width, color, opacity=opacity)

    def polygon(self, pts: Sequence[tuple[float, float]], color: Color, *,
                opacity: float = 1.0) -> None:
        """Filled simple polygon (even–odd rule)."""
        p = np.asarray(pts, dtype=np.float64)
        win = self._window(p[:, 0].min(), p[:, 0].max(), p[:, 1].min(), p[:, 1].max())
        if win is None:
            return
        _, xs, ys = win
        shape = np.broadcast_shapes(xs.shape, ys.shape)
        d = np.full(shape, np.inf)
        inside = np.zeros(shape, dtype=bool)
        q = np.roll(p, -1, axis=0)
        for (ax, ay), (bx, by) in zip(p, q, strict=True):
            d = np.minimum(d, _segment_distance(xs, ys, ax, ay, bx, by))
            if ay != by:
                crosses = (ay > ys) != (by > ys)
                xint = ax + (ys - ay) * (bx - ax) / (by - ay)
                inside ^= crosses & (xs < xint)
        self._paint(win, self._cover(np.where(inside, -d, d)), color, opacity)

    def rect(self, x0: float, y0: float, x1: float, y1: float, color: Color, *,
             opacity: float = 1.0) -> None:
        """Axis-aligned filled rectangle."""
        self.polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], color, opacity=opacity)

    def snowflake(self, cx: float, cy: float, r: float, color: Color, *, angle: float = 0.0,
                  width: float | None = None, branches: bool = True) -> None:
        """A six-armed snowflake of radius ``r``; larger ones get side branches."""
        w = width if width is not None else max(self.px * 1.1, r * 0.14)
        for k in range(6):
            t = angle + k * np.pi / 3
            ex, ey = cx + r * np.cos(t), cy + r * np.sin(t)
            self.line(cx, cy, ex, ey, w, color)
            if branches:
                for frac in (0.5, 0.75):
                    bx, by = cx + frac * r * np.cos(t), cy + frac * r * np.sin(t)
                    lb = r * (0.32 if frac == 0.5 else 0.22)
                    for sgn in (1.0, -1.0):
                        tb = t + sgn * np.pi / 4
                        self.line(bx, by, bx + lb * np.cos(tb), by + lb * np.sin(tb), w, color)

    def rgba(self) -> NDArray[np.float32]:
        """Straight-colour RGBA, zero colour where fully transparent."""
        out = np.zeros((self.h, self.w, 4), dtype=np.float32)
        a = np.clip(self.alpha, 0.0, 1.0)
        has = a > 1e-6
        rgb = np.zeros_like(self.prem)
        rgb[has] = self.prem[has] / a[has, None]
        out[..., :3] = np.clip(rgb, 0.0, 1.0)
        out[..., 3] = np.where(a > 1e-4, a, 0.0)
        out[out[..., 3] == 0.0, :3] = 0.0
        return out


def _segment_distance(xs: NDArray[np.float64], ys: NDArray[np.float64], ax: float, ay: float,
                      bx: float, by: float) -> NDArray[np.float64]:
    """Distance from points (xs, ys) to the segment a–b."""
    dx, dy = bx - ax, by - ay
    ll = dx * dx + dy * dy
    if ll == 0.0:
        return np.hypot(xs - ax, ys - ay)
    t = np.clip(((xs - ax) * dx + (ys - ay) * dy) / ll, 0.0, 1.0)
    return np.hypot(xs - (ax + t * dx), ys - (ay + t * dy))


def check_texels(name: str, n: object) -> int:
    """Return ``n`` as an int >= :data:`MIN_TEXELS`, or raise naming the parameter ``name``."""
    n = positive_int(name, n)
    if n < MIN_TEXELS:
        raise ValueError(f"{name} must be >= {MIN_TEXELS} texels to draw the picture, got {n}")
    return n


def copy_of_cached(img: NDArray[np.float32]) -> NDArray[np.float32]:
    """A writable copy of a cached drawing (callers may modify what they get)."""
    return img.copy()


def arc(cx: float, cy: float, rx: float, ry: float, t0: float, t1: float,
        n: int = 32) -> list[tuple[float, float]]:
    """``n`` points of the elliptical arc about (cx, cy) from angle ``t0`` to ``t1`` (rad)."""
    t = np.linspace(t0, t1, n)
    return list(zip((cx + rx * np.cos(t)).tolist(), (cy + ry * np.sin(t)).tolist(), strict=True))


__all__ = ["MIN_TEXELS", "Canvas", "Color", "arc", "check_texels", "copy_of_cached"]
