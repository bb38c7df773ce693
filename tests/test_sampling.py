"""The planner's sampler verdict: forward or sensor-side, and why."""

from __future__ import annotations

import math

import pytest

from paraxial.sampling import FORWARD_SPREAD_MAX, choose_sampler, random_landing_fraction
from paraxial.scene import Scene, Sensor, ThinLens, uniform_picture
from paraxial.scenes import dof_scene, knife_edge


def _uniform(distance, texels, f_number=8.0, n_pixels=64):
    pic = uniform_picture(0.5, (texels, texels), 0.1, distance)
    return Scene(ThinLens(0.2, f_number), 2.0, Sensor(0.025, n_pixels), (pic,))


def test_random_landing_fraction_closed_form():
    # in focus: only the imaged texel spreads, t = (0.1/texels)·z2/2 m against p = 25 mm/64
    sc = _uniform(2.0, 200)
    t = 0.1 / 200 * sc.sensor_distance / 2.0
    p = 0.025 / 64
    assert random_landing_fraction(sc) == pytest.approx((t / p) ** 2, rel=1e-9)
    # far out of focus: every ray lands at random
    assert random_landing_fraction(_uniform(6.0, 200, f_number=2.0)) == 1.0


def test_sharp_fine_single_picture_goes_forward_and_blur_goes_sensor_side():
    sharp = _uniform(2.0, 400)
    assert random_landing_fraction(sharp) <= FORWARD_SPREAD_MAX
    c = choose_sampler(sharp)
    assert c.sampler == "forward" and "forward" in c.reason and c.occlusion_pairs == 0
    blurred = knife_edge(4.0, f_number=2.8)
    c = choose_sampler(blurred)
    assert c.sampler == "sensor-side" and f"{c.spread:.3g}" in c.reason


def test_occlusion_rules_out_forward_and_rays_need_forward():
    sc = dof_scene(22.0, n_pixels=32, texture_pixels=64)
    c = choose_sampler(sc)
    assert c.occlusion_pairs >= 1 and c.sampler == "sensor-side"
    assert choose_sampler(sc, purpose="rays").sampler == "forward"
    d = c.to_dict()
    assert d["target_ssim"] == 0.99 and math.isfinite(d["spread"])


def test_bad_input_names_the_parameter():
    sc = dof_scene(2.8, n_pixels=16, texture_pixels=32)
    with pytest.raises(ValueError, match="target_ssim"):
        choose_sampler(sc, target_ssim=1.0)
    with pytest.raises(ValueError, match="purpose"):
        choose_sampler(sc, purpose="video")
    with pytest.raises(TypeError, match="scene"):
        choose_sampler(None)
