"""System composition, first-order data, tracing with stops, and propagate() numerics."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import paraxial.transfer as transfer_mod
from paraxial.bundle import RayBundle
from paraxial.elements import Aperture, free_space, interface, thin_lens
from paraxial.system import System, matrix_product, propagate

EPS32 = float(np.finfo(np.float32).eps)

dist = st.floats(-5.0, 5.0)
focal = st.one_of(st.floats(0.01, 100.0), st.floats(-100.0, -0.01))


@st.composite
def air_element(draw):
    if draw(st.booleans()):
        return free_space(draw(dist))
    return thin_lens(draw(focal))


def det(m):
    return m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]


# --- composition ------------------------------------------------------------------------------

def test_first_element_acts_first():
    a, b = free_space(0.2), thin_lens(0.1)
    np.testing.assert_allclose(System([a, b]).matrix, b @ a, atol=1e-15)
    s = System([b]) @ System([a])  # "a, then b"
    np.testing.assert_allclose(s.matrix, b @ a, atol=1e-15)
    assert not np.allclose(System([b, a]).matrix, b @ a)
    assert len(System([System([a, b]), Aperture(1.0), a])) == 4


def test_matrix_and_aperture_compose_with_systems():
    s = System([free_space(0.1)])
    # (products are formed in extended precision, so compare to rounding, not bit for bit)
    np.testing.assert_allclose((thin_lens(0.1) @ s).matrix, thin_lens(0.1) @ free_space(0.1),
                               atol=1e-15)
    np.testing.assert_allclose((s @ thin_lens(0.1)).matrix, free_space(0.1) @ thin_lens(0.1),
                               atol=1e-15)
    assert isinstance(Aperture(1.0) @ s, System)
    assert isinstance((Aperture(1.0) @ s).elements[-1], Aperture)


@settings(max_examples=100, deadline=None)
@given(st.lists(air_element(), min_size=3, max_size=12), st.integers(1, 10), st.integers(1, 10))
def test_composition_is_associative(elems, i, j):
    i, j = sorted((i % len(elems), j % len(elems)))
    a, b, c = System(elems[:i]), System(elems[i:j]), System(elems[j:])
    left, right = ((c @ b) @ a).matrix, (c @ (b @ a)).matrix
    direct = np.eye(2)
    for e in elems:
        direct = e @ direct
    scale = 1.0 + np.abs(direct).max()
    np.testing.assert_allclose(left, right, atol=1e-12 * scale)
    np.testing.assert_allclose(left, direct, atol=1e-12 * scale)


@settings(max_examples=100, deadline=None)
@given(dist, dist, focal)
def test_free_space_adds_and_lens_inverse(a, b, f):
    np.testing.assert_allclose((free_space(a) @ free_space(b)), free_space(a + b), atol=1e-15)
    np.testing.assert_array_equal(thin_lens(f) @ thin_lens(-f), np.eye(2))
    np.testing.assert_array_equal(free_space(a) @ free_space(-a), np.eye(2))
    assert System([thin_lens(f), thin_lens(-f)]).effective_focal_length == np.inf


@settings(max_examples=100, deadline=None)
@given(focal, focal)
def test_thin_lenses_in_contact_add_powers(f1, f2):
    p = 1 / f1 + 1 / f2
    if abs(p) < 1e-6:
        return
    s = System([thin_lens(f1), thin_lens(f2)])
    assert s.effective_focal_length == pytest.approx(1 / p, rel=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.lists(air_element(), min_size=1, max_size=30))
def test_det_is_one_in_air(elems):
    m = System(elems).matrix
    assert det(m) == pytest.approx(1.0, abs=1e-13 * (1 + np.abs(m).max() ** 2))


def test_det_through_interfaces_is_index_ratio():
    s = System([interface(1.0, 1.5, 0.1), free_space(0.01), interface(1.5, 1.333, -0.2),
                free_space(0.3), interface(1.333, 1.7)])
    assert s.det == pytest.approx(1.0 / 1.7, rel=1e-14)


def test_long_chain_keeps_det_and_matches_chebyshev_closed_form():
    # A stable lens waveguide cell (d < 4f), repeated 50 000 times = 1e5 elements.
    d, f, n_cells = 0.05, 0.1, 50_000
    cell = thin_lens(f) @ free_space(d)
    s = System([free_space(d), thin_lens(f)] * n_cells)
    assert len(s) == 100_000
    m = s.matrix
    assert abs(det(m) - 1.0) < 1e-12
    # Sylvester / Chebyshev: for det 1, M^N = U_{N-1}(x)·M − U_{N-2}(x)·I with x = tr(M)/2,
    # U_k(cos φ) = sin((k+1)φ)/sin φ. Computed independently of the product.
    phi = np.arccos(0.5 * np.trace(cell))
    u1 = np.sin(n_cells * phi) / np.sin(phi)
    u2 = np.sin((n_cells - 1) * phi) / np.sin(phi)
    expected = u1 * cell - u2 * np.eye(2)
    # the error of phi (~1e-16) grows linearly with N in the phase: allow N·1e-15
    np.testing.assert_allclose(m, expected, atol=n_cells * 1e-15 * np.abs(expected).max())


def test_random_long_chain_det():
    # a jittered (still bounded) lens waveguide: 1e5 distinct elements
    rng = np.random.default_rng(1)
    elems = []
    for _ in range(50_000):
        elems.append(free_space(0.05 * (1 + 1e-3 * rng.standard_normal())))
        elems.append(thin_lens(0.1 * (1 + 1e-3 * rng.standard_normal())))
    m = matrix_product(elems)
    assert np.abs(m).max() < 1e3
    assert abs(det(m) - 1.0) < 1e-12
    # against a running float64 product (independent order of operations)
    run = np.eye(2)
    for e in elems:
        run = e @ run
    np.testing.assert_allclose(m, run, atol=1e-10 * np.abs(m).max())


def test_matrix_product_edge_cases():
    np.testing.assert_array_equal(matrix_product([]), np.eye(2))
    np.testing.assert_array_equal(matrix_product([thin_lens(0.5)]), thin_lens(0.5))
    with pytest.raises(ValueError, match=r"matrices\[1\]"):
        matrix_product([np.eye(2), np.eye(3)])
    with pytest.raises(ValueError, match=r"elements\[0\]"):
        System([np.ones((3, 3))])


# --- first-order properties -------------------------------------------------------------------

def test_thin_lens_first_order():
    s = System([thin_lens(0.1)])
    assert s.effective_focal_length == pytest.approx(0.1, rel=1e-15)
    assert s.back_focal_distance == pytest.approx(0.1, rel=1e-15)
    assert s.front_focal_distance == pytest.approx(0.1, rel=1e-15)
    assert s.principal_planes == (0.0, 0.0)


@pytest.mark.parametrize("f1, f2, d", [(0.1, 0.05, 0.03), (0.2, -0.1, 0.05), (0.1, 0.1, 0.3)])
def test_two_lens_system_against_textbook(f1, f2, d):
    s = System([thin_lens(f1), free_space(d), thin_lens(f2)])
    f = f1 * f2 / (f1 + f2 - d)
    assert s.effective_focal_length == pytest.approx(f, rel=1e-12)
    assert s.back_focal_distance == pytest.approx(f2 * (d - f1) / (d - f1 - f2), rel=1e-12)
    assert s.front_focal_distance == pytest.approx(f1 * (d - f2) / (d - f1 - f2), rel=1e-12)
    H, Hp = s.principal_planes
    assert H == pytest.approx(f * d / f2, rel=1e-12)
    assert Hp == pytest.approx(-f * d / f1, rel=1e-12)


def test_afocal_telescope():
    s = System([thin_lens(0.2), free_space(0.25), thin_lens(0.05)])
    assert s.effective_focal_length == np.inf
    assert s.back_focal_distance == np.inf and s.front_focal_distance == np.inf
    assert s.principal_planes == (np.inf, np.inf)
    assert s.matrix[0, 0] == pytest.approx(-0.25, rel=1e-14)  # angular magnification −f1/f2 = −4


# --- tracing with apertures -------------------------------------------------------------------

def test_meridional_trace_clipping_matches_independent_count():
    rng = np.random.default_rng(5)
    n = 20_000
    y = rng.uniform(-0.02, 0.02, n)
    th = rng.uniform(-0.1, 0.1, n)
    d1, r1, f, d2, r2 = 0.1, 0.012, 0.08, 0.05, 0.006
    s = System([free_space(d1), Aperture(2 * r1), thin_lens(f), free_space(d2), Aperture(2 * r2)])
    res = s.trace((y, th))
    # independent: heights by hand-written geometry
    y1 = y + d1 * th
    in1 = np.abs(y1) <= r1
    th1 = th - y1 / f
    y2 = y1 + d2 * th1
    in2 = in1 & (np.abs(y2) <= r2)
    assert res.clipped == (int(n - in1.sum()), int(in1.sum() - in2.sum()))
    assert res.n_clipped == n - int(in2.sum())
    np.testing.assert_array_equal(res.kept, np.flatnonzero(in2))
    np.testing.assert_allclose(res.y, y2[in2], atol=1e-15)
    np.testing.assert_allclose(res.theta, th1[in2], atol=1e-14)


def test_bundle_trace_circular_stop_matches_independent_count():
    rng = np.random.default_rng(6)
    n = 20_000
    b = RayBundle(x=rng.uniform(-1, 1, n).astype(np.float32) * 0.01,
                  y=rng.uniform(-1, 1, n).astype(np.float32) * 0.01,
                  theta_x=rng.normal(0, 0.02, n).astype(np.float32),
                  theta_y=rng.normal(0, 0.02, n).astype(np.float32))
    d, r = 0.1, 0.008
    res = System([free_space(d), Aperture(2 * r)]).trace(b)
    x1 = b.x.astype(np.float64) + d * b.theta_x
    y1 = b.y.astype(np.float64) + d * b.theta_y
    inside = x1**2 + y1**2 <= r**2
    # float32 rounding can move rays lying within ~1 ulp of the rim; none do for this seed
    rim = np.abs(np.hypot(x1, y1) - r) < 1e-8
    assert abs(res.clipped[0] - int(n - inside.sum())) <= int(rim.sum())
    assert len(res.rays) == n - res.clipped[0]
    assert res.rays.dtype == np.float32
    assert np.all(np.hypot(res.rays.x, res.rays.y) <= np.float32(r))


def test_trace_without_apertures_and_bad_rays():
    res = System([thin_lens(0.1)]).trace(([0.01], [0.0]))
    assert res.clipped == () and res.n_clipped == 0
    with pytest.raises(ValueError, match="theta"):
        System([thin_lens(0.1)]).trace(([0.0, 0.0], [0.0, np.nan]))
    with pytest.raises(ValueError, match="1-D"):
        System([thin_lens(0.1)]).trace(([[0.0]], [[0.0]]))


# --- propagate ------------------------------------------------------------------------------

M_TEST = free_space(0.25) @ thin_lens(0.1) @ free_space(0.3)


def test_propagate_matches_scalar_arithmetic():
    (a, b), (c, d) = M_TEST
    y, th = [0.001, -0.02, 0.3], [0.01, 0.0, -0.2]
    yo, to = propagate(M_TEST, y, th)
    for i in range(3):
        assert yo[i] == pytest.approx(a * y[i] + b * th[i], rel=1e-15, abs=1e-18)
        assert to[i] == pytest.approx(c * y[i] + d * th[i], rel=1e-15, abs=1e-18)


@pytest.mark.parametrize("shape", [(7,), (1, 7), (3, 5), (), (200_001,)])
def test_propagate_shapes_round_trip(shape):
    rng = np.random.default_rng(0)
    y = rng.normal(size=shape).astype(np.float32)
    th = rng.normal(size=shape).astype(np.float32)
    yo, to = propagate(M_TEST, y, th)
    assert yo.shape == shape and to.shape == shape
    assert yo.dtype == np.float32 and to.dtype == np.float32
    ref_y, ref_t = propagate(M_TEST, y.astype(np.float64), th.astype(np.float64))
    np.testing.assert_allclose(yo, ref_y, rtol=0, atol=10 * EPS32 * (np.abs(ref_y).max() + 1))
    np.testing.assert_allclose(to, ref_t, rtol=0, atol=10 * EPS32 * (np.abs(ref_t).max() + 10))


def test_propagate_strided_views():
    rng = np.random.default_rng(1)
    base = rng.normal(size=(2, 1000))
    y, th = base[0, ::3], base[1, ::3]
    yo, to = propagate(M_TEST, y, th)
    (a, b), (c, d) = M_TEST
    np.testing.assert_allclose(yo, a * y + b * th, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(to, c * y + d * th, rtol=1e-15, atol=1e-14)


def test_propagate_float32_makes_no_float64_copies():
    n = 1_000_000
    rng = np.random.default_rng(2)
    y = rng.normal(size=n).astype(np.float32)
    th = rng.normal(size=n).astype(np.float32)
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        yo, to = propagate(M_TEST, y, th)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    outputs = 2 * n * 4
    # outputs plus one small block buffer; a single float64 copy of y would add 8 MB
    assert peak < outputs + 64 * transfer_mod._BLOCK + 100_000, peak
    assert yo.dtype == to.dtype == np.float32


def test_propagate_float32_error_bound():
    """float32 vs float64 on the same float32 rays: |err| <= 1.5·eps32·(|A·y| + |B·θ|).

    Rounding A and B to float32 (u = eps32/2 each), the two products (u each) and the sum
    (u) gives at most 3u = 1.5·eps32 relative to |A·y| + |B·θ| (first order in u).
    """
    rng = np.random.default_rng(3)
    n = 300_000
    y = rng.normal(0, 0.01, n).astype(np.float32)
    th = rng.normal(0, 0.05, n).astype(np.float32)
    y64, th64 = y.astype(np.float64), th.astype(np.float64)
    for M in (M_TEST, free_space(0.123456789), thin_lens(0.0777), interface(1.0, 1.5, 0.1)):
        (a, b), (c, d) = M
        yo, to = propagate(M, y, th)
        scale_y = np.abs(a * y64) + np.abs(b * th64)
        scale_t = np.abs(c * y64) + np.abs(d * th64)
        err_y = np.abs(yo - (a * y64 + b * th64))
        err_t = np.abs(to - (c * y64 + d * th64))
        ok_y, ok_t = scale_y > 0, scale_t > 0
        worst = max((err_y[ok_y] / scale_y[ok_y]).max(), (err_t[ok_t] / scale_t[ok_t]).max())
        assert worst <= 1.5 * EPS32 * (1 + 1e-6), worst / EPS32
        assert np.all(err_y[~ok_y] == 0) and np.all(err_t[~ok_t] == 0)


def test_propagate_out_argument_and_dtypes():
    y = np.arange(5, dtype=np.float32)
    th = np.ones(5, dtype=np.float32)
    out = (np.empty(5, np.float32), np.empty(5, np.float32))
    res = propagate(free_space(2.0), y, th, out=out)
    assert res[0] is out[0] and res[1] is out[1]
    np.testing.assert_array_equal(out[0], y + 2.0)
    with pytest.raises(ValueError, match="out"):
        propagate(free_space(2.0), y, th, out=(np.empty(5), np.empty(5)))
    # mixed or integer dtypes compute in float64
    assert propagate(free_space(1.0), y, th.astype(np.float64))[0].dtype == np.float64
    assert propagate(free_space(1.0), [1, 2], [0, 1])[0].dtype == np.float64


def test_propagate_rejects_bad_input():
    n = transfer_mod._BLOCK + 10
    y = np.zeros(n, np.float32)
    th = np.zeros(n, np.float32)
    th[n - 3] = np.inf  # in the second block
    msg = r"theta has 1 non-finite value\(s\) \(first at index \(" + str(n - 3)
    with pytest.raises(ValueError, match=msg):
        propagate(M_TEST, y, th)
    y[2] = np.nan
    with pytest.raises(ValueError, match="y has 1"):
        propagate(M_TEST, y, np.zeros(n, np.float32))
    # huge but finite values overflow the block sum; they must still be accepted
    big = np.full(10, 3e38, np.float32)
    assert np.isfinite(propagate(np.eye(2), big, big)[0]).all()
    with pytest.raises(ValueError, match="same shape"):
        propagate(M_TEST, np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="2×2"):
        propagate(np.eye(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="non-finite"):
        propagate([[1.0, np.nan], [0.0, 1.0]], np.zeros(3), np.zeros(3))
    with pytest.raises(TypeError, match="y"):
        propagate(np.eye(2), np.array(["a"]), np.zeros(1))


def test_propagate_in_place():
    rng = np.random.default_rng(4)
    n = 3 * transfer_mod._BLOCK + 17
    base = rng.normal(size=(2, n)).astype(np.float32)
    y, th = base[0], base[1]  # rows of one array: adjacent, not overlapping
    ref = propagate(M_TEST, y.copy(), th.copy())
    res = propagate(M_TEST, y, th, out=(y, th))
    assert res[0] is y and res[1] is th
    np.testing.assert_array_equal(y, ref[0])
    np.testing.assert_array_equal(th, ref[1])
    # swapped aliasing is also safe (each block is read before it is written)
    y2, t2 = ref[0].copy(), ref[1].copy()
    expect = propagate(M_TEST, y2.copy(), t2.copy())
    propagate(M_TEST, y2, t2, out=(t2, y2))
    np.testing.assert_array_equal(t2, expect[0])
    np.testing.assert_array_equal(y2, expect[1])
    # a shifted overlap would corrupt the result: refused
    buf = np.zeros(n + 1, np.float32)
    with pytest.raises(ValueError, match="overlaps"):
        propagate(M_TEST, buf[:-1], np.zeros(n, np.float32), out=(buf[1:], np.empty(n, np.float32)))


def test_propagate_in_place_refusal_leaves_rays_unchanged():
    # a NaN in the last block must be refused before the first blocks are overwritten
    n = 2 * transfer_mod._BLOCK + 5
    y = np.linspace(-1.0, 1.0, n, dtype=np.float32)
    th = np.ones(n, np.float32)
    th[-1] = np.nan
    y0, th0 = y.copy(), th.copy()
    with pytest.raises(ValueError, match=r"^theta has 1 non-finite"):
        propagate(M_TEST, y, th, out=(y, th))
    np.testing.assert_array_equal(y, y0)
    np.testing.assert_array_equal(th, th0)


@pytest.mark.parametrize("p", [0.0, 1.0, -0.75])
@pytest.mark.parametrize("q", [0.0, 1.0, 2.5])
@pytest.mark.parametrize("alias", [False, True])
def test_affine_row_is_p_u_plus_q_v_for_every_coefficient_case(p, q, alias):
    from paraxial.system import affine_row

    rng = np.random.default_rng(11)
    u, v = rng.normal(size=257).astype(np.float32), rng.normal(size=257).astype(np.float32)
    expected = (np.float64(p) * u + np.float64(q) * v).astype(np.float32)
    if alias:  # out is u, tmp is v (the render's in-place use)
        out, tmp = u.copy(), v.copy()
        affine_row(np.float32(p), out, np.float32(q), tmp, out, tmp)
    else:
        out, tmp = np.empty_like(u), np.empty_like(u)
        affine_row(np.float32(p), u, np.float32(q), v, out, tmp)
    np.testing.assert_allclose(out, expected, rtol=2e-7, atol=1e-7)
