"""Which physical effects a scene calls for, each with its size and the reason.

:func:`plan` looks at a :class:`~paraxial.scene.Scene` (and the angle law an engine will use)
and returns an :class:`EffectPlan`: one :class:`Effect` per name below, each with a
magnitude, a unit, whether it is *needed* (magnitude above its threshold) and whether the
engines *model* it. Engines honour the plan (the paraxial renderer skips the occlusion pass
without overlapping footprints, images every ray to its ideal point — a pinhole — when no
object is blurred beyond the threshold, bins one channel for grey scenes); effects that are
needed but not modelled become :attr:`EffectPlan.warnings`, with their size. How to sample
(forward from the pictures, or sensor-side per pixel) is the planner's sampler verdict,
:func:`paraxial.sampling.choose_sampler`, made from the same geometry.

Effects and their default thresholds
------------------------------------
``defocus``
    Largest blur-disk radius ``R = a·z2·|1/s − 1/d|`` over the objects
    (:func:`paraxial.dof.coc_radius`), in sensor pixels; needed above
    ``blur_threshold_px = 0.5`` px (a blur radius of half a pixel moves light by less than
    a pixel, and the pixel box itself has an rms radius of 0.41 px).
``occlusion``
    Whether the region a farther object's rays cross on a nearer object's plane (its
    emitting box, scaled toward the aperture, grown by the aperture — see
    :func:`footprint_overlaps`) meets the nearer object's non-transparent box. Magnitude:
    the overlap area mapped onto the sensor, in px²; needed when > 0.
``vignetting``
    Aperture clipping of off-axis cones. The ``"aperture"`` law aims every ray into the
    aperture (magnitude 0), and a single thin lens with its stop at the lens has no
    mechanical vignetting. The cone laws emit cones about +z: magnitude is the largest
    fraction of the aperture that some emitting point's cone does not reach (0 when the
    cone half-angle covers it, as the renderer's default does); for ``"reference"`` the
    reason also gives the law's own brightness fall-off across the field. Needed above
    ``vignetting_threshold = 1e-3``.
``diffraction``
    Airy first-zero radius ``1.22·λ·N_w`` with the working f-number ``N_w = z2/(2a)``
    (``= N·z2/f``), in pixels; needed above ``diffraction_threshold_px = 0.5``. Not
    modelled: a warning when needed.
``color``
    Largest ``|3·c − 1|`` over the chromaticities ``c = RGB/(R+G+B)`` of all emitting
    texels (0 for a grey scene); needed above ``color_threshold = 1e-3``. When not needed,
    one channel is traced.
``paraxial_error``
    The largest ray angle θ in the system (object side: from an object's outermost
    emitting point to the far aperture edge; image side: from the aperture edge to the
    sensor corner) and the relative error ``1 − sin θ/θ`` of ``sin θ ≈ θ`` it implies
    (the reason also gives ``tan θ/θ − 1`` and the ``cos⁴θ`` fall-off neither engine
    models); needed above ``paraxial_error_threshold = 1e-3``. Not modelled: a warning.
``aberration``
    With ``lens=`` a :class:`~paraxial.lens.Prescription` in place of the ideal thin lens:
    the largest third-order blur beyond the paraxial CoC over the objects, in pixels
    (:func:`paraxial.lens.aberration_effect.aberration_effect`); needed when it exceeds
    ``blur_threshold_px`` *and* ``aberration_threshold = 0.05`` of the CoC. Without a lens
    its magnitude is 0. Not modelled by the paraxial engine: a warning when needed.

Examples
--------
>>> from paraxial.scene import Scene, Sensor, ThinLens, uniform_picture
>>> sc = Scene(ThinLens(0.2, 8.0), 2.0, Sensor(0.025, 64),
...            (uniform_picture(0.5, (8, 8), 0.05, 2.0),))
>>> p = plan(sc)
>>> p.needed("defocus"), p.needed("occlusion"), p.needed("color")
(False, False, False)
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import finite_scalar, positive_scalar
from .dof import coc_radius
from .rays import LAWS, TexelTable, check_law, texel_table
from .scene import Picture, Scene

EFFECT_NAMES: tuple[str, ...] = ("defocus", "occlusion", "vignetting", "diffraction", "color",
                                 "paraxial_error", "aberration")


@dataclass(frozen=True)
class Effect:
    """One effect's verdict.

    Attributes
    ----------
    name : str
    needed : bool
        Whether an engine must simulate it for this scene (magnitude above threshold).
    magnitude : float
        Its size in ``unit``.
    unit : str
    reason : str
        One sentence with the numbers behind the verdict.
    modelled : bool
        Whether the engines can simulate it at all.
    threshold : float or None
        The threshold ``magnitude`` was compared with.
    switched_off : bool
        True when :meth:`EffectPlan.without` forced it off (for A/B tests).
    """

    name: str
    needed: bool
    magnitude: float
    unit: str
    reason: str
    modelled: bool
    threshold: float | None = None
    switched_off: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class EffectPlan:
    """The effects a scene calls for (see the module notes).

    Attributes
    ----------
    effects : dict of str to Effect
        One entry per name in :data:`EFFECT_NAMES`.
    law : str
        The angle law the plan was made for.
    settings : dict
        Thresholds and wavelength used.
    """

    effects: dict[str, Effect]
    law: str = "aperture"
    settings: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [n for n in EFFECT_NAMES if n not in self.effects]
        if missing:
            raise ValueError(f"effects is missing {missing}")

    def needed(self, name: str) -> bool:
        """Whether effect ``name`` is needed (and not switched off)."""
        if name not in self.effects:
            raise ValueError(f"name must be one of {EFFECT_NAMES}, got {name!r}")
        return self.effects[name].needed

    def without(self, *names: str) -> EffectPlan:
        """A copy with the named effects switched off (``needed=False``), for A/B tests."""
        eff = dict(self.effects)
        for n in names:
            if n not in eff:
                raise ValueError(f"names must be among {EFFECT_NAMES}, got {n!r}")
            e = eff[n]
            eff[n] = dataclasses.replace(e, needed=False, switched_off=True,
                                         reason=e.reason + " [switched off]")
        return dataclasses.replace(self, effects=eff)

    @property
    def ran(self) -> list[str]:
        """Effects an engine honouring this plan simulates: needed and modelled."""
        return [n for n, e in self.effects.items() if e.needed and e.modelled]

    @property
    def warnings(self) -> list[str]:
        """Needed effects that no engine models, with their size."""
        return [f"{e.name} not modelled: {e.magnitude:.3g} {e.unit} "
                f"(threshold {e.threshold:.3g}) — {e.reason}"
                for e in self.effects.values() if e.needed and not e.modelled]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary: effects, law, settings, ran and warnings."""
        return {"law": self.law, "settings": dict(self.settings),
                "effects": {n: e.to_dict() for n, e in self.effects.items()},
                "ran": self.ran, "warnings": self.warnings}


# --- geometry shared with the renderer ------------------------------------------------------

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


def _reach(bounds: tuple[float, float, float, float]) -> float:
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
    one footprint test: :func:`plan` reports it and :func:`paraxial.rendering.render` skips the
    occlusion pass for pairs it does not list.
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
    r = _reach(emitting_table(picture).bounds)
    reach = (scene.lens.aperture_radius + r) / picture.distance
    return math.atan(reach) if law == "uniform" else min(reach, 1.5)


def _uncovered_fraction(offset: float, rho: float, a: float) -> float:
    """Fraction of the disk (radius ``a``, centre 0) outside a disk (``rho``) at ``offset``."""
    if offset + a <= rho:
        return 0.0
    if offset >= rho + a:
        return 1.0
    if offset + rho <= a:
        return 1.0 - (rho / a) ** 2
    d, r1, r2 = offset, a, rho
    c1 = np.clip((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0, 1.0)
    c2 = np.clip((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0, 1.0)
    lens = (r1 * r1 * math.acos(c1) + r2 * r2 * math.acos(c2)
            - 0.5 * math.sqrt(max(0.0, (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2)
                                  * (d + r1 + r2))))
    return float(1.0 - lens / (math.pi * a * a))


def _reference_transmission(offset: float, d: float, a: float, max_angle: float,
                            n: int = 20000) -> float:
    """Fraction of a reference-law cone from a point at ``offset`` that enters the aperture."""
    g = np.random.default_rng(12345)
    theta = np.arcsin(g.random(n) * math.sin(max_angle))
    phi = g.random(n) * 2 * math.pi
    u = offset + d * theta * np.cos(phi)
    v = d * theta * np.sin(phi)
    return float(np.mean(u * u + v * v <= a * a))


def plan(scene: Scene, *, blur_threshold_px: float = 0.5, diffraction_threshold_px: float = 0.5,
         paraxial_error_threshold: float = 1e-3, wavelength: float = 550e-9,
         color_threshold: float = 1e-3, vignetting_threshold: float = 1e-3,
         law: str = "aperture", max_angle: float | None = None, lens: Any = None,
         aberration_threshold: float = 0.05) -> EffectPlan:
    """The effects ``scene`` calls for, with magnitudes (see the module notes for each).

    Parameters
    ----------
    scene : Scene
    blur_threshold_px : float
        Defocus is needed when the largest blur radius exceeds this (sensor pixels).
    diffraction_threshold_px : float
        Diffraction is needed when the Airy radius exceeds this (sensor pixels).
    paraxial_error_threshold : float
        The paraxial error is needed when ``1 − sin θ/θ`` exceeds this.
    wavelength : float
        Wavelength (m) for the Airy radius.
    color_threshold : float
        Colour is needed when some texel's ``|3·c − 1|`` exceeds this.
    vignetting_threshold : float
        Cone clipping is needed when some point's cone misses more than this fraction of
        the aperture.
    law : {"reference", "uniform", "aperture"}
        The angle law the engine will use.
    max_angle : float, optional
        Cone half-angle (rad) of a cone law; default: the renderer's covering cone.
    lens : paraxial.lens.Prescription, optional
        A real lens to judge the ``aberration`` effect for (scaled to the scene's focal
        length and f-number); default the ideal thin lens.
    aberration_threshold : float
        Aberration is needed only when its excess blur exceeds this fraction of the CoC.

    Returns
    -------
    EffectPlan
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a Scene, got {type(scene).__name__}")
    law = check_law(law)
    real_lens = lens  # ``lens`` names the scene's thin lens below
    blur_t = positive_scalar("blur_threshold_px", blur_threshold_px)
    diff_t = positive_scalar("diffraction_threshold_px", diffraction_threshold_px)
    par_t = positive_scalar("paraxial_error_threshold", paraxial_error_threshold)
    lam = positive_scalar("wavelength", wavelength)
    col_t = finite_scalar("color_threshold", color_threshold)
    vig_t = finite_scalar("vignetting_threshold", vignetting_threshold)
    if col_t < 0 or vig_t < 0:
        raise ValueError("color_threshold and vignetting_threshold must be >= 0")
    lens, sensor = scene.lens, scene.sensor
    f, n_f, s = lens.f, lens.f_number, scene.focus_distance
    a, z2, pitch = lens.aperture_radius, scene.sensor_distance, sensor.pixel_pitch
    objs = scene.objects
    eff: dict[str, Effect] = {}

    # defocus
    radii = [float(coc_radius(f, n_f, s, o.distance)) for o in objs]
    i = int(np.argmax(radii))
    r_px = radii[i] / pitch
    eff["defocus"] = Effect(
        "defocus", r_px > blur_t, r_px, "px",
        f"largest blur radius R = {radii[i] * 1e6:.3g} µm ({objs[i].name!r} at "
        f"{objs[i].distance:g} m, focus {s:g} m, f/{n_f:g}) = {r_px:.3g} px vs threshold "
        f"{blur_t:g} px", True, blur_t)

    # occlusion
    ov = footprint_overlaps(scene)
    area = float(sum(o.area_px2 for o in ov))
    if ov:
        pairs = ", ".join(f"{objs[o.near].name!r} in front of {objs[o.far].name!r}" for o in ov)
        why = f"footprints overlap ({pairs}; {area:.4g} px² on the sensor)"
    elif len(objs) == 1:
        why = "a single object: nothing to occlude"
    else:
        why = "no farther object's ray footprint meets a nearer object's opaque box"
    eff["occlusion"] = Effect("occlusion", bool(ov), area, "px²", why, True, 0.0)

    # vignetting (cone clipping)
    if law == "aperture":
        eff["vignetting"] = Effect(
            "vignetting", False, 0.0, "fraction",
            "the aperture law aims every ray at a point of the aperture, and a thin lens with "
            "its stop at the lens has no mechanical vignetting (cos⁴ fall-off: see "
            "paraxial_error)", True, vig_t)
    else:
        worst, worst_name, falloff = 0.0, "", 0.0
        for o in objs:
            tab = emitting_table(o)
            if tab.weight.size == 0:
                continue
            m = cone_half_angle(scene, o, law, max_angle)
            rho = o.distance * (math.tan(m) if law == "uniform" else m)
            r = _reach(tab.bounds)
            frac = _uncovered_fraction(r, rho, a)
            if frac > worst:
                worst, worst_name = frac, o.name
            if law == "reference":
                t0 = _reference_transmission(0.0, o.distance, a, m)
                t1 = _reference_transmission(r, o.distance, a, m)
                if t0 > 0:
                    falloff = max(falloff, 1.0 - t1 / t0)
        why = (f"{law} law cones about +z: the worst point ({worst_name!r}) misses "
               f"{worst:.3g} of the aperture" if worst > 0 else
               f"{law} law cones about +z cover the aperture from every emitting point")
        if law == "reference":
            why += (f"; the law's centre-peaked cone sends {falloff:.3g} less light into the "
                    "aperture from the outermost point than from the axis")
        mag = max(worst, falloff)
        eff["vignetting"] = Effect("vignetting", mag > vig_t, mag, "fraction", why, True, vig_t)

    # diffraction
    n_w = z2 / (2.0 * a)
    airy = 1.22 * lam * n_w
    airy_px = airy / pitch
    eff["diffraction"] = Effect(
        "diffraction", airy_px > diff_t, airy_px, "px",
        f"Airy radius 1.22·λ·N_w = {airy * 1e6:.3g} µm (λ = {lam * 1e9:.0f} nm, working "
        f"f-number N_w = z2/(2a) = {n_w:.3g}) = {airy_px:.3g} px vs threshold {diff_t:g} px",
        False, diff_t)

    # colour
    devs = [emitting_table(o).max_chroma_deviation for o in objs]
    dev = float(max(devs))
    eff["color"] = Effect(
        "color", dev > col_t, dev, "relative",
        "all objects are grey (R = G = B)" if dev == 0 else
        f"largest chromaticity deviation from grey |3·c − 1| = {dev:.3g} "
        f"({objs[int(np.argmax(devs))].name!r}) vs threshold {col_t:g}", True, col_t)

    # paraxial error
    theta_obj, obj_name = 0.0, ""
    for o in objs:
        r = _reach(emitting_table(o).bounds)
        th = math.atan((r + a) / o.distance)
        if th > theta_obj:
            theta_obj, obj_name = th, o.name
    theta_img = math.atan((a + sensor.width / math.sqrt(2.0)) / z2)
    theta = max(theta_obj, theta_img)
    sin_err = 1.0 - math.sin(theta) / theta
    tan_err = math.tan(theta) / theta - 1.0
    cos4 = 1.0 - math.cos(math.atan(sensor.width / math.sqrt(2.0) / z2)) ** 4
    where = "image side (aperture edge to sensor corner)" if theta_img >= theta_obj else \
        f"object side ({obj_name!r})"
    eff["paraxial_error"] = Effect(
        "paraxial_error", sin_err > par_t, sin_err, "relative",
        f"largest ray angle {theta:.4g} rad ({math.degrees(theta):.3g}°, {where}): "
        f"1 − sin θ/θ = {sin_err:.3g}, tan θ/θ − 1 = {tan_err:.3g}; cos⁴ fall-off at the "
        f"sensor corner {cos4:.3g} (unmodelled by both engines) vs threshold {par_t:g}",
        False, par_t)
    from .lens.aberration_effect import aberration_effect

    ab_t = finite_scalar("aberration_threshold", aberration_threshold)
    if ab_t < 0:
        raise ValueError(f"aberration_threshold must be >= 0, got {ab_t!r}")
    eff["aberration"] = aberration_effect(scene, real_lens, threshold_px=blur_t,
                                          relative_threshold=ab_t)
    settings = {"blur_threshold_px": blur_t, "diffraction_threshold_px": diff_t,
                "paraxial_error_threshold": par_t, "wavelength": lam,
                "color_threshold": col_t, "vignetting_threshold": vig_t,
                "aberration_threshold": ab_t}
    if max_angle is not None:
        settings["max_angle"] = float(max_angle)
    return EffectPlan(effects=eff, law=law, settings=settings)


__all__ = ["EFFECT_NAMES", "LAWS", "Effect", "EffectPlan", "Overlap", "cone_half_angle",
           "emitting_table", "footprint_overlaps", "opaque_bounds", "plan"]
