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
import scipy.fft
from numpy.typing import NDArray
from scipy.stats import norm

from ... import limits
from ..._validate import positive_int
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
#: Components of the refit from which its FISTA product is one batched matrix product per
#: frequency instead of a loop of column updates (a speed switch, measured: the loop is
#: faster below about 10 components, the product 2x faster at 48; not a model constant).
BATCHED_COMPONENTS = 10
#: Most layers (a bound, the family holds at most 8 pictures).
MAX_LAYERS = 12
#: Nodes per axis of each layer's angle weights over the grid: 1, one share per angle bin
#: everywhere (the default); 2, bilinear in position, for a cone that turns across the field
#: (an exit pupil at a finite distance, vignetting). Opt-in: measured with 32 angle bins in
#: docs/lightfield_model_trials.md.
WEIGHT_NODES = 1
#: Most nodes per axis (a bound: the refit's normal matrix grows as the nodes' fourth power).
MAX_WEIGHT_NODES = 3
#: Projected-gradient steps of the non-negative weight fit with position nodes, from the
#: shared weights (a bound: 200 changed the views' residual by < 1e-4 against 400, seed 3436).
WEIGHT_ITERATIONS = 200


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
    weights : ndarray, shape (n, A, A) or (n, T, A, A)
        Each layer's share in each angle bin (its own cone and angle law); with position
        nodes, one set per node (:func:`position_windows`).
    blur : ndarray, shape (n, G, G//2 + 1)
        The angle bins' own blur at each depth (:func:`~.spectra.bin_blur`).
    components : ndarray of complex, shape (n, T, G, G//2 + 1), optional
        With position nodes: the blurred spectra of each picture times each node's window,
        ``B̂_i·F(W_t·P_i)``; view ``ab`` of layer ``i`` is then ``Σ_t c_i,t,ab`` times
        component ``t``, shifted.
    """

    distances: NDArray[np.float64]
    pictures: NDArray[np.complex128]
    weights: NDArray[np.float64]
    blur: NDArray[np.float64]
    components: NDArray[np.complex128] | None = None

    def without(self, i: int) -> LayerFit | None:
        """The fit less layer ``i`` (``None`` if none is left)."""
        if self.distances.size <= 1:
            return None
        return LayerFit(*(None if a is None else np.delete(a, i, axis=0) for a in
                          (self.distances, self.pictures, self.weights, self.blur,
                           self.components)))


def check_nodes(nodes: int) -> int:
    """``nodes`` as an int in ``1..MAX_WEIGHT_NODES``, or a ValueError naming
    ``weight_nodes``."""
    n = positive_int("weight_nodes", nodes)
    if n > MAX_WEIGHT_NODES:
        raise ValueError(f"weight_nodes must be 1..{MAX_WEIGHT_NODES}, got {nodes!r}")
    return n


def position_windows(g: int, nodes: int) -> NDArray[np.float64]:
    """``nodes²`` bilinear hats over the ``g``-px grid, shape ``(nodes², g, g)``: a partition
    of unity, non-negative, so that weights ``c_t ≥ 0`` on them give a layer a share
    ``Σ_t c_t·W_t(x) ≥ 0`` that varies linearly between nodes (one window of ones for 1)."""
    if nodes == 1:
        return np.ones((1, g, g))
    x = np.linspace(0.0, 1.0, g)
    hat = np.clip(1.0 - np.abs(x[None, :] - np.linspace(0.0, 1.0, nodes)[:, None]) *
                  (nodes - 1), 0.0, None)                       # (nodes, g)
    return np.einsum("jr,kc->jkrc", hat, hat).reshape(nodes * nodes, g, g)


def _real(x: NDArray, g: int) -> NDArray:
    return np.fft.irfft2(x, s=(g, g), axes=(-2, -1))


def _fit_pictures(spec: NDArray, hist: RayHistogram, d: NDArray, c: NDArray, blur: NDArray,
                  p: NDArray | None, iterations: int,
                  windows: NDArray | None = None) -> NDArray:
    """Non-negative pictures (real, (n, G, G)) given the angle weights ``c``: least squares
    over every view, Tikhonov start (or ``p``), projected FISTA.

    With ``windows`` (T, G, G) (:func:`position_windows`), ``c`` is (n, T, A, A) and layer
    ``i`` is the sum of its components ``W_t·P_i`` with weights ``c_i,t``: the same solve on
    the ``n·T`` components, its gradient taken back to each picture through its windows
    (started from ``p``)."""
    n, g = d.size, hist.grid
    t_n = 1 if windows is None else windows.shape[0]
    dd, bb = np.repeat(d, t_n), np.repeat(blur, t_n, axis=0)
    rhs = refocus_spectra(spec, hist, dd - hist.reference, c.reshape(-1, *c.shape[-2:])) * bb
    normal = _component_normal(hist, d, c if windows is not None else c[:, None])
    normal *= bb[:, None] * bb[None, :]
    m = dd.size
    if p is None:
        lam = REGULARIZATION * float(np.max((c ** 2).sum(axis=(1, 2))))
        start = np.linalg.solve(np.moveaxis(normal, (0, 1), (-2, -1)) + lam * np.eye(n),
                                np.moveaxis(rhs, 0, -1)[..., None])[..., 0]
        p = np.clip(_real(np.moveaxis(start, -1, 0), g), 0.0, None)
    # Gershgorin: ‖A‖² ≤ n·max_i Σ_ab max_x c_i,ab(x)², the windows being a partition of unity
    top = c if windows is None else c.max(axis=1)
    step = 1.0 / (n * float(np.max((top ** 2).sum(axis=(1, 2)))))
    # the iterations run in single precision (half the memory traffic, scipy's float32
    # transforms 1.6x numpy's float64 ones); the set-up above stays in double
    normal, rhs = normal.astype(np.complex64), rhs.astype(np.complex64)
    windows = None if windows is None else windows.astype(np.float32)
    step = np.float32(step)
    p = p.astype(np.float32)
    # the normal matrix times y per frequency: for few components as m column updates on
    # (m, G, G//2 + 1) contiguous arrays, for many as one batched m × m product per
    # frequency (faster from about 10 components on, its transposes included)
    by_freq = (np.ascontiguousarray(normal.reshape(m, m, -1).transpose(2, 0, 1))
               if m > BATCHED_COMPONENTS else None)
    y, t = p.copy(), 1.0
    for _ in range(iterations):
        y_f = (scipy.fft.rfft2(y, axes=(-2, -1)) if windows is None else
               scipy.fft.rfft2(y[:, None] * windows, axes=(-2, -1)).reshape(m, *rhs.shape[1:]))
        if by_freq is None:
            grad_f = normal[:, 0] * y_f[0]
            for j in range(1, m):
                grad_f += normal[:, j] * y_f[j]
        else:
            grad_f = np.matmul(by_freq, y_f.reshape(m, -1).T[..., None])[..., 0].T
            grad_f = grad_f.reshape(rhs.shape)
        grad_f -= rhs
        grad = scipy.fft.irfft2(grad_f, s=(g, g), axes=(-2, -1))
        if windows is not None:
            grad = (grad.reshape(n, -1, g, g) * windows).sum(axis=1)
        p_new = np.clip(y - step * grad, 0.0, None)
        t_new = (1.0 + np.sqrt(1.0 + 4.0 * t * t)) / 2.0
        y = p_new + np.float32((t - 1.0) / t_new) * (p_new - p)
        p, t = p_new, t_new
    return p.astype(np.float64)


def _component_normal(hist: RayHistogram, d: NDArray, c: NDArray) -> NDArray[np.complex128]:
    """The refit's normal matrix over the ``n·T`` components of the layers (``c`` (n, T, A,
    A); T = 1 without position nodes), unblurred: per pair of layers one shift's phases and
    the ``T × T`` kernels :func:`~.spectra.kernel_spectra` would give one by one, as batched
    products."""
    n, t_n = c.shape[:2]
    g = hist.grid
    out = np.empty((n * t_n, n * t_n, g, g // 2 + 1), dtype=np.complex128)
    for i in range(n):
        for j in range(i, n):
            ex, ey = shift_phases(hist, np.array([d[i] - d[j]]))
            w = c[i][:, None] * c[j][None, :]                          # (T, T, a, b)
            k = np.matmul(ey[0].T, np.matmul(w.swapaxes(-1, -2), ex[0]))  # (T, T, r, c)
            out[i * t_n:(i + 1) * t_n, j * t_n:(j + 1) * t_n] = k
            if j > i:       # K̂ at −δ, weights real: the conjugate, the pairs transposed
                out[j * t_n:(j + 1) * t_n, i * t_n:(i + 1) * t_n] = np.conj(k.swapaxes(0, 1))
    return out


def _fit_weights(spec: NDArray, hist: RayHistogram, d: NDArray, pics: NDArray,
                 blur: NDArray, start: NDArray | None = None) -> NDArray:
    """Each layer's non-negative share per angle bin given the pictures: per view, the
    ``n × n`` least squares of ``H_ab ≈ Σ_i c_i,ab Q_i,ab`` (clipped at 0; with ``start``,
    (n, A, A), non-negative least squares by projected FISTA from it: the components of one
    layer's position nodes overlap, and clipping their free solution is no solution)."""
    n, a = d.size, hist.theta_x.size
    _, mult = laplacian_weights(hist.grid)
    q = pics * blur
    gram = np.empty((a, a, n, n))
    phases: dict[float, tuple[NDArray, NDArray]] = {}   # per shift: position nodes share one
    for i in range(n):
        for j in range(i, n):
            key = float(d[i] - d[j])
            if key not in phases:
                phases[key] = shift_phases(hist, np.array([key]))
            ex, ey = phases[key]
            x = mult * np.conj(q[i]) * q[j]
            m = np.real(ey[0] @ x @ ex[0].T).T              # Σ_rc ex[a,c]·ey[b,r]·x[r,c]
            gram[:, :, i, j] = gram[:, :, j, i] = m
    # Σ_rc conj(ex_i[a,c]·ey_i[b,r]·Q_i[r,c])·mult·H_ab[r,c], all layers at once: Σ_c as one
    # (b × c)·(c × n) product per x bin and row (the views are not scaled per layer), then Σ_r
    ex, ey = shift_phases(hist, hist.reference - d)                  # (n, a, c), (n, b, r)
    z = np.ascontiguousarray((mult * np.conj(q)[:, None] * np.conj(ex)[:, :, None, :])
                             .transpose(1, 2, 3, 0), dtype=spec.dtype)  # (a, r, c, n)
    t = np.matmul(spec.transpose(0, 2, 1, 3), z)                      # Σ_c: (a, r, b, n)
    rhs = np.real(np.einsum("ibr,arbi->abi", np.conj(ey), t))
    if start is not None:
        return np.moveaxis(_nonnegative(gram, rhs, np.moveaxis(start, 0, -1)), -1, 0)
    ridge = 1e-9 * np.trace(gram, axis1=-2, axis2=-1)[..., None, None] * np.eye(n) + 1e-300
    c = np.linalg.solve(gram + ridge, rhs[..., None])[..., 0]
    return np.moveaxis(np.clip(c, 0.0, None), -1, 0)


def _nonnegative(gram: NDArray, rhs: NDArray, x: NDArray) -> NDArray:
    """``argmin ½xᵀGx − bᵀx`` over ``x ≥ 0`` for every view at once (``gram`` (…, n, n),
    ``rhs`` and the start ``x`` (…, n)): projected FISTA, step ``1/λ_max`` per view."""
    step = 1.0 / np.maximum(np.linalg.eigvalsh(gram)[..., -1], 1e-300)
    y, t = x.copy(), 1.0
    for _ in range(WEIGHT_ITERATIONS):
        x_new = np.clip(y - step[..., None] * (np.matmul(gram, y[..., None])[..., 0] - rhs),
                        0.0, None)
        t_new = (1.0 + np.sqrt(1.0 + 4.0 * t * t)) / 2.0
        y = x_new + ((t - 1.0) / t_new) * (x_new - x)
        x, t = x_new, t_new
    return x


def fit_layers(spec: NDArray[np.complexfloating], hist: RayHistogram, distances: NDArray, *,
               iterations: int = ITERATIONS, rounds: int = ROUNDS,
               nodes: int = WEIGHT_NODES) -> LayerFit:
    """Non-negative layers at ``distances`` (m): pictures and angle weights, alternately
    (``rounds`` times), starting from the rays' shared angle weights; with ``nodes`` > 1
    position nodes per axis (:func:`position_windows`), one more round with weights per
    node, started from the shared ones."""
    iterations = check_iterations(iterations, default=ITERATIONS, about="per round")
    nodes = check_nodes(nodes)
    d = np.asarray(distances, dtype=np.float64)
    blur = bin_blur(hist, d)
    c = np.repeat(hist.angle_weights[None], d.size, axis=0)
    p = _fit_pictures(spec, hist, d, c, blur, None, iterations)
    for _ in range(rounds):
        pics = np.fft.rfft2(p, axes=(-2, -1))
        c = _fit_weights(spec, hist, d, pics, blur)
        p = _fit_pictures(spec, hist, d, c, blur, p, iterations // 2)
    if nodes == 1:
        return LayerFit(d, np.fft.rfft2(p, axes=(-2, -1)), c, blur)
    w = position_windows(hist.grid, nodes)
    t_n, m = w.shape[0], d.size * w.shape[0]
    # the refit's normal matrix in double (16 B an entry) beside its single-precision copy
    limits.check_memory(f"the model's refit with weight_nodes={nodes} ({d.size} layers, "
                        f"{m} components)", 24.0 * m * m * blur[0].size)
    q = np.fft.rfft2(p[:, None] * w, axes=(-2, -1)).reshape(m, *blur.shape[1:])
    c = _fit_weights(spec, hist, np.repeat(d, t_n), q, np.repeat(blur, t_n, axis=0),
                     start=np.repeat(c, t_n, axis=0)).reshape(d.size, t_n, *c.shape[1:])
    p = _fit_pictures(spec, hist, d, c, blur, p, iterations // 2, windows=w)
    return LayerFit(d, np.fft.rfft2(p, axes=(-2, -1)), c, blur,
                    np.fft.rfft2(p[:, None] * w, axes=(-2, -1)) * blur[:, None])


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
    if fit.components is None:
        parts = [(di, [pi * bi], [ci]) for di, pi, ci, bi in
                 zip(fit.distances, fit.pictures, fit.weights, fit.blur, strict=True)]
    else:                                      # each node's component with its own weights
        parts = list(zip(fit.distances, fit.components, fit.weights, strict=True))
    for di, comps, weights in parts:
        for q, ci in zip(comps, weights, strict=True):
            k = kernel_spectra(hist, deltas, ci, offset=hist.reference - float(di),
                               phases=phases)
            k *= q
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
