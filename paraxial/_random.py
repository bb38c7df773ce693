"""One way to turn a seed or a Generator into a ``numpy.random.Generator``."""

from __future__ import annotations

import numbers

import numpy as np

RandomLike = np.random.Generator | int | np.random.SeedSequence | None


def as_generator(rng: RandomLike) -> np.random.Generator:
    """Return a Generator: pass one through, or seed a new PCG64 from an int/SeedSequence.

    ``None`` gives fresh OS entropy (not reproducible); pass an int (Python or NumPy integer,
    >= 0) for reproducible runs. ``bool`` and negative seeds are refused.

    Examples
    --------
    >>> as_generator(7).integers(100) == as_generator(7).integers(100)
    np.True_
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, bool):
        raise TypeError(f"rng must be a numpy.random.Generator, an int seed or None, got {rng!r}")
    if isinstance(rng, numbers.Integral):
        if int(rng) < 0:
            raise ValueError(f"rng seed must be >= 0, got {int(rng)!r}")
        return np.random.default_rng(int(rng))
    if rng is None or isinstance(rng, np.random.SeedSequence):
        return np.random.default_rng(rng)
    raise TypeError(f"rng must be a numpy.random.Generator, an int seed or None, got {rng!r}")
