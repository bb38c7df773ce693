"""Sensor-side (backward) paraxial rendering: every pixel gets its own stratified samples.

The forward renderer (:func:`paraxial.render.render`) draws rays from the pictures, so the
rays land on the sensor at random and every pixel carries Poisson count noise, in focus or
not. This module samples the other way round, as a camera does: for each pixel, ``spp``
points over the pixel and the aperture, each a ray traced *back* through the inverse of
the same ABCD matrices to every object plane, where the picture is looked up.

Method
------
Samples. A 4-D scrambled Sobol' set (:class:`scipy.stats.qmc.Sobol`, Owen scrambling seeded
from ``rng``) of ``spp`` points — dimensions (pixel x, pixel y, aperture 1, aperture 2) — is
shared by all pixels, each pixel shifting it by its own uniform random vector modulo 1
(a Cranley–Patterson rotation). Every sample is therefore uniform over its pixel and the
aperture (so each pixel's estimate is unbiased) while the ``spp`` samples of a pixel stay
stratified; neighbouring pixels are independent. The aperture dimensions go to the disk of
radius ``a`` by the concentric (Shirley–Chiu) map, which keeps the stratification.

Trace. A sample is the straight ray from the sensor point ``x_s`` (plane ``z = z2``)
through the lens point ``u``: at the sensor it has height ``x_s`` and slope
``(x_s − u)/z2``. The inverse of ``M = free_space(z2)·thin_lens(f)·free_space(d)``
(:class:`paraxial.system.System`, :func:`paraxial.system.propagate`) takes it to the object
plane at distance ``d``. Without ``defocus`` in the plan the ray is instead the chief
ray's point ``−(d/z2)·x_s`` (pinhole imaging, like the forward renderer), and its path to
the lens continues to ``u`` for occlusion.

Look-up and compositing. The texel a ray meets is looked up by nearest texel (texels are
constant, as in the forward renderer); outside a picture it emits nothing and is clear.
A picture's emitted radiance is ``RGB·α``; a farther picture's contribution is multiplied
by ``1 − α`` of each nearer picture the ray crosses (for the pairs
:func:`paraxial.plan.footprint_overlaps` lists, the forward renderer's one footprint test;
objects at the same distance do not occlude each other).

Units. A pixel reads the mean of ``(π·a²/z2²)·L`` over its samples: sensor irradiance per
unit scene radiance (sr), the forward renderer's units — a uniform opaque in-focus object
of radiance 1 reads ``π·a²/z2²``. The image orientation is the forward one (as it falls:
row 0 is +y, column 0 is −x; :attr:`RenderResult.upright` turns it).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc
from tqdm import tqdm

from ._random import RandomLike, as_generator
from ._validate import positive_int
from .elements import free_space, thin_lens
from .plan import EffectPlan, footprint_overlaps, plan
from .render import UNITS, RenderResult
from .scene import Picture, Scene
from .system import System, propagate

#: Samples handled per vectorised pass (keeps the temporaries of a pass near 100 MB).
CHUNK_SAMPLES = 1 << 20

SAMPLER = "sensor-side"


@dataclass(frozen=True, eq=False)
class SensorSideResult(RenderResult):
    """A :class:`~paraxial.render.RenderResult` made by the sensor-side sampler.

    ``n_rays`` is ``spp · n_pixels²`` (samples traced), ``n_on_sensor`` the samples that
    brought light (non-zero radiance after occlusion); ``rays_per_object`` counts, per
    object, the samples whose ray met its picture.

    Attributes
    ----------
    spp : int
        Samples per pixel.
    sampler : str
        ``"sensor-side"``.
    """

    spp: int = 1
    sampler: str = SAMPLER

    def metadata(self) -> dict[str, Any]:
        """JSON-ready record of how the image was made (no pixels)."""
        return super().metadata() | {"sampler": self.sampler, "spp": self.spp}


@dataclass(frozen=True, eq=False)
class _Lookup:
    """A picture flattened for nearest-texel look-up; index ``h·w`` is 'outside' (zeros)."""

    emitted: NDArray[np.float32]      # (h*w + 1, 3): RGB·α
    alpha: NDArray[np.float32]        # (h*w + 1,)
    x_min: float
    y_max: float
    inv_pitch: float
    h: int
    w: int


def _lookup_table(pic: Picture) -> _Lookup:
    h, w = pic.shape
    rgba = pic.rgba.reshape(-1, 4)
    emitted = np.zeros((h * w + 1, 3), dtype=np.float32)
    emitted[:-1] = rgba[:, :3] * rgba[:, 3:4]
    alpha = np.zeros(h * w + 1, dtype=np.float32)
    alpha[:-1] = rgba[:, 3]
    x0, _, _, y1 = pic.bounds
    return _Lookup(emitted, alpha, x0, y1, 1.0 / pic.texel_pitch, h, w)


def _texel_index(tab: _Lookup, x: NDArray[np.float32], y: NDArray[np.float32]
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
    m = max(0, math.ceil(math.log2(spp)))
    sob = qmc.Sobol(d=4, scramble=True, seed=gen)
    return sob.random_base2(m)[:spp].astype(np.float32)


def _back_matrices(scene: Scene) -> list[NDArray[np.float64]]:
    """Per object, the inverse of its object-plane → sensor matrix (float64)."""
    lens = thin_lens(scene.lens.f)
    gap = free_space(scene.sensor_distance)
    return [np.linalg.inv(System([free_space(o.distance), lens, gap]).matrix)
            for o in scene.objects]


@dataclass(frozen=True, eq=False)
class _Setup:
    scene: Scene
    points: NDArray[np.float32]             # (spp, 4)
    back: list[NDArray[np.float64]]
    tables: list[_Lookup]
    near_of: dict[int, list[int]]           # far -> nearer objects that can occlude it
    defocus: bool
    colour: bool


def _object_ray(setup: _Setup, k: int, xs: NDArray[np.float32], ys: NDArray[np.float32],
                u: NDArray[np.float32], v: NDArray[np.float32]
                ) -> tuple[NDArray[np.float32], ...]:
    """Height and slope ``(x, θx, y, θy)`` of the ray at object ``k``'s plane."""
    d = setup.scene.objects[k].distance
    if setup.defocus:
        z2 = np.float32(setup.scene.sensor_distance)
        x, tx = propagate(setup.back[k], xs, (xs - u) / z2, check_finite=False)
        y, ty = propagate(setup.back[k], ys, (ys - v) / z2, check_finite=False)
        return x, tx, y, ty
    # pinhole: the chief-ray point, then the straight path from it to the lens point
    x, _ = propagate(setup.back[k], xs, xs / np.float32(setup.scene.sensor_distance),
                     check_finite=False)
    y, _ = propagate(setup.back[k], ys, ys / np.float32(setup.scene.sensor_distance),
                     check_finite=False)
    return x, (u - x) / np.float32(d), y, (v - y) / np.float32(d)


def _chunk_radiance(setup: _Setup, xs: NDArray[np.float32], ys: NDArray[np.float32],
                    u: NDArray[np.float32], v: NDArray[np.float32], hits: NDArray[np.int64]
                    ) -> NDArray[np.float32]:
    """Composited radiance ``(n, 3)`` of the samples' rays.

    Adds to ``hits[k]`` the samples that met object ``k``'s picture, and to ``hits[-1]``
    those that brought light.
    """
    objs = setup.scene.objects
    out = np.zeros((xs.size, 3), dtype=np.float32)
    for k, o in enumerate(objs):
        x, tx, y, ty = _object_ray(setup, k, xs, ys, u, v)
        idx = _texel_index(setup.tables[k], x, y)
        hits[k] += int(np.count_nonzero(idx != setup.tables[k].h * setup.tables[k].w))
        val = setup.tables[k].emitted[idx]
        for j in setup.near_of.get(k, []):
            gap = free_space(o.distance - objs[j].distance)
            xj, _ = propagate(gap, x, tx, check_finite=False)
            yj, _ = propagate(gap, y, ty, check_finite=False)
            val *= (np.float32(1.0) - setup.tables[j].alpha[_texel_index(setup.tables[j], xj,
                                                                           yj)])[:, None]
        out += val
    hits[-1] += int(np.count_nonzero(out.any(axis=1)))
    return out


def _pixel_block(setup: _Setup, p0: int, p1: int, gen: np.random.Generator,
                 hits: NDArray[np.int64]) -> NDArray[np.float64]:
    """Mean radiance ``(p1 − p0, 3)`` of pixels ``p0 … p1 − 1`` (flat, row-major)."""
    sensor = setup.scene.sensor
    n, pitch, spp = sensor.n_pixels, sensor.pixel_pitch, setup.points.shape[0]
    m = p1 - p0
    shift = gen.random((m, 1, 4), dtype=np.float32)
    q = setup.points[None, :, :] + shift
    q -= np.floor(q)
    flat = np.arange(p0, p1)
    rows, cols = np.divmod(flat, n)
    # pixel (row, col) spans x in [(col − n/2)·p, …], y in [(n/2 − row − 1)·p, …]
    xs = ((cols[:, None] - n / 2 + q[..., 0]) * pitch).astype(np.float32).ravel()
    ys = ((n / 2 - rows[:, None] - q[..., 1]) * pitch).astype(np.float32).ravel()
    a = setup.scene.lens.aperture_radius
    u, v = concentric_disk(q[..., 2].ravel(), q[..., 3].ravel(), a)
    rad = _chunk_radiance(setup, xs, ys, u, v, hits)
    return rad.reshape(m, spp, 3).mean(axis=1, dtype=np.float64)


def render_sensor_side(scene: Scene, spp: int, *, rng: RandomLike,
                       effects: EffectPlan | None = None, progress: bool = False
                       ) -> SensorSideResult:
    """Render ``scene`` with ``spp`` stratified samples per pixel (see the module notes).

    Parameters
    ----------
    scene : Scene
    spp : int
        Samples per pixel (>= 1); powers of two keep the Sobol' net complete.
    rng : Generator or int
        Randomness (scrambling and per-pixel shifts); the same seed gives the same image.
    effects : EffectPlan, optional
        The plan to honour (made for the ``"aperture"`` law, the only one this sampler
        has); default ``plan(scene)``. ``defocus``, ``occlusion`` and ``color`` are
        honoured as in :func:`paraxial.render.render`.
    progress : bool
        Show a tqdm bar over pixel blocks.

    Returns
    -------
    SensorSideResult
        ``image`` in sr (irradiance per unit radiance), as it falls, float32.

    Examples
    --------
    >>> from paraxial.scene import Scene, Sensor, ThinLens, uniform_picture
    >>> sc = Scene(ThinLens(0.2, 8.0), 2.0, Sensor(0.025, 16),
    ...            (uniform_picture(1.0, (4, 4), 0.2, 2.0),))
    >>> r = render_sensor_side(sc, 4, rng=0)
    >>> a, z2 = sc.lens.aperture_radius, sc.sensor_distance
    >>> round(float(r.image[8, 8, 0]) / (np.pi * a * a / z2**2), 6)    # E/L = π·a²/z2²
    1.0
    """
    t_start = time.perf_counter()
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a Scene, got {type(scene).__name__}")
    spp = positive_int("spp", spp)
    if effects is None:
        effects = plan(scene)
    elif not isinstance(effects, EffectPlan):
        raise TypeError(f"effects must be an EffectPlan, got {type(effects).__name__}")
    elif effects.law != "aperture" or "max_angle" in effects.settings:
        raise ValueError(f"effects was planned for law={effects.law!r}; the sensor-side "
                         f"sampler samples the aperture: plan with law='aperture'")
    gen = as_generator(rng)
    pairs = ([(o.far, o.near) for o in footprint_overlaps(scene)]
             if effects.needed("occlusion") else [])
    near_of: dict[int, list[int]] = {}
    for far, near in pairs:
        near_of.setdefault(far, []).append(near)
    setup = _Setup(scene, stratified_points(spp, gen), _back_matrices(scene),
                   [_lookup_table(o) for o in scene.objects], near_of,
                   effects.needed("defocus"), effects.needed("color"))
    n = scene.sensor.n_pixels
    block = max(1, CHUNK_SAMPLES // spp)
    starts = list(range(0, n * n, block))
    hits = np.zeros(len(scene.objects) + 1, dtype=np.int64)
    acc = np.empty((n * n, 3), dtype=np.float64)
    for p0 in tqdm(starts, disable=not progress, desc="render (sensor-side)", unit="block"):
        p1 = min(p0 + block, n * n)
        acc[p0:p1] = _pixel_block(setup, p0, p1, gen, hits)
    if not setup.colour:
        acc[:] = acc.mean(axis=1, keepdims=True)
    a, z2 = scene.lens.aperture_radius, scene.sensor_distance
    image = (acc * (math.pi * a * a / (z2 * z2))).reshape(n, n, 3).astype(np.float32)
    names: dict[str, int] = {}
    for i, o in enumerate(scene.objects):
        names[o.name if o.name not in names else f"{o.name}#{i}"] = int(hits[i])
    half = scene.sensor.width / 2
    return SensorSideResult(
        image=image, extent=(-half, half, -half, half), n_rays=spp * n * n,
        n_on_sensor=int(hits[-1]), seconds=time.perf_counter() - t_start, effects=effects,
        units=UNITS, scene=scene, law="aperture", rays_per_object=names,
        occlusion_pairs=tuple(pairs), spp=spp)
