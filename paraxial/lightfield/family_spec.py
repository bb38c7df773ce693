"""A family member's parameters stated explicitly, for benches that set the separations and
shares themselves (:func:`field_spec`); :func:`paraxial.lightfield.family.make_field` builds
its rays."""

from __future__ import annotations

import numpy as np

from .._validate import finite_scalar, positive_int, positive_scalar
from .family import LAWS, PICTURES, FieldSpec, finest_depth_of_field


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
