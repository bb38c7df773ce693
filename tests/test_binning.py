"""paraxial.binning: each on-grid ray in exactly one pixel; orientation, edges, histogram2d."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paraxial.binning import accumulate, flat_index, pixel_edges, pixel_index


def _hist_oracle(x, y, width, n):
    """np.histogram2d with our orientation: row 0 = +y (top), column 0 = −x (left)."""
    edges = np.linspace(-width / 2, width / 2, n + 1)
    h, _, _ = np.histogram2d(y, x, bins=[edges, edges])
    return h[::-1]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_matches_histogram2d_off_edges(dtype):
    rng = np.random.default_rng(1)
    w, n = 0.025, 37
    x = (rng.uniform(-0.6, 0.6, 20000) * w).astype(dtype)
    y = (rng.uniform(-0.6, 0.6, 20000) * w).astype(dtype)
    img = accumulate(flat_index(x, y, w, n), n)
    np.testing.assert_array_equal(img, _hist_oracle(x.astype(float), y.astype(float), w, n))
    np.testing.assert_array_equal(pixel_index(x, y, w, n).accumulate(), img)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_edge_rays_deliberate(dtype):
    w, n = 0.025, 8
    h = dtype(w / 2)
    big = np.nextafter(h, dtype(np.inf))
    x = np.array([h, -h, h, -h, 0, 0, big, -big, 0, 0], dtype=dtype)
    y = np.array([h, -h, -h, h, h, -h, 0, 0, big, -big], dtype=dtype)
    flat = flat_index(x, y, w, n)
    off = n * n
    # +x edge -> last column; -x edge -> column 0; +y edge -> row 0; -y edge -> last row
    assert flat[0] == 0 * n + (n - 1)          # (+w/2, +w/2): top-right
    assert flat[1] == (n - 1) * n + 0          # (-w/2, -w/2): bottom-left
    assert flat[2] == (n - 1) * n + (n - 1)
    assert flat[3] == 0
    assert flat[4] // n == 0 and flat[5] // n == n - 1
    assert (flat[6:] == off).all()             # one ulp outside: dropped
    img = accumulate(flat, n)
    assert img.sum() == 6


def test_orientation_top_left():
    flat = flat_index([-0.49], [0.49], 1.0, 4)
    assert flat[0] == 0                        # (-x, +y) is row 0, column 0
    flat = flat_index([0.49], [-0.49], 1.0, 4)
    assert flat[0] == 15


def test_nan_is_off_grid_and_weights():
    flat = flat_index(np.array([0.0, np.nan]), np.array([0.0, 0.0]), 1.0, 2)
    assert flat[1] == 4
    img = accumulate(flat, 2, weights=[2.5, 7.0])
    assert img.sum() == 2.5


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 50), seed=st.integers(0, 2**32 - 1),
       spread=st.floats(0.1, 3.0))
def test_count_conservation(n, seed, spread):
    """Each ray with |x|, |y| <= w/2 lands in exactly one pixel; the others in none."""
    rng = np.random.default_rng(seed)
    w = 0.01
    x = rng.uniform(-spread, spread, 500) * w / 2
    y = rng.uniform(-spread, spread, 500) * w / 2
    x[:20] = w / 2 * rng.choice([-1.0, 1.0], 20)   # exact edges
    y[10:30] = w / 2 * rng.choice([-1.0, 1.0], 20)
    on = (np.abs(x) <= w / 2) & (np.abs(y) <= w / 2)
    flat = flat_index(x, y, w, n)
    assert ((flat < n * n) == on).all()
    assert accumulate(flat, n).sum() == on.sum()
    pi = pixel_index(x, y, w, n)
    assert pi.n_kept == on.sum()


def test_edges_and_errors():
    xe, ye = pixel_edges(2.0, 4)
    np.testing.assert_allclose(xe, [-1, -0.5, 0, 0.5, 1])
    np.testing.assert_allclose(ye, [1, 0.5, 0, -0.5, -1])
    with pytest.raises(ValueError, match="n_pixels"):
        flat_index([0.0], [0.0], 1.0, 0)
    with pytest.raises(ValueError, match="width"):
        flat_index([0.0], [0.0], -1.0, 3)
    with pytest.raises(ValueError, match="equal length"):
        flat_index([0.0, 1.0], [0.0], 1.0, 3)
