"""Where the model's histograms are referred to: ``d*``, and planes at far focus peaks.

A histogram replaces each ray's angle by its bin's, which blurs a picture ``|d − d_ref|``
from the reference plane by ``|d − d_ref|·Δθ`` (:func:`~.spectra.bin_blur`): a picture far
from ``d*`` is seen through a box of several pixels and its focus peak flattens into its
neighbours' (on the family, the model's misses lay 2.8–4.7 px of blur from ``d*``). So the
residual left by the decomposition at ``d*`` names the peaks above :data:`LEFTOVER_Z` that
lie farther than :data:`BLUR_PIXELS` of blur from every plane so far, most significant
first; each gets a histogram of its own referred to it (one more pass over the rays builds
them all), and the decomposition goes on from its layers with every histogram.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...binning import flat_index
from ...bundle import RayBundle
from .histogram import RayHistogram

#: Most bin blur (px) a significant focus peak may see from the nearest reference plane
#: before it gets a plane of its own (set a priori: a focus peak is about a DoF, a pixel's
#: blur, wide, and the model's misses lay at 2.8 px or more).
BLUR_PIXELS = 1.5
#: Most reference planes (``d*`` included) the measurements used
#: (``find_pictures_model(..., max_planes=MAX_PLANES)``; its default is 1, ``d*`` alone): a
#: bound on the histograms' memory and the fits' time, which both grow with the count.
MAX_PLANES = 4
#: Least z (naive's prominence test) of a residual peak, left after the decomposition at
#: ``d*``, for a plane of its own: a picture blurred by the bins stands below the test's
#: threshold there but above the noise.
LEFTOVER_Z = 2.0
#: Least fraction of the rays a plane's grid must hold: where the light spreads past the
#: grid, the counts end at its edge in every view, and the edges, aligned at the plane,
#: make a focus peak of their own there.
MIN_ON_GRID = 0.97


def blur_rate(hist: RayHistogram) -> float:
    """Bin blur (px) per metre from the reference plane: the wider bin over the pixel."""
    return float(max(hist.bin_width)) / hist.pixel


def on_grid(hist: RayHistogram, pilot: RayBundle, d: float) -> float:
    """Fraction of the ``pilot`` rays that land on ``hist``'s grid propagated to ``d`` (m)."""
    x, y, tx, ty = (np.asarray(v, dtype=np.float64)
                    for v in (pilot.x, pilot.y, pilot.theta_x, pilot.theta_y))
    if not x.size:
        return 0.0
    g = hist.grid                                    # the grid the histograms bin into
    flat = flat_index(x + d * tx - hist.window.center_x, y + d * ty - hist.window.center_y,
                      g * hist.pixel, g)
    return float(np.mean(flat < g * g))


def far_references(hist: RayHistogram, depths: NDArray, z: NDArray, pilot: RayBundle,
                   max_planes: int = MAX_PLANES) -> list[float]:
    """Depths (m) of the residual peaks ``depths`` whose z exceeds :data:`LEFTOVER_Z`, that
    lie more than :data:`BLUR_PIXELS` of bin blur from ``hist``'s reference and from each
    other and where :data:`MIN_ON_GRID` of the ``pilot`` rays stay on the grid, most
    significant first, at most ``max_planes`` − 1."""
    rate = blur_rate(hist)
    refs = [hist.reference]
    for j in np.argsort(-np.asarray(z)):
        if not z[j] > LEFTOVER_Z or len(refs) >= max_planes:
            break
        d = float(depths[j])
        if (min(abs(d - r) for r in refs) * rate > BLUR_PIXELS
                and on_grid(hist, pilot, d) >= MIN_ON_GRID):
            refs.append(d)
    return refs[1:]
