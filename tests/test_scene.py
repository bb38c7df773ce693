"""paraxial.scene: derived quantities against closed forms, normalisation, clear validation."""

import dataclasses

import numpy as np
import pytest

from paraxial.scene import Picture, Scene, Sensor, ThinLens, uniform_picture


def _pic(d=2.0, **kw):
    return Picture(np.ones((4, 8, 4), dtype=np.float32), 0.2, d, **kw)


def test_sensor_distance_and_derived_quantities():
    sc = Scene(ThinLens(0.2, 4.0), 2.0, Sensor(0.025, 250), (_pic(),))
    assert sc.sensor_distance == pytest.approx(0.2 * 2.0 / (2.0 - 0.2), rel=1e-15)
    assert sc.image_distance_of(4.0) == pytest.approx(0.2 * 4.0 / 3.8, rel=1e-15)
    assert sc.lens.aperture_radius == pytest.approx(0.025)
    assert sc.sensor.pixel_pitch == pytest.approx(1e-4)
    assert sc.with_f_number(8.0).lens.aperture_radius == pytest.approx(0.0125)
    assert sc.with_focus(4.0).sensor_distance == pytest.approx(0.8 / 3.8)
    assert sc.with_objects([_pic(3.0)]).objects[0].distance == 3.0


def test_picture_geometry_and_normalisation():
    u8 = np.full((4, 8, 3), 255, dtype=np.uint8)
    p = Picture(u8, 0.2, 2.0, (0.1, -0.05), name="p")
    assert p.rgba.dtype == np.float32 and p.rgba.shape == (4, 8, 4)
    np.testing.assert_array_equal(p.rgba, 1.0)                 # opaque white
    assert p.height == pytest.approx(0.1)
    assert p.texel_pitch == pytest.approx(0.025)
    assert p.bounds == pytest.approx((0.0, 0.2, -0.1, 0.0))
    with pytest.raises(ValueError):
        p.rgba[0, 0, 0] = 0.5                                  # read-only


def test_sorted_objects_nearest_first():
    far, near = _pic(4.0, name="far"), _pic(2.0, name="near")
    sc = Scene(ThinLens(0.2, 4.0), 2.0, Sensor(0.025, 16), (far, near))
    assert [o.name for o in sc.sorted_objects()] == ["near", "far"]


def test_uniform_picture():
    p = uniform_picture((0.2, 0.4, 0.6), (2, 3), 0.3, 5.0)
    np.testing.assert_allclose(p.rgba[0, 0], [0.2, 0.4, 0.6, 1.0], rtol=1e-6)
    assert p.shape == (2, 3) and p.distance == 5.0


@pytest.mark.parametrize("make, match", [
    (lambda: ThinLens(-0.2, 4.0), "f"),
    (lambda: ThinLens(0.2, 0.0), "f_number"),
    (lambda: Sensor(-0.025, 16), "width"),
    (lambda: Sensor(0.025, 0), "n_pixels"),
    (lambda: Picture(np.ones((2, 2)), -0.1, 2.0), "width"),
    (lambda: Picture(np.ones((2, 2)), 0.1, 0.0), "distance"),
    (lambda: Picture(np.ones((2, 2)), 0.1, 2.0, (0.0,)), "offset"),
    (lambda: Picture(np.full((2, 2), 2.0), 0.1, 2.0), r"\[0, 1\]"),
    (lambda: Picture(np.ones((2, 2, 5)), 0.1, 2.0), "shape"),
    (lambda: Scene(ThinLens(0.2, 4.0), 0.1, Sensor(0.025, 16), (_pic(),)), "focus_distance"),
    (lambda: Scene(ThinLens(0.2, 4.0), 2.0, Sensor(0.025, 16), ()), "empty"),
    (lambda: Scene(ThinLens(0.2, 4.0), 2.0, Sensor(0.025, 16), (_pic(0.15),)), "must exceed"),
    (lambda: Scene(ThinLens(0.2, 4.0), 2.0, Sensor(0.025, 16), ("x",)), "Picture"),
    (lambda: Scene("lens", 2.0, Sensor(0.025, 16), (_pic(),)), "ThinLens"),
])
def test_validation_errors_name_the_problem(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


def test_frozen():
    sc = Scene(ThinLens(0.2, 4.0), 2.0, Sensor(0.025, 16), (_pic(),))
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.focus_distance = 3.0
