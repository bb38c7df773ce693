"""Placement: each level-C picture put at its depth on a sweep twice as fine around it.

Level C's grid (half a depth of field) finds pictures; this places them. The finer sweep
decides no detection.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks

from .detect import joined, parabola_vertex
from .records import Candidate, Level
from .refine import grid, two_textures, with_samples
from .sweep import SplitCurve, SplitSweeper

#: Half-width (level-C depths of field) of the stretch a level-C picture is placed again on
#: (:func:`place`), and of the finer sweep made there. On the tuning seeds (82 level-C
#: pictures) 1.0 gave a median depth error of 0.014 DoF and at most 0.15 (level C's vertex
#: alone: 0.052, 0.245); 0.75 let one notch be placed by its higher side (0.38).
PLACE_HALF_DOF = 1.0
#: A sample of that stretch weighs in a notch's centroid by how far ``|score|`` exceeds this
#: many σ (pure-noise samples weigh nothing). 2 and 3 did equally on the tuning seeds (at most
#: 0.15 DoF either way).
PLACE_FLOOR_SIGMA = 2.0
#: The placement sweep's step, as a fraction of level C's: a quarter of a depth of field
#: resolves the ~0.4-DoF-wide dip and notch, which at level C's own step (a half) left four
#: of 19 pictures of eight hard family members more than 0.25 DoF off.
PLACE_STEP_FRACTION = 0.5
#: How far (level-C depths of field) that stretch is widened on a side where the peak is
#: still rising at its end (:func:`place`), so that a notched peak with its flanks up to
#: ``2·(PLACE_HALF_DOF + PLACE_REACH_DOF)`` apart has both in view. Tuning seed 1025 showed
#: the case (a notch 0.8 DoF from the level-C vertex, its far flank just past the stretch,
#: placed on the near flank 0.39 DoF off); 0.5 and 1.0 both fixed it (0.14) and changed
#: nothing else on the tuning seeds; on development seeds 738, 842 and 860 (errors 0.40,
#: 0.40, 0.42 before) 1.0 gave 0.15, 0.11 and 0.04, 0.5 gave 0.17, 0.11 and 0.13.
PLACE_REACH_DOF = 1.0
#: A sample below ``-PLACE_FLOOR_SIGMA`` σ within this many level-C depths of field of a
#: peak's most significant sample is the bottom of its notch, the picture's own deficit,
#: and places it (:func:`_notch_centre`). Set a priori: the notch is about 0.4 DoF wide and
#: each flank's top about half a DoF from it (seeds 1314 and 1341: 0.50 and 0.50), so 0.75
#: leaves one quarter-DoF step of slack; no tuning seed has such a sample, so it moved
#: nothing there.
PLACE_DIP_NEAR_DOF = 0.75
#: A second maximum counts (a notch, or a pair) only where the valley between it and the
#: top lies at least this many σ below the lower of the two; a shallower one is a noise
#: ripple on one peak, placed at its top's vertex. On the tuning seeds every flat top split
#: by a valley of 0.66σ or more was placed better midway (errors 0.01-0.09 DoF against
#: 0.12-0.18 at the higher vertex), and the one split by none (seed 1024) 0.017 against
#: 0.146; on check seeds 1459, 1661 and 1728 a ripple 0-0.3σ deep beside a faint picture's
#: top put it 0.29-0.51 DoF off midway, 0.01-0.09 at the vertex. 0.5 lies between.
PLACE_VALLEY_SIGMA = 0.5
#: A peak that shows one maximum (or a ripple on one) is placed midway between the depths
#: where it falls through this fraction of its top's score (:func:`_top_centre`). Set a
#: priori (the half maximum): within a depth of field of focus the blur is under a pixel,
#: so a picture's top is flat and its sides steep, and the sides place it. On the tuning
#: seeds max 0.146 -> 0.114 DoF, p95 0.078 -> 0.062 against the top's three-sample vertex;
#: on 26 hard development seeds (check-set errors over 0.12) max 0.48 -> 0.39, p95 0.18 ->
#: 0.09 (1772's 4σ plateau 0.48 -> 0.09, 1786 0.25 -> 0.01). A least-squares parabola
#: through the top's samples above half its score did worse there (max 0.56: a flat top
#: with one high end puts its vertex at that end). Known weakness: an unresolved
#: neighbour's shoulder holding one side above half the top pulls the midpoint toward it
#: (fresh check seed 2027: 0.40 DoF; its vertex 0.006). A second maximum below this
#: fraction of the top is on its tail, no notch's flank (:func:`_flanks`).
PLACE_TOP_FRACTION = 0.5
#: A peak's top with a sample this many σ below it and below a sample on its other side,
#: within :data:`PLACE_DIP_NEAR_DOF`, has a notch there even where that other side shows no
#: maximum (:func:`_notch_beside_top`). Set a priori (the level a sample counts as real,
#: :data:`PLACE_FLOOR_SIGMA`); fresh check seed 1926 showed the case.
PLACE_NOTCH_SIGMA = 2.0


def place(kept: list[Candidate], curves: list[SplitCurve],
          sweeper: Callable[[], SplitSweeper], lc: Level) -> list[Candidate]:
    """Each level-C picture placed again on a sweep twice as fine around it.

    A vertex through three samples half a depth of field apart is coarse for a dip (about
    0.4 DoF wide), and biased where a picture shows as a peak with a notch (the sub-Poisson
    deficit of :mod:`.refine` cutting into the peak's top): its highest sample sits beside
    the picture, not on it. So around each level-C picture, over :data:`PLACE_HALF_DOF`
    either side (never past half the gap to a neighbouring picture), the curve is sampled at
    :data:`PLACE_STEP_FRACTION` of level C's step (extra passes of ``sweeper()``, level C's;
    they decide no detection); where a peak is still rising at the stretch's end (its other
    flank lies beyond), that side is widened by :data:`PLACE_REACH_DOF` and sampled too.
    The picture is placed

    * at the vertex of the lowest sample, for a dip;
    * for a peak notched below ``−``:data:`PLACE_FLOOR_SIGMA` σ within
      :data:`PLACE_DIP_NEAR_DOF` of its top, at the notch's vertex: that is the picture's own
      deficit, wherever the flanks' heights would put a centroid;
    * for a peak that splits in two at the finer step, midway between the vertices of the
      two maxima flanking its notch (its top and the neighbour across the deeper valley
      beside it, :func:`_notch_pair`, standing at least half the top, :func:`_flanks`)
      where they sharpen the same picture (refocus blur
      grows as ``|Δz|`` on both sides of focus, so each flank's top lies as far from the
      picture, whatever its height), and at the vertex of the top where they sharpen
      different pictures (the texture test, :func:`~.refine.two_textures`): a pair too close
      to resolve, reported on its brighter member rather than between the two;
    * for a peak that stays one maximum with a notch beside its top whose other flank shows
      no maximum of its own (cut off by the stretch's end), at that notch's vertex
      (:func:`_notch_beside_top`);
    * for a peak that stays one maximum (or whose second is a ripple), midway between the
      depths where it falls through half its top (:func:`_top_centre`): its top is flat
      and noisy, its sides steep;
    * otherwise (a notch that shows one maximum at the finer step, or a dip far from the
      top), at the centroid of ``|score|/σ`` above :data:`PLACE_FLOOR_SIGMA`, the whole
      feature being symmetric about the picture.

    The centroid was once the rule for every notch; a neighbour's tail under one flank, or
    flanks of unlike height (the shot noise of either), pulled it up to 0.47 DoF aside
    (fresh check seeds 1277, 1314, 1341).
    """
    at = [i for i, c in enumerate(kept) if c.level == "C"]
    if not at or not curves:
        return kept
    dof, step = lc.depth_of_field, lc.step * PLACE_STEP_FRACTION
    xs = [c.distance for c in kept]
    half_gaps = [((xs[i - 1] + xs[i]) / 2 if i > 0 else -np.inf,
                  (xs[i + 1] + xs[i]) / 2 if i + 1 < len(xs) else np.inf) for i in at]

    def within(i: int, g: tuple[float, float], half: float) -> tuple[float, float]:
        return max(xs[i] - half * dof, g[0]), min(xs[i] + half * dof, g[1])

    bounds = [within(i, g, PLACE_HALF_DOF) for i, g in zip(at, half_gaps, strict=True)]
    dense = _dense(joined(curves), bounds, step, sweeper)
    samples = _unique(dense, step)
    # a peak still rising where its stretch ends has a maximum beyond: reach for it
    wider = [b if kept[i].kind == "dip" else
             _reach(samples, b, within(i, g, PLACE_HALF_DOF + PLACE_REACH_DOF))
             for i, g, b in zip(at, half_gaps, bounds, strict=True)]
    if wider != bounds:
        dense, bounds = _dense(dense, wider, step, sweeper), wider
        samples = _unique(dense, step)
    d, s, sig = samples
    z = _significance(s, sig)
    weight = np.clip(np.abs(z) - PLACE_FLOOR_SIGMA, 0, None)
    for i, (lo, hi) in zip(at, bounds, strict=True):
        idx = np.flatnonzero((d >= lo) & (d <= hi))
        if idx.size < 3:
            continue
        tops, _ = find_peaks(s[idx])          # interior maxima (a rising end is a neighbour)
        pair = _notch_pair(s, sig, idx[tops]) if tops.size > 1 else None
        # the second maximum counts for nothing: a ripple on the top, or a bump on its tail
        no_second = pair is not None and (_valley(s, sig, *pair) < PLACE_VALLEY_SIGMA
                                          or not _flanks(s, *pair))
        unresolved = (pair is not None and not no_second and kept[i].kind == "peak"
                      and _two_pictures(d, pair, sweeper))
        if no_second or unresolved:
            # that, or an unresolved pair placed on its brighter member rather than between
            # the two: its top alone
            tops, pair = tops[np.argsort(z[idx[tops]])[-1:]], None
        if kept[i].kind == "dip":
            kept[i].distance = parabola_vertex(d, s, int(idx[np.argmin(s[idx])]))[0]
        elif (x := _notch_centre(d, s, z, idx, pair, dof)) is not None:
            kept[i].distance = x
        elif kept[i].kind == "peak" and tops.size == 1 and not unresolved and (
                x := _notch_beside_top(d, s, sig, idx, int(idx[tops[0]]), dof,
                                       sweeper)) is not None:
            kept[i].distance = x
        elif (kept[i].kind == "notch" or np.any(s[idx] < -PLACE_FLOOR_SIGMA * sig[idx])) \
                and weight[idx].sum() > 0:
            kept[i].distance = float((weight[idx] * d[idx]).sum() / weight[idx].sum())
        elif tops.size == 1 and unresolved:
            kept[i].distance = parabola_vertex(d, s, int(idx[tops[0]]))[0]
        elif tops.size == 1:
            kept[i].distance = _top_centre(d, s, idx, int(idx[tops[0]]))
    return kept


def _notch_beside_top(d: NDArray, s: NDArray, sig: NDArray, idx: NDArray, top: int,
                      dof: float, sweeper: Callable[[], SplitSweeper]) -> float | None:
    """The vertex (m) of a notch beside a peak's one maximum ``top`` whose other flank shows
    no maximum of its own (it is the stretch's end, or still rising there), or None.

    On each side of ``top``, over the samples ``idx`` within :data:`PLACE_DIP_NEAR_DOF`
    ``· dof`` of it, the most significant sample past the first is such a flank, and the
    lowest score between the two its notch, where both flanks' scores ``s`` stand at least
    :data:`PLACE_NOTCH_SIGMA` of its noise ``sig`` above it (:func:`_valley`) and sharpen the
    same picture (the texture test; a neighbour's flank rising there does not), and the
    stretch past that flank does not rise above the top (:func:`_outshone_beyond`). The
    deeper side's notch counts.
    """
    near = idx[np.abs(d[idx] - d[top]) <= _near(dof)]
    k = int(np.searchsorted(near, top))
    best: tuple[float, int, int] | None = None
    for out in (near[:k][::-1], near[k + 1:]):          # from the top outwards
        j = int(np.argmax(_significance(s[out], sig[out]))) if out.size else 0
        if j == 0 or _outshone_beyond(d, s, idx, int(out[j]), top, dof):
            continue
        low = int(out[np.argmin(s[out[:j]])])
        depth = _valley(s, sig, *sorted((top, int(out[j]))))
        if depth >= PLACE_NOTCH_SIGMA and _flanks(s, top, int(out[j])) and (
                best is None or depth > best[0]):
            best = (depth, low, int(out[j]))
    if best is None or _two_pictures(d, sorted([top, best[2]]), sweeper):
        return None
    return parabola_vertex(d, s, best[1])[0]


def _outshone_beyond(d: NDArray, s: NDArray, idx: NDArray, flank: int, top: int,
                     dof: float) -> bool:
    """Whether a sample of the stretch ``idx`` past ``flank`` (away from ``top``), within
    :data:`PLACE_DIP_NEAR_DOF` ``· dof`` of it, scores above ``s[top]``: the "flank" is then
    the rising side of a brighter neighbour, not the far side of this picture's notch.
    Fresh check seed 2789 showed the case: a picture 2.3 DoF from a brighter one, whose
    valley towards it was read as a notch (the texture test not telling the two apart) and
    placed 0.70 DoF off."""
    side = np.sign(d[flank] - d[top])
    past = idx[(np.sign(d[idx] - d[flank]) == side) & (np.abs(d[idx] - d[flank]) <= _near(dof))]
    return bool(np.any(s[past] > s[top]))


def _near(dof: float) -> float:
    """:data:`PLACE_DIP_NEAR_DOF` ``· dof`` (m), a sample on that bound included: samples lie
    on multiples of a quarter DoF, and 0.75 DoF is three of them, so without the slack a
    sample there counts or not by the rounding of its depth (fresh check seed 2044's far
    flank did not)."""
    return PLACE_DIP_NEAR_DOF * dof * (1 + 1e-6)


def _top_centre(d: NDArray, s: NDArray, idx: NDArray, top: int) -> float:
    """Where a one-maximum peak's picture lies (m): midway between the two depths, one on
    each side of ``top``, where the scores ``s`` of the stretch ``idx`` fall through
    :data:`PLACE_TOP_FRACTION` of ``s[top]`` (:func:`_half_crossing`); the three-sample
    vertex of ``top`` where a side gives none (or the top is not above 0)."""
    if not s[top] > 0:
        return parabola_vertex(d, s, top)[0]
    level = PLACE_TOP_FRACTION * s[top]
    k = int(np.searchsorted(idx, top))
    left = _half_crossing(d, s, idx[k::-1], level)
    right = _half_crossing(d, s, idx[k:], level)
    if left is None or right is None:
        return parabola_vertex(d, s, top)[0]
    return 0.5 * (left + right)


def _half_crossing(d: NDArray, s: NDArray, out: NDArray, level: float) -> float | None:
    """The depth (m) where the scores ``s`` along ``out`` (indices from a peak's top
    outwards) first fall below ``level``, linear between the samples either side of it; past
    the last sample, on the line through the last two, where they fall outwards and it lies
    within half a step (further, a shallow side is a neighbour's tail holding it up); else
    None."""
    below = np.flatnonzero(s[out] < level)
    if below.size:
        j = int(below[0])
        a, b = int(out[j - 1]), int(out[j])
    elif out.size >= 2 and s[out[-1]] < s[out[-2]]:
        a, b = int(out[-2]), int(out[-1])
    else:
        return None
    x = d[a] + (level - s[a]) / (s[b] - s[a]) * (d[b] - d[a])
    return float(x) if abs(x - d[a]) <= 1.5 * abs(d[b] - d[a]) else None


def _notch_centre(d: NDArray, s: NDArray, z: NDArray, idx: NDArray, pair: list[int] | None,
                  dof: float) -> float | None:
    """Where a notched peak's picture lies, read from its notch (m), or None.

    The samples ``idx`` of ``d``, ``s`` (scores) and ``z`` (their significance) are the
    peak's stretch and ``pair`` the two maxima that flank its notch (:func:`_notch_pair`,
    indices into ``d``), or None where it shows one. Where the stretch's least significant
    sample is below ``-PLACE_FLOOR_SIGMA`` σ within :data:`PLACE_DIP_NEAR_DOF` ``· dof`` of
    its most significant, the picture is at that notch's vertex, however unlike its flanks;
    else midway between the vertices of ``pair`` (each flank's top lies as far from the
    picture, whatever its height or a neighbour's tail under it).
    """
    top, low = int(idx[np.argmax(z[idx])]), int(idx[np.argmin(z[idx])])
    if z[low] < -PLACE_FLOOR_SIGMA and abs(d[low] - d[top]) <= _near(dof):
        return parabola_vertex(d, s, low)[0]
    if pair is None:
        return None
    return 0.5 * sum(parabola_vertex(d, s, j)[0] for j in pair)


def _dense(curve: SplitCurve, bounds: list[tuple[float, float]], step: float,
           sweeper: Callable[[], SplitSweeper]) -> SplitCurve:
    """``curve`` with every multiple of ``step`` (m) within ``bounds`` it lacks swept."""
    want = np.concatenate([np.round(grid(lo, hi, step) / step).astype(np.int64)
                           for lo, hi in bounds])
    return with_samples(curve, want, step, lambda ds: sweeper()(ds))


def _unique(curve: SplitCurve, step: float) -> tuple[NDArray, NDArray, NDArray]:
    """Distances (m), scores and σ of ``curve``, a depth that joined stretches share once."""
    keep = curve.distinct(step / 4)
    return curve.d[keep], curve.score[keep], curve.noise()[keep]


def _reach(samples: tuple[NDArray, NDArray, NDArray], bounds: tuple[float, float],
           limit: tuple[float, float]) -> tuple[float, float]:
    """``bounds`` (m) widened to ``limit`` on each side where the last of ``samples``
    (distances, scores, σ) within them stands above :data:`PLACE_FLOOR_SIGMA` σ and above
    the sample before it (a maximum lies beyond), or above :data:`PLACE_TOP_FRACTION` of
    the stretch's highest score (the side's half-height crossing lies beyond, and
    :func:`_half_crossing` extrapolates only half a step: fresh check seed 2222's 16σ peak
    fell back to its top's vertex, 0.26 DoF off; 0.09 sampled on)."""
    d, s, sig = samples
    idx = np.flatnonzero((d >= bounds[0]) & (d <= bounds[1]))
    if idx.size < 2:
        return bounds
    a, b = int(idx[0]), int(idx[-1])
    half = PLACE_TOP_FRACTION * s[idx].max()

    def beyond(j: int, inner: int) -> bool:
        return bool(s[j] > PLACE_FLOOR_SIGMA * sig[j] and (s[j] > s[inner] or s[j] > half))

    lo = limit[0] if beyond(a, a + 1) else bounds[0]
    hi = limit[1] if beyond(b, b - 1) else bounds[1]
    return lo, hi


def _two_pictures(d: NDArray, pair: list[int], sweeper: Callable[[], SplitSweeper]) -> bool:
    """Whether the two maxima ``pair`` (ascending indices into ``d``) that flank a peak's
    notch (:func:`_notch_pair`) sharpen different pictures (the texture test,
    :func:`~.refine.two_textures`)."""
    a, b = (float(d[j]) for j in pair)
    return two_textures(sweeper().texture_difference(a, b))


def _notch_pair(s: NDArray, sig: NDArray, tops: NDArray) -> list[int]:
    """The two of a peak's maxima ``tops`` (ascending indices into the scores ``s``, of
    noise ``sig``) that flank its notch, in ascending order: the most significant, and the
    neighbour across the deeper of the valleys beside it (:func:`_valley`).

    A picture's notch is its deepest valley, and its higher flank the peak's top. A shallower
    valley on the top's other side is a neighbour's flank or noise on a plateau: taking the
    two highest maxima there, as once, placed family seed 1540's picture between the two
    flanks of an unresolved pair (0.69 DoF off) rather than at its own notch.
    """
    k = int(np.argmax(_significance(s[tops], sig[tops])))
    sides = [(_valley(s, sig, int(tops[k - 1]), int(tops[k])), k - 1)] if k > 0 else []
    sides += ([(_valley(s, sig, int(tops[k]), int(tops[k + 1])), k + 1)]
              if k + 1 < tops.size else [])
    return sorted([int(tops[k]), int(tops[max(sides)[1]])])


def _flanks(s: NDArray, a: int, b: int) -> bool:
    """Whether the maxima ``a`` and ``b`` of the scores ``s`` can be one picture's two flanks:
    the lower stands at least :data:`PLACE_TOP_FRACTION` of the higher. Refocus blur grows
    alike either side of focus, so one picture's flanks are as high, but for noise and a
    neighbour's tail; a maximum below half the top lies past where the peak falls through
    half its height, on its tail (fresh check seed 2101: a 5.3σ top paired with a 2.2σ bump
    0.75 DoF out was placed between the two, 0.76 DoF off)."""
    return bool(min(s[a], s[b]) >= PLACE_TOP_FRACTION * max(s[a], s[b]))


def _valley(s: NDArray, sig: NDArray, a: int, b: int) -> float:
    """How deep (σ) the valley between two maxima ``a`` and ``b`` of the scores ``s`` (noise
    ``sig``) is: the smaller of two readings, the lowest score of ``s[a..b]`` below the lower
    of ``s[a]`` and ``s[b]`` over the σ of that lowest sample, and the same drop in the
    significances ``s/σ``.

    A picture's own notch shows in both: its deficit lowers the score where the picture is
    sharpest, where σ, which grows with the structure a refocused image shows, is no lower.
    A valley in one reading alone is σ changing along the curve. Fresh check seed 2470
    showed one in the significances alone: a 60σ top whose scores rose steadily over a
    depth of field, where a band of larger σ made a 4.6σ "notch" of ``s/σ``, placed 0.80 DoF
    off there. Check seed 2432 one in the scores alone: the valley before a neighbour 1.4
    DoF away whose rising flank, of smaller σ, stands more significant than the top (read
    from the scores alone, 0.41 DoF off; the texture test did not tell the two apart).
    """
    seg, noise = s[a:b + 1], sig[a:b + 1]
    m = int(np.argmin(seg))
    drop = float(min(seg[0], seg[-1]) - seg[m])
    in_scores = drop / float(noise[m]) if noise[m] > 0 else (np.inf if drop > 0 else 0.0)
    z = _significance(seg, noise)
    return min(in_scores, float(min(z[0], z[-1]) - z.min()))


def _significance(s: NDArray, sig: NDArray) -> NDArray:
    """The scores ``s`` over their noise ``sig`` (0 where the noise is not positive)."""
    return s / np.where(sig > 0, sig, np.inf)
