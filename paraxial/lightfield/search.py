"""Finding the hidden pictures of a light field: a coarse-to-fine focus sweep with a noise test.

How it works (every choice below is derived from the data; there is no tuned threshold):

1. **Plan** (:func:`plan_search`). From a strided pilot subset of the rays: the angular
   spread ``θ_rms``; the plane ``d*`` where the rays are most compact
   (``d* = −Σcov(x, θ)/Σvar(θ)``); a fixed square window holding 99 % of the rays there; and
   the search range. A picture at depth ``D`` spreads its rays over ``|D − d*|·Δθ`` at
   ``d*`` (``Δθ`` the 99 % angular span), so ``|D − d*| ≤ span/Δθ``; the range is
   ``±(|d*| + 1.25·span/Δθ)``, both signs of ``d``.
2. **Levels** (:data:`LEVELS`). The depth of field of a refocus is about ``pixel/θ_rms``;
   each level samples ``d`` at a fraction of its own depth of field
   (:data:`STEP_FRACTIONS`), so no picture falls between two samples, and sizes its pixels
   for a fixed budget of rays per pixel (shot noise of the score ∝ 1/rays). Level A
   (survey): the whole range, ≥ 32² px, ≤ 200 k rays, steps of a third of its depth of
   field. Level B (detection): only the stretches where A stands above 0 (padded by half
   A's depth of field), each extended while B's own curve is still significant at its end,
   ≥ 40² px (sized for 2 M rays), ≤ 3 M rays, steps of half its depth of field. Level C
   (refinement): each candidate peak with ≤ 2.5 M rays on pixels sized for 3 M, a
   three-point parabola in steps of half C's depth of field; a picture that C's finer
   pixels do not see above their noise, or whose refinement walks out of its own B basin
   (into a neighbour's peak), is refined on B instead (and carries B's depth of field).
   Colour only for the final renders. Every subset is spread evenly over the whole file
   (no assumption that it is shuffled), copied once and centred on the window ("trace
   once, refocus many").
3. **Noise test.** The noise ``σ(d)`` of the corrected Laplacian score comes from its
   Poisson model (:func:`~paraxial.lightfield.focus.laplacian_energy_std`), floored by a
   model-free bound: at A and B every sample is also scored on two disjoint halves of the
   rays, and the r.m.s. of half their difference, divided by √2, is (in expectation) a lower
   bound on the noise of the full score, whatever the statistics of the rays.
   A local maximum of the B curve is a candidate at a lenient screening level; it counts as a
   picture when its prominence above the neighbouring dips exceeds ``k·sqrt(σ_peak² +
   σ_dip²)`` at level B or, re-measured, at level C, with ``k = Φ⁻¹(1 − α/(2m))``: a
   one-sided Gaussian test at family-wise false-alarm rate ``α`` (default 0.01), made
   Bonferroni-safe over the ``m`` detection samples and the two levels. Pure noise then
   yields nothing with probability ≥ 1 − α. Pixel floors keep the smooth envelope of the
   rays (no picture) below the noise.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter1d
from scipy.signal import find_peaks
from scipy.stats import norm

from .._validate import finite_scalar, positive_int
from ..bundle import RayBundle
from .focus import FOCUS_NOISE, focus_measure
from .io import LightField, as_bundle
from .refocus import Window, refocused_images
from .source import RaySource, as_source

#: Default family-wise false-alarm probability of the detection test (level B).
ALPHA = 0.01
#: The levels: (name, most rays used, rays that set the pixel size, rays per pixel, fewest
#: pixels per side). The pixel size of a level is fixed by binning a budget of rays per pixel
#: (coarser pixels carry more rays each and so see fainter pictures, but resolve less depth);
#: the floor on the pixel count keeps a smooth ray envelope (no picture) below the noise.
#: The detection level B then uses up to 3 M rays on those pixels (and C up to 2.5 M): in
#: the shot-noise regime the significance of a peak grows about in proportion to the rays,
#: and each costs one binning pass per step. On the embedded 7.5 M-ray light field, 10 seeds:
#: B on 2 M rays (C 3 M, B in steps of a third) left the weakest picture at 3.9-7 sigma
#: against k ~3.5 and missed one; B on 3 M in steps of a half gives 5.0-9.4 sigma, none
#: missed, at the same cost (7.5 M rays: 11-14 sigma at about twice the cost).
#: A surveys, B detects, C refines.
LEVELS: tuple[tuple[str, int, int, int, int], ...] = (
    ("A", 200_000, 200_000, 400, 32), ("B", 3_000_000, 2_000_000, 800, 40),
    ("C", 2_500_000, 3_000_000, 300, 48))
#: Each level's sweep step as a fraction of its own depth of field (A, B, C). B at a third
#: cost half as much again for no gain in significance measured on the embedded light field;
#: A at a half lost pictures (the active regions it hands to B came out too narrow).
STEP_FRACTIONS: tuple[float, float, float] = (1 / 3, 1 / 2, 1 / 2)
#: Padding of each survey stretch handed to detection, in survey depths of field.
PAD = 0.5
#: Screening false-alarm probability at the survey level (misses are costly, extra regions cheap).
ALPHA_SURVEY = 0.2


@dataclass(frozen=True)
class Level:
    """One level of the coarse-to-fine search."""

    name: str
    n_pixels: int
    n_rays: int
    step: float
    depth_of_field: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class SearchPlan:
    """What the search derived from the data before sweeping.

    Attributes
    ----------
    window : Window
        The fixed refocus window (m).
    d_range : (float, float)
        Searched refocus distances (m), both signs.
    compact_distance : float
        ``d*``, where the rays are most compact (m).
    theta_rms : float
        R.m.s. ray angle per axis (rad).
    levels : tuple of Level
        Survey (A), detection (B) and refinement (C) levels.
    n_rays : int
        Rays in the light field.
    """

    window: Window
    d_range: tuple[float, float]
    compact_distance: float
    theta_rms: float
    levels: tuple[Level, ...]
    n_rays: int

    def level(self, name: str) -> Level:
        """The level called ``name``."""
        return next(lv for lv in self.levels if lv.name == name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"window": dict(self.window.__dict__), "d_range": list(self.d_range),
                "compact_distance": self.compact_distance, "theta_rms": self.theta_rms,
                "levels": [lv.to_dict() for lv in self.levels], "n_rays": self.n_rays}


@dataclass(frozen=True)
class FocusCurve:
    """Focus score against refocus distance for one sweep (one region of one level).

    ``score`` is the mean of the two half-ray scores and ``noise`` its standard deviation
    estimated from their difference (NaN when the sweep was not split).
    """

    level: str
    distance: NDArray[np.float64]
    score: NDArray[np.float64]
    noise: NDArray[np.float64]
    n_pixels: int
    n_rays: int
    depth_of_field: float


@dataclass(frozen=True)
class FoundImage:
    """One picture found in the light field.

    Attributes
    ----------
    distance : float
        Signed refocus distance (m); negative = the picture lies before the recording plane.
    score : float
        Focus score at ``distance`` at the refinement level.
    prominence : float
        Height of its focus peak above the higher neighbouring dip (at ``level``).
    noise : float
        Shot-noise standard deviation of that prominence (same level and units).
    image : ndarray or None
        ``(n, n, 3)`` float32 linear colour render at ``distance`` (``None`` if not rendered).
    extent : (float, float, float, float)
        ``(x_min, x_max, y_min, y_max)`` of ``image`` (m).
    depth_of_field : float
        Depth of field (m) of the level that refined ``distance`` (C, or B where C's finer
        pixels cannot see the picture above their noise): the scale of its accuracy.
    level : str
        The level (``"B"`` or ``"C"``) at which ``prominence`` and ``noise`` were measured:
        whichever showed the peak more significantly.
    """

    distance: float
    score: float
    prominence: float
    noise: float
    image: NDArray[np.float32] | None
    extent: tuple[float, float, float, float]
    depth_of_field: float
    level: str = "C"

    @property
    def significance(self) -> float:
        """``prominence / noise``: how many noise standard deviations the peak stands out."""
        return self.prominence / self.noise if self.noise > 0 else float("inf")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (without the image)."""
        return {"distance": self.distance, "score": self.score, "prominence": self.prominence,
                "noise": self.noise, "significance": self.significance,
                "depth_of_field": self.depth_of_field, "level": self.level,
                "extent": list(self.extent)}


@dataclass(frozen=True)
class SearchResult:
    """Everything :func:`search` did: found pictures, curves, plan and timings."""

    found: tuple[FoundImage, ...]
    curves: tuple[FocusCurve, ...]
    plan: SearchPlan
    measure: str
    alpha: float
    thresholds: dict[str, float]
    n_refocus: int
    seconds: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"found": [f.to_dict() for f in self.found], "plan": self.plan.to_dict(),
                "measure": self.measure, "alpha": self.alpha, "thresholds": self.thresholds,
                "n_refocus": self.n_refocus, "seconds": self.seconds}


# --------------------------------------------------------------------------------------------
# planning


def _centred(b: RayBundle, center: tuple[float, float]) -> RayBundle:
    """``b`` (fresh contiguous arrays, no colour) with positions shifted by ``-center`` in
    place (prepared once, so each refocus skips that pass)."""
    dt = b.x.dtype.type
    if center[0]:
        b.x[...] -= dt(center[0])
    if center[1]:
        b.y[...] -= dt(center[1])
    return b


def _strided(src: RaySource, n: int,
             center: tuple[float, float] = (0.0, 0.0)) -> RayBundle:
    """About ``min(n, len(src))`` rays spread evenly over the file (no assumption that it is
    shuffled: a file written picture by picture still gives each picture its share), as
    contiguous centred copies."""
    return _centred(src.spread(max(n, 1)), center)


def _halves(src: RaySource, n: int,
            center: tuple[float, float] = (0.0, 0.0)) -> tuple[RayBundle, RayBundle]:
    """Two disjoint subsets of ``min(n, len(src)) // 2`` rays each, interleaved over the
    whole file (positions shifted by ``-center``)."""
    both = src.spread(2 * (min(n, len(src)) // 2))
    return tuple(_centred(RayBundle._unchecked(
        *(np.ascontiguousarray(a[k::2]) for a in (both.x, both.y, both.theta_x, both.theta_y)),
        None), center) for k in (0, 1))


def plan_search(lf: LightField | RayBundle | RaySource, *, window: Window | None = None,
                d_range: tuple[float, float] | None = None,
                n_pixels: int | None = None) -> SearchPlan:
    """Derive the window, search range, angular spread and levels from the rays.

    Parameters
    ----------
    lf : LightField, RayBundle or RaySource
        In memory, or a file read in chunks (:mod:`paraxial.lightfield.stream`).
    window : Window, optional
        Override the derived window.
    d_range : (float, float), optional
        Override the derived range of refocus distances (m).
    n_pixels : int, optional
        Pixels per side at the finest level (default from the ray count: ~180 rays per pixel,
        between 40 and 200).

    Returns
    -------
    SearchPlan
    """
    b = as_source(lf)
    n_total = len(b)
    if n_total < 1000:
        raise ValueError(f"lf must hold at least 1000 rays to search, got {n_total}")
    pilot = _strided(b, 250_000)
    x, y, tx, ty = (a.astype(np.float64) for a in (pilot.x, pilot.y, pilot.theta_x,
                                                  pilot.theta_y))
    vtx, vty = float(tx.var()), float(ty.var())
    if not vtx + vty > 0:
        raise ValueError("the rays all have the same angle: a light field needs angular "
                         "spread to refocus")
    theta_rms = float(np.sqrt((vtx + vty) / 2))
    cov = float(np.mean((x - x.mean()) * (tx - tx.mean())) +
                np.mean((y - y.mean()) * (ty - ty.mean())))
    d_star = -cov / (vtx + vty)
    xs, ys = x + d_star * tx, y + d_star * ty
    qx = np.percentile(xs, [0.5, 99.5])
    qy = np.percentile(ys, [0.5, 99.5])
    span_x, span_y = float(qx[1] - qx[0]), float(qy[1] - qy[0])
    if window is None:
        width = 1.04 * max(span_x, span_y)
        if not width > 0:
            raise ValueError("the rays have no positional spread at their most compact plane")
        window = Window(float(qx.mean()), float(qy.mean()), width)
    # Resolution from the ray count: the shot noise of a sharpness score falls with the rays
    # per pixel, so each level bins a fixed budget of rays per pixel (LEVELS).
    sizes = []
    for _, _, m_px, rpp, lowest in LEVELS:
        sizes.append(int(np.clip(round(np.sqrt(min(m_px, n_total) / rpp)), lowest, 200)))
    if n_pixels is not None:
        n_c = positive_int("n_pixels", n_pixels)
        if n_c < 16:
            raise ValueError(f"n_pixels must be >= 16, got {n_c}")
        sizes[2] = n_c
    sizes[1] = min(sizes[1], sizes[2])
    sizes[0] = min(sizes[0], sizes[1])
    levels = []
    for (name, m, _, _, _), npx, frac in zip(LEVELS, sizes, STEP_FRACTIONS, strict=True):
        dof = window.pixel(npx) / theta_rms
        levels.append(Level(name, npx, min(m, n_total), dof * frac, dof))
    if d_range is None:
        dth_x = float(np.subtract(*np.percentile(tx, [99.5, 0.5])))
        dth_y = float(np.subtract(*np.percentile(ty, [99.5, 0.5])))
        reach = 1.25 * max(span_x / max(dth_x, 1e-300), span_y / max(dth_y, 1e-300))
        d_max = max(abs(d_star) + reach, 6 * levels[0].depth_of_field)
        d_range = (-d_max, d_max)
    else:
        lo, hi = (finite_scalar("d_range", v) for v in d_range)
        if not hi > lo:
            raise ValueError(f"d_range must be (low, high) with high > low, got {d_range!r}")
        d_range = (lo, hi)
    return SearchPlan(window, (float(d_range[0]), float(d_range[1])), float(d_star),
                      theta_rms, tuple(levels), n_total)


# --------------------------------------------------------------------------------------------
# sweeping and the noise test


def _counts(rays: RayBundle, d: float, window: Window, n: int) -> NDArray[np.float64]:
    return refocused_images(rays, d, window, n)[0]


def _score(rays: RayBundle, d: float, window: Window, n: int, measure) -> float:
    return measure(_counts(rays, d, window, n))


def _sweep_split(halves: tuple[RayBundle, RayBundle], ds: NDArray, window: Window, n: int,
                 measure, model, bar) -> tuple[NDArray, NDArray, NDArray]:
    """At every ``d``: the score of both halves together, the half-difference of the two
    half scores, and the model noise of the full score (NaN without a model)."""
    full = np.empty(ds.size)
    delta = np.empty(ds.size)
    sd = np.full(ds.size, np.nan)
    for i, d in enumerate(ds):
        ca = _counts(halves[0], float(d), window, n)
        cb = _counts(halves[1], float(d), window, n)
        delta[i] = (measure(ca) - measure(cb)) / 2
        ca += cb
        full[i] = measure(ca)
        if model is not None:
            sd[i] = model(ca)
        bar.update(1)
    return full, delta, sd


def _noise(delta: NDArray, model_sd: NDArray, delta_floor: float,
           half_window: int = 3) -> NDArray:
    """Noise standard deviation of the full score at each sample.

    ``delta`` is half the difference of the two half-ray scores. Its local r.m.s. (over
    ±``half_window`` samples, floored by the robust global value) is the noise of the
    *half-mean*, which lies between 1 and √2 times the noise of the full score (√2 where shot
    noise dominates, 1 where the signal–noise term does); divided by √2 it is a model-free
    lower bound. Where the measure has a Poisson model (``model_sd``), the larger of the two
    is used — so over-dispersed data (duplicated or correlated rays) cannot fool the model.
    """
    local = np.sqrt(uniform_filter1d(delta**2, size=2 * half_window + 1, mode="nearest"))
    split = np.maximum(local, delta_floor)
    if np.all(np.isnan(model_sd)):
        return split
    return np.maximum(split / np.sqrt(2.0), np.nan_to_num(model_sd))


def _robust_sigma(deltas: list[NDArray]) -> float:
    allv = np.concatenate(deltas) if deltas else np.zeros(1)
    s = 1.4826 * float(np.median(np.abs(allv)))
    return s if s > 0 else float(np.sqrt(np.mean(allv**2)))


def _significant(d: NDArray, score: NDArray, sigma: NDArray, k: float) -> list[dict[str, float]]:
    """Local maxima whose prominence exceeds ``k`` noise standard deviations."""
    peaks, props = find_peaks(score, prominence=0.0)
    out = []
    for j, p in enumerate(peaks):
        lb, rb = int(props["left_bases"][j]), int(props["right_bases"][j])
        base = lb if score[lb] >= score[rb] else rb
        prom = float(props["prominences"][j])
        noise = float(np.hypot(sigma[p], sigma[base]))
        if prom > k * noise:
            # parabola through the peak and its neighbours
            y0, y1, y2 = score[p - 1], score[p], score[p + 1]
            den = y0 - 2 * y1 + y2
            shift = 0.5 * (y0 - y2) / den if den < 0 else 0.0
            shift = float(np.clip(shift, -0.5, 0.5))
            step = float(d[p + 1] - d[p])
            out.append({"index": int(p), "distance": float(d[p] + shift * step),
                        "prominence": prom, "noise": noise, "left_base": lb, "right_base": rb,
                        "support": _support(d, score, p, prom),
                        "width": float(np.subtract(*_support(d, score, p, prom, 0.5)[::-1]))})
    return out


def _support(d: NDArray, score: NDArray, p: int, prom: float,
             fraction: float = 0.25) -> tuple[float, float]:
    """Distances (m) where the peak has fallen to ``fraction`` of its prominence above base."""
    level = score[p] - (1 - fraction) * prom
    i = p
    while i > 0 and score[i] > level:
        i -= 1
    j = p
    while j < score.size - 1 and score[j] > level:
        j += 1
    return float(d[i]), float(d[j])


def _bonferroni_k(alpha: float, m: int) -> float:
    return float(norm.isf(alpha / max(m, 1)))


def _evaluate(rays: RayBundle, d: float, window: Window, n: int, measure,
              model) -> tuple[float, float]:
    """Score and model noise (NaN without a model) of one refocus."""
    c = _counts(rays, d, window, n)
    return measure(c), (model(c) if model is not None else float("nan"))


def _refine(f, d0: float, h: float) -> tuple[float, float, float]:
    """Three-point parabola around ``d0`` in steps of ``h``, walking uphill if needed.

    ``f(d) -> (score, sd)``. Returns the vertex distance, the vertex score and the noise of
    the central evaluation.
    """
    centre = d0
    for _ in range(6):
        (ym, _), (y0, s0), (yp, _) = f(centre - h), f(centre), f(centre + h)
        if y0 >= ym and y0 >= yp:
            den = ym - 2 * y0 + yp
            shift = 0.5 * (ym - yp) / den if den < 0 else 0.0
            d_hat = centre + float(np.clip(shift, -0.5, 0.5)) * h
            s_hat = y0 - 0.125 * (ym - yp) ** 2 / den if den < 0 else y0
            return d_hat, float(s_hat), s0
        centre = centre + h if yp > ym else centre - h
    y0, s0 = f(centre)
    return centre, y0, s0


def _verify(cands: list[dict[str, Any]], k: float, at_c) -> list[dict[str, Any]]:
    """Keep the candidates significant at level B or at level C.

    Each candidate carries its level-B significance ``z_b``, its refined level-C peak
    ``score``/``sd`` and the distances ``left``/``right`` of its neighbouring dips;
    ``at_c(d) -> (score, sd)`` measures level C (cached). A candidate is kept when either
    level puts it more than ``k`` σ above its base (``k`` is Bonferroni-corrected for both
    tests); its level-C prominence is the peak's height above the higher dip, measured only
    when level B alone does not decide. The weakest failing candidate is dropped first; its
    two dips merge into the lower one, which becomes the shared dip of its neighbours (as the
    prominence of the remaining peaks then demands), and the test repeats.
    """
    alive = sorted(cands, key=lambda c: c["distance"])
    while alive:
        z = []
        for c in alive:
            if c["z_b"] > k or c.get("c_blind"):      # C blind: only B can judge it
                z.append(c["z_b"])
                continue
            left, right = at_c(c["left"]), at_c(c["right"])
            base = left if left[0] >= right[0] else right
            prom = c["score"] - base[0]
            noise = float(np.hypot(c["sd"], base[1]))
            c["prominence_c"], c["noise_c"] = prom, noise
            c["z_c"] = prom / noise if noise > 0 else np.inf
            z.append(max(c["z_c"], c["z_b"]))
        worst = int(np.argmin(z))
        if z[worst] > k:
            break
        gone = alive.pop(worst)
        lower = min(gone["left"], gone["right"], key=lambda d: at_c(d)[0])
        if 1 <= worst < len(alive):                # it had a neighbour on each side
            left_n, right_n = alive[worst - 1], alive[worst]
            if left_n["region"] == gone["region"] == right_n["region"]:
                left_n["right"] = right_n["left"] = lower
    return alive


def _active_regions(d: NDArray, score: NDArray, sigma: NDArray, k: float, pad: float,
                    peaks: list[dict[str, float]]) -> list[tuple[float, float]]:
    """Stretches of ``d`` where the survey curve stands above its baseline, padded, merged.

    The baseline is 0, what the noise-corrected score of a structureless image averages to.
    (It was the median of the curve, which pictures filling much of the range lift: eight
    pictures 6-8 mm apart in 3 M rays then left two weak ones, 4σ each at the survey level,
    below "median + k·σ", and the detection never swept them.) A sample is active when it
    exceeds the baseline by ``k·σ``; pictures too faint or too
    close together to make separate peaks at the survey level still raise the curve there.
    Each run of active samples and each significant peak's support is widened by ``pad`` on
    both sides; overlapping stretches are merged.
    """
    base = 0.0
    active = score - base > k * sigma
    spans: list[tuple[float, float]] = []
    i = 0
    while i < d.size:
        if active[i]:
            j = i
            while j + 1 < d.size and active[j + 1]:
                j += 1
            spans.append((float(d[i]), float(d[j])))
            i = j + 1
        else:
            i += 1
    # a significant peak widens its region to its support, but only if it also stands above
    # the baseline itself: a noise bump between two noise dips can be "prominent" and has a
    # wide, ragged support (on the embedded light field, seed 4, one sent the detection over
    # 27 mm of empty range, doubling its cost)
    spans.extend(p["support"] for p in peaks if score[p["index"]] - base > k * sigma[p["index"]])
    lo, hi = float(d[0]), float(d[-1])
    merged: list[list[float]] = []
    for a, b in sorted((max(lo, a - pad), min(hi, b + pad)) for a, b in spans):
        if merged and a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return [(a, b) for a, b in merged]


def _sweep_regions(regions: list[tuple[float, float]], sweep, step: float,
                   d_range: tuple[float, float], n_ext: int, k: float,
                   bar) -> list[tuple[NDArray, NDArray, NDArray, NDArray]]:
    """Sweep each region on a grid of ``step``; where a region's end still stands more than
    ``k·σ`` above 0, extend it by ``n_ext`` samples at a time until the curve has fallen (or
    the range ends), absorbing a neighbouring region it reaches.

    The survey hands over where *it* saw structure; a weak picture next to a strong one can
    stay below its noise there while the finer, better-fed detection curve is still high at
    the region's edge. ``sweep(g) -> (mean, delta, sd)``. Returns ``(g, mean, delta, sd)`` per
    (merged) region.
    """
    lo, hi = d_range
    todo = [list(r) for r in regions]
    out: list[list[NDArray]] = []
    i = 0
    while i < len(todo):
        a, b_ = todo[i]
        g = np.arange(a, b_ + step / 2, step)
        parts = [g, *sweep(g)]
        for side in (1, -1):                    # extend right, then left
            while True:
                g, mean, delta, sd = parts
                sig = _noise(delta, sd, _robust_sigma([delta]))
                edge = -1 if side > 0 else 0
                if not mean[edge] > k * sig[edge]:
                    break
                new = g[edge] + side * step * np.arange(1, n_ext + 1)
                new = new[(new >= lo) & (new <= hi)]
                if side > 0 and i + 1 < len(todo) and new.size and new[-1] >= todo[i + 1][0]:
                    # reached the next region: sweep on to its end, as one region
                    new = np.arange(g[-1] + step, todo[i + 1][1] + step / 2, step)
                    todo.pop(i + 1)
                if side < 0 and out and new.size and new[-1] <= out[-1][0][-1]:
                    # reached the previous region: sweep the gap and join the two
                    gap = np.sort(new[new > out[-1][0][-1] + step / 2])
                    if gap.size:
                        bar.total += gap.size
                        ext = (gap, *sweep(gap))
                        parts = [np.concatenate([y, x]) for x, y in zip(parts, ext, strict=True)]
                    prev = out.pop()
                    parts = [np.concatenate([x, y]) for x, y in zip(prev, parts, strict=True)]
                    break
                if new.size == 0:
                    break
                new = np.sort(new)
                bar.total += new.size
                bar.refresh()
                m, dl, s_ = sweep(new)
                ext = (new, m, dl, s_)
                parts = [np.concatenate([x, y] if side > 0 else [y, x])
                         for x, y in zip(parts, ext, strict=True)]
        out.append(parts)
        i += 1
    return [(g, mean, delta, sd) for g, mean, delta, sd in out]


def search(lf: LightField | RayBundle | RaySource, *, measure: str = "laplacian",
           alpha: float = ALPHA, window: Window | None = None,
           d_range: tuple[float, float] | None = None, n_pixels: int | None = None,
           render: bool = True,
           progress: bool = False) -> SearchResult:
    """Find every hidden picture: coarse-to-fine sweep, noise test, refinement, renders.

    Parameters
    ----------
    lf : LightField, RayBundle or RaySource
        What :func:`paraxial.lightfield.load` returns (or a bundle), or a file read in chunks
        (:class:`paraxial.lightfield.stream.ChunkedSource`): the levels use subsets of at most
        3 M rays and the renders one streamed pass, so memory stays bounded.
    measure : str
        Focus measure from :data:`paraxial.lightfield.focus.FOCUS_MEASURES` (it must be
        noise-corrected so that the two half-ray curves are unbiased); default the corrected
        Laplacian energy.
    alpha : float
        Family-wise false-alarm probability of the detection test: with pure noise, the
        chance of reporting anything is at most about ``alpha``.
    window, d_range, n_pixels
        Overrides of the data-derived plan (see :func:`plan_search`).
    render : bool
        Render each found picture in colour (all rays, finest level).
    progress : bool
        Show a tqdm progress bar (one tick per refocus).

    Returns
    -------
    SearchResult
        ``found`` is sorted by distance.
    """
    from tqdm.auto import tqdm

    alpha = finite_scalar("alpha", alpha)
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha!r}")
    fm = focus_measure(measure)
    model = FOCUS_NOISE.get(measure)
    b = as_source(lf)
    t0 = time.perf_counter()
    plan = plan_search(b, window=window, d_range=d_range, n_pixels=n_pixels)
    la, lb, lc = plan.levels
    win = plan.window
    lo, hi = plan.d_range
    ds_a = np.linspace(lo, hi, int(np.ceil((hi - lo) / la.step)) + 1)
    curves: list[FocusCurve] = []
    thresholds: dict[str, float] = {}
    seconds: dict[str, float] = {}
    n_ref = 0
    with tqdm(total=ds_a.size, desc="light-field search", unit="refocus",
              disable=not progress, leave=False) as bar:
        # ---- level A: survey of the whole range
        # "trace once, refocus many": subsets copied once, centred on the window
        centre = (win.center_x, win.center_y)
        local = Window(0.0, 0.0, win.width)
        halves_a = _halves(b, la.n_rays, centre)
        mean_a, delta_a, sd_a = _sweep_split(halves_a, ds_a, local, la.n_pixels, fm, model,
                                             bar)
        n_ref += ds_a.size
        sig_a = _noise(delta_a, sd_a, _robust_sigma([delta_a]))
        curves.append(FocusCurve("A", ds_a, mean_a, sig_a, la.n_pixels, 2 * len(halves_a[0]),
                                 la.depth_of_field))
        thresholds["A"] = k_a = _bonferroni_k(ALPHA_SURVEY, ds_a.size)
        cand = _significant(ds_a, mean_a, sig_a, k_a)
        seconds["survey"] = time.perf_counter() - t0
        # ---- level B: detection inside the candidate regions
        regions = _active_regions(ds_a, mean_a, sig_a, k_a, PAD * la.depth_of_field, cand)
        grids = [np.arange(a, b_ + lb.step / 2, lb.step) for a, b_ in regions]
        m_b = int(sum(g.size for g in grids))
        bar.total = bar.n + m_b + 8 * len(regions)
        bar.refresh()
        halves_b = _halves(b, lb.n_rays, centre) if grids else None

        def sweep_b(g: NDArray) -> tuple[NDArray, NDArray, NDArray]:
            nonlocal n_ref
            n_ref += g.size
            return _sweep_split(halves_b, g, local, lb.n_pixels, fm, model, bar)

        raw = _sweep_regions(regions, sweep_b, lb.step, (lo, hi),
                             int(np.ceil(la.depth_of_field / 2 / lb.step)),
                             _bonferroni_k(ALPHA_SURVEY, max(m_b, 1)), bar)
        m_b = int(sum(r[0].size for r in raw))
        # candidates: peaks of the B curves at the lenient screening threshold; the final
        # test (false-alarm rate alpha over all m_b samples) is made at level C, where the
        # pixels are finer and more rays are used, so neighbouring peaks separate better.
        thresholds["B"] = k_screen = _bonferroni_k(ALPHA_SURVEY, max(m_b, 1))
        thresholds["C"] = k_final = _bonferroni_k(alpha, 2 * max(m_b, 1))
        floor_b = _robust_sigma([r[2] for r in raw])
        rays_c = _strided(b, lc.n_rays, center=centre)
        cache: dict[float, tuple[float, float]] = {}

        def at_c(d: float) -> tuple[float, float]:
            nonlocal n_ref
            key = round(d / lc.step, 4)
            if key not in cache:
                cache[key] = _evaluate(rays_c, d, local, lc.n_pixels, fm, model)
                n_ref += 1
                bar.update(1)
            return cache[key]

        cands: list[dict[str, Any]] = []
        for r_i, (g, mean, delta, sd) in enumerate(raw):
            sig = _noise(delta, sd, floor_b)
            curves.append(FocusCurve("B", g, mean, sig, lb.n_pixels, 2 * len(halves_b[0]),
                                     lb.depth_of_field))
            if g.size < 3:
                continue
            peaks = sorted(_significant(g, mean, sig, k_screen),
                           key=lambda q: q["index"])
            # dips between neighbouring candidates: the lowest B sample between them
            dips = [g[peaks[0]["left_base"]]] if peaks else []
            for p1, p2 in itertools.pairwise(peaks):
                j = p1["index"] + int(np.argmin(mean[p1["index"]:p2["index"] + 1]))
                dips.append(g[j])
            if peaks:
                dips.append(g[peaks[-1]["right_base"]])
            for i, p in enumerate(peaks):
                p.update(region=r_i, dip_left=float(dips[i]), dip_right=float(dips[i + 1]),
                         z_b=p["prominence"] / p["noise"] if p["noise"] > 0 else np.inf)
                cands.append(p)
        seconds["detect"] = time.perf_counter() - t0 - seconds["survey"]
        # ---- level C: refine every candidate, measure its dips, keep the significant ones
        t1 = time.perf_counter()
        bar.total = bar.n + 5 * len(cands) + 1
        bar.refresh()
        cache_b: dict[float, tuple[float, float]] = {}

        def at_b(d: float) -> tuple[float, float]:
            nonlocal n_ref
            key = round(d / lb.step, 4)
            if key not in cache_b:
                c0 = _counts(halves_b[0], d, local, lb.n_pixels)
                c0 += _counts(halves_b[1], d, local, lb.n_pixels)
                cache_b[key] = (fm(c0), model(c0) if model is not None else float("nan"))
                n_ref += 1
                bar.update(1)
            return cache_b[key]

        for c in cands:
            d_b = c["distance"]

            def own(d: float, c=c) -> bool:        # still between the peak's own B dips?
                return c["dip_left"] < d < c["dip_right"]

            c["distance"], c["score"], c["sd"] = _refine(at_c, d_b, lc.step)
            c["dof"] = lc.depth_of_field
            if model is not None and not (c["score"] > k_screen * c["sd"]
                                          and own(c["distance"])):
                # level C does not see this picture above its noise (too few rays per finer
                # pixel, e.g. a fine-textured picture with a wide cone), or its uphill walk
                # left the peak's own basin for a neighbour's: refine on the detection level
                # instead, and keep B's grid estimate if even that walks out
                d_r, s_r, sd_r = _refine(at_b, d_b, lb.step / 2)
                if not own(d_r):
                    d_r, (s_r, sd_r) = d_b, at_b(d_b)
                c["distance"], c["score"], c["sd"] = d_r, s_r, sd_r
                c["dof"], c["c_blind"] = lb.depth_of_field, True
            c["left"], c["right"] = c["dip_left"], c["dip_right"]
        if model is not None:
            kept = _verify(cands, k_final, at_c)
        else:                                   # no noise model at C: the B test decides
            kept = sorted((c for c in cands if c["z_b"] > k_final),
                          key=lambda q: q["distance"])
        seconds["refine"] = time.perf_counter() - t1
        t2 = time.perf_counter()
        found = []
        images = (b.refocus_many([c["distance"] for c in kept], win.width, lc.n_pixels,
                                 color=True, center=(win.center_x, win.center_y))
                  if render and kept else [None] * len(kept))
        for c, img in zip(kept, images, strict=True):
            level = "C" if c.get("z_c", -np.inf) >= c["z_b"] else "B"
            prom, noise = ((c["prominence_c"], c["noise_c"]) if level == "C"
                           else (c["prominence"], c["noise"]))
            found.append(FoundImage(c["distance"], c["score"], prom, noise, img, win.extent,
                                    c["dof"], level))
        seconds["render"] = time.perf_counter() - t2
    seconds["search"] = seconds["survey"] + seconds["detect"] + seconds["refine"]
    seconds["total"] = time.perf_counter() - t0
    return SearchResult(tuple(found), tuple(curves), plan, measure, alpha, thresholds, n_ref,
                        seconds)


def find_images(lf: LightField | RayBundle, **kwargs: Any) -> list[FoundImage]:
    """The pictures hidden in a light field, sorted by distance (see :func:`search`).

    Examples
    --------
    >>> from paraxial.lightfield import noise_lightfield
    >>> find_images(noise_lightfield(200_000, rng=1))    # nothing to find
    []
    """
    return list(search(lf, **kwargs).found)


def naive_sweep(lf: LightField | RayBundle, d_range: tuple[float, float], window: Window, *,
                n_steps: int = 200, n_pixels: int = 200, measure: str = "laplacian",
                progress: bool = False) -> FocusCurve:
    """The baseline: every ray, full resolution, ``n_steps`` equal steps over ``d_range``.

    Used by the benchmark to measure how much the coarse-to-fine search saves.
    """
    from tqdm.auto import tqdm

    b = as_bundle(lf)
    fm = focus_measure(measure)
    n_steps = positive_int("n_steps", n_steps)
    ds = np.linspace(float(d_range[0]), float(d_range[1]), n_steps)
    score = np.empty(n_steps)
    for i, d in enumerate(tqdm(ds, desc="naive sweep", disable=not progress, leave=False)):
        score[i] = _score(b, float(d), window, n_pixels, fm)
    dof = window.pixel(n_pixels) / float(np.sqrt((np.var(b.theta_x) + np.var(b.theta_y)) / 2))
    return FocusCurve("naive", ds, score, np.full(n_steps, np.nan), n_pixels, len(b), dof)
