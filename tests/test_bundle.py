"""RayBundle: construction rules, selection, concatenation and two-axis propagation."""

from __future__ import annotations

import numpy as np
import pytest

from paraxial.bundle import RayBundle
from paraxial.elements import free_space, thin_lens


def make(n=5, dtype=np.float64, color=False):
    rng = np.random.default_rng(n)
    arrs = {k: rng.normal(size=n).astype(dtype) for k in ("x", "y", "theta_x", "theta_y")}
    col = rng.uniform(size=(3, n)).astype(np.float32) if color else None
    return RayBundle(color=col, **arrs)


def test_dtype_rules():
    assert make(dtype=np.float32).dtype == np.float32
    assert make(dtype=np.float64).dtype == np.float64
    b = RayBundle(x=np.zeros(2, np.float32), y=np.zeros(2), theta_x=[0, 1], theta_y=[0, 0])
    assert b.dtype == np.float64 and b.theta_x.dtype == np.float64
    assert RayBundle(x=[1, 2], y=[0, 0], theta_x=[0, 0], theta_y=[0, 0]).x.dtype == np.float64


def test_float32_arrays_are_not_copied():
    x = np.zeros(10, np.float32)
    b = RayBundle(x=x, y=x.copy(), theta_x=x.copy(), theta_y=x.copy())
    assert np.shares_memory(b.x, x)


def test_len_slicing_and_masks():
    b = make(10, color=True)
    assert len(b) == 10
    s = b[2:5]
    assert len(s) == 3 and np.array_equal(s.x, b.x[2:5]) and s.color.shape == (3, 3)
    np.testing.assert_array_equal(s.color, b.color[:, 2:5])
    m = b[b.x > 0]
    assert len(m) == int((b.x > 0).sum())
    one = b[3]
    assert len(one) == 1 and one.y[0] == b.y[3]
    idx = b[[0, 9]]
    assert idx.theta_y.tolist() == [b.theta_y[0], b.theta_y[9]]


def test_concatenate():
    a, b = make(3, color=True), make(4, color=True)
    c = RayBundle.concatenate([a, b])
    assert len(c) == 7
    np.testing.assert_array_equal(c.theta_x, np.concatenate([a.theta_x, b.theta_x]))
    np.testing.assert_array_equal(c.color[:, 3:], b.color)
    assert RayBundle.concatenate([make(2), make(3)]).color is None
    with pytest.raises(ValueError, match="color"):
        RayBundle.concatenate([make(2), make(3, color=True)])
    with pytest.raises(ValueError, match="empty"):
        RayBundle.concatenate([])


def test_propagate_both_axes_independently():
    b = make(50, dtype=np.float32, color=True)
    M = free_space(0.2) @ thin_lens(0.05)
    out = b.propagate(M)
    (A, B), (C, D) = M
    x64, tx64 = b.x.astype(np.float64), b.theta_x.astype(np.float64)
    y64, ty64 = b.y.astype(np.float64), b.theta_y.astype(np.float64)
    tol = 2e-6
    np.testing.assert_allclose(out.x, A * x64 + B * tx64, rtol=tol, atol=tol)
    np.testing.assert_allclose(out.theta_x, C * x64 + D * tx64, rtol=tol, atol=tol * 20)
    np.testing.assert_allclose(out.y, A * y64 + B * ty64, rtol=tol, atol=tol)
    np.testing.assert_allclose(out.theta_y, C * y64 + D * ty64, rtol=tol, atol=tol * 20)
    assert out.dtype == np.float32 and out.color is b.color
    # free space moves positions by d·θ and leaves angles alone
    fs = b.propagate(free_space(0.1))
    np.testing.assert_array_equal(fs.theta_x, b.theta_x)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"x": [0.0, np.nan]}, "x has 1"),
        ({"theta_y": [0.0, np.inf]}, "theta_y"),
        ({"y": [0.0]}, "equal lengths"),
        ({"x": [[0.0, 1.0]]}, "1-D"),
        ({"color": np.ones((3, 3))}, "color must have shape"),
        ({"color": np.ones((2, 2))}, "color must have shape"),
        ({"color": np.array([[0.0, np.nan]] * 3)}, "color"),
    ],
)
def test_bad_inputs(kwargs, match):
    base = {"x": [0.0, 0.0], "y": [0.0, 0.0], "theta_x": [0.0, 0.0], "theta_y": [0.0, 0.0]}
    with pytest.raises(ValueError, match=match):
        RayBundle(**(base | kwargs))
    with pytest.raises(TypeError, match="x"):
        RayBundle(x=["a", "b"], y=[0, 0], theta_x=[0, 0], theta_y=[0, 0])
