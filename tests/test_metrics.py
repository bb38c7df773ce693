"""compare.metrics: gain and SSIM against closed-form properties."""

from __future__ import annotations

import numpy as np
import pytest

from compare.metrics import fit_gain, mean_ratio, ssim


def _img(seed=0, shape=(40, 40, 3)):
    return np.random.default_rng(seed).random(shape)


def test_fit_gain_is_the_least_squares_minimiser():
    a = _img(1)
    b = 7.5 * a + np.random.default_rng(2).normal(0, 0.05, a.shape)
    g = fit_gain(a, b)
    cost = [np.sum((b - x * a) ** 2) for x in (g - 1e-3, g, g + 1e-3)]
    assert cost[1] < cost[0] and cost[1] < cost[2]
    assert g == pytest.approx(7.5, rel=2e-3)
    assert fit_gain(a, 3.0 * a) == pytest.approx(3.0, rel=1e-14)


def test_fit_gain_mask_and_errors():
    a = _img(3)
    b = 2.0 * a
    b[:5] = 100.0
    m = np.zeros(a.shape[:2], bool)
    m[10:] = True
    assert fit_gain(a, b, mask=m[..., None]) == pytest.approx(2.0, rel=1e-12)
    with pytest.raises(ValueError, match="zero"):
        fit_gain(np.zeros((8, 8)), np.ones((8, 8)))
    with pytest.raises(ValueError, match="shape"):
        fit_gain(np.ones((8, 8)), np.ones((8, 9)))


def test_ssim_is_exposure_invariant_and_orientation_sensitive():
    a = _img(4)
    assert ssim(a, 12.3 * a).ssim == pytest.approx(1.0, abs=1e-9)
    r = ssim(a, 12.3 * a)
    assert r.gain == pytest.approx(12.3) and np.abs(r.diff_map).max() < 1e-9
    # smooth asymmetric image: a 180° turn is not the same picture
    y, x = np.mgrid[0:48, 0:48] / 48.0
    g = 0.2 + 0.5 * x + np.exp(-((x - 0.3) ** 2 + (y - 0.25) ** 2) / 0.02)
    assert ssim(g, np.rot90(g, 2), gain=1.0).ssim < 0.5


def test_ssim_decreases_with_noise_and_diff_map_sign():
    a = _img(5) * 0.5 + 0.25
    rng = np.random.default_rng(6)
    s = [ssim(a, a + rng.normal(0, sd, a.shape)).ssim for sd in (0.01, 0.05, 0.2)]
    assert s[0] > s[1] > s[2]
    b = a.copy()
    b[10, 10, 0] += 1.0
    r = ssim(a, b, gain=1.0)
    assert r.diff_map[10, 10] == pytest.approx(1.0 / 3.0)


def test_mean_ratio():
    a = np.ones((10, 10, 3))
    b = np.full((10, 10, 3), 2.0)
    m = np.zeros((10, 10), bool)
    m[:3] = True
    assert mean_ratio(a, b, m) == pytest.approx(2.0)
    assert mean_ratio(a, b, m, gain=2.0) == pytest.approx(1.0)


def test_ssim_is_scale_invariant_so_a_rotated_dim_image_still_fails():
    # data_range follows the images: scaled by 0.01, a 180°-rotated image must score as low
    # as unscaled (a data_range fixed at 1 would make both nearly 1 at this scale)
    x = np.random.default_rng(5).random((48, 48, 3))
    y = x[::-1, ::-1]
    full = ssim(x, y)
    dim = ssim(0.01 * x, 0.01 * y)
    assert full.ssim < 0.2
    assert abs(dim.ssim - full.ssim) < 1e-9
    assert abs(dim.data_range - 0.01 * full.data_range) < 1e-12
