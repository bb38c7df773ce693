"""Input checks that fail early with a message naming the parameter and its value."""

from __future__ import annotations

import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray


def finite_scalar(name: str, value: object, *, allow_inf: bool = False) -> float:
    """Return ``value`` as a Python float, or raise ``ValueError`` naming ``name``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        A real number (NumPy scalars and 0-d arrays are accepted).
    allow_inf : bool
        Accept ``±inf`` (never NaN).
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    out = float(value)
    if np.isnan(out) or (np.isinf(out) and not allow_inf):
        raise ValueError(f"{name} must be finite, got {out!r}")
    return out


def positive_scalar(name: str, value: object, *, allow_inf: bool = False) -> float:
    """Like :func:`finite_scalar` but also require ``value > 0``."""
    out = finite_scalar(name, value, allow_inf=allow_inf)
    if not out > 0:
        raise ValueError(f"{name} must be > 0, got {out!r}")
    return out


def positive_int(name: str, value: object) -> int:
    """Return ``value`` as an ``int >= 1`` or raise naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if int(value) < 1:
        raise ValueError(f"{name} must be >= 1, got {int(value)!r}")
    return int(value)


def real_array(name: str, value: ArrayLike, *, allow_inf: bool = False) -> NDArray[np.floating]:
    """Return ``value`` as a floating array (float32 kept, others -> float64), all finite.

    Raises ``ValueError`` naming ``name`` with the number and first index of bad entries.
    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":  # bool, complex, str, object
        raise TypeError(f"{name} must be a real numeric array, got dtype {arr.dtype}")
    if arr.dtype != np.float32:
        arr = arr.astype(np.float64, copy=False)
    bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
    if bad.any():
        n_bad = int(np.count_nonzero(bad))
        first = (tuple(int(i) for i in np.unravel_index(int(np.argmax(bad)), arr.shape))
                 if arr.ndim else ())
        kind = "NaN" if allow_inf else "non-finite"
        raise ValueError(
            f"{name} has {n_bad} {kind} value(s) (first at index {first}: {float(arr[first])!r})"
        )
    return arr
