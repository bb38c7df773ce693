"""The three special rays of a thin-lens ray diagram, traced with the ABCD matrices.

Geometry of the diagram (metres): the lens is the plane ``z = 0``, light goes toward +z, the
object point ``P1 = (−z1, y1)`` stands in front of it, the front focal point is
``F = (−f, 0)`` and the back focal point ``F' = (+f, 0)`` (for ``f < 0`` they swap sides).

The rays leave ``P1`` with these angles and are then only ever *propagated*
(:func:`paraxial.system.propagate` with ``free_space`` and ``thin_lens``): no point of a
polyline is placed by hand geometry.

* ``parallel`` — ``θ = 0``; leaves the lens through ``F'`` (or as if from it, ``f < 0``).
* ``chief`` — ``θ = −y1/z1``, aimed at the lens centre; passes undeviated.
* ``focal`` — the ray on the line through ``P1`` and ``F``, ``θ = −y1/(z1 − f)``; leaves the
  lens parallel to the axis.

Where the image is virtual the outgoing rays diverge; their back-extensions to the virtual
image ``P2`` are returned as *virtual* segments (to be drawn dashed). Virtual segments are
also added where a ray only points at a focal point without reaching it (the focal ray when
``F`` lies behind the object, and the focal points of a diverging lens).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_scalar
from .elements import free_space, thin_lens
from .imaging import imaging_system
from .system import propagate


@dataclass(frozen=True)
class Segment:
    """A straight piece of a ray from ``(z0, y0)`` to ``(z1, y1)`` (m); ``virtual`` if not light."""

    z0: float
    y0: float
    z1: float
    y1: float
    virtual: bool


@dataclass(frozen=True)
class SpecialRay:
    """One special ray: its name, a label, the state at the object and its segments.

    Attributes
    ----------
    name : str
        ``"parallel"``, ``"chief"`` or ``"focal"``.
    label : str
        A short human-readable description for legends.
    theta : float
        Angle (rad) at the object point.
    segments : tuple of Segment
        Real segments (object → lens → ``z_end``) and virtual extensions.
    """

    name: str
    label: str
    theta: float
    segments: tuple[Segment, ...]

    @property
    def real_segments(self) -> tuple[Segment, ...]:
        """The segments light actually travels (drawn solid)."""
        return tuple(s for s in self.segments if not s.virtual)

    @property
    def virtual_segments(self) -> tuple[Segment, ...]:
        """Back-extensions and construction lines carrying no light (drawn dashed)."""
        return tuple(s for s in self.segments if s.virtual)


@dataclass(frozen=True)
class SpecialRays:
    """The ray-diagram data for one object point.

    Attributes
    ----------
    z1, y1, f : float
        Object distance and height, focal length (m).
    z2, m : float
        Image distance (m) and magnification, from the matrix solve
        (:func:`paraxial.imaging.imaging_system`).
    y2 : float
        Image height ``m·y1`` (m).
    real, upright : bool
        Classification of the image.
    rays : tuple of SpecialRay
        ``parallel``, ``chief``, ``focal`` in that order.
    """

    z1: float
    y1: float
    f: float
    z2: float
    m: float
    y2: float
    real: bool
    upright: bool
    rays: tuple[SpecialRay, ...]

    def __getitem__(self, name: str) -> SpecialRay:
        for r in self.rays:
            if r.name == name:
                return r
        raise KeyError(name)

    @property
    def object_point(self) -> tuple[float, float]:
        """``P1 = (−z1, y1)`` (m)."""
        return (-self.z1, self.y1)

    @property
    def image_point(self) -> tuple[float, float]:
        """``P2 = (z2, y2)`` (m): behind the lens if real, in front if virtual."""
        return (self.z2, self.y2)

    @property
    def front_focal_point(self) -> tuple[float, float]:
        """``F = (−f, 0)``."""
        return (-self.f, 0.0)

    @property
    def back_focal_point(self) -> tuple[float, float]:
        """``F' = (f, 0)``."""
        return (self.f, 0.0)

    @property
    def kind(self) -> str:
        """``"real, inverted"``, ``"virtual, upright"``, etc."""
        return f"{'real' if self.real else 'virtual'}, {'upright' if self.upright else 'inverted'}"


def _advance(y: float, theta: float, dz: float) -> tuple[float, float]:
    yo, to = propagate(free_space(dz), np.array([y]), np.array([theta]))
    return float(yo[0]), float(to[0])


def special_rays(z1: float, y1: float, f: float, *, z_end: float | None = None) -> SpecialRays:
    """Trace the parallel, chief and focal rays from the object point ``(−z1, y1)``.

    Parameters
    ----------
    z1 : float
        Object distance (m), > 0 and ``!= f`` (at ``z1 = f`` the image is at infinity and the
        focal ray would be perpendicular to the axis).
    y1 : float
        Object height (m), non-zero.
    f : float
        Focal length (m), finite and non-zero (either sign).
    z_end : float, optional
        Where the outgoing real segments stop (m, > 0). Default: ``1.3·z2`` for a real image,
        else ``1.5·max(|f|, |z2|)``.

    Returns
    -------
    SpecialRays

    Examples
    --------
    >>> d = special_rays(0.25, 0.01, 0.1)
    >>> d.kind, round(d.z2, 6), round(d.y2, 6)
    ('real, inverted', 0.166667, -0.006667)
    >>> [s.virtual for s in special_rays(0.045, 0.01, 0.1)["chief"].segments]
    [False, False, True]
    """
    z1 = finite_scalar("z1", z1)
    y1 = finite_scalar("y1", y1)
    f = finite_scalar("f", f)
    if not z1 > 0:
        raise ValueError(f"z1 must be > 0 (a real object in front of the lens), got {z1!r}")
    if f == 0.0:
        raise ValueError("f must be non-zero, got 0.0")
    if z1 == f:
        raise ValueError(f"z1 must differ from f (z1 == f = {f!r} images to infinity)")
    if y1 == 0.0:
        raise ValueError("y1 must be non-zero (an on-axis point has no distinct special rays)")
    sol = imaging_system(z1, f)
    z2, m = sol.z2, sol.m
    if z_end is None:
        z_end = 1.3 * z2 if sol.real else 1.5 * max(abs(f), abs(z2))
    else:
        z_end = finite_scalar("z_end", z_end)
        if not z_end > 0:
            raise ValueError(f"z_end must be > 0 (behind the lens), got {z_end!r}")

    lens = thin_lens(f)
    specs = (
        ("parallel", "parallel to the axis, then through F'", 0.0),
        ("chief", "through the lens centre, undeviated", -y1 / z1),
        ("focal", "through F, then parallel to the axis", -y1 / (z1 - f)),
    )
    rays = []
    for name, label, theta0 in specs:
        segs: list[Segment] = []
        y_lens, th_in = _advance(y1, theta0, z1)  # object plane → lens plane
        segs.append(Segment(-z1, y1, 0.0, y_lens, False))
        yo, to = propagate(lens, np.array([y_lens]), np.array([th_in]))
        y_l, th_out = float(yo[0]), float(to[0])
        y_e, _ = _advance(y_l, th_out, z_end)
        segs.append(Segment(0.0, y_l, z_end, y_e, False))
        if not sol.real:  # back-extension of the outgoing ray to the virtual image
            z_back = z2
            if name == "parallel" and f < 0:
                z_back = min(z2, f)  # also show it passing through F' (in front of the lens)
            y_b, _ = _advance(y_l, th_out, z_back)
            segs.append(Segment(0.0, y_l, z_back, y_b, True))
        if name == "focal" and f > 0 and z1 < f:  # F lies behind the object: extend back to F
            y_f, _ = _advance(y1, theta0, z1 - f)
            segs.append(Segment(-z1, y1, -f, y_f, True))
        if name == "focal" and f < 0:  # aimed at F = (−f, 0) behind the lens, never gets there
            y_f, _ = _advance(y_lens, th_in, -f)
            segs.append(Segment(0.0, y_lens, -f, y_f, True))
        rays.append(SpecialRay(name=name, label=label, theta=theta0, segments=tuple(segs)))
    return SpecialRays(z1=z1, y1=y1, f=f, z2=z2, m=m, y2=m * y1, real=sol.real,
                       upright=sol.upright, rays=tuple(rays))
