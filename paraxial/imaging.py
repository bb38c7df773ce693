"""Thin-lens conjugates: image distance, magnification, classification and the special rays.

Sign conventions (see DESIGN.md): the object distance ``z1 > 0`` lies in front of the lens,
``z1 < 0`` is a virtual object; the image distance ``z2 > 0`` is a real image behind the
lens, ``z2 < 0`` a virtual one in front of it. ``m = y2 / y1``; ``m < 0`` is inverted.

Singular case, handled on purpose: for ``z1 == f`` exactly the rays leave the lens
parallel and the image is at infinity. :func:`image_distance` then returns ``+inf`` and
:func:`magnification` ``-inf`` — the limits from the real side (``z1 → f⁺``), which are the
values a camera focusing toward infinity approaches. From ``z1 → f⁻`` the values run to
``-inf`` / ``+inf`` (virtual, upright). No ``RuntimeWarning`` is raised anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import finite_scalar, real_array
from .elements import Matrix, free_space, thin_lens

FloatOrArray = float | NDArray[np.float64]


def _inputs(z1: ArrayLike, f: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate and broadcast ``z1`` (finite) and ``f`` (non-zero, ``±inf`` allowed)."""
    z1a = np.asarray(real_array("z1", z1), dtype=np.float64)
    fa = np.asarray(real_array("f", f, allow_inf=True), dtype=np.float64)
    if (fa == 0.0).any():
        raise ValueError("f must be non-zero (use ±inf for a flat window), got 0.0")
    try:
        z1b, fb = np.broadcast_arrays(z1a, fa)
    except ValueError:
        raise ValueError(
            f"z1 and f must broadcast together, got shapes {z1a.shape} and {fa.shape}"
        ) from None
    return z1b, fb


def _out(x: NDArray[np.float64]) -> FloatOrArray:
    return float(x) if x.ndim == 0 else x


def image_distance(z1: ArrayLike, f: ArrayLike) -> FloatOrArray:
    """Image distance ``z2`` (m) from the thin-lens equation ``1/z1 + 1/z2 = 1/f`` (Eq. 13).

    Computed as ``z2 = f·z1 / (z1 − f)``: one rounding in the subtraction of the two exact
    inputs, so the relative error is a few ulp for every ``z1`` (exact ``z2 = 0`` at
    ``z1 = 0``), even next to the pole. ``z1 == f`` gives ``+inf`` (see the module notes);
    ``f = ±inf`` (a flat window) gives ``z2 = -z1``. Results beyond the float range are ``±inf``.

    Parameters
    ----------
    z1 : float or array_like
        Object distance(s) (m), finite; ``z1 < 0`` is a virtual object.
    f : float or array_like
        Focal length(s) (m), non-zero; ``±inf`` allowed. Broadcasts against ``z1``.

    Returns
    -------
    float or ndarray
        ``z2`` (m), a float for scalar inputs, else an array of the broadcast shape.

    Examples
    --------
    >>> image_distance(0.25, 0.1)
    0.16666666666666669
    >>> image_distance(0.1, 0.1)
    inf
    """
    z1a, fa = _inputs(z1, f)
    flat = np.isinf(fa)
    f_safe = np.where(flat, 1.0, fa)
    denom = z1a - f_safe
    at_focus = (denom == 0.0) & ~flat
    with np.errstate(over="ignore"):
        z2 = f_safe * z1a / np.where(at_focus, 1.0, denom)
    z2 = np.where(at_focus, np.inf, z2)
    z2 = np.where(flat, -z1a, z2)
    return _out(z2)


def magnification(z1: ArrayLike, f: ArrayLike) -> FloatOrArray:
    """Lateral magnification ``m = −z2/z1 = f / (f − z1)`` (Eq. 15).

    The second form is exact at ``z1 = 0`` (``m = 1``) and accurate to a few ulp everywhere.
    ``z1 == f`` gives ``-inf`` (see the module notes); ``f = ±inf`` gives ``m = 1``.
    Scalars or broadcasting arrays, as :func:`image_distance`.

    Examples
    --------
    >>> magnification(0.25, 0.1)
    -0.6666666666666667
    """
    z1a, fa = _inputs(z1, f)
    flat = np.isinf(fa)
    f_safe = np.where(flat, 1.0, fa)
    denom = f_safe - z1a
    at_focus = (denom == 0.0) & ~flat
    with np.errstate(over="ignore"):
        m = f_safe / np.where(at_focus, 1.0, denom)
    m = np.where(at_focus, -np.inf, m)
    m = np.where(flat, 1.0, m)
    return _out(m)


def is_real(z2: ArrayLike) -> bool | NDArray[np.bool_]:
    """A real image lies behind the lens: ``z2 > 0`` (``+inf`` counts as real)."""
    z2a = np.asarray(real_array("z2", z2, allow_inf=True))
    out = z2a > 0
    return bool(out) if out.ndim == 0 else out


def is_upright(m: ArrayLike) -> bool | NDArray[np.bool_]:
    """An upright image has ``m > 0``."""
    ma = np.asarray(real_array("m", m, allow_inf=True))
    out = ma > 0
    return bool(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class ImagingSolution:
    """Conjugate solution for one object distance, solved from the ray-transfer matrices.

    Attributes
    ----------
    z1, f, z2 : float
        Object distance, focal length and image distance (m).
    m : float
        Lateral magnification ``y2 / y1``.
    matrix : ndarray (2, 2)
        ``M = M_z2 · M_f · M_z1`` (B = 0 when ``z2`` is finite). For an image at infinity it
        is ``M_f · M_z1`` (the last propagation is undefined).
    real, upright : bool
        Classification of the image.
    """

    z1: float
    f: float
    z2: float
    m: float
    matrix: Matrix
    real: bool
    upright: bool

    @property
    def kind(self) -> str:
        """``"real, inverted"``, ``"virtual, upright"``, etc."""
        return f"{'real' if self.real else 'virtual'}, {'upright' if self.upright else 'inverted'}"


def solve_image_plane(front: ArrayLike) -> tuple[float, float]:
    """Distance ``z`` after a system with matrix ``front`` at which ``B`` vanishes, and ``m`` there.

    ``free_space(z) @ front`` has ``B + z·D``; the image plane is ``z = -B/D`` and the
    magnification is the ``A + z·C`` entry (``= 1/D`` in air). ``D = 0`` means the output is
    collimated and the image is at infinity: returns ``(+inf, -inf)``, the real-side limit, the
    same convention as :func:`image_distance` and :func:`magnification`.
    """
    (a, b), (c, d) = np.asarray(front, dtype=np.float64)
    if d == 0.0:
        return (np.inf, -np.inf)
    z = -b / d
    return (z, a + z * c)


def imaging_system(z1: float, f: float) -> ImagingSolution:
    """Solve the thin-lens imaging problem from the matrices rather than from Eq. 13.

    Builds ``M_f · M_z1``, finds ``z2`` where the ``B`` element of ``M_z2 · M_f · M_z1``
    vanishes (:func:`solve_image_plane`) and reads the magnification from its ``A`` element.

    Examples
    --------
    >>> s = imaging_system(0.045, 0.1)
    >>> s.kind, round(s.z2, 6), round(s.m, 6)
    ('virtual, upright', -0.081818, 1.818182)
    """
    z1 = finite_scalar("z1", z1)
    f = finite_scalar("f", f, allow_inf=True)
    front = thin_lens(f) @ free_space(z1)
    z2, m = solve_image_plane(front)
    total = front if np.isinf(z2) else free_space(z2) @ front
    return ImagingSolution(z1=z1, f=f, z2=float(z2), m=float(m), matrix=total,
                           real=bool(z2 > 0), upright=bool(m > 0))
