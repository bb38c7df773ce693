"""A finder built on a model of the data: the focal stack as a sum of blurred pictures.

In pseudocode (each module holds one step; docs/lightfield_model.md says why)::

    plan       ray_geometry on a 250 k-ray spread pilot: d*, window, θ_rms, range
    histogram  ONE pass: every ray at d* into (θx bin, θy bin, row, col) counts   histogram.py
    spectra    FFT each angle view; the stack at any depth is Σ views × shift phases,
               a picture's blur kernel K̂(δ) is the same sum over the rays' angle shares spectra.py
    decompose  grid over the range, step DoF/2, DoF = pixel/θ_rms                  greedy.py
               repeat: residual stack R = C − Σ K̂(d − d_i) P̂_i
                       z(d) = focus score of R / its σ (Poisson, closed form)
                       stop unless max z > Φ⁻¹(1 − α/m)   (m grid depths; pure noise:
                                                            P(any layer) <= α)
                       place the new layer at the residual's peak (fine grid, vertex)
                       refit ALL layers non-negative (Tikhonov + FISTA)          decompose.py
               each layer re-placed against the others' fit; uncertainty from
               its peak's curvature and σ
    far planes opt-in (max_planes > 1): residual peaks far from d*, where the angle
               bins blur a picture, get histograms of their own (ONE more pass);
               the decomposition goes on there, each new layer confirmed at d*  references.py
    render     optional: one more pass, colour refocus at each depth

The rays are read once (plus the pilot; twice with far planes), whatever the number of
pictures.
"""

from .decompose import Layer
from .find import ALPHA, NOISE_SCALE, ModelResult, find_pictures_model
from .greedy import Decomposition
from .histogram import RayHistogram, build_histogram

__all__ = ["ALPHA", "NOISE_SCALE", "Decomposition", "Layer", "ModelResult", "RayHistogram",
           "build_histogram", "find_pictures_model"]
