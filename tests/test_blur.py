"""compare.blur: the closed-form edge model against independent quadrature, and the fit
recovering known radii from exactly computed (and noisy) edge images."""

from __future__ import annotations

import numpy as np
import pytest

from compare.blur import edge_spread, fit_edge_radius, pixel_edge_profile


def _segment_fraction(t, radius):
    """Oracle: the disk's area beyond a chord at distance |t| from its centre, via the
    circular-segment formula R²(θ − sinθ·cosθ), θ = acos(|t|/R) (not the code's asin form)."""
    t = np.asarray(t, dtype=float)
    h = np.clip(np.abs(t) / radius, 0.0, 1.0)
    theta = np.arccos(h)
    small = (theta - np.sin(theta) * np.cos(theta)) / np.pi    # the minor segment
    return np.where(t >= 0, 1.0 - small, small)


def _reference_fraction(t, radius, n=4000):
    """Oracle: landing radius uniform in [0, R], azimuth uniform — midpoint quadrature of
    P(r cos φ < t) straight from the law's definition."""
    r = (np.arange(n) + 0.5) / n * radius
    phi = (np.arange(n) + 0.5) / n * 2 * np.pi
    x = np.outer(r, np.cos(phi)).ravel()
    return np.array([(x < ti).mean() for ti in np.atleast_1d(t)])


def _gauss_pixel(fun, centres, pitch, n=64):
    """Oracle pixel average by Gauss–Legendre quadrature over the pixel."""
    g, w = np.polynomial.legendre.leggauss(n)
    pts = centres[:, None] + 0.5 * pitch * g[None, :]
    return (fun(pts.ravel()).reshape(pts.shape) * w).sum(axis=1) / 2.0


def test_uniform_edge_spread_equals_segment_formula():
    t = np.linspace(-1.3, 1.3, 101)
    np.testing.assert_allclose(edge_spread(t, 1.0), _segment_fraction(t, 1.0), atol=1e-13)


def test_reference_edge_spread_equals_quadrature():
    t = np.linspace(-0.95, 0.95, 21)
    np.testing.assert_allclose(edge_spread(t, 1.0, law="reference"),
                               _reference_fraction(t, 1.0), atol=2e-3)


@pytest.mark.parametrize("law", ["uniform", "reference"])
@pytest.mark.parametrize("radius", [0.0, 0.3, 1.0, 2.7])
def test_pixel_profile_equals_quadrature(law, radius):
    x = np.linspace(-5, 5, 41) + 0.123
    if law == "uniform":
        def fun(t):
            return _segment_fraction(t, radius) if radius > 0 else (t > 0).astype(float)
    else:
        def fun(t):
            return edge_spread(t, radius, law="reference")
    got = pixel_edge_profile(x, 0.0, radius, 1.0, law=law)
    if radius == 0:       # a sharp step: the pixel's bright fraction is exactly its overlap
        np.testing.assert_allclose(got, np.clip(x + 0.5, 0.0, 1.0), atol=1e-12)
    else:
        np.testing.assert_allclose(got, _gauss_pixel(fun, x, 1.0, n=400), atol=2e-4)


def _edge_image(radius_px, edge_px, n=64, law="uniform", lo=0.1, hi=0.9, flip=False):
    """A vertical edge image from the oracle: dark left, bright right (or mirrored)."""
    centres = np.arange(n) + 0.5
    if law == "uniform":
        def fun(t):
            return _segment_fraction(t - edge_px, radius_px)
    else:
        def fun(t):
            return edge_spread(t - edge_px, radius_px, law="reference")
    row = lo + (hi - lo) * _gauss_pixel(fun, centres, 1.0, n=200)
    img = np.tile(row, (n, 1))
    return img[:, ::-1].copy() if flip else img


@pytest.mark.parametrize("radius_px", [0.7, 1.5, 4.2, 9.0])
@pytest.mark.parametrize("flip", [False, True])
def test_fit_recovers_exact_radius(radius_px, flip):
    pitch = 25e-3 / 64
    img = _edge_image(radius_px, 31.7, flip=flip)
    fit = fit_edge_radius(np.dstack([img] * 3), pixel_pitch=pitch)
    assert fit.radius / pitch == pytest.approx(radius_px, rel=1e-4, abs=1e-3)
    radius, unc = fit
    assert radius == fit.radius and unc >= 0


def test_fit_recovers_reference_law_radius_and_law_matters():
    img = _edge_image(5.0, 32.0, law="reference")
    fit = fit_edge_radius(img, pixel_pitch=1.0, law="reference")
    assert fit.radius == pytest.approx(5.0, rel=2e-3)
    wrong = fit_edge_radius(img, pixel_pitch=1.0, law="uniform")
    assert abs(wrong.radius - 5.0) > 0.3          # the uniform model misreads this profile
    assert wrong.chi2_red > 100 * fit.chi2_red


def test_fit_uncertainty_covers_noise():
    rng = np.random.default_rng(5)
    clean = _edge_image(3.0, 30.2)
    z = []
    for _ in range(20):
        fit = fit_edge_radius(clean + rng.normal(0, 0.03, clean.shape), pixel_pitch=1.0)
        z.append((fit.radius - 3.0) / fit.uncertainty)
    z = np.asarray(z)
    assert np.all(np.abs(z) < 4.5)
    assert 0.4 < np.std(z) < 2.0          # the uncertainty is neither wildly big nor small


def test_fit_rejects_flat_image_and_bad_input():
    with pytest.raises(ValueError, match="no edge"):
        fit_edge_radius(np.ones((16, 16)), pixel_pitch=1.0)
    with pytest.raises(ValueError, match="pixel_pitch"):
        fit_edge_radius(np.ones((16, 16)))
    with pytest.raises(ValueError, match="law"):
        fit_edge_radius(_edge_image(1.0, 32.0), pixel_pitch=1.0, law="gaussian")
