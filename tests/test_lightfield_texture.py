"""The texture test that tells one picture's notch from a pair of pictures.

:func:`paraxial.lightfield.finder.texture.texture_difference` is about 0 where two depths show
one picture blurred alike (either side of its focus) and about 1 where each shows a different
picture. Checked on stratified synthetic light fields (the kind whose sub-Poisson counts cut
the notch), against an exact identity (the same depth twice gives 0: the per-ray noise
correction cancels the difference's noise exactly), and through the finder on the family
member where spacing alone read a pair as a notch.
"""

from __future__ import annotations

import numpy as np
import pytest
import skimage.data
from scipy.signal import find_peaks

from paraxial.bundle import RayBundle
from paraxial.lightfield import draw_spec, find_images, make_field, synthesize
from paraxial.lightfield.family import theta_rms
from paraxial.lightfield.finder.refine import NOTCH_BELOW_SIGMA, NOTCH_MAX_DIFFERENCE, features
from paraxial.lightfield.finder.sweep import SplitCurve
from paraxial.lightfield.finder.texture import TextureDifference, texture_difference, texture_test
from paraxial.lightfield.focus import laplacian_energy
from paraxial.lightfield.refocus import Window, refocused_images
from paraxial.lightfield.truth import match_depths

_WINDOW = Window(0.0, 0.0, 0.012)
_N = 100
_CONE = 0.03


def _dof(law: str) -> float:
    """Depth of field (m) of a 100-px refocus of the 12 mm window under the cone below."""
    return _WINDOW.pixel(_N) / theta_rms(_CONE, law)


def _pic(name: str) -> np.ndarray:
    return np.asarray(getattr(skimage.data, name)())


def _field(names, depths, seed, law="reference", tilt=0.0, n_rays=1_000_000) -> RayBundle:
    lf, _ = synthesize([_pic(n) for n in names], depths, n_rays=n_rays, rng=seed,
                       widths=0.010, max_angle=_CONE, law=law)
    r = lf.rays
    if tilt:
        # the whole cone turned by ``tilt`` (rad): positions as recorded by a tilted camera
        return RayBundle(r.x, r.y, r.theta_x + np.float32(tilt), r.theta_y, None)
    return r


def _maxima_near(rays: RayBundle, zs: tuple[float, float], dof: float) -> list[float]:
    """For each depth in ``zs`` (m), the local maximum of the noise-corrected Laplacian
    energy nearest to it, on a sweep a tenth of a depth of field fine from one depth of field
    before the first to one after the last: where the finder would test two peaks."""
    ds = np.arange(zs[0] - dof, zs[-1] + dof, dof / 10)
    e = np.array([laplacian_energy(refocused_images(rays, d, _WINDOW, _N)[0]) for d in ds])
    tops = ds[find_peaks(e)[0]]
    return [float(tops[np.argmin(np.abs(tops - z))]) for z in zs]


@pytest.mark.parametrize("law", ["reference", "uniform"])
@pytest.mark.parametrize("half_sep", [0.3, 0.5, 0.7])
def test_either_side_of_one_pictures_focus_reads_as_the_same_picture(law, half_sep):
    z, dof = -0.05, _dof(law)
    rays = _field(["camera"], [z], 3, law)
    q = texture_difference([rays], z - half_sep * dof, z + half_sep * dof, _WINDOW, _N)
    assert q < NOTCH_MAX_DIFFERENCE / 2, q


@pytest.mark.parametrize("law", ["reference", "uniform"])
def test_a_pair_one_and_a_bit_depths_of_field_apart_reads_as_two(law):
    """Concentric pictures 1.2 depths of field apart, tested at the focus curve's two
    maxima. Each image keeps its neighbour blurred by 1.2 DoF; the reference law's peaked
    cone blurs less of the texture away than the uniform disc, so it reads lower (about
    0.26 against 0.53 when this was written), both above the threshold."""
    z, dof = -0.05, _dof(law)
    rays = _field(["camera", "astronaut"], [z, z + 1.2 * dof], 1, law, n_rays=2_000_000)
    a, b = _maxima_near(rays, (z, z + 1.2 * dof), dof)
    assert a < b
    q = texture_difference([rays], a, b, _WINDOW, _N)
    assert q > NOTCH_MAX_DIFFERENCE, q


def test_a_tilted_cone_is_followed_not_mistaken_for_two_pictures():
    """The median angle moves the picture by Δz·θ̄ between the two depths (here 0.02 rad over
    1.2 DoF: about 10 px); the windows follow it."""
    z, dof = -0.05, _dof("reference")
    rays = _field(["camera"], [z], 3, tilt=0.02)
    q = texture_difference([rays], z - 0.6 * dof, z + 0.6 * dof, _WINDOW, _N)
    assert q < NOTCH_MAX_DIFFERENCE / 2, q


def test_the_same_depth_twice_differs_by_nothing():
    """At ``d_a == d_b`` every ray lies in the same pixel twice: the difference image is zero
    and its noise correction (the two self terms less twice the cross term) is zero too, so
    ``q`` is 0 up to rounding, whatever the rays (here a structureless Gaussian bundle well
    inside the window)."""
    rng = np.random.default_rng(4)
    n = 200_000
    rays = RayBundle(rng.normal(0, 1e-3, n), rng.normal(0, 1e-3, n), rng.normal(0, 0.02, n),
                     rng.normal(0, 0.02, n))
    q = texture_difference([rays], 0.01, 0.01, _WINDOW, _N)
    assert abs(q) < 1e-9


def test_pooled_bundles_count_as_one_ray_set():
    z, dof = -0.05, _dof("reference")
    rays = _field(["camera"], [z], 5, n_rays=400_000)
    half = len(rays) // 2
    parts = [RayBundle(*(v[sl] for v in (rays.x, rays.y, rays.theta_x, rays.theta_y)), None)
             for sl in (slice(None, half), slice(half, None))]
    a, b = z - 0.5 * dof, z + 0.5 * dof
    whole = texture_difference([rays], a, b, _WINDOW, _N)
    assert np.isfinite(whole)
    assert texture_difference(parts, a, b, _WINDOW, _N) == pytest.approx(whole, rel=1e-9)


def _two_peaks():
    d = np.arange(0.0, 40.0, 0.1)
    s = 10 * (np.exp(-0.5 * ((d - 19.4) / 0.3) ** 2) + np.exp(-0.5 * ((d - 20.6) / 0.3) ** 2))
    return SplitCurve(d, s, np.zeros_like(d), np.ones_like(d)), np.ones_like(d)


@pytest.mark.parametrize(("difference", "kinds"), [
    (None, ["notch"]),
    (lambda a, b: TextureDifference(0.0, 0.0), ["notch"]),
    (lambda a, b: TextureDifference(1.0, 0.0), ["peak", "peak"]),
    (lambda a, b: TextureDifference(1.0, 0.6), ["notch"]),     # a difference within noise
])
def test_features_split_a_notch_whose_peaks_differ_in_texture(difference, kinds):
    curve, sigma = _two_peaks()
    found = features(curve, sigma, 3.0, 1.0, difference)
    assert [f.kind for f in found] == kinds
    if len(found) == 2:
        assert [f.distance for f in found] == pytest.approx([19.4, 20.6], abs=0.1)


def test_a_valley_below_zero_stays_a_notch_whatever_the_texture():
    """Peaks 1.6 DoF apart over a valley 3σ below zero (too shallow to be a dip at k = 5): a
    Poisson score's mean is never below zero, so the valley is one picture's deficit, even
    where its flanks differ (one may be a neighbour's peak)."""
    d = np.arange(0.0, 40.0, 0.1)
    s = (10 * (np.exp(-0.5 * ((d - 19.2) / 0.3) ** 2) + np.exp(-0.5 * ((d - 20.8) / 0.3) ** 2))
         - 3.6 * np.exp(-0.5 * ((d - 20.0) / 0.15) ** 2))
    assert -5.0 < s[200] < -NOTCH_BELOW_SIGMA
    curve = SplitCurve(d, s, np.zeros_like(d), np.ones_like(d))
    found = features(curve, np.ones_like(d), 5.0, 1.0,
                     lambda a, b: TextureDifference(1.0, 0.0))
    assert [f.kind for f in found] == ["notch"]
    assert found[0].distance == pytest.approx(20.0, abs=0.05)


def test_the_family_pair_spacing_read_as_a_notch_is_two_pictures():
    """Family seed 611 (as drawn before the realism): pictures at −500 and −493 mm (5 % and
    12 % of 0.64 M rays), 1.28 level-C depths of field apart, which the finder read as one
    notched picture at −496.8 mm (0.59 DoF from either) before the texture test."""
    f = make_field(draw_spec(611, n_rays_range=(500_000, 10_000_000), realism=False))
    found = find_images(f.lightfield, render=False)
    truth = [t.distance for t in f.truth]
    dof = max(x.depth_of_field for x in found)
    pairs = match_depths([x.distance for x in found], truth, [dof] * len(truth))
    assert len(pairs) == len(found), ([x.distance for x in found], truth)   # none spurious
    for i, _, err in pairs:
        assert abs(err) <= 0.25 * found[i].depth_of_field, (found[i].distance, err)
    pair = {j for j, t in enumerate(truth) if abs(t + 0.4965) < 0.005}
    assert len(pair) == 2 and pair <= {j for _, j, _ in pairs}, (truth, pairs)


@pytest.mark.parametrize("n_rays", [500_000, 2_000_000])
def test_the_texture_tests_noise_estimate_bounds_its_spread_over_ray_draws(n_rays):
    """``sigma`` of :func:`texture_test` against the spread of ``q`` over 10 independent ray
    draws of one picture, read either side of its focus (the case the noise decides, fresh
    check seed 1965). An upper estimate (it counts the two depths' counts as independent),
    so the spread stays below it; and it tracks the spread (0.4-0.9 of it on 16 draws each at
    0.4-3 M rays, where ``sigma`` fell 17-fold), so it stays above a quarter of it."""
    z, dof = -0.05, _dof("reference")
    qs, sigmas = [], []
    for seed in range(10):
        t = texture_test([_field(["camera"], [z], 100 + seed, n_rays=n_rays)],
                         z - 0.375 * dof, z + 0.375 * dof, _WINDOW, _N)
        qs.append(t.q)
        sigmas.append(t.sigma)
    spread, sigma = float(np.std(qs, ddof=1)), float(np.mean(sigmas))
    assert 0.25 * sigma < spread < 1.0 * sigma, (spread, sigma)
    assert abs(np.mean(qs)) < 2 * sigma          # one picture: about 0
