"""The greedy loop: add the layer that best explains the residual, refit, test, repeat.

See paraxial/lightfield/model/decompose.py for the model and the refit; this module holds
the loop, the placement of each layer and its uncertainty.
"""

from __future__ import annotations

from collections.abc import Sequence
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
from .references import BLUR_PIXELS, blur_rate
from .spectra import Phases, corrected_energy, energy, refocus_spectra, shift_phases, sigma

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
#: Least z a layer found from a far plane's histogram must also have in the histogram at
#: ``d*``, where its picture is blurred by the bins but present (an edge of the light
#: cut by a far plane's grid is not).
CONFIRM_Z = 2.0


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
        The stack's focus score and σ on ``grid`` before any layer (the focus curve; the σ
        at its peaks and their bases only, NaN elsewhere, unless asked in full:
        :func:`first_curve`).
    threshold : float
        The stopping test's threshold (σ).
    iterations : int
        Layers tried (accepted + the one that stopped the loop).
    leftover : (ndarray, ndarray)
        Depths (m) of the final residual's peaks and their z (naive's prominence test).
    references : tuple of float
        The histograms' reference planes (m), ``d*`` first.
    """

    layers: tuple[Layer, ...]
    grid: NDArray[np.float64]
    first_score: NDArray[np.float64]
    first_noise: NDArray[np.float64]
    threshold: float
    iterations: int
    leftover: tuple[NDArray[np.float64], NDArray[np.float64]]
    references: tuple[float, ...]


Fits = tuple[LayerFit, ...]


def fit_all(st: _Stack, distances: NDArray) -> Fits:
    """The layers at ``distances`` fitted in every histogram of ``st`` (one fit each, with
    the stack's position nodes)."""
    return tuple(fit_layers(sp, h, np.asarray(distances), nodes=st.nodes) for h, sp in
                 zip(st.hists, st.specs, strict=True))


def without(fits: Fits | None, i: int) -> Fits | None:
    """``fits`` less layer ``i`` in every histogram (``None`` if none is left)."""
    if fits is None or fits[0].distances.size <= 1:
        return None
    return tuple(f.without(i) for f in fits)  # type: ignore[misc]


class _Stack:
    """The histograms' stacks and the model's, evaluated at any depths: each depth from the
    histogram whose reference plane is nearest (its angle bins blur least there), or from
    histogram ``at`` for all.

    Two caches, for this stack's life (one decomposition): the data at each depth asked of
    :meth:`data` (the placements ask the same depths on every round of :func:`_final`), and
    the shift phases of the scan ``grid``'s depths (the model stack is evaluated there on
    every iteration; each layer's phases are these times its own offset).
    """

    def __init__(self, hists: Sequence[RayHistogram], specs: Sequence[NDArray],
                 grid: NDArray | None = None, nodes: int = 1) -> None:
        self.hists, self.specs = tuple(hists), tuple(specs)
        self.nodes = nodes                       # position nodes of the layers' weights
        self.refs = np.array([h.reference for h in self.hists])
        self.reach = BLUR_PIXELS / blur_rate(self.hists[0])  # a far plane's reach (m)
        self.n_rays = tuple(h.n_on_grid for h in self.hists)  # each sums all counts: once
        self.grid = None if grid is None else np.asarray(grid, dtype=np.float64)
        self._data: dict[tuple[int, float], NDArray[np.complex128]] = {}
        self._grid_phases: dict[tuple[int, int | None], Phases] = {}

    def nearest_each(self, ds: NDArray) -> NDArray[np.intp]:
        """Per depth, the histogram it is seen from: the nearest reference among the first
        (``d*``, everywhere) and those within their own reach of it
        (:data:`~.references.BLUR_PIXELS` of bin blur)."""
        lag = np.abs(np.asarray(ds, dtype=np.float64)[:, None] - self.refs[None, :])
        lag[:, 1:][lag[:, 1:] > self.reach] = np.inf
        return np.argmin(lag, axis=1)

    def nearest(self, d: float) -> int:
        """Index of the histogram depth ``d`` (m) is seen from (:meth:`nearest_each`)."""
        return int(self.nearest_each(np.array([d]))[0])

    def _parts(self, ds: NDArray, at: int | None) -> list[tuple[int, NDArray]]:
        if at is not None:
            return [(at, np.arange(ds.size))]
        ks = self.nearest_each(ds)
        return [(int(k), np.flatnonzero(ks == k)) for k in np.unique(ks)]

    def data(self, ds: NDArray, at: int | None = None) -> NDArray[np.complex128]:
        """The data stack at ``ds`` (m), each depth refocused once (then kept)."""
        ds = np.atleast_1d(np.asarray(ds, dtype=np.float64))
        out = np.empty((ds.size, *self.specs[0].shape[2:]), dtype=np.complex128)
        for k, idx in self._parts(ds, at):
            keys = [(k, float(d)) for d in ds[idx]]
            new = np.array(sorted({d for kd, d in keys if kd not in self._data}))
            if new.size:
                h = self.hists[k]
                for d, c in zip(new, refocus_spectra(self.specs[k], h, new - h.reference),
                                strict=True):
                    self._data[(k, float(d))] = c
            out[idx] = [self._data[kd] for kd in keys]
        return out

    def _phases(self, k: int, ds: NDArray, at: int | None, full: NDArray
                ) -> Phases | None:
        """:func:`~.spectra.shift_phases` of histogram ``k`` at its part ``ds`` of ``full``
        (m): kept where ``full`` is the scan grid, else ``None`` (computed by the caller)."""
        if self.grid is None or full.shape != self.grid.shape or not np.array_equal(
                full, self.grid):
            return None
        if (k, at) not in self._grid_phases:
            self._grid_phases[(k, at)] = shift_phases(self.hists[k], ds - self.hists[k].reference)
        return self._grid_phases[(k, at)]

    def residual(self, ds: NDArray, data: NDArray, fits: Fits | None, at: int | None = None
                 ) -> tuple[NDArray, NDArray, NDArray]:
        """The residual stack at ``ds``, the model's stack there and the residual's score."""
        ds = np.atleast_1d(np.asarray(ds, dtype=np.float64))
        m = np.zeros_like(data)
        n_rays = np.empty(ds.size)                        # each depth's histogram's rays
        for k, idx in self._parts(ds, at):
            h = self.hists[k]
            n_rays[idx] = self.n_rays[k]
            if fits is not None:
                m[idx] = model_stack(h, ds[idx] - h.reference, fits[k],
                                     self._phases(k, ds[idx], at, ds))
        r = data - m                          # one pass over the stacks (no per-part copies)
        return r, m, corrected_energy(r, n_rays)

    def _sigma(self, r: NDArray, m: NDArray, data: NDArray, fits: Fits | None,
               only: NDArray | None) -> NDArray:
        """The residual score's σ: shot noise and the model's own error, a fraction
        ``MODEL_ERROR`` of the model stack's Laplacian energy at each depth."""
        sig = sigma(r, data, only)
        return sig if fits is None else np.hypot(sig, MODEL_ERROR * energy(m))

    def residual_score(self, ds: NDArray, data: NDArray, fits: Fits | None,
                       at: int | None = None) -> tuple[NDArray, NDArray]:
        """Residual focus score and its σ at every depth of ``ds``."""
        r, m, s = self.residual(ds, data, fits, at)
        return s, self._sigma(r, m, data, fits, None)

    def residual_peaks(self, ds: NDArray, data: NDArray, fits: Fits | None
                       ) -> tuple[NDArray, NDArray]:
        """The residual score's peaks and their prominence z (naive's test), its σ (the
        costly part) computed at the peaks and their bases only."""
        r, m, s = self.residual(ds, data, fits)
        peaks, base, _ = peak_bases(s)
        return peak_z(s, self._sigma(r, m, data, fits, np.union1d(peaks, base).astype(np.intp)))


def _place(st: _Stack, d0: float, step: float, fits: Fits | None
           ) -> tuple[float, float, float, float]:
    """Depth (m) of the residual's peak near ``d0`` (the vertex of its highest sample on
    a quarter-step grid over ±1 step), its 1σ uncertainty (m), score and σ, all from the
    histogram nearest ``d0``."""
    at = st.nearest(d0)
    fine = d0 + step * np.linspace(-1.0, 1.0, FINE_SAMPLES)
    s = st.residual(fine, st.data(fine, at), fits, at)[2]
    d = vertex(fine, s, int(np.argmax(s)))
    three = d + step * np.array([-1.0, 0.0, 1.0])
    s3, sig3 = st.residual_score(three, st.data(three, at), fits, at)
    curv = s3[0] - 2 * s3[1] + s3[2]
    # the 3-point vertex moves by h·(δS₋ − δS₊)/(2·curv): independent δS± of σ± each, the
    # shot noise and the model's relative error on the layer's own score
    side = np.hypot(sig3[[0, 2]], MODEL_ERROR * np.abs(s3[[0, 2]]))
    unc = step * float(np.hypot(*side)) / (2 * abs(curv)) if curv < 0 else step
    return d, min(unc, step), float(s3[1]), float(sig3[1])


def scan_grid(d_range: tuple[float, float], dof: float) -> NDArray[np.float64]:
    """The depth grid (m) over ``d_range``: step ``STEP_DOF·dof``, or the range over
    :data:`MAX_SAMPLES` where that is coarser."""
    step = max(STEP_DOF * dof, (d_range[1] - d_range[0]) / (MAX_SAMPLES - 1))
    return np.arange(d_range[0], d_range[1] + step / 2, step)


Curve = tuple[NDArray, NDArray, NDArray]


def first_curve(hists: Sequence[RayHistogram], specs: Sequence[NDArray[np.complexfloating]],
                grid: NDArray, known: Curve | None = None, *, full: bool = False) -> Curve:
    """The data stack on ``grid``, its focus score and σ (the focus curve), each depth from
    the histogram :meth:`_Stack.nearest_each` names; ``known``: the same from the first
    histogram alone, whose depths seen from it are kept (returned as is if all are).

    The σ, the costly part, is computed at the score's peaks and their bases, all the first
    test reads (NaN elsewhere); ``full``: at every depth (the noise fields' z spread)."""
    return _curve(_Stack(hists, specs), grid, known, full)


def _curve(st: _Stack, grid: NDArray, known: Curve | None, full: bool = False) -> Curve:
    parts = [(k, idx) for k, idx in st._parts(grid, None) if known is None or k != 0]
    if known is not None and not parts:
        return known
    if known is None:
        data, s0, sig0 = (np.empty((grid.size, *st.specs[0].shape[2:]), dtype=np.complex128),
                          np.empty(grid.size), np.full(grid.size, np.nan))
    else:
        data, s0, sig0 = (a.copy() for a in known)
    for k, idx in parts:
        h = st.hists[k]                       # not st.data: the grid's data is kept by the caller
        data[idx] = refocus_spectra(st.specs[k], h, grid[idx] - h.reference)
        s0[idx] = corrected_energy(data[idx], st.n_rays[k])
        sig0[idx] = np.nan                    # a far plane's depths: their σ is recomputed
    peaks, base, _ = peak_bases(s0)
    need = np.arange(grid.size) if full else np.union1d(peaks, base).astype(np.intp)
    need = need[np.isnan(sig0[need])]
    if need.size:
        sig0[need] = sigma(data[need])
    return data, s0, sig0


def decompose(hists: Sequence[RayHistogram], specs: Sequence[NDArray[np.complexfloating]],
              grid: NDArray, dof: float, *, alpha: float, scale: float,
              first: Curve | None = None,
              start: Sequence[float] = (), far_only: bool = False,
              leftover: bool = True, weight_nodes: int = 1) -> Decomposition:
    """Run the greedy decomposition on the depth ``grid`` (m, :func:`scan_grid`), each depth
    from the histogram :meth:`_Stack.nearest_each` names (``first``: :func:`first_curve` of
    the first histogram alone, if the caller has it; the depths other histograms see are
    recomputed), from the layers at ``start`` (m) on; ``far_only``: new
    layers only at depths seen from another histogram than the first; ``leftover``: find the
    final residual's peaks (else :attr:`Decomposition.leftover` is empty); ``weight_nodes``:
    the layers' position nodes per axis (:func:`~.decompose.fit_layers`)."""
    step = float(grid[1] - grid[0]) if grid.size > 1 else STEP_DOF * dof
    st = _Stack(hists, specs, grid, weight_nodes)
    data, s0, sig0 = _curve(st, grid, first)
    k = threshold(alpha, grid.size, scale)
    dist = [float(d) for d in start]
    masked: list[float] = []                        # far candidates not seen at d*
    fit: Fits | None = fit_all(st, np.asarray(dist)) if dist else None
    tries = 0
    for tries in range(1, MAX_LAYERS + 1):  # noqa: B007 (reported)
        if fit is None:
            peaks, z = peak_z(s0, sig0)
        else:
            peaks, z = st.residual_peaks(grid, data, fit)
        for d in dist + masked:
            z[np.abs(grid[peaks] - d) < EXCLUDE_DOF * dof] = -np.inf
        if far_only:
            z[st.nearest_each(grid[peaks]) == 0] = -np.inf
        if not peaks.size or not z.max() > k or len(dist) >= MAX_LAYERS:
            break
        d_new = _place(st, float(grid[peaks[int(np.argmax(z))]]), step, fit)[0]
        if _z_at_reference(st, d_new, fit) <= CONFIRM_Z:
            masked.append(d_new)
            continue
        dist.append(d_new)
        fit = fit_all(st, np.asarray(dist))
    out, fit = _final(st, fit, step, k)
    while fit is not None and len(st.hists) > 1:
        seen = [_seen_at_reference(st, fit, i) for i in range(fit[0].distances.size)]
        worst = int(np.argmin(seen))
        if seen[worst] > CONFIRM_Z:
            break
        rest = np.delete(fit[0].distances, worst)
        out, fit = _final(st, fit_all(st, rest), step, k) if rest.size else ([], None)
    if not leftover:
        peaks, z = np.zeros(0, dtype=np.intp), np.zeros(0)
    else:
        peaks, z = peak_z(s0, sig0) if fit is None else st.residual_peaks(grid, data, fit)
    return Decomposition(tuple(sorted(out, key=lambda x: x.distance)), grid, s0, sig0, k,
                         tries, (grid[peaks], z), tuple(float(r) for r in st.refs))


def _z_at_reference(st: _Stack, d: float, fits: Fits | None) -> float:
    """z at depth ``d`` (m) in the first histogram (at ``d*``): the residual score against
    ``fits`` over its σ; ``inf`` for a depth seen from ``d*`` itself."""
    if st.nearest(d) == 0:
        return float("inf")
    ds = np.array([d])
    s, sig = st.residual_score(ds, st.data(ds, 0), fits, 0)
    return float(s[0] / sig[0]) if sig[0] > 0 else float("inf")


def _seen_at_reference(st: _Stack, fit: Fits, i: int) -> float:
    """:func:`_z_at_reference` of layer ``i`` against the others' fit."""
    return _z_at_reference(st, float(fit[0].distances[i]), without(fit, i))


def _final(st: _Stack, fit: Fits | None, step: float, k: float
           ) -> tuple[list[Layer], Fits | None]:
    """Each layer re-placed against the others' fit; while the least significant of them
    is not above ``k`` there (its own score over the shot noise and the others' model
    error), it is dropped and the rest refitted (backward elimination). The layers and the
    fit they were judged against."""
    while fit is not None:
        out = []
        distances = fit[0].distances
        for i in range(distances.size):
            d_i, unc, s_i, sig_i = _place(st, float(distances[i]), step, without(fit, i))
            out.append(Layer(d_i, unc, s_i / sig_i if sig_i > 0 else float("inf"), s_i,
                             sig_i))
        worst = int(np.argmin([la.significance for la in out]))
        if out[worst].significance > k:
            return out, fit
        rest = np.delete(distances, worst)
        fit = fit_all(st, rest) if rest.size else None
    return [], None
