"""Geometry of the sensor-side sampler (:mod:`paraxial.sensor_side`): nearest-texel look-up
tables, the stratified sample points, the inverse ABCD matrices and, per object, the sensor
region whose rays can reach it. All of it is cached per scene and per picture (weakly
keyed), so repeated renders of one scene pay for it once."""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .dof import coc_radius
from .elements import free_space, thin_lens
from .plan import emitting_table, footprint_overlaps, opaque_bounds
from .scene import Picture, Scene
from .system import System


@dataclass(frozen=True, eq=False)
class Lookup:
    """A picture flattened for nearest-texel look-up; index ``h·w`` is 'outside' (zeros)."""

    emitted: NDArray[np.float32]      # (h*w + 1, 3): RGB·α
    alpha: NDArray[np.float32]        # (h*w + 1,)
    x_min: float
    y_max: float
    inv_pitch: float
    h: int
    w: int


_LOOKUPS: weakref.WeakKeyDictionary[Picture, Lookup] = weakref.WeakKeyDictionary()
_GEOMETRY: weakref.WeakKeyDictionary[Scene, dict] = weakref.WeakKeyDictionary()


def lookup_table(pic: Picture) -> Lookup:
    """The picture's :class:`Lookup`, computed once per picture."""
    table = _LOOKUPS.get(pic)
    if table is None:
        table = _LOOKUPS[pic] = _new_lookup(pic)
    return table


def _new_lookup(pic: Picture) -> Lookup:
    h, w = pic.shape
    rgba = pic.rgba.reshape(-1, 4)
    emitted = np.zeros((h * w + 1, 3), dtype=np.float32)
    emitted[:-1] = rgba[:, :3] * rgba[:, 3:4]
    alpha = np.zeros(h * w + 1, dtype=np.float32)
    alpha[:-1] = rgba[:, 3]
    x0, _, _, y1 = pic.bounds
    return Lookup(emitted, alpha, x0, y1, 1.0 / pic.texel_pitch, h, w)


def texel_index(tab: Lookup, x: NDArray[np.float32], y: NDArray[np.float32]
                 ) -> NDArray[np.intp]:
    """Flat texel index of each point ``(x, y)`` (m, picture plane); ``h·w`` outside."""
    col = x - np.float32(tab.x_min)
    col *= np.float32(tab.inv_pitch)
    row = np.float32(tab.y_max) - y
    row *= np.float32(tab.inv_pitch)
    outside = col < 0
    outside |= col >= tab.w
    outside |= row < 0
    outside |= row >= tab.h
    np.floor(col, out=col)
    np.floor(row, out=row)
    np.clip(col, 0, tab.w - 1, out=col)
    np.clip(row, 0, tab.h - 1, out=row)
    row *= tab.w
    row += col
    idx = row.astype(np.intp)
    idx[outside] = tab.h * tab.w
    return idx


def concentric_disk(s: NDArray[np.floating], t: NDArray[np.floating], radius: float
                    ) -> tuple[NDArray[np.floating], NDArray[np.floating]]:
    """Shirley–Chiu map of the unit square onto the disk of ``radius`` (area-preserving).

    Uniform ``(s, t)`` give points uniform over the disk; strata of the square become
    strata of the disk of the same area.
    """
    a = 2.0 * s - 1.0
    b = 2.0 * t - 1.0
    first = np.abs(a) > np.abs(b)
    r = np.where(first, a, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.where(first, (math.pi / 4) * (b / a), math.pi / 2 - (math.pi / 4) * (a / b))
    phi = np.where(r == 0, 0.0, phi).astype(s.dtype)
    r = r * s.dtype.type(radius)
    return r * np.cos(phi), r * np.sin(phi)


def stratified_points(spp: int, gen: np.random.Generator) -> NDArray[np.float32]:
    """``spp`` points of a 4-D Owen-scrambled Sobol' set seeded from ``gen``, shape (spp, 4).

    The first ``spp`` points of a ``2^m ≥ spp`` set (each point is uniform on its own,
    whatever ``spp``; powers of two keep the full net property).
    """
    from scipy.stats import qmc  # here: scipy.stats is slow to import

    m = max(0, math.ceil(math.log2(spp)))
    sob = qmc.Sobol(d=4, scramble=True, seed=gen)
    return sob.random_base2(m)[:spp].astype(np.float32)


def back_matrices(scene: Scene) -> list[NDArray[np.float64]]:
    """Per object, the inverse of its object-plane → sensor matrix (float64)."""
    lens = thin_lens(scene.lens.f)
    gap = free_space(scene.sensor_distance)
    return [np.linalg.inv(System([free_space(o.distance), lens, gap]).matrix)
            for o in scene.objects]


Box = tuple[float, float, float, float]


def _sensor_box(scene: Scene, box: Box | None, d: float, grow: float) -> Box | None:
    """The sensor rectangle (as the light falls) of a box in the plane at ``d``, grown."""
    if box is None:
        return None
    k = scene.sensor_distance / d
    x0, x1, y0, y1 = box
    g = grow + scene.sensor.pixel_pitch          # one pixel for rounding
    return (-k * x1 - g, -k * x0 + g, -k * y1 - g, -k * y0 + g)


def reach_boxes(scene: Scene, defocus: bool) -> tuple[list[Box | None], list[Box | None]]:
    """Per object, the sensor regions whose samples can meet its light or its opaque part.

    A sample's ray meets the plane at ``d`` within the blur radius ``R = a·z2·|1/s − 1/d|``
    (:func:`paraxial.dof.coc_radius`, mapped back by ``d/z2``) of its chief-ray point, so a
    picture's box seen from the sensor is its chief-ray image grown by ``R``. Without
    defocus the emission is the chief point itself (grow 0) and the occlusion path from it
    to the lens spans at most ``a·z2/d``.
    """
    lens, z2 = scene.lens, scene.sensor_distance
    emit, occ = [], []
    for o in scene.objects:
        r = float(coc_radius(lens.f, lens.f_number, scene.focus_distance, o.distance))
        tab = emitting_table(o)
        eb = tab.bounds if tab.weight.size else None
        emit.append(_sensor_box(scene, eb, o.distance, r if defocus else 0.0))
        occ.append(_sensor_box(scene, opaque_bounds(o), o.distance,
                               r if defocus else lens.aperture_radius * z2 / o.distance))
    return emit, occ


def meets(a: Box | None, b: Box) -> bool:
    return a is not None and a[0] <= b[1] and b[0] <= a[1] and a[2] <= b[3] and b[2] <= a[3]


@dataclass(frozen=True, eq=False)
class Geometry:
    pairs: tuple[tuple[int, int], ...]
    near_of: dict[int, list[int]]
    back: list[NDArray[np.float64]]
    tables: list[Lookup]
    emit_boxes: list[Box | None]
    occlude_boxes: list[Box | None]


def geometry(scene: Scene, defocus: bool, occlusion: bool) -> Geometry:
    """What a render of ``scene`` needs besides its samples (computed once per scene)."""
    key = (defocus, occlusion)
    cache = _GEOMETRY.setdefault(scene, {})
    if key not in cache:
        pairs = tuple((o.far, o.near) for o in footprint_overlaps(scene)) if occlusion else ()
        near_of: dict[int, list[int]] = {}
        for far, near in pairs:
            near_of.setdefault(far, []).append(near)
        emit, occ = reach_boxes(scene, defocus)
        cache[key] = Geometry(pairs, near_of, back_matrices(scene),
                               [lookup_table(o) for o in scene.objects], emit, occ)
    return cache[key]
