"""The requests of tests/test_resource_gate.py: for each (callable, count parameter) of the
public API, one call far past the budget (:data:`REQUESTS`), with the small fixtures they are
built from."""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from typing import Any

import numpy as np

HUGE = 10**12

def _scene(n_pixels: int = 16):
    from paraxial.scenes import knife_edge

    return knife_edge(3.0, n_pixels=n_pixels, texture_pixels=2)


def _big_scene():
    """A 1e5² px sensor: Sensor is a record, so building it allocates nothing."""
    from paraxial.scene import Sensor

    s = _scene()
    return dataclasses.replace(s, sensor=Sensor(s.sensor.width, 100_000))


def _layout():
    from paraxial import lens
    from paraxial.lens.layout import camera_layout

    return camera_layout(lens.builtin("best_form_singlet", 0.2, f_number=8.0), 2.0)


def _lf():
    from paraxial.lightfield import noise_lightfield

    return noise_lightfield(5000, rng=0)


def _window():
    from paraxial.lightfield import Window

    return Window(0.0, 0.0, 0.02)


def _renderer():
    """A MitsubaRenderer without loading Mitsuba: only its render()'s gate is exercised."""
    from mitsuba_scenes.render import MitsubaRenderer

    r = object.__new__(MitsubaRenderer)
    r.scene = _scene()
    return r


def _bundle():
    from paraxial.lightfield.io import as_bundle

    return as_bundle(_lf())


def _source():
    from paraxial.lightfield.source import as_source

    return as_source(_lf())


def _h5_field(path: str, n: int = 5000) -> str:
    from paraxial.lightfield.stream_write import write_hdf5

    b = as_bundle_n(n)
    write_hdf5(path, [b], len(b), color=False)
    return path


def as_bundle_n(n: int):
    from paraxial.lightfield import noise_lightfield
    from paraxial.lightfield.io import as_bundle

    return as_bundle(noise_lightfield(n, rng=0))


def _picture():
    return np.random.default_rng(0).random((16, 16, 3))


def _lens():
    from paraxial import lens

    return lens.builtin("best_form_singlet", 0.2, f_number=8.0)


def _call(path: str, *args: Any, **kwargs: Any) -> Callable[[], Any]:
    def run() -> Any:
        mod, _, name = path.rpartition(".")
        return getattr(importlib.import_module(mod), name)(*args, **kwargs)
    return run


REQUESTS: dict[tuple[str, str], Callable[[], Any]] = {
    ("paraxial.img2rays", "n_rays"):
        lambda: _call("paraxial.img2rays", _picture(), 0.01, HUGE, 0.1, rng=0)(),
    ("paraxial.rays2img", "n_pixels"):
        lambda: _call("paraxial.rays2img", [0.0], [0.0], None, 1.0, 10**6)(),
    ("paraxial.render", "n_rays"): lambda: _call("paraxial.render", _scene(), HUGE, rng=0)(),
    ("paraxial.render_sensor_side", "spp"):
        lambda: _call("paraxial.render_sensor_side", _scene(), HUGE, rng=0)(),
    ("paraxial.render_sensor_side", "workers"):
        lambda: _call("paraxial.render_sensor_side", _scene(), 1, rng=0, workers=10**6)(),
    ("paraxial.dof_scene", "n_pixels"): _call("paraxial.dof_scene", 2.8, n_pixels=10**6),
    ("paraxial.dof_scene", "texture_pixels"):
        _call("paraxial.dof_scene", 2.8, n_pixels=16, texture_pixels=10**6),
    ("paraxial.glyph_scene", "n_pixels"): _call("paraxial.glyph_scene", n_pixels=10**6),
    ("paraxial.glyph_scene", "texture_pixels"):
        _call("paraxial.glyph_scene", n_pixels=16, texture_pixels=10**6),
    ("paraxial.knife_edge", "n_pixels"): _call("paraxial.knife_edge", 3.0, n_pixels=10**6),
    ("paraxial.knife_edge", "texture_pixels"):
        _call("paraxial.knife_edge", 3.0, n_pixels=16, texture_pixels=10**6),
    ("paraxial.point_source", "n_pixels"): _call("paraxial.point_source", 3.0, n_pixels=10**6),
    ("paraxial.lens.best_focus", "n_rays"):
        lambda: _call("paraxial.lens.best_focus", _layout(), 2.0, n_rays=HUGE)(),
    ("paraxial.lens.spot.sample_spot_rays", "n_rays"):
        lambda: _call("paraxial.lens.spot.sample_spot_rays", _layout(), 2.0, n_rays=HUGE)(),
    ("paraxial.lens.spot.spot", "n_rays"):
        lambda: _call("paraxial.lens.spot.spot", _layout(), 2.0, n_rays=HUGE)(),
    ("paraxial.lightfield.noise_lightfield", "n_rays"):
        _call("paraxial.lightfield.noise_lightfield", HUGE, rng=0),
    ("paraxial.lightfield.synthesize", "n_rays"):
        lambda: _call("paraxial.lightfield.synthesize", [_picture()], [-0.01], n_rays=HUGE,
                      rng=0)(),
    ("paraxial.lightfield.default_lightfield", "n_rays"):
        _call("paraxial.lightfield.default_lightfield", HUGE),
    ("paraxial.lightfield.draw_spec", "n_pictures"):
        _call("paraxial.lightfield.draw_spec", 1, n_pictures=10**6),
    ("paraxial.lightfield.refocus", "n_pixels"):
        lambda: _call("paraxial.lightfield.refocus", _lf(), 0.0, 0.02, 10**6)(),
    ("paraxial.lightfield.plan_search", "n_pixels"):
        lambda: _call("paraxial.lightfield.plan_search", _lf(), n_pixels=10**6)(),
    ("paraxial.lightfield.search", "n_pixels"):
        lambda: _call("paraxial.lightfield.search", _lf(), n_pixels=10**6)(),
    ("paraxial.lightfield.naive_curve", "n_steps"):
        lambda: _call("paraxial.lightfield.naive_curve", _lf(), (-0.01, 0.01), _window(),
                      n_steps=HUGE)(),
    ("paraxial.lightfield.naive_curve", "n_pixels"):
        lambda: _call("paraxial.lightfield.naive_curve", _lf(), (-0.01, 0.01), _window(),
                      n_pixels=10**6)(),
    ("paraxial.lightfield.naive_sweep", "n_steps"):
        lambda: _call("paraxial.lightfield.naive_sweep", _lf(), (-0.01, 0.01), _window(),
                      n_steps=HUGE)(),
    ("paraxial.lightfield.naive_sweep", "n_pixels"):
        lambda: _call("paraxial.lightfield.naive_sweep", _lf(), (-0.01, 0.01), _window(),
                      n_pixels=10**6)(),
    ("mitsuba_scenes.render.render", "spp"):
        lambda: _call("mitsuba_scenes.render.render", _scene(), spp=10**10)(),
    ("mitsuba_scenes.render.MitsubaRenderer.render", "spp"):
        lambda: _renderer().render(spp=10**10),
    ("mitsuba_scenes.render.MitsubaRenderer.render", "pass_spp"):
        lambda: _renderer().render(spp=64, pass_spp=0),
    ("mitsuba_scenes.build.build", "spp"):
        lambda: _call("mitsuba_scenes.build.build", _scene(), spp=10**10)(),
    ("mitsuba_scenes.build.sensor_dict", "spp"):
        lambda: _call("mitsuba_scenes.build.sensor_dict", _scene(), spp=10**10)(),
    ("mitsuba_scenes.real_lens.real_lens_scene", "spp"):
        lambda: _call("mitsuba_scenes.real_lens.real_lens_scene", _scene(), _lens(),
                      spp=10**10)(),
    ("mitsuba_scenes.real_lens.render_real_lens", "spp"):
        lambda: _call("mitsuba_scenes.real_lens.render_real_lens", _scene(), _lens(),
                      spp=10**10)(),
    ("mitsuba_scenes.real_lens.render_real_lens", "pass_spp"):
        lambda: _call("mitsuba_scenes.real_lens.render_real_lens", _scene(), _lens(), spp=64,
                      pass_spp=0)(),
    ("paraxial.binning.accumulate", "n_pixels"):
        _call("paraxial.binning.accumulate", np.zeros(3, np.intp), 10**6),
    ("paraxial.binning.flat_index", "n_pixels"):
        _call("paraxial.binning.flat_index", [0.0], [0.0], 1.0, 10**10),
    ("paraxial.binning.pixel_index", "n_pixels"):
        _call("paraxial.binning.pixel_index", [0.0], [0.0], 1.0, 10**10),
    ("paraxial.binning.pixel_edges", "n_pixels"): _call("paraxial.binning.pixel_edges", 1.0, HUGE),
    ("paraxial.lightfield.dither.dithered_images", "n_pixels"):
        lambda: _call("paraxial.lightfield.dither.dithered_images", _bundle(), 0.0, _window(),
                      10**6)(),
    ("paraxial.lightfield.finder.texture.texture_difference", "n_pixels"):
        lambda: _call("paraxial.lightfield.finder.texture.texture_difference",
                      [_bundle()], 0.0, 1e-3, _window(), 10**6)(),
    ("paraxial.lightfield.finder.texture.texture_test", "n_pixels"):
        lambda: _call("paraxial.lightfield.finder.texture.texture_test",
                      [_bundle()], 0.0, 1e-3, _window(), 10**6)(),
    ("paraxial.lightfield.refocus.refocus_indices", "n_pixels"):
        lambda: list(_call("paraxial.lightfield.refocus.refocus_indices", _bundle(), 0.0,
                           _window(), 10**10)()),
    ("paraxial.lightfield.refocus.refocused_images", "n_pixels"):
        lambda: _call("paraxial.lightfield.refocus.refocused_images", _bundle(), 0.0,
                      _window(), 10**6)(),
    ("paraxial.lightfield.separate.blur_kernel", "n_pixels"):
        _call("paraxial.lightfield.separate.blur_kernel", np.zeros(4), np.zeros(4), 0.01,
              0.02, 10**6),
    ("paraxial.lightfield.separate.high_pass", "sigma_pixels"):
        _call("paraxial.lightfield.separate.high_pass", np.zeros((8, 8)), 1e12),
    ("paraxial.lightfield.separate.detail_overlap", "sigma_pixels"):
        _call("paraxial.lightfield.separate.detail_overlap", np.zeros((2, 8, 8)), 1e12),
    ("paraxial.lightfield.separate.layer_transfer", "n_pixels"):
        lambda: _call("paraxial.lightfield.separate.layer_transfer", _bundle(), [0.0, 0.01],
                      0.02, 10**6)(),
    ("paraxial.lightfield.separate.picture_on_grid", "n_pixels"):
        lambda: _call("paraxial.lightfield.separate.picture_on_grid", np.ones((4, 4, 4)), 0.01,
                      (0.0, 0.0), 100, _window(), 10**6)(),
    ("paraxial.lightfield.separate.separate", "n_pixels"):
        lambda: _call("paraxial.lightfield.separate.separate", _lf(), [0.0, 0.01], _window(),
                      10**6)(),
    ("paraxial.lightfield.separate.separate", "iterations"):
        lambda: _call("paraxial.lightfield.separate.separate", _lf(), [0.0, 0.01], _window(),
                      16, iterations=HUGE)(),
    ("paraxial.lightfield.separate.deconvolve_layers", "iterations"):
        _call("paraxial.lightfield.separate.deconvolve_layers", np.zeros((2, 4, 4, 1)),
              np.ones((16, 2, 2), complex), iterations=HUGE),
    ("paraxial.lightfield.find_pictures_model", "n_angles"):
        lambda: _call("paraxial.lightfield.find_pictures_model", _lf(), n_angles=10**6)(),
    ("paraxial.lightfield.find_pictures_model", "n_pixels"):
        lambda: _call("paraxial.lightfield.find_pictures_model", _lf(), n_pixels=10**6)(),
    ("paraxial.lightfield.model.histogram.build_histogram", "n_angles"):
        lambda: _call("paraxial.lightfield.model.histogram.build_histogram", _source(), 0.0,
                      _window(), n_angles=10**6)(),
    ("paraxial.lightfield.model.histogram.build_histogram", "n_pixels"):
        lambda: _call("paraxial.lightfield.model.histogram.build_histogram", _source(), 0.0,
                      _window(), n_pixels=10**6)(),
    ("paraxial.lightfield.model.histogram.build_histograms", "n_angles"):
        lambda: _call("paraxial.lightfield.model.histogram.build_histograms", _source(),
                      [0.0, 0.01], _window(), n_angles=10**6)(),
    ("paraxial.lightfield.model.histogram.build_histograms", "n_pixels"):
        lambda: _call("paraxial.lightfield.model.histogram.build_histograms", _source(),
                      [0.0, 0.01], _window(), n_pixels=10**6)(),
    ("paraxial.lightfield.separate.check_iterations", "iterations"):
        _call("paraxial.lightfield.separate.check_iterations", HUGE),
    ("paraxial.lightfield.model.decompose.fit_layers", "iterations"):
        _call("paraxial.lightfield.model.decompose.fit_layers", None, None, [0.0],
              iterations=HUGE),
    ("paraxial.lightfield.source.RaySource.refocus", "n_pixels"):
        lambda: _source().refocus(0.0, 0.02, 10**6),
    ("paraxial.lightfield.source.RaySource.refocus_many", "n_pixels"):
        lambda: _source().refocus_many([0.0, 0.01], 0.02, 10**6),
    ("paraxial.lightfield.stack.focal_stack", "n_pixels"):
        lambda: _call("paraxial.lightfield.stack.focal_stack", _lf(), [0.0], _window(),
                      10**6)(),
    ("paraxial.lightfield.stack.sweep_distances", "n_coarse"):
        _call("paraxial.lightfield.stack.sweep_distances", (-0.01, 0.01), None, n_coarse=HUGE),
    ("paraxial.lightfield.stack.sweep_distances", "n_detail"):
        _call("paraxial.lightfield.stack.sweep_distances", (-0.01, 0.01), (-1e-3, 1e-3),
              n_detail=HUGE),
    ("paraxial.lightfield.stream.ChunkedSource", "chunk_rays"):
        lambda: _with_budget(lambda p: _call("paraxial.lightfield.stream.ChunkedSource", p,
                                             chunk_rays=HUGE)()),
    ("paraxial.lightfield.stream.open_lightfield", "chunk_rays"):
        lambda: _with_budget(lambda p: _call("paraxial.lightfield.stream.open_lightfield", p,
                                             memory_budget=1e3, chunk_rays=HUGE)()),
    ("paraxial.lightfield.stream_write.write_hdf5", "n_rays"):
        lambda: _in_tmp(lambda d: _call("paraxial.lightfield.stream_write.write_hdf5",
                                        f"{d}/f.h5", [as_bundle_n(100)], HUGE, color=False)()),
    ("paraxial.lightfield.stream_write.write_zarr", "n_rays"):
        lambda: _in_tmp(lambda d: _call("paraxial.lightfield.stream_write.write_zarr",
                                        f"{d}/f.zarr", [as_bundle_n(100)], HUGE,
                                        color=False)()),
    ("paraxial.rendering.sensor_geometry.stratified_points", "spp"):
        lambda: _call("paraxial.rendering.sensor_geometry.stratified_points", HUGE,
                      np.random.default_rng(0))(),
}


def _in_tmp(fn: Callable[[str], Any]) -> Any:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        return fn(d)


def _with_budget(fn: Callable[[str], Any]) -> Any:
    """``fn`` on a 5000-ray HDF5 field (280 kB in memory) under a 100 kB memory budget: a
    read chunk of every ray is past it."""
    from paraxial.limits import raised

    def run(d: str) -> Any:
        path = _h5_field(f"{d}/field.h5")
        with raised(memory_bytes=100_000):
            return fn(path)
    return _in_tmp(run)
