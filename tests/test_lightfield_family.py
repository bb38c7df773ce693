"""The light-field family: seeded, within the issue's ranges, truth consistent with the rays;
the one depth-matching rule and the 99 % window."""

from __future__ import annotations

import json

import numpy as np
import pytest

from paraxial.lightfield import draw_spec, make_field, noise_lightfield
from paraxial.lightfield.family import HALF_ANGLE, NEAREST_DEPTH, SEPARATION_DOF, WIDTH
from paraxial.lightfield.finder import ray_geometry
from paraxial.lightfield.naive import calibrate_noise_scale, naive_curve, naive_detect, threshold
from paraxial.lightfield.truth import (
    WINDOW_FRACTION,
    depth_errors,
    holding_window,
    match_depths,
    pairing_radius,
)

SPECS = [draw_spec(s) for s in range(300)]


def test_same_seed_same_field():
    a, b = make_field(draw_spec(5, n_rays_range=(20_000, 40_000))), make_field(
        draw_spec(5, n_rays_range=(20_000, 40_000)))
    np.testing.assert_array_equal(a.lightfield.rays.x, b.lightfield.rays.x)
    assert a.truth == b.truth


def test_specs_cover_the_ranges():
    n = [len(s.pictures) for s in SPECS]
    assert set(n) == set(range(9))
    angles = np.concatenate([s.half_angles for s in SPECS])
    assert HALF_ANGLE[0] <= angles.min() < 0.012 and 0.25 < angles.max() <= HALF_ANGLE[1]
    widths = np.concatenate([s.widths for s in SPECS])
    assert WIDTH[0] <= widths.min() < 0.0025 and 0.017 < widths.max() <= WIDTH[1]
    d = np.concatenate([s.distances for s in SPECS])
    assert (d < 0).any() and (d > 0).any()
    assert np.abs(d).min() >= NEAREST_DEPTH[0] * 0.999
    assert np.abs(d).max() <= NEAREST_DEPTH[1] + 1e-12
    seps = np.concatenate([s.separations_dof for s in SPECS])
    assert seps.min() >= SEPARATION_DOF[0] * 0.999 and seps.max() > 20
    shares = np.concatenate([s.shares for s in SPECS])
    assert shares.min() >= 0.05 - 1e-12 and shares.max() == pytest.approx(1.0)
    assert {s.layout for s in SPECS} == {"noise", "concentric", "offset", "side by side"}
    assert {law for s in SPECS for law in s.laws} == {"reference", "uniform"}
    assert all(500_000 <= s.n_rays <= 10_000_000 for s in SPECS)


def test_side_by_side_pictures_do_not_overlap():
    for s in SPECS:
        if s.layout != "side by side" or len(s.pictures) < 2:
            continue
        order = np.argsort([o[0] for o in s.offsets])
        x = np.array([s.offsets[i][0] for i in order])
        w = np.array([s.widths[i] for i in order])
        assert np.all(x[1:] - w[1:] / 2 > x[:-1] + w[:-1] / 2)


def test_truth_matches_the_rays():
    f = make_field(draw_spec(3, n_rays_range=(60_000, 60_000)))
    assert sum(t.n_rays for t in f.truth) == len(f.lightfield) == 60_000
    assert sorted(t.distance for t in f.truth) == sorted(f.spec.distances)
    assert f.lightfield.rays.x.dtype == np.float32


def test_match_depths_one_to_one_within_each_radius():
    pairs = match_depths([0.0, 0.011, 0.5], [0.01, 0.012, 0.3], radius=0.05)
    assert sorted((i, j) for i, j, _ in pairs) == [(0, 0), (1, 1)]
    assert match_depths([1.0], [0.0], radius=0.5) == []
    # one found depth between two pictures pairs with one of them only
    assert len(match_depths([0.5], [0.0, 1.0], radius=[0.6, 0.6])) == 1
    r = pairing_radius([0.0, 1.0, 5.0], 10.0)
    assert r == [0.5, 0.5, 2.0]
    err = depth_errors([0.02, 0.98], [0.0, 1.0, 5.0], r)
    assert err[0] == pytest.approx(0.02) and err[1] == pytest.approx(0.02)
    assert np.isnan(err[2])
    with pytest.raises(ValueError, match="radius"):
        match_depths([0.0], [0.0], radius=-1.0)


def test_holding_window_ignores_one_wild_ray():
    gen = np.random.default_rng(0)
    x, y = gen.normal(0, 1e-3, 10_000), gen.normal(0, 1e-3, 10_000)
    w0 = holding_window(x, y)
    x[5] = 1e6
    w1 = holding_window(x, y)
    assert w1.width == pytest.approx(w0.width, rel=0.01)
    inside = (np.abs(x - w0.center_x) < w0.width / 2) & (np.abs(y - w0.center_y) < w0.width / 2)
    assert inside.mean() >= WINDOW_FRACTION - 0.01
    with pytest.raises(ValueError, match="no positional spread"):
        holding_window(np.zeros(10), np.zeros(10))


def test_naive_threshold_holds_on_pure_noise():
    """The Poisson z-scores of pure noise have unit spread, so the Bonferroni threshold over the
    sweep keeps the false alarms rare (independent check: none on these four fields)."""
    curves = []
    for s in range(4):
        lf = noise_lightfield(150_000, rng=s)
        geo = ray_geometry(lf)
        curves.append(naive_curve(lf, geo.d_range, geo.window, n_steps=40, n_pixels=64,
                                  full_noise=True))
    scale = calibrate_noise_scale(curves)
    assert 0.7 < scale < 1.3
    k = threshold(0.01, 40, max(scale, 1.0))
    assert not any(naive_detect(c, k) for c in curves)


def test_naive_noise_at_peaks_only_detects_the_same():
    """The naive sweep computes σ only at peaks and bases; the detections equal those with σ
    at every step."""
    import skimage.data

    from paraxial.lightfield import synthesize

    lf, truth = synthesize([np.asarray(skimage.data.coffee())[::4, ::4]], [-0.0289],
                           n_rays=200_000, rng=11, widths=0.008, max_angle=0.2)
    geo = ray_geometry(lf)
    kw = dict(n_steps=41, n_pixels=64)
    lazy = naive_curve(lf, (-0.04, -0.02), geo.window, **kw)
    full = naive_curve(lf, (-0.04, -0.02), geo.window, full_noise=True, **kw)
    np.testing.assert_array_equal(lazy.score, full.score)
    k = threshold(0.01, 41)
    found = naive_detect(full, k)
    assert naive_detect(lazy, k) == found
    assert len(found) == 1 and abs(found[0].distance - truth[0].distance) < 5e-4


def _row(truth, finder_hit, naive_hit, dof=1.0):
    return {"truth": truth, "naive_dof": dof, "finder": {"hit": finder_hit},
            "naive": {"hit": naive_hit}}


def test_groups_chain_pictures_closer_than_the_group_gap():
    from compare.parts.light_field.family import GROUP_DOF, groups
    dof = 0.01
    t = [0.0, 0.9 * GROUP_DOF * dof, 0.5, 1.8 * GROUP_DOF * dof, 0.5 + 1.01 * GROUP_DOF * dof]
    assert groups(t, dof) == [[0, 1, 3], [2], [4]]     # a chain of two close gaps; one just too far
    assert groups([], dof) == []


def test_group_recall_credits_the_other_member_of_an_unresolved_pair():
    from compare.parts.light_field.family import group_recall_of_naive, summarise
    # naive finds the first of a close pair, the finder the second; far pictures both find
    swapped = _row([0.0, 1.5, 10.0], [False, True, True], [True, False, True])
    missed = _row([0.0, 1.5, 10.0], [False, False, True], [True, False, True])
    assert group_recall_of_naive([swapped]) == 1.0
    assert group_recall_of_naive([missed]) == 0.5
    for r in (swapped, missed):                     # the per-picture figure counts both as misses
        r.update(n_pictures=3, separation_dof=[1.5, 1.5, 8.5], shares=[0.3] * 3)
        for who in ("finder", "naive"):
            r[who].update(found=[], spurious=0, error=[np.nan] * 3, seconds=0.0, dof=[np.nan] * 3)
    assert summarise([swapped])["recall_of_naive"] == 0.5


def test_run_family_in_parallel_gives_the_same_rows_in_the_same_order():
    from compare.parts.light_field.family import run_family

    cal = {"k": 3.9}
    kw = dict(cache=None, n_rays_range=(40_000, 60_000), calibration=cal)
    one = run_family([4, 1], **kw)
    two = run_family([4, 1], workers=2, **kw)

    def strip(row):       # all but the timings, as JSON (NaN errors compare equal as text)
        return json.dumps({k: v for k, v in row.items() if k not in ("finder", "naive")} | {
            side: {k: v for k, v in row[side].items() if k != "seconds"}
            for side in ("finder", "naive")}, sort_keys=True, default=str)

    assert [r["seed"] for r in two["rows"]] == [4, 1]
    assert [strip(r) for r in two["rows"]] == [strip(r) for r in one["rows"]]


def test_field_spec_derives_the_depth_of_field_and_builds_its_field():
    from paraxial.lightfield import field_spec

    # 10 mm over 200 px = 50 µm pixels; reference law r.m.s. slope 0.1/√6 rad
    dof = 50e-6 / (0.1 / np.sqrt(6.0))
    s = field_spec(7, 40_000, ("coins", "moon"), (-0.02, -0.02 - 2 * dof),
                   widths=(0.01, 0.01), half_angles=(0.1, 0.1), laws=("reference",) * 2,
                   shares=(0.75, 0.25))
    assert s.finest_dof == pytest.approx(dof, rel=1e-12)
    assert s.separations_dof == pytest.approx((2.0,))
    assert s.layout == "concentric" and s.offsets == ((0.0, 0.0), (0.0, 0.0))
    f = make_field(s)
    assert len(f.lightfield) == 40_000
    got = {t.name: (t.distance, t.n_rays) for t in f.truth}   # truth comes sorted by depth
    assert got == {"coins #1": (-0.02, 30_000), "moon #2": (-0.02 - 2 * dof, 10_000)}
    off = field_spec(7, 100, ("coins",), (0.01,), widths=(0.01,), half_angles=(0.1,),
                     laws=("uniform",), shares=(1.0,), offsets=((0.002, 0.0),))
    # extent 2·2 mm + 10 mm = 14 mm; uniform law r.m.s. tan(0.1)/2
    assert off.layout == "offset"
    assert off.finest_dof == pytest.approx(0.014 / 200 / (np.tan(0.1) / 2), rel=1e-12)


@pytest.mark.parametrize(("change", "message"), [
    ({"pictures": ("coins", "nope")}, "pictures must be from PICTURES"),
    ({"distances": (0.01,)}, "distances must have one entry per picture"),
    ({"distances": (0.01, 0.0)}, "distances must be non-zero"),
    ({"widths": (0.01, -1.0)}, "widths must be > 0"),
    ({"half_angles": (0.1, 2.0)}, "half_angles must be below"),
    ({"laws": ("reference", "flat")}, "laws must be from"),
    ({"shares": (0.5, 0.6)}, "shares must sum to 1"),
    ({"n_rays": 0}, "n_rays"),
])
def test_field_spec_refuses_bad_input_by_name(change, message):
    from paraxial.lightfield import field_spec

    kw = {"seed": 1, "n_rays": 1000, "pictures": ("coins", "moon"), "distances": (0.01, 0.02),
          "widths": (0.01, 0.01), "half_angles": (0.1, 0.1), "laws": ("reference",) * 2,
          "shares": (0.5, 0.5)} | change
    with pytest.raises(ValueError, match=message):
        field_spec(**kw)
