"""paraxial.planning.plan: magnitudes against closed forms, honest footprints, and A/B
tests both ways (switching off a negligible effect changes the image by less than its
threshold; switching off a needed one changes it by more)."""

import dataclasses
import json
import math

import numpy as np
import pytest

from paraxial.elements import free_space
from paraxial.planning import EFFECT_NAMES, footprint_overlaps, opaque_bounds, plan
from paraxial.rays import img2rays
from paraxial.rendering import render
from paraxial.scene import Picture, Scene, Sensor, ThinLens, uniform_picture

F, S = 0.2, 2.0


def _z2(s=S):
    return F * s / (s - F)


def _scene(objects, n_px=32, width=0.025, f_number=8.0, focus=S):
    return Scene(ThinLens(F, f_number), focus, Sensor(width, n_px), tuple(objects))


def _point(d, size=1e-6, offset=(0.0, 0.0)):
    return Picture(np.ones((1, 1, 4), dtype=np.float32), size, d, offset, name="point")


def _rms_radius(img, pitch):
    n = img.shape[0]
    c = (np.arange(n) + 0.5 - n / 2) * pitch
    x, y = np.meshgrid(c, -c)
    w = img / img.sum()
    cx, cy = (w * x).sum(), (w * y).sum()
    return math.sqrt((w * ((x - cx) ** 2 + (y - cy) ** 2)).sum())


def test_magnitudes_match_closed_forms():
    n_f, n_px = 5.6, 256
    objs = [uniform_picture(0.5, (4, 4), 0.05, 2.0), uniform_picture(0.5, (4, 4), 0.05, 5.0)]
    for i, o in enumerate(objs):
        objs[i] = Picture(o.rgba, o.width, o.distance, (0.1 * i - 0.05, 0.0), name=f"o{i}")
    sc = _scene(objs, n_px=n_px, f_number=n_f)
    p = plan(sc)
    a, z2, pitch = F / (2 * n_f), _z2(), 0.025 / n_px
    big_r = a * z2 * abs(1 / S - 1 / 5.0)
    assert p.effects["defocus"].magnitude == pytest.approx(big_r / pitch, rel=1e-12)
    assert p.effects["defocus"].unit == "px" and p.needed("defocus")
    airy = 1.22 * 550e-9 * n_f * z2 / F
    assert p.effects["diffraction"].magnitude == pytest.approx(airy / pitch, rel=1e-12)
    assert not p.effects["diffraction"].modelled
    assert not p.needed("color")
    theta = math.atan((a + 0.025 / math.sqrt(2)) / z2)   # image side dominates here
    assert p.effects["paraxial_error"].magnitude == pytest.approx(1 - math.sin(theta) / theta)
    assert set(p.effects) == set(EFFECT_NAMES)
    json.dumps(p.to_dict())                                # JSON-ready


def test_warnings_for_needed_unmodelled_effects():
    tiny_px = _scene([uniform_picture(0.5, (4, 4), 0.02, 2.0)], n_px=2048, f_number=22.0)
    p = plan(tiny_px)
    assert p.needed("diffraction")                          # Airy ≈ 16 µm vs 12 µm pixels
    assert any(w.startswith("diffraction") for w in p.warnings)
    calm = plan(_scene([uniform_picture(0.5, (4, 4), 0.02, 2.0)], n_px=64, width=0.002))
    assert not calm.needed("diffraction") and not calm.needed("paraxial_error")
    assert calm.warnings == []
    wide = plan(_scene([uniform_picture(0.5, (4, 4), 1.5, 2.0)], n_px=64, width=0.15))
    assert wide.needed("paraxial_error")
    assert any(w.startswith("paraxial_error") for w in wide.warnings)


def test_thresholds_are_parameters():
    sc = _scene([uniform_picture(0.5, (4, 4), 0.05, 2.5)], n_px=64)
    r = plan(sc).effects["defocus"].magnitude
    assert plan(sc, blur_threshold_px=r * 1.01).needed("defocus") is False
    assert plan(sc, blur_threshold_px=r * 0.99).needed("defocus") is True
    with pytest.raises(ValueError, match="blur_threshold_px"):
        plan(sc, blur_threshold_px=-1)
    with pytest.raises(ValueError, match="law"):
        plan(sc, law="fisheye")


def test_plan_api():
    sc = _scene([uniform_picture((0.9, 0.1, 0.1), (4, 4), 0.05, 3.0)])
    p = plan(sc)
    assert p.needed("color") and p.needed("defocus")
    q = p.without("defocus", "color")
    assert not q.needed("defocus") and q.effects["defocus"].switched_off
    assert p.needed("defocus")                               # the original is unchanged
    assert "defocus" in p.ran and "defocus" not in q.ran
    with pytest.raises(ValueError, match="names"):
        p.without("glare")
    with pytest.raises(ValueError, match="name"):
        p.needed("glare")


def _trace_to_near(far, near, a, n=200_000, seed=0):
    """Brute force: where the far object's aperture-aimed rays cross the near plane."""
    b = img2rays(far.rgba, far.width, n, None, rng=seed, law="aperture", distance=far.distance,
                 aperture_radius=a, offset=far.offset)
    q = b.propagate(free_space(far.distance - near.distance))
    x0, x1, y0, y1 = opaque_bounds(near)
    return np.count_nonzero((q.x >= x0) & (q.x <= x1) & (q.y >= y0) & (q.y <= y1))


@pytest.mark.parametrize("gap_factor, overlaps", [(0.5, True), (1.5, False)])
def test_footprint_goes_through_the_aperture(gap_factor, overlaps):
    """The far box scaled to the near plane misses the near box by less (or more) than the
    aperture growth (1 − t)·a: the plan must (or must not) report overlap, and tracing rays
    agrees."""
    n_f = 2.0
    a = F / (2 * n_f)
    d_near, d_far = 2.0, 4.0
    t = d_near / d_far
    near = Picture(np.ones((4, 4, 4), dtype=np.float32), 0.04, d_near, (0.0, 0.0), name="near")
    gap = gap_factor * (1 - t) * a
    # far picture's left edge, scaled by t, sits `gap` right of the near picture's right edge
    far_w = 0.04
    left = (0.02 + gap) / t
    far = Picture(np.ones((4, 4, 4), dtype=np.float32), far_w, d_far, (left + far_w / 2, 0.0),
                  name="far")
    sc = _scene([near, far], n_px=32, width=0.05, f_number=n_f)
    ov = footprint_overlaps(sc)
    assert bool(ov) is overlaps
    assert plan(sc).needed("occlusion") is overlaps
    hits = _trace_to_near(far, near, a)
    assert bool(hits > 0) is overlaps


# --- A/B: switching effects off -----------------------------------------------------------

@pytest.mark.parametrize("d, needed", [(2.01, False), (3.0, True)])
def test_defocus_ab(d, needed):
    """Pinhole imaging instead of the blur disk: the point's rms radius changes by less than
    the threshold when the plan calls defocus negligible, by more when it is needed."""
    sc = _scene([_point(d)], n_px=64, width=0.004, f_number=4.0)
    p = plan(sc)
    assert p.needed("defocus") is needed
    thr = p.settings["blur_threshold_px"]
    pitch = sc.sensor.pixel_pitch
    with_blur = render(sc, 100_000, rng=1, effects=_force(p, "defocus", True))
    pinhole = render(sc, 100_000, rng=1, effects=p.without("defocus"))
    change = abs(_rms_radius(with_blur.image[..., 0].astype(float), pitch)
                 - _rms_radius(pinhole.image[..., 0].astype(float), pitch)) / pitch
    assert bool(change > thr) is needed


def test_occlusion_ab():
    near = Picture(np.concatenate([np.zeros((4, 4, 3)), np.ones((4, 4, 1))], axis=2)
                   .astype(np.float32), 0.05, 2.0, name="black card")
    far = uniform_picture(1.0, (4, 4), 0.3, 4.0, name="wall")
    sc = _scene([far, near], n_px=32)
    p = plan(sc)
    assert p.needed("occlusion")
    with_occ = render(sc, 300_000, rng=2, effects=p).image.astype(float)
    without = render(sc, 300_000, rng=2, effects=p.without("occlusion")).image.astype(float)
    assert np.abs(with_occ - without).sum() / without.sum() > 0.05   # the card's shadow
    # separated objects: switching occlusion off changes nothing at all
    far2 = Picture(far.rgba, 0.05, 4.0, (0.2, 0.0), name="wall")
    sc2 = _scene([far2, near], n_px=32)
    p2 = plan(sc2)
    assert not p2.needed("occlusion")
    forced = render(sc2, 100_000, rng=3).image
    off = render(sc2, 100_000, rng=3, effects=p2.without("occlusion")).image
    np.testing.assert_array_equal(forced, off)


@pytest.mark.parametrize("rgb, needed", [((0.5, 0.5, 0.5), False),
                                         ((0.5, 0.5, 0.5002), False),
                                         ((0.8, 0.3, 0.1), True)])
def test_color_ab(rgb, needed):
    sc = _scene([uniform_picture(rgb, (4, 4), 0.1, 2.0)], n_px=16)
    p = plan(sc)
    assert p.needed("color") is needed
    thr = p.settings["color_threshold"]
    full = render(sc, 50_000, rng=4, effects=_force(p, "color", True))
    grey = render(sc, 50_000, rng=4, effects=p.without("color"))
    tot_f = full.image.astype(float).sum(axis=(0, 1))
    tot_g = grey.image.astype(float).sum(axis=(0, 1))
    change = np.max(np.abs(tot_f - tot_g)) / (tot_g.mean())
    assert bool(change > thr) is needed


def _force(p, name, value):
    """The plan with one effect's verdict forced (to run an effect the plan calls negligible)."""
    eff = dict(p.effects)
    eff[name] = dataclasses.replace(eff[name], needed=value)
    return dataclasses.replace(p, effects=eff)


@pytest.mark.parametrize("narrow", [False, True])
def test_vignetting_ab(narrow):
    """Uniform cone law: with the covering cone the clipping test is negligible (switching it
    off changes nothing); with a narrow cone it is needed and removes light."""
    d, n_f = 4.0, 4.0
    a = F / (2 * n_f)
    p_off = (0.03, 0.0)
    sc = _scene([_point(d, offset=p_off)], n_px=32, width=0.01, f_number=n_f)
    m = math.atan((0.03 + 0.2 * a) / d) if narrow else None
    p = plan(sc, law="uniform", max_angle=m)
    assert p.needed("vignetting") is narrow
    thr = p.settings["vignetting_threshold"]
    on = render(sc, 100_000, rng=5, law="uniform", max_angle=m,
                effects=_force(p, "vignetting", True))
    off = render(sc, 100_000, rng=5, law="uniform", max_angle=m,
                 effects=p.without("vignetting"))
    change = 1 - on.image.astype(float).sum() / off.image.astype(float).sum()
    assert bool(change > thr) is narrow


def test_render_records_the_plan_it_used():
    sc = _scene([uniform_picture(0.5, (4, 4), 0.05, 2.0)])
    p = plan(sc).without("defocus")
    r = render(sc, 1000, rng=0, effects=p)
    assert r.effects is p
    assert r.effects_ran == p.ran
