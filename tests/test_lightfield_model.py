"""The model finder's building blocks against closed forms, and the finder on known fields.

Truth here is by construction: pictures placed at chosen depths by ``synthesize``, Poisson
counts drawn from known means; nothing is compared with the finder's own earlier output.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paraxial.bundle import RayBundle
from paraxial.lightfield import find_pictures_model, noise_lightfield, synthesize
from paraxial.lightfield.model.decompose import fit_layers, threshold
from paraxial.lightfield.model.histogram import RayHistogram, build_histogram, build_histograms
from paraxial.lightfield.model.references import BLUR_PIXELS, blur_rate, far_references, on_grid
from paraxial.lightfield.model.spectra import (
    bin_blur,
    kernel_spectra,
    laplacian_weights,
    refocus_spectra,
    score,
    shift_phases,
    view_spectra,
)
from paraxial.lightfield.refocus import Window
from paraxial.lightfield.source import CountingSource, InMemorySource


def _texture(seed: int, n: int = 48) -> np.ndarray:
    """A random block texture (grey, 0/1 blocks of 3 texels): detail at every scale."""
    g = np.random.default_rng(seed)
    blocks = g.random((n // 3, n // 3)) > 0.5
    return np.kron(blocks, np.ones((3, 3))).astype(np.float64)


def _field(distances, seed=0, n_rays=400_000, angle=0.08):
    pics = [_texture(seed + i) for i in range(len(distances))]
    return synthesize(pics, list(distances), n_rays=n_rays, rng=seed, widths=0.01,
                      max_angle=angle, law="uniform")


def _hist(counts: np.ndarray, width: float = 0.01) -> RayHistogram:
    a = counts.shape[0]
    th = (np.arange(a) - (a - 1) / 2) * 0.01
    return RayHistogram(counts.astype(np.float64), th, th.copy(), (0.01, 0.01), 0.0,
                        Window(0.0, 0.0, width), counts.shape[-1], int(counts.sum()))


def test_laplacian_weights_sum_to_the_stencil_noise_constant():
    # Σ_f L(f)² / G² = Σ stencil² = 16 + 4·1 = 20 (the Poisson noise term of the score)
    for g in (16, 17, 80):
        l2, mult = laplacian_weights(g)
        assert float((l2 * mult).sum()) / g ** 2 == pytest.approx(20.0)


def test_refocus_of_one_view_is_a_whole_pixel_roll():
    # one angle bin at θ = (p, 0)/δ shifts the view by exactly one column at δ
    g = 16
    img = np.random.default_rng(1).random((g, g))
    h = RayHistogram(img[None, None], np.array([1e-3]), np.array([0.0]), (1e-3, 1e-3), 0.0,
                     Window(0.0, 0.0, 0.016), g, 1)
    delta = h.pixel / 1e-3
    out = np.fft.irfft2(refocus_spectra(view_spectra(h), h, [delta])[0], s=(g, g))
    np.testing.assert_allclose(out, np.roll(img, 1, axis=1), atol=1e-12)


def test_kernel_at_zero_lag_is_the_identity_and_bin_blur_vanishes_at_d_star():
    h = _hist(np.ones((4, 4, 16, 16)))
    np.testing.assert_allclose(kernel_spectra(h, [0.0])[0], 1.0, atol=1e-12)
    np.testing.assert_allclose(bin_blur(h, [0.0])[0], 1.0)


@given(seed=st.integers(0, 2 ** 31 - 1), offset=st.floats(-0.05, 0.05))
@settings(max_examples=15, deadline=None)
def test_kernel_at_shifted_depths_is_the_kernel_of_the_summed_shift(seed, offset):
    # the model stack reuses one grid's phases for every layer: exp(−2πi f θ (δ + o)) is
    # the product of the phases of δ and of o, so a kernel at δ + o from δ's phases and the
    # offset equals the kernel computed at δ + o directly (any weights)
    g = np.random.default_rng(seed)
    h = _hist(g.random((5, 5, 17, 17)))
    w = g.random((5, 5))
    deltas = g.uniform(-0.1, 0.1, 7)
    direct = kernel_spectra(h, deltas + offset, w)
    np.testing.assert_allclose(kernel_spectra(h, deltas, w, offset=offset), direct,
                               atol=1e-10)
    np.testing.assert_allclose(kernel_spectra(h, deltas, w, offset=offset,
                                              phases=shift_phases(h, deltas)), direct,
                               atol=1e-10)
    # and the plain refocus of the views is the kernel of the views' own weights at δ
    # when every view holds the same image
    img = g.random((17, 17))
    flat = RayHistogram(np.broadcast_to(img, (5, 5, 17, 17)) * w[:, :, None, None], h.theta_x,
                        h.theta_y, h.bin_width, 0.0, h.window, 17, 1)
    np.testing.assert_allclose(refocus_spectra(view_spectra(flat), flat, deltas),
                               kernel_spectra(flat, deltas, w) * np.fft.rfft2(img),
                               atol=1e-8)


@pytest.mark.parametrize("mean", [0.5, 40.0, 3e4])
def test_band_in_single_precision_is_far_below_the_shot_noise(mean):
    # _band transforms in float32; against the band's definition in float64 (a direct DFT
    # of each 34² fine view at the 17² grid's frequencies, sampled at each coarse pixel's
    # centre, half a fine pixel from its first fine pixel), its error must stay below 1e-7
    # of a view's n rays (its largest coefficient) and 1e-3 of its shot noise sqrt(n) at
    # every frequency, here up to n = 3.5e7 (a centre shift of the wrong sign fails)
    from paraxial.lightfield.model.histogram import _band
    counts = np.random.default_rng(7).poisson(mean, (2, 3, 34, 34)).astype(np.float64)
    k_row = np.fft.fftfreq(17, 1.0 / 17)
    k_col = np.arange(9)
    pos = np.arange(34) - 0.5                      # fine pixel centres from the coarse centre
    f_row = np.exp(-2j * np.pi * np.outer(k_row, pos) / 34)
    f_col = np.exp(-2j * np.pi * np.outer(pos, k_col) / 34)
    ref = f_row @ counts @ f_col
    err = np.abs(_band(counts, 17) - ref).max(axis=(-2, -1))
    n = counts.sum(axis=(-2, -1))
    assert np.all(err < 1e-7 * n)
    assert np.all(err < 1e-3 * np.sqrt(n))


def _poisson_z(seed: int, draws: int, band: bool) -> np.ndarray:
    """z-scores of the corrected score of Poisson counts of a smooth λ, at two depths per
    draw: plain 16² px counts, or counts binned twice finer and cropped to the 17² grid's
    band (each fine view's Poisson noise has the same power per frequency, so the same σ
    should hold)."""
    from paraxial.lightfield.model.histogram import _band
    g = np.random.default_rng(seed)
    n = 34 if band else 16
    xx = np.mgrid[:n, :n][1]
    lam = (1.5 if band else 5.0) * (1.2 + np.cos(2 * np.pi * xx / n)) * np.ones((3, 3, 1, 1))
    z = []
    for _ in range(draws):
        counts = g.poisson(lam).astype(np.float64)
        if band:
            h = _hist(counts.reshape(3, 3, 17, 2, 17, 2).sum(axis=(3, 5)))
            h = RayHistogram(h.counts, h.theta_x, h.theta_y, h.bin_width, 0.0, h.window, 17,
                             h.n_rays, spectra=_band(counts, 17))
        else:
            h = _hist(counts)
        s, sig = score(refocus_spectra(view_spectra(h), h, [0.0, 0.3]), h.n_on_grid)
        z.extend(s / sig)
    return np.asarray(z)


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 2 ** 31 - 1), st.booleans())
def test_score_of_poisson_counts_is_zero_mean_with_the_stated_sigma(seed, band):
    # the corrected score's z over many draws has mean ~0 and spread ~1 (the closed-form
    # σ); 150 draws at two depths, so a 0.25 tolerance is ~3.5 sd
    z = _poisson_z(seed, 150, band)
    assert abs(np.mean(z)) < 0.25
    assert 0.75 < np.std(z) < 1.25


def test_one_picture_is_found_at_its_depth_within_its_uncertainty():
    syn = _field([0.03])
    r = find_pictures_model(syn.lightfield)
    assert len(r.layers) == 1
    la = r.layers[0]
    assert la.uncertainty > 0
    assert abs(la.distance - 0.03) <= 3 * la.uncertainty + 0.05 * r.depth_of_field


def test_two_pictures_apart_are_both_found():
    syn = _field([-0.02, 0.04], seed=3)
    r = find_pictures_model(syn.lightfield)
    found = sorted(la.distance for la in r.layers)
    assert len(found) == 2
    np.testing.assert_allclose(found, [-0.02, 0.04], atol=0.25 * r.depth_of_field)


def test_pure_noise_gives_no_detection_at_the_stated_rate():
    # α = 0.01 per field: over 12 fields, more than one detection would be a rate > 8 %
    hits = 0
    for seed in range(12):
        lf = noise_lightfield(300_000, rng=seed, spread=0.004, angle=0.05)
        hits += bool(find_pictures_model(lf).layers)
    assert hits <= 1


def test_layers_are_non_negative_pictures_and_weights():
    syn = _field([-0.01, 0.02], seed=5, n_rays=200_000)
    src = InMemorySource(syn.lightfield)
    h = build_histogram(src, 0.0, Window(0.0, 0.0, 0.014))
    fit = fit_layers(view_spectra(h), h, np.array([-0.01, 0.02]))
    pics = np.fft.irfft2(fit.pictures, s=(h.grid, h.grid), axes=(-2, -1))
    assert pics.min() >= -1e-9 * pics.max()
    assert fit.weights.min() >= 0


@pytest.mark.parametrize("render", [False, True])
def test_the_rays_are_read_the_number_of_times_claimed(render):
    syn = _field([0.03], n_rays=200_000)
    src = CountingSource(InMemorySource(syn.lightfield))
    r = find_pictures_model(src, render=render)
    assert src.passes == r.passes == (2 if render and r.layers else 1)
    assert src.spread_rays <= 250_000              # one pilot: the plan's and the angle bins'


def test_bad_alpha_is_refused_by_name():
    lf = noise_lightfield(5_000, rng=0)
    with pytest.raises(ValueError, match="alpha"):
        find_pictures_model(lf, alpha=1.5)
    with pytest.raises(ValueError, match="noise_scale"):
        find_pictures_model(lf, noise_scale=0.0)


def test_threshold_is_the_bonferroni_quantile():
    from scipy.stats import norm
    assert threshold(0.01, 100) == pytest.approx(norm.isf(1e-4))


def _fine_texture_rays(n_rays: int, shift: float, seed: int = 0):
    """Rays on a 1-texel random texture finer than the histogram's pixels (strong aliasing at
    plain pixels), all through the plane d = 0 with tiny angles, moved by ``shift`` (m) in x."""
    from paraxial.lightfield.io import LightField
    from paraxial.rays import img2rays
    tex = (np.random.default_rng(seed).random((256, 256)) > 0.5).astype(np.float64)
    b = img2rays(tex, 0.012, n_rays, 1e-4, rng=seed, law="uniform")
    return LightField.from_arrays(b.x + np.float32(shift), b.y, b.theta_x, b.theta_y)


@pytest.mark.parametrize("shift_px", [0.3, 0.5])
def test_band_limited_views_turn_a_sub_pixel_shift_into_a_phase(shift_px):
    # the model assumes a view shifted by s is the view times exp(−2πi f s); with plain
    # pixels a texture finer than a pixel breaks that (aliasing), with the band-limited
    # spectra it holds up to the fine pixels' own aliasing and the shot noise
    win = Window(0.0, 0.0, 0.016)
    err = {}
    for ov in (1, 2):
        h0 = build_histogram(InMemorySource(_fine_texture_rays(400_000, 0.0)), 0.0, win,
                             n_angles=1, oversample=ov)
        s = shift_px * h0.pixel
        h1 = build_histogram(InMemorySource(_fine_texture_rays(400_000, s)), 0.0, win,
                             n_angles=1, oversample=ov)
        f_col = np.fft.rfftfreq(h0.grid, h0.pixel)
        moved = view_spectra(h0) * np.exp(-2j * np.pi * f_col * s)
        w = np.prod(laplacian_weights(h0.grid), axis=0)
        err[ov] = (float(np.sum(np.abs(view_spectra(h1) - moved) ** 2 * w))
                   / float(np.sum(np.abs(view_spectra(h0)) ** 2 * w)))
    assert err[2] < 0.5 * err[1]


def test_angle_bins_stand_for_their_rays_mean_angle():
    # the peaked ("reference") law fills its central bins unevenly: each bin's angle is its
    # rays' mean, computed here from the same edges with np.digitize
    from paraxial.lightfield.model.histogram import ANGLE_TRIM
    syn = synthesize([_texture(2)], [0.01], n_rays=300_000, rng=2, widths=0.01,
                     max_angle=0.08, law="reference")
    b = syn.lightfield.rays
    tx, ty = b.theta_x.astype(np.float64), b.theta_y.astype(np.float64)
    h = build_histogram(InMemorySource(syn.lightfield), 0.0, Window(0.0, 0.0, 0.014),
                        n_angles=8, pilot=(tx, ty))
    span = [np.percentile(t, [ANGLE_TRIM, 100 - ANGLE_TRIM]) for t in (tx, ty)]
    counted = np.ones(tx.size, dtype=bool)
    for t, (lo, hi) in zip((tx, ty), span, strict=True):
        counted &= (t >= lo) & (t < hi)
    for t, (lo, hi), centre in zip((tx, ty), span, (h.theta_x, h.theta_y), strict=True):
        k = np.clip(np.digitize(t, np.linspace(lo, hi, 9)) - 1, 0, 7)
        want = np.array([t[counted & (k == i)].mean() for i in range(8)])
        # within 0.1 % of the span; the bins' centres are off by up to ~1 %
        np.testing.assert_allclose(centre, want, rtol=0, atol=1e-3 * (hi - lo))


def test_sigma_on_a_subset_equals_the_full_sigma_there():
    h = _hist(np.random.default_rng(4).poisson(3.0, (3, 3, 16, 16)))
    stack = refocus_spectra(view_spectra(h), h, np.linspace(-0.2, 0.2, 7))
    s_all, sig_all = score(stack, h.n_on_grid)
    s_sub, sig_sub = score(stack, h.n_on_grid, only=np.array([1, 4]))
    np.testing.assert_allclose(s_sub, s_all)
    np.testing.assert_allclose(sig_sub[[1, 4]], sig_all[[1, 4]])
    assert np.isnan(sig_sub[[0, 2, 3, 5, 6]]).all()


def test_the_scan_grid_is_bounded_on_a_long_range():
    from paraxial.lightfield.model.greedy import MAX_SAMPLES
    syn = _field([0.03], n_rays=150_000, angle=0.3)
    r = find_pictures_model(syn.lightfield)
    assert r.decomposition.grid.size <= MAX_SAMPLES


def test_histograms_at_several_planes_equal_one_histogram_each():
    # one pass that bins every ray at two planes gives what two single-plane passes give
    syn = _field([-0.01, 0.02], seed=7, n_rays=120_000)
    src = InMemorySource(syn.lightfield)
    win = Window(0.0, 0.0, 0.014)
    both = build_histograms(src, [-0.01, 0.02], win)
    for h, ref in zip(both, (-0.01, 0.02), strict=True):
        one = build_histogram(src, ref, win)
        assert h.reference == ref
        np.testing.assert_array_equal(h.counts, one.counts)
        np.testing.assert_array_equal(h.theta_x, one.theta_x)
    # the planes differ: the rays land elsewhere on the grid
    assert not np.array_equal(both[0].counts, both[1].counts)
    with pytest.raises(ValueError, match="references"):
        build_histograms(src, [], win)
    with pytest.raises(ValueError, match="references"):
        build_histograms(src, [float("nan")], win)


@given(n=st.integers(2, 70), a=st.integers(1, 6))
@settings(max_examples=12, deadline=None)
def test_any_pixel_count_gives_an_odd_grid_whose_views_keep_their_rays(n, a):
    # odd n_pixels once made an even grid that the band crop could not shift (a NumPy
    # broadcast error); the band-limited spectra's zero frequency is each view's ray count
    src = InMemorySource(_field([0.004], seed=3, n_rays=20_000).lightfield)
    h = build_histogram(src, 0.004, Window(0.0, 0.0, 0.014), n_pixels=n, n_angles=a)
    assert h.grid % 2 == 1 and h.grid >= n
    assert h.pixel == pytest.approx(0.014 / n)
    spec = view_spectra(h)
    assert spec.shape == (a, a, h.grid, h.grid // 2 + 1)
    np.testing.assert_allclose(spec[:, :, 0, 0].real, h.counts.sum(axis=(2, 3)), rtol=1e-9,
                               atol=1e-6)


@given(px=st.integers(3, 400), spread=st.floats(0.0005, 0.05))
@settings(max_examples=25, deadline=None)
def test_on_grid_is_the_share_of_rays_inside_the_grid(px, spread):
    # rays spread evenly over [-spread, spread] in x at plane 0, at x = 0 in y, no angle:
    # the share inside a grid of half-side ``half`` is min(1, half/spread)
    n = 20_001
    x = np.linspace(-spread, spread, n)
    b = RayBundle(x=x, y=np.zeros(n), theta_x=np.zeros(n), theta_y=np.zeros(n))
    hist = RayHistogram(np.zeros((1, 1, px, px)), np.zeros(1), np.zeros(1), (0.01, 0.01),
                        0.0, Window(0.0, 0.0, 0.01), 64, 0)
    half = px * 0.01 / 64 / 2
    assert abs(on_grid(hist, b, 0.0) - min(1.0, half / spread)) <= 2 / n
    # at another plane the rays move by d·θ: with θ = 0 nothing changes
    assert on_grid(hist, b, 3.0) == on_grid(hist, b, 0.0)


def test_far_planes_are_only_where_the_bins_blur_and_the_grid_holds_the_rays():
    syn = _field([0.0], seed=8, n_rays=100_000)
    src = InMemorySource(syn.lightfield)
    h = build_histogram(src, 0.0, Window(0.0, 0.0, 0.014))
    pilot = src.spread(100_000)
    reach = BLUR_PIXELS / blur_rate(h)
    depths = np.array([0.5 * reach, 1.5 * reach, 1.6 * reach, -3 * reach, 400 * reach])
    z = np.array([10.0, 9.0, 8.0, 1.0, 20.0])
    # the first is within reach of d*, the third within reach of the second, the fourth is
    # below the least z, and at the last the light has spread off the grid: one plane, at
    # the second
    assert on_grid(h, pilot, 400 * reach) < 0.5
    assert far_references(h, depths, z, pilot, 4) == [1.5 * reach]
    assert far_references(h, depths, z, pilot, 1) == []


def test_bad_max_planes_is_refused_by_name():
    lf = noise_lightfield(5_000, rng=0)
    with pytest.raises(ValueError, match="max_planes"):
        find_pictures_model(lf, max_planes=0)
