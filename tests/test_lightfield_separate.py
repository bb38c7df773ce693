"""Separating the pictures of a light field: against closed forms and against the truth.

The truth is what was put in: the pictures' own texels binned on the refocus grid
(:func:`paraxial.lightfield.separate.picture_on_grid`), compared in the recoverable band.
"""

from __future__ import annotations

import numpy as np
import pytest
import skimage.data
from scipy.special import j1

from compare.metrics import ssim
from paraxial.bundle import RayBundle
from paraxial.lightfield import synthesize
from paraxial.lightfield.refocus import Window
from paraxial.lightfield.separate import (
    band_cutoff,
    deconvolve_layers,
    high_pass,
    layer_transfer,
    picture_on_grid,
    separate,
)
from paraxial.pixels import as_rgba
from paraxial.rays import cone_slopes

NAMES = ("astronaut", "coffee", "chelsea")


def _pic(name: str, step: int = 3) -> np.ndarray:
    return np.asarray(getattr(skimage.data, name)())[::step, ::step]


def _slopes(n: int, law: str, max_angle: float, seed: int) -> RayBundle:
    tx, ty = cone_slopes(n, max_angle, law, np.random.default_rng(seed))
    z = np.zeros(n, np.float32)
    return RayBundle._unchecked(z, z.copy(), tx, ty, None)


def test_band_edge_of_two_pictures_matches_the_uniform_disk_closed_form():
    # uniform slopes over a disk of radius t = tan θmax: the blur of Δd is a disk of radius
    # R = Δd·t with transfer a(f) = 2 J1(2πfR)/(2πfR); for two pictures H = [[1, a], [a, 1]],
    # σ_min = 1 − |a|, so σ_min >= 0.5 from the first x = 2πfR with 2 J1(x)/x = 0.5 on
    x = np.linspace(0.5, 4.0, 100_001)
    x_half = x[np.argmin(np.abs(2 * j1(x) / x - 0.5))]
    t, dd, width, n = np.tan(0.2), 3e-3, 12e-3, 128
    rays = _slopes(2_000_000, "uniform", 0.2, 1)
    f_c = band_cutoff(layer_transfer(rays, [0.0, dd], width, n), width / n)
    expected = x_half / (2 * np.pi * dd * t)
    assert abs(f_c - expected) < 1.5 / width, (f_c, expected)   # within 1.5 frequency bins


def test_noiseless_layers_are_recovered_in_the_band():
    rng = np.random.default_rng(3)
    n, width = 64, 12e-3
    rays = _slopes(500_000, "reference", 0.2, 2)
    ds = [-0.040, -0.043, -0.046]
    h = layer_transfer(rays, ds, width, n)
    # detail at all scales down to ~2 px (white noise would sit where the blur removes the
    # neighbours anyway), non-negative
    from scipy.ndimage import gaussian_filter
    field = gaussian_filter(rng.normal(0.0, 1.0, (3, n, n, 1)), (0, 1.5, 1.5, 0), mode="wrap")
    truth = np.clip(1.0 + field / field.std(), 0, None)
    truth = truth * (rng.random((3, 1, 1, 1)) + 0.5)
    spec = np.moveaxis(np.fft.fft2(truth, axes=(1, 2)).reshape(3, n * n, 1), 1, 0)
    stack = np.real(np.fft.ifft2(np.moveaxis(h @ spec, 0, 1).reshape(3, n, n, 1),
                                 axes=(1, 2)))
    got = deconvolve_layers(stack, h, regularization=1e-4, iterations=300)
    f_c = band_cutoff(h, width / n)
    sig_px = np.sqrt(np.log(2) / (2 * np.pi ** 2)) * n / (width * f_c)
    for k in range(3):
        t_band = high_pass(truth[k, :, :, 0], sig_px)
        err = high_pass(got[k, :, :, 0], sig_px) - t_band
        assert np.sqrt(np.mean(err ** 2)) < 0.1 * np.sqrt(np.mean(t_band ** 2)), k
        # and the raw stack is far from it: the others' light is really there
        raw_err = high_pass(stack[k, :, :, 0], sig_px) - t_band
        assert np.sqrt(np.mean(raw_err ** 2)) > 0.3 * np.sqrt(np.mean(t_band ** 2)), k


def _band_ssims(sep, truth, pics):
    sp = sep.band_sigma_pixels()
    raw, mine = [], []
    for k, (t, p) in enumerate(zip(truth, pics, strict=True)):
        ref = picture_on_grid(as_rgba(p, "p"), t.width, t.offset, t.n_rays, sep.window,
                              sep.n_pixels).sum(-1)
        ref = high_pass(ref, sp)
        raw.append(ssim(high_pass(sep.refocused[k].sum(-1), sp), ref).ssim)
        if sep.separated is not None:
            mine.append(ssim(high_pass(sep.separated[k].sum(-1), sp), ref).ssim)
    return np.array(raw), np.array(mine)


def test_overlapping_pictures_come_out_closer_to_the_truth_than_the_raw_refocus():
    pics = [_pic(nm) for nm in NAMES]
    ds = [-0.0312, -0.0344, -0.0371]
    lf, truth = synthesize(pics, ds, n_rays=1_500_000, rng=7, widths=0.008,
                           max_angle=0.2, law="reference")
    order = sorted(range(3), key=lambda i: ds[i])
    sep = separate(lf, [t.distance for t in truth], Window(0.0, 0.0, 0.0095), 64)
    assert sep.applied, sep.reason
    assert 0 < sep.band_cutoff < np.inf
    raw, mine = _band_ssims(sep, truth, [pics[i] for i in order])
    assert np.all(mine > raw + 0.05), (raw, mine)


def test_pictures_side_by_side_are_not_separated():
    pics = [_pic("astronaut", 6), _pic("coffee", 6)]
    lf, truth = synthesize(pics, [-0.0312, -0.0344], n_rays=600_000, rng=8, widths=0.004,
                           max_angle=0.2, law="reference", offsets=[(-3.5e-3, 0), (3.5e-3, 0)])
    sep = separate(lf, [t.distance for t in truth], Window(0.0, 0.0, 0.013), 64)
    assert not sep.applied
    assert sep.separated is None
    assert "do not overlap" in sep.reason
    assert sep.overlap[0, 1] < 0.05 and sep.overlap[1, 0] < 0.05


def test_picture_on_grid_is_the_expected_refocus_of_that_picture_alone():
    p = _pic("coffee", 4)
    lf, (t,) = synthesize([p], [-0.02], n_rays=2_000_000, rng=9, widths=0.008)
    win = Window(0.0, 0.0, 0.0096)
    sep = separate(lf, [t.distance], win, 32)
    assert not sep.applied and "only one picture" in sep.reason
    exp = picture_on_grid(as_rgba(p, "p"), t.width, t.offset, t.n_rays, win, 32)
    got = sep.refocused[0]
    assert abs(got.sum() - t.n_rays) < 1e-4 * t.n_rays
    # the rays are shared out exactly (floor/ceil of the expected count per texel) and
    # jittered inside their texel, so the residual is at most Poisson-sized, and unbiased
    grey_e, grey_g = exp.sum(-1), got.sum(-1)
    z = (grey_g - grey_e)[grey_e > 100] / np.sqrt(grey_e[grey_e > 100])
    assert z.std() < 1.2 and abs(z.mean()) < 0.1, (z.std(), z.mean())


@pytest.mark.parametrize(("kw", "word"), [({"regularization": -1.0}, "regularization"),
                                          ({"iterations": -2}, "iterations")])
def test_bad_parameters_name_themselves(kw, word):
    h = np.ones((16, 1, 1), complex)
    with pytest.raises(ValueError, match=word):
        deconvolve_layers(np.ones((1, 4, 4, 1)), h, **kw)


def test_empty_distances_are_an_error():
    lf, _ = synthesize([_pic("coffee", 8)], [-0.02], n_rays=10_000, rng=1)
    with pytest.raises(ValueError, match="distances"):
        separate(lf, [], Window(0.0, 0.0, 0.01), 16)
