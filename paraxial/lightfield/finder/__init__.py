"""Finding the hidden pictures of a light field: coarse-to-fine focus sweeps with a noise test.

The whole search, in pseudocode (every number comes from the rays or from a named constant)::

    plan    (plan.py)    from a pilot subset, by quantiles: d* where the rays are most compact,
                         the window holding 99 % of them there, θ_rms, the range ±(|d*| + reach);
                         levels A B C, each: pixels from a rays-per-pixel budget, depth of
                         field DoF = pixel/θ_rms, step = a fraction of its DoF
    survey  (core.py)    A: coarse pixels (many rays per pixel), whole range; curve ± σ; the
                         stretches standing above 0 by k·σ, padded, merged; its peaks kept
    detect  (detect.py)  B: sweep the stretches, extend any still high at its end (up to one
                         survey DoF past the range); peaks whose
                         prominence over the higher dip exceeds k_screen·σ are candidates
    resolve (refine.py)  C: the finest pixels (the naive sweep's 200²), steps of DoF_C/2, each
                         score the mean of four grids half a pixel apart (dither.py: one
                         binning pass, 0.6 of one grid's noise where noise dominates): a
                         probe of the strongest candidate on a subset (again with every ray
                         where it hints at a feature); if C sees anything there, every
                         candidate's support with all its rays, and the flanks
                         where B still stood above 0 (tails.py: swept on while still
                         rising); its features are peaks and,
                         in stratified files, sub-Poisson dips below zero and notches
                         (two close peaks are one notch unless their textures differ,
                         texture.py; two features split a candidate, one places it); a
                         shoulder on a brighter flank gets its top and valley sampled
                         again at DoF_C/4, a dip below −2σ its bottom
    verdict (verdict.py) keep C features, and B candidates no C feature lies near (their
                         vertex ±0.75 DoF_B, or at their dips), whose
                         significance exceeds k_final = Φ⁻¹(1 − α/m) (Bonferroni over the m
                         survey, detection and two-sided C samples); add survey peaks that
                         exceed k_final with nothing kept near them (faint pictures, which
                         coarse pixels show best)
    place   (place.py)   each C picture swept again ±1 DoF_C (2 on a side where its peak
                         still rises) at steps of DoF_C/4 and put at the vertex of its
                         dip, midway between the half-height depths of a one-top peak
                         (at a notch beside that top, ≥ 2σ deep, where one is);
                         a notched one at its notch's bottom where that is
                         below −2σ, else midway between the two tops that flank its
                         deepest valley, if ≥ 0.5σ deep (the centroid if it shows one
                         top); where those
                         two are differently textured (an unresolved pair), at the higher
    report               found pictures (colour renders), curves, plan, thresholds, and
                         the detection limit reached (the faintest peak that would count)

The noise σ of the corrected Laplacian score is its Poisson model
(:func:`~paraxial.lightfield.focus.laplacian_energy_std`) at each sample, scaled up by the
over-dispersion two disjoint halves of the rays show
(:func:`~paraxial.lightfield.finder.sweep.noise`); at level C that of the mean of the four
grids (:func:`~paraxial.lightfield.dither.mean_score_sd`).
Pure noise then yields nothing with probability >= 1 − α.
"""

from ..naive import naive_sweep
from .core import ALPHA, find_images, search
from .plan import LEVELS, plan_search, ray_geometry
from .records import (
    Candidate,
    DetectionLimit,
    FocusCurve,
    FoundImage,
    Level,
    SearchPlan,
    SearchResult,
)

__all__ = ["ALPHA", "LEVELS", "Candidate", "DetectionLimit", "FocusCurve", "FoundImage",
           "Level", "SearchPlan", "SearchResult", "find_images", "naive_sweep", "plan_search",
           "ray_geometry", "search"]
