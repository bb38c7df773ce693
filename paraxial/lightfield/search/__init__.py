"""Finding the hidden pictures of a light field: coarse-to-fine focus sweeps with a noise test.

The whole search, in pseudocode (every number comes from the rays or from a named constant)::

    plan   (plan.py)    from a pilot subset, by quantiles: d* where the rays are most compact,
                        the window holding 99 % of them there, θ_rms, the range ±(|d*| + reach);
                        levels A B C (Z), each: pixels from a rays-per-pixel budget, depth of
                        field DoF = pixel/θ_rms, step = a fraction of its DoF
    survey (core.py)    A: few rays, whole range; curve ± σ; the stretches standing above 0
                        by k·σ, padded, merged
    detect (detect.py)  B: sweep the stretches, extend any still high at its end; peaks whose
                        prominence over the higher dip exceeds k_screen·σ are candidates
    refine (refine.py)  (second_look=True: a candidate wider than WIDE_DOF DoF or lopsided is
                        swept again at Z, finest pixels, most rays: two peaks split it, one
                        confirms it); the others: parabola at C (finer pixels), or at B
                        where C does not see the peak above its noise
    verdict             keep a candidate whose prominence exceeds k_final·σ at any level,
                        k_final = Φ⁻¹(1 − α/(2m)) (Bonferroni over the m detection samples and
                        two tests, three with the second look); drop the weakest failing
                        one, merge its dips, repeat
    report              found pictures (colour renders), curves, plan, thresholds, and
                        the detection limit reached (the faintest peak that would count)

The noise σ of the corrected Laplacian score is its Poisson model
(:func:`~paraxial.lightfield.focus.laplacian_energy_std`), floored by a model-free bound from
two disjoint halves of the rays (:func:`~paraxial.lightfield.search.sweep.noise`). Pure noise
then yields nothing with probability >= 1 − α.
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
