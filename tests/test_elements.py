"""Single elements against paraxial optics textbook results (lensmaker, refraction, mirrors)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paraxial.elements import (
    Aperture,
    as_matrix,
    free_space,
    interface,
    mirror,
    thick_lens,
    thin_lens,
)
from paraxial.system import System, propagate

lengths = st.floats(-10.0, 10.0)
focal = st.one_of(st.floats(1e-3, 1e3), st.floats(-1e3, -1e-3))
index = st.floats(1.0, 2.5)
radius = st.one_of(st.floats(1e-3, 10.0), st.floats(-10.0, -1e-3))


def det(m):
    return m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]


def test_entries_and_read_only():
    assert free_space(0.3).tolist() == [[1.0, 0.3], [0.0, 1.0]]
    assert thin_lens(0.25).tolist() == [[1.0, 0.0], [-4.0, 1.0]]
    for m in (free_space(1.0), thin_lens(1.0), interface(1, 1.5, 0.1), mirror(0.2),
              thick_lens(1.5, 0.1, -0.1, 0.01)):
        assert m.dtype == np.float64 and m.shape == (2, 2)
        with pytest.raises(ValueError):
            m[0, 0] = 2.0


def test_flat_window_and_flat_mirror_are_identity():
    for m in (thin_lens(np.inf), thin_lens(-np.inf), mirror(np.inf), interface(1.3, 1.3)):
        assert np.array_equal(m, np.eye(2))


def test_thin_lens_focuses_parallel_rays_at_f():
    y = np.linspace(-0.01, 0.01, 11)
    for f in (0.05, 0.1, 2.0):
        y_out, _ = propagate(free_space(f) @ thin_lens(f), y, np.zeros_like(y))
        np.testing.assert_allclose(y_out, 0.0, atol=1e-17)
    # a diverging lens: rays appear to come from the front focal point at -|f|
    _, th = propagate(thin_lens(-0.1), y, np.zeros_like(y))
    np.testing.assert_allclose(th, y / 0.1, rtol=1e-15)


@settings(max_examples=100, deadline=None)
@given(lengths, focal, radius, index, index)
def test_determinants(d, f, r, n1, n2):
    assert det(free_space(d)) == 1.0
    assert det(thin_lens(f)) == 1.0
    assert det(mirror(r)) == 1.0
    assert det(interface(n1, n2, r)) == pytest.approx(n1 / n2, rel=1e-15)
    assert det(interface(n1, n2)) == pytest.approx(n1 / n2, rel=1e-15)


@settings(max_examples=100, deadline=None)
@given(index, index, st.floats(-0.1, 0.1))
def test_flat_interface_is_paraxial_snell(n1, n2, theta):
    _, t_out = propagate(interface(n1, n2), [0.0], [theta])
    assert t_out[0] == pytest.approx(n1 * theta / n2, rel=1e-15, abs=1e-300)


@pytest.mark.parametrize("n, r", [(1.5, 0.1), (1.7, 0.05), (1.33, -0.2)])
def test_spherical_interface_focus_inside_glass(n, r):
    # Parallel ray from air into glass: focus at n·R/(n − 1) behind a surface of radius R.
    focus = n * r / (n - 1)
    y, _ = propagate(free_space(focus) @ interface(1.0, n, r), [1e-3], [0.0])
    assert abs(y[0]) < 1e-17


def lensmaker(n, r1, r2, t):
    power = (n - 1) * (1 / r1 - 1 / r2 + (n - 1) * t / (n * r1 * r2))
    return 1 / power


@pytest.mark.parametrize(
    "n, r1, r2, t",
    [(1.5, 0.1, -0.1, 0.01), (1.5168, 0.05, -0.2, 0.008), (1.7, 0.2, 0.5, 0.02),
     (1.5, -0.1, 0.1, 0.005), (1.5, 0.1, np.inf, 0.01)],
)
def test_thick_lens_against_lensmaker_and_principal_planes(n, r1, r2, t):
    sys = System([thick_lens(n, r1, r2, t)])
    f = lensmaker(n, r1, r2, t)
    assert sys.effective_focal_length == pytest.approx(f, rel=1e-12)
    # Hecht: h1 = −f(n−1)t/(n·r2) from the first vertex, h2 = −f(n−1)t/(n·r1) from the second,
    # both positive toward +z.
    h1 = -f * (n - 1) * t / (n * r2)
    h2 = -f * (n - 1) * t / (n * r1)
    H, Hp = sys.principal_planes
    assert H == pytest.approx(h1, rel=1e-10, abs=1e-15)
    assert Hp == pytest.approx(h2, rel=1e-10, abs=1e-15)
    assert sys.back_focal_distance == pytest.approx(f + h2, rel=1e-10)
    assert sys.front_focal_distance == pytest.approx(f - h1, rel=1e-10)
    assert det(sys.matrix) == pytest.approx(1.0, abs=1e-14)


def test_thick_lens_zero_thickness_is_thin_lens():
    m = thick_lens(1.5, 0.1, -0.1, 0.0)
    np.testing.assert_allclose(m, thin_lens(lensmaker(1.5, 0.1, -0.1, 0.0)), rtol=1e-14)


def test_thick_lens_immersed():
    # In water the power scales with (n − n_w)/n_w for a thin lens: f_water/f_air = ...
    n, nw = 1.5, 1.333
    m = thick_lens(n, 0.1, -0.1, 0.0, n_outside=nw)
    f_water = 1 / ((n - nw) / nw * (2 / 0.1))
    assert -1 / m[1, 0] == pytest.approx(f_water, rel=1e-12)


@settings(max_examples=50, deadline=None)
@given(radius)
def test_mirror_is_lens_of_minus_half_radius(r):
    np.testing.assert_array_equal(mirror(r), thin_lens(-r / 2))


@pytest.mark.parametrize("r", [-0.2, -1.5, 0.2, 1.5])
def test_mirror_sign_matches_interface_convention(r):
    # A concave mirror (r < 0, centre of curvature on the incoming side) brings a parallel
    # ray to the axis a distance |r|/2 after the (unfolded) mirror; a convex one (r > 0)
    # makes it diverge from a virtual focus |r|/2 before it.
    y0 = 1e-3
    y, th = propagate(mirror(r), [y0], [0.0])
    focus = -y[0] / th[0]  # where the outgoing ray crosses the axis
    assert focus == pytest.approx(-r / 2, rel=1e-14)



def test_aperture():
    assert Aperture(0.02).radius == 0.01
    assert Aperture(np.inf).radius == np.inf
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="diameter"):
            Aperture(bad)


@pytest.mark.parametrize(
    "call, name, exc",
    [
        (lambda: free_space(np.nan), "d", ValueError),
        (lambda: free_space(np.inf), "d", ValueError),
        (lambda: free_space("1"), "d", TypeError),
        (lambda: thin_lens(0.0), "f", ValueError),
        (lambda: thin_lens(np.nan), "f", ValueError),
        (lambda: interface(-1.0, 1.5), "n1", ValueError),
        (lambda: interface(1.0, 0.0), "n2", ValueError),
        (lambda: interface(1.0, 1.5, 0.0), "radius", ValueError),
        (lambda: interface(1.0, 1.5, np.nan), "radius", ValueError),
        (lambda: thick_lens(1.5, 0.0, -0.1, 0.01), "r1", ValueError),
        (lambda: thick_lens(1.5, 0.1, np.nan, 0.01), "r2", ValueError),
        (lambda: thick_lens(1.5, 0.1, -0.1, -0.01), "thickness", ValueError),
        (lambda: thick_lens(0.0, 0.1, -0.1, 0.01), "n", ValueError),
        (lambda: mirror(0.0), "radius", ValueError),
        (lambda: as_matrix(np.eye(3)), "2×2", ValueError),
        (lambda: as_matrix([[1, np.nan], [0, 1]]), "non-finite", ValueError),
        (lambda: as_matrix([["a", "b"], ["c", "d"]]), "real", TypeError),
    ],
)
def test_bad_inputs(call, name, exc):
    with pytest.raises(exc, match=name):
        call()
