"""The one seeding rule: child seeds derived from a base seed and a label.

Every part, study and renderer that needs several independent random streams from one
``--seed`` takes them from :func:`child_seeds`; ``docs/design.md`` (section "Seeds") states
the rule and why it is this one.
"""

from __future__ import annotations

import numbers

import numpy as np


def _label_key(label: str) -> tuple[int, ...]:
    """The ``spawn_key`` of a label: its UTF-8 bytes as one integer (``()`` for ``""``)."""
    if not isinstance(label, str):
        raise TypeError(f"label must be a str, got {type(label).__name__}")
    return (int.from_bytes(label.encode("utf-8"), "little"),) if label else ()


def child_seeds(seed: int, n: int, label: str = "") -> list[int]:
    """``n`` independent 32-bit seeds derived from ``seed`` for the stream named ``label``.

    The words ``0 … n-1`` of ``numpy.random.SeedSequence(seed, spawn_key=key(label))``'s
    state as ``uint32``, where ``key("") = ()`` (the root: the seeds are then
    ``SeedSequence(seed).generate_state(n, uint32)``) and a non-empty label's key is its
    UTF-8 bytes read as one little-endian integer, so distinct labels give unrelated
    streams. The first ``k`` seeds do not depend on ``n``.

    Parameters
    ----------
    seed : int
        Base seed, >= 0 (Python or NumPy integer; not bool).
    n : int
        Number of seeds, >= 0.
    label : str
        Name of the stream (``""``: the root stream of ``seed``).

    Returns
    -------
    list of int
        Each in ``[0, 2**32)``; pass one to ``numpy.random.default_rng`` or to Mitsuba.

    Examples
    --------
    >>> child_seeds(7, 3) == child_seeds(7, 5)[:3]
    True
    >>> child_seeds(7, 1, "dof") != child_seeds(7, 1, "crosscheck")
    True
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or int(seed) < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or int(n) < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    ss = np.random.SeedSequence(int(seed), spawn_key=_label_key(label))
    return [int(s) for s in ss.generate_state(int(n), np.uint32)]
