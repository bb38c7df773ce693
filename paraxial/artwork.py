"""Procedurally drawn cartoon pictures with alpha: the study's turkey and snow globe, and an "F".

Every picture is drawn here from geometric primitives (no downloads, no image files), as a
``(H, W, 4)`` float32 array in [0, 1]: linear RGB radiance and opacity, *straight* (not
premultiplied) colour, with ``RGB = 0`` and ``A = 0`` outside the object. Row 0 is the top
(+y), column 0 the left (−x), as seen from the lens — the :class:`paraxial.scene.Picture`
convention.

The drawings are deliberately

- recognisable (a roast turkey on a platter; a snow globe with a house, a pine tree, a
  snowman and snowflakes on a wooden base; a block letter "F"),
- asymmetric: none is invariant under a left–right flip, an up–down flip or a 180° turn, so
  an orientation error in an engine shows up,
- finely detailed (lines one to two texels wide, small snowflakes, paper frills, wood grain)
  so that defocus blur is visible, and
- antialiased: each primitive's coverage comes from its signed distance, ``clip(0.5 − d/px)``.

Drawing coordinates: ``x`` runs from 0 (left edge) to 1 (right edge) across the width,
``y`` from 0 (bottom) to ``H/W`` (top); all sizes are fractions of the width, so a drawing
looks the same at any resolution ``n`` (texels across).

Examples
--------
>>> from paraxial.artwork import turkey
>>> img = turkey(128)
>>> img.shape, img.dtype
((83, 128, 4), dtype('float32'))
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ._validate import positive_int

__all__ = ["MIN_TEXELS", "SNOW_GLOBE_ASPECT", "TURKEY_ASPECT", "check_texels", "glyph_f",
           "snow_globe", "turkey"]

TURKEY_ASPECT = 0.65
"""Height / width of :func:`turkey` (a wide platter)."""

SNOW_GLOBE_ASPECT = 1.15
"""Height / width of :func:`snow_globe` (sphere on a base)."""

MIN_TEXELS = 16
"""Fewest texels across that the drawings accept."""

Color = tuple[float, float, float]
#: A canvas window: (row slice, column slice), texel-centre x (1, w) and y (h, 1) in drawing units.
_Window = tuple[tuple[slice, slice], NDArray[np.float64], NDArray[np.float64]]


class _Canvas:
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


def _copy_of_cached(img: NDArray[np.float32]) -> NDArray[np.float32]:
    """A writable copy of a cached drawing (callers may modify what they get)."""
    return img.copy()


# ------------------------------------------------------------------------------------------
# the roast turkey
# ------------------------------------------------------------------------------------------
_BROWN = (0.70, 0.38, 0.12)
_DARK_BROWN = (0.32, 0.15, 0.05)
_GOLD = (0.92, 0.62, 0.25)
_CREAM = (1.0, 0.97, 0.90)


@lru_cache(maxsize=8)
def _turkey(n: int) -> NDArray[np.float32]:
    cv = _Canvas(n, TURKEY_ASPECT)
    lw = max(1.2 * cv.px, 0.006)  # outline width: at least ~one texel

    # platter: rim, well, decorative line, sheen
    cv.ellipse(0.5, 0.15, 0.49, 0.13, (0.45, 0.50, 0.60))
    cv.ellipse(0.5, 0.155, 0.475, 0.118, (0.86, 0.89, 0.94))
    cv.ellipse(0.5, 0.16, 0.41, 0.088, (0.95, 0.96, 0.98))
    _ellipse_line(cv, 0.5, 0.158, 0.445, 0.103, lw * 0.8, (0.20, 0.35, 0.75))
    cv.polyline(_arc(0.5, 0.16, 0.40, 0.08, 3.6, 4.4), lw, (1.0, 1.0, 1.0))

    # garnish on the platter (left: parsley + cranberries; right: orange slices)
    rng = np.random.default_rng(7)
    for cx, cy in ((0.10, 0.17), (0.16, 0.10), (0.24, 0.07)):
        for _ in range(7):
            dx, dy = rng.normal(0, 0.018, 2)
            cv.circle(cx + dx, cy + dy, 0.017, (0.12, 0.50 + rng.uniform(-0.1, 0.1), 0.12))
        for _ in range(4):
            dx, dy = rng.normal(0, 0.02, 2)
            cv.line(cx, cy, cx + dx, cy + dy, lw * 0.7, (0.05, 0.30, 0.05))
    for cx, cy in ((0.13, 0.135), (0.19, 0.14), (0.205, 0.095), (0.30, 0.065), (0.085, 0.12)):
        cv.circle(cx, cy, 0.012, (0.80, 0.05, 0.12))
        cv.circle(cx - 0.004, cy + 0.004, 0.003, (1.0, 0.6, 0.6))
    for cx, cy, r in ((0.80, 0.085, 0.032), (0.87, 0.125, 0.028)):
        cv.circle(cx, cy, r, (0.95, 0.55, 0.05))
        cv.circle(cx, cy, r * 0.82, (1.0, 0.80, 0.30))
        for k in range(8):
            t = k * np.pi / 4 + 0.2
            cv.line(cx, cy, cx + 0.8 * r * np.cos(t), cy + 0.8 * r * np.sin(t), lw * 0.6,
                    (0.98, 0.95, 0.85))

    # drumstick at the back (right, pointing up-right)
    _drumstick(cv, (0.63, 0.36), (0.77, 0.55), 0.050, lw)

    # body: dark outline, golden brown, a lighter glazed back, highlights
    cv.ellipse(0.47, 0.31, 0.335, 0.175, _DARK_BROWN)
    cv.ellipse(0.47, 0.31, 0.325, 0.165, _BROWN)
    cv.ellipse(0.44, 0.35, 0.27, 0.115, (0.80, 0.48, 0.17), angle=0.04)
    cv.ellipse(0.40, 0.39, 0.17, 0.055, _GOLD, angle=0.08)
    cv.polyline(_arc(0.40, 0.38, 0.15, 0.05, 1.9, 2.9), lw * 1.3, _CREAM, opacity=0.9)
    cv.polyline(_arc(0.30, 0.405, 0.03, 0.012, 0.5, 2.6), lw, _CREAM, opacity=0.8)
    # crisp skin creases
    for k, (cx, cy) in enumerate(((0.25, 0.27), (0.33, 0.22), (0.44, 0.20), (0.56, 0.22))):
        cv.polyline(_arc(cx, cy + 0.06, 0.06, 0.05, 3.7 + 0.1 * k, 4.9), lw * 0.8, _DARK_BROWN,
                    opacity=0.8)
    # wing folded on the near side, with feather-like ridges
    cv.ellipse(0.34, 0.28, 0.125, 0.062, _DARK_BROWN, angle=-0.25)
    cv.ellipse(0.34, 0.28, 0.115, 0.053, (0.62, 0.32, 0.10), angle=-0.25)
    for k in range(5):
        x0 = 0.26 + 0.035 * k
        cv.line(x0, 0.30 - 0.01 * k, x0 + 0.04, 0.26 - 0.012 * k, lw * 0.7, _DARK_BROWN)
    # the neck end on the left (a little tucked flap)
    cv.ellipse(0.155, 0.33, 0.035, 0.045, _DARK_BROWN, angle=0.3)
    cv.ellipse(0.158, 0.33, 0.027, 0.037, (0.78, 0.45, 0.16), angle=0.3)

    # drumstick in front (right, lower)
    _drumstick(cv, (0.70, 0.28), (0.88, 0.44), 0.060, lw)

    # steam rising on the left (partly transparent wisps)
    for k, x0 in enumerate((0.30, 0.39, 0.48)):
        pts = [(x0 + 0.015 * np.sin(6.0 * t + k), 0.50 + 0.12 * t) for t in np.linspace(0, 1, 24)]
        cv.polyline(pts, lw * 1.4, (0.95, 0.95, 0.97), opacity=0.55)
    return cv.rgba()


def _drumstick(cv: _Canvas, base: tuple[float, float], tip: tuple[float, float], r: float,
               lw: float) -> None:
    """A drumstick from ``base`` (on the body) to ``tip``, with a bone and a paper frill."""
    bx, by = base
    tx, ty = tip
    ang = np.arctan2(ty - by, tx - bx)
    ux, uy = np.cos(ang), np.sin(ang)
    length = float(np.hypot(tx - bx, ty - by))
    mx, my = bx + 0.45 * (tx - bx), by + 0.45 * (ty - by)
    # meaty thigh and a drumstick tapering toward the bone: outline, fill, highlight
    cv.ellipse(bx, by, 1.2 * r + lw, 0.95 * r + lw, _DARK_BROWN, angle=ang)
    cv.ellipse(mx, my, 0.55 * length + lw, 0.9 * r + lw, _DARK_BROWN, angle=ang)
    cv.ellipse(bx, by, 1.2 * r, 0.95 * r, _BROWN, angle=ang)
    cv.ellipse(mx, my, 0.55 * length, 0.9 * r, _BROWN, angle=ang)
    cv.ellipse(mx - 0.35 * r * uy, my + 0.35 * r * ux, 0.35 * length, 0.22 * r, _GOLD,
               angle=ang)
    # bone knuckle and frill
    ex, ey = tx + 0.5 * r * ux, ty + 0.5 * r * uy
    cv.line(tx - 0.3 * r * ux, ty - 0.3 * r * uy, ex, ey, 0.42 * r, _CREAM)
    fx, fy = ex + 0.25 * r * ux, ey + 0.25 * r * uy
    nx, ny = -uy, ux
    crown = []
    for k in range(15):
        s = -1.0 + 2.0 * k / 14
        depth = 0.75 * r if k % 2 == 0 else 0.45 * r
        crown.append((fx + s * 0.55 * r * nx + depth * ux, fy + s * 0.55 * r * ny + depth * uy))
    frill = [(fx - 0.55 * r * nx, fy - 0.55 * r * ny), *crown,
             (fx + 0.55 * r * nx, fy + 0.55 * r * ny)]
    cv.polygon(frill, (1.0, 1.0, 1.0))
    for k in range(1, 8):
        s = -1.0 + 2.0 * k / 8
        cv.line(fx + s * 0.5 * r * nx, fy + s * 0.5 * r * ny,
                fx + s * 0.5 * r * nx + 0.5 * r * ux, fy + s * 0.5 * r * ny + 0.5 * r * uy,
                lw * 0.6, (0.65, 0.65, 0.70))
    cv.line(fx - 0.55 * r * nx, fy - 0.55 * r * ny, fx + 0.55 * r * nx, fy + 0.55 * r * ny,
            lw, (0.85, 0.15, 0.15))


def _arc(cx: float, cy: float, rx: float, ry: float, t0: float, t1: float,
         n: int = 32) -> list[tuple[float, float]]:
    t = np.linspace(t0, t1, n)
    return list(zip((cx + rx * np.cos(t)).tolist(), (cy + ry * np.sin(t)).tolist(), strict=True))


def _ellipse_line(cv: _Canvas, cx: float, cy: float, rx: float, ry: float, width: float,
                  color: Color) -> None:
    cv.polyline(_arc(cx, cy, rx, ry, 0.0, 2 * np.pi, 96), width, color)


def turkey(n: int = 512) -> NDArray[np.float32]:
    """A cartoon roast turkey on a platter, with garnish and steam.

    The drumsticks with paper frills point up and to the right, parsley and cranberries lie
    on the left of the platter, orange slices on the right, steam rises on the upper left:
    no flip or half-turn maps the picture onto itself.

    Parameters
    ----------
    n : int
        Texels across (>= 16). The height is ``round(n · TURKEY_ASPECT)``.

    Returns
    -------
    ndarray, shape (round(0.65 n), n, 4), float32
        Straight RGBA in [0, 1]; alpha 1 on the turkey and platter, 0 outside (steam is
        partly transparent).
    """
    return _copy_of_cached(_turkey(check_texels("n", n)))


# ------------------------------------------------------------------------------------------
# the snow globe
# ------------------------------------------------------------------------------------------
@lru_cache(maxsize=8)
def _snow_globe(n: int) -> NDArray[np.float32]:
    cv = _Canvas(n, SNOW_GLOBE_ASPECT)
    lw = max(1.2 * cv.px, 0.006)
    cx, cy, rg = 0.5, 0.685, 0.45

    # wooden base: trapezoid, grain, gold band, a plaque on the left
    cv.polygon([(0.06, 0.02), (0.94, 0.02), (0.84, 0.27), (0.16, 0.27)], (0.25, 0.12, 0.04))
    cv.polygon([(0.075, 0.03), (0.925, 0.03), (0.83, 0.26), (0.17, 0.26)], (0.50, 0.27, 0.10))
    for k in range(7):
        y = 0.05 + 0.028 * k
        pts = [(x, y + 0.006 * np.sin(18 * x + k)) for x in np.linspace(0.12 + 0.012 * k,
                                                                      0.88 - 0.012 * k, 40)]
        cv.polyline(pts, lw * 0.6, (0.36, 0.18, 0.06), opacity=0.9)
    cv.polygon([(0.14, 0.19), (0.86, 0.19), (0.845, 0.225), (0.155, 0.225)], (0.92, 0.76, 0.22))
    cv.line(0.15, 0.207, 0.85, 0.207, lw * 0.6, (1.0, 0.95, 0.6))
    cv.rect(0.20, 0.075, 0.42, 0.155, (0.85, 0.70, 0.25))
    cv.rect(0.21, 0.085, 0.41, 0.145, (0.96, 0.88, 0.55))
    for k, length in enumerate((0.16, 0.11, 0.14)):
        cv.line(0.23, 0.128 - 0.018 * k, 0.23 + length, 0.128 - 0.018 * k, lw * 0.7,
                (0.35, 0.22, 0.05))

    # the glass sphere: everything inside is clipped to it
    cv.circle(cx, cy, rg, (0.55, 0.65, 0.78))  # rim colour under everything
    clip = cv.coverage_disk(cx, cy, rg - 1.5 * lw)
    cv.set_clip(clip)
    # sky: vertical gradient made of bands
    n_bands = 24
    for k in range(n_bands):
        t = k / (n_bands - 1)
        col = (0.10 + 0.45 * t, 0.18 + 0.50 * t, 0.45 + 0.45 * t)
        y_top = cy + rg - 2 * rg * k / n_bands
        cv.rect(cx - rg, y_top - 2 * rg / n_bands - cv.px, cx + rg, y_top, col)
    # snowy ground with a drift higher on the right
    cv.ellipse(0.62, 0.30, 0.55, 0.12, (0.88, 0.92, 1.0), angle=0.12)
    cv.ellipse(0.35, 0.32, 0.40, 0.07, (0.97, 0.98, 1.0))
    # house on the left: walls, roof, snow on the roof, chimney, door, windows
    cv.rect(0.18, 0.36, 0.42, 0.53, (0.72, 0.16, 0.12))
    for k in range(4):
        cv.line(0.18, 0.395 + 0.035 * k, 0.42, 0.395 + 0.035 * k, lw * 0.5, (0.5, 0.1, 0.08))
    cv.rect(0.355, 0.55, 0.39, 0.64, (0.45, 0.20, 0.15))  # chimney (right side of roof)
    cv.rect(0.35, 0.63, 0.395, 0.65, (0.97, 0.98, 1.0))
    cv.polygon([(0.15, 0.52), (0.45, 0.52), (0.30, 0.65)], (0.30, 0.15, 0.10))
    cv.polygon([(0.15, 0.52), (0.30, 0.65), (0.45, 0.52), (0.42, 0.53), (0.30, 0.625),
                (0.18, 0.53)], (0.98, 0.99, 1.0))
    cv.rect(0.21, 0.36, 0.26, 0.45, (0.35, 0.18, 0.08))  # door, left of centre
    cv.circle(0.252, 0.405, 0.004, (0.95, 0.8, 0.2))
    for wx in (0.29, 0.355):
        cv.rect(wx, 0.42, wx + 0.045, 0.48, (1.0, 0.86, 0.35))
        cv.line(wx + 0.0225, 0.42, wx + 0.0225, 0.48, lw * 0.6, (0.35, 0.18, 0.08))
        cv.line(wx, 0.45, wx + 0.045, 0.45, lw * 0.6, (0.35, 0.18, 0.08))
    # smoke from the chimney, drifting to the right
    smoke = [(0.375 + 0.10 * t + 0.012 * np.sin(14 * t), 0.66 + 0.13 * t)
             for t in np.linspace(0, 1, 30)]
    cv.polyline(smoke, lw * 1.6, (0.85, 0.87, 0.92), opacity=0.8)
    # pine tree on the right, with snow tips and a star
    cv.rect(0.685, 0.33, 0.715, 0.39, (0.40, 0.22, 0.08))
    for k, (y0, half, hgt) in enumerate(((0.38, 0.13, 0.17), (0.49, 0.105, 0.15),
                                        (0.59, 0.08, 0.14))):
        cv.polygon([(0.70 - half, y0), (0.70 + half, y0), (0.70, y0 + hgt)],
                   (0.05, 0.38 - 0.04 * k, 0.15))
        cv.polyline([(0.70 - half, y0), (0.70 - half * 0.5, y0 + 0.012),
                     (0.70, y0 - 0.004), (0.70 + half * 0.5, y0 + 0.012), (0.70 + half, y0)],
                    lw * 1.2, (0.97, 0.98, 1.0))
    for bx, by, col in ((0.66, 0.43, (0.9, 0.1, 0.1)), (0.75, 0.45, (0.2, 0.4, 0.95)),
                        (0.69, 0.53, (0.95, 0.8, 0.1)), (0.73, 0.62, (0.9, 0.1, 0.1))):
        cv.circle(bx, by, 0.009, col)
    _star(cv, 0.70, 0.745, 0.03, (1.0, 0.85, 0.1))
    # snowman in front, between house and tree
    cv.circle(0.53, 0.345, 0.045, (1.0, 1.0, 1.0))
    cv.circle(0.53, 0.415, 0.032, (1.0, 1.0, 1.0))
    cv.ring(0.53, 0.345, 0.045, lw * 0.5, (0.7, 0.75, 0.85))
    cv.ring(0.53, 0.415, 0.032, lw * 0.5, (0.7, 0.75, 0.85))
    cv.rect(0.51, 0.44, 0.55, 0.448, (0.1, 0.1, 0.1))
    cv.rect(0.517, 0.448, 0.543, 0.475, (0.1, 0.1, 0.1))
    cv.polygon([(0.532, 0.415), (0.565, 0.408), (0.532, 0.405)], (1.0, 0.5, 0.05))  # carrot
    cv.circle(0.52, 0.425, 0.004, (0.05, 0.05, 0.05))
    cv.circle(0.538, 0.425, 0.004, (0.05, 0.05, 0.05))
    cv.line(0.50, 0.42, 0.46, 0.45, lw * 0.8, (0.35, 0.2, 0.08))  # stick arm on the left
    cv.line(0.512, 0.395, 0.548, 0.392, lw * 1.2, (0.85, 0.1, 0.1))  # scarf
    # snowflakes: a fixed, irregular scatter inside the sphere
    rng = np.random.default_rng(11)
    placed = 0
    while placed < 34:
        r = rng.uniform(0.05, 0.40)
        t = rng.uniform(0, 2 * np.pi)
        x, y = cx + r * np.cos(t), cy + r * np.sin(t)
        if y < 0.36 or (0.14 < x < 0.46 and y < 0.67) or (0.56 < x < 0.84 and y < 0.78):
            continue
        size = rng.uniform(0.012, 0.034)
        cv.snowflake(x, y, size, (1.0, 1.0, 1.0), angle=rng.uniform(0, np.pi / 3),
                     branches=size > 0.02)
        placed += 1
    for _ in range(60):
        r = rng.uniform(0.0, 0.42)
        t = rng.uniform(0, 2 * np.pi)
        cv.circle(cx + r * np.cos(t), cy + r * np.sin(t), rng.uniform(0.002, 0.005),
                  (1.0, 1.0, 1.0), opacity=0.9)
    # glass highlights on the upper left
    cv.polyline(_arc(cx, cy, rg * 0.86, rg * 0.86, 1.95, 2.75), 0.025, (1.0, 1.0, 1.0),
                opacity=0.55)
    cv.circle(cx - 0.25, cy + 0.23, 0.018, (1.0, 1.0, 1.0), opacity=0.7)
    cv.set_clip(None)
    cv.ring(cx, cy, rg - lw, lw * 1.2, (0.85, 0.90, 0.97))
    return cv.rgba()


def _star(cv: _Canvas, cx: float, cy: float, r: float, color: Color) -> None:
    pts = []
    for k in range(10):
        t = np.pi / 2 + k * np.pi / 5
        rr = r if k % 2 == 0 else 0.42 * r
        pts.append((cx + rr * np.cos(t), cy + rr * np.sin(t)))
    cv.polygon(pts, color)


def snow_globe(n: int = 512) -> NDArray[np.float32]:
    """A cartoon snow globe: a glass sphere on a wooden base, with a scene inside.

    Inside the sphere: a red house with a smoking chimney on the left, a decorated pine tree
    on the right, a snowman between them, snowflakes (thin six-armed stars) and snow specks
    against a blue sky, and a glass highlight on the upper left. The base carries a gold
    band and a plaque on the left. No flip or half-turn maps the picture onto itself.

    Parameters
    ----------
    n : int
        Texels across (>= 16). The height is ``round(n · SNOW_GLOBE_ASPECT)``.

    Returns
    -------
    ndarray, shape (round(1.15 n), n, 4), float32
        Straight RGBA in [0, 1]; alpha 1 on the sphere and base, 0 outside.
    """
    return _copy_of_cached(_snow_globe(check_texels("n", n)))


# ------------------------------------------------------------------------------------------
# the orientation glyph
# ------------------------------------------------------------------------------------------
@lru_cache(maxsize=8)
def _glyph_f(n: int) -> NDArray[np.float32]:
    cv = _Canvas(n, 1.0)
    white = (1.0, 1.0, 1.0)
    # one polygon (no seams): stem on the left, long top arm, shorter middle arm
    cv.polygon([(0.22, 0.10), (0.40, 0.10), (0.40, 0.44), (0.66, 0.44), (0.66, 0.58),
                (0.40, 0.58), (0.40, 0.74), (0.82, 0.74), (0.82, 0.90), (0.22, 0.90)], white)
    return cv.rgba()


def glyph_f(n: int = 64) -> NDArray[np.float32]:
    """A white block letter "F" on a transparent square, for orientation tests.

    The stem is on the left, the long arm at the top, a shorter arm in the middle: the glyph
    differs from its left–right mirror, its up–down mirror and its 180° turn.

    Parameters
    ----------
    n : int
        Texels across (>= 16); the picture is square.

    Returns
    -------
    ndarray, shape (n, n, 4), float32
        White (RGB = 1) with alpha 1 on the letter, 0 elsewhere (antialiased edges).
    """
    return _copy_of_cached(_glyph_f(check_texels("n", n)))
