"""Normalising pictures: uint8/uint16/float, grey/RGB/RGBA -> float32 linear RGBA in [0, 1]."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def as_rgba(img: ArrayLike, name: str = "img") -> NDArray[np.float32]:
    """Return ``img`` as a C-contiguous ``(H, W, 4)`` float32 array with values in [0, 1].

    Integer images are scaled by their dtype's maximum (255 for uint8, 65535 for uint16);
    float images must already lie in [0, 1]. Grey ``(H, W)`` or ``(H, W, 1)`` is repeated
    to RGB, ``(H, W, 2)`` is grey + alpha; a missing alpha channel means fully opaque.
    Boolean images count as 0/1. Values are treated as *linear*
    radiance (no sRGB decoding), so that the paraxial and Mitsuba images compare directly.

    Raises
    ------
    ValueError
        Wrong shape, empty image, NaN/inf, or float values outside [0, 1].
    """
    arr = np.asarray(img)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3 or arr.shape[2] not in (1, 2, 3, 4):
        raise ValueError(f"{name} must be (H, W) or (H, W, C) with C in 1|2|3|4 (grey, "
                         f"grey + alpha, RGB, RGBA), got shape {np.shape(img)}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
    if arr.dtype.kind == "u":
        out = arr.astype(np.float32) / np.float32(np.iinfo(arr.dtype).max)
    elif arr.dtype.kind == "f":
        out = arr.astype(np.float32)
        if not np.isfinite(out).all():
            raise ValueError(f"{name} contains NaN or inf")
        lo, hi = float(out.min()), float(out.max())
        if lo < 0.0 or hi > 1.0:
            raise ValueError(f"{name} float values must lie in [0, 1], got range [{lo}, {hi}]")
    elif arr.dtype.kind == "b":
        out = arr.astype(np.float32)
    else:
        raise TypeError(f"{name} must be uint8, uint16 or float, got dtype {arr.dtype}")
    c = out.shape[2]
    if c == 1:
        out = np.concatenate([out, out, out, np.ones_like(out)], axis=2)
    elif c == 2:  # grey + alpha
        out = np.concatenate([out[..., :1]] * 3 + [out[..., 1:]], axis=2)
    elif c == 3:
        out = np.concatenate([out, np.ones_like(out[..., :1])], axis=2)
    return np.ascontiguousarray(out, dtype=np.float32)
