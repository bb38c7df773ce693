"""The greedy loop: add the layer that best explains the residual, refit, test, repeat.

See paraxial/lightfield/model/decompose.py for the model and the refit; this module holds
the loop, the placement of each layer and its uncertainty.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..naive import peak_bases, peak_z
from .decompose import (
    EXCLUDE_DOF,
    MAX_LAYERS,
    Layer,
    LayerFit,
    fit_layers,
    model_stack,
    threshold,
    vertex,
)
from .histogram import RayHistogram
from .spectra import corrected_energy, energy, refocus_spectra, score, sigma

#: Depth grid step, in the model's DoF (pixel/θ_rms): half a DoF, as the naive sweep and
#: the finder's levels (set a priori: a focus peak is about a DoF wide).
STEP_DOF = 0.5
#: Most depths of the scan grid: where half a DoF would need more, the step is the range over
#: this many (twice the naive sweep's 200 steps, set a priori: the scan is never coarser
#: than half of naive's step, and its cost no longer grows as the range over the DoF).
MAX_SAMPLES = 400
#: Relative error of the model's focal stack, in Laplacian energy: the residual of a layer
#: that holds ``E`` of energy at a depth is not trusted below ``MODEL_ERROR·E`` there (angle
#: bins' centroids, the bins' own blur, the grid's edges); it also widens each depth's
#: uncertainty. Chosen on tuning seeds 1000-1039 with the band-limited views, with
#: EXCLUDE_DOF, among (ε, exclusion) = (0.03, 1), (0.05, 1), (0.1, 1), (0.05, 0.5),
#: (0.1, 0.5), (0.1, 0.75), (0.05, 0.25), (0.07, 0.5), (0.07, 0.25): recall of naive's
#: detections 0.90 0.90 0.86 0.94 0.90 0.88 0.94 0.94 0.94, spurious 33 12 4.5 5.2 1.4 2.9
#: 5.1 1.4 1.3 %; the last, which also found most true pictures (74 of 110), is taken.
MODEL_ERROR = 0.07
#: Samples of the local grid a layer is placed on, over ±1 step (a quarter step, as the
#: finder's placement sweep; set a priori). A mean shift over ±1 DoF placed the tuning
#: seeds 1000-1011 better (error median/p95/max 0.059/0.68/0.87 against 0.079/0.77/1.08
#: finest DoF) but fresh seeds 3170-3189 worse (p95 0.57 against 0.32, spurious 16 vs 8).
FINE_SAMPLES = 9


@dataclass(frozen=True)
class Decomposition:
    """The greedy decomposition's outcome.

    Attributes
    ----------
    layers : tuple of Layer
        Accepted layers, sorted by depth.
    grid : ndarray
        The depth grid (m) tested.
    first_score, first_noise : ndarray
        The stack's focus score and σ on ``grid`` before any layer (the focus curve).
    threshold : float
        The stopping test's threshold (σ).
    iterations : int
        Layers tried (accepted + the one that stopped the loop).
    """

    layers: tuple[Layer, ...]
    grid: NDArray[np.float64]
    first_score: NDArray[np.float64]
    first_noise: NDArray[np.float64]
    threshold: float
    iterations: int


class _Stack:
    """The histogram's stack and the model's, evaluated at any depths."""

    def __init__(self, hist: RayHistogram, spec: NDArray[np.complex128]) -> None:
        self.hist, self.spec, self.n = hist, spec, hist.n_on_grid

    def data(self, ds: NDArray) -> NDArray[np.complex128]:
        return refocus_spectra(self.spec, self.hist, np.asarray(ds) - self.hist.reference)

    def residual(self, ds: NDArray, data: NDArray, fit: LayerFit | None
                 ) -> tuple[NDArray, NDArray | float, NDArray]:
        """The residual stack at ``ds``, the model's stack there and the residual's score."""
        m = model_stack(self.hist, np.asarray(ds) - self.hist.reference, fit)
        r = data - m
        return r, m, corrected_energy(r, self.n)

    def _sigma(self, r: NDArray, m: NDArray | float, data: NDArray, fit: LayerFit | None,
               only: NDArray | None) -> NDArray:
        """The residual score's σ: shot noise and the model's own error, a fraction
        ``MODEL_ERROR`` of the model stack's Laplacian energy at each depth."""
        sig = sigma(r, data, only)
        return sig if fit is None else np.hypot(sig, MODEL_ERROR * energy(m))

    def residual_score(self, ds: NDArray, data: NDArray, fit: LayerFit | None
                       ) -> tuple[NDArray, NDArray]:
        """Residual focus score and its σ at every depth of ``ds``."""
        r, m, s = self.residual(ds, data, fit)
        return s, self._sigma(r, m, data, fit, None)

    def residual_peaks(self, ds: NDArray, data: NDArray, fit: LayerFit | None
                       ) -> tuple[NDArray, NDArray]:
        """The residual score's peaks and their prominence z (naive's test), its σ (the
        costly part) computed at the peaks and their bases only."""
        r, m, s = self.residual(ds, data, fit)
        peaks, base, _ = peak_bases(s)
        return peak_z(s, self._sigma(r, m, data, fit, np.union1d(peaks, base).astype(np.intp)))


def _place(st: _Stack, d0: float, step: float, fit: LayerFit | None
           ) -> tuple[float, float, float, float]:
    """Depth (m) of the residual's peak near ``d0`` (the vertex of its highest sample on
    a quarter-step grid over ±1 step), its 1σ uncertainty (m), score and σ."""
    fine = d0 + step * np.linspace(-1.0, 1.0, FINE_SAMPLES)
    s = st.residual(fine, st.data(fine), fit)[2]
    d = vertex(fine, s, int(np.argmax(s)))
    three = d + step * np.array([-1.0, 0.0, 1.0])
    s3, sig3 = st.residual_score(three, st.data(three), fit)
    curv = s3[0] - 2 * s3[1] + s3[2]
    # the 3-point vertex moves by h·(δS₋ − δS₊)/(2·curv): independent δS± of σ± each, the
    # shot noise and the model's relative error on the layer's own score
    side = np.hypot(sig3[[0, 2]], MODEL_ERROR * np.abs(s3[[0, 2]]))
    unc = step * float(np.hypot(*side)) / (2 * abs(curv)) if curv < 0 else step
    return d, min(unc, step), float(s3[1]), float(sig3[1])


def decompose(hist: RayHistogram, spec: NDArray[np.complex128], d_range: tuple[float, float],
              dof: float, *, alpha: float, scale: float) -> Decomposition:
    """Run the greedy decomposition over ``d_range`` (m) with grid step ``STEP_DOF·dof``
    (or the range over :data:`MAX_SAMPLES` where that is coarser)."""
    step = max(STEP_DOF * dof, (d_range[1] - d_range[0]) / (MAX_SAMPLES - 1))
    grid = np.arange(d_range[0], d_range[1] + step / 2, step)
    st = _Stack(hist, spec)
    data = st.data(grid)
    k = threshold(alpha, grid.size, scale)
    s0, sig0 = score(data, st.n)
    dist: list[float] = []
    fit: LayerFit | None = None
    tries = 0
    for tries in range(1, MAX_LAYERS + 1):  # noqa: B007 (reported)
        if fit is None:
            peaks, z = peak_z(s0, sig0)
        else:
            peaks, z = st.residual_peaks(grid, data, fit)
        for d in dist:
            z[np.abs(grid[peaks] - d) < EXCLUDE_DOF * dof] = -np.inf
        if not peaks.size or not z.max() > k:
            break
        dist.append(_place(st, float(grid[peaks[int(np.argmax(z))]]), step, fit)[0])
        fit = fit_layers(spec, hist, np.asarray(dist))
    out = _final(st, fit, step, k)
    return Decomposition(tuple(sorted(out, key=lambda x: x.distance)), grid, s0, sig0, k,
                         tries)


def _final(st: _Stack, fit: LayerFit | None, step: float, k: float) -> list[Layer]:
    """Each layer re-placed against the others' fit; while the least significant of them
    is not above ``k`` there (its own score over the shot noise and the others' model
    error), it is dropped and the rest refitted (backward elimination)."""
    while fit is not None:
        out = []
        for i in range(fit.distances.size):
            d_i, unc, s_i, sig_i = _place(st, float(fit.distances[i]), step, fit.without(i))
            out.append(Layer(d_i, unc, s_i / sig_i if sig_i > 0 else float("inf"), s_i,
                             sig_i))
        worst = int(np.argmin([la.significance for la in out]))
        if out[worst].significance > k:
            return out
        rest = np.delete(fit.distances, worst)
        fit = fit_layers(st.spec, st.hist, rest) if rest.size else None
    return []
