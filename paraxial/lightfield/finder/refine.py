"""Resolution: each detection peak swept again at level C (finer pixels, finer steps), and
the features of its curves (the verdict on them is :mod:`.verdict`).

At level C a picture in focus shows in one of two ways, and both are looked for:

* a **peak** of the noise-corrected score standing out from its neighbourhood (rays whose
  counts are Poisson, or many rays per pixel);
* a **dip below zero** (or, where the picture's own signal keeps the score up, a *notch*: a
  significant valley between two close peaks, :data:`NOTCH_DOF`). Light fields made the way
  the course's file is made (and :func:`paraxial.lightfield.synthesize`) give every texel a
  fixed number of rays, so at the picture's depth, on pixels no smaller than a texel, the
  counts vary *less* than Poisson counts would, and the shot-noise correction subtracts more
  than the noise there is. For any image with Poisson counts the corrected score has a
  non-negative mean, so a score more than ``k·σ`` below zero is itself evidence, at the same
  false-alarm rate, that the rays re-converge there. The dip is narrower than the peak
  (about pixel / θ_max wide against pixel / θ_rms), so it also places the picture more
  sharply.

Two pictures that detection merged show as two such features; a peak within
:data:`FLANK_DOF` of a dip is a flank, not a picture.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks

from .detect import parabola_vertex, significant
from .records import Candidate, Level
from .sweep import SplitCurve, SplitSweeper
from .tails import grid, sweep_tails
from .texture import TextureDifference

#: Margin (detection depths of field) added on each side of a detection peak's support to
#: give the stretch level C sweeps (clipped at the peak's own dips).
SPAN_MARGIN_DOF = 0.5
#: A level-C peak closer than this many level-C depths of field to a significant dip is the
#: dip's flank (the score climbs back towards its baseline beside a dip).
FLANK_DOF = 1.0
#: Two level-C features closer than this many level-C depths of field are one picture.
MERGE_DOF = 0.5
#: Two significant level-C peaks closer than this many level-C depths of field with a
#: significant valley between them, or one below zero, are one picture at the valley (a
#: *notch*: the sub-Poisson deficit cutting into a peak). A shallow valley below zero lets
#: each peak count from zero, so both pass though nothing shows them apart (development
#: seeds 1081, 1192: flanks 0.8-1.0 DoF apart over a −1σ valley, each reported as a
#: picture). On the tuning seeds' single-grid curves such peak pairs were 1.08 apart around
#: one picture, and 1.49-5.8 apart around two (or more).
NOTCH_DOF = 1.3
#: Two significant level-C peaks up to :data:`NOTCH_MAX_DOF` apart are a notch too when the
#: valley between them lies more than this many σ below zero: a Poisson score has a mean of
#: at least zero, so such a valley is the sub-Poisson deficit of one picture in focus there,
#: not the overlap of two pictures' flanks. Set a priori, as :data:`~.place.PLACE_FLOOR_SIGMA`; on
#: the tuning seeds' dithered curves such a pair stood 1.49 depths of field apart around one
#: picture (seed 1039).
NOTCH_BELOW_SIGMA = 2.0
#: Two peaks that would make a notch by spacing are two pictures instead when the texture
#: test (:func:`~paraxial.lightfield.finder.texture.texture_difference`) reads more than this:
#: about 0 where both peaks show one picture blurred alike either side of its focus, more
#: where each sharpens a different one (0.15-0.99 seen). Chosen on the close family of
#: ``bench/probe_notch_texture.py`` (seeds 2000-2119: one picture read at most 0.084 in 19
#: tests) and checked on seeds 3000-3119 (at most 0.117 in 9; the one pair 0.41). A test
#: that gives no value (NaN) leaves spacing to decide.
NOTCH_MAX_DIFFERENCE = 0.2
#: ... and only where it stands that many of its own shot-noise standard deviations above
#: 0, one picture's value (:class:`~paraxial.lightfield.finder.texture.TextureDifference`;
#: that deviation is an upper estimate, so 2 of it is at least 2.4 true ones): a faint
#: picture's two flanks differ by noise. Set a priori, as :data:`NOTCH_BELOW_SIGMA`; fresh
#: check seed 1965 showed the case (flanks of 3.8σ and 5.3σ reading 0.215 ± 0.217, placed on
#: the higher flank 0.45 DoF off; now 0.03). Demanding 2σ above NOTCH_MAX_DIFFERENCE itself
#: (tried first) read development seed 1199's 0.468 ± 0.196 as one picture: a top and a 3σ
#: bump on its tail, placed between the two 0.43 DoF off (0.05 on its top).
NOTCH_DIFFERENCE_SIGMA = 2.0
#: The widest notch with a sub-zero valley: two flanks of one picture (each within
#: :data:`FLANK_DOF` of it).
NOTCH_MAX_DOF = 2 * FLANK_DOF
#: Rays of the probe sweep that decides whether level C can see anything on this light field
#: (the cost of a blind level C: about ten passes of these).
PROBE_RAYS = 2_000_000
#: How many candidates, strongest first, the probe looks at before it judges level C blind.
#: Detection's strongest need not be the one level C's finer pixels see best: a smooth
#: picture is bright at coarse pixels and invisible at fine ones (fresh check seed 1958:
#: its strongest candidate, a colour wheel at 129σ, showed nothing at level C, while the
#: pair merged in its second, 85σ, would have been resolved; with 2 it found all six
#: pictures). Kept at 1 for the cost: on the report's embedded field (seed 20261213) the
#: second probe sees level C features, and the full level C it then runs took the finder
#: from 1.4 to 8.6 s, 3× faster than the naive sweep against the target's 15×.
PROBE_CANDIDATES = 1
#: A level-C maximum that misses the threshold over its higher base (the valley towards a
#: brighter neighbour) but clears it over its lower one, and stands at least this many σ
#: above that valley, is a *shoulder*: its top and the valley are sampled again at half
#: level C's step (:func:`sharpen`), since on the coarse grid the valley's lowest point may
#: fall between samples. Set a priori (a rise of 1σ is barely a maximum); on the tuning
#: seeds it added three pictures and no spurious one.
SHOULDER_MIN_SIGMA = 1.0
#: A level-C sample this many σ below zero, a local minimum, has its neighbours half a step
#: away sampled too (:func:`sharpen`): a picture's sub-Poisson dip is about 0.4 level-C
#: depths of field wide, narrower than the step, so the grid can straddle its bottom. Set a
#: priori, as :data:`~.place.PLACE_FLOOR_SIGMA`; on the tuning seeds it added two pictures
#: and lost none (development seed 863 showed the case: a dip at −3.0σ, 0.2 DoF from its
#: picture).
DIP_SHARPEN_SIGMA = 2.0


@dataclass(frozen=True)
class Feature:
    """A significant peak or sub-zero dip of a level-C curve."""

    distance: float
    score: float
    prominence: float
    noise: float
    kind: str

    @property
    def z(self) -> float:
        """Significance (σ)."""
        return self.prominence / self.noise if self.noise > 0 else float("inf")


def local_minima(s: NDArray) -> NDArray[np.intp]:
    """Indices of the local minima of ``s``, its first and last sample included when lower
    than their one neighbour (a dip at the end of a swept stretch)."""
    lows, _ = find_peaks(np.concatenate([[-np.inf], -s, [-np.inf]]))
    return lows - 1


def span(c: Candidate, lb: Level) -> tuple[float, float]:
    """The stretch (m) level C sweeps for candidate ``c``: its support (down to a quarter of
    its prominence) plus :data:`SPAN_MARGIN_DOF` detection depths of field, within its own
    dips."""
    pad = SPAN_MARGIN_DOF * lb.depth_of_field
    lo, hi = c.support
    return (max(c.dip_left, lo - pad), min(c.dip_right, hi + pad))


def two_textures(test: TextureDifference) -> bool:
    """Whether a texture test reads two pictures: ``q`` above :data:`NOTCH_MAX_DIFFERENCE`
    and :data:`NOTCH_DIFFERENCE_SIGMA` standard deviations above 0 (no value reads one)."""
    return test.exceeds(NOTCH_MAX_DIFFERENCE, NOTCH_DIFFERENCE_SIGMA)


def features(curve: SplitCurve, sigma: NDArray, k: float, dof: float,
             difference: Callable[[float, float], TextureDifference] | None = None
             ) -> list[Feature]:
    """Significant sub-zero dips and peaks of a level-C curve, features closer than
    :data:`MERGE_DOF` depths of field merged into the more significant.

    A peak within :data:`FLANK_DOF` of a significant dip is a flank: where the pictures
    show as dips (a stratified file), the score climbs back towards its baseline beside
    them; a peak farther from every dip is a picture of its own. Two close
    significant peaks are one picture's notch (:data:`NOTCH_DOF`,
    :data:`NOTCH_BELOW_SIGMA`). Where only their spacing says so (the valley between them
    stays above ``−NOTCH_BELOW_SIGMA·σ``), ``difference(d_a, d_b)``
    (the texture test, :func:`~paraxial.lightfield.finder.texture.texture_test`) has the
    last word: peaks that sharpen different pictures (:func:`two_textures`) are two. A
    valley below zero is one picture's deficit whatever its flanks show (one of them may be
    a neighbour's peak). Without ``difference``, spacing alone decides."""
    d, s = curve.d, curve.score
    out: list[Feature] = []
    for p in local_minima(s):
        if -s[p] > k * sigma[p]:
            dist, val = parabola_vertex(d, s, int(p))
            out.append(Feature(dist, val, -val, float(sigma[p]), "dip"))
    # a base below zero is deficit or noise, not the level a picture's peak rises from
    peaks = sorted(significant(d, s, sigma, k, floor=0.0), key=lambda q: q.index)
    for a, b in itertools.pairwise(peaks):
        m = a.index + int(np.argmin(s[a.index:b.index + 1]))
        sep = b.distance - a.distance
        below = s[m] < -NOTCH_BELOW_SIGMA * sigma[m]
        if sep < NOTCH_DOF * dof or (sep < NOTCH_MAX_DOF * dof and below):
            depth = float(min(s[a.index], s[b.index]) - s[m])
            noise = float(np.hypot(sigma[m], sigma[a.index]))
            # a valley below -NOTCH_BELOW_SIGMA·σ is a deficit whatever the peaks show;
            # spacing alone is checked against the texture. One below zero, however shallow,
            # shows the peaks no more apart than noise does (each counts from zero): then
            # the stronger peak is the notch's evidence
            deep = depth > k * noise
            if (deep or s[m] < 0) and all(abs(f.distance - d[m]) > MERGE_DOF * dof
                                          for f in out) and (
                    below or difference is None
                    or not two_textures(difference(a.distance, b.distance))):
                dist, val = parabola_vertex(d, s, m)
                top = None if deep else max(a, b, key=lambda q: q.prominence / q.noise)
                out.append(Feature(dist, val, depth if top is None else top.prominence,
                                   noise if top is None else top.noise, "notch"))
    dip_at = [f.distance for f in out]
    for q in peaks:
        if not any(abs(q.distance - x) <= FLANK_DOF * dof for x in dip_at):
            out.append(Feature(q.distance, float(s[q.index]), q.prominence, q.noise, "peak"))
    out.sort(key=lambda f: -f.z)
    kept: list[Feature] = []
    for f in out:
        if all(abs(f.distance - g.distance) > MERGE_DOF * dof for g in kept):
            kept.append(f)
    return sorted(kept, key=lambda f: f.distance)


def resolve(cands: list[Candidate], active: list[tuple[float, float]],
            sweeper: Callable[[int | None], SplitSweeper], lb: Level, lc: Level,
            k_guess: float, k_final: Callable[[int], float] | None = None
            ) -> list[tuple[Candidate, SplitCurve | None]]:
    """Level-C sweeps (on the grid of its step): the curves, ``None`` where none was made.

    1. A probe (:func:`_probe`): the strongest candidate's :func:`span` with
       :data:`PROBE_RAYS` rays, then the next strongest's, up to
       :data:`PROBE_CANDIDATES`, until level C shows a feature at ``k_guess``. Where none
       does it is blind on this light field (too few rays per pixel for its pixels: its
       noise grows with the pixel count) and nothing else is swept, unless a probe shows
       one at ``k_guess·√(n_probe / n_all)`` (a feature's significance grows about as the
       rays: such a one would clear ``k_guess`` with all ``n_all`` rays by that factor to
       spare). Then that probe is made again with every ray, and that decides.
    2. Otherwise, with all of level C's rays (``sweeper(None)``), the span of every
       candidate (a peak no wider than one picture's can still hold two that detection's
       coarser pixels merge), and the tails (:func:`~.tails.sweep_tails`): stretches where
       detection stood above zero outside every candidate's span and within
       :data:`~.tails.TAIL_REACH_DOF` of one, where a picture can hide on the flank of a
       brighter one; a tail whose outer end still rises above ``k_guess`` is extended
       (:func:`~.tails.extend_rising`, within detection's active stretch) until it stops.
       Each tail comes back as a candidate of zero prominence (kept only through the
       level-C features found in it).
    3. Each curve :func:`sharpen`-ed around its shoulders, against ``k_final(m)``: the final
       threshold with the ``m`` level-C samples swept so far (``k_guess`` without it). A
       shoulder that clears detection's threshold but not the final one would otherwise be
       neither resampled nor counted.
    """
    if not cands:
        return []
    order = sorted(range(len(cands)), key=lambda i: -cands[i].z_detect)
    out: list[tuple[Candidate, SplitCurve | None]] = [(c, None) for c in cands]
    small = sweeper(PROBE_RAYS)
    full = _probe(cands, order[:PROBE_CANDIDATES], out, small, lambda: sweeper(None), lb, lc,
                  k_guess)
    if full is None:
        return out
    spans = [span(c, lb) for c in cands]
    sw = sweeper(None)
    for i in order:
        if i not in full:                       # a probe made with every ray is kept
            out[i] = (cands[i], sw(grid(*spans[i], lc.step)))
    out.extend(sweep_tails(active, spans, [curve for _, curve in out if curve is not None],
                           sw, lb, lc, k_guess))
    k = k_guess if k_final is None else k_final(
        sum(curve.d.size for _, curve in out if curve is not None))
    return [(c, None if curve is None else sharpen(curve, sw, lc.step, k))
            for c, curve in out]


def _probe(cands: list[Candidate], probed: list[int],
           out: list[tuple[Candidate, SplitCurve | None]], small: SplitSweeper,
           every_ray: Callable[[], SplitSweeper], lb: Level, lc: Level, k_guess: float
           ) -> set[int] | None:
    """Step 1 of :func:`resolve`: the candidates ``probed`` (indices into ``cands``, in
    order) swept over their spans with ``small``'s rays, each curve stored in ``out``, until
    one shows level C a feature at ``k_guess`` (with every ray where the probe only hints at
    one). Returns the indices whose curves already hold every ray (kept by :func:`resolve`,
    not swept again), or None where level C is blind."""
    has_all = lc.n_rays <= small.n_rays          # the field has no more rays than a probe
    hint = k_guess * np.sqrt(small.n_rays / lc.n_rays)
    full: set[int] = set()
    for i in probed:
        at = grid(*span(cands[i], lb), lc.step)
        probe = small(at)
        out[i] = (cands[i], probe)
        if has_all:
            full.add(i)
        if features(probe, probe.noise(), k_guess, lc.depth_of_field):
            return full
        if has_all or not features(probe, probe.noise(), hint, lc.depth_of_field):
            continue
        probe = every_ray()(at)                 # a hint: the probe again, with every ray
        out[i] = (cands[i], probe)
        full.add(i)
        if features(probe, probe.noise(), k_guess, lc.depth_of_field):
            return full
    return None


def sharpen(curve: SplitCurve, sweep: SplitSweeper, step: float, k: float) -> SplitCurve:
    """``curve`` with the top and the valley of each shoulder (:data:`SHOULDER_MIN_SIGMA`)
    sampled again half a ``step`` (m) either side: a fainter picture on a brighter one's
    flank is judged by its prominence over the valley between them, and where the coarse
    grid straddles that valley the prominence reads low. Likewise each local minimum more
    than :data:`DIP_SHARPEN_SIGMA` σ below zero: a sub-Poisson dip is narrower than the
    step, and where the grid straddles its bottom it reads shallow (a dip just past ``k``
    there can fall short of the final threshold, which these samples raise). And each
    flattening of a significant flank (:func:`flattenings`), where a fainter picture's top
    lies between samples with no maximum on the grid. The new samples count in the final
    threshold like any other."""
    s, d, sig = curve.score, curve.d, curve.noise()
    tops, props = find_peaks(s, prominence=0.0)
    half = step / 2
    extra: set[int] = set()
    for j, p in enumerate(tops):
        left, right = int(props["left_bases"][j]), int(props["right_bases"][j])
        high, low = (left, right) if s[left] >= s[right] else (right, left)
        noise = float(np.hypot(sig[p], sig[high]))
        if props["prominences"][j] > k * noise or s[p] - s[low] <= k * noise \
                or props["prominences"][j] < SHOULDER_MIN_SIGMA * noise:
            continue
        a, b = sorted((int(p), high))
        valley = a + int(np.argmin(s[a:b + 1]))
        extra.update(round(d[i] / half) + side for i in (int(p), valley) for side in (-1, 1))
    # a dip's bottom (narrower than the step) may lie between samples
    for p in local_minima(s):
        if -s[p] > DIP_SHARPEN_SIGMA * sig[p]:
            extra.update(round(d[p] / half) + side for side in (-1, 1))
    # a flank that flattens and steepens again hides a fainter picture's top between samples
    for j in flattenings(s, sig, k):
        extra.update(round(d[i] / half) + side for i in (j, j + 1) for side in (-1, 1))
    return with_samples(curve, np.array(sorted(extra), dtype=np.int64), half, sweep)


def flattenings(s: NDArray, sigma: NDArray, k: float) -> NDArray[np.intp]:
    """Indices ``j`` where ``s`` runs one way from ``j - 1`` to ``j + 2`` and its step from
    ``j`` to ``j + 1`` is smaller than both steps beside it, each by more than ``k`` times
    the noise of that difference (a second difference: ``√6·σ``), with ``s[j]`` and
    ``s[j + 1]`` above ``k·σ``: a shoulder with no maximum on the grid. A single picture's
    flank steepens, then flattens only into its tail; flattening and steepening again is a
    second, fainter picture on it (family seed 1395: a 12 %-share picture 1.6 DoF from a
    29 % one, read as 86σ, 83σ between 100σ and 49σ)."""
    g = np.diff(s)
    if g.size < 3:
        return np.zeros(0, dtype=np.intp)
    a, b, c = g[:-2], g[1:-1], g[2:]
    j = np.arange(1, g.size - 1)
    noise = np.sqrt(6.0) * np.maximum.reduce([sigma[j - 1], sigma[j], sigma[j + 1], sigma[j + 2]])
    run = (np.sign(a) == np.sign(b)) & (np.sign(b) == np.sign(c)) & (b != 0)
    flat = (np.abs(a) - np.abs(b) > k * noise) & (np.abs(c) - np.abs(b) > k * noise)
    high = (s[j] > k * sigma[j]) & (s[j + 1] > k * sigma[j + 1])
    return j[run & flat & high]


def with_samples(curve: SplitCurve, want: NDArray[np.int64], step: float,
                  sweep: Callable[[NDArray], SplitCurve]) -> SplitCurve:
    """``curve`` with the grid samples ``want · step`` (m) it lacks swept and joined in."""
    new = np.setdiff1d(want, np.round(curve.d / step).astype(np.int64))
    return curve.join(sweep(new * step)) if new.size else curve
