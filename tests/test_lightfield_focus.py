"""Focus measures against closed-form expectations for Poisson counts, and refocusing geometry."""

from __future__ import annotations

import numpy as np
import pytest

from paraxial.binning import pixel_index
from paraxial.bundle import RayBundle
from paraxial.elements import free_space
from paraxial.lightfield import (
    LightField,
    Window,
    gradient_energy,
    laplacian_energy,
    laplacian_energy_std,
    noise_lightfield,
    normalized_variance,
    refocus,
    split_half_laplacian,
    synthesize,
)
from paraxial.lightfield.refocus import refocused_images

N_DRAWS = 1500


def _lam(scale: float) -> np.ndarray:
    """A smooth-plus-sharp test intensity (mean counts per pixel), 24×24."""
    yy, xx = np.mgrid[0:24, 0:24]
    lam = 1.0 + 0.6 * np.sin(xx / 1.7) * np.cos(yy / 2.3)
    lam[8:14, 5:9] += 1.5                        # a sharp-edged block
    return scale * lam


def _lap(a: np.ndarray) -> np.ndarray:
    return 4 * a[1:-1, 1:-1] - a[:-2, 1:-1] - a[2:, 1:-1] - a[1:-1, :-2] - a[1:-1, 2:]


def _draws(lam: np.ndarray, fn, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array([fn(rng.poisson(lam).astype(float)) for _ in range(N_DRAWS)])


@pytest.mark.parametrize("scale", [20.0, 200.0])
def test_laplacian_energy_unbiased_and_ray_count_free(scale):
    lam = _lam(scale)
    truth = float(np.sum(_lap(lam) ** 2)) / lam.sum() ** 2      # depends on λ/Σλ only
    s = _draws(lam, laplacian_energy)
    se = s.std() / np.sqrt(s.size)
    assert abs(s.mean() - truth) < 4 * se + 1e-3 * truth
    # the raw score carries the closed-form bias Σ(16λ + 4 neighbours)/N² ≈ 20/N
    raw = _draws(lam, lambda c: laplacian_energy(c, corrected=False), seed=1)
    bias = float(16 * lam[1:-1, 1:-1].sum() + lam[:-2, 1:-1].sum() + lam[2:, 1:-1].sum()
                 + lam[1:-1, :-2].sum() + lam[1:-1, 2:].sum()) / lam.sum() ** 2
    assert abs(raw.mean() - truth - bias) < 4 * raw.std() / np.sqrt(raw.size) + 2e-3 * bias


def test_laplacian_energy_std_matches_monte_carlo():
    for lam in (_lam(30.0), np.full((24, 24), 50.0)):
        s = _draws(lam, laplacian_energy, seed=2)
        model = np.mean([laplacian_energy_std(c) for c in
                         np.random.default_rng(3).poisson(lam, size=(40, *lam.shape))])
        assert 0.9 < model / s.std() < 1.2


@pytest.mark.parametrize("measure", [laplacian_energy, gradient_energy, normalized_variance])
def test_flat_field_scores_zero_whatever_the_ray_count(measure):
    raw = {}
    for level in (10.0, 100.0):
        s = _draws(np.full((20, 20), level), measure, seed=int(level))
        assert abs(s.mean()) < 4 * s.std() / np.sqrt(s.size)
        raw[level] = _draws(np.full((20, 20), level),
                            lambda c: measure(c, corrected=False)).mean()
    assert raw[10.0] > 5 * raw[100.0] > 0          # the raw bias ∝ 1/N: it drifts


def test_gradient_and_variance_unbiased():
    lam = _lam(40.0)
    n = lam.sum()
    g_truth = (np.sum(np.diff(lam, axis=1) ** 2) + np.sum(np.diff(lam, axis=0) ** 2)) / n**2
    v_truth = lam.var() / lam.mean() ** 2
    for fn, truth in ((gradient_energy, g_truth), (normalized_variance, v_truth)):
        s = _draws(lam, fn, seed=4)
        assert abs(s.mean() - truth) < 4 * s.std() / np.sqrt(s.size) + 2e-3 * truth


def test_split_half_cross_product_unbiased_without_noise_model():
    lam = _lam(60.0)
    truth = float(np.sum(_lap(lam) ** 2)) / lam.sum() ** 2
    rng = np.random.default_rng(5)
    s = np.array([split_half_laplacian(rng.poisson(lam / 2), rng.poisson(lam / 2))
                  for _ in range(N_DRAWS)])
    assert abs(s.mean() - truth) < 4 * s.std() / np.sqrt(s.size) + 1e-3 * truth


def test_measures_reject_bad_images():
    with pytest.raises(ValueError, match="counts"):
        laplacian_energy(np.ones((2, 5)))
    with pytest.raises(ValueError, match="variance"):
        laplacian_energy(np.ones((5, 5)), variance=np.ones((4, 4)))
    assert laplacian_energy(np.zeros((5, 5))) == 0.0


def test_no_drift_as_rays_leave_a_fixed_window():
    """Structureless rays: as |d| grows most rays leave the window, yet the score stays ~0."""
    lf = noise_lightfield(400_000, rng=7, spread=0.004, angle=0.1)
    win = Window(0.0, 0.0, 0.004)                 # ±0.5 σ: rays leave fast as |d| grows
    raw = []
    for d in (0.0, 0.03, -0.06, 0.12):
        (c,) = refocused_images(lf.rays, d, win, 32)
        s, sd = laplacian_energy(c), laplacian_energy_std(c)
        assert abs(s) < 4.5 * sd
        raw.append(laplacian_energy(c, corrected=False))
    assert raw[-1] > 2 * raw[0]                   # the uncorrected score drifts with d


def test_refocus_equals_free_space_propagation():
    rng = np.random.default_rng(8)
    n = 20_000
    b = RayBundle(rng.normal(0, 2e-3, n), rng.normal(0, 2e-3, n), rng.normal(0, 0.05, n),
                  rng.normal(0, 0.05, n), color=rng.random((3, n)))
    d = -0.0137
    moved = b.propagate(free_space(d))
    idx = pixel_index(moved.x - 1e-4, moved.y + 2e-4, 6e-3, 40)
    expect = np.stack([idx.accumulate(moved.color[k]) for k in range(3)], axis=-1)
    got = refocus(b, d, 6e-3, 40, center=(1e-4, -2e-4))
    np.testing.assert_allclose(got, expect, rtol=1e-6, atol=1e-4)
    grey = refocus(b, d, 6e-3, 40, color=False, center=(1e-4, -2e-4))
    np.testing.assert_array_equal(grey, idx.accumulate())


def test_refocus_orientation_and_sharpness():
    """An asymmetric picture placed before the plane comes back upright and sharp at d."""
    pic = np.zeros((32, 32))
    pic[2:10, 2:8] = 1.0               # block at top-left (+y, −x)
    pic[20:30, 26:29] = 0.5            # bar at bottom-right
    d = -0.0213
    lf, truth = synthesize([pic], [d], n_rays=200_000, rng=9, widths=0.008, max_angle=0.1)
    assert truth[0].distance == d
    img = refocus(lf, d, 0.008, 32, color=False)
    assert img[2:10, 2:8].mean() > 50 * max(img[12:18, 12:18].mean(), 1.0)
    assert img[20:30, 26:29].mean() > 0.3 * img[2:10, 2:8].mean()
    assert img[2:10, 24:30].sum() == 0 and img[22:30, 2:8].sum() == 0
    blurred = refocus(lf, d + 0.02, 0.008, 32, color=False)
    assert laplacian_energy(img) > 10 * laplacian_energy(blurred)


def test_refocus_colour_sums_and_checks():
    lf = LightField.from_arrays([0.0, 1e-4], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0],
                                color=[[1.0, 0.5], [0.0, 0.25], [0.0, 0.25]])
    img = refocus(lf, 0.0, 1e-3, 4)
    np.testing.assert_allclose(img.sum(axis=(0, 1)), [1.5, 0.25, 0.25])
    with pytest.raises(ValueError, match="width"):
        refocus(lf, 0.0, -1.0, 4)
    with pytest.raises(ValueError, match="d must be finite"):
        refocus(lf, float("nan"), 1e-3, 4)
    with pytest.raises(TypeError, match="lf"):
        refocus(np.zeros(3), 0.0, 1e-3, 4)


def test_laplacian_energy_std_at_2000_rays_per_pixel():
    # at ~2000 rays per pixel the signal term 4·Σλ(∇²∇²λ)² dominates the variance (the
    # 30-ray test above is dominated by the noise-noise term); 1500 draws: σ̂ to ~2 %
    lam = _lam(2000.0)
    s = _draws(lam, laplacian_energy, seed=7)
    model = np.mean([laplacian_energy_std(c) for c in
                     np.random.default_rng(8).poisson(lam, size=(20, *lam.shape))])
    assert 0.93 < model / s.std() < 1.08
