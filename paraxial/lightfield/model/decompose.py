"""Greedy sparse decomposition of the focal stack over depth, with a non-negative refit.

Model: the stack ``Ĉ_d = Σ_i K̂(d − d_i)·P̂_i + shot noise`` (paraxial/lightfield/model/
spectra.py). Greedy: the layer that best explains the residual is the depth of the residual
stack's largest focus score (its Laplacian-weighted power, which is what a layer at that
depth can take out of it); it is added, all layers are refitted together and
non-negative in the histogram's own domain, and the loop stops when the residual's largest
score is within the shot noise by a one-sided test at family-wise rate ``α`` over the
depth grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import norm

from ..separate import check_iterations
from .histogram import RayHistogram
from .spectra import (
    Phases,
    bin_blur,
    kernel_spectra,
    laplacian_weights,
    refocus_spectra,
    shift_phases,
)

#: Projected-gradient (FISTA) steps of the non-negative refit after its Tikhonov start
#: (as the separation's solve, paraxial/lightfield/separate.py; 60 changed no depth on the
#: tuning seeds against 150).
ITERATIONS = 60
#: Alternations of (angle weights, pictures) after the first picture fit (set a priori: the
#: weights start at the rays' shares, one round moves them to each layer's own cone).
ROUNDS = 1
#: Tikhonov weight of the refit's start, relative to the normal matrix's diagonal (the
#: separation's value).
REGULARIZATION = 3e-3
#: A new layer within this many DoF of an accepted one is the same picture's misfit, not a
#: new picture: those depths are masked. With the band-limited views the misfit near a layer
#: is small, and a wider mask hid close pairs: chosen with MODEL_ERROR on tuning seeds
#: 1000-1039 (1.0, 0.75, 0.5, 0.25; see paraxial/lightfield/model/greedy.py).
EXCLUDE_DOF = 0.25
#: Most layers (a bound, the family holds at most 8 pictures).
MAX_LAYERS = 12


@dataclass(frozen=True)
class Layer:
    """One accepted layer: depth (m), its 1σ uncertainty (m) and significance (σ)."""

    distance: float
    uncertainty: float
    significance: float
    score: float
    noise: float


def threshold(alpha: float, n_tests: int, scale: float = 1.0) -> float:
    """``scale·Φ⁻¹(1 − α/m)``: one-sided, Bonferroni over ``m`` depth samples."""
    return scale * float(norm.isf(alpha / max(int(n_tests), 1)))


@dataclass(frozen=True)
class LayerFit:
    """Layers fitted at fixed depths: view ``ab`` of layer ``i`` is
    ``c_i,ab · B̂_i · P̂_i · exp(−2πi f·θ_ab (d* − d_i))``.

    Attributes
    ----------
    distances : ndarray, shape (n,)
    pictures : ndarray of complex, shape (n, G, G//2 + 1)
        Spectra of the non-negative pictures ``P_i``.
    weights : ndarray, shape (n, A, A)
        Each layer's share in each angle bin (its own cone and angle law).
    blur : ndarray, shape (n, G, G//2 + 1)
        The angle bins' own blur at each depth (:func:`~.spectra.bin_blur`).
    """

    distances: NDArray[np.float64]
    pictures: NDArray[np.complex128]
    weights: NDArray[np.float64]
    blur: NDArray[np.float64]

    def without(self, i: int) -> LayerFit | None:
        """The fit less layer ``i`` (``None`` if none is left)."""
        if self.distances.size <= 1:
            return None
        return LayerFit(*(np.delete(a, i, axis=0) for a in
                          (self.distances, self.pictures, self.weights, self.blur)))


def _real(x: NDArray, g: int) -> NDArray:
    return np.fft.irfft2(x, s=(g, g), axes=(-2, -1))


def _fit_pictures(spec: NDArray, hist: RayHistogram, d: NDArray, c: NDArray, blur: NDArray,
                  p: NDArray | None, iterations: int) -> NDArray:
    """Non-negative pictures (real, (n, G, G)) given the angle weights ``c``: least squares
    over every view, Tikhonov start (or ``p``), projected FISTA."""
    n, g = d.size, hist.grid
    rhs = np.stack([refocus_spectra(spec, hist, [di - hist.reference], c[i])[0]
                    for i, di in enumerate(d)]) * blur
    normal = np.empty((n, n, *rhs.shape[1:]), dtype=np.complex128)
    for i in range(n):
        normal[i, i] = kernel_spectra(hist, [0.0], c[i] * c[i])[0]
        for j in range(i + 1, n):
            normal[i, j] = kernel_spectra(hist, [d[i] - d[j]], c[i] * c[j])[0]
            # K̂ at −δ, weights real: the conjugate (the same sums of conjugate terms)
            normal[j, i] = np.conj(normal[i, j])
    normal *= blur[:, None] * blur[None, :]
    if p is None:
        lam = REGULARIZATION * float(np.max((c ** 2).sum(axis=(1, 2))))
        start = np.linalg.solve(np.moveaxis(normal, (0, 1), (-2, -1)) + lam * np.eye(n),
                                np.moveaxis(rhs, 0, -1)[..., None])[..., 0]
        p = np.clip(_real(np.moveaxis(start, -1, 0), g), 0.0, None)
    step = 1.0 / (n * float(np.max((c ** 2).sum(axis=(1, 2)))))   # Gershgorin bound
    y, t = p.copy(), 1.0
    for _ in range(iterations):
        y_f = np.fft.rfft2(y, axes=(-2, -1))
        # the normal matrix times y per frequency, as n column updates on (n, G, G//2 + 1)
        # contiguous arrays (a batched n × n matmul is slower, its transposes too)
        grad_f = normal[:, 0] * y_f[0]
        for j in range(1, n):
            grad_f += normal[:, j] * y_f[j]
        grad_f -= rhs
        p_new = np.clip(y - step * _real(grad_f, g), 0.0, None)
        t_new = (1.0 + np.sqrt(1.0 + 4.0 * t * t)) / 2.0
        y = p_new + ((t - 1.0) / t_new) * (p_new - p)
        p, t = p_new, t_new
    return p


def _fit_weights(spec: NDArray, hist: RayHistogram, d: NDArray, pics: NDArray,
                 blur: NDArray) -> NDArray:
    """Each layer's non-negative share per angle bin given the pictures: per view, the
    ``n × n`` least squares of ``H_ab ≈ Σ_i c_i,ab Q_i,ab`` (clipped at 0)."""
    n, a = d.size, hist.theta_x.size
    _, mult = laplacian_weights(hist.grid)
    q = pics * blur
    gram = np.empty((a, a, n, n))
    for i in range(n):
        for j in range(i, n):
            ex, ey = shift_phases(hist, np.array([d[i] - d[j]]))
            x = mult * np.conj(q[i]) * q[j]
            m = np.real(ey[0] @ x @ ex[0].T).T              # Σ_rc ex[a,c]·ey[b,r]·x[r,c]
            gram[:, :, i, j] = gram[:, :, j, i] = m
    # Σ_rc conj(ex_i[a,c]·ey_i[b,r]·Q_i[r,c])·mult·H_ab[r,c], all layers at once: Σ_c as one
    # (b × c)·(c × n) product per x bin and row (the views are not scaled per layer), then Σ_r
    ex, ey = shift_phases(hist, hist.reference - d)                  # (n, a, c), (n, b, r)
    z = np.ascontiguousarray((mult * np.conj(q)[:, None] * np.conj(ex)[:, :, None, :])
                             .transpose(1, 2, 3, 0))                  # (a, r, c, n)
    t = np.matmul(spec.transpose(0, 2, 1, 3), z)                      # Σ_c: (a, r, b, n)
    rhs = np.real(np.einsum("ibr,arbi->abi", np.conj(ey), t))
    ridge = 1e-9 * np.trace(gram, axis1=-2, axis2=-1)[..., None, None] * np.eye(n) + 1e-300
    c = np.linalg.solve(gram + ridge, rhs[..., None])[..., 0]
    return np.moveaxis(np.clip(c, 0.0, None), -1, 0)


def fit_layers(spec: NDArray[np.complex128], hist: RayHistogram, distances: NDArray, *,
               iterations: int = ITERATIONS, rounds: int = ROUNDS) -> LayerFit:
    """Non-negative layers at ``distances`` (m): pictures and angle weights, alternately
    (``rounds`` times), starting from the rays' shared angle weights."""
    iterations = check_iterations(iterations, default=ITERATIONS, about="per round")
    d = np.asarray(distances, dtype=np.float64)
    blur = bin_blur(hist, d)
    c = np.repeat(hist.angle_weights[None], d.size, axis=0)
    p = _fit_pictures(spec, hist, d, c, blur, None, iterations)
    for _ in range(rounds):
        pics = np.fft.rfft2(p, axes=(-2, -1))
        c = _fit_weights(spec, hist, d, pics, blur)
        p = _fit_pictures(spec, hist, d, c, blur, p, iterations // 2)
    return LayerFit(d, np.fft.rfft2(p, axes=(-2, -1)), c, blur)


def model_stack(hist: RayHistogram, deltas: NDArray, fit: LayerFit | None,
                phases: Phases | None = None) -> NDArray[np.complex128] | float:
    """The model's stack ``Σ_i B̂_i K̂_i(d − d_i) P̂_i`` at ``d* + δ`` for each ``δ`` (m);
    ``phases``: :func:`~.spectra.shift_phases` of ``deltas``, if the caller has them (each
    layer's kernel is theirs times its own offset ``d* − d_i``)."""
    if fit is None:
        return 0.0
    deltas = np.atleast_1d(np.asarray(deltas, dtype=np.float64))
    if phases is None:
        phases = shift_phases(hist, deltas)
    out = np.zeros((deltas.size, *fit.pictures.shape[1:]), dtype=np.complex128)
    for di, pi, ci, bi in zip(fit.distances, fit.pictures, fit.weights, fit.blur, strict=True):
        k = kernel_spectra(hist, deltas, ci, offset=hist.reference - float(di), phases=phases)
        k *= pi * bi
        out += k
    return out


def vertex(ds: NDArray, s: NDArray, j: int) -> float:
    """Vertex (m) of the parabola through samples ``j − 1, j, j + 1`` (``ds[j]`` at an end
    or where the three are not concave)."""
    if j <= 0 or j >= ds.size - 1:
        return float(ds[j])
    a, b, c = s[j - 1], s[j], s[j + 1]
    den = a - 2 * b + c
    if not den < 0:
        return float(ds[j])
    h = (ds[j + 1] - ds[j - 1]) / 2
    return float(ds[j] + h * (a - c) / (2 * den))
