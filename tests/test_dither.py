"""Dithered binning (paraxial/lightfield/dither.py): the four half-pixel grids from one
pass, and the noise the mean of their scores keeps, closed form against simulation."""

from __future__ import annotations

import numpy as np
import pytest

from paraxial.bundle import RayBundle
from paraxial.lightfield.dither import (
    NOISE_NOISE_FACTOR,
    OFFSETS,
    dithered_images,
    mean_score_sd,
    noise_correlation,
)
from paraxial.lightfield.focus import (
    laplacian_energy,
    laplacian_energy_std,
    laplacian_energy_variance_terms,
)
from paraxial.lightfield.refocus import Window, refocused_images


def _rays(n: int, seed: int, half: float = 1.0) -> RayBundle:
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-half, half, (2, n))
    tx, ty = rng.normal(0.0, 0.05, (2, n))
    return RayBundle(x, y, tx, ty)


@pytest.mark.parametrize("d", [0.0, 0.3, -1.7])
def test_each_grid_is_the_window_shifted_by_half_a_pixel(d: float) -> None:
    rays, n, w = _rays(200_000, 1), 16, Window(0.05, -0.02, 1.2)
    px = w.width / n
    grids = dithered_images(rays, d, w, n)
    for (oy, ox), img in zip(OFFSETS, grids, strict=True):
        # rows run towards -y, so a shift down the rows moves the window's centre by -px/2
        shifted = Window(w.center_x + ox * px / 2, w.center_y - oy * px / 2, w.width)
        (direct,) = refocused_images(rays, d, shifted, n)
        # the two bin the same rays on edges computed two ways: at most a few rays that sit
        # within rounding of an edge may land in the neighbouring pixel
        assert np.abs(img - direct).sum() <= 10
        assert abs(img.sum() - direct.sum()) <= 10


def test_noise_correlation_is_one_on_the_same_grid_and_symmetric() -> None:
    assert noise_correlation((0, 0)) == pytest.approx(1.0)
    assert noise_correlation((0, 1)) == pytest.approx(noise_correlation((1, 0)))
    assert noise_correlation((1, 1)) == pytest.approx(noise_correlation((-1, 1)))
    assert 0 < noise_correlation((1, 1)) < noise_correlation((0, 1)) < 1
    # a whole pixel apart the grids coincide (up to the window edge)
    assert noise_correlation((0, 2)) == pytest.approx(1.0)


def test_variance_terms_add_up_to_the_variance() -> None:
    rng = np.random.default_rng(3)
    img = rng.poisson(rng.uniform(2, 40, (24, 24))).astype(float)
    nn, sn = laplacian_energy_variance_terms(img)
    assert nn > 0 and sn >= 0
    assert np.sqrt(nn + sn) == pytest.approx(laplacian_energy_std(img), rel=1e-12)


def test_closed_form_correlations_and_factor_match_simulated_poisson_rays() -> None:
    """Uniform Poisson rays (no picture: the noise×noise part only). Over 1500 independent
    draws the scores of the four grids correlate as :func:`noise_correlation` says, their
    mean keeps NOISE_NOISE_FACTOR of one grid's variance, and mean_score_sd predicts the
    spread of the mean."""
    rng = np.random.default_rng(11)
    n, lam, draws = 24, 30.0, 1500
    w = Window(0.0, 0.0, 1.0)
    scores, predicted = np.empty((draws, 4)), np.empty(draws)
    for t in range(draws):
        m = rng.poisson(lam * (n + 1) ** 2)
        x, y = rng.uniform(-0.5 * (n + 1) / n, 0.5 * (n + 1) / n, (2, m))
        b = RayBundle(x, y, np.zeros(m), np.zeros(m))
        grids = dithered_images(b, 0.0, w, n)
        scores[t] = [laplacian_energy(g) for g in grids]
        parts = [laplacian_energy_variance_terms(g) for g in grids]
        predicted[t] = mean_score_sd(*zip(*parts, strict=True))
    c = np.corrcoef(scores.T)
    se = 1 / np.sqrt(draws)
    for i, a in enumerate(OFFSETS):
        for j, b in enumerate(OFFSETS[:i]):
            rho = noise_correlation((a[0] - b[0], a[1] - b[1]))
            assert c[i, j] == pytest.approx(rho, abs=4 * se), (a, b)
    one = scores.std(axis=0).mean()
    mean = scores.mean(axis=1)
    assert mean.var() / one**2 == pytest.approx(NOISE_NOISE_FACTOR, rel=0.15)
    assert mean.std() == pytest.approx(float(np.median(predicted)), rel=0.1)
    # and the mean is unbiased: its average is zero within its standard error
    assert abs(mean.mean()) < 4 * mean.std() / np.sqrt(draws)
