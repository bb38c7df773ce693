"""The search itself: the stages of :mod:`paraxial.lightfield.finder` in order."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._validate import finite_scalar
from ...bundle import RayBundle
from ..focus import FOCUS_NOISE, FOCUS_NOISE_TERMS, focus_measure
from ..io import LightField
from ..refocus import Window
from ..source import RaySource, as_source
from .detect import (
    Peak,
    active_regions,
    active_spans,
    bonferroni_k,
    candidates,
    significant,
    sweep_regions,
)
from .place import place
from .plan import plan_search
from .records import (
    Candidate,
    DetectionLimit,
    FocusCurve,
    FoundImage,
    Progress,
    SearchPlan,
    SearchResult,
)
from .refine import resolve
from .sweep import Passes, SplitSweeper, halves, robust_sigma
from .verdict import verdict

#: Default family-wise false-alarm probability of the final test.
ALPHA = 0.01
#: Screening false-alarm probability of the surveys and of detection (a missed stretch is
#: costly, an extra one cheap). Kept from the finder's earlier version (set on the embedded
#: light field); the family benchmark measures its spurious rate, it did not choose it.
ALPHA_SURVEY = 0.2
#: Padding of each survey stretch handed to detection, in survey depths of field.
PAD = 0.25
#: Survey depths of field detection may extend a stretch past the search range, where its
#: curve still stands high at the range's end, so that a picture at the range's bound shows
#: as a maximum, not as the rising end of the sweep. Set a priori (a focus peak falls within
#: one depth of field either side of its picture). Check seed 1583 showed the case: a
#: picture 2 mm inside the −257 mm bound, under a cone narrower than the bundle's, was the
#: rising end of the survey and of detection, and missed. Widening the range itself (a
#: first version) moved the survey's grid everywhere and gave 1-2 of the 120 noise fields
#: 20000-20119 a detection; reaching past it only where detection is still high leaves
#: every sweep inside the range as it was.
EDGE_PAD_DOF = 1.0
#: A survey peak within this many survey depths of field of a kept picture is that picture.
FAINT_NEAR_DOF = 1.0
#: A survey peak wider at half prominence than this many survey depths of field is the
#: smooth envelope of the rays, not a picture: at coarse pixels the footprint of a
#: structureless bundle has Laplacian energy of its own, peaking where it is most compact.
#: On the six pure-noise fields of the tuning seeds (1000-1049) that envelope peak was
#: 2.6-4.7 wide, every picture's survey peak 0.4-2.2 (the 10 %-share picture of the tests:
#: 0.97); 2.0 lies between.
FAINT_MAX_WIDTH_DOF = 2.0
#: A survey peak within this many survey depths of field of the rays' most compact plane is
#: not reported when nothing else was found: there the smooth envelope of a structureless
#: bundle peaks, and a narrow noise bump on it passes the width rule. On 120 pure-noise
#: fields drawn as the family's (seeds 20000-20119) 70 had a survey peak above the final
#: threshold, all within 1.56 of the most compact plane; 3 passed the width rule (2.5 %, at a
#: false-alarm rate meant to be 1 %). In family fields (seeds 550-749) no true picture was
#: found by the survey alone with nothing else kept. 2.0 covers the noise fields' spread.
FAINT_ENVELOPE_DOF = 2.0
#: Tests per level-C sample the final threshold is Bonferroni-safe over: its peaks and its
#: sub-zero dips (the detection samples count once).
N_FINAL_TESTS = 2


@dataclass
class _Run:
    """State shared by the stages of one search."""

    rays: RaySource
    plan: SearchPlan
    measure: Any
    model: Any
    passes: Passes
    terms: Any = None
    curves: list[FocusCurve] = field(default_factory=list)
    thresholds: dict[str, float] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    survey_peaks: list[Peak] = field(default_factory=list)
    survey_score: Any = None
    m_survey: int = 0
    active_b: list[tuple[float, float]] = field(default_factory=list)
    last_sweeper: tuple[tuple[str, int], SplitSweeper] | None = None

    @property
    def centre(self) -> tuple[float, float]:
        return (self.plan.window.center_x, self.plan.window.center_y)

    @property
    def local(self) -> Window:
        return Window(0.0, 0.0, self.plan.window.width)

    def sweeper(self, name: str, n_rays: int | None = None) -> SplitSweeper:
        lv = self.plan.level(name)
        n = lv.n_rays if n_rays is None else min(n_rays, lv.n_rays)
        # the last subset is kept (placement reuses level C's; older ones are let go, so at
        # most one copy of rays is held beyond the one being made)
        if self.last_sweeper is None or self.last_sweeper[0] != (name, n):
            self.last_sweeper = None
            self.last_sweeper = ((name, n), SplitSweeper(
                halves(self.rays, n, self.centre), self.local, lv.n_pixels, self.measure,
                self.model, self.passes, self.terms if lv.dithered else None))
        return self.last_sweeper[1]


def _survey(run: _Run, name: str) -> list[tuple[float, float]]:
    """Sweep the whole range at level ``name``; the stretches where it stands above 0."""
    lv = run.plan.level(name)
    lo, hi = run.plan.d_range
    ds = np.linspace(lo, hi, int(np.ceil((hi - lo) / lv.step)) + 1)
    run.passes.expect(ds.size)
    curve = run.sweeper(name)(ds)
    sig = curve.noise()
    run.curves.append(FocusCurve(name, ds, curve.score, sig, lv.n_pixels,
                                 run.plan.level(name).n_rays, lv.depth_of_field))
    run.thresholds[name] = k = bonferroni_k(ALPHA_SURVEY, ds.size)
    peaks = significant(ds, curve.score, sig, k)
    run.survey_peaks, run.survey_score, run.m_survey = peaks, curve.score, ds.size
    return active_regions(ds, curve.score, sig, k, PAD * lv.depth_of_field, peaks)


def _detect(run: _Run, regions: list[tuple[float, float]]) -> tuple[list[Candidate], int]:
    """Detection sweeps of the stretches (extended while still significant at their ends,
    up to :data:`EDGE_PAD_DOF` past the search range);
    the candidate peaks at the screening threshold, and the number of samples swept."""
    la, lb = run.plan.level("A"), run.plan.level("B")
    if not regions:
        run.thresholds["B"] = bonferroni_k(ALPHA_SURVEY, 1)
        return [], 0
    sweeper = run.sweeper("B")
    m0 = int(sum(np.ceil((b - a) / lb.step) + 1 for a, b in regions))
    run.passes.expect(m0)
    n_ext = int(np.ceil(la.depth_of_field / 2 / lb.step))
    pad = EDGE_PAD_DOF * la.depth_of_field
    reach = (run.plan.d_range[0] - pad, run.plan.d_range[1] + pad)
    runs = sweep_regions(regions, sweeper, lb.step, reach, n_ext,
                         bonferroni_k(ALPHA_SURVEY, max(m0, 1)))
    m_b = int(sum(r.d.size for r in runs))
    run.thresholds["B"] = k_screen = bonferroni_k(ALPHA_SURVEY, max(m_b, 1))
    floor = robust_sigma([r.delta for r in runs])
    cands: list[Candidate] = []
    for i, r in enumerate(runs):
        sig = r.noise(floor)
        run.curves.append(FocusCurve("B", r.d, r.score, sig, lb.n_pixels, sweeper.n_rays,
                                     lb.depth_of_field))
        cands.extend(candidates(r.d, r.score, sig, k_screen, i))
        run.active_b.extend(active_spans(r.d, r.score > k_screen * sig))
    return cands, m_b


def _resolve_all(run: _Run, cands: list[Candidate], m_b: int, alpha: float
                 ) -> list[Candidate]:
    """Level-C sweeps (:func:`~paraxial.lightfield.finder.refine.resolve`), the final
    threshold, the verdict, and the faint survey peaks."""
    lb, lc = run.plan.level("B"), run.plan.level("C")
    if run.model is None or not cands:           # no noise model: detection decides
        run.thresholds["C"] = k = bonferroni_k(alpha, run.m_survey + m_b)
        kept = [c for c in cands if c.z_detect > k]
        return sorted(kept + _faint(run, kept, k), key=lambda q: q.distance)
    # whether level C sees the strongest peak is judged at the threshold the survey and
    # detection alone would have; the final one also covers the level-C samples
    looked = resolve(cands, run.active_b, lambda n: run.sweeper("C", n), lb, lc,
                     bonferroni_k(alpha, run.m_survey + m_b),
                     lambda m: bonferroni_k(alpha, run.m_survey + m_b + N_FINAL_TESTS * m))
    curves = [curve for _, curve in looked if curve is not None]
    m_c = sum(curve.d.size for curve in curves)
    for curve in curves:
        run.curves.append(FocusCurve("C", curve.d, curve.score, curve.noise(), lc.n_pixels,
                                     lc.n_rays, lc.depth_of_field))
    run.thresholds["C"] = k_final = bonferroni_k(
        alpha, run.m_survey + m_b + N_FINAL_TESTS * m_c)
    kept = place(verdict(looked, k_final, lc, lb,
                         lambda a, b: run.sweeper("C").texture_difference(a, b)),
                 curves, lambda: run.sweeper("C"), lc)
    return sorted(kept + _faint(run, kept, k_final), key=lambda q: q.distance)


def _faint(run: _Run, kept: list[Candidate], k: float) -> list[Candidate]:
    """Survey peaks significant at ``k`` on their own, no wider than a picture's
    (:data:`FAINT_MAX_WIDTH_DOF`), that nothing kept lies near (within
    :data:`FAINT_NEAR_DOF` survey depths of field): pictures too faint for the finer levels,
    which coarse pixels (more rays per pixel) still show. With nothing kept, a peak at the
    rays' most compact plane (:data:`FAINT_ENVELOPE_DOF`) is the bundle's own envelope."""
    la = run.plan.level("A")
    envelope = FAINT_ENVELOPE_DOF * la.depth_of_field
    out = []
    for p in run.survey_peaks:
        if not kept and abs(p.distance - run.plan.compact_distance) <= envelope:
            continue
        if p.prominence > k * p.noise and p.width <= FAINT_MAX_WIDTH_DOF * la.depth_of_field \
                and all(abs(c.distance - p.distance) > FAINT_NEAR_DOF * la.depth_of_field
                        for c in kept):
            c = Candidate(p.distance, p.prominence, p.noise, p.support[0], p.support[1], -1,
                          float(run.survey_score[p.index]), half_widths=p.half_widths,
                          support=p.support)
            c.depth_of_field, c.level = la.depth_of_field, "A"
            out.append(c)
    return out


def _limit(run: _Run, k_final: float) -> DetectionLimit:
    """The faintest focus peak that would have counted, from the detection noise."""
    # the most sensitive sweep that ran: detection, else the survey (nothing handed on)
    level = "B" if any(c.level == "B" for c in run.curves) else "A"
    curves = [c for c in run.curves if c.level == level]
    sd = float(np.median(np.concatenate([c.noise for c in curves])))
    n = curves[0].n_rays
    px = curves[0].n_pixels
    return DetectionLimit(k_final, sd, k_final * sd, n, (
        f"a picture needed a focus peak {k_final:.2f}σ above the shot noise "
        f"(σ = {sd:.2e}, so a prominence of {k_final * sd:.2e}) with {n:,} rays on "
        f"{px}² px; the significance of a peak grows about in proportion to the rays, so a "
        f"picture that would stand out with fewer than ~{k_final:.0f}× less signal is not "
        f"claimed"))


def _progress(progress: bool | Progress | None):
    if callable(progress):
        return progress, None
    if not progress:
        return None, None
    from tqdm.auto import tqdm

    bar = tqdm(total=0, desc="light-field search", unit="refocus", leave=False)

    def report(done: int, total: int) -> None:
        bar.total = total
        bar.update(done - bar.n)

    return report, bar


def search(lf: LightField | RayBundle | RaySource, *, measure: str = "laplacian",
           alpha: float = ALPHA, window: Window | None = None,
           d_range: tuple[float, float] | None = None,
           n_pixels: int | None = None, render: bool = True,
           progress: bool | Progress = False) -> SearchResult:
    """Find every hidden picture (see :mod:`paraxial.lightfield.finder`).

    Parameters
    ----------
    lf : LightField, RayBundle or RaySource
        In memory, or a file read in chunks (:class:`paraxial.lightfield.stream.ChunkedSource`):
        the levels use subsets and the renders one streamed pass, so memory stays bounded.
    measure : str
        A noise-corrected focus measure of :data:`~paraxial.lightfield.FOCUS_MEASURES`.
    alpha : float
        Family-wise false-alarm probability: with pure noise the chance of reporting anything
        is at most about ``alpha``.
    window, d_range, n_pixels
        Overrides of the data-derived plan (:func:`plan_search`).
    render : bool
        Render each found picture in colour (all rays, level C's pixels).
    progress : bool or callable
        ``True``: a tqdm bar; a callable: ``progress(done, total)`` after each refocus.
    Returns
    -------
    SearchResult
        ``found`` sorted by distance; ``limit`` the detection limit reached.
    """
    alpha = finite_scalar("alpha", alpha)
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha!r}")
    fm = focus_measure(measure)
    b = as_source(lf)
    t0 = time.perf_counter()
    plan = plan_search(b, window=window, d_range=d_range, n_pixels=n_pixels)
    report, bar = _progress(progress)
    run = _Run(b, plan, fm, FOCUS_NOISE.get(measure), Passes(report),
               FOCUS_NOISE_TERMS.get(measure))
    try:
        regions = _survey(run, "A")
        run.seconds["survey"] = time.perf_counter() - t0
        cands, m_b = _detect(run, sorted(regions))
        run.seconds["detect"] = time.perf_counter() - t0 - run.seconds["survey"]
        t1 = time.perf_counter()
        kept = _resolve_all(run, cands, m_b, alpha)
        k_final = run.thresholds["C"]
        run.seconds["refine"] = time.perf_counter() - t1
    finally:
        if bar is not None:
            bar.close()
    t2 = time.perf_counter()
    lc, win = plan.level("C"), plan.window
    found = []
    images = (b.refocus_many([c.distance for c in kept], win.width, lc.n_pixels, color=True,
                             center=(win.center_x, win.center_y))
              if render and kept else [None] * len(kept))
    for c, img in zip(kept, images, strict=True):
        at_c = c.level == "C"
        prom, noise = ((c.prominence_final, c.noise_final) if at_c
                       else (c.prominence, c.noise))
        found.append(FoundImage(c.distance, c.score, prom, noise, img, win.extent,
                                c.depth_of_field, c.level, c.kind))
    s = run.seconds
    s["render"] = time.perf_counter() - t2
    s["search"] = s["survey"] + s["detect"] + s["refine"]
    s["total"] = time.perf_counter() - t0
    return SearchResult(tuple(sorted(found, key=lambda f: f.distance)), tuple(run.curves),
                        plan, measure, alpha, run.thresholds, run.passes.done, s,
                        _limit(run, k_final))


def find_images(lf: LightField | RayBundle | RaySource, **kwargs: Any) -> list[FoundImage]:
    """The pictures hidden in a light field, sorted by distance (see :func:`search`).

    Examples
    --------
    >>> from paraxial.lightfield import noise_lightfield
    >>> find_images(noise_lightfield(200_000, rng=1))    # nothing to find
    []
    """
    return list(search(lf, **kwargs).found)
