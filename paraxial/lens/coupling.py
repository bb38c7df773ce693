"""How far a real lens is from tracing x and y independently: exact skew-ray coupling.

The paraxial engine traces the x and y of a ray with one 2×2 matrix each: the landing x
on the sensor depends only on the object's x and the ray's x pupil coordinate, never on
their y. :func:`measure_coupling` tests that on a real lens focused as a camera
(:func:`paraxial.lens.layout.camera_layout`): it traces a square grid of pupil points
(normalised ``px, py`` over the paraxial entrance pupil, inside the unit disk, the axes
included) exactly (:mod:`paraxial.lens.trace`) from an object point off the axis in both
x and y, to the sensor, and reports the largest change of the landing x when only the
ray's y is changed — ``max |x(px, py) − x(px, 0)|`` over the pupil, and
``max |x(hx, hy) − x(hx, 0)|`` for the object's y at the same pupil point — and likewise
for y. In the separable model each of these is exactly 0. Rays clipped by the lens in
either of a compared pair are left out.

For a rotationally symmetric lens the coupling is third order and beyond: spherical
aberration (``∝ px·py²``, aperture³), coma (``∝ h·px·py``) and, for a diagonal field,
astigmatism and distortion (``∝ hx·hy``); so it vanishes like the cube of a common
scale of aperture and field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._validate import positive_int, positive_scalar
from .layout import CameraLayout
from .spot import object_point_rays


@dataclass(frozen=True)
class Coupling:
    """The x–y coupling of one lens, stop and field point on the sensor (metres).

    Attributes
    ----------
    f_number : float
        Infinity f-number of the layout.
    distance : float
        Object distance from the front principal plane (m).
    object_x, object_y : float
        Object point (m from the axis).
    x_from_pupil_y, y_from_pupil_x : float
        ``max |x(px, py) − x(px, 0)|`` and ``max |y(px, py) − y(0, py)|`` (m).
    x_from_field_y, y_from_field_x : float
        ``max |x(hx, hy) − x(hx, 0)|`` and ``max |y(hx, hy) − y(0, hy)|`` at equal pupil
        points (m).
    n_rays : int
        Rays traced (three bundles of the pupil grid).
    transmitted : float
        Fraction of the pupil grid's points that pass the lens from the object point.
    """

    f_number: float
    distance: float
    object_x: float
    object_y: float
    x_from_pupil_y: float
    y_from_pupil_x: float
    x_from_field_y: float
    y_from_field_x: float
    n_rays: int
    transmitted: float

    @property
    def largest(self) -> float:
        """The largest of the four couplings (m); 0 in the separable paraxial model."""
        return max(self.x_from_pupil_y, self.y_from_pupil_x, self.x_from_field_y,
                   self.y_from_field_x)


def pupil_grid(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``n × n`` normalised pupil coordinates on ``[-1, 1]²`` (``n`` odd, so the axes are
    on the grid); points outside the unit disk are kept (masked by :func:`measure_coupling`)."""
    k = positive_int("n", n)
    if k % 2 == 0 or k < 3:
        raise ValueError(f"n must be odd and >= 3 (the pupil axes on the grid), got {n!r}")
    u = np.linspace(-1.0, 1.0, k)
    return np.meshgrid(u, u, indexing="xy")


def landing(layout: CameraLayout, distance: float, object_x: float, object_y: float,
            px: NDArray[np.float64], py: NDArray[np.float64]):
    """Exact landing points on the sensor of rays from the object point ``(object_x,
    object_y)`` at ``distance`` (m, from H) through the entrance-pupil points ``(px, py)``
    (normalised to the entrance-pupil radius).

    Returns
    -------
    x, y : ndarray
        Sensor coordinates (m), shaped like ``px``.
    valid : ndarray of bool
        Rays that passed every clear aperture.
    """
    r = layout.entrance_pupil_radius
    out = object_point_rays(layout, distance, object_x, object_y,
                            r * np.asarray(px), r * np.asarray(py))
    return out.x, out.y, out.valid


def _max_change(a: NDArray[np.float64], b: NDArray[np.float64], ok: NDArray[np.bool_]) -> float:
    return float(np.max(np.abs(a - b)[ok])) if ok.any() else math.nan


def coupling_from_landings(x, y, ok, no_x, no_y) -> tuple[float, float, float, float]:
    """The four couplings (m) of :class:`Coupling`, in its order, from landing grids.

    ``x, y, ok`` are :func:`landing`'s output on a :func:`pupil_grid` from the object point
    ``(hx, hy)``; ``no_x`` and ``no_y`` the same from ``(0, hy)`` and ``(hx, 0)``. The
    grid's middle row is ``py = 0`` and its middle column ``px = 0``. No physics here.
    """
    mid = x.shape[0] // 2
    x_py = _max_change(x, x[mid:mid + 1, :], ok & ok[mid:mid + 1, :])
    y_px = _max_change(y, y[:, mid:mid + 1], ok & ok[:, mid:mid + 1])
    x_hy = _max_change(x, no_y[0], ok & no_y[2])
    y_hx = _max_change(y, no_x[1], ok & no_x[2])
    return x_py, y_px, x_hy, y_hx


def measure_coupling(layout: CameraLayout, distance: float, object_x: float, object_y: float,
                     *, n: int = 41) -> Coupling:
    """The x–y coupling of ``layout`` for one object point (module notes).

    Parameters
    ----------
    layout : CameraLayout
        The lens focused as a camera (sensor at the paraxial image of its focus plane).
    distance : float
        Object distance from the front principal plane (m), > 0.
    object_x, object_y : float
        Object point (m from the axis); 0 for either leaves nothing to couple from it.
    n : int
        Pupil grid points across (odd); ``3·n²`` rays are traced (about π/4 of them in the
        pupil disk).

    Raises
    ------
    ValueError
        No ray of the grid passes the lens.
    """
    d = positive_scalar("distance", distance)
    hx, hy = float(object_x), float(object_y)
    if not (math.isfinite(hx) and math.isfinite(hy)):
        raise ValueError(f"object_x, object_y must be finite, got {object_x!r}, {object_y!r}")
    px, py = pupil_grid(n)
    inside = px * px + py * py <= 1.0
    x, y, ok = landing(layout, d, hx, hy, px, py)
    ok = ok & inside
    if not ok.any():
        raise ValueError(f"no ray from ({hx:g}, {hy:g}) m at {d:g} m passes the lens")
    no_x = landing(layout, d, 0.0, hy, px, py)
    no_y = landing(layout, d, hx, 0.0, px, py)
    x_py, y_px, x_hy, y_hx = coupling_from_landings(x, y, ok, no_x, no_y)
    return Coupling(f_number=layout.f_number, distance=d, object_x=hx, object_y=hy,
                    x_from_pupil_y=x_py, y_from_pupil_x=y_px, x_from_field_y=x_hy,
                    y_from_field_x=y_hx, n_rays=3 * px.size,
                    transmitted=float(ok.sum() / inside.sum()))
