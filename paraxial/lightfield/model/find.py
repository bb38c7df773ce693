"""The model finder's entry: plan from a pilot, one histogram pass, decompose, (render)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from ..._validate import finite_scalar, positive_int
from ...bundle import RayBundle
from ..finder.plan import PILOT_RAYS, ray_geometry
from ..finder.records import FoundImage
from ..io import LightField
from ..source import RaySource, as_source
from .decompose import WEIGHT_NODES, Layer, check_nodes
from .greedy import Decomposition, decompose, first_curve, scan_grid
from .histogram import N_ANGLES, N_PIXELS, build_histogram, build_histograms
from .references import far_references
from .spectra import view_spectra

#: Family-wise false-alarm rate of the stopping test on a field with no picture (the
#: project's α, set a priori).
ALPHA = 0.01
#: Scale of the test's σ: the spread of the residual's z-scores on pure-noise fields
#: (tuning noise seeds 20000-20019, measured by bench/bench_lightfield_model.py); 1 is the
#: closed form's own value.
NOISE_SCALE = 1.0
#: Pixels per side of the colour renders of the found pictures (the naive sweep's).
RENDER_PIXELS = 200


@dataclass(frozen=True)
class ModelResult:
    """What :func:`find_pictures_model` did.

    Attributes
    ----------
    found : tuple of FoundImage
        The pictures, sorted by distance (``level`` ``"model"``; ``prominence`` the layer's
        residual focus score, ``noise`` its σ).
    layers : tuple of Layer
        The same, with each depth's 1σ uncertainty (m).
    decomposition : Decomposition
        Grid, first focus curve, threshold, iterations.
    depth_of_field : float
        The model's DoF (m): its pixel over θ_rms.
    passes : int
        Full passes over the rays: the histogram, one more for the far planes' histograms
        when they were built, one more with ``render``.
    pilot_rays : int
        Rays of the spread subset the plan and the angle bins read.
    seconds : dict
    """

    found: tuple[FoundImage, ...]
    layers: tuple[Layer, ...]
    decomposition: Decomposition
    depth_of_field: float
    passes: int
    pilot_rays: int
    seconds: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"found": [f.to_dict() for f in self.found],
                "uncertainty": [la.uncertainty for la in self.layers],
                "threshold": self.decomposition.threshold,
                "iterations": self.decomposition.iterations,
                "depth_of_field": self.depth_of_field, "passes": self.passes,
                "pilot_rays": self.pilot_rays, "seconds": self.seconds}


def find_pictures_model(lf: LightField | RayBundle | RaySource, *, alpha: float = ALPHA,
                        n_pixels: int = N_PIXELS, n_angles: int = N_ANGLES,
                        noise_scale: float = NOISE_SCALE, max_planes: int = 1,
                        weight_nodes: int = WEIGHT_NODES, render: bool = False,
                        full_curve: bool = False) -> ModelResult:
    """Find the pictures of ``lf`` as the layers of a model of its focal stack.

    See :mod:`paraxial.lightfield.model`. Rays are read once for the histogram (plus a
    250 k-ray spread pilot for the plan and the angle bins, read once), once more for the
    far planes' histograms when ``max_planes`` > 1 and the residual calls for them, once
    more for the renders when ``render``.

    Parameters
    ----------
    lf : LightField, RayBundle or RaySource
    alpha : float
        Family-wise false-alarm rate of the stopping test on a field with no picture.
    n_pixels, n_angles : int
        Histogram pixels across the window and angle bins per axis. 32 angle bins (with
        ``weight_nodes=2``) found 3.4-8.6 points more of the naive sweep's detections on
        four fresh family sets, at about a fifth of the speed.
    noise_scale : float
        Scale (>= 1 widens) of the test's σ.
    max_planes : int
        Most reference planes, ``d*`` included (:mod:`~paraxial.lightfield.model.references`):
        1 (the default) refers every depth to ``d*``; more lets a residual peak far from
        ``d*``, where the angle bins blur its picture, get a histogram of its own, at one
        more pass over the rays (docs/lightfield_model_trials.md, "Far planes": it finds pictures
        far from ``d*`` that one plane misses, and costs time on about half the family).
    weight_nodes : int
        Nodes per axis (1-3) of each layer's angle weights over the grid: 1 (the default)
        gives a layer one share per angle bin everywhere; 2 lets it vary bilinearly with
        position, for cones that turn across the field (an exit pupil at a finite distance):
        on 200 fresh family fields it cut the spurious pictures from 51 to 20 at the same
        recall, at about half the speed (docs/lightfield_model_trials.md).
    render : bool
        Colour renders of the found pictures at :data:`RENDER_PIXELS`.
    full_curve : bool
        The first focus curve's σ (``decomposition.first_noise``) at every depth of the
        grid, for its z spread on noise fields; by default only at its peaks and their
        bases, all the search reads (NaN elsewhere; the same decisions).
    """
    alpha = finite_scalar("alpha", alpha)
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha!r}")
    noise_scale = finite_scalar("noise_scale", noise_scale)
    if not noise_scale > 0:
        raise ValueError(f"noise_scale must be > 0, got {noise_scale!r}")
    n_pixels, n_angles = positive_int("n_pixels", n_pixels), positive_int("n_angles", n_angles)
    max_planes = positive_int("max_planes", max_planes)
    weight_nodes = check_nodes(weight_nodes)
    t0 = time.perf_counter()
    src = as_source(lf)
    pilot = src.spread(PILOT_RAYS)                    # read once: the plan's and the bins'
    geo = ray_geometry(src, pilot=pilot)
    t1 = time.perf_counter()
    angles = (pilot.theta_x, pilot.theta_y)
    hist = build_histogram(src, geo.compact_distance, geo.window, n_pixels=n_pixels,
                           n_angles=n_angles, pilot=angles)
    dof = hist.pixel / geo.theta_rms
    grid = scan_grid(geo.d_range, dof)
    t2 = time.perf_counter()
    spec = view_spectra(hist)
    first = first_curve([hist], [spec], grid, full=bool(full_curve))  # kept for the far planes
    dec = decompose([hist], [spec], grid, dof, alpha=alpha, scale=noise_scale, first=first,
                    leftover=max_planes > 1, weight_nodes=weight_nodes)
    far = far_references(hist, *dec.leftover, pilot, max_planes) if max_planes > 1 else []
    if far:
        hists = [hist, *build_histograms(src, far, geo.window, n_pixels=n_pixels,
                                         n_angles=n_angles, pilot=angles)]
        specs = [spec, *(view_spectra(h) for h in hists[1:])]
        dec = decompose(hists, specs, grid, dof, alpha=alpha, scale=noise_scale, first=first,
                        start=[la.distance for la in dec.layers], far_only=True,
                        weight_nodes=weight_nodes)
    t3 = time.perf_counter()
    win = geo.window
    images = (src.refocus_many([la.distance for la in dec.layers], win.width, RENDER_PIXELS,
                               center=(win.center_x, win.center_y))
              if render and dec.layers else [None] * len(dec.layers))
    found = tuple(FoundImage(la.distance, la.score, la.score, la.noise, img, win.extent, dof,
                             "model", "peak") for la, img in zip(dec.layers, images, strict=True))
    t4 = time.perf_counter()
    seconds = {"plan": t1 - t0, "histogram": t2 - t1, "decompose": t3 - t2,
               "render": t4 - t3, "total": t4 - t0}
    passes = 1 + (1 if far else 0) + (1 if render and dec.layers else 0)
    return ModelResult(found, dec.layers, dec, dof, passes, min(len(src), PILOT_RAYS), seconds)
