"""Checks of a light field's fields: which variables a file's layout reads, and the values.

A file holds one layout: ``ray_x``, ``ray_y``, ``ray_theta_x``, ``ray_theta_y`` (+ optional
``ray_color``), or a 4×N ``rays`` matrix. One holding both is refused (:func:`_wanted`):
nothing in it says which is the light field. Colour weights are linear RGB radiance, so a
negative one is refused (:func:`check_color_weights`), and the refusal of NaN/inf rays names
the field and value of the first one (:func:`first_non_finite`). The in-memory reader
(:mod:`paraxial.lightfield.io`) and the streamed one (:mod:`paraxial.lightfield.stream`)
share these checks and their messages.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .file_checks import LightFieldFileError, shown

COURSE_NAMES = ("ray_x", "ray_y", "ray_theta_x", "ray_theta_y")
COLOR_NAME = "ray_color"
RAYS_NAME = "rays"


def _wanted(names: Any, p: Path | str) -> list[str]:
    """The ray variables among a file's ``names``, in reading order.

    Raises
    ------
    LightFieldFileError
        The file holds both ``ray_*`` fields (``ray_color`` alone included) and a ``rays``
        matrix: two layouts, and nothing to tell which one is the light field.
    """
    names = set(names)
    course = [n for n in (*COURSE_NAMES, COLOR_NAME) if n in names]
    if RAYS_NAME in names and course:
        raise LightFieldFileError(
            f"{shown(p)}: holds both {', '.join(course)} and a 4×N '{RAYS_NAME}' matrix; "
            f"raycheck will not guess which layout is the light field: save the file again "
            f"with only one of them")
    return [*course, RAYS_NAME] if RAYS_NAME in names else course


def negative_colors(color: NDArray[np.floating] | Sequence[NDArray[np.floating]]
                    ) -> tuple[int, tuple[int, int, float] | None]:
    """Count the negative values of a ``(3, N)`` colour array, or of its three channels
    (NaN is not counted).

    Returns
    -------
    (int, (ray, channel, value) or None)
        How many values are below zero, and the first of them in ray order (the ray's
        index in ``color``, the channel 0-2 and the value), or ``None`` when there is none.
    """
    n_neg, first = 0, None
    for k in range(len(color)):  # one channel at a time: N bools, not 3N
        neg = color[k] < 0
        count = int(np.count_nonzero(neg))
        if count:
            ray = int(np.argmax(neg))
            if first is None or ray < first[0]:
                first = (ray, k, float(color[k][ray]))
            n_neg += count
    return n_neg, first


def _negative_color_error(p: Path | str, n_neg: int, first: tuple[int, int, float],
                         where: str = "") -> LightFieldFileError:
    """The one-line refusal of ``n_neg`` negative ``ray_color`` values (:func:`negative_colors`;
    ``where`` adds to the first one's place, e.g. its chunk)."""
    ray, k, value = first
    return LightFieldFileError(
        f"{shown(p)}: {COLOR_NAME} has {n_neg} negative value(s) (first at ray {ray}, "
        f"{'RGB'[k]} channel{where}: {value!r}); colour weights are linear RGB radiance, "
        f"which cannot be negative: clip them to 0 or fix the file")


def check_color_weights(color: NDArray[np.floating], p: Path | str) -> None:
    """Refuse a ``(3, N)`` colour array with negative values (:func:`_negative_color_error`)."""
    n_neg, first = negative_colors(color)
    if first is not None:
        raise _negative_color_error(p, n_neg, first)


def _labels(layout: str) -> tuple[str, ...]:
    """Names of x, y, θx, θy in the file: ``ray_*`` or the rows of the 4×N ``rays``."""
    if layout == "rays":
        return tuple(f"{RAYS_NAME}[{k}]" for k in (0, 2, 1, 3))
    return COURSE_NAMES


def first_non_finite(named: Sequence[tuple[str, NDArray[np.floating]]], i: int) -> str:
    """``"field = value"`` of the first of ``named`` (label, array) whose value at ``i`` is
    NaN or infinite ("" if none is)."""
    for label, a in named:
        v = float(a[i])
        if not np.isfinite(v):
            return f"{label} = {v!r}"
    return ""


def _non_finite_error(p: Path | str, n_bad: int, n: int, first: int, value: str
                     ) -> LightFieldFileError:
    """The one-line refusal of ``n_bad`` of ``n`` rays with NaN/inf values, the first at ray
    ``first`` (``value``: its field and value, :func:`first_non_finite`)."""
    return LightFieldFileError(
        f"{shown(p)}: {n_bad} of {n} rays have NaN/inf coordinates or colour (first at ray "
        f"{first}{': ' + value if value else ''}); load(..., invalid='drop') or raycheck "
        f"lightfield --drop-invalid discards them")
