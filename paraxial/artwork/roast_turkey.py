"""The roast turkey on a platter (:func:`turkey`), drawn on a :class:`~.canvas.Canvas`."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from .canvas import Canvas, Color, arc, check_texels, copy_of_cached

TURKEY_ASPECT = 0.65
"""Height / width of :func:`turkey` (a wide platter)."""

_BROWN = (0.70, 0.38, 0.12)
_DARK_BROWN = (0.32, 0.15, 0.05)
_GOLD = (0.92, 0.62, 0.25)
_CREAM = (1.0, 0.97, 0.90)


@lru_cache(maxsize=8)
def _turkey(n: int) -> NDArray[np.float32]:
    cv = Canvas(n, TURKEY_ASPECT)
    lw = max(1.2 * cv.px, 0.006)  # outline width: at least ~one texel

    # platter: rim, well, decorative line, sheen
    cv.ellipse(0.5, 0.15, 0.49, 0.13, (0.45, 0.50, 0.60))
    cv.ellipse(0.5, 0.155, 0.475, 0.118, (0.86, 0.89, 0.94))
    cv.ellipse(0.5, 0.16, 0.41, 0.088, (0.95, 0.96, 0.98))
    _ellipse_line(cv, 0.5, 0.158, 0.445, 0.103, lw * 0.8, (0.20, 0.35, 0.75))
    cv.polyline(arc(0.5, 0.16, 0.40, 0.08, 3.6, 4.4), lw, (1.0, 1.0, 1.0))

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
    cv.polyline(arc(0.40, 0.38, 0.15, 0.05, 1.9, 2.9), lw * 1.3, _CREAM, opacity=0.9)
    cv.polyline(arc(0.30, 0.405, 0.03, 0.012, 0.5, 2.6), lw, _CREAM, opacity=0.8)
    # crisp skin creases
    for k, (cx, cy) in enumerate(((0.25, 0.27), (0.33, 0.22), (0.44, 0.20), (0.56, 0.22))):
        cv.polyline(arc(cx, cy + 0.06, 0.06, 0.05, 3.7 + 0.1 * k, 4.9), lw * 0.8, _DARK_BROWN,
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


def _drumstick(cv: Canvas, base: tuple[float, float], tip: tuple[float, float], r: float,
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


def _ellipse_line(cv: Canvas, cx: float, cy: float, rx: float, ry: float, width: float,
                  color: Color) -> None:
    cv.polyline(arc(cx, cy, rx, ry, 0.0, 2 * np.pi, 96), width, color)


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
    return copy_of_cached(_turkey(check_texels("n", n)))


__all__ = ["TURKEY_ASPECT", "turkey"]
