"""How to sample a scene: forward (pictures → rays → sensor) or sensor-side (per pixel).

:func:`choose_sampler` is the planner's sampler verdict, made like its effect verdicts
(:mod:`paraxial.plan`): from the scene's geometry and the requested accuracy, with the
numbers behind it in one sentence.

The two samplers
----------------
``"forward"`` (:func:`paraxial.render.render`)
    Rays are drawn from the pictures in proportion to their power and binned where they
    land. Every texel gets the floor or ceiling of its expected ray count, so a texel imaged
    sharply inside one pixel adds almost no noise; a ray whose landing point is spread over
    more than a pixel (blur, texels larger than pixels) lands at random and its pixel
    counts Poisson noise. It is the only way to make rays (light fields).
``"sensor-side"`` (:func:`paraxial.sensor_side.render_sensor_side`)
    Each pixel gets its own stratified samples over pixel and aperture; noise comes only
    from the radiance varying inside a pixel's footprint, and the stratification makes it
    fall faster than ``n^−½``. Its cost grows with the pixels whose rays can reach a
    picture, times the pictures they reach.

Rule
----
The forward sampler is chosen for rays (``purpose="rays"``), and for an image when the
fraction of its rays that land at random is small: ``spread`` — the power-weighted mean
over the pictures of ``min(1, (R² + t²)/p²)`` with blur radius ``R``, imaged texel side
``t`` and pixel pitch ``p`` — at most :data:`FORWARD_SPREAD_MAX`, and no occlusion pass
(which the forward sampler pays per ray and per pair). Otherwise sensor-side.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from ._validate import finite_scalar
from .dof import coc_radius
from .plan import emitting_table, footprint_overlaps
from .scene import Scene

SAMPLERS: tuple[str, ...] = ("forward", "sensor-side")
PURPOSES: tuple[str, ...] = ("image", "rays")

#: Largest random-landing fraction for which the forward sampler is chosen for an image.
FORWARD_SPREAD_MAX = 0.05


@dataclass(frozen=True)
class SamplerChoice:
    """The planner's sampler verdict.

    Attributes
    ----------
    sampler : {"forward", "sensor-side"}
    reason : str
        One sentence with the numbers behind the verdict.
    target_ssim : float
        The accuracy it was chosen for.
    spread : float
        Power-weighted fraction of forward rays that land at random (see the module notes).
    occlusion_pairs : int
        Pairs of pictures whose occlusion a forward render would trace.
    """

    sampler: str
    reason: str
    target_ssim: float
    spread: float
    occlusion_pairs: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return dataclasses.asdict(self)


def random_landing_fraction(scene: Scene) -> float:
    """Power-weighted mean over the pictures of ``min(1, (R² + t²)/p²)`` (module notes)."""
    lens, pitch, z2 = scene.lens, scene.sensor.pixel_pitch, scene.sensor_distance
    total = weighted = 0.0
    for o in scene.objects:
        tab = emitting_table(o)
        power = float(tab.weight.sum()) * tab.pitch ** 2 / o.distance ** 2
        r = float(coc_radius(lens.f, lens.f_number, scene.focus_distance, o.distance))
        t = tab.pitch * z2 / o.distance
        weighted += power * min(1.0, (r * r + t * t) / (pitch * pitch))
        total += power
    return weighted / total if total > 0 else 1.0


def choose_sampler(scene: Scene, *, target_ssim: float = 0.99, purpose: str = "image"
                   ) -> SamplerChoice:
    """Forward or sensor-side sampling for ``scene`` (see the module notes for the rule).

    Parameters
    ----------
    scene : Scene
    target_ssim : float
        The accuracy asked for (SSIM of a render to the converged image, in (0, 1)).
    purpose : {"image", "rays"}
        ``"rays"`` when the rays themselves are wanted (a light field).

    Returns
    -------
    SamplerChoice
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a Scene, got {type(scene).__name__}")
    target = finite_scalar("target_ssim", target_ssim)
    if not 0.0 < target < 1.0:
        raise ValueError(f"target_ssim must be in (0, 1), got {target!r}")
    if purpose not in PURPOSES:
        raise ValueError(f"purpose must be one of {PURPOSES}, got {purpose!r}")
    spread = random_landing_fraction(scene)
    pairs = len(footprint_overlaps(scene))
    if purpose == "rays":
        return SamplerChoice("forward", "the rays themselves are wanted (a light field): "
                             "only the forward sampler makes them", target, spread, pairs)
    facts = (f"{spread:.3g} of the forward rays would land at random (blur and texel "
             f"spread over a pixel; forward chosen at <= {FORWARD_SPREAD_MAX:g}), "
             f"{pairs} occlusion pair{'s' if pairs != 1 else ''}")
    if spread <= FORWARD_SPREAD_MAX and pairs == 0:
        return SamplerChoice("forward", f"forward: {facts} — its per-texel ray counts make "
                             f"the image almost noise-free at SSIM {target:g}", target,
                             spread, pairs)
    return SamplerChoice("sensor-side", f"sensor-side: {facts} — per-pixel stratified "
                         f"samples reach SSIM {target:g} with fewer samples", target,
                         spread, pairs)
