"""One way to turn a seed or a Generator into a ``numpy.random.Generator``."""

from __future__ import annotations

import numpy as np

RandomLike = np.random.Generator | int | np.random.SeedSequence | None


def as_generator(rng: RandomLike) -> np.random.Generator:
    """Return a Generator: pass one through, or seed a new PCG64 from an int/SeedSequence.

    ``None`` gives fresh OS entropy (not reproducible); pass an int for reproducible runs.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or isinstance(rng, int | np.random.SeedSequence):
        return np.random.default_rng(rng)
    raise TypeError(f"rng must be a numpy.random.Generator, an int seed or None, got {rng!r}")
