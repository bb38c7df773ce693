"""The search itself: the stages of :mod:`paraxial.lightfield.search` in order."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._validate import finite_scalar
from ...bundle import RayBundle
from ..focus import FOCUS_NOISE, focus_measure
from ..io import LightField
from ..refocus import Window
from ..source import RaySource, as_source
from .detect import active_regions, bonferroni_k, candidates, significant, sweep_regions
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
from .refine import needs_second_look, reexamine, refine, verify
from .sweep import Passes, PointScorer, SplitSweeper, halves, robust_sigma, strided

#: Default family-wise false-alarm probability of the final test.
ALPHA = 0.01
#: Screening false-alarm probability of the surveys and of detection (a missed stretch is
#: costly, an extra one cheap). Kept from the finder's earlier version (set on the embedded
#: light field); the family benchmark measures its spurious rate, it did not choose it.
ALPHA_SURVEY = 0.2
#: Padding of each survey stretch handed to detection, in survey depths of field.
PAD = 0.5
#: Tests the final threshold is Bonferroni-safe over, per detection sample: detection and
#: refinement (a third when wide peaks get a second look).
N_FINAL_TESTS = 2


@dataclass
class _Run:
    """State shared by the stages of one search."""

    rays: RaySource
    plan: SearchPlan
    measure: Any
    model: Any
    passes: Passes
    curves: list[FocusCurve] = field(default_factory=list)
    thresholds: dict[str, float] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def centre(self) -> tuple[float, float]:
        return (self.plan.window.center_x, self.plan.window.center_y)

    @property
    def local(self) -> Window:
        return Window(0.0, 0.0, self.plan.window.width)

    def sweeper(self, name: str) -> SplitSweeper:
        lv = self.plan.level(name)
        return SplitSweeper(halves(self.rays, lv.n_rays, self.centre), self.local,
                            lv.n_pixels, self.measure, self.model, self.passes)

    def scorer(self, name: str, step: float) -> PointScorer:
        lv = self.plan.level(name)
        return PointScorer(strided(self.rays, lv.n_rays, self.centre), self.local,
                           lv.n_pixels, step, self.measure, self.model, self.passes)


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
    return active_regions(ds, curve.score, sig, k, PAD * lv.depth_of_field, peaks)


def _detect(run: _Run, regions: list[tuple[float, float]]) -> tuple[list[Candidate], int,
                                                                     SplitSweeper | None]:
    """Detection sweeps of the stretches (extended while still significant at their ends);
    the candidate peaks at the screening threshold, and the number of samples swept."""
    la, lb = run.plan.level("A"), run.plan.level("B")
    if not regions:
        run.thresholds["B"] = bonferroni_k(ALPHA_SURVEY, 1)
        return [], 0, None
    sweeper = run.sweeper("B")
    m0 = int(sum(np.ceil((b - a) / lb.step) + 1 for a, b in regions))
    run.passes.expect(m0)
    n_ext = int(np.ceil(la.depth_of_field / 2 / lb.step))
    runs = sweep_regions(regions, sweeper, lb.step, run.plan.d_range, n_ext,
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
    return cands, m_b, sweeper


def _refine_all(run: _Run, cands: list[Candidate], k_final: float,
                sweeper_b: SplitSweeper | None, second_look: bool) -> list[Candidate]:
    """Second looks at wide or lopsided peaks, refinement of the rest, the verdict."""
    lb, lc, lz = (run.plan.level(n) for n in "BCZ")
    at_c = run.scorer("C", lc.step)
    at_b = PointScorer(_merged(sweeper_b), run.local, lb.n_pixels, lb.step / 2,
                       run.measure, run.model, run.passes) if sweeper_b else None
    run.passes.expect(5 * len(cands))
    sweeper_z = None
    out: list[Candidate] = []
    for c in cands:
        if second_look and run.model is not None and needs_second_look(c, lb):
            sweeper_z = sweeper_z or run.sweeper("Z")
            looked = reexamine(c, sweeper_z, lz, lb, k_final)
            if looked[0].level == "Z":
                out.extend(looked)
                continue
        refine(c, at_c, at_b, lc, lb, run.thresholds["B"], run.model is not None)
        out.append(c)
    if run.model is None:                         # no noise model at C: detection decides
        return sorted((c for c in out if c.z_detect > k_final), key=lambda q: q.distance)
    return verify(out, k_final, at_c)


def _merged(sw: SplitSweeper) -> RayBundle:
    a, b = sw.pair
    return RayBundle.concatenate([a, b])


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
           progress: bool | Progress = False, second_look: bool = False) -> SearchResult:
    """Find every hidden picture (see :mod:`paraxial.lightfield.search`).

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
    second_look : bool
        Re-sweep each detection peak wider than
        :data:`~paraxial.lightfield.search.refine.WIDE_DOF` depths of field, or lopsided, at
        level Z (the finest pixels, all the rays up to 7.5 M) and split it where Z shows two
        peaks. Off by default: on the embedded 7.5 M-ray field its sweeps took 25 s where the
        whole default search took 4 s (same busy machine), and its thresholds are first
        guesses, not yet measured on the family (see ``docs/lightfield_search.md``).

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
    run = _Run(b, plan, fm, FOCUS_NOISE.get(measure), Passes(report))
    try:
        regions = _survey(run, "A")
        run.seconds["survey"] = time.perf_counter() - t0
        cands, m_b, sweeper_b = _detect(run, sorted(regions))
        run.seconds["detect"] = time.perf_counter() - t0 - run.seconds["survey"]
        tests = N_FINAL_TESTS + int(second_look)
        run.thresholds["C"] = k_final = bonferroni_k(alpha, tests * max(m_b, 1))
        t1 = time.perf_counter()
        kept = _refine_all(run, cands, k_final, sweeper_b, second_look)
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
        use_final = np.isfinite(c.prominence_final) and c.z_final >= c.z_detect
        prom, noise = ((c.prominence_final, c.noise_final) if use_final
                       else (c.prominence, c.noise))
        found.append(FoundImage(c.distance, c.score, prom, noise, img, win.extent,
                                c.depth_of_field, c.level if use_final else "B"))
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
