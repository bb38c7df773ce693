"""A seeded family of light fields with known truth, for judging a finder on fields it was not
tuned on.

Each member is drawn from one integer seed (same seed, same field) over:

* 0 (pure noise) to 8 pictures, taken from those that ship with scikit-image;
* a half-angle of 0.01–0.3 rad (log-uniform) shared by the field, each picture's own cone
  within a factor 0.7–1.4 of it (unequal spreads), one angle law per picture
  (``"reference"`` or ``"uniform"``);
* picture widths 2–20 mm (log-uniform) and one layout: concentric, offset (centres moved by up
  to 40 % of the width) or side by side (a row, never overlapping);
* depths on one or both sides of the recording plane, the nearest 1 mm–0.5 m away, neighbours
  separated by 1.5 to 60 depths of field (log-uniform) of the finest resolution the rays
  support (:func:`finest_depth_of_field`); ray shares per picture 5–100 %; 0.5–10 M rays.

:func:`draw_spec` draws the parameters only (cheap), :func:`field_spec` states them explicitly
(for benches that set the separations and shares themselves), :func:`make_field` builds the
rays (float32, vectorised, through :func:`paraxial.lightfield.synthesize`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from .._validate import finite_scalar, positive_int, positive_scalar
from .io import LightField
from .synth import TruthImage, noise_lightfield, skimage_picture, synthesize

#: Pictures drawn from (all ship inside scikit-image; no download).
PICTURES: tuple[str, ...] = ("astronaut", "coffee", "chelsea", "rocket", "camera",
                             "immunohistochemistry", "cat", "moon", "page", "text", "brick",
                             "coins", "clock", "hubble_deep_field", "colorwheel", "gravel")
#: Most texels per side of a picture (larger ones are decimated; the others keep the fine
#: texture a full-resolution refocus sees, as in the course's file).
PICTURE_SIDE = 512
LAYOUTS: tuple[str, ...] = ("concentric", "offset", "side by side")
LAWS: tuple[str, ...] = ("reference", "uniform")
#: Ranges drawn over (the issue's family).
HALF_ANGLE = (0.01, 0.3)
SPREAD_FACTOR = (0.7, 1.4)
WIDTH = (0.002, 0.020)
NEAREST_DEPTH = (0.001, 0.5)
SEPARATION_DOF = (1.5, 60.0)
#: Smallest share of the rays a picture holds (the rest is split at random, Dirichlet(1)).
SHARE = (0.05, 1.0)
N_RAYS = (500_000, 10_000_000)
#: Pixels per side of the finest refocus the family's depths of field refer to (the naive
#: full-resolution sweep's).
FINEST_PIXELS = 200
#: Probability that a field is pure noise (0 pictures).
P_NOISE = 0.1


@dataclass(frozen=True)
class FieldSpec:
    """The drawn parameters of one family member (no rays).

    Attributes
    ----------
    seed : int
    n_rays : int
    pictures : tuple of str
        scikit-image names, one per picture (empty for pure noise).
    distances : tuple of float
        Signed refocus distance (m) of each picture.
    widths : tuple of float
        Picture widths (m).
    half_angles : tuple of float
        Cone half-angle of each picture (rad).
    laws : tuple of str
    offsets : tuple of (float, float)
        Picture centres (m).
    shares : tuple of float
        Fraction of the rays each picture holds (sum 1).
    layout : str
    finest_dof : float
        Depth of field (m) the separations were drawn in (:func:`finest_depth_of_field`).
    separations_dof : tuple of float
        Drawn neighbour separations in ``finest_dof`` (one fewer than pictures).
    """

    seed: int
    n_rays: int
    pictures: tuple[str, ...]
    distances: tuple[float, ...]
    widths: tuple[float, ...]
    half_angles: tuple[float, ...]
    laws: tuple[str, ...]
    offsets: tuple[tuple[float, float], ...]
    shares: tuple[float, ...]
    layout: str
    finest_dof: float
    separations_dof: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)


@dataclass(frozen=True)
class FamilyField:
    """One built member: its light field, the truth and the spec it came from."""

    lightfield: LightField
    truth: tuple[TruthImage, ...]
    spec: FieldSpec


def theta_rms(half_angle: float, law: str) -> float:
    """R.m.s. ray slope per axis (rad) of a cone law: ``θmax/√6`` (reference, ``|θ|`` uniform
    in ``[0, θmax]``), ``tan θmax / 2`` (uniform over the disk of slopes)."""
    return half_angle / np.sqrt(6.0) if law == "reference" else float(np.tan(half_angle)) / 2


def finest_depth_of_field(extent: float, half_angles: tuple[float, ...],
                          laws: tuple[str, ...]) -> float:
    """Depth of field (m) of a :data:`FINEST_PIXELS`-px refocus over ``extent`` (m): pixel over
    the pooled r.m.s. slope of the pictures' cones."""
    rms = float(np.sqrt(np.mean([theta_rms(a, lw) ** 2 for a, lw in
                                 zip(half_angles, laws, strict=True)])))
    return extent / FINEST_PIXELS / rms


def _log_uniform(gen: np.random.Generator, lo: float, hi: float, size=None):
    return np.exp(gen.uniform(np.log(lo), np.log(hi), size))


def _layout(gen: np.random.Generator, layout: str, widths: np.ndarray
            ) -> tuple[list[tuple[float, float]], float]:
    """Picture centres (m) for ``layout`` and the lateral extent (m) they cover."""
    n = widths.size
    if layout == "concentric":
        return [(0.0, 0.0)] * n, float(widths.max())
    if layout == "offset":
        off = gen.uniform(-0.4, 0.4, (n, 2)) * widths[:, None]
        ext = float(np.max(np.abs(off).max(axis=1) * 2 + widths))
        return [(float(a), float(b)) for a, b in off], ext
    gaps = gen.uniform(0.05, 0.3, n) * widths           # side by side, never overlapping
    right = np.cumsum(widths + gaps)
    centres = right - gaps - widths / 2
    centres -= (centres[0] + centres[-1]) / 2
    ext = float(centres[-1] - centres[0] + widths[0] / 2 + widths[-1] / 2)
    return [(float(c), 0.0) for c in centres], ext


def draw_spec(seed: int, *, n_rays_range: tuple[int, int] = N_RAYS,
              n_pictures: int | None = None) -> FieldSpec:
    """Draw the parameters of family member ``seed`` (see the module notes).

    Parameters
    ----------
    seed : int
    n_rays_range : (int, int)
        Range of total rays (log-uniform).
    n_pictures : int, optional
        Force the number of pictures (0-8); default drawn.
    """
    gen = np.random.default_rng([seed, 9])
    lo, hi = (positive_int("n_rays_range", v) for v in n_rays_range)
    n_rays = int(_log_uniform(gen, lo, max(lo, hi)))
    n = (0 if gen.random() < P_NOISE else int(gen.integers(1, 9))) if n_pictures is None \
        else int(n_pictures)
    if not 0 <= n <= 8:
        raise ValueError(f"n_pictures must be 0..8, got {n_pictures!r}")
    if n == 0:
        return FieldSpec(seed, n_rays, (), (), (), (), (), (), (), "noise", float("nan"), ())
    names = tuple(str(p) for p in gen.choice(PICTURES, n, replace=n > len(PICTURES)))
    base = float(_log_uniform(gen, *HALF_ANGLE))
    angles = np.clip(base * gen.uniform(*SPREAD_FACTOR, n), *HALF_ANGLE)
    laws = tuple(str(v) for v in gen.choice(LAWS, n))
    widths = _log_uniform(gen, *WIDTH, n) if gen.random() < 0.5 else \
        np.full(n, _log_uniform(gen, *WIDTH))
    layout = str(gen.choice(LAYOUTS))
    offsets, extent = _layout(gen, layout, widths)
    dof = finest_depth_of_field(extent, tuple(angles), laws)
    nearest = float(_log_uniform(gen, *NEAREST_DEPTH))
    # every depth within NEAREST_DEPTH[1]: fewer pictures where the depth of field is too long
    # for all of them, and no separation longer than the room left allows
    room = NEAREST_DEPTH[1] - nearest
    n = max(1, min(n, 1 + int(room / (SEPARATION_DOF[0] * dof))))
    names, angles, laws, widths = names[:n], angles[:n], laws[:n], widths[:n]
    offsets = offsets[:n]
    seps = _log_uniform(gen, *SEPARATION_DOF, n - 1)
    if n > 1 and seps.sum() * dof > room:
        seps = np.maximum(seps * room / (seps.sum() * dof), SEPARATION_DOF[0])
    while seps.size and seps.sum() * dof > room:     # the floor left it too long: fewer
        seps = seps[:-1]
    n = seps.size + 1
    names, angles, laws, widths = names[:n], angles[:n], laws[:n], widths[:n]
    offsets = offsets[:n]
    rel = np.concatenate([[0.0], np.cumsum(seps * dof)])
    # both signs: the run lies before or behind the recording plane, or (30 %) across it,
    # split in the middle of a gap of at least 2·NEAREST_DEPTH[0]
    d = nearest + rel
    wide = np.flatnonzero(np.diff(rel) >= 2 * NEAREST_DEPTH[0])
    if wide.size and gen.random() < 0.3:
        a = int(gen.choice(wide))
        d = rel - (rel[a] + rel[a + 1]) / 2
    if gen.random() < 0.5:
        d = -d
    shares = SHARE[0] + (1 - SHARE[0] * n) * gen.dirichlet(np.ones(n))
    d = d[gen.permutation(n)]                    # which picture sits at which depth is random
    return FieldSpec(seed, n_rays, names, tuple(float(v) for v in d),
                     tuple(float(w) for w in widths), tuple(float(a) for a in angles), laws,
                     tuple(offsets), tuple(float(s) for s in shares),
                     layout, float(dof), tuple(float(s) for s in seps))


def field_spec(seed: int, n_rays: int, pictures: tuple[str, ...],
               distances: tuple[float, ...], *, widths: tuple[float, ...],
               half_angles: tuple[float, ...], laws: tuple[str, ...],
               shares: tuple[float, ...],
               offsets: tuple[tuple[float, float], ...] | None = None) -> FieldSpec:
    """A :class:`FieldSpec` with every parameter given (none drawn), for :func:`make_field`.

    The layout is ``"concentric"`` when every offset is zero, else ``"offset"``; the finest
    depth of field and the neighbour separations in it are derived as :func:`draw_spec` does.

    Parameters
    ----------
    seed : int
        Seeds the rays :func:`make_field` draws (and names the member).
    n_rays : int
        Total rays (> 0).
    pictures : tuple of str
        Names from :data:`PICTURES`, one per picture (at least one).
    distances : tuple of float
        Signed refocus distance (m) of each picture (finite, non-zero).
    widths : tuple of float
        Picture widths (m, > 0).
    half_angles : tuple of float
        Cone half-angle of each picture (rad, in (0, π/2)).
    laws : tuple of str
        Angle law of each picture, from :data:`LAWS`.
    shares : tuple of float
        Fraction of the rays each picture holds (> 0, summing to 1 within 1e-9).
    offsets : tuple of (float, float), optional
        Picture centres (m); default all at the axis (concentric).
    """
    n_rays = positive_int("n_rays", n_rays)
    n = len(pictures)
    if n == 0:
        raise ValueError("pictures must name at least one picture, got ()")
    offsets = ((0.0, 0.0),) * n if offsets is None else tuple(offsets)
    for name, v in (("distances", distances), ("widths", widths),
                    ("half_angles", half_angles), ("laws", laws), ("shares", shares),
                    ("offsets", offsets)):
        if len(v) != n:
            raise ValueError(f"{name} must have one entry per picture ({n}), got {v!r}")
    bad = [p for p in pictures if p not in PICTURES]
    if bad:
        raise ValueError(f"pictures must be from PICTURES, got {bad!r}")
    bad = [lw for lw in laws if lw not in LAWS]
    if bad:
        raise ValueError(f"laws must be from {LAWS!r}, got {bad!r}")
    d = tuple(finite_scalar("distances", v) for v in distances)
    if 0.0 in d:
        raise ValueError(f"distances must be non-zero, got {distances!r}")
    w = np.array([positive_scalar("widths", v) for v in widths])
    a = tuple(positive_scalar("half_angles", v) for v in half_angles)
    if max(a) >= np.pi / 2:
        raise ValueError(f"half_angles must be below pi/2 rad, got {half_angles!r}")
    sh = tuple(positive_scalar("shares", v) for v in shares)
    if abs(sum(sh) - 1.0) > 1e-9:
        raise ValueError(f"shares must sum to 1, got {shares!r} (sum {sum(sh)!r})")
    off = np.array([[finite_scalar("offsets", c) for c in o] for o in offsets]).reshape(n, 2)
    extent = float(np.max(np.abs(off).max(axis=1) * 2 + w))
    dof = finest_depth_of_field(extent, a, tuple(laws))
    seps = tuple(float(g) / dof for g in np.diff(np.sort(d)))
    return FieldSpec(int(seed), n_rays, tuple(pictures), d, tuple(float(v) for v in w), a,
                     tuple(laws), tuple((float(x), float(y)) for x, y in off), sh,
                     "concentric" if not off.any() else "offset", float(dof), seps)


@lru_cache(maxsize=32)
def _picture(name: str) -> np.ndarray:
    img = skimage_picture(name)
    step = max(1, int(np.ceil(max(img.shape[:2]) / PICTURE_SIDE)))
    return np.ascontiguousarray(img[::step, ::step])


def make_field(spec: FieldSpec | int, **draw: Any) -> FamilyField:
    """Build the rays of a family member (from its spec, or from a seed via :func:`draw_spec`).

    Pure-noise members are :func:`paraxial.lightfield.noise_lightfield` with a spread and an
    angle drawn from the same seed.
    """
    spec = draw_spec(spec, **draw) if isinstance(spec, int | np.integer) else spec
    gen = np.random.default_rng([spec.seed, 17])
    if not spec.pictures:
        spread = float(_log_uniform(gen, *WIDTH)) / 2
        angle = float(_log_uniform(gen, *HALF_ANGLE)) / 2
        lf = noise_lightfield(spec.n_rays, rng=gen, spread=spread, angle=angle)
        return FamilyField(lf, (), spec)
    pics = [_picture(p) for p in spec.pictures]
    names = [f"{p} #{i + 1}" for i, p in enumerate(spec.pictures)]
    out = synthesize(pics, list(spec.distances), n_rays=spec.n_rays, rng=gen,
                     widths=list(spec.widths), max_angle=list(spec.half_angles),
                     law=list(spec.laws), offsets=list(spec.offsets),
                     shares=np.asarray(spec.shares), names=names)
    lf = LightField(out.lightfield.rays, source=f"family member {spec.seed}",
                    layout="synthetic")
    return FamilyField(lf, out.truth, spec)
