"""Scene geometry the planner shares with the renderers: texel tables, opaque boxes, footprints.

:func:`footprint_overlaps` is the one occlusion footprint test (the planner reports it, the
forward renderer skips the occlusion pass for pairs it does not list);
:func:`cone_half_angle` is the covering cone of the cone angle laws.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

from .._validate import positive_scalar
from ..rays import TexelTable, texel_table
from ..scene import Picture, Scene


@dataclass(frozen=True)
class Overlap:
    """A nearer object whose non-transparent box the rays of a farther one may cross.

    Attributes
    ----------
    far, near : int
        Indices into ``scene.objects``.
    area_px2 : float
        Overlap area of the two boxes on the near plane, mapped onto the sensor (px²).
    """

    far: int
    near: int
    area_px2: float


#: Texel tables of the pictures seen so far, dropped with their picture (pictures are frozen
#: and compare by identity, so a picture is its own key and its table never goes stale).
_TABLES: weakref.WeakKeyDictionary[Picture, TexelTable] = weakref.WeakKeyDictionary()


def emitting_table(picture: Picture) -> TexelTable:
    """The picture's :class:`~paraxial.rays.TexelTable`, computed once per picture."""
    table = _TABLES.get(picture)
    if table is None:
        table = texel_table(picture.rgba, picture.width, picture.offset)
        _TABLES[picture] = table
    return table


def opaque_bounds(picture: Picture) -> tuple[float, float, float, float] | None:
    """``(x_min, x_max, y_min, y_max)`` (m, own plane) of :meth:`Picture.opaque_box`.

    ``None`` if no texel has alpha > 0.
    """
    box = picture.opaque_box()
    if box is None:
        return None
    r0, r1, c0, c1 = box
    p = picture.texel_pitch
    x0 = picture.offset[0] - picture.width / 2
    y0 = picture.offset[1] + picture.height / 2
    return (x0 + c0 * p, x0 + c1 * p, y0 - r1 * p, y0 - r0 * p)


def axis_reach(bounds: tuple[float, float, float, float]) -> float:
    """Largest distance (m) from the axis of a corner of ``(x_min, x_max, y_min, y_max)``."""
    x0, x1, y0, y1 = bounds
    return math.hypot(max(abs(x0), abs(x1)), max(abs(y0), abs(y1)))


def _box_distance(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    dx = max(a[0] - b[1], b[0] - a[1], 0.0)
    dy = max(a[2] - b[3], b[2] - a[3], 0.0)
    return math.hypot(dx, dy)


def footprint_overlaps(scene: Scene) -> list[Overlap]:
    """Pairs (far, near) where a farther object's rays can cross a nearer object's opaque part.

    A ray from a point ``p`` of the far object (distance ``d_k``) to an aperture point ``u``
    (``|u| <= a``) crosses the near plane (``d_j < d_k``) at ``u + (p − u)·t`` with
    ``t = d_j/d_k``: the far object's emitting box scaled by ``t``, grown by a disk of
    radius ``(1 − t)·a``. The pair overlaps when that region meets the near object's box of
    texels with alpha > 0. Objects at equal distances never occlude each other. This is the
    one footprint test: :func:`paraxial.planning.plan` reports it and
    :func:`paraxial.rendering.render` skips the occlusion pass for pairs it does not list.
    """
    a = scene.lens.aperture_radius
    z2 = scene.sensor_distance
    pitch = scene.sensor.pixel_pitch
    out = []
    for k, far in enumerate(scene.objects):
        tab = emitting_table(far)
        if tab.weight.size == 0:
            continue
        for j, near in enumerate(scene.objects):
            if not near.distance < far.distance:
                continue
            ob = opaque_bounds(near)
            if ob is None:
                continue
            t = near.distance / far.distance
            scaled = tuple(v * t for v in tab.bounds)
            r = (1.0 - t) * a
            if _box_distance(scaled, ob) <= r:
                grown = (scaled[0] - r, scaled[1] + r, scaled[2] - r, scaled[3] + r)
                w = max(0.0, min(grown[1], ob[1]) - max(grown[0], ob[0]))
                h = max(0.0, min(grown[3], ob[3]) - max(grown[2], ob[2]))
                scale = (z2 / near.distance) / pitch
                out.append(Overlap(far=k, near=j, area_px2=w * h * scale * scale))
    return out


def cone_half_angle(scene: Scene, picture: Picture, law: str,
                    max_angle: float | None = None) -> float:
    """Cone half-angle (rad) a cone law uses for ``picture``.

    ``max_angle`` if given; otherwise the smallest angle whose cone about +z reaches the whole
    aperture from every emitting point: ``atan((a + r)/d)`` for ``"uniform"`` (slopes) and
    ``(a + r)/d`` for ``"reference"`` (angles), with ``r`` the largest distance of an
    emitting texel corner from the axis.
    """
    if max_angle is not None:
        m = positive_scalar("max_angle", max_angle)
        if not m < math.pi / 2:
            raise ValueError(f"max_angle must be < π/2 rad, got {m!r}")
        return m
    r = axis_reach(emitting_table(picture).bounds)
    reach = (scene.lens.aperture_radius + r) / picture.distance
    return math.atan(reach) if law == "uniform" else min(reach, 1.5)


__all__ = [
    "Overlap",
    "axis_reach",
    "cone_half_angle",
    "emitting_table",
    "footprint_overlaps",
    "opaque_bounds",
]
