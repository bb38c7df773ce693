"""Thin-lens conjugates: Eq. 13 / Eq. 15 against exact arithmetic and against the matrix solve."""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paraxial.elements import free_space, thin_lens
from paraxial.imaging import (
    image_distance,
    imaging_system,
    is_real,
    is_upright,
    magnification,
    solve_conjugates,
    solve_image_plane,
)

EPS = float(np.finfo(np.float64).eps)


def exact_z2(z1: float, f: float) -> Fraction:
    # 1/z2 = 1/f − 1/z1 in exact rationals (a different form from the code's f·z1/(z1 − f))
    return 1 / (1 / Fraction(f) - 1 / Fraction(z1))


#: |z1| from 1e-9 m to 1e6 m, either sign; f of either sign (the issue's hard range)
OBJECT_DISTANCES = st.floats(-1e6, 1e6).filter(lambda z: abs(z) >= 1e-9)
FOCAL_LENGTHS = st.one_of(st.floats(1e-3, 10.0), st.floats(-10.0, -1e-3))


def cond(z1, f):
    """Relative condition number of z2 (and m) with respect to a perturbation of 1/f."""
    return 1.0 + abs(z1 / (z1 - f))


def test_textbook_cases():
    f = 0.1
    assert image_distance(2 * f, f) == pytest.approx(2 * f, rel=1e-15)
    assert magnification(2 * f, f) == pytest.approx(-1.0, rel=1e-15)
    s = imaging_system(0.25, 0.1)
    assert s.z2 == pytest.approx(0.25 * 0.1 / 0.15, rel=1e-15)
    assert s.m == pytest.approx(-s.z2 / 0.25, rel=1e-15)
    assert s.kind == "real, inverted"
    v = imaging_system(0.045, 0.1)
    assert v.z2 == pytest.approx(0.045 * 0.1 / (0.045 - 0.1), rel=1e-14)
    assert v.m == pytest.approx(0.1 / (0.1 - 0.045), rel=1e-14)
    assert v.kind == "virtual, upright"


@settings(max_examples=300, deadline=None)
@given(OBJECT_DISTANCES, FOCAL_LENGTHS)
def test_eq13_eq15_are_accurate_to_a_few_ulp(z1, f):
    if z1 == f:
        return
    z2 = exact_z2(z1, f)
    assert image_distance(z1, f) == pytest.approx(float(z2), rel=4 * EPS)
    m = -z2 / Fraction(z1)
    assert magnification(z1, f) == pytest.approx(float(m), rel=4 * EPS)


@settings(max_examples=300, deadline=None)
@given(OBJECT_DISTANCES, FOCAL_LENGTHS)
def test_matrix_solve_agrees_with_eq13_eq15(z1, f):
    if z1 == f:
        return
    s = imaging_system(z1, f)
    tol = 4 * EPS * cond(z1, f)
    assert s.z2 == pytest.approx(image_distance(z1, f), rel=tol)
    assert s.m == pytest.approx(magnification(z1, f), rel=tol)
    assert s.real == (image_distance(z1, f) > 0)
    assert s.upright == (magnification(z1, f) > 0)
    # the returned matrix really is an imaging matrix: B ≈ 0, A = m, det 1
    (a, b), (c, d) = s.matrix
    assert abs(b) <= 8 * EPS * (abs(z1) + abs(s.z2)) * cond(z1, f)
    assert a == pytest.approx(s.m, rel=1e-9 * cond(z1, f), abs=1e-12)
    assert a * d - b * c == pytest.approx(1.0, abs=1e-9 * cond(z1, f) * (1 + abs(z1 / f)))


def test_relative_accuracy_over_fifteen_decades():
    z1 = np.concatenate([np.geomspace(1e-9, 1e6, 3001), -np.geomspace(1e-9, 1e6, 3001)])
    f = 0.1
    z1 = z1[z1 != f]
    c = solve_conjugates(z1, f)
    exact = np.array([float(exact_z2(z, f)) for z in z1])
    m_exact = -exact / z1
    worst_eq13 = np.max(np.abs(np.asarray(image_distance(z1, f)) / exact - 1))
    worst_mat = np.max(np.abs(c.z2 / exact - 1) / np.array([cond(z, f) for z in z1]))
    assert worst_eq13 <= 4 * EPS
    assert worst_mat <= 4 * EPS
    assert np.max(np.abs(c.m / m_exact - 1) / np.array([cond(z, f) for z in z1])) <= 4 * EPS


@pytest.mark.parametrize("f", [0.1, 0.2, 0.045, 49.0, 1e-9, 1e6, 3.0, -0.1, -49.0, -0.045])
def test_object_at_focal_point_gives_image_at_infinity(f):
    # 1/f rounded times f is not always 1 (e.g. f = 49, 0.045): the solve must still see the pole
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert image_distance(f, f) == np.inf
        assert magnification(f, f) == -np.sign(f) * np.inf
        s = imaging_system(f, f)
        c = solve_conjugates(np.array([f, 2 * f]), f)
    assert s.z2 == np.inf and s.m == -np.sign(f) * np.inf
    assert s.real
    assert c.z2[0] == np.inf and np.isfinite(c.z2[1])
    assert c.m[0] == -np.sign(f) * np.inf
    # consistent with m = −z2/z1 in the limit
    assert np.sign(s.m) == -np.sign(s.z2) * np.sign(f)


@pytest.mark.parametrize("f", [0.1, 2.0])
def test_signs_on_each_side_of_the_pole(f):
    above, below = np.nextafter(f, np.inf), np.nextafter(f, -np.inf)
    for route in (lambda z: (image_distance(z, f), magnification(z, f)),
                  lambda z: (imaging_system(z, f).z2, imaging_system(z, f).m)):
        z2a, ma = route(above)
        z2b, mb = route(below)
        assert z2a > 1e12 * f and ma < -1e12  # real, inverted, huge
        assert z2b < -1e12 * f and mb > 1e12  # virtual, upright, huge
    # the matrix solve near the pole is within its condition number of Eq. 13
    z1 = f * (1 + 1e-9)
    assert imaging_system(z1, f).z2 == pytest.approx(image_distance(z1, f),
                                                     rel=4 * EPS * cond(z1, f))


def test_object_at_the_lens():
    assert image_distance(0.0, 0.1) == 0.0
    assert magnification(0.0, 0.1) == 1.0
    s = imaging_system(0.0, 0.1)
    assert s.z2 == 0.0 and s.m == 1.0
    for z1 in (1e-9, 1e-12, -1e-12):
        assert image_distance(z1, 0.1) == pytest.approx(-z1 * 0.1 / (0.1 - z1), rel=1e-15)
        assert abs(magnification(z1, 0.1) - 1.0) <= 2 * abs(z1) / 0.1 + EPS


def test_virtual_object_and_diverging_lens():
    # converging lens, virtual object (z1 < 0): real, upright, reduced image
    z2 = image_distance(-0.2, 0.1)
    m = magnification(-0.2, 0.1)
    assert z2 > 0 and 0 < m < 1
    # diverging lens with a real object: always virtual, upright, reduced
    z1 = np.geomspace(1e-6, 1e3, 50)
    c = solve_conjugates(z1, -0.1)
    assert (~c.real).all() and c.upright.all()
    assert ((c.m > 0) & (c.m < 1)).all()
    np.testing.assert_allclose(c.z2, image_distance(z1, -0.1), rtol=8 * EPS)


def test_classification_bands_for_a_converging_lens():
    f = 0.1
    z1 = np.array([0.05, 0.15, 0.2, 0.3])
    c = solve_conjugates(z1, f)
    assert c.real.tolist() == [False, True, True, True]
    assert c.upright.tolist() == [True, False, False, False]
    assert np.abs(c.m).tolist() == pytest.approx([2.0, 2.0, 1.0, 0.5], rel=1e-14)
    assert is_real(np.inf) and not is_real(-1.0)
    assert is_upright(0.5) and not is_upright(-np.inf)
    assert is_real(c.z2).tolist() == c.real.tolist()


def test_flat_window():
    assert image_distance(0.3, np.inf) == -0.3
    assert magnification(0.3, -np.inf) == 1.0
    # z1 = 1 m once hit a division by zero (a RuntimeWarning, an error under pytest)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(image_distance([1.0, 2.0], np.inf), [-1.0, -2.0])
        np.testing.assert_array_equal(magnification([1.0, 2.0], -np.inf), [1.0, 1.0])
    s = imaging_system(0.3, np.inf)
    assert s.z2 == pytest.approx(-0.3) and s.m == pytest.approx(1.0)


def test_broadcasting_and_scalar_types():
    z1 = np.array([[0.2], [0.3]])
    f = np.array([0.05, 0.1, -0.1])
    z2 = image_distance(z1, f)
    assert z2.shape == (2, 3)
    assert z2[1, 2] == pytest.approx(float(exact_z2(0.3, -0.1)), rel=4 * EPS)
    assert isinstance(image_distance(0.3, 0.1), float)
    assert isinstance(magnification(0.3, 0.1), float)
    assert solve_conjugates(z1, f).z2.shape == (2, 3)
    with pytest.raises(ValueError, match="broadcast"):
        image_distance([1.0, 2.0], [0.1, 0.2, 0.3])


def test_solve_image_plane_generic():
    front = thin_lens(0.1) @ free_space(0.3)
    z, m = solve_image_plane(front)
    assert z == pytest.approx(0.15, rel=1e-14) and m == pytest.approx(-0.5, rel=1e-14)
    # object at the front focal point: D = 0, collimated output, image at +inf (m -> -inf)
    assert solve_image_plane(thin_lens(0.2) @ free_space(0.2)) == (np.inf, -np.inf)
    with pytest.raises(ValueError, match="front"):
        solve_image_plane(np.full((2, 2), np.nan))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: image_distance(np.nan, 0.1), r"^z1\b"),
        (lambda: image_distance(np.inf, 0.1), r"^z1\b"),
        (lambda: image_distance([0.1, np.nan], 0.1), r"^z1\b"),
        (lambda: image_distance(0.2, np.nan), r"^f\b"),
        (lambda: image_distance(0.2, 0.0), r"^f\b"),
        (lambda: magnification(-np.inf, 0.1), r"^z1\b"),
        (lambda: magnification(0.2, [0.1, 0.0]), r"^f\b"),
        (lambda: imaging_system(np.nan, 0.1), r"^z1\b"),
        (lambda: imaging_system(np.inf, 0.1), r"^z1\b"),
        (lambda: imaging_system(0.2, np.nan), r"^f\b"),
        (lambda: imaging_system(0.2, 0.0), r"^f\b"),
        (lambda: solve_conjugates([0.2, np.inf], 0.1), r"^z1\b"),
        (lambda: is_real(np.nan), r"^z2\b"),
    ],
)
def test_bad_inputs_raise_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_type_errors():
    with pytest.raises(TypeError, match="z1"):
        image_distance("0.2", 0.1)
    with pytest.raises(TypeError, match="z1"):
        imaging_system(None, 0.1)


@settings(max_examples=100, deadline=None)
@given(st.floats(1.01, 1e3), st.floats(1e-3, 10.0))
def test_conjugates_are_reciprocal(ratio, f):
    # light reversed: an object at z2 images back to z1 (real conjugates of a converging lens)
    z1 = ratio * f
    z2 = imaging_system(z1, f).z2
    back = imaging_system(z2, f)
    assert back.z2 == pytest.approx(z1, rel=16 * EPS * cond(z1, f) * cond(z2, f))
    assert back.m * imaging_system(z1, f).m == pytest.approx(1.0, rel=1e-9)
