"""The hidden-image finder on synthetic light fields with known truth, and on pure noise.

Every light field here is made by :func:`paraxial.lightfield.synthesize` from pictures that
ship with scikit-image, at depths off any round grid; the truth is what was put in. A depth
counts as found when the error is below a quarter of the depth of field of the finder's finest
level (``pixel / θ_rms``), and the test also checks that this depth of field is smaller than the
spacing of the pictures, so that the tolerance means something.
"""

from __future__ import annotations

import numpy as np
import pytest
import skimage.data

from paraxial.lightfield import (
    LightFieldFileError,
    draw_spec,
    find_images,
    load,
    make_field,
    naive_sweep,
    noise_lightfield,
    plan_search,
    save,
    search,
    synthesize,
)


def _pic(name: str, step: int = 3) -> np.ndarray:
    return np.asarray(getattr(skimage.data, name)())[::step, ::step]


def _check(found, truth, fraction: float = 0.25) -> None:
    assert len(found) == len(truth), ([f.distance for f in found], [t.distance for t in truth])
    ds = [f.distance for f in found]
    assert ds == sorted(ds)
    for f, t in zip(found, truth, strict=True):
        assert abs(f.distance - t.distance) < fraction * f.depth_of_field, (f.distance, t)
    if len(truth) > 1:
        gaps = np.diff([t.distance for t in truth])
        assert found[0].depth_of_field < gaps.min()


def test_two_pictures_3mm_apart():
    lf, truth = synthesize([_pic("astronaut"), _pic("coffee")], [-0.03121, -0.03437],
                           n_rays=1_000_000, rng=5, widths=0.006, max_angle=0.25,
                           law="uniform")
    _check(find_images(lf, render=False), truth)


def test_pictures_tenths_of_a_metre_apart_with_lateral_offsets():
    lf, truth = synthesize([_pic("chelsea"), _pic("rocket"), _pic("camera")],
                           [-0.137, -0.291, -0.683], n_rays=1_000_000, rng=5,
                           widths=[0.01, 0.012, 0.009], max_angle=0.02, law="reference",
                           offsets=[(3e-3, 0.0), (-2e-3, 1e-3), (0.0, -3e-3)])
    _check(find_images(lf, render=False), truth)


def test_both_signs_of_distance():
    lf, truth = synthesize([_pic("coffee"), _pic("astronaut")], [0.0217, -0.0263],
                           n_rays=600_000, rng=6, widths=0.008, max_angle=0.15)
    plan = plan_search(lf)
    assert plan.d_range[0] < 0 < plan.d_range[1]
    _check(find_images(lf, render=False), truth)


@pytest.mark.parametrize("law", ["reference", "uniform"])
def test_angle_laws_and_unequal_spreads(law):
    lf, truth = synthesize([_pic("coffee"), _pic("astronaut"), _pic("chelsea")],
                           [-0.0411, -0.0483, -0.0562], n_rays=1_000_000, rng=7,
                           widths=0.008, max_angle=[0.15, 0.22, 0.3], law=law)
    _check(find_images(lf, render=False), truth)


def test_single_picture_few_rays():
    lf, truth = synthesize([_pic("rocket")], [-0.0377], n_rays=300_000, rng=8, widths=0.008,
                           max_angle=0.2)
    _check(find_images(lf, render=False), truth)


@pytest.mark.slow
def test_six_pictures_mixed_laws_and_offsets():
    names = ("astronaut", "coffee", "chelsea", "rocket", "camera", "immunohistochemistry")
    lf, truth = synthesize([_pic(n) for n in names],
                           [-0.0213, -0.0287, -0.0351, -0.0432, -0.0498, -0.0579],
                           n_rays=2_000_000, rng=5, widths=0.008, max_angle=0.2,
                           law=["reference", "uniform"] * 3,
                           offsets=[(5e-4 * i, -3e-4 * i) for i in range(6)])
    _check(find_images(lf, render=False), truth)


@pytest.mark.slow
def test_eight_pictures():
    """Eight pictures fill much of the searched range. Three failures this once showed: the
    survey's median baseline rose with them and hid the two weakest (4σ) from the detection
    sweep; a detection stretch ended where its curve was still 14σ high; and the finest
    level, blind to one fine-textured picture, refined noise 0.7 depths of field off."""
    names = ("astronaut", "coffee", "chelsea", "rocket", "camera", "immunohistochemistry",
             "cat", "horse")
    lf, truth = synthesize([_pic(n) for n in names],
                           [-0.0213, -0.0287, -0.0351, -0.0432, -0.0498, -0.0579, -0.0641,
                            -0.0733], n_rays=3_000_000, rng=2, widths=0.008, max_angle=0.2,
                           law=["reference", "uniform"] * 4)
    _check(find_images(lf, render=False), truth)


@pytest.mark.parametrize(("n_rays", "seed"), [(300_000, 0), (1_000_000, 1), (1_000_000, 2)])
def test_pure_noise_finds_nothing(n_rays, seed):
    res = search(noise_lightfield(n_rays, rng=seed), render=False)
    assert res.found == ()


@pytest.mark.parametrize("spec", [
    pytest.param(lambda: draw_spec(650), id="family-650"),
    pytest.param(lambda: draw_spec(20106, n_pictures=0), id="noise-20106"),
    pytest.param(lambda: draw_spec(20119, n_pictures=0), id="noise-20119"),
])
def test_the_envelope_of_a_structureless_bundle_is_not_a_picture(spec):
    """Pure-noise family draws (0.6-2.9 M rays) whose survey showed a narrow bump on the
    envelope of the bundle's own footprint, at its most compact plane, above the final
    threshold, and which the finder reported as a faint picture before ``FAINT_ENVELOPE_DOF``
    (at 4.0, 3.9 and 4.7σ)."""
    f = make_field(spec())
    assert f.truth == ()
    res = search(f.lightfield, render=False)
    assert res.found == ()


def test_found_records_renders_and_plan():
    lf, truth = synthesize([_pic("astronaut", 4), _pic("coffee", 4)], [-0.0252, -0.0391],
                           n_rays=500_000, rng=9, widths=0.007, max_angle=0.2)
    res = search(lf)
    win = res.plan.window
    assert res.plan.d_range[0] < truth[0].distance and truth[-1].distance < res.plan.d_range[1]
    for f in res.found:
        n = res.plan.level("C").n_pixels
        assert f.image.shape == (n, n, 3) and f.image.dtype == np.float32
        assert f.extent == win.extent
        assert f.significance > res.thresholds["C"]
        # the colour render holds every ray that fell in the window, colour sums = 1 per ray
        assert 0.5 * len(lf) < f.image.sum() <= len(lf) * 1.0001
    for f in res.found:                # a peak stands above zero; a sub-Poisson dip below
        assert f.kind in ("peak", "dip", "notch")
        if f.kind == "peak":
            assert f.score > 0
        elif f.kind == "dip":
            assert f.score < -res.thresholds["C"] * f.noise
    assert all(c.distance.size == c.score.size == c.noise.size for c in res.curves)
    assert {"A", "B"} <= {c.level for c in res.curves} <= {"A", "B", "C"}
    assert res.seconds["search"] > 0 and res.n_refocus > 0


def test_search_leaves_the_light_field_untouched():
    lf, _ = synthesize([_pic("coffee", 4)], [-0.0301], n_rays=200_000, rng=12, widths=0.008,
                       max_angle=0.2, offsets=[(1e-3, -5e-4)])
    before = [a.copy() for a in (lf.rays.x, lf.rays.y, lf.rays.theta_x, lf.rays.theta_y)]
    first = [f.distance for f in find_images(lf, render=False)]
    for a, b in zip(before, (lf.rays.x, lf.rays.y, lf.rays.theta_x, lf.rays.theta_y),
                    strict=True):
        np.testing.assert_array_equal(a, b)
    assert [f.distance for f in find_images(lf, render=False)] == first


def test_search_on_a_loaded_file(tmp_path):
    lf, truth = synthesize([_pic("chelsea", 4)], [-0.0333], n_rays=300_000, rng=10,
                           widths=0.008, max_angle=0.2)
    back = load(save(tmp_path / "lf.mat", lf))
    _check(find_images(back, render=False), truth)


def test_naive_sweep_peaks_at_a_single_picture():
    lf, truth = synthesize([_pic("coffee", 4)], [-0.0289], n_rays=300_000, rng=11,
                           widths=0.008, max_angle=0.2)
    plan = plan_search(lf)
    curve = naive_sweep(lf, (-0.04, -0.02), plan.window, n_steps=41, n_pixels=64)
    step = curve.distance[1] - curve.distance[0]
    assert abs(curve.distance[np.argmax(curve.score)] - truth[0].distance) <= step


def test_bad_arguments():
    lf = noise_lightfield(5000, rng=0)
    with pytest.raises(ValueError, match="alpha"):
        search(lf, alpha=1.5)
    with pytest.raises(ValueError, match="measure"):
        search(lf, measure="sharpness")
    with pytest.raises(ValueError, match="at least 1000 rays"):
        search(noise_lightfield(10, rng=0))
    with pytest.raises(ValueError, match="d_range"):
        plan_search(lf, d_range=(0.1, -0.1))
    assert issubclass(LightFieldFileError, ValueError)


def test_unshuffled_file_every_picture_found():
    """A file written picture by picture: every ray subset must span the whole file (an
    integer stride over 300 k rays for a 200 k-ray survey once read only the first two
    pictures' rays, and the last picture was missed)."""
    lf, truth = synthesize([_pic("coffee", 4), _pic("astronaut", 4), _pic("chelsea", 4)],
                           [-0.0262, -0.0341, -0.0437], n_rays=300_000, rng=3, widths=0.008,
                           max_angle=0.2, shuffle=False)
    _check(find_images(lf, render=False), truth)



def test_no_picture_reported_twice():
    """2 M rays of the embedded light field, seed 7: the rocket's weak peak once walked uphill
    at the finest level into its neighbour's, and that picture was reported twice. Whatever
    is found must be distinct pictures, each near a true depth."""
    from paraxial.lightfield import default_lightfield

    lf, truth = default_lightfield(2_000_000, seed=7)
    found = find_images(lf, render=False)
    ds = [f.distance for f in found]
    assert len(found) >= 3
    assert np.all(np.diff(ds) > min(f.depth_of_field for f in found) / 2), ds
    for f in found:
        assert min(abs(f.distance - t.distance) for t in truth) < 0.25 * f.depth_of_field


def test_the_finder_modules_import_by_their_dotted_path() -> None:
    """``paraxial.lightfield.search`` is the function; the finder's modules live under a name it
    does not shadow (``import paraxial.lightfield.search.refine`` failed when they did)."""
    import importlib

    import paraxial.lightfield as plf

    for name in ("plan", "sweep", "detect", "refine", "place", "texture", "records", "core"):
        mod = importlib.import_module(f"paraxial.lightfield.finder.{name}")
        assert mod.__name__.rsplit(".", 1)[-1] == name
    assert callable(plf.search) and plf.search is plf.finder.search
