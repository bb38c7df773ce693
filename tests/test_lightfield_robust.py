"""The finder against a bad ray, a flat axis, and a light field too spread to plan.

One wild ray must not move the plan (its statistics are quantiles), the number of refocus
passes is capped with a message, and a light field without angular spread on an axis is
refused naming that axis. Each case failed on the finder before its plan used quantiles: the
ray at x = 1e6 m sent it to a picture that was not there and it missed the real two; the ray at
θ = 1e6 rad planned about a million passes; the flat axis died inside NumPy.
"""

from __future__ import annotations

import numpy as np
import pytest
import skimage.data

from paraxial.bundle import RayBundle
from paraxial.lightfield import LightField, find_images, plan_search, synthesize
from paraxial.limits import ResourceLimitError, raised


@pytest.fixture(scope="module")
def two_pictures():
    pics = [np.asarray(skimage.data.coffee())[::4, ::4],
            np.asarray(skimage.data.astronaut())[::4, ::4]]
    return synthesize(pics, [-0.0291, -0.0377], n_rays=200_000, rng=21, widths=0.008,
                      max_angle=0.2)


def _with(lf: LightField, **values: float) -> LightField:
    """A copy of ``lf`` with ray 1234's coordinates replaced by ``values``."""
    b = lf.rays
    arrays = {k: np.array(getattr(b, k)) for k in ("x", "y", "theta_x", "theta_y")}
    for k, v in values.items():
        arrays[k][1234] = v
    return LightField(RayBundle(arrays["x"], arrays["y"], arrays["theta_x"], arrays["theta_y"],
                                b.color))


def _assert_found(found, truth) -> None:
    assert len(found) == len(truth), [f.distance for f in found]
    for f, t in zip(found, truth, strict=True):
        assert abs(f.distance - t.distance) < 0.25 * f.depth_of_field


@pytest.mark.parametrize("coordinate", ["x", "y"])
def test_one_ray_far_away_changes_nothing(two_pictures, coordinate):
    lf, truth = two_pictures
    bad = _with(lf, **{coordinate: 1e6})
    p0, p1 = plan_search(lf), plan_search(bad)
    assert p1.window.width == pytest.approx(p0.window.width, rel=0.01)
    assert p1.d_range == pytest.approx(p0.d_range, rel=0.01)
    _assert_found(find_images(bad, render=False), truth)


def test_one_ray_at_a_wild_angle_plans_a_normal_search(two_pictures):
    lf, truth = two_pictures
    bad = _with(lf, theta_x=1e6)
    plan = plan_search(bad)
    assert plan.theta_rms == pytest.approx(plan_search(lf).theta_rms, rel=0.01)
    survey = plan.level("A")
    assert (plan.d_range[1] - plan.d_range[0]) / survey.step < 1000
    _assert_found(find_images(bad, render=False), truth)


@pytest.mark.parametrize("axis", ["theta_x", "theta_y"])
def test_no_angular_spread_on_one_axis_is_refused_by_name(two_pictures, axis):
    lf, _ = two_pictures
    b = lf.rays
    flat = {k: np.array(getattr(b, k)) for k in ("x", "y", "theta_x", "theta_y")}
    flat[axis][:] = 0.01
    lf2 = LightField(RayBundle(flat["x"], flat["y"], flat["theta_x"], flat["theta_y"]))
    with pytest.raises(ValueError, match=f"{axis} has no spread"):
        find_images(lf2)


def test_too_many_passes_are_refused_with_the_reason(two_pictures):
    """A derived plan stays near 100 survey passes whatever the rays (the range and the depth
    of field both scale with the spread); an explicit range of ±1 km would need millions."""
    lf, _ = two_pictures
    with pytest.raises(ValueError, match=r"refocus passes.*d_range"):
        plan_search(lf, d_range=(-1e3, 1e3))


def test_an_n_pixels_too_large_for_the_dithered_level_is_refused_at_planning(two_pictures):
    """Level C bins ``(2n + 2)²`` half-pixel cells: a user's ``n_pixels`` whose binning would
    pass the memory budget is refused by the plan, before any pass, naming ``n_pixels`` and its
    value (not the cell count); one that fits is planned."""
    lf, _ = two_pictures
    n = 5000                         # 10002² cells × 36 B ≈ 3.6 GB: past a 1 GiB budget
    with raised(memory_bytes=2**30), pytest.raises(ResourceLimitError,
                                                   match=rf"n_pixels={n} \("):
        plan_search(lf, n_pixels=n)
    with raised(memory_bytes=2**30):
        assert plan_search(lf, n_pixels=1000).levels[-1].n_pixels == 1000
