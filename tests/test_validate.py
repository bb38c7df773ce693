"""Input-check helpers and the seed-to-Generator rule."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from paraxial._random import as_generator
from paraxial._validate import finite_scalar, positive_int, positive_scalar, real_array


def test_finite_scalar():
    assert finite_scalar("a", np.float32(0.5)) == 0.5
    assert finite_scalar("a", np.array(2.0)) == 2.0
    assert finite_scalar("a", Fraction(1, 4)) == 0.25
    assert finite_scalar("a", np.inf, allow_inf=True) == np.inf
    with pytest.raises(ValueError, match="a must be finite"):
        finite_scalar("a", np.inf)
    with pytest.raises(ValueError, match="a must be finite"):
        finite_scalar("a", np.nan, allow_inf=True)
    for bad in (True, "1", None, [1.0], 1 + 2j):
        with pytest.raises(TypeError, match="a must be a real number"):
            finite_scalar("a", bad)


def test_positive_helpers():
    assert positive_scalar("w", 3) == 3.0
    with pytest.raises(ValueError, match="w must be > 0"):
        positive_scalar("w", 0.0)
    assert positive_int("n", np.int64(4)) == 4
    with pytest.raises(ValueError, match="n must be >= 1"):
        positive_int("n", 0)
    with pytest.raises(TypeError, match="n must be an integer"):
        positive_int("n", 2.0)


def test_real_array():
    assert real_array("v", np.zeros(3, np.float32)).dtype == np.float32
    assert real_array("v", [1, 2]).dtype == np.float64
    assert real_array("v", np.zeros(2, np.float16)).dtype == np.float64
    assert real_array("v", [np.inf], allow_inf=True)[0] == np.inf
    with pytest.raises(ValueError, match=r"v has 2 non-finite value\(s\) \(first at index \(1,"):
        real_array("v", [0.0, np.nan, np.inf])
    with pytest.raises(ValueError, match="NaN"):
        real_array("v", [np.inf, np.nan], allow_inf=True)
    with pytest.raises(TypeError, match="v must be a real numeric array"):
        real_array("v", [True, False])
    with pytest.raises(TypeError):
        real_array("v", [1j])


def test_as_generator():
    g = np.random.default_rng(1)
    assert as_generator(g) is g
    for seed in (5, np.int64(5), np.uint32(5)):
        assert as_generator(seed).integers(1 << 30) == np.random.default_rng(5).integers(1 << 30)
    assert isinstance(as_generator(None), np.random.Generator)
    assert isinstance(as_generator(np.random.SeedSequence(3)), np.random.Generator)
    with pytest.raises(TypeError, match="rng"):
        as_generator(True)
    with pytest.raises(TypeError, match="rng"):
        as_generator("seed")
    with pytest.raises(ValueError, match="rng"):
        as_generator(-1)
