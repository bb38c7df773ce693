"""The orientation glyph (:func:`glyph_f`): a block letter "F"."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from .canvas import Canvas, check_texels, copy_of_cached


@lru_cache(maxsize=8)
def _glyph_f(n: int) -> NDArray[np.float32]:
    cv = Canvas(n, 1.0)
    white = (1.0, 1.0, 1.0)
    # one polygon (no seams): stem on the left, long top arm, shorter middle arm
    cv.polygon([(0.22, 0.10), (0.40, 0.10), (0.40, 0.44), (0.66, 0.44), (0.66, 0.58),
                (0.40, 0.58), (0.40, 0.74), (0.82, 0.74), (0.82, 0.90), (0.22, 0.90)], white)
    return cv.rgba()


def glyph_f(n: int = 64) -> NDArray[np.float32]:
    """A white block letter "F" on a transparent square, for orientation tests.

    The stem is on the left, the long arm at the top, a shorter arm in the middle: the glyph
    differs from its left–right mirror, its up–down mirror and its 180° turn.

    Parameters
    ----------
    n : int
        Texels across (>= 16); the picture is square.

    Returns
    -------
    ndarray, shape (n, n, 4), float32
        White (RGB = 1) with alpha 1 on the letter, 0 elsewhere (antialiased edges).
    """
    return copy_of_cached(_glyph_f(check_texels("n", n)))


__all__ = ["glyph_f"]
