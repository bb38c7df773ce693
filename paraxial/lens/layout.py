"""Where a real lens puts its planes when it is used as a camera focused at a distance.

:func:`camera_layout` places a :class:`paraxial.lens.Prescription` (in air) the way the
thin-lens scenes place their lens: object distances and the focus distance are measured
from the **front principal plane H** (for a thin lens, the lens itself), and the sensor sits
at the paraxial image of the focus plane. Everything is read from the paraxial matrix of
the prescription (:meth:`Prescription.to_system`), in the lens frame (first vertex at
``z = 0``, light toward +z):

* ``H = (D − det)/C`` after the first vertex, ``H' = (1 − A)/C`` after the last
  (:attr:`paraxial.system.System.principal_planes`);
* an object ``u`` in front of the first vertex images ``−(A·u + B)/(C·u + D)`` behind the
  last (the ``B = 0`` condition of ``free(z')·M·free(u)``);
* the exit pupil is the stop imaged by the surfaces from the stop on: with that part's
  matrix ``[[A, B], [C, D]]``, at ``−B/D`` behind the last vertex, of radius
  ``h·|det/D|``; the entrance pupil is the stop seen through the surfaces before it: with
  the matrix from the first vertex to the stop, at ``B/A`` after the first vertex, of
  radius ``h/|A|``.

:meth:`CameraLayout.coc_radius` is the paraxial blur of a point at distance ``d``: the
cone from its paraxial image through the real exit pupil, cut by the sensor —
``R = r_XP·|z_s − z_d| / |z_d − z_XP|``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from .._validate import positive_scalar
from ..system import System


def _matrix(p: Any, first: int, last: int, *, to_stop_plane: bool = False) -> tuple:
    """``(A, B, C, D, det)`` from vertex ``first`` to vertex ``last`` (inclusive refraction);
    ``to_stop_plane`` ends just before refracting at ``last`` (the stop plane)."""
    sub = dataclasses.replace(p, surfaces=p.surfaces[first:last + 1],
                              object_index=p.index_before(first))
    system = sub.to_system(apertures=False)
    if to_stop_plane:                              # drop the refraction at the stop
        system = System(list(system.elements)[:-1])
    m = system.matrix
    a, b, c, d = float(m[0][0]), float(m[0][1]), float(m[1][0]), float(m[1][1])
    return a, b, c, d, a * d - b * c


@dataclass(frozen=True)
class CameraLayout:
    """A lens focused at ``focus_distance``; axial positions ``*_z`` in the lens frame (m).

    Attributes
    ----------
    prescription : Prescription
    focus_distance : float
        From the front principal plane to the plane in focus (m).
    efl : float
        Effective focal length (m).
    front_principal_z, rear_principal_z : float
        H and H'.
    sensor_z : float
        The paraxial image of the focus plane.
    exit_pupil_z, exit_pupil_radius, entrance_pupil_z, entrance_pupil_radius : float
    """

    prescription: Any
    focus_distance: float
    efl: float
    front_principal_z: float
    rear_principal_z: float
    sensor_z: float
    exit_pupil_z: float
    exit_pupil_radius: float
    entrance_pupil_z: float
    entrance_pupil_radius: float

    @property
    def last_vertex_z(self) -> float:
        """z of the last vertex."""
        return self.prescription.length

    @property
    def f_number(self) -> float:
        """Infinity f-number ``efl / (2·r_EP)``."""
        return self.efl / (2.0 * self.entrance_pupil_radius)

    def image_z(self, distance: float) -> float:
        """Paraxial image (lens frame) of an axial point ``distance`` in front of H (m)."""
        d = positive_scalar("distance", distance, allow_inf=True)
        a, b, c, dd, _ = _matrix(self.prescription, 0, len(self.prescription.surfaces) - 1)
        if math.isinf(d):
            return self.last_vertex_z - a / c
        u = d - self.front_principal_z
        return self.last_vertex_z - (a * u + b) / (c * u + dd)

    def coc_radius(self, distance: float) -> float:
        """Paraxial blur radius on the sensor (m) of an axial point at ``distance`` from H,
        through the real exit pupil (module notes)."""
        zd = self.image_z(distance)
        return self.exit_pupil_radius * abs(self.sensor_z - zd) / abs(zd - self.exit_pupil_z)


def camera_layout(prescription: Any, focus_distance: float) -> CameraLayout:
    """The :class:`CameraLayout` of ``prescription`` focused at ``focus_distance`` (m, from H).

    Raises
    ------
    ValueError
        The lens has no stop, no positive power, or the focus is inside its focal length.
    """
    p = prescription
    s = positive_scalar("focus_distance", focus_distance)
    k = p.stop_index
    if k is None:
        raise ValueError(f"{p.name or 'the'} prescription has no stop surface")
    n_last = len(p.surfaces) - 1
    system = p.to_system(apertures=False)
    efl = float(system.effective_focal_length)
    if not (math.isfinite(efl) and efl > 0):
        raise ValueError(f"camera_layout needs a lens of positive power, got EFL {efl!r} m")
    if s <= efl:
        raise ValueError(f"focus_distance must exceed the focal length {efl:g} m, got {s!r}")
    h_front, h_rear = system.principal_planes
    length = p.length
    layout = CameraLayout(p, s, efl, float(h_front), length + float(h_rear), math.nan,
                          math.nan, math.nan, math.nan, math.nan)
    h = p.surfaces[k].semi_aperture
    _, b, _, d, det = _matrix(p, k, n_last)
    xp_z, xp_r = length - b / d, h * abs(det / d)
    if k == 0:
        ep_z, ep_r = 0.0, h
    else:
        fa, fb, *_ = _matrix(p, 0, k, to_stop_plane=True)
        ep_z, ep_r = fb / fa, h / abs(fa)
    return dataclasses.replace(layout, sensor_z=layout.image_z(s), exit_pupil_z=xp_z,
                               exit_pupil_radius=xp_r, entrance_pupil_z=ep_z,
                               entrance_pupil_radius=ep_r)
