"""The snow globe (:func:`snow_globe`), drawn step by step on a :class:`~.canvas.Canvas`."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from .canvas import Canvas, Color, arc, check_texels, copy_of_cached

SNOW_GLOBE_ASPECT = 1.15
"""Height / width of :func:`snow_globe` (sphere on a base)."""


#: Centre and radius of the glass sphere, drawing units.
_CENTRE_X, _CENTRE_Y, _RADIUS = 0.5, 0.685, 0.45


@lru_cache(maxsize=8)
def _snow_globe(n: int) -> NDArray[np.float32]:
    cv = Canvas(n, SNOW_GLOBE_ASPECT)
    lw = max(1.2 * cv.px, 0.006)
    cx, cy, rg = _CENTRE_X, _CENTRE_Y, _RADIUS
    _base(cv, lw)
    # the glass sphere: everything inside is clipped to it
    cv.circle(cx, cy, rg, (0.55, 0.65, 0.78))  # rim colour under everything
    clip = cv.coverage_disk(cx, cy, rg - 1.5 * lw)
    cv.set_clip(clip)
    _sky_and_ground(cv)
    _house(cv, lw)
    _pine_tree(cv, lw)
    _snowman(cv, lw)
    _snowflakes(cv)
    # glass highlights on the upper left
    cv.polyline(arc(cx, cy, rg * 0.86, rg * 0.86, 1.95, 2.75), 0.025, (1.0, 1.0, 1.0),
                opacity=0.55)
    cv.circle(cx - 0.25, cy + 0.23, 0.018, (1.0, 1.0, 1.0), opacity=0.7)
    cv.set_clip(None)
    cv.ring(cx, cy, rg - lw, lw * 1.2, (0.85, 0.90, 0.97))
    return cv.rgba()


def _base(cv: Canvas, lw: float) -> None:
    """The wooden base: trapezoid, grain, gold band, a plaque on the left."""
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


def _sky_and_ground(cv: Canvas) -> None:
    """Sky bands and the snowy ground inside the sphere."""
    cx, cy, rg = _CENTRE_X, _CENTRE_Y, _RADIUS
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


def _house(cv: Canvas, lw: float) -> None:
    """The house on the left, with its chimney smoke."""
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


def _pine_tree(cv: Canvas, lw: float) -> None:
    """The decorated pine tree on the right, with snow tips and a star."""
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


def _snowman(cv: Canvas, lw: float) -> None:
    """The snowman in front, between house and tree."""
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


def _snowflakes(cv: Canvas) -> None:
    """Snowflakes and specks: a fixed, irregular scatter inside the sphere."""
    cx, cy = _CENTRE_X, _CENTRE_Y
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


def _star(cv: Canvas, cx: float, cy: float, r: float, color: Color) -> None:
    """A filled five-pointed star of outer radius ``r``, one point up."""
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
    return copy_of_cached(_snow_globe(check_texels("n", n)))


__all__ = ["SNOW_GLOBE_ASPECT", "snow_globe"]
