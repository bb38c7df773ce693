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

What a real capture (a plenoptic camera, a rendered light field) holds beside its pictures,
each drawn with its own probability for members with pictures (``realism=True``, the default;
from a generator of its own, ``default_rng([seed, 1])``, so that every parameter above is the
same with it on or off, and ``realism=False`` gives the family as it was before):

* **stray light** (:data:`P_STRAY`, share :data:`STRAY_SHARE` of all rays, Gaussian positions
  of :data:`STRAY_SPREAD` times the extent, twice :func:`reach`, slopes over the widest
  cone): flare and veiling glare put light from no picture everywhere; a finder must not
  read its smooth envelope as a picture, and each picture's share of the file shrinks by it;
* **an exit pupil at finite distance** (:data:`P_PUPIL`; one plane beyond every picture, on
  either side; slope tilt ``−x/z_pupil``, ``z_pupil`` the pupil's distance from the picture,
  reaching :data:`PUPIL_TILT` of the mean half-angle at the extent's edge for the nearest
  picture): a real main lens is not telecentric, so the cone's centre turns with position
  and every picture's chief rays cross in the pupil's plane, where the light gathers into
  the pupil's disk;
* **vignetting** (:data:`P_VIGNETTE` of the tilted members; slopes clipped at
  :data:`ACCEPTANCE` times the widest cone's largest slope): near the edge the tilted cone is
  cut by the lens's rim, so a picture's edges darken and lose one side of their cone;
* **lenslet-quantised positions** (:data:`P_LENSLET`; pitch :data:`LENSLET_PITCH` of the
  finest pixel): a plenoptic camera records a ray by its lenslet, so positions lie on a grid.

Not drawn: quantised angles (a plenoptic camera's sub-aperture grid of ~10 steps limits its
refocus range to ~10 depths of field around its focus, and the family's depths reach 60 and
more, so the truth would list pictures the rays cannot show); pictures cut by the search
window (the window is the rays' own 99 % square, so it holds every picture's core); per-ray
intensity noise (the finders count rays, they do not weigh them).

:func:`draw_spec` draws the parameters only (cheap),
:func:`paraxial.lightfield.family_spec.field_spec` states them explicitly (for benches that
set the separations and shares themselves), :func:`make_field` builds the rays (float32,
vectorised, through :func:`paraxial.lightfield.synthesize`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from .._validate import positive_int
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
#: Realism (module notes): probability of stray light and the range of its share of all rays.
P_STRAY = 0.5
STRAY_SHARE = (0.0, 0.2)
#: Standard deviation of the stray positions per axis, in the pictures' extent.
STRAY_SPREAD = (0.25, 0.5)
#: Probability of an exit pupil at finite distance, and its slope tilt at the extent's edge
#: over the pictures' mean half-angle (log-uniform, either sign).
P_PUPIL = 0.5
PUPIL_TILT = (0.1, 1.0)
#: Probability, given a tilt, of vignetting, and its acceptance over the widest cone's largest
#: slope (1: the untilted cone just passes).
P_VIGNETTE = 0.5
ACCEPTANCE = (1.0, 1.5)
#: Probability of lenslet-quantised positions and the pitch over the finest pixel
#: (extent / :data:`FINEST_PIXELS`).
P_LENSLET = 0.3
LENSLET_PITCH = (0.2, 0.5)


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
    stray_share : float
        Probability that a ray is stray light (0: none); the pictures share the rest.
    stray_spread : float or None
        Standard deviation (m) of the stray positions.
    pupil_distance : float or None
        Signed refocus distance (m) of the exit pupil's plane (None: telecentric).
    acceptance : float or None
        Largest slope norm (rad) a picture ray keeps (None: no vignetting).
    lenslet_pitch : float or None
        Pitch (m) of the grid the recorded positions are snapped to (None: continuous).

    The last five default to "off", the family before its realism; :meth:`to_dict` leaves
    them out when off, so an old member's dict (and the naive cache's key,
    compare/parts/light_field/family.py ``cached_naive``) is what it was.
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
    stray_share: float = 0.0
    stray_spread: float | None = None
    pupil_distance: float | None = None
    acceptance: float | None = None
    lenslet_pitch: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the realism fields only where on)."""
        d = asdict(self)
        for k, off in REALISM_OFF.items():
            if d[k] == off:
                del d[k]
        return d

    @property
    def realism(self) -> dict[str, Any]:
        """The realism fields (module notes) that are on."""
        return {k: getattr(self, k) for k, off in REALISM_OFF.items()
                if getattr(self, k) != off}


#: The realism fields of :class:`FieldSpec` and their "off" values.
REALISM_OFF: dict[str, Any] = {"stray_share": 0.0, "stray_spread": None,
                               "pupil_distance": None, "acceptance": None,
                               "lenslet_pitch": None}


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


def reach(offsets: tuple[tuple[float, float], ...], widths: tuple[float, ...]) -> float:
    """Half-extent (m) the realism is scaled by: the farthest a picture's square reaches from
    the axis along x or y, ``max(max(|ox|, |oy|) + w/2)``."""
    return max(max(abs(o[0]), abs(o[1])) + w / 2 for o, w in zip(offsets, widths, strict=True))


def _realism(seed: int, extent: float, half_angles: np.ndarray, laws: tuple[str, ...],
             distances: np.ndarray) -> dict[str, Any]:
    """The realism fields of member ``seed`` (module notes), from their own generator; each
    value is drawn whether its feature is on or not, so one feature's coin leaves the others'
    values alone. ``extent`` (m) is twice :func:`reach`."""
    gen = np.random.default_rng([seed, 1])
    on = gen.random(4) < (P_STRAY, P_PUPIL, P_VIGNETTE, P_LENSLET)
    share = float(gen.uniform(*STRAY_SHARE))
    spread = float(gen.uniform(*STRAY_SPREAD)) * extent
    tilt = float(_log_uniform(gen, *PUPIL_TILT)) * (1.0 if gen.random() < 0.5 else -1.0)
    accept = float(gen.uniform(*ACCEPTANCE))
    pitch = float(gen.uniform(*LENSLET_PITCH)) * extent / FINEST_PIXELS
    slope = max(float(np.tan(a)) if lw == "uniform" else float(a)
                for a, lw in zip(half_angles, laws, strict=True))
    out: dict[str, Any] = {}
    if on[0] and share > 0:
        out.update(stray_share=share, stray_spread=spread)
    if on[1]:
        z = extent / 2 / (abs(tilt) * float(np.mean(half_angles)))
        out["pupil_distance"] = (float(np.max(distances)) + z if tilt > 0
                                 else float(np.min(distances)) - z)
        if on[2]:
            out["acceptance"] = accept * slope
    if on[3]:
        out["lenslet_pitch"] = pitch
    return {k: float(v) for k, v in out.items()}


def draw_spec(seed: int, *, n_rays_range: tuple[int, int] = N_RAYS,
              n_pictures: int | None = None, realism: bool = True) -> FieldSpec:
    """Draw the parameters of family member ``seed`` (see the module notes).

    Parameters
    ----------
    seed : int
    n_rays_range : (int, int)
        Range of total rays (log-uniform).
    n_pictures : int, optional
        Force the number of pictures (0-8); default drawn.
    realism : bool
        Draw stray light, a finite exit pupil, vignetting and lenslet positions (module
        notes); ``False`` gives the family as it was before them (every other parameter is
        the same either way). Pure-noise members have none.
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
    extra = _realism(seed, 2 * reach(tuple(offsets), tuple(widths)), angles, laws, d) \
        if realism else {}
    return FieldSpec(seed, n_rays, names, tuple(float(v) for v in d),
                     tuple(float(w) for w in widths), tuple(float(a) for a in angles), laws,
                     tuple(offsets), tuple(float(s) for s in shares),
                     layout, float(dof), tuple(float(s) for s in seps), **extra)


@lru_cache(maxsize=32)
def _picture(name: str) -> np.ndarray:
    img = skimage_picture(name)
    step = max(1, int(np.ceil(max(img.shape[:2]) / PICTURE_SIDE)))
    return np.ascontiguousarray(img[::step, ::step])


def make_field(spec: FieldSpec | int, **draw: Any) -> FamilyField:
    """Build the rays of a family member (from its spec, or from a seed via :func:`draw_spec`).

    Pure-noise members are :func:`paraxial.lightfield.noise_lightfield` with a spread and an
    angle drawn from the same seed. The truth lists the pictures only: stray rays belong to
    none, so ``sum(t.n_rays for t in truth)`` is the file's rays less the stray ones.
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
                     shares=np.asarray(spec.shares), names=names,
                     **spec.realism)
    lf = LightField(out.lightfield.rays, source=f"family member {spec.seed}",
                    layout="synthetic")
    return FamilyField(lf, out.truth, spec)
