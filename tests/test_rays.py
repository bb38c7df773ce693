"""paraxial.rays: exact ray budget, brightness-proportional allocation, laws, colour, binning."""

import numpy as np
import pytest
from scipy import stats

from paraxial.elements import free_space
from paraxial.rays import allocate_counts, img2rays, rays2img, to_display_uint8


def _glyph(n=8):
    """An asymmetric F-like glyph, row 0 on top: stem on the left, long arm on top."""
    g = np.zeros((n, n), dtype=np.float32)
    g[1:-1, 1] = 1.0
    g[1, 1:-1] = 1.0
    g[n // 2, 1:n // 2 + 1] = 1.0
    return g


def test_exact_count_and_proportional_allocation():
    img = np.array([[0.2, 0.6], [0.0, 0.1]], dtype=np.float32)
    for n in (1, 7, 1000, 12345):
        b = img2rays(img, 0.02, n, 0.01, rng=n)
        assert len(b) == n
        counts, _, _ = rays2img(b.x, b.y, None, 0.02, 2)
        expected = n * img / img.sum()
        assert np.all(np.abs(counts[..., 0] - expected) < 1.0)


@pytest.mark.parametrize("seed", range(5))
def test_allocate_counts_properties(seed):
    rng = np.random.default_rng(seed)
    w = rng.random(300) ** 3
    w[rng.random(300) < 0.2] = 0.0
    n = int(rng.integers(0, 5000))
    c = allocate_counts(w, n, rng)
    assert c.sum() == n
    assert np.all(np.abs(c - n * w / w.sum()) < 1.0)
    assert np.all(c[w == 0] == 0)


def test_allocate_counts_bad_inputs():
    with pytest.raises(TypeError, match=r"^n must be an integer"):
        allocate_counts([1.0], 2.5, rng=0)
    with pytest.raises(ValueError, match=r"^n must be >= 0"):
        allocate_counts([1.0], -1, rng=0)
    with pytest.raises(ValueError, match=r"^weights must be non-negative, got -0.5 at index 1"):
        allocate_counts([1.0, -0.5], 3, rng=0)
    with pytest.raises(ValueError, match=r"^weights must not all be zero"):
        allocate_counts([0.0, 0.0], 3, rng=0)
    with pytest.raises(ValueError, match=r"^weights has 1 non-finite"):
        allocate_counts([1.0, np.nan], 3, rng=0)


def test_allocate_counts_unbiased():
    w = np.array([0.3, 0.5, 0.2, 0.7])
    rng = np.random.default_rng(0)
    draws = np.array([allocate_counts(w, 3, rng) for _ in range(4000)])
    mean = draws.mean(axis=0)
    se = draws.std(axis=0) / np.sqrt(len(draws))
    assert np.all(np.abs(mean - 3 * w / w.sum()) < 5 * se + 1e-12)


def test_positions_jittered_inside_texel_and_uniform():
    img = np.zeros((4, 4), dtype=np.float32)
    img[1, 2] = 1.0                                      # row 1 (second from top), column 2
    w = 0.04                                             # texel pitch 10 mm
    b = img2rays(img, w, 20000, 0.01, rng=3)
    assert np.all((b.x >= 0.0) & (b.x <= 0.01))          # column 2 spans x in [0, 10] mm
    assert np.all((b.y >= 0.0) & (b.y <= 0.01))          # row 1 spans y in [0, 10] mm
    assert stats.kstest(b.x / 0.01, "uniform").pvalue > 1e-3
    assert stats.kstest(b.y / 0.01, "uniform").pvalue > 1e-3


def test_offset_moves_the_picture():
    img = np.ones((2, 2), dtype=np.float32)
    b = img2rays(img, 0.02, 5000, 0.01, rng=1, offset=(0.5, -0.25))
    assert abs(b.x.mean() - 0.5) < 1e-3 and abs(b.y.mean() + 0.25) < 1e-3
    assert b.x.min() >= 0.49 - 1e-7 and b.x.max() <= 0.51 + 1e-7


def test_colour_is_chromaticity():
    img = np.zeros((1, 2, 3), dtype=np.float32)
    img[0, 0] = (0.6, 0.3, 0.1)
    img[0, 1] = (0.0, 0.0, 0.5)
    b = img2rays(img, 0.02, 3000, 0.01, rng=2)
    np.testing.assert_allclose(b.color.sum(axis=0), 1.0, rtol=1e-6)
    left = b.x < 0
    col = b.color.astype(float)
    np.testing.assert_allclose(col[:, left].mean(axis=1), [0.6, 0.3, 0.1], rtol=1e-6)
    np.testing.assert_allclose(col[:, ~left].mean(axis=1), [0, 0, 1], atol=1e-7)
    assert left.sum() == 2000                            # brightness 1.0 vs 0.5


def test_dtypes_and_channels_agree():
    g = _glyph()
    ref = img2rays(g, 0.02, 4000, 0.01, rng=7)
    u8 = (g * 255).astype(np.uint8)
    u16 = (g * 65535).astype(np.uint16)
    rgb = np.repeat(g[..., None], 3, axis=2)
    rgba = np.concatenate([rgb, np.ones_like(g)[..., None]], axis=2)
    for img in (u8, u16, rgb, rgba, g[..., None]):
        b = img2rays(img, 0.02, 4000, 0.01, rng=7)
        np.testing.assert_array_equal(b.x, ref.x)
        np.testing.assert_array_equal(b.theta_y, ref.theta_y)


def test_alpha_is_opacity():
    rgba = np.ones((1, 3, 4), dtype=np.float32)
    rgba[0, 1, 3] = 0.5
    rgba[0, 2, 3] = 0.0                                  # transparent: emits nothing
    b = img2rays(rgba, 0.03, 3000, 0.01, rng=0)
    counts, _, _ = rays2img(b.x, b.y, None, 0.03, 3)
    row = counts[1, :, 0]
    np.testing.assert_array_equal(row, [2000, 1000, 0])


def test_uniform_law_fills_disk_by_area():
    m = 0.05
    b = img2rays(np.ones((1, 1)), 1e-6, 40000, m, rng=4, law="uniform")
    r2 = (b.theta_x.astype(float) ** 2 + b.theta_y.astype(float) ** 2) / np.tan(m) ** 2
    assert r2.max() <= 1 + 1e-5
    assert stats.kstest(r2, "uniform").pvalue > 1e-3    # uniform by area <=> r² uniform
    phi = np.arctan2(b.theta_y, b.theta_x)
    assert stats.kstest((phi + np.pi) / (2 * np.pi), "uniform").pvalue > 1e-3


def test_reference_law_is_centre_peaked():
    m = 0.05
    b = img2rays(np.ones((1, 1)), 1e-6, 40000, m, rng=5, law="reference")
    th = np.hypot(b.theta_x.astype(float), b.theta_y.astype(float))
    assert stats.kstest(np.sin(th) / np.sin(m), "uniform").pvalue > 1e-3
    # a quarter of the area (θ < m/2) holds half the rays, not a quarter
    assert abs(np.mean(th < m / 2) - 0.5) < 0.02


def test_aperture_law_hits_the_aperture_uniformly():
    d, a = 2.0, 0.0125
    img = np.ones((4, 4), dtype=np.float32)
    b = img2rays(img, 0.4, 40000, None, rng=6, law="aperture", distance=d, aperture_radius=a)
    at_lens = b.propagate(free_space(d))
    r2 = (at_lens.x.astype(float) ** 2 + at_lens.y.astype(float) ** 2) / a**2
    assert r2.max() <= 1 + 1e-4                          # not one ray wasted
    assert stats.kstest(np.minimum(r2, 1), "uniform").pvalue > 1e-3


def test_same_seed_same_rays():
    g = _glyph()
    a = img2rays(g, 0.02, 999, 0.01, rng=11, law="reference")
    b = img2rays(g, 0.02, 999, 0.01, rng=11, law="reference")
    c = img2rays(g, 0.02, 999, 0.01, rng=12, law="reference")
    np.testing.assert_array_equal(a.theta_x, b.theta_x)
    assert not np.array_equal(a.theta_x, c.theta_x)


def test_rays2img_linear_sums_and_orientation():
    x = np.array([-0.9, 0.9, 0.9])
    y = np.array([0.9, -0.9, -0.9])
    col = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 0.0]])
    img, xe, ye = rays2img(x, y, col, 2.0, 2)
    assert img.dtype == np.float32 and img.shape == (2, 2, 3)
    np.testing.assert_array_equal(img[0, 0], [1, 0, 0])   # top-left = (−x, +y)
    np.testing.assert_array_equal(img[1, 1], [0.5, 1.5, 0])
    np.testing.assert_allclose(xe, [-1, 0, 1])
    np.testing.assert_allclose(ye, [1, 0, -1])


def test_rays2img_count_conservation_with_edges():
    rng = np.random.default_rng(8)
    w = 0.025
    x = rng.uniform(-0.7, 0.7, 300000) * w
    y = rng.uniform(-0.7, 0.7, 300000) * w
    x[:100] = w / 2
    x[100:200] = -w / 2
    y[150:250] = w / 2
    on = (np.abs(x) <= w / 2) & (np.abs(y) <= w / 2)
    img, _, _ = rays2img(x, y, None, w, 64)
    assert img[..., 0].sum() == on.sum()
    assert img[:, -1, 0].sum() >= 100                     # +w/2 column kept, in the last column


def test_rays2img_empty_gives_zeros():
    img, _, _ = rays2img(np.array([]), np.array([]), None, 1.0, 3)
    assert img.shape == (3, 3, 3) and not img.any()


def test_bad_inputs():
    g = _glyph()
    with pytest.raises(ValueError, match="n_rays"):
        img2rays(g, 0.02, 0, 0.01, rng=0)
    with pytest.raises(ValueError, match="law"):
        img2rays(g, 0.02, 10, 0.01, rng=0, law="gaussian")
    with pytest.raises(ValueError, match="distance"):
        img2rays(g, 0.02, 10, None, rng=0, law="aperture")
    with pytest.raises(ValueError, match="max_angle"):
        img2rays(g, 0.02, 10, 2.0, rng=0)
    with pytest.raises(ValueError, match="emitting"):
        img2rays(np.zeros((3, 3)), 0.02, 10, 0.01, rng=0)
    with pytest.raises(ValueError, match="width"):
        img2rays(g, -1.0, 10, 0.01, rng=0)
    with pytest.raises(ValueError):
        img2rays(np.full((2, 2), np.nan), 0.02, 10, 0.01, rng=0)
    with pytest.raises(ValueError, match="equal length"):
        rays2img(np.zeros(3), np.zeros(4), None, 1.0, 4)
    with pytest.raises(ValueError, match="non-finite"):
        rays2img(np.array([0.0, np.nan]), np.zeros(2), None, 1.0, 4)
    with pytest.raises(ValueError, match="n_pixels"):
        rays2img(np.zeros(3), np.zeros(3), None, 1.0, 0)
    with pytest.raises(ValueError, match="n_pixels"):
        rays2img(np.zeros(3), np.zeros(3), None, 1.0, -5)
    with pytest.raises(ValueError, match="color"):
        rays2img(np.zeros(3), np.zeros(3), np.zeros((3, 2)), 1.0, 4)


def test_to_display_uint8():
    img = np.array([[0.0, 0.5], [1.0, 2.0]])
    out = to_display_uint8(img)
    assert out.dtype == np.uint8
    np.testing.assert_array_equal(out, [[0, 64], [128, 255]])
    assert not to_display_uint8(np.zeros((2, 2))).any()
