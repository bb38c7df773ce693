"""Level C of the finder: the sub-Poisson dip it looks for, its features, its tails, its noise.

The physics first: a light field that gives every texel a fixed number of rays (as
:func:`paraxial.lightfield.synthesize` and the course's file do) has *sub-Poisson* counts at
the picture's depth on pixels no smaller than a texel, so the Poisson-corrected score dips
below zero there; resampling the same rays with replacement (Poisson-like counts) removes the
dip. Then the pieces of :mod:`paraxial.lightfield.finder.refine`, each against a curve or
interval set built by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
import skimage.data
from hypothesis import example, given, settings
from hypothesis import strategies as st

import paraxial.lightfield.finder.refine as refine
from paraxial.bundle import RayBundle
from paraxial.lightfield import synthesize
from paraxial.lightfield.finder.detect import active_spans, parabola_vertex
from paraxial.lightfield.finder.place import place
from paraxial.lightfield.finder.records import Candidate, Level
from paraxial.lightfield.finder.refine import (
    FLANK_DOF,
    NOTCH_BELOW_SIGMA,
    NOTCH_DOF,
    NOTCH_MAX_DOF,
    PROBE_RAYS,
    features,
    resolve,
    sharpen,
)
from paraxial.lightfield.finder.sweep import SplitCurve, noise
from paraxial.lightfield.finder.tails import TAIL_EXTEND_DOF, TAIL_REACH_DOF, extend_rising, tails
from paraxial.lightfield.finder.texture import TextureDifference
from paraxial.lightfield.finder.verdict import stretches, verdict
from paraxial.lightfield.focus import laplacian_energy, laplacian_energy_std
from paraxial.lightfield.refocus import Window, refocused_images


@pytest.fixture(scope="module")
def stratified():
    pic = np.asarray(skimage.data.camera())[::2, ::2]
    lf, truth = synthesize([pic], [0.05], n_rays=300_000, rng=5, widths=0.01,
                           max_angle=0.03, shuffle=False)
    return lf.rays, truth[0].distance


def _z(rays: RayBundle, d: float, n_pixels: int = 200) -> float:
    (c,) = refocused_images(rays, d, Window(0.0, 0.0, 0.011), n_pixels)
    return laplacian_energy(c) / laplacian_energy_std(c)


def test_stratified_rays_dip_below_zero_at_their_depth(stratified):
    rays, d = stratified
    assert _z(rays, d) < -5.0                     # sub-Poisson: the correction over-subtracts
    assert _z(rays, d + 0.02) > -3.0              # defocused: counts mix, no dip


def test_poisson_resampled_rays_do_not_dip(stratified):
    rays, d = stratified
    idx = np.random.default_rng(0).integers(0, len(rays), len(rays))   # with replacement
    boot = RayBundle._unchecked(rays.x[idx], rays.y[idx], rays.theta_x[idx],
                                rays.theta_y[idx], None)
    assert _z(boot, d) > -3.0


def _curve(d: np.ndarray, score: np.ndarray) -> SplitCurve:
    return SplitCurve(d, score, np.zeros_like(d), np.ones_like(d))


def test_features_find_a_dip_skip_its_flanks_and_keep_a_far_peak():
    d = np.arange(0.0, 40.0, 0.5)
    dof = 2.0
    s = (-12.0 * np.exp(-0.5 * ((d - 10.0) / 0.5) ** 2)         # sub-zero dip at 10
         + 6.0 * np.exp(-0.5 * ((d - 11.2) / 0.4) ** 2)         # its flank, within FLANK_DOF
         + 20.0 * np.exp(-0.5 * ((d - 30.0) / 1.5) ** 2))       # a peak far away
    got = features(_curve(d, s), np.ones_like(d), 4.0, dof)
    assert [f.kind for f in got] == ["dip", "peak"]
    assert abs(got[0].distance - 10.0) < 0.05 and abs(got[1].distance - 30.0) < 0.05
    assert 11.2 - 10.0 < FLANK_DOF * dof                       # the flank was in reach


def test_features_ignore_a_dip_that_stays_above_minus_k_sigma():
    d = np.arange(0.0, 20.0, 0.5)
    s = 5.0 - 3.0 * np.exp(-0.5 * ((d - 10.0) / 0.5) ** 2)     # a notch, never below zero
    assert features(_curve(d, s), np.ones_like(d), 4.0, 2.0) == []


@settings(max_examples=60, deadline=None)
@given(st.floats(5.0, 15.0), st.floats(3.0, 30.0))
def test_dip_vertex_of_a_parabola_is_exact(centre, depth):
    d = np.arange(0.0, 20.0, 0.5)
    # parabolic dip, flat around it; the three samples nearest its centre lie on the parabola
    # (4·0.75² = 2.25 < depth), so the vertex must come out exactly
    s = np.minimum(0.0, -depth + 4.0 * (d - centre) ** 2)
    (f,) = features(_curve(d, s), np.ones_like(d), 2.0, 1.0)
    assert f.kind == "dip"
    assert abs(f.distance - centre) < 1e-9


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 100), st.floats(0, 30)), min_size=1, max_size=4),
       st.lists(st.tuples(st.floats(0, 100), st.floats(0, 30)), max_size=4))
def test_tails_are_the_active_parts_outside_every_covered_span(active, covered):
    act = [(a, a + w) for a, w in active]
    cov = [(a, a + w) for a, w in covered]
    step = 0.5
    got = tails(act, cov, step)
    for lo, hi in got:
        assert hi - lo >= step
        assert any(a <= lo and hi <= b for a, b in act)              # inside an active span
        assert all(hi <= a or lo >= b for a, b in cov)               # outside every covered
    # every active point farther than one step from a covered span and from the tail ends of
    # short pieces lies in some tail
    for a, b in act:
        for x in np.linspace(a, b, 23):
            far = all(x < c - step or x > e + step for c, e in cov)
            if far and b - a > 4 * step and a + step < x < b - step:
                assert any(lo <= x <= hi for lo, hi in got), (x, got)


def test_active_spans_are_the_runs_of_active_samples():
    d = np.arange(10.0)
    active = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], dtype=bool)
    assert active_spans(d, active) == [(1.0, 2.0), (5.0, 5.0), (7.0, 9.0)]


def test_noise_follows_the_model_and_scales_with_overdispersion():
    rng = np.random.default_rng(3)
    model = np.linspace(1.0, 3.0, 400)
    # Poisson-like halves: half-difference σ equal to the full score's (ratio 1 < √2)
    fair = noise(rng.normal(0.0, model), model, 0.0)
    assert np.allclose(fair, model)
    # duplicated rays: the halves disagree 3·√2 times more than the model allows
    wild = noise(rng.normal(0.0, 3.0 * np.sqrt(2.0) * model), model, 0.0)
    assert np.allclose(wild / model, wild[0] / model[0])           # one global factor
    assert 2.7 < wild[0] / model[0] < 3.3


@pytest.mark.parametrize(("left", "right"), [(1.1, 2.7), (3.0, 3.0), (1.5, 3.5)])
def test_a_peak_between_two_dips_beyond_their_flanks_is_a_picture(left, right):
    """A dip's flanks climb back within FLANK_DOF; a peak farther from both its neighbouring
    dips is a picture (family seed 1062: a 37 %-share picture 1.05 and 2.7 level-C DoF from
    two dipped ones, which a former "between two dips" rule dropped)."""
    d = np.arange(0.0, 40.0, 0.25)
    dof = 1.0
    s = (-10.0 * np.exp(-0.5 * ((d - 13.0 + left) / 0.4) ** 2)
         - 10.0 * np.exp(-0.5 * ((d - 13.0 - right) / 0.4) ** 2)
         + 8.0 * np.exp(-0.5 * ((d - 13.0) / 0.6) ** 2))
    got = features(_curve(d, s), np.ones_like(d), 4.0, dof)
    assert [f.kind for f in got] == ["dip", "peak", "dip"]
    assert got[1].distance == pytest.approx(13.0, abs=0.1)
    assert left > FLANK_DOF * dof


def test_a_picture_between_two_far_dips_is_not_a_flank():
    """Family check seed 651: level C's joined stretch held dips 127 mm (15 DoF) apart and a
    15σ picture between them, which a former "between two dips" rule dropped."""
    d = np.arange(0.0, 60.0, 0.25)
    s = (-10.0 * np.exp(-0.5 * ((d - 10.0) / 0.4) ** 2)
         - 10.0 * np.exp(-0.5 * ((d - 50.0) / 0.4) ** 2)
         + 12.0 * np.exp(-0.5 * ((d - 30.0) / 0.6) ** 2))      # 20 DoF from either dip
    got = features(_curve(d, s), np.ones_like(d), 4.0, 1.0)
    assert [f.kind for f in got] == ["dip", "peak", "dip"]
    assert got[1].distance == pytest.approx(30.0, abs=0.1)


def test_close_peaks_around_a_valley_are_one_notch_far_ones_two_peaks():
    d = np.arange(0.0, 40.0, 0.1)
    dof = 1.0

    def two_peaks(sep: float) -> np.ndarray:
        return 30.0 * (np.exp(-0.5 * ((d - 20.0 + sep / 2) / 0.3) ** 2)
                       + np.exp(-0.5 * ((d - 20.0 - sep / 2) / 0.3) ** 2))

    near = features(_curve(d, two_peaks(0.8 * NOTCH_DOF * dof)), np.ones_like(d), 4.0, dof)
    assert [f.kind for f in near] == ["notch"] and abs(near[0].distance - 20.0) < 0.05
    far = features(_curve(d, two_peaks(2.0 * NOTCH_DOF * dof)), np.ones_like(d), 4.0, dof)
    assert [f.kind for f in far] == ["peak", "peak"]



@pytest.mark.parametrize("difference, kinds", [(0.0, ["notch"]), (1.0, ["peak", "peak"])])
def test_close_peaks_over_a_shallow_valley_below_zero_are_one_notch(difference, kinds):
    """Two peaks 0.8 DoF apart, 4.7σ and 4.6σ over a −1σ valley, their outer bases below
    zero too (development seeds 1081 and 1192, each then reported as two pictures): both
    count from zero and pass k = 4.2, while the valley, 5.6σ under the lower (short of
    k·√2 = 5.9σ), shows them no more apart than noise does. One picture at the valley, as
    significant as its stronger flank, unless the texture test says they differ."""
    d = np.arange(0.0, 20.0, 0.25)
    s = np.full_like(d, -0.5)
    s[37:44] = 2.0, 4.7, 3.0, -1.0, 3.0, 4.6, 2.0         # tops at 9.5 and 10.5
    got = features(_curve(d, s), np.ones_like(d), 4.2, 1.25,
                   lambda a, b: TextureDifference(difference, 0.0))
    assert [f.kind for f in got] == kinds
    if kinds == ["notch"]:
        assert abs(got[0].distance - 10.0) < 0.05 and got[0].z == pytest.approx(4.7)


def _with_valley(d: np.ndarray, s: np.ndarray, valley: float) -> np.ndarray:
    """``s`` with a narrow Gaussian dip cut in at d = 20 so that it reads ``valley`` there."""
    at = float(np.interp(20.0, d, s))
    return s - (at - valley) * np.exp(-0.5 * ((d - 20.0) / 0.2) ** 2)


def test_a_valley_below_zero_makes_wider_peak_pairs_one_notch():
    """Peaks 1.6 DoF apart (past NOTCH_DOF) are two pictures over a positive valley and one
    notch over a valley more than NOTCH_BELOW_SIGMA below zero (a Poisson score's mean is
    not negative: only a picture's sub-Poisson deficit puts it there)."""
    d = np.arange(0.0, 40.0, 0.1)
    dof, sep = 1.0, 1.6
    assert NOTCH_DOF < sep < NOTCH_MAX_DOF
    pair = 30.0 * (np.exp(-0.5 * ((d - 20.0 + sep / 2) / 0.3) ** 2)
                   + np.exp(-0.5 * ((d - 20.0 - sep / 2) / 0.3) ** 2))
    for valley, kinds in ((-(NOTCH_BELOW_SIGMA + 1.0), ["notch"]),
                          (-(NOTCH_BELOW_SIGMA - 1.0), ["peak", "peak"]),
                          (5.0, ["peak", "peak"])):
        s = _with_valley(d, pair, valley)
        got = features(_curve(d, s), np.ones_like(d), 4.0, dof)
        assert [f.kind for f in got] == kinds, valley
    wide = 30.0 * (np.exp(-0.5 * ((d - 20.0 + 1.25) / 0.3) ** 2)
                   + np.exp(-0.5 * ((d - 20.0 - 1.25) / 0.3) ** 2))
    s = _with_valley(d, wide, -(NOTCH_BELOW_SIGMA + 1.0))
    got = features(_curve(d, s), np.ones_like(d), 4.0, dof)     # 2.5 DoF: past NOTCH_MAX_DOF
    assert [f.kind for f in got] == ["peak", "peak"]


def test_a_peak_counts_its_prominence_from_zero_not_from_a_base_below_it():
    """A 3σ bump beside a −4σ sample (a sub-Poisson deficit, or noise) is not a 4σ peak: a
    picture's peak rises from a baseline of at least zero."""
    d = np.arange(0.0, 20.0, 0.5)
    s = np.zeros_like(d)
    s[20], s[22] = 3.0, -4.0          # prominence 7 over the −4 base, 3 over zero
    assert features(_curve(d, s), np.ones_like(d), 4.0, 1.0) == []
    s[22] = 0.0
    s[20] = 7.0                        # the same prominence from zero is a peak
    assert [f.kind for f in features(_curve(d, s), np.ones_like(d), 4.0, 1.0)] == ["peak"]


def test_a_peak_counted_from_zero_carries_only_its_own_noise():
    """Where a peak's base lies below zero, its prominence counts from the constant 0, so its
    noise is its own σ, not hypot(σ, σ_base): a 4.6σ peak (family seed 1239's 17 %-share
    picture, 3.5 DoF from a dipped neighbour) clears k = 4 beside a sub-zero base, and a 3.5σ
    one does not."""
    d = np.arange(0.0, 20.0, 0.5)
    for height, found in ((4.6, True), (3.5, False)):
        s = np.zeros_like(d)
        s[18:23] = -2.0, 1.0, height, -1.0, 0.0     # both its bases (−2, −1) lie below 0
        got = features(_curve(d, s), np.ones_like(d), 4.0, 1.0)
        assert [f.kind for f in got] == (["peak"] if found else [])


# ---- placement: the centroid of a level-C feature on a sweep twice as fine ----------------

_DOF = 2.0
_LC = Level("C", 200, 1_000_000, _DOF / 2, _DOF)


def _noise_free(score, sigma=None):
    """A sweep returning ``score(d)`` at each distance ``d``, with σ ``sigma(d)`` (1 when
    not given)."""
    def sweep(ds: np.ndarray) -> SplitCurve:
        d = np.asarray(ds, dtype=float)
        if sigma is None:
            return _curve(d, score(d))
        return SplitCurve(d, score(d), np.zeros_like(d), sigma(d))
    return sweep


def _notched(z0: float, notch: float, others: tuple[float, ...] = ()):
    """A peak at each of ``z0, *others`` with a narrow sub-Poisson notch of relative depth
    ``notch`` cut into its top (Gaussian σ of half a DoF and of 0.15 DoF: level C's features
    on the family reach about one DoF either side, the dip is ~0.4 DoF wide), as a
    noise-free sweep."""
    return _noise_free(lambda d: sum(
        30.0 * (np.exp(-0.5 * ((d - z) / (0.5 * _DOF)) ** 2)
                - notch * np.exp(-0.5 * ((d - z) / (0.15 * _DOF)) ** 2))
        for z in (z0, *others)))


class _Textured:
    """A noise-free sweep with the texture test answering ``difference`` (0: both maxima show
    one picture, 1: two) with standard deviation ``sigma``."""

    def __init__(self, sweep, difference: float = 0.0, sigma: float = 0.0) -> None:
        self.sweep, self.difference, self.sigma = sweep, difference, sigma

    def __call__(self, ds):
        return self.sweep(ds)

    def texture_difference(self, d_a: float, d_b: float) -> TextureDifference:
        return TextureDifference(self.difference, self.sigma)


def _at_c(distance: float) -> Candidate:
    return Candidate(distance, 1.0, 0.1, distance - 5.0, distance + 5.0, 0, 1.0, 0.1, _DOF, "C")


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(0.2, 1.5))        # 1.5: the centre dips below 0
@example(0.25, 0.325)     # a valley under PLACE_VALLEY_SIGMA: at one top's vertex, 0.25 off
def test_place_finds_a_notched_peak_at_its_centre(phase, notch):
    z0 = 20.0 + phase * _LC.step
    sweep = _notched(z0, notch)
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    top = int(np.argmax(coarse.score))                   # where a vertex search would start
    (c,) = place([_at_c(float(coarse.d[top]))], [coarse], lambda: _Textured(sweep), _LC)
    # well inside the 0.25 (a shallow notch leaves a flat top, whose three-sample
    # vertex at a quarter DoF step can sit up to half a step off); without place: 0.34+
    assert abs(c.distance - z0) < 0.15 * _DOF


@pytest.mark.parametrize("tilt", [-0.04, 0.04])
@pytest.mark.parametrize("phase", [0.0, 0.3, 0.6, 0.9])
def test_place_puts_a_flat_top_at_its_centre_not_at_its_highest_sample(tilt, phase):
    """A faint picture's flat top with steep sides (a 4σ plateau about 1.5 DoF wide, like
    family seed 1772's), tilted so that its highest sample is at one end: placed within 0.1
    DoF of the plateau's centre (within 0.02, midway between its half-height depths); at
    that sample's three-point vertex 0.23-0.33 DoF off, at the vertex of a least-squares
    parabola through the top up to 0.12."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 4.0 * np.exp(-0.5 * ((d - z0) / _DOF / 0.75) ** 8)
                        * (1 + tilt * (d - z0) / _DOF))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    (c,) = place([_at_c(z0)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_place_finds_a_notch_whose_near_flank_lies_past_its_stretch(phase):
    """A deeply notched peak (centre at 3σ between ~20σ flanks) 1.3 DoF from a neighbour,
    placed from a level-C vertex on its far flank (like fresh check seed 1926): its stretch
    ends at the half gap, before the near flank's top, so the far flank is its one maximum.
    The notch beside that top places it within 0.1 DoF; by the far flank alone (between its
    half-height depths) 0.42-0.43 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _notched(z0, 0.9, others=(z0 - 1.3 * _DOF,))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    kept = [_at_c(z0 - 1.3 * _DOF), _at_c(z0 + 0.3 * _DOF)]
    placed = place(kept, [coarse], lambda: _Textured(sweep), _LC)
    assert abs(placed[1].distance - z0) < 0.1 * _DOF


_DOF_2044 = 1.8044521821292917e-4      # fresh check seed 2044's level-C depth of field (m)


@pytest.mark.parametrize("k", range(150, 174, 2))
def test_place_counts_a_flank_exactly_three_steps_from_the_top(k):
    """A notch beside a one-top peak whose far flank, the stretch's end (cut at the half gap
    to a neighbour 1.55 DoF away), lies exactly 0.75 DoF (three quarter-DoF steps) from
    the top, at fresh check seed 2044's depth of field and depths (m): the flank counts
    whatever the rounding of the two depths, and the picture is placed at the notch. With
    the bound compared bare, 9 of these 12 depths lost the flank (0.45 DoF off)."""
    lc = Level("C", 200, 1_000_000, _DOF_2044 / 2, _DOF_2044)
    z0 = (k + 0.5) * _DOF_2044 / 4                     # the flanks' tops on the place grid
    sweep = _noise_free(lambda d: 30.0 * np.exp(-0.5 * ((d - z0) / (0.45 * _DOF_2044)) ** 2)
                        * (1 + 0.02 * (d < z0))
                        - 27.0 * np.exp(-0.5 * ((d - z0) / (0.2 * _DOF_2044)) ** 2))
    base = np.floor(z0 / lc.step)
    coarse = sweep(np.arange(base - 20, base + 21) * lc.step)     # level C's own grid

    def at(x: float) -> Candidate:
        return Candidate(x, 1.0, 0.1, x - 5 * _DOF_2044, x + 5 * _DOF_2044, 0, 1.0, 0.1,
                         _DOF_2044, "C")

    kept = [at(z0 - 0.375 * _DOF_2044), at(z0 + 1.55 * _DOF_2044)]
    placed = place(kept, [coarse], lambda: _Textured(sweep), lc)
    assert abs(placed[0].distance - z0) < 0.1 * _DOF_2044


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_place_reads_no_notch_into_a_valley_before_a_neighbours_rising_flank(phase):
    """A picture whose stretch ends on an undetected neighbour's rising flank (1.2 DoF
    away, its candidate put 2 DoF away, like tuning seed 1042's): the valley between is not
    the picture's notch, since the texture test reads the two sides as two pictures. Placed
    within 0.1 DoF; read as a notch without that test, 0.6 DoF off at two of four phases."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: sum(90.0 * np.exp(-0.5 * ((d - z) / (0.3 * _DOF)) ** 2)
                                      for z in (z0, z0 + 1.2 * _DOF)))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    kept = [_at_c(z0), _at_c(z0 + 2.0 * _DOF)]
    placed = place(kept, [coarse], lambda: _Textured(sweep, 1.0), _LC)
    assert abs(placed[0].distance - z0) < 0.1 * _DOF


def test_place_corrects_a_vertex_the_notch_pushed_aside():
    z0, notch = 20.0 + 0.1 * _LC.step, 0.6
    sweep = _notched(z0, notch)
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    top = int(np.argmax(coarse.score))
    start = parabola_vertex(coarse.d, coarse.score, top)[0]
    assert abs(start - z0) > 0.25 * _DOF                  # the vertex alone misses the target
    (c,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


@settings(max_examples=20, deadline=None)
@given(st.floats(0.0, 1.0))
def test_place_reaches_a_notched_peaks_far_flank_beyond_its_stretch(phase):
    """A wide peak with a deep notch (flanks about 1.2 DoF apart): the level-C vertex sits on
    one flank, and the other's top is the last sample of the ±PLACE_HALF_DOF stretch, no
    interior maximum. Still rising there, the stretch is widened (PLACE_REACH_DOF) and the
    notch placed at its centre; without the widening, on the near flank 0.5 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 30.0 * (np.exp(-0.5 * ((d - z0) / (0.6 * _DOF)) ** 2)
                                          - 0.8 * np.exp(-0.5 * ((d - z0) / (0.3 * _DOF)) ** 2)))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    start = parabola_vertex(coarse.d, coarse.score, int(np.argmax(coarse.score)))[0]
    assert abs(start - z0) > 0.4 * _DOF
    (c,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


def _bump(d: np.ndarray, z: float, width_dof: float) -> np.ndarray:
    return np.exp(-0.5 * ((d - z) / (width_dof * _DOF)) ** 2)


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 6))
def test_place_puts_a_notch_below_zero_at_its_bottom_whatever_its_flanks(phase):
    """A notch below −2σ between flanks of unlike height (6σ and 2.6σ, as family seeds 1314
    and 1341 showed: 4.7σ/2.1σ, 5.1σ/3.1σ around −3.3σ, −3.7σ): the notch is the picture's
    deficit and places it. The centroid of the feature, pulled to the higher flank, put it up
    to 0.37 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 6.0 * _bump(d, z0 - 0.5 * _DOF, 0.25) - 6.5 * _bump(d, z0, 0.15)
                                  + 2.6 * _bump(d, z0 + 0.5 * _DOF, 0.25))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    start = float(coarse.d[int(np.argmax(coarse.score))])
    (c,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 6))
def test_place_puts_a_notch_between_its_tops_over_a_neighbours_tail(phase):
    """A notched peak 4 DoF from a brighter picture whose tail lies under its near flank
    (family seed 1277: about 4σ over two DoF): midway between the two tops, where the
    centroid of the feature, tail and all, lay up to one DoF toward the neighbour."""
    z0 = 20.0 + phase * _LC.step
    zn = z0 - 4.0 * _DOF
    sweep = _noise_free(lambda d: 40.0 * _bump(d, zn, 1.2)
                                  + 12.0 * (_bump(d, z0, 0.5) - 0.6 * _bump(d, z0, 0.15)))
    coarse = sweep(np.arange(0.0, 30.0 + 1e-9, _LC.step))
    near = np.abs(coarse.d - z0) < 1.2 * _DOF
    start = float(coarse.d[near][int(np.argmax(coarse.score[near]))])
    _, c = place([_at_c(zn), _at_c(start)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 6))
def test_place_puts_a_notch_between_its_own_flanks_not_a_neighbours_top(phase):
    """A notched picture with an unresolved neighbour 1.2 DoF away, whose top stands higher
    than the picture's far flank (family seed 1540: three maxima, the texture test reading
    the two highest as one picture). The notch is the deeper valley beside the highest top,
    and the picture is placed midway between its own flanks; midway between the two highest
    maxima it lay up to 0.75 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 30.0 * (_bump(d, z0, 0.5) - 0.5 * _bump(d, z0, 0.15))
                                  + 21.0 * _bump(d, z0 + 1.2 * _DOF, 0.4))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    near = np.abs(coarse.d - z0) < _DOF
    start = float(coarse.d[near][int(np.argmax(coarse.score[near]))])
    (c,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


@pytest.mark.parametrize(("side", "valley", "placed"), [
    ((4.4, 4.2, 8.0), 0.2, 20.0),      # a ripple on the tail
    ((4.4, 3.2, 8.0), 1.2, 20.0),      # a bump on the tail, below half the top
    ((8.4, 7.2, 11.0), 1.2, 19.25),    # a notch: two maxima of one picture
])
def test_place_reads_a_ripple_on_a_flank_as_no_second_maximum(side, valley, placed):
    """A faint picture's peak (top 14σ at 20) with a second local maximum on its flank at
    18.5. Over a valley 0.2σ deep it is a ripple, noise, not a notch's other flank: the
    picture is placed at its top (check seeds 1661, 1728: midway, 0.51 and 0.30 DoF off).
    Over a valley 1.2σ deep (past PLACE_VALLEY_SIGMA) it splits the top as a notch does,
    and the picture is placed midway between the two maxima, where the second stands at
    least half the top (one picture's flanks are alike); a 4.4σ bump past where the peak
    fell through half its height is on its tail, and the top places it (fresh check seed
    2101: a 5.3σ top paired with a 2.2σ bump, 0.76 DoF off)."""
    at = {float(v): 0.0 for v in range(0, 40)}
    at.update({18.0: 3.0, 18.5: side[0], 19.0: side[1], 19.5: side[2], 20.0: 14.0,
               20.5: 8.0, 21.0: 4.0})
    assert min(side[0], 14.0) - side[1] == pytest.approx(valley)
    sweep = _Sweeper(at, 1_000_000)
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    (c,) = place([_at_c(20.0)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - placed) < 0.05 * _DOF


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 6))
def test_place_puts_a_flat_topped_notch_at_its_centroid(phase):
    """A notch (two level-C peaks of one picture) that the finer sweep shows as one tilted
    plateau, a single maximum at its higher edge: neither notch rule applies, and the
    centroid of the whole feature places it, where the vertex of its maximum lay ~0.5 DoF
    off."""
    z0 = 20.0 + phase * _LC.step

    def sweep(ds):
        d = np.asarray(ds, dtype=float)
        u = (d - z0) / _DOF
        return _curve(d, (10.0 + 2.0 * u) * np.exp(-((u / 0.6) ** 8)))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    c = _at_c(z0)
    c.kind = "notch"
    (c,) = place([c], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


def test_place_stays_on_its_side_of_a_neighbour_and_leaves_other_levels_alone():
    z0, z1 = 20.0, 20.0 + 2.0 * _DOF
    sweep = _notched(z0, 0.5, (z1,))
    coarse = sweep(np.arange(10.0, 40.0 + 1e-9, _LC.step))
    b = _at_c(35.0)
    b.level = "B"
    got = place([_at_c(z0 + 0.3), _at_c(z1 - 0.3), b], [coarse], lambda: _Textured(sweep),
                _LC)
    assert abs(got[0].distance - z0) < 0.25 * _DOF and abs(got[1].distance - z1) < 0.25 * _DOF
    assert got[0].distance < (z0 + z1) / 2 < got[1].distance
    assert got[2].distance == 35.0


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_place_reads_a_texture_difference_within_its_noise_as_one_picture(phase):
    """A notched picture (flanks ~0.75 DoF apart) whose texture test reads 0.215 ± 0.217,
    as fresh check seed 1965's faint picture did (flanks of 3.8σ and 5.3σ): above
    NOTCH_MAX_DIFFERENCE but within its noise of one picture, so placed at the notch's
    centre; the same reading free of noise is two pictures, placed on a flank's top (read
    by its value alone, as before, both were: 0.3 DoF off)."""
    z0 = 20.0 + phase * _LC.step
    sweep = _notched(z0, 0.9)
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    start = float(coarse.d[int(np.argmax(coarse.score))])
    (noisy,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep, 0.215, 0.217), _LC)
    (sure,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep, 0.215, 0.0), _LC)
    assert abs(noisy.distance - z0) < 0.1 * _DOF
    assert abs(sure.distance - z0) > 0.25 * _DOF


def test_place_puts_a_split_peak_of_two_textures_on_its_higher_top():
    """A peak whose top splits in two at the finer step: one picture's notch (the texture
    test reads 0) is placed at its centre, an unresolved pair of pictures (it reads 1) on
    its brighter member, not between the two."""
    z0, z1 = 20.0, 20.0 + 0.7 * _DOF
    sweep = _noise_free(lambda d: 30.0 * np.exp(-0.5 * ((d - z0) / (0.25 * _DOF)) ** 2)
                                  + 22.0 * np.exp(-0.5 * ((d - z1) / (0.25 * _DOF)) ** 2))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    start = float(coarse.d[int(np.argmax(coarse.score))])
    (one,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep, 0.0), _LC)
    (two,) = place([_at_c(start)], [coarse], lambda: _Textured(sweep, 1.0), _LC)
    assert z0 + 0.15 * _DOF < one.distance < z1      # between both tops
    assert abs(two.distance - z0) < 0.1 * _DOF        # the brighter top's vertex


def test_place_sweeps_nothing_without_a_level_c_picture():
    def refuse():
        raise AssertionError("no level-C picture: nothing to sweep")
    b = _at_c(5.0)
    b.level = "B"
    coarse = _curve(np.arange(0.0, 10.0, 1.0), np.zeros(10))
    assert place([b], [coarse], refuse, _LC)[0].distance == 5.0


# ---- shoulders: a fainter picture on a brighter one's flank, its valley sampled again ------

def _pair_sweep(faint: float, sep_dof: float):
    def sweep(ds: np.ndarray) -> SplitCurve:
        d = np.asarray(ds, dtype=float)
        s = (40.0 * np.exp(-0.5 * (d / (0.4 * _DOF)) ** 2)
             + faint * np.exp(-0.5 * ((d - sep_dof * _DOF) / (0.4 * _DOF)) ** 2))
        return _curve(d, s)
    return sweep


def test_sharpen_recovers_a_shoulder_the_coarse_grid_straddles():
    sweep, k = _pair_sweep(10.0, 1.75), 4.0
    coarse_both = sharp_both = 0
    phases = np.linspace(0.0, 1.0, 21)
    for phase in phases:
        c = sweep(np.arange(-10.0, 14.0, _LC.step) + phase * _LC.step)
        coarse_both += len(features(c, c.noise(), k, _DOF)) == 2
        s = sharpen(c, sweep, _LC.step, k)
        found = features(s, s.noise(), k, _DOF)
        sharp_both += len(found) == 2
        assert s.d.size - c.d.size <= 4                    # a shoulder's top and valley only
    assert coarse_both <= 0.25 * phases.size                # the grid's phase decides, coarse
    assert sharp_both >= 0.9 * phases.size


def test_sharpen_samples_a_flank_that_flattens_and_steepens_again():
    """A narrow fainter picture (a third of the brighter's height, 1.5 DoF out on its
    flank, both far above the noise as in the signal regime) often shows no maximum on
    level C's grid, only a flank that flattens and then steepens again (family seed 1395).
    Sampling such a flattening at half the step finds both pictures at 18 of 21 grid
    phases; the top-and-valley sharpening alone at 9."""
    k = 4.0
    sweep = _noise_free(lambda d: 180.0 * _bump(d, 0.0, 0.7) + 60.0 * _bump(d, 1.5 * _DOF, 0.2))
    phases = np.linspace(0.0, 1.0, 21)
    both = 0
    for phase in phases:
        c = sweep(np.arange(-10.0, 14.0, _LC.step) + phase * _LC.step)
        s = sharpen(c, sweep, _LC.step, k)
        both += len(features(s, s.noise(), k, _DOF)) == 2
        assert s.d.size - c.d.size <= 8                     # a few samples, not the flank
    assert both >= 16


def test_sharpen_sweeps_nothing_for_a_lone_peak_or_a_clear_pair():
    def refuse(ds):
        raise AssertionError("nothing to sharpen")
    for faint in (0.0, 40.0):                               # alone; a pair far apart and equal
        c = _pair_sweep(faint, 4.0)(np.arange(-10.0, 14.0, _LC.step))
        assert sharpen(c, refuse, _LC.step, 4.0) is c


def test_sharpen_finds_the_bottom_of_a_dip_the_grid_straddles():
    """A sub-Poisson dip 0.4 DoF wide (Gaussian σ 0.17 DoF, 9σ deep) between two grid
    samples reads about 3σ: its neighbours a quarter DoF away are sampled and show it."""
    k = 4.0
    sweep = _noise_free(lambda d: -9.0 * np.exp(-0.5 * ((d - 20.0) / (0.17 * _DOF)) ** 2))
    c = sweep(np.arange(10.0, 30.0, _LC.step) + 0.5 * _LC.step)   # straddling its bottom
    assert not features(c, c.noise(), k, _DOF)
    s = sharpen(c, sweep, _LC.step, k)
    assert s.d.size - c.d.size <= 4                     # the two minima's neighbours only
    assert [f.kind for f in features(s, s.noise(), k, _DOF)] == ["dip"]


# ---- the verdict: features of the stretches level C swept, joined where they meet ---------

def test_verdict_finds_a_picture_where_two_stretches_meet():
    """Two candidates' stretches share the sample a picture peaks at: it is a maximum of
    neither alone (a rising end, a falling start), and of both joined."""
    step = _LC.step

    def stretch(lo: float, hi: float) -> SplitCurve:
        d = np.arange(lo, hi + step / 2, step)
        return _curve(d, 30.0 * np.exp(-0.5 * ((d - 10.0) / _DOF) ** 2))

    a, b = stretch(0.0, 10.0), stretch(10.0, 20.0)
    assert features(a, np.ones_like(a.d), 4.0, _DOF) == []
    assert features(b, np.ones_like(b.d), 4.0, _DOF) == []
    joined = stretches([b, a], step)
    assert len(joined) == 1 and np.all(np.diff(joined[0].d) > 0)     # the shared sample once
    lb = Level("B", 50, 1_000_000, 2 * _DOF, 4 * _DOF)
    got = verdict([(_at_c(5.0), a), (_at_c(15.0), b)], 4.0, _LC, lb)
    assert [c.level for c in got] == ["C"] and abs(got[0].distance - 10.0) < 0.05


@pytest.mark.parametrize(("dip_at", "right_dip", "levels"), [
    (18.0, 30.0, ["B", "C"]),       # a neighbour's, 1 detection DoF off: the detection kept
    (11.0, 30.0, ["C"]),            # at the vertex: the candidate's own picture
    (18.0, 18.5, ["C"]),            # at the candidate's dip: the picture it flanks
])
def test_verdict_keeps_a_detection_whose_stretch_holds_only_a_neighbours_feature(
        dip_at, right_dip, levels):
    """A 50σ detection whose own picture level C cannot show (an unresolved notch) and whose
    stretch holds a neighbour's significant dip one detection depth of field away (check
    seeds 1365 and 1598: 55σ and 43σ detections, neighbours 0.9 and 1.2 DoF off): the
    neighbour's feature is not its picture, and the detection is kept at its own depth."""
    lb = Level("B", 50, 1_000_000, 2 * _DOF, 4 * _DOF)            # detection DoF: 8
    d = np.arange(0.0, 24.0 + 1e-9, _LC.step)
    curve = _curve(d, -12.0 * _bump(d, dip_at, 0.15))
    cand = Candidate(10.0, 50.0, 1.0, -10.0, right_dip, 0, 50.0, half_widths=(3.0, 3.0),
                     support=(6.0, 14.0))
    got = verdict([(cand, curve)], 4.0, _LC, lb)
    assert [c.level for c in got] == levels
    assert abs(got[levels.index("C")].distance - dip_at) < 0.1
    if "B" in levels:
        assert got[0].distance == 10.0


def test_stretches_more_than_a_step_apart_stay_apart():
    step = _LC.step
    a = _curve(np.arange(0.0, 5.0, step), np.zeros(5))
    b = _curve(np.arange(6.5, 9.0, step), np.zeros(3))
    assert [len(c.d) for c in stretches([a, b], step)] == [5, 3]


class _Sweeper:
    """Level C on a noise-free curve given at whole steps (linear between them)."""

    def __init__(self, at: dict[float, float], n_rays: int) -> None:
        self.at, self.n_rays = at, n_rays

    def __call__(self, ds: np.ndarray) -> SplitCurve:
        ds = np.asarray(ds, dtype=float)
        x = np.array(sorted(self.at))
        return _curve(ds, np.interp(ds, x, [self.at[v] for v in x]))


def test_resolve_sharpens_a_shoulder_that_only_the_final_threshold_rejects():
    """A shoulder 5.6/√2 = 3.96σ above the valley towards a brighter peak clears detection's
    threshold (3.8σ) but not the final one (4.2σ): resolve samples it again all the same."""
    at = {float(v): 0.0 for v in range(-5, 30)}
    at.update({8.0: 10.0, 9.0: 25.0, 10.0: 30.0, 11.0: 20.0, 12.0: 8.0, 13.0: 13.6, 14.0: 2.0})
    sw = _Sweeper(at, 1000)
    lb = Level("B", 50, 1000, 2 * _DOF, 4 * _DOF)
    cand = Candidate(10.0, 30.0, 1.0, 0.0, 20.0, 0, 30.0, support=(8.0, 14.0))
    ((_, alone),) = resolve([cand], [], lambda n: sw, lb, _LC, 3.8)
    ((_, final),) = resolve([cand], [], lambda n: sw, lb, _LC, 3.8, lambda m: 4.2)
    half = _LC.step / 2
    assert not np.any(np.isclose(alone.d % _LC.step, half))
    assert np.any(np.isclose(final.d, 13.0 - half)) and np.any(np.isclose(final.d, 13.0 + half))


def test_resolve_probes_again_with_every_ray_where_the_probe_hints():
    """Significance grows about as the rays: a peak 5.5 above a flat base (σ = 1 at every
    sample: a prominence of 5.5/√2 = 3.9σ) in a probe of half the rays, short of k = 5 and
    past the hint 5·√½ = 3.5, stands at 7.8σ with all of them. The probe is made again with
    every ray, and level C goes on; at 3 (2.1σ) it is let be."""
    lb = Level("B", 50, 1000, 2 * _DOF, 4 * _DOF)
    lc = Level("C", 200, 2 * PROBE_RAYS, _DOF / 2, _DOF)
    cand = Candidate(10.0, 30.0, 1.0, 0.0, 20.0, 0, 30.0, support=(8.0, 12.0))
    for z_probe, swept_again in ((5.5, True), (3.0, False)):
        made = []

        def sweeper(n, z_probe=z_probe, made=made):
            n_rays = 2 * PROBE_RAYS if n is None else min(n, 2 * PROBE_RAYS)
            made.append(n_rays)
            at = {float(v): 0.0 for v in range(-5, 30)}
            at[10.0] = z_probe * n_rays / PROBE_RAYS       # σ = 1 at any ray count
            return _Sweeper(at, n_rays)
        ((_, curve),) = resolve([cand], [], sweeper, lb, lc, 5.0)
        assert (curve.score.max() > 5.0) == swept_again
        assert (2 * PROBE_RAYS in made) == swept_again


def test_resolve_probes_the_next_candidate_where_the_strongest_shows_nothing(monkeypatch):
    """With two candidates probed (PROBE_CANDIDATES, 1 by default for its cost):
    detection's strongest candidate (30σ) shows level C nothing, as a smooth picture does at
    fine pixels (fresh check seed 1958's colour wheel), while the second (20σ) shows a
    peak: level C is not blind, and every candidate is swept with every ray. With one probe
    it is judged blind, and the pair that only level C resolves is never looked at."""
    monkeypatch.setattr(refine, "PROBE_CANDIDATES", 2)
    lb = Level("B", 50, 1000, 2 * _DOF, 4 * _DOF)
    lc = Level("C", 200, 2 * PROBE_RAYS, _DOF / 2, _DOF)
    cands = [Candidate(10.0, 30.0, 1.0, 0.0, 20.0, 0, 30.0, support=(8.0, 12.0)),
             Candidate(40.0, 20.0, 1.0, 30.0, 50.0, 0, 20.0, support=(38.0, 42.0)),
             Candidate(70.0, 10.0, 1.0, 60.0, 80.0, 0, 10.0, support=(68.0, 72.0))]
    made = []

    def sweeper(n):
        n_rays = 2 * PROBE_RAYS if n is None else min(n, 2 * PROBE_RAYS)
        made.append(n_rays)
        at = {float(v): 0.0 for v in range(-5, 90)}
        at[40.0] = 30.0 * n_rays / PROBE_RAYS           # only the second shows a picture
        return _Sweeper(at, n_rays)

    got = resolve(cands, [], sweeper, lb, lc, 5.0)
    curves = {c.distance: curve for c, curve in got if c.region == 0}
    assert all(curves[x] is not None for x in (10.0, 40.0, 70.0))
    assert curves[40.0].score.max() > 30.0                 # swept again with every ray
    assert 2 * PROBE_RAYS in made


def _two_peaks(d: np.ndarray) -> np.ndarray:
    """A bright picture at 10 and a broad one at 36, whose flank still rises at 32."""
    return (30.0 * np.exp(-0.5 * ((d - 10.0) / 2.0) ** 2)
            + 20.0 * np.exp(-0.5 * ((d - 36.0) / 3.0) ** 2))


def test_resolve_extends_a_tail_still_rising_at_its_reach_to_the_picture_beyond():
    """A candidate's span ends at 16 and its tails reach :data:`TAIL_REACH_DOF` detection
    depths of field (16) further, to 32, where a second picture's flank still rises at 8σ
    (fresh check seed 2679: a 32 %-share picture there was missed). The tail is swept on to
    that picture's top at 36 and stops once it falls, far short of the active stretch's
    end."""
    lb = Level("B", 50, 1000, 2 * _DOF, 4 * _DOF)
    assert 12.0 + 0.5 * lb.depth_of_field + TAIL_REACH_DOF * lb.depth_of_field == 32.0
    sw = _Sweeper({float(v): float(_two_peaks(np.array(v))) for v in range(-100, 101)}, 1000)
    cand = Candidate(10.0, 30.0, 1.0, 0.0, 20.0, 0, 30.0, support=(8.0, 12.0))
    got = resolve([cand], [(-100.0, 100.0)], lambda n: sw, lb, _LC, 5.0)
    (tail,) = [curve for c, curve in got if c.region == -2 and curve.d.max() > 16.0]
    top = int(np.argmax(tail.score))
    assert 0 < top < tail.d.size - 1 and tail.d[top] == pytest.approx(36.0)
    n_ext = int(np.ceil(TAIL_EXTEND_DOF * lb.depth_of_field / _LC.step))
    assert tail.d.max() <= 36.0 + n_ext * _LC.step


def test_extend_rising_leaves_falling_ends_taken_samples_and_limits_alone():
    """Only an end that stands above ``k`` σ and rises outwards is swept on; never into a
    sample another curve holds, nor past the limits."""
    sweep = _noise_free(_two_peaks)
    rising = sweep(np.arange(26.0, 33.0))               # up the flank of the peak at 36
    whole = sweep(np.arange(2.0, 19.0))                 # the peak at 10, ends in its tails
    far_side = sweep(np.arange(13.0, 30.0))             # its far side, up to 30 (below 5)
    assert extend_rising(whole, sweep, 1.0, 5.0, set(), (-100, 100), 4) is whole
    assert far_side.score[-1] < 5.0 < far_side.score[0]
    assert extend_rising(far_side, sweep, 1.0, 5.0, set(), (-100, 100), 4).d.min() == 9.0
    assert extend_rising(rising, sweep, 1.0, 5.0, set(), (-100, 100), 4).d.max() > 36.0
    assert extend_rising(rising, sweep, 1.0, 5.0, {34}, (-100, 100), 4).d.max() == 33.0
    assert extend_rising(rising, sweep, 1.0, 5.0, set(), (-100, 35.0), 4).d.max() == 35.0


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_place_samples_on_past_a_side_still_above_half_its_top(phase):
    """A broad flat-topped peak (full width at half height 2 DoF, its top tilted so that
    its highest sample lies on the right) whose level-C candidate lies 0.3 DoF before it:
    the placement stretch ends 0.7 DoF past the picture, on a side still above half the top
    (like fresh check seed 2222's). The stretch is sampled on to that side's half-height
    crossing, and the picture placed midway between the crossings, within 0.1 DoF;
    extrapolating at most half a step past the stretch, it fell back to the top's vertex."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 16.0 * np.exp(-0.5 * ((d - z0) / (0.95 * _DOF)) ** 8)
                        * (1 + 0.04 * (d - z0) / _DOF))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    (c,) = place([_at_c(z0 - 0.3 * _DOF)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.1 * _DOF


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 8, endpoint=False))
def test_place_reads_a_notch_from_scores_not_from_a_bump_in_their_noise(phase):
    """One smooth peak (100σ at its top) whose noise σ is 1.5 times larger over a band 0.2-0.7
    DoF before it (σ grows with the structure a refocused image shows; fresh check seed
    2470's 60σ top had such a band): the significances ``s/σ`` dip there and rise again past
    it, but the scores rise steadily to the top, so there is no notch. Placed within 0.05 DoF
    (midway between its half-height depths); with the valley read from the significances
    alone, 6 of these 8 phases were placed at that band, 0.37-0.50 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(
        lambda d: 10.0 * _bump(d, z0, 1.0),
        lambda d: 0.1 * (1 + 0.5 * np.exp(-0.5 * ((d - z0 + 0.45 * _DOF) / (0.2 * _DOF)) ** 8)))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    (c,) = place([_at_c(z0)], [coarse], lambda: _Textured(sweep), _LC)
    assert abs(c.distance - z0) < 0.05 * _DOF


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 8, endpoint=False))
def test_place_reads_no_notch_from_scores_a_neighbours_flank_outshines(phase):
    """A picture 1.5 DoF from a brighter neighbour (like check seed 2432's), its σ 2.5 times
    larger at its top than on the neighbour's flank, and a texture test that cannot tell the
    two apart: the scores dip between them, but the neighbour's rising flank, the end of
    the picture's stretch, stands more significant than the top, so the significances show
    no valley. No notch: placed within 0.1 DoF; with the valley read from the scores alone,
    4 of these 8 phases were placed in that valley, 0.45 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 30.0 * _bump(d, z0 - 1.5 * _DOF, 0.45) + 10.0 * _bump(d, z0, 0.5),
                        lambda d: 0.1 * (1 + 1.5 * _bump(d, z0, 0.3)))
    coarse = sweep(np.arange(10.0, 30.0 + 1e-9, _LC.step))
    placed = place([_at_c(z0 - 1.5 * _DOF), _at_c(z0)], [coarse], lambda: _Textured(sweep),
                   _LC)
    assert abs(placed[1].distance - z0) < 0.1 * _DOF


@pytest.mark.parametrize("phase", np.linspace(0.0, 1.0, 8, endpoint=False))
def test_place_reads_no_notch_into_a_valley_before_a_brighter_neighbours_flank(phase):
    """A narrow picture (100σ at its top) 2.3 DoF from a broad neighbour three times as
    bright (like fresh check seed 2789's), with a texture test that cannot tell the two
    apart: between them the scores dip and rise again within 0.75 DoF of the top, on up
    to the neighbour's top, above the picture's own. That rise is the neighbour's flank, not
    the far side of a notch: placed within 0.1 DoF; read as a notch, 4 of these 8 phases
    were placed in the valley, 0.56 DoF off."""
    z0 = 20.0 + phase * _LC.step
    sweep = _noise_free(lambda d: 30.0 * _bump(d, z0 - 2.3 * _DOF, 1.0) + 10.0 * _bump(d, z0, 0.3),
                        lambda d: np.full_like(d, 0.1))
    coarse = sweep(np.arange(5.0, 30.0 + 1e-9, _LC.step))
    placed = place([_at_c(z0 - 2.3 * _DOF), _at_c(z0)], [coarse], lambda: _Textured(sweep),
                   _LC)
    assert abs(placed[1].distance - z0) < 0.1 * _DOF
