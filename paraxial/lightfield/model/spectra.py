"""The focal stack, its blur kernels and its focus score, all from the histogram's spectra.

Refocusing the histogram at ``d`` shifts each angle view by ``(d − d*)·θ`` (its bin centre)
and adds the views; in Fourier space, per view ``ab`` and frequency ``f`` (cycles/m),

    Ĉ_d(f) = Σ_ab Ĥ_ab(f) · exp(−2πi f·θ_ab (d − d*))

(``f·θ = f_col θx − f_row θy``: rows run from +y down). A picture at ``d_i`` seen at ``d``
is blurred by the distribution of ``(d − d_i)·θ`` over the rays, whose spectrum is

    K̂(f, δ) = Σ_ab w_ab · exp(−2πi f·θ_ab δ),    w_ab = the rays' share in bin ab

(the disk of radius ``|δ|·θ`` the separation measures, paraxial/lightfield/separate.py).

Focus score: the 5-point Laplacian energy of ``C_d`` less its shot-noise mean, by Parseval
``S = (1/G²) Σ_f L(f)² |Ĉ_d(f)|² − N·(1/G²) Σ_f L(f)²``: each view's Poisson noise has
``E|N̂(f)|² = n_ab`` and a shift is unitary, so the noise mean is exactly that of the ``N``
counted rays, at every depth. Its variance is the Poisson one in real space
(:func:`_variance`): the counts' own layout matters, since a picture covering a small part
of the grid makes far fewer independent pixels than the grid holds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .histogram import RayHistogram

#: Depths refocused at once (bounds the temporaries; not a model constant).
BATCH = 32


def view_spectra(hist: RayHistogram) -> NDArray[np.complexfloating]:
    """Spectrum of every angle view, shape ``(A, A, G, G//2 + 1)``: the histogram's
    band-limited spectra where it has them (single precision), else the ``rfft2`` of its
    counts (double)."""
    if hist.spectra is not None:
        return hist.spectra
    return np.fft.rfft2(hist.counts, axes=(-2, -1))


#: ``(ex, ey)`` of :func:`shift_phases`.
Phases = tuple[NDArray[np.complex128], NDArray[np.complex128]]


def shift_phases(hist: RayHistogram, deltas: NDArray) -> Phases:
    """``ex[k, a, c]`` and ``ey[k, b, r]``: the x and y shift phases of each view, for each
    shift ``δ_k`` (m) in ``deltas``.

    They are separable in ``δ``: the phases of ``δ + o`` are those of ``δ`` times those of
    ``o`` (:func:`kernel_spectra`'s ``offset``).
    """
    g, p = hist.grid, hist.pixel
    f_row = np.fft.fftfreq(g, p)
    f_col = np.fft.rfftfreq(g, p)
    d = np.asarray(deltas, dtype=np.float64)[:, None, None]
    ex = np.exp(-2j * np.pi * d * hist.theta_x[None, :, None] * f_col[None, None, :])
    ey = np.exp(2j * np.pi * d * hist.theta_y[None, :, None] * f_row[None, None, :])
    return ex, ey


def refocus_spectra(spec: NDArray[np.complexfloating], hist: RayHistogram, deltas: NDArray,
                    weights: NDArray | None = None) -> NDArray[np.complex128]:
    """``Ĉ`` at ``d* + δ`` for each ``δ`` (m) in ``deltas``, shape ``(K, G, G//2 + 1)``.

    ``weights`` scales each view: (A, A) for every depth, or (K, A, A), one set per depth
    (the refit's right-hand sides, all layers and their components in one pass over the
    spectra); ``None``: every ray counts once, a plain refocus.
    """
    deltas = np.atleast_1d(np.asarray(deltas, dtype=np.float64))
    if weights is not None and weights.ndim == 3 and weights.shape[0] != deltas.size:
        raise ValueError(f"weights holds {weights.shape[0]} sets for {deltas.size} depths")
    out = np.empty((deltas.size, *spec.shape[2:]), dtype=np.complex128)
    by_row = spec.transpose(2, 0, 1, 3)                 # (r, a, b, c): a view, no copy
    for i in range(0, deltas.size, BATCH):
        # the phases in the spectra's own precision (single for the band-limited views)
        ex, ey = (e.astype(spec.dtype, copy=False)
                  for e in shift_phases(hist, deltas[i:i + BATCH]))
        ey_r = np.ascontiguousarray(ey.transpose(2, 0, 1))[:, None]   # (r, 1, k, b)
        if weights is not None:                # w_ab on the y phases, not on every view
            w = (weights[None, :, None, :] if weights.ndim == 2 else
                 weights[i:i + BATCH].transpose(1, 0, 2)[None])    # (1, a, k|1, b)
            ey_r = ey_r * w.astype(by_row.real.dtype, copy=False)  # (r, a, k, b)
        # Σ_b: the y shifts, one (k × b)·(b × c) product per row and x bin (BLAS)
        t = np.matmul(ey_r, by_row)                                # (r, a, k, c)
        # Σ_a: the x shifts (in double precision a BLAS product is 2x the plain loop here,
        # in single precision the plain loop is 1.5x the product)
        out[i:i + BATCH] = np.einsum("kac,rakc->krc", ex, t,
                                     optimize=bool(spec.dtype == np.complex128))
    return out


def kernel_spectra(hist: RayHistogram, deltas: NDArray, weights: NDArray | None = None, *,
                   offset: float = 0.0, phases: Phases | None = None
                   ) -> NDArray[np.complex128]:
    """``K̂(f, δ) = Σ_ab w_ab exp(−2πi f·θ_ab δ)`` at each ``δ + offset`` for ``δ`` in
    ``deltas`` (m), shape ``(K, G, G//2 + 1)``.

    Parameters
    ----------
    hist : RayHistogram
    deltas : array_like
        Shifts (m).
    weights : ndarray, shape (A, A), optional
        Each bin's weight (default: the rays' shares).
    offset : float
        Added to every shift (m): its phases multiply those of ``deltas``, so that one
        grid's phases serve every layer.
    phases : Phases, optional
        :func:`shift_phases` of ``deltas``, if the caller has them.
    """
    w = hist.angle_weights if weights is None else weights
    if phases is None:
        phases = shift_phases(hist, np.atleast_1d(np.asarray(deltas, dtype=np.float64)))
    ex, ey = phases
    if offset != 0.0:
        ox, oy = shift_phases(hist, np.array([offset]))
        ex, ey = ex * ox, ey * oy
    # Σ_a first, on the x phases (G//2 + 1 columns, fewer than the G rows), then Σ_b
    u = np.matmul(w.T, ex)                                # (K, b, c)
    return np.matmul(ey.transpose(0, 2, 1), u)


def bin_blur(hist: RayHistogram, distances: NDArray) -> NDArray[np.float64]:
    """Spectrum of the blur an angle bin adds to a picture at each distance (m): its rays'
    angles spread over the bin's width ``Δθ`` about the centre, so at ``d*`` a picture at
    ``d_i`` is smeared over ``|d* − d_i|·Δθ`` per axis (a box: ``sinc``), shape
    ``(n, G, G//2 + 1)``."""
    g, p = hist.grid, hist.pixel
    f_row = np.fft.fftfreq(g, p)[None, :, None]
    f_col = np.fft.rfftfreq(g, p)[None, None, :]
    lag = np.abs(hist.reference - np.asarray(distances, dtype=np.float64))[:, None, None]
    return (np.sinc(f_col * lag * hist.bin_width[0])
            * np.sinc(f_row * lag * hist.bin_width[1]))


def laplacian_weights(g: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``L(f)²`` of the periodic 5-point stencil on the rfft grid, and each column's
    multiplicity in the full spectrum (2, except the zero and Nyquist columns)."""
    r = np.arange(g)[:, None]
    c = np.arange(g // 2 + 1)[None, :]
    lap = 2 * np.cos(2 * np.pi * r / g) + 2 * np.cos(2 * np.pi * c / g) - 4
    mult = np.full(g // 2 + 1, 2.0)
    mult[0] = 1.0
    if g % 2 == 0:
        mult[-1] = 1.0
    return lap ** 2, np.broadcast_to(mult, lap.shape)


def score(stack: NDArray[np.complex128], n_rays: float,
          data: NDArray[np.complex128] | None = None, only: NDArray | None = None
          ) -> tuple[NDArray, NDArray]:
    """Noise-corrected Laplacian energy of each image of ``stack`` and its σ (see notes):
    :func:`corrected_energy` and :func:`sigma`.

    ``n_rays`` is the number of counted rays (the Poisson noise power per frequency);
    ``data`` (default ``stack``) the stack whose counts carry the noise (``stack`` may be a
    residual of it); ``only`` (indices) limits the σ, the costly part, to those images (NaN
    elsewhere).
    """
    return corrected_energy(stack, n_rays), sigma(stack, data, only)


def corrected_energy(stack: NDArray[np.complex128], n_rays: float | NDArray[np.float64]
                     ) -> NDArray[np.float64]:
    """:func:`energy` of each image less its shot-noise mean, ``n_rays·(1/G²) Σ_f L(f)²``
    (``n_rays``: one count for all images, or one per image)."""
    g = stack.shape[-2]
    l2, mult = laplacian_weights(g)
    return energy(stack) - n_rays * float((l2 * mult).sum()) / g ** 2


def sigma(stack: NDArray[np.complex128], data: NDArray[np.complex128] | None = None,
          only: NDArray | None = None) -> NDArray[np.float64]:
    """Shot-noise σ of the score of each image of ``stack`` (:func:`_variance`; ``data`` and
    ``only`` as :func:`score` takes them)."""
    l2 = laplacian_weights(stack.shape[-2])[0]
    data = stack if data is None else data
    if only is None:
        return np.sqrt(_variance(stack, data, l2))
    sig = np.full(stack.shape[0], np.nan)
    idx = np.asarray(only, dtype=np.intp)
    if idx.size:
        sig[idx] = np.sqrt(_variance(stack[idx], data[idx], l2))
    return sig


def _variance(stack: NDArray[np.complex128], data: NDArray[np.complex128],
              l2: NDArray[np.float64]) -> NDArray[np.float64]:
    """Shot-noise variance of the score, per image, in real space on the periodic grid.

    For Poisson counts of mean ``λ``: ``2·Σ_o A(o)²·Σ_x λ_x λ_{x+o} + 4·Σ_x λ_x (A⊛μ)_x²``,
    ``A`` the stencil's autocorrelation (the inverse transform of ``L²``) and ``μ`` the mean
    of ``stack``: the noise×noise and signal×noise parts (as paraxial/lightfield/focus.py
    states them), with ``λ`` the data image (clipped at 0) and the noise's own share taken
    out of both sums. Where ``λ`` fills a fraction ``φ`` of the grid the first part is
    ``1/φ`` times its value for evenly spread counts.

    ``Σ_o A(o)²·Σ_x λ_x λ_{x+o}`` is taken by Parseval, ``(1/G²) Σ_f Â²(f)·|λ̂(f)|²``
    (``Â²`` the spectrum of ``A²``, real as ``A²`` is even): no inverse transform of the
    autocorrelation per image.
    """
    g = stack.shape[-2]
    shape = (g, g)
    lam = np.clip(np.fft.irfft2(data, s=shape, axes=(-2, -1)), 0.0, None)
    a2 = np.fft.irfft2(l2, s=shape) ** 2
    w_auto = np.real(np.fft.rfft2(a2)) * laplacian_weights(g)[1] / g ** 2
    total = lam.sum(axis=(-2, -1))
    cross = np.einsum("krc,rc->k", np.abs(np.fft.rfft2(lam, axes=(-2, -1))) ** 2, w_auto)
    nn = 2.0 * (cross - a2[0, 0] * total)
    filt = np.fft.irfft2(stack * l2, s=shape, axes=(-2, -1))
    sn = 4.0 * (np.einsum("kxy,kxy->k", lam, filt ** 2) - cross)
    return np.clip(nn, 0.0, None) + np.clip(sn, 0.0, None)


def energy(stack: NDArray[np.complex128]) -> NDArray[np.float64]:
    """Laplacian energy ``(1/G²) Σ_f L(f)² |Ĉ(f)|²`` of each image (no noise correction)."""
    g = stack.shape[-2]
    l2, mult = laplacian_weights(g)
    return np.einsum("krc,rc->k", np.abs(stack) ** 2, l2 * mult) / g ** 2
