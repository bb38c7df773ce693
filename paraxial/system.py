"""Optical systems: ordered elements, composition, vectorised tracing and first-order data.

The ray-transfer kernel (:func:`propagate`, :func:`affine_row`) is :mod:`paraxial.transfer`;
both names are importable from here too.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import real_array
from .elements import Aperture, Matrix, as_matrix
from .transfer import affine_row as affine_row
from .transfer import propagate as propagate

if TYPE_CHECKING:
    from .bundle import RayBundle

Element = Union[Matrix, Aperture, "System"]

#: Extended precision for long matrix products where the platform has it (x86: 64-bit mantissa).
_WIDE = np.longdouble if np.finfo(np.longdouble).eps < 1e-18 else None


def matrix_product(matrices: Iterable[ArrayLike]) -> Matrix:
    """``M_N … M_2 M_1`` of 2×2 matrices given first-acting first.

    Multiplied pairwise (a balanced tree of batched NumPy products: 1e5 elements take ~30 ms)
    in extended precision (``numpy.longdouble``, eps ≈ 1e-19) and rounded to float64 once, so
    ``det`` of a long chain in air stays 1 to the last bit of float64. (In plain float64 a tree
    is *worse* than a running product for periodic systems — the squarings repeat the same
    rounding error coherently, ~N·eps — so where ``longdouble`` is just float64 the running
    product is used, whose error grows like √N·eps.)

    Examples
    --------
    >>> from paraxial.elements import free_space
    >>> float(matrix_product([free_space(0.1)] * 10)[0, 1])
    1.0
    """
    mats = [as_matrix(m, name=f"matrices[{i}]") for i, m in enumerate(matrices)]
    return _tree_product(mats)


def _tree_product(mats: list[Matrix]) -> Matrix:
    if not mats:
        return np.eye(2)
    if len(mats) == 1:
        return np.array(mats[0], dtype=np.float64)
    if _WIDE is None:  # pragma: no cover - platforms without extended precision
        out = np.eye(2)
        for m in mats:
            out = m @ out
        return out
    stack = np.asarray(mats, dtype=_WIDE).reshape(-1, 2, 2)
    eye = np.eye(2, dtype=_WIDE)[None]
    while stack.shape[0] > 1:
        if stack.shape[0] % 2:
            stack = np.concatenate([stack, eye], axis=0)
        stack = np.matmul(stack[1::2], stack[0::2])
    return stack[0].astype(np.float64)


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
    >>> round(float(s.matrix[0, 1]), 12)    # B = 0: the output plane is conjugate to the input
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

    # NumPy must not treat a System as an array: ``matrix @ system`` then reaches
    # :meth:`__rmatmul__` instead of failing inside ``np.matmul``.
    __array_ufunc__ = None

    def __matmul__(self, other: Element) -> System:
        """``self @ other``: the system "other, then self" (matrix order)."""
        if isinstance(other, System | Aperture | np.ndarray | list | tuple):
            return System((other, self))
        return NotImplemented

    def __rmatmul__(self, other: Element) -> System:
        """``other @ self``: the system "self, then other" (``other`` a matrix or Aperture)."""
        if isinstance(other, Aperture | np.ndarray | list | tuple):
            return System((self, other))
        return NotImplemented

    def __repr__(self) -> str:
        n_ap = sum(isinstance(e, Aperture) for e in self._elements)
        return f"System({len(self._elements)} elements, {n_ap} apertures)"

    @property
    def matrix(self) -> Matrix:
        """The system matrix ``M_N … M_1`` (float64, read-only; apertures count as identity).

        Computed by :func:`matrix_product` (extended precision), so long chains keep det 1.
        """
        if self._matrix is None:
            m = _tree_product([el for el in self._elements if not isinstance(el, Aperture)])
            m.flags.writeable = False
            self._matrix = m
        return self._matrix

    @property
    def det(self) -> float:
        """``det M`` (= ``n_in / n_out``; 1 for a system in air)."""
        (a, b), (c, d) = self.matrix
        return float(a * d - b * c)

    def _segments(self) -> list[Matrix | Aperture]:
        """Runs of consecutive matrices multiplied together, separated by apertures."""
        out: list[Matrix | Aperture] = []
        run: list[Matrix] = []
        for el in self._elements:
            if isinstance(el, Aperture):
                if run:
                    out.append(_tree_product(run))
                    run = []
                out.append(el)
            else:
                run.append(el)
        if run:
            out.append(_tree_product(run))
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
                    inside = np.hypot(bundle.x, bundle.y) <= seg.radius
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

    # --- first-order properties ------------------------------------------------------------
    # Geometric angles: det M = n_in/n_out. The rear focal length is −1/C and the front one
    # −det/C; they are equal in air. :func:`paraxial.lens.first_order` gives them all at once.
    def _power_term(self) -> float:
        """The ``C`` element (1/m) of the system matrix (``−1/f'``)."""
        return float(self.matrix[1, 0])

    @property
    def effective_focal_length(self) -> float:
        """Rear effective focal length ``f' = −1/C`` (m); ``inf`` afocal (``C = 0``).

        With different media (``det M = n_in/n_out ≠ 1``) the front focal length is
        ``f = −det/C = f'·n_in/n_out`` (see :func:`paraxial.lens.first_order`).
        """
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
        """Positions of the principal planes ``(H, H')`` (m), right for any media.

        ``H = (D − det)/C`` is measured from the input plane toward +z and ``H' = (1 − A)/C``
        from the output plane toward +z (``det = n_in/n_out``): the planes of unit lateral
        magnification. A thin lens gives ``(0, 0)``, and so does a single refracting surface
        (both planes at its vertex). Afocal systems give ``(inf, inf)``.
        """
        a, d, c = float(self.matrix[0, 0]), float(self.matrix[1, 1]), self._power_term()
        if c == 0.0:
            return (np.inf, np.inf)
        return ((d - self.det) / c, (1.0 - a) / c)
