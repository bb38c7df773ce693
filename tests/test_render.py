"""paraxial.rendering (px.render): orientation, radiometry, occlusion, CoC blur, laws."""

import math

import numpy as np
import pytest

from paraxial.dof import coc_radius
from paraxial.elements import free_space, thin_lens
from paraxial.planning import cone_half_angle, plan
from paraxial.rays import img2rays, rays2img
from paraxial.rendering import render
from paraxial.scene import Picture, Scene, Sensor, ThinLens, uniform_picture

F = 0.2
FOCUS = 2.0


def _z2(s=FOCUS, f=F):
    return f * s / (s - f)                 # thin-lens equation, independent of the code


def _glyph(n=16):
    """Asymmetric "F": stem on the left, long arm on top, short arm in the middle."""
    g = np.zeros((n, n), dtype=np.float32)
    g[2:-2, 3:5] = 1.0
    g[2:4, 3:-3] = 1.0
    g[n // 2:n // 2 + 2, 3:n // 2 + 2] = 1.0
    return g


def _camera(n_px, width=0.025, f_number=8.0, focus=FOCUS):
    return ThinLens(F, f_number), Sensor(width, n_px), focus


def _scene(objects, n_px=32, width=0.025, f_number=8.0, focus=FOCUS):
    lens, sensor, s = _camera(n_px, width, f_number, focus)
    return Scene(lens, s, sensor, tuple(objects))


def _point(d, size=1e-6, offset=(0.0, 0.0)):
    return Picture(np.ones((1, 1, 4), dtype=np.float32), size, d, offset, name="point")


def _moments(img, pitch):
    """Centroid (m) and mean square radius about it (m²) of an image as it falls."""
    n = img.shape[0]
    c = (np.arange(n) + 0.5 - n / 2) * pitch
    x, y = np.meshgrid(c, -c)              # row 0 is +y, column 0 is -x
    w = img / img.sum()
    cx, cy = (w * x).sum(), (w * y).sum()
    r2 = (w * ((x - cx) ** 2 + (y - cy) ** 2)).sum()
    return cx, cy, r2, x - cx, y - cy


def test_orientation_real_image_is_rotated_180():
    g = _glyph(16)
    d = FOCUS
    width = 0.025 * d / _z2()              # texel k images exactly onto pixel (15 - k)
    sc = _scene([Picture(g, width, d, name="F")], n_px=16)
    r = render(sc, 16 * 16 * 200, rng=1)
    lum = r.image[..., 0]
    mask = lum > 0.5 * lum.max()
    np.testing.assert_array_equal(mask, np.rot90(g, 2) > 0)
    assert not np.array_equal(mask, np.fliplr(g) > 0)       # not a mirror image
    np.testing.assert_array_equal(r.upright, np.rot90(r.image, 2))
    np.testing.assert_array_equal(r.upright[..., 0] > 0.5 * lum.max(), g > 0)


def test_uniform_object_reads_pi_a2_over_z2_squared_at_any_distance():
    """Same picture at 2 m (in focus) and 4 m (defocused): the same irradiance, π·a²/z2²."""
    rgb = (0.6, 0.3, 0.1)
    a = F / (2 * 8.0)
    expected = math.pi * a * a / _z2() ** 2 * np.array(rgb)
    pic_img = np.ones((8, 8, 3), dtype=np.float32) * np.array(rgb, dtype=np.float32)
    for d in (2.0, 4.0):
        sc = _scene([Picture(pic_img, 0.2, d)], n_px=32)
        n = 1_000_000
        r = render(sc, n, rng=int(d))
        win = r.image[13:19, 13:19].astype(float)            # central 6×6 px
        measured = win.mean(axis=(0, 1))
        rays_in_win = n * win.sum() / r.image.astype(float).sum()
        tol = 5 / math.sqrt(rays_in_win)                      # Poisson, 5σ
        np.testing.assert_allclose(measured, expected, rtol=tol)


def _three_strip_occluder(d):
    """0.15 m wide, three vertical strips left to right: opaque, 50 % and fully transparent;
    black, so it emits nothing."""
    rgba = np.zeros((3, 3, 4), dtype=np.float32)
    rgba[:, 0, 3] = 1.0
    rgba[:, 1, 3] = 0.5
    rgba[:, 2, 3] = 0.0
    return Picture(rgba, 0.15, d, name="occluder")


def test_occlusion_hides_far_object_behind_opaque_and_shows_through_transparent():
    near = _three_strip_occluder(2.0)
    far = uniform_picture(1.0, (4, 4), 0.4, 4.0, name="wall")
    sc = _scene([far, near], n_px=32, f_number=16.0)
    r = render(sc, 1_500_000, rng=5)
    assert r.occlusion_pairs == ((0, 1),)
    assert "occlusion" in r.effects_ran
    a = F / 32.0
    full = math.pi * a * a / _z2() ** 2
    pitch = 0.025 / 32
    k = _z2() / 2.0                        # magnification of the occluder's plane
    lum = r.image[..., 1].astype(float)

    def strip(x_obj):                      # window centred on object x, |y| < 2 px
        col = int((-k * x_obj + 0.0125) / pitch)             # image falls at x_s = -k·x
        return lum[14:18, col - 1:col + 2].mean()

    assert strip(-0.05) < 0.01 * full                         # behind the opaque strip
    assert abs(strip(0.0) / full - 0.5) < 0.04                # 50 % alpha
    assert abs(strip(0.05) / full - 1.0) < 0.04               # transparent
    off = render(sc, 1_500_000, rng=5, effects=plan(sc).without("occlusion"))
    assert off.occlusion_pairs == ()
    lum_off = off.image[..., 1].astype(float)
    col = int((k * 0.05 + 0.0125) / pitch)
    assert abs(lum_off[14:18, col - 1:col + 2].mean() / full - 1.0) < 0.04


def test_occlusion_skipped_without_overlap():
    left = uniform_picture(1.0, (4, 4), 0.05, 2.0, name="left")
    right = Picture(np.ones((4, 4), dtype=np.float32), 0.05, 4.0, (0.25, 0.0), name="right")
    left = Picture(left.rgba, 0.05, 2.0, (-0.05, 0.0), name="left")
    sc = _scene([left, right], n_px=32)
    r = render(sc, 100_000, rng=0)
    assert r.occlusion_pairs == ()
    assert not r.effects.needed("occlusion")
    assert "no farther object" in r.effects.effects["occlusion"].reason


@pytest.mark.parametrize("offset", [(0.0, 0.0), (0.01, -0.006)])
def test_point_blur_rms_radius_matches_coc(offset):
    """A point at 4 m, focus 2 m: a uniform disk of radius R, rms radius R/√2, centred on
    the chief ray (−z2/d)·p."""
    d, n_f = 4.0, 4.0
    big_r = coc_radius(F, n_f, FOCUS, d)
    a = F / (2 * n_f)
    assert big_r == pytest.approx(a * _z2() * abs(1 / FOCUS - 1 / d), rel=1e-12, abs=0)
    sc = _scene([_point(d, offset=offset)], n_px=128, width=4.2 * big_r, f_number=n_f)
    n = 200_000
    r = render(sc, n, rng=2)
    assert r.n_on_sensor == n
    pitch = sc.sensor.pixel_pitch
    cx, cy, r2, _, _ = _moments(r.image[..., 0].astype(float), pitch)
    se = big_r**2 / math.sqrt(12 * n)                  # std of the mean of r² (uniform disk)
    assert abs(r2 - big_r**2 / 2) < 5 * se + pitch**2 / 6
    k = _z2() / d
    assert abs(cx + k * offset[0]) < 5 * big_r / math.sqrt(4 * n) + pitch / 2
    assert abs(cy + k * offset[1]) < 5 * big_r / math.sqrt(4 * n) + pitch / 2


def test_reference_law_gives_centre_peaked_blur():
    d, n_f = 4.0, 4.0
    big_r = coc_radius(F, n_f, FOCUS, d)
    sc = _scene([_point(d)], n_px=128, width=4.2 * big_r, f_number=n_f)
    pitch = sc.sensor.pixel_pitch
    n = 200_000
    fr = {}
    for law in ("aperture", "uniform", "reference"):
        r = render(sc, n, rng=3, law=law)
        img = r.image[..., 0].astype(float)
        _, _, r2, dx, dy = _moments(img, pitch)
        inner = np.hypot(dx, dy) < big_r / 2
        fr[law] = img[inner].sum() / img.sum()
        if law == "reference":
            assert abs(r2 - big_r**2 / 3) < 0.02 * big_r**2 / 3   # E[r²] = R²/3 (r ∝ U)
        else:
            assert abs(r2 - big_r**2 / 2) < 0.02 * big_r**2 / 2
    assert abs(fr["aperture"] - 0.25) < 0.02           # uniform disk: a quarter inside R/2
    assert abs(fr["uniform"] - 0.25) < 0.02
    assert abs(fr["reference"] - 0.5) < 0.02           # centre-peaked: half inside R/2


def _brute_force_reference(sc, pic, n, seed, m):
    """img2rays with the course law about +z, traced by ABCD matrices, clipped at the lens."""
    b = img2rays(pic.rgba, pic.width, n, m, rng=seed, law="reference", offset=pic.offset)
    at_lens = b.propagate(free_space(pic.distance))
    a = sc.lens.aperture_radius
    inside = at_lens.x.astype(float) ** 2 + at_lens.y.astype(float) ** 2 <= a * a
    out = at_lens[inside].propagate(free_space(sc.sensor_distance) @ thin_lens(sc.lens.f))
    img, _, _ = rays2img(out.x, out.y, None, sc.sensor.width, sc.sensor.n_pixels)
    return img[..., 0].astype(float), inside.mean()


def test_reference_render_matches_brute_force_course_law():
    """The renderer's restricted sampling of the reference law gives the same transmitted
    light (shape and power) as emitting the whole cone about +z and clipping at the lens."""
    d, n_f = 4.0, 4.0
    big_r = coc_radius(F, n_f, FOCUS, d)
    width = 6 * big_r
    on_axis = _scene([_point(d)], n_px=64, width=width, f_number=n_f)
    off = (0.012, 0.004)                                 # comparable to a = 25 mm
    off_axis = _scene([_point(d, offset=off)], n_px=64, width=width, f_number=n_f)
    n = 200_000
    pitch = on_axis.sensor.pixel_pitch
    m = cone_half_angle(off_axis, off_axis.objects[0], "reference")   # one cone for both
    powers = {}
    for name, sc in (("on", on_axis), ("off", off_axis)):
        pic = sc.objects[0]
        bf, t_bf = _brute_force_reference(sc, pic, 2 * n, 7, m)
        r = render(sc, n, rng=8, law="reference", max_angle=m)
        img = r.image[..., 0].astype(float)
        m_bf = _moments(bf, pitch)
        m_r = _moments(img, pitch)
        tol = 5 * big_r / math.sqrt(n * t_bf)
        assert abs(m_bf[0] - m_r[0]) < tol and abs(m_bf[1] - m_r[1]) < tol
        assert abs(m_bf[2] - m_r[2]) < 0.03 * m_bf[2]
        powers[name] = (img.sum(), t_bf)
        # aperture law: the physical power of the point through the aperture
        powers[name + "_ap"] = render(sc, n, rng=9).image[..., 0].astype(float).sum()
    # on axis the reference law sends the physical power (its documented normalisation)
    assert powers["on"][0] == pytest.approx(powers["on_ap"], rel=2e-4, abs=0)
    # off axis, less, by the brute-force ratio of transmitted fractions
    ratio = powers["off"][0] / powers["on"][0]
    ratio_bf = powers["off"][1] / powers["on"][1]
    assert ratio < 0.97
    assert ratio == pytest.approx(ratio_bf, rel=0.03)


def test_uniform_law_with_narrow_cone_clips_like_brute_force():
    """A cone about +z too narrow for an off-axis point loses light; the renderer's
    aperture-sampling-with-rejection matches tracing the whole cone."""
    d, n_f = 4.0, 4.0
    a = F / (2 * n_f)
    p = (0.03, 0.0)
    sc = _scene([_point(d, offset=p)], n_px=64, width=0.01, f_number=n_f)
    m = math.atan((0.03 + 0.2 * a) / d)                   # reaches only part of the aperture
    pl = plan(sc, law="uniform", max_angle=m)
    assert pl.needed("vignetting")
    r = render(sc, 200_000, rng=1, law="uniform", max_angle=m)
    full = render(sc, 200_000, rng=1, law="aperture")
    kept = r.image.astype(float).sum() / full.image.astype(float).sum()
    b = img2rays(sc.objects[0].rgba, sc.objects[0].width, 400_000, m, rng=2, law="uniform",
                 offset=p)
    at_lens = b.propagate(free_space(d))
    hit = at_lens.x.astype(float) ** 2 + at_lens.y.astype(float) ** 2 <= a * a
    # fraction of the aperture the cone reaches = transmitted / (what a covering cone sends)
    reach = hit.mean() * (d * math.tan(m)) ** 2 / a**2
    assert kept == pytest.approx(reach, abs=0.02)
    assert kept == pytest.approx(1 - pl.effects["vignetting"].magnitude, abs=0.02)


def test_grey_scene_single_channel_and_colour_channels():
    grey = _scene([uniform_picture(0.5, (4, 4), 0.1, 2.0)], n_px=16)
    r = render(grey, 50_000, rng=0)
    assert "color" not in r.effects_ran
    np.testing.assert_array_equal(r.image[..., 0], r.image[..., 2])
    col = _scene([uniform_picture((0.6, 0.3, 0.1), (4, 4), 0.1, 2.0)], n_px=16)
    rc = render(col, 50_000, rng=0)
    assert "color" in rc.effects_ran
    tot = rc.image.astype(float).sum(axis=(0, 1))
    np.testing.assert_allclose(tot / tot.sum(), [0.6, 0.3, 0.1], rtol=1e-5)


def test_same_seed_same_image():
    sc = _scene([uniform_picture((0.2, 0.5, 0.9), (8, 8), 0.2, 3.0)], n_px=24)
    a = render(sc, 30_000, rng=42)
    b = render(sc, 30_000, rng=42)
    c = render(sc, 30_000, rng=43)
    np.testing.assert_array_equal(a.image, b.image)
    assert not np.array_equal(a.image, c.image)
    assert a.n_rays == 30_000 and a.image.dtype == np.float32
    assert a.extent == (-0.0125, 0.0125, -0.0125, 0.0125)
    assert "irradiance" in a.units


def test_bad_inputs():
    sc = _scene([uniform_picture(1.0, (2, 2), 0.1, 2.0)])
    with pytest.raises(ValueError, match="n_rays"):
        render(sc, 0, rng=0)
    with pytest.raises(TypeError, match="n_rays"):
        render(sc, 1.5, rng=0)
    with pytest.raises(ValueError, match="law"):
        render(sc, 10, rng=0, law="pinhole")
    with pytest.raises(TypeError, match="effects"):
        render(sc, 10, rng=0, effects={"defocus": False})
    with pytest.raises(ValueError, match="planned for law='aperture'"):
        render(sc, 10, rng=0, law="uniform", effects=plan(sc))
    with pytest.raises(TypeError, match="scene"):
        render("scene", 10, rng=0)
    dark = _scene([Picture(np.zeros((2, 2, 4), dtype=np.float32), 0.1, 2.0)])
    with pytest.raises(ValueError, match="emitting"):
        render(dark, 10, rng=0)


def test_render_function_and_its_module_have_different_names():
    import paraxial
    import paraxial.rendering as module

    assert paraxial.render is module.render and callable(paraxial.render)
    assert paraxial.RenderResult is module.RenderResult
    assert not hasattr(paraxial.render, "RenderResult")  # the name is the function only
