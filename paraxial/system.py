"""Optical systems: ordered elements, composition, vectorised tracing and first-order data."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import real_array
from .elements import Aperture, Matrix, as_matrix

if TYPE_CHECKING:
    from .bundle import RayBundle

Element = Union[Matrix, Aperture, "System"]


def propagate(
    M: ArrayLike, y: ArrayLike, theta: ArrayLike, *, check_finite: bool = True
) -> tuple[NDArray[np.floating], NDArray[np.floating]]:
    """Apply a ray-transfer matrix to any number of rays in one vectorised step (Eq. 4).

    ``y_out = A·y + B·θ`` and ``θ_out = C·y + D·θ``.

    Parameters
    ----------
    M : array_like, shape (2, 2)
        Ray-transfer matrix (float64; m and rad).
    y, theta : array_like, same shape, e.g. (N,) or (1, N)
        Ray heights (m) and angles (rad). ``float32`` inputs stay ``float32`` (the matrix
        coefficients are rounded to float32; no float64 copy of the rays is made); other
        dtypes are computed in ``float64``.
    check_finite : bool
        Refuse NaN/inf rays with a ``ValueError`` (one extra pass over the data).

    Returns
    -------
    y_out, theta_out : ndarray
        New arrays of the input shape and dtype.

    Examples
    --------
    >>> from paraxial.elements import thin_lens
    >>> propagate(thin_lens(0.1), [0.01, 0.02], [0.0, 0.0])[1]
    array([-0.1, -0.2])
    """
    a, b, c, d = (float(v) for v in as_matrix(M).ravel())
    if check_finite:
        y = real_array("y", y)
        theta = real_array("theta", theta)
    else:
        y, theta = np.asarray(y), np.asarray(theta)
    if y.shape != theta.shape:
        raise ValueError(f"y and theta must have the same shape, got {y.shape} and {theta.shape}")
    dtype = np.float32 if (y.dtype == np.float32 and theta.dtype == np.float32) else np.float64
    y = y.astype(dtype, copy=False)
    theta = theta.astype(dtype, copy=False)
    return _affine(a, y, b, theta, dtype), _affine(c, y, d, theta, dtype)


def _affine(p: float, u: NDArray, q: float, v: NDArray, dtype: type) -> NDArray:
    """``p·u + q·v`` with at most one temporary, skipping zero and unit coefficients."""
    out = np.empty(u.shape, dtype=dtype)
    if p == 0.0:
        out[...] = 0.0
    elif p == 1.0:
        out[...] = u
    else:
        np.multiply(u, dtype(p), out=out)
    if q == 1.0:
        out += v
    elif q != 0.0:
        out += dtype(q) * v
    return out


@dataclass(frozen=True)
class MeridionalTrace:
    """Result of :meth:`System.trace` on ``(y, θ)`` arrays.

    Attributes
    ----------
    y, theta : ndarray
        Surviving rays at the output plane (m, rad).
    kept : ndarray of int
        Indices of the surviving rays in the input.
    clipped : tuple of int
        Number of rays each aperture removed, in the order the apertures act.
    """

    y: NDArray[np.floating]
    theta: NDArray[np.floating]
    kept: NDArray[np.intp]
    clipped: tuple[int, ...]

    @property
    def n_clipped(self) -> int:
        """Total number of rays removed by apertures."""
        return int(sum(self.clipped))


@dataclass(frozen=True)
class BundleTrace:
    """Result of :meth:`System.trace` on a :class:`~paraxial.bundle.RayBundle`."""

    rays: RayBundle
    kept: NDArray[np.intp]
    clipped: tuple[int, ...]

    @property
    def n_clipped(self) -> int:
        """Total number of rays removed by apertures."""
        return int(sum(self.clipped))


class System:
    """An ordered sequence of elements; the first element acts first.

    Elements are 2×2 matrices (see :mod:`paraxial.elements`), :class:`Aperture` stops or
    other systems (flattened). ``b @ a`` is the system "a, then b", matching matrix order.

    Examples
    --------
    >>> from paraxial.elements import free_space, thin_lens
    >>> s = System([free_space(0.3), thin_lens(0.1), free_space(0.15)])
    >>> round(s.matrix[0, 1], 12)    # B = 0: the output plane is conjugate to the input
    0.0
    >>> round(s.effective_focal_length, 12)
    0.1
    """

    def __init__(self, elements: Iterable[Element] = ()) -> None:
        flat: list[Matrix | Aperture] = []
        for i, el in enumerate(elements):
            if isinstance(el, System):
                flat.extend(el.elements)
            elif isinstance(el, Aperture):
                flat.append(el)
            else:
                m = as_matrix(el, name=f"elements[{i}]").copy()
                m.flags.writeable = False
                flat.append(m)
        self._elements: tuple[Matrix | Aperture, ...] = tuple(flat)
        self._matrix: Matrix | None = None

    @property
    def elements(self) -> tuple[Matrix | Aperture, ...]:
        """The flattened elements, first-acting first."""
        return self._elements

    def __len__(self) -> int:
        return len(self._elements)

    def __iter__(self) -> Iterator[Matrix | Aperture]:
        return iter(self._elements)

    def __matmul__(self, other: System) -> System:
        if not isinstance(other, System):
            return NotImplemented
        return System((*other.elements, *self.elements))

    def __repr__(self) -> str:
        n_ap = sum(isinstance(e, Aperture) for e in self._elements)
        return f"System({len(self._elements)} elements, {n_ap} apertures)"

    @property
    def matrix(self) -> Matrix:
        """The system matrix ``M_N … M_1`` (float64, read-only; apertures count as identity)."""
        if self._matrix is None:
            m = np.eye(2)
            for el in self._elements:
                if not isinstance(el, Aperture):
                    m = el @ m
            m.flags.writeable = False
            self._matrix = m
        return self._matrix

    def _segments(self) -> list[Matrix | Aperture]:
        """Runs of consecutive matrices multiplied together, separated by apertures."""
        out: list[Matrix | Aperture] = []
        run: Matrix | None = None
        for el in self._elements:
            if isinstance(el, Aperture):
                if run is not None:
                    out.append(run)
                    run = None
                out.append(el)
            else:
                run = el if run is None else el @ run
        if run is not None:
            out.append(run)
        return out

    def trace(self, rays: RayBundle | tuple[ArrayLike, ArrayLike]) -> BundleTrace | MeridionalTrace:
        """Trace rays through every element in turn, dropping those outside any aperture.

        Parameters
        ----------
        rays : RayBundle or (y, theta)
            A :class:`~paraxial.bundle.RayBundle` (both transverse axes, circular stops) or a
            pair of 1-D arrays for a meridional trace (``|y| <= D/2`` stops).

        Returns
        -------
        BundleTrace or MeridionalTrace
            Surviving rays, their input indices and the count each aperture removed.
        """
        from .bundle import RayBundle

        if isinstance(rays, RayBundle):
            bundle = rays
            kept = np.arange(len(bundle))
            clipped: list[int] = []
            for seg in self._segments():
                if isinstance(seg, Aperture):
                    r2 = bundle.x.astype(np.float64) ** 2 + bundle.y.astype(np.float64) ** 2
                    inside = r2 <= seg.radius**2
                    clipped.append(int(inside.size - np.count_nonzero(inside)))
                    if clipped[-1]:
                        bundle, kept = bundle[inside], kept[inside]
                else:
                    bundle = bundle.propagate(seg)
            return BundleTrace(rays=bundle, kept=kept, clipped=tuple(clipped))

        y, theta = rays
        y = real_array("y", y)
        theta = real_array("theta", theta)
        if y.ndim != 1 or y.shape != theta.shape:
            raise ValueError(
                f"y and theta must be 1-D of equal length, got {y.shape} and {theta.shape}"
            )
        kept = np.arange(y.size)
        clipped = []
        for seg in self._segments():
            if isinstance(seg, Aperture):
                inside = np.abs(y) <= seg.radius
                clipped.append(int(inside.size - np.count_nonzero(inside)))
                if clipped[-1]:
                    y, theta, kept = y[inside], theta[inside], kept[inside]
            else:
                y, theta = propagate(seg, y, theta, check_finite=False)
        return MeridionalTrace(y=y, theta=theta, kept=kept, clipped=tuple(clipped))

    # --- first-order properties (system in air: n_in = n_out) -------------------------------
    def _power_term(self) -> float:
        c = float(self.matrix[1, 0])
        return c

    @property
    def effective_focal_length(self) -> float:
        """Effective focal length ``-1/C`` (m); ``inf`` for an afocal system (``C = 0``)."""
        c = self._power_term()
        return np.inf if c == 0.0 else -1.0 / c

    @property
    def back_focal_distance(self) -> float:
        """Distance from the output plane to the back focal point, ``-A/C`` (m)."""
        a, c = float(self.matrix[0, 0]), self._power_term()
        return np.inf if c == 0.0 else -a / c

    @property
    def front_focal_distance(self) -> float:
        """Distance from the front focal point to the input plane, ``-D/C`` (m; > 0 in front)."""
        d, c = float(self.matrix[1, 1]), self._power_term()
        return np.inf if c == 0.0 else -d / c

    @property
    def principal_planes(self) -> tuple[float, float]:
        """Positions of the principal planes ``(H, H')`` (m).

        ``H`` is measured from the input plane toward +z, ``H'`` from the output plane toward
        +z; a thin lens gives ``(0, 0)``. ``(nan, nan)`` never occurs: afocal systems give
        ``(inf, inf)``.
        """
        a, d, c = float(self.matrix[0, 0]), float(self.matrix[1, 1]), self._power_term()
        if c == 0.0:
            return (np.inf, np.inf)
        return ((d - 1.0) / c, (1.0 - a) / c)
