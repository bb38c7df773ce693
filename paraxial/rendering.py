"""Scene → sensor image by tracing rays through the thin lens, honouring the effect plan.

Radiometry (the units of :attr:`RenderResult.image`)
-----------------------------------------------------
A picture's texel values are linear radiance ``L`` (relative units) premultiplied by its
alpha. Paraxially, a texel of area ``A`` at distance ``d`` sends the power
``Φ = L·A·π·a²/d²`` into the aperture of radius ``a`` (no cos⁴). The renderer shares the
``n_rays`` rays among *all* texels of *all* objects in proportion to ``Φ`` (the brightness
``(R + G + B)·α`` times area times the aperture's solid angle from it), so every ray carries
the same power ``ΣΦ / n_rays``, split over R, G, B by the texel's chromaticity. A pixel's
value is the power it receives divided by its area, i.e. sensor irradiance per unit scene
radiance ``E/L`` (unit: sr). An in-focus, fully opaque, uniform object of radiance 1 thus
reads ``π·a²/z2²`` away from its edges, whatever its distance — the brightness of a uniform
object does not depend on its distance. Mitsuba's ``thinlens`` image (radiance) times
``π·a²/z2²`` should equal this image.

Tracing
-------
A ray leaves a point ``p`` (jittered in its texel) of an object at distance ``d`` toward a
point ``u`` of the lens plane; the thin lens and the gap ``z2`` (the ABCD matrix
``M = free_space(z2)·thin_lens(f)`` acting on ``(u, θ = (u − p)/d)``) put it on the sensor at
``x_s = (M₀₀ + M₀₁/d)·u − (M₀₁/d)·p`` — two multiply-adds per axis, in float32. How ``u``
is drawn is the angle law (see :mod:`paraxial.rays`):

``"aperture"`` (default)
    ``u`` uniform over the aperture disk: no ray is wasted and every point gets its own
    oblique cone.
``"uniform"``
    A cone about +z of half-angle ``θmax`` filled uniformly in slope, which crosses the lens
    plane uniformly over a disk of radius ``d·tan θmax`` around ``p``; its rays that pass
    the aperture are drawn exactly by sampling ``u`` over the aperture and dropping those
    outside that disk (no wasted work). With the default covering ``θmax`` this equals
    ``"aperture"`` in distribution.
``"reference"``
    The course law ``θ = asin(U·sin θmax)`` about +z; rays missing the aperture are lost
    (they count in ``n_rays``, not in ``n_on_sensor``). Each ray's power is scaled so that
    an on-axis point sends the physical power ``L·A·π·a²/d²``; off-axis points send less
    (the law's own fall-off, reported under the plan's ``vignetting``).

Occlusion (deterministic): a ray of a farther object is traced to the plane of every nearer
object whose footprint overlaps it (:func:`paraxial.plan.footprint_overlaps`) and its power
multiplied by ``1 − α`` of the texel it crosses there. Objects at the same distance do not
occlude each other.

Effects honoured (:class:`paraxial.plan.EffectPlan`): without ``defocus`` every ray goes to
its ideal image point ``−(z2/d)·p`` (pinhole imaging; aperture points are still drawn when
occlusion or cone clipping need them); without ``occlusion`` no occlusion pass; without
``color`` one channel (the chromaticities replaced by grey, total preserved); without
``vignetting`` the uniform law's cone test is skipped.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from ._random import RandomLike, as_generator
from ._validate import positive_int
from .binning import _flat_index
from .elements import free_space, thin_lens
from .limits import RENDER_BYTES_PER_PIXEL, Limits, check_image, check_rays
from .plan import EffectPlan, cone_half_angle, emitting_table, footprint_overlaps, plan
from .rays import (
    CHUNK_RAYS,
    TexelTable,
    allocate_counts,
    check_law,
    jittered_positions,
    sample_disk,
)
from .scene import Picture, Scene
from .system import affine_row

UNITS = ("sr: sensor irradiance per unit scene radiance (E/L), paraxial, no cos⁴; a uniform "
         "opaque in-focus object of radiance 1 reads π·a²/z2²")


@dataclass(frozen=True, eq=False)
class RenderResult:
    """A rendered sensor image and how it was made.

    Attributes
    ----------
    image : ndarray float32, shape (n, n, 3)
        Irradiance per unit radiance (sr) *as it falls* on the sensor (rotated 180° with
        respect to the upright view); row 0 is +y, column 0 is −x.
    extent : (x_min, x_max, y_min, y_max)
        Sensor coordinates (m) of the image's outer edges.
    n_rays : int
        Rays requested (and emitted).
    n_on_sensor : int
        Rays that reached the sensor (after aperture, cone and sensor-edge losses, with
        non-zero power after occlusion).
    seconds : float
        Wall-clock time of the render.
    effects : EffectPlan
        The plan actually used.
    units : str
    scene : Scene
    law : str
    rays_per_object : dict of str to int
        Rays emitted by each object (by name; duplicates get ``#i`` appended).
    occlusion_pairs : tuple of (int, int)
        ``(far, near)`` object indices whose occlusion was traced.
    """

    image: NDArray[np.float32]
    extent: tuple[float, float, float, float]
    n_rays: int
    n_on_sensor: int
    seconds: float
    effects: EffectPlan
    units: str
    scene: Scene
    law: str
    rays_per_object: dict[str, int]
    occlusion_pairs: tuple[tuple[int, int], ...] = ()

    @property
    def upright(self) -> NDArray[np.float32]:
        """The image turned by 180°: the upright view (what Mitsuba's film shows)."""
        return np.rot90(self.image, 2)

    @property
    def rays_per_second(self) -> float:
        """``n_rays / seconds``."""
        return self.n_rays / self.seconds if self.seconds > 0 else math.inf

    @property
    def effects_ran(self) -> list[str]:
        """Names of the simulated effects that ran."""
        return self.effects.ran

    def metadata(self) -> dict[str, Any]:
        """JSON-ready record of how the image was made (no pixels)."""
        names = [o.name for o in self.scene.objects]
        return {"engine": "paraxial", "law": self.law, "n_rays": self.n_rays,
                "n_on_sensor": self.n_on_sensor, "seconds": self.seconds,
                "rays_per_second": self.rays_per_second, "units": self.units,
                "extent_m": list(self.extent), "rays_per_object": dict(self.rays_per_object),
                "occlusion_pairs": [[names[f], names[n]] for f, n in self.occlusion_pairs],
                "effects_ran": self.effects_ran, "plan": self.effects.to_dict()}


@dataclass(frozen=True, eq=False)
class _Occluder:
    alpha: NDArray[np.float32]        # flat (H*W,)
    x_min: float
    y_max: float
    inv_pitch: float
    h: int
    w: int
    t: float                          # d_near / d_far


def _occluder(near: Picture, t: float) -> _Occluder:
    return _Occluder(alpha=np.ascontiguousarray(near.rgba[..., 3]).ravel(),
                     x_min=near.offset[0] - near.width / 2,
                     y_max=near.offset[1] + near.height / 2,
                     inv_pitch=1.0 / near.texel_pitch, h=near.shape[0], w=near.shape[1], t=t)


def _transmission(occ: _Occluder, x0: NDArray[np.float32], y0: NDArray[np.float32],
                  u: NDArray[np.float32], v: NDArray[np.float32]) -> NDArray[np.float32]:
    """``1 − α`` of the near object's texel each ray crosses (1 outside the picture)."""
    t = np.float32(occ.t)
    s = np.float32(occ.inv_pitch)
    # crossing point q = u + (p − u)·t, then texel coordinates
    col = x0 - u
    col *= t
    col += u
    col -= np.float32(occ.x_min)
    col *= s
    row = y0 - v
    row *= t
    row += v
    np.subtract(np.float32(occ.y_max), row, out=row)
    row *= s
    inside = col >= 0
    inside &= col < occ.w
    inside &= row >= 0
    inside &= row < occ.h
    np.floor(row, out=row)
    np.floor(col, out=col)
    np.clip(row, 0, occ.h - 1, out=row)
    np.clip(col, 0, occ.w - 1, out=col)
    row *= occ.w
    row += col
    idx = row.astype(np.intp)
    alpha = occ.alpha[idx]
    alpha[~inside] = 0.0
    np.subtract(np.float32(1.0), alpha, out=alpha)
    return alpha


@dataclass(frozen=True, eq=False)
class _ReferenceBox:
    """Per texel, the part of the reference law's (U, φ) square whose rays can enter the aperture.

    The law draws ``U`` and ``φ`` uniformly (``θ = asin(U·sin θmax)``); restricting both to a
    box that contains every ray reaching the aperture, and giving the texel the power share
    ``fraction`` = the box's measure, leaves the transmitted rays' distribution unchanged
    while almost none is wasted.
    """

    u_lo: NDArray[np.float32]
    u_span: NDArray[np.float32]
    phi_c: NDArray[np.float32]
    phi_span: NDArray[np.float32]
    fraction: NDArray[np.float64]


def _reference_box(tab: TexelTable, d: float, a: float, theta_max: float) -> _ReferenceBox:
    h = tab.pitch / math.sqrt(2.0)                 # texel half-diagonal (jitter)
    r = np.hypot(tab.x.astype(np.float64), tab.y.astype(np.float64))
    th_lo = np.clip((r - h - a) / d, 0.0, theta_max)
    th_hi = np.clip((r + h + a) / d, 0.0, theta_max)
    s = math.sin(theta_max)
    u_lo = np.sin(th_lo) / s
    u_span = np.maximum(np.sin(th_hi) / s - u_lo, 0.0)
    full = r <= a + 2.0 * h                        # margin: see the backward-ray bound
    beta = np.arcsin(np.minimum(1.0, (a + h) / np.maximum(r, 1e-300)))
    phi_span = np.where(full, 2 * math.pi, 2 * beta)
    phi_c = np.arctan2(-tab.y.astype(np.float64), -tab.x.astype(np.float64))
    frac = u_span * phi_span / (2 * math.pi)
    return _ReferenceBox(u_lo.astype(np.float32), u_span.astype(np.float32),
                         phi_c.astype(np.float32), phi_span.astype(np.float32), frac)


def _reference_hits(box: _ReferenceBox | None, sl: slice, c: NDArray[np.int64], theta_max: float,
                    d: float, x0: NDArray[np.float32], y0: NDArray[np.float32],
                    gen: np.random.Generator) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Lens-plane hits ``p + d·θ·(cos φ, sin φ)`` of reference-law rays drawn in their boxes."""
    assert box is not None
    m = x0.size
    t = gen.random(m, dtype=np.float32)
    t *= np.repeat(box.u_span[sl], c)
    t += np.repeat(box.u_lo[sl], c)
    t *= np.float32(math.sin(theta_max))
    np.minimum(t, np.float32(1.0), out=t)
    np.arcsin(t, out=t)
    t *= np.float32(d)
    phi = gen.random(m, dtype=np.float32)
    phi -= np.float32(0.5)
    phi *= np.repeat(box.phi_span[sl], c)
    phi += np.repeat(box.phi_c[sl], c)
    u = np.cos(phi)
    u *= t
    u += x0
    np.sin(phi, out=phi)
    phi *= t
    phi += y0
    return u, phi


def _chunks(counts: NDArray[np.int64], size: int) -> list[tuple[slice, NDArray[np.int64]]]:
    """Split the rays of ``counts`` (per texel) into runs of at most ``size`` rays.

    Returns ``(texel slice, rays per texel of that slice)`` pairs; a texel with more than
    ``size`` rays (a point source) is spread over several runs, so memory stays bounded.
    """
    csum = np.cumsum(counts)
    total = int(csum[-1]) if csum.size else 0
    out = []
    for r0 in range(0, total, size):
        r1 = min(r0 + size, total)
        t0 = int(np.searchsorted(csum, r0, side="right"))
        t1 = int(np.searchsorted(csum, r1 - 1, side="right")) + 1
        c = counts[t0:t1].copy()
        start = int(csum[t0 - 1]) if t0 else 0       # first ray of texel t0
        c[0] -= r0 - start
        end = int(csum[t1 - 1])                      # one past the last ray of texel t1 - 1
        c[-1] -= end - r1
        out.append((slice(t0, t1), c))
    return out


def render(scene: Scene, n_rays: int, *, rng: RandomLike, law: str = "aperture",
           effects: EffectPlan | None = None, progress: bool = False,
           max_angle: float | None = None, limits: Limits | None = None) -> RenderResult:
    """Render ``scene`` with ``n_rays`` rays (see the module notes for units and method).

    Parameters
    ----------
    scene : Scene
    n_rays : int
        Rays emitted, shared among all texels of all objects (>= 1).
    rng : Generator or int
        Randomness; the same seed gives the same image.
    law : {"aperture", "uniform", "reference"}
        Angle law.
    effects : EffectPlan, optional
        The plan to honour; default ``plan(scene, law=law, max_angle=max_angle)``. Use
        ``plan(...).without(name)`` to switch an effect off.
    progress : bool
        Show a tqdm bar over ray chunks.
    max_angle : float, optional
        Cone half-angle (rad) for the cone laws; default: just covering the aperture from
        every emitting point of each object (no clipping).
    limits : paraxial.limits.Limits, optional
        Budgets (default: those in force): ``n_rays`` past the ray budget, or a sensor too
        large for the memory budget, is refused before anything is traced.

    Returns
    -------
    RenderResult

    Examples
    --------
    >>> from paraxial.scene import Scene, Sensor, ThinLens, uniform_picture
    >>> sc = Scene(ThinLens(0.2, 8.0), 2.0, Sensor(0.025, 16),
    ...            (uniform_picture(1.0, (4, 4), 0.2, 2.0),))
    >>> r = render(sc, 200_000, rng=0)
    >>> a, z2 = sc.lens.aperture_radius, sc.sensor_distance
    >>> round(float(r.image[8, 8, 0]) / (np.pi * a * a / z2**2), 1)   # E/L = π·a²/z2²
    1.0
    >>> r.effects_ran                    # in focus, one object, grey: nothing extra to run
    []
    """
    t_start = time.perf_counter()
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a Scene, got {type(scene).__name__}")
    n_rays = positive_int("n_rays", n_rays)
    check_rays("n_rays", n_rays, limits)
    check_image("scene.sensor.n_pixels", scene.sensor.n_pixels, RENDER_BYTES_PER_PIXEL, limits)
    law = check_law(law)
    if effects is None:
        effects = plan(scene, law=law, max_angle=max_angle)
    elif not isinstance(effects, EffectPlan):
        raise TypeError(f"effects must be an EffectPlan, got {type(effects).__name__}")
    elif effects.law != law or effects.settings.get("max_angle") != (
            None if max_angle is None else float(max_angle)):
        raise ValueError(
            f"effects was planned for law={effects.law!r}, max_angle="
            f"{effects.settings.get('max_angle')!r}, but render got law={law!r}, "
            f"max_angle={max_angle!r}; plan with the same law and max_angle")
    gen = as_generator(rng)

    lens, sensor = scene.lens, scene.sensor
    a, z2 = lens.aperture_radius, scene.sensor_distance
    n_px, width = sensor.n_pixels, sensor.width
    to_sensor = free_space(z2) @ thin_lens(lens.f)
    m00, m01 = float(to_sensor[0, 0]), float(to_sensor[0, 1])

    defocus = effects.needed("defocus")
    colour = effects.needed("color")
    clip_cones = effects.needed("vignetting")
    pairs = [(o.far, o.near) for o in footprint_overlaps(scene)] if effects.needed(
        "occlusion") else []

    # ray budget: power of every texel of every object (relative units)
    objs = scene.objects
    tables: list[TexelTable] = [emitting_table(o) for o in objs]
    angles: list[float] = []
    boxes: list[_ReferenceBox | None] = []
    powers = []
    for o, tab in zip(objs, tables, strict=True):
        k = math.pi * a * a / (o.distance * o.distance)
        m = cone_half_angle(scene, o, law, max_angle) if law != "aperture" else 0.0
        w = tab.weight * (tab.pitch * tab.pitch * k)
        if law == "reference":
            t0 = min(1.0, math.sin(a / o.distance) / math.sin(m))
            box = _reference_box(tab, o.distance, a, m)
            boxes.append(box)
            w = w * (box.fraction / t0)
        else:
            boxes.append(None)
        angles.append(m)
        powers.append(w)
    sizes = [p.size for p in powers]
    if sum(sizes) == 0:
        raise ValueError("scene has no emitting texel (every (R+G+B)·alpha is 0)")
    all_power = np.concatenate(powers)
    counts_all = allocate_counts(all_power, n_rays, gen)
    ray_power = float(all_power.sum()) / n_rays
    split = np.cumsum([0, *sizes])

    nn = n_px * n_px
    n_ch = 3 if colour else 1
    acc = np.zeros((n_ch, nn + 1), dtype=np.float64)
    n_on = 0
    order = sorted(range(len(objs)), key=lambda i: objs[i].distance)
    plan_chunks = []
    for i in order:
        counts = counts_all[split[i]:split[i + 1]]
        for sl, c in _chunks(counts, CHUNK_RAYS):
            plan_chunks.append((i, sl, c))
    names: dict[str, int] = {}
    for i, o in enumerate(objs):
        key = o.name if o.name not in names else f"{o.name}#{i}"
        names[key] = int(counts_all[split[i]:split[i + 1]].sum())
    occluders = {i: [_occluder(objs[j], objs[j].distance / objs[i].distance)
                     for far, j in pairs if far == i] for i in range(len(objs))}

    for i, sl, c in tqdm(plan_chunks, disable=not progress, desc="render", unit="chunk"):
        o, tab = objs[i], tables[i]
        x0, y0 = jittered_positions(tab, c, gen, sl)
        m_ray = x0.size
        occ = occluders[i]
        d = o.distance
        lost = None                       # rays removed by the aperture or the cone
        need_u = defocus or bool(occ) or law == "reference" or (law == "uniform" and clip_cones)
        if law == "reference":
            u, v = _reference_hits(boxes[i], sl, c, angles[i], d, x0, y0, gen)
            r2 = u * u
            r2 += v * v
            lost = r2 > np.float32(a * a)
        elif need_u:
            u, v = sample_disk(m_ray, a, gen)
            if law == "uniform" and clip_cones:
                rho = d * math.tan(angles[i])
                dx = u - x0
                dy = v - y0
                dx *= dx
                dy *= dy
                dx += dy
                lost = dx > np.float32(rho * rho)
        weight = None
        for oc in occ:
            tr = _transmission(oc, x0, y0, u, v)
            weight = tr if weight is None else weight * tr
        # sensor position x_s = (A + B/d)·u − (B/d)·p of (u, θ = (u − p)/d) through the
        # engine's one ray-transfer kernel (pinhole: −(B/d)·p); u, v are not needed after
        bb = np.float32(-m01 / d)
        if defocus:
            aa = np.float32(m00 + m01 / d)
            affine_row(bb, x0, aa, u, x0, u)
            affine_row(bb, y0, aa, v, y0, v)
        else:
            affine_row(bb, x0, 0.0, None, x0, None)
            affine_row(bb, y0, 0.0, None, y0, None)
        if lost is not None:
            x0[lost] = np.nan            # NaN falls off the grid in the index pass
        flat = _flat_index(x0, y0, width, n_px)
        on = flat != nn
        if weight is not None:
            on &= weight > 0
        n_on += int(np.count_nonzero(on))
        if colour:
            for ch in range(3):
                wc = np.repeat(tab.chroma[ch, sl], c)
                if weight is not None:
                    wc *= weight
                acc[ch] += np.bincount(flat, weights=wc, minlength=nn + 1)
        else:
            if weight is None:
                acc[0] += np.bincount(flat, minlength=nn + 1)
            else:
                acc[0] += np.bincount(flat, weights=weight, minlength=nn + 1)

    pix_area = sensor.pixel_pitch ** 2
    scale = ray_power / pix_area
    img = acc[:, :nn].reshape(n_ch, n_px, n_px) * scale
    if not colour:
        img = np.repeat(img / 3.0, 3, axis=0)
    image = np.ascontiguousarray(np.moveaxis(img, 0, -1), dtype=np.float32)
    half = width / 2
    return RenderResult(image=image, extent=(-half, half, -half, half), n_rays=n_rays,
                        n_on_sensor=n_on, seconds=time.perf_counter() - t_start,
                        effects=effects, units=UNITS, scene=scene, law=law,
                        rays_per_object=names, occlusion_pairs=tuple(pairs))
