"""The small array namespace the exact ray trace is written against: NumPy or Dr.Jit.

:mod:`paraxial.lens.trace` uses only arithmetic operators, comparisons, ``&`` / ``|`` on
masks and the functions below, so the same code runs on NumPy arrays (the engine, the
tests, the cross-check's direct trace) and on Dr.Jit arrays (the Mitsuba real-lens camera,
:mod:`mitsuba_scenes.real_lens`, whose rays are ``mi.Float`` of the active variant — Dr.Jit
JIT arrays under ``llvm_ad_rgb``, plain Python floats under ``scalar_rgb``).

Rules the trace keeps so that both behave the same:

* no ``~`` on masks (on a Python ``bool`` it is ``-2``): :meth:`ArrayNamespace.logical_not`;
* no branches on array values: :meth:`ArrayNamespace.where` selects elementwise;
* no square root of a negative number and no division by zero: arguments are guarded
  first, so NumPy raises no ``RuntimeWarning`` and no NaN reaches a valid ray.

:data:`NUMPY` is the NumPy implementation; :func:`drjit_namespace` builds the Dr.Jit one and
imports ``drjit`` only when called (``paraxial`` never imports Dr.Jit or Mitsuba at import
time).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class ArrayNamespace:
    """Elementwise functions of one array library.

    Attributes
    ----------
    name : str
        ``"numpy"`` or ``"drjit"``.
    sqrt, abs : callable
        Elementwise square root and absolute value.
    where : callable
        ``where(mask, a, b)``: ``a`` where ``mask`` holds, else ``b``.
    maximum, minimum : callable
        Elementwise maximum / minimum of two arrays (or an array and a number).
    logical_not : callable
        Elementwise negation of a mask.
    full_like : callable
        ``full_like(a, value)``: an array shaped like ``a`` filled with ``value``.
    mask_like : callable
        ``mask_like(a, value)``: a boolean mask shaped like ``a`` filled with ``value``.
    """

    name: str
    sqrt: Callable[[Any], Any]
    abs: Callable[[Any], Any]
    where: Callable[[Any, Any, Any], Any]
    maximum: Callable[[Any, Any], Any]
    minimum: Callable[[Any, Any], Any]
    logical_not: Callable[[Any], Any]
    full_like: Callable[[Any, float], Any]
    mask_like: Callable[[Any, bool], Any]


def _np_full_like(a: Any, value: float) -> np.ndarray:
    return np.full(np.shape(a), value, dtype=np.result_type(a, np.float32))


NUMPY = ArrayNamespace(
    name="numpy", sqrt=np.sqrt, abs=np.abs, where=np.where, maximum=np.maximum,
    minimum=np.minimum, logical_not=np.logical_not, full_like=_np_full_like,
    mask_like=lambda a, value: np.full(np.shape(a), bool(value)))


def drjit_namespace() -> ArrayNamespace:
    """The Dr.Jit implementation (imports ``drjit`` now).

    Works on Dr.Jit arrays of any backend and on the Python scalars of Mitsuba's
    ``scalar_*`` variants (``dr.select`` and ``dr.sqrt`` accept both).
    """
    import drjit as dr

    def full_like(a: Any, value: float) -> Any:
        return a * 0.0 + value

    def mask_like(a: Any, value: bool) -> Any:
        return (a * 0.0 == 0.0) if value else (a * 0.0 != 0.0)

    def logical_not(m: Any) -> Any:
        return m ^ True

    return ArrayNamespace(name="drjit", sqrt=dr.sqrt, abs=dr.abs, where=dr.select,
                          maximum=dr.maximum, minimum=dr.minimum, logical_not=logical_not,
                          full_like=full_like, mask_like=mask_like)
