"""The model finder's faster paths against their plain definitions.

Each faster path is checked against the slow way it replaces, computed here from the
definitions: a refocus with one weight set per depth against one refocus per depth, the
single-precision refocus against the same sums in double precision, and the first focus
curve's σ at its peaks and bases against the σ at every depth.
"""

from __future__ import annotations

import numpy as np
import pytest

from paraxial.lightfield import find_pictures_model, synthesize
from paraxial.lightfield.model.greedy import first_curve
from paraxial.lightfield.model.histogram import build_histogram
from paraxial.lightfield.model.spectra import corrected_energy, refocus_spectra, sigma, view_spectra
from paraxial.lightfield.naive import peak_bases
from paraxial.lightfield.refocus import Window
from paraxial.lightfield.source import InMemorySource


def _texture(seed: int, n: int = 48) -> np.ndarray:
    g = np.random.default_rng(seed)
    return np.kron(g.random((n // 3, n // 3)) > 0.5, np.ones((3, 3))).astype(np.float64)


@pytest.fixture(scope="module")
def histogram():
    syn = synthesize([_texture(1), _texture(2)], [-0.02, 0.03], n_rays=300_000, rng=4,
                     widths=0.01, max_angle=0.08, law="uniform")
    src = InMemorySource(syn.lightfield)
    return build_histogram(src, 0.0, Window(0.0, 0.0, 0.014), n_angles=8)


def test_refocus_with_a_weight_set_per_depth_is_one_refocus_per_depth(histogram):
    # the refit's right-hand sides: each depth with its own (non-symmetric) weights; a
    # weight set applied to another depth, or transposed, would differ
    h = histogram
    spec = view_spectra(h)
    rng = np.random.default_rng(0)
    deltas = np.array([-0.03, -0.01, 0.0, 0.02, 0.05])
    w = rng.random((deltas.size, *h.angle_weights.shape))
    both = refocus_spectra(spec, h, deltas, w)
    one_by_one = np.stack([refocus_spectra(spec, h, [d], wi)[0]
                           for d, wi in zip(deltas, w, strict=True)])
    np.testing.assert_allclose(both, one_by_one, rtol=1e-6, atol=1e-6 * np.abs(both).max())
    assert not np.allclose(refocus_spectra(spec, h, deltas, w[::-1]), both)
    with pytest.raises(ValueError, match="weights"):
        refocus_spectra(spec, h, deltas, w[:2])


def test_single_precision_refocus_moves_the_score_far_below_its_sigma(histogram):
    # the spectra are kept in single precision: the focus score over the range, against the
    # same sums in double precision, moves by ≪ 1e-3 of its shot-noise σ
    h = histogram
    spec = view_spectra(h)
    assert spec.dtype == np.complex64
    deltas = np.linspace(-0.06, 0.06, 41)
    single = refocus_spectra(spec, h, deltas)
    double = refocus_spectra(spec.astype(np.complex128), h, deltas)
    s1, s2 = (corrected_energy(c, h.n_on_grid) for c in (single, double))
    assert np.max(np.abs(s1 - s2) / sigma(double)) < 1e-3


def test_first_curve_sigma_at_its_peaks_and_bases_is_the_full_sigma_there(histogram):
    h = histogram
    spec = view_spectra(h)
    grid = np.linspace(-0.06, 0.06, 61)
    data, s0, lazy = first_curve([h], [spec], grid)
    full = first_curve([h], [spec], grid, full=True)[2]
    peaks, base, _ = peak_bases(s0)
    need = np.union1d(peaks, base)
    assert need.size >= 2 and np.isfinite(full).all()
    np.testing.assert_allclose(lazy[need], full[need], rtol=1e-12)
    assert np.isnan(np.delete(lazy, need)).all()
    np.testing.assert_allclose(full, sigma(data), rtol=1e-12)


def test_full_curve_changes_no_decision():
    syn = synthesize([_texture(3), _texture(4)], [-0.02, 0.03], n_rays=200_000, rng=7,
                     widths=0.01, max_angle=0.08, law="uniform")
    lazy = find_pictures_model(syn.lightfield)
    full = find_pictures_model(syn.lightfield, full_curve=True)
    assert lazy.layers == full.layers and len(lazy.layers) == 2
    assert np.isfinite(full.decomposition.first_noise).all()
    assert np.isnan(lazy.decomposition.first_noise).any()
