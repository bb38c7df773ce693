"""One function per effect of the planner: each returns that effect's :class:`Effect`.

The magnitudes and thresholds are described in :mod:`paraxial.planning`; :func:`plan
<paraxial.planning.plan>` validates the thresholds and calls these in order.
"""

from __future__ import annotations

import math

import numpy as np

from ..dof import coc_radius
from ..scene import Scene
from .geometry import axis_reach, cone_half_angle, emitting_table, footprint_overlaps
from .records import Effect


def defocus_effect(scene: Scene, blur_t: float) -> Effect:
    """Largest blur-disk radius over the objects, in pixels, against ``blur_t`` px."""
    lens, objs = scene.lens, scene.objects
    f, n_f, s = lens.f, lens.f_number, scene.focus_distance
    pitch = scene.sensor.pixel_pitch
    radii = [float(coc_radius(f, n_f, s, o.distance)) for o in objs]
    i = int(np.argmax(radii))
    r_px = radii[i] / pitch
    return Effect(
        "defocus", r_px > blur_t, r_px, "px",
        f"largest blur radius R = {radii[i] * 1e6:.3g} µm ({objs[i].name!r} at "
        f"{objs[i].distance:g} m, focus {s:g} m, f/{n_f:g}) = {r_px:.3g} px vs threshold "
        f"{blur_t:g} px", True, blur_t)


def occlusion_effect(scene: Scene) -> Effect:
    """Sensor area (px²) where a farther object's ray footprint meets a nearer opaque box."""
    objs = scene.objects
    ov = footprint_overlaps(scene)
    area = float(sum(o.area_px2 for o in ov))
    if ov:
        pairs = ", ".join(f"{objs[o.near].name!r} in front of {objs[o.far].name!r}" for o in ov)
        why = f"footprints overlap ({pairs}; {area:.4g} px² on the sensor)"
    elif len(objs) == 1:
        why = "a single object: nothing to occlude"
    else:
        why = "no farther object's ray footprint meets a nearer object's opaque box"
    return Effect("occlusion", bool(ov), area, "px²", why, True, 0.0)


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


def vignetting_effect(scene: Scene, law: str, max_angle: float | None, vig_t: float) -> Effect:
    """Largest fraction of the aperture a cone law's cone misses (0 for the aperture law)."""
    if law == "aperture":
        return Effect(
            "vignetting", False, 0.0, "fraction",
            "the aperture law aims every ray at a point of the aperture, and a thin lens with "
            "its stop at the lens has no mechanical vignetting (cos⁴ fall-off: see "
            "paraxial_error)", True, vig_t)
    a = scene.lens.aperture_radius
    worst, worst_name, falloff = 0.0, "", 0.0
    for o in scene.objects:
        tab = emitting_table(o)
        if tab.weight.size == 0:
            continue
        m = cone_half_angle(scene, o, law, max_angle)
        rho = o.distance * (math.tan(m) if law == "uniform" else m)
        r = axis_reach(tab.bounds)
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
    return Effect("vignetting", mag > vig_t, mag, "fraction", why, True, vig_t)


def diffraction_effect(scene: Scene, lam: float, diff_t: float) -> Effect:
    """Airy first-zero radius at the working f-number, in pixels (not modelled)."""
    a, z2 = scene.lens.aperture_radius, scene.sensor_distance
    n_w = z2 / (2.0 * a)
    airy = 1.22 * lam * n_w
    airy_px = airy / scene.sensor.pixel_pitch
    return Effect(
        "diffraction", airy_px > diff_t, airy_px, "px",
        f"Airy radius 1.22·λ·N_w = {airy * 1e6:.3g} µm (λ = {lam * 1e9:.0f} nm, working "
        f"f-number N_w = z2/(2a) = {n_w:.3g}) = {airy_px:.3g} px vs threshold {diff_t:g} px",
        False, diff_t)


def color_effect(scene: Scene, col_t: float) -> Effect:
    """Largest chromaticity deviation from grey over all emitting texels."""
    objs = scene.objects
    devs = [emitting_table(o).max_chroma_deviation for o in objs]
    dev = float(max(devs))
    return Effect(
        "color", dev > col_t, dev, "relative",
        "all objects are grey (R = G = B)" if dev == 0 else
        f"largest chromaticity deviation from grey |3·c − 1| = {dev:.3g} "
        f"({objs[int(np.argmax(devs))].name!r}) vs threshold {col_t:g}", True, col_t)


def paraxial_error_effect(scene: Scene, par_t: float) -> Effect:
    """``1 − sin θ/θ`` at the largest ray angle θ in the system (not modelled)."""
    a, z2, sensor = scene.lens.aperture_radius, scene.sensor_distance, scene.sensor
    theta_obj, obj_name = 0.0, ""
    for o in scene.objects:
        r = axis_reach(emitting_table(o).bounds)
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
    return Effect(
        "paraxial_error", sin_err > par_t, sin_err, "relative",
        f"largest ray angle {theta:.4g} rad ({math.degrees(theta):.3g}°, {where}): "
        f"1 − sin θ/θ = {sin_err:.3g}, tan θ/θ − 1 = {tan_err:.3g}; cos⁴ fall-off at the "
        f"sensor corner {cos4:.3g} (unmodelled by both engines) vs threshold {par_t:g}",
        False, par_t)


__all__ = ["color_effect", "defocus_effect", "diffraction_effect", "occlusion_effect",
           "paraxial_error_effect", "vignetting_effect"]
