"""The model finder's position nodes: angle weights that vary with position over the grid
(paraxial/lightfield/model/decompose.py, ``weight_nodes``), for cones that turn across the
field, as an exit pupil at a finite distance makes them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paraxial.lightfield import draw_spec, find_pictures_model, make_field, noise_lightfield
from paraxial.lightfield.finder.plan import PILOT_RAYS, ray_geometry
from paraxial.lightfield.model.decompose import LayerFit, fit_layers, position_windows
from paraxial.lightfield.model.histogram import RayHistogram, build_histogram
from paraxial.lightfield.model.spectra import laplacian_weights, shift_phases, view_spectra
from paraxial.lightfield.source import as_source


@settings(max_examples=40, deadline=None)
@given(g=st.integers(3, 40), nodes=st.integers(1, 3))
def test_position_windows_are_a_partition_of_unity_that_keeps_linear_shares(g, nodes):
    w = position_windows(g, nodes)
    assert w.shape == (nodes * nodes, g, g)
    assert w.min() >= 0
    np.testing.assert_allclose(w.sum(axis=0), 1.0, atol=1e-12)
    # bilinear hats reproduce any linear function of position from its values at the nodes
    at = np.linspace(0.0, 1.0, nodes)
    node_y, node_x = (a.ravel() for a in np.meshgrid(at, at, indexing="ij"))
    y, x = np.mgrid[:g, :g] / (g - 1)
    share = 0.3 + 0.5 * x - 0.2 * y                       # a share changing across the field
    np.testing.assert_allclose(np.tensordot(0.3 + 0.5 * node_x - 0.2 * node_y, w, axes=1),
                               share if nodes > 1 else np.full((g, g), 0.3), atol=1e-12)


def _views(hist: RayHistogram, fit: LayerFit) -> np.ndarray:
    """The model's angle views at ``d*`` (A, A, G, G//2 + 1), from its definition: each
    layer's (component's) spectrum times its weight per view, shifted by ``θ_ab·(d* − d_i)``."""
    out = 0.0
    comps = (fit.pictures * fit.blur)[:, None] if fit.components is None else fit.components
    weights = fit.weights[:, None] if fit.components is None else fit.weights
    for i, d in enumerate(fit.distances):
        ex, ey = shift_phases(hist, np.array([hist.reference - d]))
        phase = ex[0][:, None, None, :] * ey[0][None, :, :, None]            # (a, b, r, c)
        out = out + phase * np.einsum("tab,trc->abrc", weights[i], comps[i])
    return out


def _excess(hist: RayHistogram, spec: np.ndarray, fit: LayerFit) -> float:
    """The views' residual energy above the shot noise, in units of the noise's: each view's
    Poisson noise has power n_ab at every frequency, N·G² over all views."""
    mult = laplacian_weights(hist.grid)[1]
    res = float(np.einsum("abrc,rc->", np.abs(spec - _views(hist, fit)) ** 2, mult))
    noise = hist.n_on_grid * hist.grid ** 2
    return res / noise - 1.0


def _fitted(pupil: float | None, nodes: int) -> tuple[float, LayerFit]:
    spec = draw_spec(3443, n_pictures=1, realism=False)
    spec = dataclasses.replace(spec, n_rays=400_000, pupil_distance=pupil)
    field = make_field(spec)
    src = as_source(field.lightfield)
    pilot = src.spread(PILOT_RAYS)
    geo = ray_geometry(src, pilot=pilot)
    hist = build_histogram(src, geo.compact_distance, geo.window,
                           pilot=(pilot.theta_x, pilot.theta_y))
    sp = view_spectra(hist)
    fit = fit_layers(sp, hist, np.array([t.distance for t in field.truth]), nodes=nodes)
    return _excess(hist, sp, fit), fit


def test_position_nodes_fit_a_cone_that_turns_across_the_field():
    # an exit pupil 4 picture-depths away turns the cone by position: one share per angle
    # bin everywhere cannot hold it; bilinear shares take most of that misfit away
    d = draw_spec(3443, n_pictures=1, realism=False).distances[0]
    pupil = d + 4 * abs(d) + 0.05
    one, _ = _fitted(pupil, 1)
    two, fit = _fitted(pupil, 2)
    assert one > 0.05                               # the misfit is real (above the noise)
    assert two < 0.6 * one
    assert fit.weights.shape[:2] == (1, 4) and fit.weights.min() >= 0
    pics = np.fft.irfft2(fit.pictures, s=(fit.blur.shape[-2],) * 2, axes=(-2, -1))
    assert pics.min() >= -1e-9 * pics.max()


def test_position_nodes_do_not_fit_the_noise():
    # without a pupil the shares do not vary with position: the extra 3·A² weights a layer
    # gets may take out no more than their share of the noise (3·256 of 256·81² cells)
    one, _ = _fitted(None, 1)
    two, _ = _fitted(None, 2)
    assert two >= one - 0.002


def test_weight_nodes_are_refused_by_name_out_of_range():
    lf = noise_lightfield(5_000, rng=0)
    for bad in (0, 4, 2.5):
        with pytest.raises((ValueError, TypeError), match="weight_nodes"):
            find_pictures_model(lf, weight_nodes=bad)


def test_component_normal_is_the_kernels_pair_by_pair():
    # the batched normal matrix of the refit with position nodes equals, block by block, the
    # kernel of each pair of components at their layers' depth difference
    from paraxial.lightfield.model.decompose import _component_normal
    from paraxial.lightfield.model.spectra import kernel_spectra
    from paraxial.lightfield.refocus import Window
    g = np.random.default_rng(3)
    a, t_n, grid = 4, 4, 9
    th = (np.arange(a) - 1.5) * 0.01
    hist = RayHistogram(np.zeros((a, a, grid, grid)), th, th.copy(), (0.01, 0.01), 0.0,
                        Window(0.0, 0.0, 0.01), grid, 1)
    d = np.array([-0.01, 0.004, 0.02])
    c = g.random((3, t_n, a, a))
    out = _component_normal(hist, d, c)
    for i in range(3):
        for j in range(3):
            for t in range(t_n):
                for s in range(t_n):
                    ref = kernel_spectra(hist, [d[i] - d[j]], c[i, t] * c[j, s])[0]
                    np.testing.assert_allclose(out[i * t_n + t, j * t_n + s], ref,
                                               rtol=1e-12, atol=1e-12)
