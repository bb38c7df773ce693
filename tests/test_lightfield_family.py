"""The light-field family: seeded, within the issue's ranges, truth consistent with the rays;
the one depth-matching rule and the 99 % window."""

from __future__ import annotations

import json

import numpy as np
import pytest

from paraxial.lightfield import draw_spec, make_field, noise_lightfield
from paraxial.lightfield.family import (
    HALF_ANGLE,
    NEAREST_DEPTH,
    REALISM_OFF,
    SEPARATION_DOF,
    WIDTH,
    FieldSpec,
)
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
    for realism in (False, True):       # seed 3 draws stray light (10.8 %) when realism is on
        f = make_field(draw_spec(3, n_rays_range=(60_000, 60_000), realism=realism))
        assert len(f.lightfield) == 60_000
        stray = len(f.lightfield) - sum(t.n_rays for t in f.truth)
        p = f.spec.stray_share
        assert p > 0 if realism else p == 0
        assert abs(stray - 60_000 * p) <= 4 * np.sqrt(60_000 * p * (1 - p)), (stray, p)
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


# --- realism: stray light, a finite exit pupil, vignetting, lenslet positions ------------


def _within_binomial(k: int, n: int, p: float, z: float = 4.0) -> bool:
    return abs(k - n * p) <= z * np.sqrt(n * p * (1 - p))


def test_realism_leaves_every_other_drawn_parameter_as_it_was():
    """The realism comes from a generator of its own: with it off, a spec is the one with it
    on less its realism fields, and its dict (the naive cache's key) has the old keys only."""
    import dataclasses

    old_keys = {f.name for f in dataclasses.fields(FieldSpec)} - set(REALISM_OFF)
    for s, spec in enumerate(SPECS):
        off = draw_spec(s, realism=False)
        # as JSON (a noise member's finest_dof is NaN, which no float equals)
        assert json.dumps(off.to_dict()) == json.dumps(
            dataclasses.replace(spec, **REALISM_OFF).to_dict())
        assert set(off.to_dict()) == old_keys and off.realism == {}
        assert set(spec.to_dict()) == old_keys | set(spec.realism)


def test_realism_features_are_drawn_at_their_rates_and_in_their_ranges():
    from paraxial.lightfield import family as fam

    pics = [s for s in SPECS if s.pictures]
    assert all(s.realism == {} for s in SPECS if not s.pictures)   # noise members: none
    n = len(pics)
    stray = [s for s in pics if s.stray_share > 0]
    tilted = [s for s in pics if s.pupil_distance is not None]
    vign = [s for s in tilted if s.acceptance is not None]
    lens = [s for s in pics if s.lenslet_pitch is not None]
    # the share is uniform on [0, 0.2], so "on" is P_STRAY (a zero share has probability 0)
    assert _within_binomial(len(stray), n, fam.P_STRAY)
    assert _within_binomial(len(tilted), n, fam.P_PUPIL)
    assert _within_binomial(len(vign), len(tilted), fam.P_VIGNETTE)
    assert _within_binomial(len(lens), n, fam.P_LENSLET)
    assert not any(s.acceptance is not None for s in pics if s.pupil_distance is None)
    for s in stray:
        spread = s.stray_spread / (2 * fam.reach(s.offsets, s.widths))
        assert fam.STRAY_SPREAD[0] * 0.999 <= spread <= fam.STRAY_SPREAD[1] * 1.001
    shares = np.array([s.stray_share for s in stray])
    assert fam.STRAY_SHARE[0] < shares.min() < 0.02 and 0.18 < shares.max() < fam.STRAY_SHARE[1]
    # the pupil beyond every picture, its tilt at the extent's edge for the nearest over the
    # mean half-angle in PUPIL_TILT, on both sides
    for s in tilted:
        z = s.pupil_distance - np.asarray(s.distances)
        assert np.all(z > 0) or np.all(z < 0)
        extent = 2 * max(max(abs(o[0]), abs(o[1])) + w / 2
                         for o, w in zip(s.offsets, s.widths, strict=True))
        tilt = extent / 2 / np.min(np.abs(z)) / np.mean(s.half_angles)
        assert fam.PUPIL_TILT[0] * 0.999 <= tilt <= fam.PUPIL_TILT[1] * 1.001
        if s.lenslet_pitch is not None:
            pitch = s.lenslet_pitch * fam.FINEST_PIXELS / extent
            assert fam.LENSLET_PITCH[0] * 0.999 <= pitch <= fam.LENSLET_PITCH[1] * 1.001
    signs = {np.sign(s.pupil_distance - s.distances[0]) for s in tilted}
    assert signs == {-1.0, 1.0}


def _flat(side: int = 64) -> np.ndarray:
    return np.full((side, side, 3), 200, dtype=np.uint8)


def test_stray_light_is_binomial_and_lands_off_the_picture():
    """One 1 mm picture with 15 % stray light spread over 10 mm: the stray count is binomial;
    refocused at the picture's depth, the picture's rays all fall inside its square and the
    stray ones (density at most 1/(2π s²), Gaussian positions convolved with the slopes) land
    inside it with probability at most w²/(2π s²) ≈ 1.6e-3."""
    from paraxial.lightfield import synthesize

    n, p, s, w, d = 200_000, 0.15, 0.01, 0.001, -0.05
    lf, truth = synthesize([_flat()], [d], n_rays=n, rng=7, widths=w, max_angle=0.05,
                           stray_share=p, stray_spread=s)
    stray = n - truth[0].n_rays
    assert len(lf) == n and _within_binomial(stray, n, p)
    r = lf.rays
    x = r.x.astype(np.float64) + d * r.theta_x
    y = r.y.astype(np.float64) + d * r.theta_y
    outside = int(np.sum((np.abs(x) > w / 2 * (1 + 1e-5)) | (np.abs(y) > w / 2 * (1 + 1e-5))))
    p_in = w * w / (2 * np.pi * s * s)
    assert stray * (1 - p_in) - 4 * np.sqrt(stray * p_in) <= outside <= stray


def test_exit_pupil_tilts_the_cone_centre_by_minus_position_over_its_distance():
    """A flat 10 mm picture, its exit pupil 50 mm beyond it (1/z_pupil = 20 /m): the fitted
    slope of θx (and θy) on the picture-plane position is −20 /m within 5σ of the fit (the
    cone's own spread θmax/√6 over the positions' spread w/√12, √n rays)."""
    from paraxial.lightfield import synthesize

    n, d, a, w = 200_000, -0.03, 0.05, 0.010
    lf, truth = synthesize([_flat()], [d], n_rays=n, rng=8, widths=w, max_angle=a,
                           pupil_distance=d + 0.05)
    r = lf.rays
    x = r.x.astype(np.float64) + d * r.theta_x          # back in the picture's plane
    y = r.y.astype(np.float64) + d * r.theta_y
    sigma = (a / np.sqrt(6)) / (w / np.sqrt(12)) / np.sqrt(n)
    assert abs(np.polyfit(x, r.theta_x, 1)[0] + 20.0) < 5 * sigma
    assert abs(np.polyfit(y, r.theta_y, 1)[0] + 20.0) < 5 * sigma
    assert truth[0].n_rays == n


def test_two_pictures_chief_rays_cross_in_one_pupil_plane():
    """Two flat 10 mm pictures at −30 and −60 mm, one pupil at +20 mm: refocused there, a
    ray's position is ``(d_P − d_i)·θ0`` whatever its place in its picture, so the bundle's
    spread per axis is the cones' alone, ``√(Σ_i share_i (d_P − d_i)² θmax²/6)`` (reference
    law: 1.36 mm), none of the pictures' 10 mm."""
    from paraxial.lightfield import synthesize

    n, a, dp, ds = 300_000, 0.05, 0.02, (-0.03, -0.06)
    lf, _ = synthesize([_flat(), _flat()], list(ds), n_rays=n, rng=12, widths=0.010,
                       max_angle=a, pupil_distance=dp)
    r = lf.rays
    want = np.sqrt(np.mean([(dp - d) ** 2 for d in ds]) * a * a / 6)
    at = r.x.astype(np.float64) + dp * r.theta_x
    assert abs(np.std(at) / want - 1) < 0.02, (np.std(at), want)
    # 10 mm past it, the pictures reappear, scaled by δ/z_i: var = Σ share·((z_i + δ)²·θmax²/6
    # + (δ/z_i)²·w²/12)
    dl, w = 0.01, 0.010
    want = np.sqrt(np.mean([(dp - d + dl) ** 2 * a * a / 6 + (dl / (dp - d)) ** 2 * w * w / 12
                            for d in ds]))
    off = r.x.astype(np.float64) + (dp + dl) * r.theta_x
    assert abs(np.std(off) / want - 1) < 0.02, (np.std(off), want)
    with pytest.raises(ValueError, match="pupil_distance"):
        synthesize([_flat(), _flat()], list(ds), n_rays=1000, rng=1, widths=0.01,
                   max_angle=a, pupil_distance=-0.04)     # between the pictures


def test_vignetting_clips_the_tilted_cone_and_darkens_the_edges():
    """The tilted cone (pupil 50 mm beyond: centre −x·20 /m, half-angle 0.05 rad) clipped at
    |θ| ≤ 0.08 rad: no slope beyond it, the count kept, the centre untouched (|x| < 1 mm: the
    cone reaches at most 0.02 + 0.05 < 0.08) and the edges (|x| > 4 mm: the cone's centre at
    ≥ 0.08, so more than half of it is cut) less than half as dense as the centre; without
    the clip the edges are as dense (flat picture)."""
    from paraxial.lightfield import synthesize

    n, d, acc = 200_000, -0.03, 0.08
    dens = {}
    for clip in (None, acc):
        lf, truth = synthesize([_flat()], [d], n_rays=n, rng=9, widths=0.010, max_angle=0.05,
                               pupil_distance=d + 0.05, acceptance=clip)
        r = lf.rays
        norm = np.hypot(r.theta_x.astype(np.float64), r.theta_y)
        if clip is not None:
            assert norm.max() <= acc * (1 + 1e-6) and truth[0].n_rays == n
        else:
            assert norm.max() > acc                    # the clip has something to cut
        x = r.x.astype(np.float64) + d * r.theta_x
        centre = np.sum(np.abs(x) < 0.001) / 0.002
        edge = np.sum(np.abs(x) > 0.004) / 0.002
        dens[clip] = edge / centre
    assert abs(dens[None] - 1) < 0.05
    assert dens[acc] < 0.5


def test_lenslet_positions_lie_on_the_grid_and_slopes_stay_continuous():
    from paraxial.lightfield import synthesize

    pitch = 3e-5
    lf, _ = synthesize([_flat()], [-0.02], n_rays=50_000, rng=10, widths=0.005,
                       max_angle=0.1, stray_share=0.1, lenslet_pitch=pitch)
    for v in (lf.rays.x, lf.rays.y):
        k = v.astype(np.float64) / pitch - 0.5
        assert np.max(np.abs(k - np.round(k))) < 1e-3
    assert np.unique(lf.rays.theta_x).size > 40_000
    # and the family's: a member drawn with lenslets
    spec = next(s for s in SPECS if s.lenslet_pitch is not None and len(s.pictures) <= 2)
    f = make_field(draw_spec(spec.seed, n_rays_range=(30_000, 30_000)))
    k = f.lightfield.rays.x.astype(np.float64) / spec.lenslet_pitch - 0.5
    assert np.max(np.abs(k - np.round(k))) < 1e-2


def test_same_seed_same_field_with_every_realism_feature():
    spec = next(draw_spec(s, n_rays_range=(20_000, 30_000)) for s in range(300)
                if SPECS[s].stray_share and SPECS[s].acceptance and SPECS[s].lenslet_pitch)
    a, b = make_field(spec), make_field(spec)
    for n in ("x", "y", "theta_x", "theta_y"):
        np.testing.assert_array_equal(getattr(a.lightfield.rays, n), getattr(b.lightfield.rays, n))
    assert a.truth == b.truth


@pytest.mark.parametrize(("kw", "name"), [
    ({"stray_share": 1.0}, "stray_share"), ({"stray_share": -0.1}, "stray_share"),
    ({"stray_share": float("nan")}, "stray_share"), ({"acceptance": 0.0}, "acceptance"),
    ({"lenslet_pitch": -1e-5}, "lenslet_pitch"), ({"stray_spread": 0.0}, "stray_spread"),
    ({"pupil_distance": float("inf")}, "pupil_distance"),
    ({"pupil_distance": -0.02}, "pupil_distance"),
    ({"pupil_distance": 0.0, "acceptance": 1e-7}, "acceptance"),
])
def test_bad_realism_input_is_refused_naming_it(kw, name):
    from paraxial.lightfield import synthesize

    with pytest.raises(ValueError, match=name):
        synthesize([_flat(8)], [-0.02], n_rays=2_000, rng=1, widths=0.005, max_angle=0.05,
                   **kw)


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
