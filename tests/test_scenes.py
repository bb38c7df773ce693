"""Built-in scenes: geometry against the thin-lens equation and independently traced rays."""

from __future__ import annotations

import numpy as np
import pytest

from paraxial import artwork
from paraxial.elements import free_space, thin_lens
from paraxial.scenes import dof_scene, footprint, glyph_scene, knife_edge, point_source

F, S, W = 0.2, 2.0, 25e-3
Z2 = F * S / (S - F)  # 0.2222… m, thin-lens equation written out here


def _chief_ray_on_sensor(x: float, d: float, z2: float) -> float:
    """Trace the ray from object height x at distance d through the lens centre (ABCD)."""
    M = free_space(z2) @ thin_lens(F) @ free_space(d)
    y, _ = M @ np.array([x, -x / d])
    return float(y)


@pytest.mark.parametrize("f_number", [1.4, 5.6, 22.0])
def test_dof_scene_camera(f_number):
    sc = dof_scene(f_number, n_pixels=64, texture_pixels=64)
    assert sc.lens.f == F and sc.lens.f_number == f_number
    assert sc.focus_distance == S
    assert sc.sensor.width == W and sc.sensor.n_pixels == 64
    assert sc.sensor_distance == pytest.approx(Z2, rel=1e-14)
    assert sc.lens.aperture_radius == pytest.approx(F / (2 * f_number), rel=1e-15)
    names = {o.name: o for o in sc.objects}
    assert names["turkey"].distance == 2.0 and names["turkey"].width == 0.2
    assert names["snow globe"].distance == 4.0 and names["snow globe"].width == 0.2


def test_dof_scene_footprints_fit_and_are_where_documented():
    sc = dof_scene(4.0, n_pixels=64, texture_pixels=128)
    half = W / 2
    for o in sc.objects:
        x0, x1, y0, y1 = o.bounds
        # sensor positions of the picture's corners by tracing chief rays (inverted image)
        xs = sorted(_chief_ray_on_sensor(x, o.distance, Z2) for x in (x0, x1))
        ys = sorted(_chief_ray_on_sensor(y, o.distance, Z2) for y in (y0, y1))
        assert -half <= xs[0] < xs[1] <= half, o.name
        assert -half <= ys[0] < ys[1] <= half, o.name
        # width on the sensor = W·|m| for the in-focus turkey, W·z2/d in general
        assert xs[1] - xs[0] == pytest.approx(0.2 * Z2 / o.distance, rel=1e-12)
        fp = footprint(sc, o)  # upright = as it falls turned by 180°
        assert fp.x_min == pytest.approx(-xs[1], abs=1e-15)
        assert fp.y_max == pytest.approx(-ys[0], abs=1e-15)
    turkey = footprint(sc, sc.objects[0])
    globe = footprint(sc, sc.objects[1])
    assert turkey.width == pytest.approx(0.2 * Z2 / 2.0) and turkey.width < W
    assert turkey.width == pytest.approx(0.2 * abs(-Z2 / 2.0))  # |m| = z2/s at focus
    assert globe.width == pytest.approx(0.2 * Z2 / 4.0)
    # documented layout: turkey centred low, globe in the upper left, partial overlap
    assert (turkey.x_min + turkey.x_max) / 2 == pytest.approx(0.0, abs=1e-15)
    assert turkey.y_min == pytest.approx(-half + 0.5e-3)
    assert globe.x_min == pytest.approx(-half + 0.5e-3) and globe.y_max == pytest.approx(
        half - 0.5e-3)
    assert globe.y_min < turkey.y_max  # rectangles overlap in height
    assert globe.x_max < 0.0  # globe entirely in the left half


def test_dof_scene_objects_do_not_hide_each_other_when_sharp():
    """Where the rectangles overlap, the nearer turkey is mostly transparent (steam only)."""
    sc = dof_scene(4.0, n_pixels=64, texture_pixels=256)
    turkey, globe = sc.objects
    ft, fg = footprint(sc, turkey), footprint(sc, globe)
    # overlap rectangle in upright sensor coordinates -> turkey texels
    x0, x1 = max(ft.x_min, fg.x_min), min(ft.x_max, fg.x_max)
    y0, y1 = max(ft.y_min, fg.y_min), min(ft.y_max, fg.y_max)
    h, w = turkey.shape
    j0, j1 = int((x0 - ft.x_min) / ft.width * w), int(np.ceil((x1 - ft.x_min) / ft.width * w))
    i0, i1 = int((ft.y_max - y1) / ft.height * h), int(np.ceil((ft.y_max - y0) / ft.height * h))
    alpha = turkey.rgba[i0:i1, j0:j1, 3]
    assert alpha.size > 0
    assert (alpha == 1.0).mean() < 0.05
    assert alpha.max() > 0.3  # the steam is there, partly transparent


def test_dof_scene_textures_are_the_artwork():
    sc = dof_scene(2.0, n_pixels=32, texture_pixels=96)
    np.testing.assert_array_equal(sc.objects[0].rgba, artwork.turkey(96))
    np.testing.assert_array_equal(sc.objects[1].rgba, artwork.snow_globe(96))


@pytest.mark.parametrize("d, f_number", [(4.0, 1.4), (4.0, 22.0), (2.0, 4.0), (1.0, 2.0),
                                         (10.0, 1.4)])
def test_knife_edge_covers_field_of_view_with_blur(d, f_number):
    sc = knife_edge(d, f_number=f_number, n_pixels=64, texture_pixels=64)
    (pic,) = sc.objects
    a = F / (2 * f_number)
    x0, x1, y0, y1 = pic.bounds
    assert x0 == pytest.approx(-x1) and y0 == pytest.approx(-y1)  # centred on the axis
    # every ray that reaches the sensor through the aperture started on the picture:
    # back-trace from sensor corners through aperture edges to the object plane
    worst = 0.0
    for xs in (-W / 2, W / 2):
        for u in (-a, 0.0, a):
            theta_after = (xs - u) / Z2
            theta_before = theta_after + u / F  # thin lens: θ' = θ − u/f
            x_obj = u - d * theta_before
            worst = max(worst, abs(x_obj))
    assert worst <= x1 * (1 - 1e-9)
    assert x1 < 1.2 * worst  # not absurdly large (margin 10 %)


def test_knife_edge_is_black_left_white_right():
    sc = knife_edge(4.0, n_pixels=64, texture_pixels=32)
    tex = sc.objects[0].rgba
    assert (tex[..., 3] == 1.0).all()
    assert (tex[:, :16, :3] == 0.0).all()  # column 0 is −x: black for x < 0
    assert (tex[:, 16:, :3] == 1.0).all()  # white for x > 0
    assert sc.objects[0].offset == (0.0, 0.0)


def test_point_source_size():
    sc = point_source(4.0, f_number=2.0, n_pixels=64, size_px=0.1)
    (pic,) = sc.objects
    assert pic.shape == (1, 1)
    image_side = pic.width * Z2 / 4.0
    assert image_side == pytest.approx(0.1 * W / 64, rel=1e-12)


def test_glyph_scene():
    sc = glyph_scene(n_pixels=64, fill=0.5, offset=(0.01, -0.02))
    (pic,) = sc.objects
    assert pic.width * Z2 / 2.0 == pytest.approx(0.5 * W)
    assert pic.offset == (0.01, -0.02)
    np.testing.assert_array_equal(pic.rgba, artwork.glyph_f(64))


@pytest.mark.parametrize("call, match", [
    (lambda: dof_scene(-1.0), "f_number"),
    (lambda: dof_scene(2.0, n_pixels=0), "n_pixels"),
    (lambda: dof_scene(2.0, texture_pixels=8), "^texture_pixels must be >= 16"),
    (lambda: glyph_scene(texture_pixels=4), "^texture_pixels must be >= 16"),
    (lambda: knife_edge(0.1), "distance"),  # inside f
    (lambda: knife_edge(4.0, texture_pixels=33), "texture_pixels"),
    (lambda: knife_edge(4.0, margin=0.5), "margin"),
    (lambda: knife_edge(float("nan")), "distance"),
    (lambda: glyph_scene(fill=1.5), "fill"),
    (lambda: point_source(4.0, size_px=0.0), "size_px"),
])
def test_bad_inputs(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_glyph_scene_renders_upright_as_drawn():
    """Rendered and turned upright, the in-focus "F" reads as drawn (stem left, arm on top)."""
    from paraxial.rendering import render

    sc = glyph_scene(n_pixels=64, fill=0.75, texture_pixels=64)
    out = render(sc, 200_000, rng=5)
    up = np.asarray(out.upright).sum(axis=2)
    tex = sc.objects[0].rgba[..., 3]
    # the glyph's image spans the central 48 px; resample the texture to those pixels
    img = up[8:56, 8:56]
    idx = (np.arange(48) + 0.5) * 64 / 48
    ref = tex[idx.astype(int)][:, idx.astype(int)]  # texel under each pixel centre
    corr = {name: float(np.corrcoef(img.ravel(), t.ravel())[0, 1]) for name, t in (
        ("as drawn", ref), ("fliplr", np.fliplr(ref)), ("flipud", np.flipud(ref)),
        ("rot180", np.rot90(ref, 2)))}
    assert corr["as drawn"] > 0.9
    assert max(corr["fliplr"], corr["flipud"], corr["rot180"]) < 0.6
    # and as it falls on the sensor the image is turned by 180°
    falls = np.asarray(out.image).sum(axis=2)[8:56, 8:56]
    assert float(np.corrcoef(falls.ravel(), np.rot90(ref, 2).ravel())[0, 1]) > 0.9
