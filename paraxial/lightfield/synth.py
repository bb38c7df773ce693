"""Synthetic light fields with known truth: pictures at chosen depths, rays drawn from them.

The course's light field was made like this: each hidden picture emits rays (as many per
pixel as its brightness, each carrying the pixel's colour, in a cone around the axis); the
rays travel to the recording plane and are recorded there, all pictures mixed and shuffled.

Sign convention (the one :func:`~paraxial.lightfield.refocus.refocus` uses): a picture with
``distance = d`` is sharp when refocusing at ``d``. ``d < 0`` means the picture lay ``|d|``
*before* the recording plane (the physical case: ``x_recorded = x_picture + |d|·θ``);
``d > 0`` puts a (virtual) picture behind the plane.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .._random import RandomLike, as_generator
from .._validate import finite_scalar, positive_int, positive_scalar
from ..bundle import RayBundle
from ..limits import Limits, check_count
from ..pixels import as_rgba
from ._realism import snap, stray, vignetted
from .io import LightField

FLOAT32_SCALE = 1e30
"""Largest position, width, distance or spread (m) and angle spread (rad) a synthetic light
field takes: its rays are float32 (at most 3.4e38), and a ray's position adds distance ×
angle to a position, so 1e30 leaves room; a larger value would give ``inf`` rays."""


def _float32_sized(name: str, value: float, *, scale: bool = True) -> float:
    """Refuse a value beyond :data:`FLOAT32_SCALE` or, for a ``scale`` (a width or spread,
    which must not vanish), one that float32 cannot tell from zero."""
    tiny = float(np.finfo(np.float32).tiny)
    if abs(value) > FLOAT32_SCALE or (scale and abs(value) < tiny):
        low = f"{tiny:.3g}" if scale else "0"
        raise ValueError(f"{name}={value!r} cannot be held in float32 rays (|value| must "
                         f"lie in [{low}, {FLOAT32_SCALE:.0e}])")
    return value


#: Pictures of the embedded light field: all ship inside scikit-image (no download needed).
DEFAULT_PICTURES: tuple[str, ...] = ("astronaut", "coffee", "chelsea", "rocket")
#: Their refocus distances (m): before the recording plane, ~3 mm apart, off any round grid.
DEFAULT_DISTANCES: tuple[float, ...] = (-0.04173, -0.04487, -0.04809, -0.05116)
#: Their widths (m) and lateral offsets (m).
DEFAULT_WIDTHS: tuple[float, ...] = (0.012, 0.0115, 0.0105, 0.0125)
DEFAULT_OFFSETS: tuple[tuple[float, float], ...] = (
    (0.0, 0.0), (6.0e-4, -4.0e-4), (-5.0e-4, 3.0e-4), (2.0e-4, 5.0e-4))
#: Half-angle (rad) of every picture's ray cone and the course's angle law.
DEFAULT_MAX_ANGLE = 0.2
DEFAULT_LAW = "reference"
DEFAULT_N_RAYS = 7_500_000
DEFAULT_SEED = 4242
#: Peak bytes per ray of :func:`noise_lightfield` (four float32 arrays: 16.0 B measured with
#: tracemalloc at 1e6 and 4e6 rays), rounded up.
NOISE_BYTES_PER_RAY = 20
#: Peak bytes per ray of :func:`synthesize` (the pictures' bundles, their concatenation and
#: the shuffle): 70.7 B measured with tracemalloc (3 pictures, 1e6 and 3e6 rays), rounded up.
SYNTH_BYTES_PER_RAY = 80


@dataclass(frozen=True)
class TruthImage:
    """Ground truth of one hidden picture.

    Attributes
    ----------
    name : str
    distance : float
        Signed refocus distance (m) at which it is sharp.
    width, height : float
        Size (m) in its own plane.
    offset : (float, float)
        Lateral position of its centre (m).
    max_angle : float
        Half-angle (rad) of its ray cone.
    law : str
        Angle law passed to :func:`paraxial.rays.img2rays`.
    n_rays : int
        Rays it contributed.
    """

    name: str
    distance: float
    width: float
    height: float
    offset: tuple[float, float]
    max_angle: float
    law: str
    n_rays: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"name": self.name, "distance": self.distance, "width": self.width,
                "height": self.height, "offset": list(self.offset),
                "max_angle": self.max_angle, "law": self.law, "n_rays": self.n_rays}


class Synthesized(NamedTuple):
    """A synthetic light field and the truth it hides (unpacks as ``lf, truth``)."""

    lightfield: LightField
    truth: tuple[TruthImage, ...]


def _per_picture(name: str, value: Any, n: int) -> list[Any]:
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        return [value] * n
    vals = list(value)
    if len(vals) != n:
        raise ValueError(f"{name} must be a scalar or have one entry per picture ({n}), "
                         f"got {len(vals)}")
    return vals


def _split(n_rays: int, shares: ArrayLike | None, n: int) -> list[int]:
    w = np.ones(n) if shares is None else np.asarray(shares, dtype=np.float64)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"shares must be {n} non-negative numbers, not all zero, got {shares!r}")
    counts = np.floor(n_rays * w / w.sum()).astype(np.int64)
    counts[: n_rays - int(counts.sum())] += 1
    return [int(c) for c in counts]


def _realism_args(dists: list[float], stray_share: float, stray_spread: float | None,
                  pupil_distance: float | None, acceptance: float | None,
                  lenslet_pitch: float | None) -> tuple[Any, ...]:
    """:func:`synthesize`'s realism arguments checked (a ``ValueError`` naming the bad one)."""
    stray_share = finite_scalar("stray_share", stray_share)
    if not 0 <= stray_share < 1:
        raise ValueError(f"stray_share must lie in [0, 1), got {stray_share!r}")
    if pupil_distance is not None:
        pupil_distance = _float32_sized("pupil_distance",
                                        finite_scalar("pupil_distance", pupil_distance),
                                        scale=False)
        z = np.asarray(dists) - pupil_distance
        if not (np.all(z > 0) or np.all(z < 0)):
            raise ValueError(f"pupil_distance={pupil_distance!r} must lie beyond every "
                             f"picture's depth (distances {min(dists)!r} to {max(dists)!r})")
    if acceptance is not None:
        acceptance = positive_scalar("acceptance", acceptance)
    if lenslet_pitch is not None:
        lenslet_pitch = _float32_sized("lenslet_pitch",
                                       positive_scalar("lenslet_pitch", lenslet_pitch))
    if stray_spread is not None:
        stray_spread = _float32_sized("stray_spread", positive_scalar("stray_spread",
                                                                      stray_spread))
    return stray_share, stray_spread, pupil_distance, acceptance, lenslet_pitch


def synthesize(pictures: Sequence[ArrayLike], distances: Sequence[float], *,
               n_rays: int, rng: RandomLike, widths: float | Sequence[float] = 0.01,
               max_angle: float | Sequence[float] = DEFAULT_MAX_ANGLE,
               law: str | Sequence[str] = DEFAULT_LAW,
               offsets: Sequence[tuple[float, float]] | None = None,
               shares: ArrayLike | None = None, names: Sequence[str] | None = None,
               shuffle: bool = True, limits: Limits | None = None,
               stray_share: float = 0.0, stray_spread: float | None = None,
               pupil_distance: float | None = None, acceptance: float | None = None,
               lenslet_pitch: float | None = None) -> Synthesized:
    """Build a light field from pictures at known distances and return it with the truth.

    Parameters
    ----------
    pictures : sequence of array_like
        Images (anything :func:`paraxial.pixels.as_rgba` accepts: uint8/float, grey/RGB).
    distances : sequence of float
        Signed refocus distance (m) of each picture; negative = before the recording plane.
    n_rays : int
        Total number of rays (split between the pictures by ``shares``, equal by default).
    rng : Generator or int
        Randomness (positions, angles, shuffle).
    widths : float or sequence of float
        Picture widths (m); heights follow each picture's aspect ratio.
    max_angle : float or sequence of float
        Half-angle (rad) of each picture's ray cone (may differ between pictures).
    law : str or sequence of str
        Angle law(s) for :func:`paraxial.rays.img2rays` (``"reference"``: the course's,
        peaked at the centre; ``"uniform"``: uniform over the cone's disk).
    offsets : sequence of (float, float), optional
        Lateral position (m) of each picture's centre; default on axis.
    shares : array_like, optional
        Relative ray counts per picture.
    names : sequence of str, optional
        Labels for the truth records.
    shuffle : bool
        Shuffle the rays so that the file order says nothing about the pictures.
    limits : paraxial.limits.Limits, optional
        Budgets (default: those in force; :data:`SYNTH_BYTES_PER_RAY` a ray).
    stray_share : float
        Probability in [0, 1) that a ray comes from no picture (stray light, flare): the
        stray count is binomial, its rays have Gaussian positions at the recording plane
        (standard deviation ``stray_spread`` per axis, centred on the axis), slopes uniform
        over the disk of the widest picture's largest slope, grey colour. In focus nowhere;
        no :class:`TruthImage` counts them.
    stray_spread : float, optional
        Standard deviation (m) of the stray positions; default half the pictures' reach from
        the axis (the largest ``max(|ox|, |oy|) + width/2``).
    pupil_distance : float, optional
        Signed refocus distance (m) of a main lens's exit pupil, beyond every picture: each
        picture ray's slope is tilted by ``−(x, y)/z_pupil``, ``z_pupil = pupil_distance − d``,
        ``(x, y)`` its position in its picture's plane, so that every picture's chief rays
        cross the axis in the pupil's plane. Default: telecentric (no tilt).
    acceptance : float, optional
        Largest slope norm ``|θ|`` (rad) a picture ray may have (vignetting: the tilted cone is
        clipped near the edge); rays beyond it are redrawn, so each picture keeps its count and
        its edges darken. Default: no clip.
    lenslet_pitch : float, optional
        Recorded positions (every ray's, stray included) snapped to the centres of a square
        grid of this pitch (m), ``(⌊x/p⌋ + ½)·p`` (a plenoptic camera's lenslets). Default:
        continuous.

    Returns
    -------
    Synthesized
        ``(lightfield, truth)``; ``truth`` is sorted by distance.
    """
    from ..rays import img2rays

    pics = list(pictures)
    n = len(pics)
    if n == 0:
        raise ValueError("pictures must not be empty")
    dists = [_float32_sized("distances", finite_scalar("distances", d), scale=False)
             for d in _per_picture("distances", distances, n)]
    n_rays = positive_int("n_rays", n_rays)
    check_count("n_rays", n_rays, SYNTH_BYTES_PER_RAY, limits)
    ws = [_float32_sized("widths", positive_scalar("widths", w))
          for w in _per_picture("widths", widths, n)]
    angs = [positive_scalar("max_angle", a) for a in _per_picture("max_angle", max_angle, n)]
    laws = [str(v) for v in _per_picture("law", law, n)]
    offs = [(0.0, 0.0)] * n if offsets is None else _per_picture("offsets", list(offsets), n)
    offs = [tuple(_float32_sized("offsets", finite_scalar("offsets", v), scale=False)
                  for v in o[:2]) for o in offs]
    labels = [f"picture {i + 1}" for i in range(n)] if names is None else list(names)
    if len(labels) != n:
        raise ValueError(f"names must have {n} entries, got {len(labels)}")
    stray_share, stray_spread, pupil_distance, acceptance, lenslet_pitch = _realism_args(
        dists, stray_share, stray_spread, pupil_distance, acceptance, lenslet_pitch)
    gen = as_generator(rng)
    # the stray count is drawn only when there is stray light, so that fields without it
    # draw the same numbers as before it existed
    n_stray = int(gen.binomial(n_rays, stray_share)) if stray_share > 0 else 0
    if n_stray >= n_rays:
        raise ValueError(f"stray_share={stray_share!r} left no ray to the pictures "
                         f"(n_rays={n_rays})")
    counts = _split(n_rays - n_stray, shares, n)

    bundles: list[RayBundle] = []
    truth: list[TruthImage] = []
    for pic, d, w, a, lw, (ox, oy), m, label in zip(pics, dists, ws, angs, laws, offs, counts,
                                                    labels, strict=True):
        rgba = as_rgba(pic, "pictures")
        h = w * rgba.shape[0] / rgba.shape[1]
        truth.append(TruthImage(label, d, w, h, (ox, oy), a, lw, m))
        if m == 0:
            continue
        if pupil_distance is None and acceptance is None:
            b = img2rays(rgba, w, m, a, rng=gen, law=lw, offset=(ox, oy), limits=limits)
        else:
            inv = 0.0 if pupil_distance is None else 1.0 / (pupil_distance - d)
            b = vignetted(rgba, w, m, a, lw, (ox, oy), gen, inv, acceptance, label, limits)
        dt = b.x.dtype.type
        # Recorded at the plane: x_rec = x_picture − d·θ, so that refocusing by d restores it.
        x = b.theta_x * dt(-d)
        x += b.x
        y = b.theta_y * dt(-d)
        y += b.y
        col = b.color if b.color is not None else np.full((3, m), 1.0 / 3.0, dtype=np.float32)
        bundles.append(RayBundle._unchecked(x.astype(np.float32), y.astype(np.float32),
                                            b.theta_x.astype(np.float32),
                                            b.theta_y.astype(np.float32),
                                            np.asarray(col, dtype=np.float32)))
        del b
    if n_stray:
        bundles.append(stray(n_stray, gen, stray_spread if stray_spread is not None else
                              max(max(abs(o[0]), abs(o[1])) + w / 2
                                  for o, w in zip(offs, ws, strict=True)) / 2,
                              max(float(np.tan(a)) if lw == "uniform" else a
                                  for a, lw in zip(angs, laws, strict=True))))
    rays = bundles[0] if len(bundles) == 1 else RayBundle.concatenate(bundles)
    del bundles
    if lenslet_pitch is not None:
        rays = RayBundle._unchecked(snap(rays.x, lenslet_pitch), snap(rays.y, lenslet_pitch),
                                    rays.theta_x, rays.theta_y, rays.color)
    if shuffle:
        perm = gen.permutation(len(rays))
        rays = RayBundle._unchecked(rays.x[perm], rays.y[perm], rays.theta_x[perm],
                                    rays.theta_y[perm], rays.color[:, perm])
        del perm
    lf = LightField(rays, source="synthetic", layout="synthetic", file_format="memory")
    return Synthesized(lf, tuple(sorted(truth, key=lambda t: t.distance)))


def noise_lightfield(n_rays: int, *, rng: RandomLike, spread: float = 0.005,
                     angle: float = 0.1, limits: Limits | None = None) -> LightField:
    """A light field with no picture in it: Gaussian positions and angles, grey.

    At every refocus distance its ray density is a smooth Gaussian, so no focus measure should
    find anything in it.

    Parameters
    ----------
    n_rays : int
    rng : Generator or int
    spread : float
        Standard deviation of the positions (m) at the recording plane.
    angle : float
        Standard deviation of each angle (rad).
    limits : paraxial.limits.Limits, optional
        Budgets (default: those in force; :data:`NOISE_BYTES_PER_RAY` a ray).
    """
    n = positive_int("n_rays", n_rays)
    check_count("n_rays", n, NOISE_BYTES_PER_RAY, limits)
    spread = _float32_sized("spread", positive_scalar("spread", spread))
    angle = _float32_sized("angle", positive_scalar("angle", angle))
    gen = as_generator(rng)
    x, y = (gen.standard_normal(n, dtype=np.float32) * np.float32(spread) for _ in range(2))
    tx, ty = (gen.standard_normal(n, dtype=np.float32) * np.float32(angle) for _ in range(2))
    return LightField(RayBundle._unchecked(x, y, tx, ty, None), source="synthetic noise",
                      layout="synthetic")


def skimage_picture(name: str) -> np.ndarray:
    """A picture that ships with scikit-image (``skimage.data.<name>()``), loaded offline."""
    import skimage.data

    fn = getattr(skimage.data, name, None)
    if fn is None or not callable(fn):
        raise ValueError(f"skimage.data has no picture {name!r}")
    return np.asarray(fn())


def default_lightfield(n_rays: int = DEFAULT_N_RAYS, *, seed: int = DEFAULT_SEED) -> Synthesized:
    """The embedded light field: four scikit-image pictures ~3 mm apart in depth.

    Generated deterministically from ``seed`` (the same seed gives the same rays); nothing is
    cached on disk — generating 7.5 M rays takes a few seconds (see ``generation_seconds``
    in the runner's metrics), which is cheaper than a cache that can go stale.

    Parameters
    ----------
    n_rays : int
        Total rays (default 7.5 M, like the course's file).
    seed : int
    """
    t0 = time.perf_counter()
    check_count("n_rays", positive_int("n_rays", n_rays), SYNTH_BYTES_PER_RAY)
    pics = [skimage_picture(n) for n in DEFAULT_PICTURES]
    out = synthesize(pics, DEFAULT_DISTANCES, n_rays=n_rays, rng=seed, widths=DEFAULT_WIDTHS,
                     max_angle=DEFAULT_MAX_ANGLE, law=DEFAULT_LAW, offsets=DEFAULT_OFFSETS,
                     names=DEFAULT_PICTURES)
    lf = out.lightfield
    lf = LightField(lf.rays, source=f"embedded synthetic (seed {seed}, "
                    f"{time.perf_counter() - t0:.1f} s to generate)", layout="synthetic")
    return Synthesized(lf, out.truth)
