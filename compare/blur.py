"""Blur radius measured from a knife-edge image, with an exact model of the edge profile.

A straight edge imaged through a blur kernel gives the *edge-spread function*: the
fraction of the kernel lying on the bright side of the edge. For a pixel of pitch ``p``
the recorded value is that function averaged over the pixel (Mitsuba's ``box`` filter and
the paraxial binning both integrate exactly over the pixel). This module writes both
steps in closed form and fits them to the row-averaged profile of an image.

Kernels (``law``)
-----------------
``"uniform"`` (also ``"aperture"``)
    A uniform disk of radius R — the thin-lens blur with the aperture sampled uniformly by
    area (Mitsuba's thin lens, the paraxial ``uniform``/``aperture`` laws). With
    ``τ = t/R`` clipped to [−1, 1], the edge-spread is
    ``S(τ) = 1/2 + (τ·√(1−τ²) + asin τ)/π``, which is the circular-segment fraction
    ``(θ − sinθ·cosθ)/π`` with ``cos θ = −τ`` written another way.
``"reference"``
    The course helper's angle law θ = asin(U·sin θmax): the ray's landing radius is
    uniform in r (not in area) up to R, a centre-peaked kernel of density 1/(2πR·r). Its
    edge-spread is ``S(τ) = 1/2 + sgn τ·(|τ|·arcosh(1/|τ|) + asin|τ|)/π``.

Pixel integration uses the antiderivative ``G(t) = ∫ S`` (``G = 0`` for ``t ≤ −R`` and
``G = t`` for ``t ≥ R``), so a pixel centred at ``x`` reads
``lo + (hi − lo)·[G(x + p/2 − x0) − G(x − p/2 − x0)]/p`` — exact, no quadrature.

Fitting
-------
The image (upright or as it falls — either works, the edge may face either way) is
averaged along the edge over the central rows into a profile with standard errors from
the row-to-row scatter; ``(x0, R, lo, hi)`` are fitted by weighted least squares
(:func:`scipy.optimize.least_squares`), and the uncertainty of R is the square root of the
covariance ``(JᵀWJ)⁻¹`` scaled by the reduced χ² (when it exceeds 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from paraxial._validate import positive_scalar

Law = Literal["uniform", "aperture", "reference"]
_LAWS = ("uniform", "aperture", "reference")


def _check_law(law: str) -> str:
    if law not in _LAWS:
        raise ValueError(f"law must be one of {_LAWS}, got {law!r}")
    return "uniform" if law == "aperture" else law


def edge_spread(t: ArrayLike, radius: float, *, law: Law = "uniform") -> NDArray[np.float64]:
    """Fraction of the blur kernel on the bright side of an edge at signed distance ``t``.

    Parameters
    ----------
    t : array_like
        Signed distance (m, or any unit shared with ``radius``) of the point from the
        edge, positive on the bright side.
    radius : float
        Kernel radius R (≥ 0). ``R = 0`` gives the step function.
    law : {"uniform", "aperture", "reference"}

    Returns
    -------
    ndarray of float64 in [0, 1]
    """
    law = _check_law(law)
    t = np.asarray(t, dtype=np.float64)
    if radius <= 0:
        return np.where(t > 0, 1.0, np.where(t < 0, 0.0, 0.5))
    tau = np.clip(t / radius, -1.0, 1.0)
    if law == "uniform":
        return 0.5 + (tau * np.sqrt(1.0 - tau * tau) + np.arcsin(tau)) / np.pi
    a = np.abs(tau)
    with np.errstate(divide="ignore"):
        ach = np.where(a > 0, np.arccosh(1.0 / np.maximum(a, 1e-300)), 0.0)
    return 0.5 + np.sign(tau) * (a * ach + np.arcsin(a)) / np.pi


def _antiderivative(t: NDArray[np.float64], radius: float, law: str) -> NDArray[np.float64]:
    """``G(t) = ∫_{-∞}^t S``: 0 left of the kernel, ``t`` right of it."""
    if radius <= 0:
        return np.maximum(t, 0.0)
    tau = np.clip(t / radius, -1.0, 1.0)
    root = np.sqrt(1.0 - tau * tau)
    if law == "uniform":
        inner = radius * (tau / 2 + (-(root ** 3) / 3 + tau * np.arcsin(tau) + root) / np.pi)
    else:
        a = np.abs(tau)
        with np.errstate(divide="ignore"):
            ach = np.where(a > 0, np.arccosh(1.0 / np.maximum(a, 1e-300)), 0.0)
        even = 0.5 * a * a * ach + 0.5 * root + a * np.arcsin(a) - 0.5
        inner = radius * (tau / 2 + even / np.pi) + radius / (2 * np.pi)
    return np.where(t >= radius, t, np.where(t <= -radius, 0.0, inner))


def pixel_edge_profile(x: ArrayLike, edge: float, radius: float, pitch: float, *,
                       law: Law = "uniform") -> NDArray[np.float64]:
    """The edge-spread averaged over pixels of width ``pitch`` centred at ``x``.

    Parameters
    ----------
    x : array_like
        Pixel-centre coordinates, increasing toward the bright side.
    edge : float
        Edge position ``x0`` (same unit).
    radius : float
        Kernel radius R ≥ 0.
    pitch : float
        Pixel width (> 0).
    law : {"uniform", "aperture", "reference"}

    Returns
    -------
    ndarray in [0, 1]: 0 well on the dark side, 1 well on the bright side.
    """
    law = _check_law(law)
    x = np.asarray(x, dtype=np.float64) - edge
    h = pitch / 2
    return (_antiderivative(x + h, radius, law) - _antiderivative(x - h, radius, law)) / pitch


@dataclass(frozen=True)
class EdgeFit:
    """A fitted knife-edge profile.

    Attributes
    ----------
    radius : float
        Kernel radius R on the sensor (m).
    uncertainty : float
        One-sigma uncertainty of ``radius`` (m).
    radius_px, uncertainty_px : float
        The same in pixels.
    edge : float
        Edge position (pixels from the left edge of the image, 0 = left border).
    low, high : float
        Fitted dark and bright levels (``high < low`` when the bright side is on the left).
    law : str
    pixel_pitch : float
        (m)
    chi2_red : float
        Reduced χ² of the fit (≈ 1 when the model fits to the noise).
    n_points : int
        Profile samples used.
    profile, sigma, model : ndarray
        The measured profile, its standard errors and the fitted model over the window.
    columns : ndarray
        Pixel indices of the window.
    """

    radius: float
    uncertainty: float
    radius_px: float
    uncertainty_px: float
    edge: float
    low: float
    high: float
    law: str
    pixel_pitch: float
    chi2_red: float
    n_points: int
    profile: NDArray[np.float64] = field(repr=False)
    sigma: NDArray[np.float64] = field(repr=False)
    model: NDArray[np.float64] = field(repr=False)
    columns: NDArray[np.intp] = field(repr=False)

    def __iter__(self):
        """Unpack as ``radius, uncertainty = fit``."""
        return iter((self.radius, self.uncertainty))


def _as_image(image_or_result: Any, pixel_pitch: float | None
              ) -> tuple[NDArray[np.float64], float]:
    if isinstance(image_or_result, np.ndarray):
        img = image_or_result
        if pixel_pitch is None:
            raise ValueError("pixel_pitch is required when an image array is given")
    else:
        img = np.asarray(image_or_result.upright)
        if pixel_pitch is None:
            pixel_pitch = image_or_result.scene.sensor.pixel_pitch
    pitch = positive_scalar("pixel_pitch", pixel_pitch)
    img = np.asarray(img, dtype=np.float64)
    if img.ndim == 3:
        img = img.mean(axis=2)
    if img.ndim != 2 or min(img.shape) < 4:
        raise ValueError(f"image must be (H, W) or (H, W, C) with H, W >= 4, got {img.shape}")
    if not np.isfinite(img).all():
        raise ValueError("image contains NaN or inf")
    return img, pitch


def edge_profile(image: NDArray[np.float64], *, rows: slice | None = None
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Average a vertical-edge image over rows: ``(profile, standard error)`` per column.

    ``rows`` defaults to all rows. The standard error is the row-to-row standard deviation
    over √rows, floored at a tiny fraction of the contrast (a noiseless image has none).
    """
    h = image.shape[0]
    sub = image if rows is None else image[rows]
    if sub.shape[0] < 1:
        raise ValueError(f"rows {rows} selects no rows of an image with {h} rows")
    prof = sub.mean(axis=0)
    if sub.shape[0] > 1:
        se = sub.std(axis=0, ddof=1) / np.sqrt(sub.shape[0])
    else:
        se = np.zeros_like(prof)
    contrast = float(np.ptp(prof)) or 1.0
    return prof, np.maximum(se, 1e-9 * contrast)


def fit_edge_radius(image_or_result: Any, *, pixel_pitch: float | None = None,
                    law: Law = "uniform", axis: int = 1, rows: slice | None = None,
                    window_px: float | None = None) -> EdgeFit:
    """Fit the blur radius of a straight knife edge in an image.

    Parameters
    ----------
    image_or_result : ndarray (H, W[, C]) or a render result
        An image with one straight edge along the columns' direction (a *vertical* edge;
        use ``axis=0`` for a horizontal one), or a ``MitsubaResult`` / paraxial
        ``RenderResult`` (its ``upright`` image and ``scene.sensor.pixel_pitch`` are used).
        Colour channels are averaged.
    pixel_pitch : float or None
        Pixel size on the sensor (m); taken from the result when omitted.
    law : {"uniform", "aperture", "reference"}
        Kernel shape (module docstring).
    axis : {1, 0}
        1: the profile runs along columns (vertical edge); 0: along rows.
    rows : slice or None
        Lines averaged into the profile (default: all).
    window_px : float or None
        Half-width of the fitted window around the edge (pixels); default
        ``2·R_guess + 4`` from a first 10–90 % estimate.

    Returns
    -------
    EdgeFit
        Unpacks as ``(radius, uncertainty)`` in metres on the sensor.

    Raises
    ------
    ValueError
        No edge (flat profile), bad shapes or parameters.
    """
    law_ = _check_law(law)
    img, pitch = _as_image(image_or_result, pixel_pitch)
    if axis not in (0, 1):
        raise ValueError(f"axis must be 0 or 1, got {axis!r}")
    if axis == 0:
        img = img.T
    prof, se = edge_profile(img, rows=rows)
    n_lines = img[rows].shape[0] if rows is not None else img.shape[0]
    n = prof.size
    cols = np.arange(n, dtype=np.float64) + 0.5           # pixel centres, in pixels
    lo0, hi0 = float(np.median(prof[: max(2, n // 8)])), float(np.median(prof[-max(2, n // 8):]))
    if abs(hi0 - lo0) <= 1e-12 * max(abs(hi0), abs(lo0), 1e-300):
        raise ValueError("the image shows no edge: its two sides have the same level")
    frac = (prof - lo0) / (hi0 - lo0)
    x50 = float(np.interp(0.5, *_monotone(cols, frac)))
    x10 = float(np.interp(0.1, *_monotone(cols, frac)))
    x90 = float(np.interp(0.9, *_monotone(cols, frac)))
    # For a uniform disk, 10-90 % spans ≈ 1.12 R; pixel width adds ≈ 0.8 px.
    r_guess = max(abs(x90 - x10) / 1.12 - 0.5, 0.05)
    half = float(window_px) if window_px is not None else 2.0 * r_guess + 4.0
    sel = np.abs(cols - x50) <= half
    if np.count_nonzero(sel) < 6:
        sel = np.abs(cols - x50) <= max(half, 3.5)
    xs, ys, ss = cols[sel], prof[sel], se[sel]

    def model(p: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
        x0, r, lo, hi = p
        return lo + (hi - lo) * pixel_edge_profile(x, x0, r, 1.0, law=law_)

    def resid(p: NDArray[np.float64]) -> NDArray[np.float64]:
        return model(p, xs) - ys

    p0 = np.array([x50, r_guess, lo0, hi0])
    lower = np.array([xs[0] - 1.0, 0.0, -np.inf, -np.inf])
    upper = np.array([xs[-1] + 1.0, max(4.0 * half, 2.0), np.inf, np.inf])
    p0 = np.clip(p0, lower + 1e-9, upper - 1e-9)
    best = None
    for r_start in (p0[1], 0.5 * p0[1] + 0.05, 2.0 * p0[1] + 0.2):
        start = p0.copy()
        start[1] = min(r_start, upper[1] - 1e-9)
        sol = least_squares(resid, start, bounds=(lower, upper), x_scale="jac",
                            method="trf", xtol=1e-12, ftol=1e-12, gtol=1e-12)
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    cov, chi2_red = _covariance(best.jac, best.fun, ss, noisy=n_lines > 1)
    r_px = float(best.x[1])
    u_px = float(np.sqrt(max(cov[1, 1], 0.0)))
    return EdgeFit(radius=r_px * pitch, uncertainty=u_px * pitch, radius_px=r_px,
                   uncertainty_px=u_px, edge=float(best.x[0]), low=float(best.x[2]),
                   high=float(best.x[3]), law=law_, pixel_pitch=pitch, chi2_red=chi2_red,
                   n_points=int(xs.size), profile=ys, sigma=ss, model=model(best.x, xs),
                   columns=np.flatnonzero(sel))


def _covariance(jac: NDArray[np.float64], res: NDArray[np.float64], se: NDArray[np.float64],
                *, noisy: bool) -> tuple[NDArray[np.float64], float]:
    """Covariance of the unweighted least-squares parameters, and the reduced χ².

    With independent profile errors of variance ``se²`` (measured from the row scatter),
    the estimate's covariance is the sandwich ``(JᵀJ)⁻¹ Jᵀ diag(se²) J (JᵀJ)⁻¹``. It stays
    right when the noise differs from column to column (it vanishes on the flat plateaus
    and peaks at the edge). Without a scatter estimate (one line, or a noiseless image)
    the residuals give it: ``s²·(JᵀJ)⁻¹`` with ``s² = Σr² / (m − 4)``.
    """
    m = jac.shape[0]
    jtj_inv = np.linalg.pinv(jac.T @ jac)
    # χ² with the scatter floored at a tenth of its peak: pixels at the foot of the edge,
    # hit by few samples, have a near-zero scatter that would otherwise dominate χ².
    sig = np.maximum(se, 0.1 * float(se.max()))
    chi2_red = float(np.sum((res / sig) ** 2) / max(m - 4, 1))
    if noisy:
        meat = jac.T @ (jac * (se * se)[:, None])
        cov = jtj_inv @ meat @ jtj_inv
        # residuals larger than the scatter predicts (a model misfit) widen the error bar
        cov = cov * max(chi2_red, 1.0)
    else:
        cov = jtj_inv * float(np.sum(res * res)) / max(m - 4, 1)
    return cov, chi2_red


def _monotone(x: NDArray[np.float64], frac: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(frac, x)`` made increasing in frac for :func:`numpy.interp` (noisy profiles)."""
    f = np.maximum.accumulate(np.clip(frac, -0.5, 1.5))
    f = f + np.arange(f.size) * 1e-12
    return f, x
