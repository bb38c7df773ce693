"""Planning the search: robust geometry of the rays, then the levels.

:func:`ray_geometry` is shared with the naive baseline: the most compact plane ``d*``, the
window holding 99 % of the rays there, the robust angular spread and the searched range, all
from quantiles of a pilot subset, so one ray at ``x = 1e6 m`` or ``θ = 1e6 rad`` moves none of
them. :func:`plan_search` adds the levels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..._validate import finite_scalar, positive_int
from ...bundle import RayBundle
from ..dither import check_dithered
from ..io import LightField
from ..refocus import Window
from ..source import RaySource, as_source
from ..truth import holding_window
from .records import Level, SearchPlan

#: Rays of the pilot subset the geometry is estimated from (the finder's earlier value; the
#: 0.5 % quantile of 250 k rays has a standard error of ~0.03 % in probability).
PILOT_RAYS = 250_000
#: Central quantile (0.5 %–99.5 %) whose span measures the window, the angular span and the
#: range.
TRIM = 0.5
#: A ray farther than this many interquartile ranges from the median on any axis is left out
#: of the moments (d*, θ_rms): a bounded cone or picture never reaches it (its moments are the
#: plain ones), a wild ray always does.
OUTLIER_IQR = 10.0
#: Reach of the range beyond the farthest a picture can be from d* (span / angular span): a
#: single picture at distance L spreads over about its width + L·Δθ, so L <= span/Δθ; 1.25
#: adds a margin for the picture's own width (the finder's earlier value).
REACH = 1.25
#: Smallest half-range in survey depths of field (a field with all its pictures near d*).
MIN_HALF_RANGE_DOF = 6.0
#: Most survey passes a plan may ask for. A derived plan needs about 2·REACH·32·θ_rms/Δθ
#: + 2|d*|/DoF_A (~100 on the embedded field) whatever the spread; only an explicit range can
#: exceed it, and the search refuses rather than run for hours.
MAX_SURVEY_PASSES = 3000
#: Fewest rays to search.
MIN_RAYS = 1000
#: Fewest float32 spacings (at the values' magnitude) a central span must cover to count as
#: spread: level C's largest grid (200 px) then gets about 5 representable values per pixel;
#: below it the images show float32 rounding, not a picture (rays at one point, one angle).
MIN_SPAN_SPACINGS = 1000


@dataclass(frozen=True)
class LevelSpec:
    """How a level is sized: ``n_rays`` binned, pixels from ``pixel_rays`` rays at
    ``rays_per_pixel`` each, never fewer than ``min_pixels`` nor more than ``max_pixels`` per
    side, steps of ``step_fraction`` of its depth of field; ``dithered``: scores on four
    half-pixel-shifted grids."""

    name: str
    n_rays: int
    pixel_rays: int
    rays_per_pixel: int
    min_pixels: int
    max_pixels: int
    step_fraction: float
    dithered: bool = False


#: The levels. A: survey of the whole range (few rays, coarse). B: detection inside the
#: active stretches. C: resolution of each detection peak at the naive sweep's 200² px, with
#: every ray up to 10 M (after a 2 M-ray probe), in steps of half its depth of field, each
#: score the mean of four half-pixel-shifted grids (:mod:`paraxial.lightfield.dither`). A's
#: coarse pixels and 600 k rays were set by the 10 %-share picture of the tests and the
#: embedded field's time budget, B's step of a third by the embedded field's four pictures
#: one depth of field apart, C by the family's tuning seeds 1000-1049; all were checked on
#: the disjoint seeds 0-99, 100-199, 200-299, 300-399, 400-499 and then 500-549
#: (``docs/lightfield_search.md``).
LEVELS: tuple[LevelSpec, ...] = (
    LevelSpec("A", 600_000, 600_000, 1000, 24, 24, 1 / 2),
    LevelSpec("B", 3_000_000, 2_000_000, 800, 40, 200, 1 / 3),
    LevelSpec("C", 10_000_000, 10_000_000, 20, 100, 200, 1 / 2, dithered=True),
)


@dataclass(frozen=True)
class RayGeometry:
    """Robust statistics of the rays: window (m), ``d*`` (m), ``θ_rms`` (rad), range (m)."""

    window: Window
    compact_distance: float
    theta_rms: float
    d_range: tuple[float, float]
    angle_span: tuple[float, float]


def _pilot(p: RayBundle) -> tuple[NDArray[np.float64], ...]:
    return tuple(np.asarray(a, dtype=np.float64) for a in (p.x, p.y, p.theta_x, p.theta_y))


def _spans(a: NDArray[np.float64]) -> float:
    return _resolved_span(a)[0]


def _resolved_span(a: NDArray[np.float64]) -> tuple[float, bool]:
    """The trimmed span of ``a`` and whether it covers at least :data:`MIN_SPAN_SPACINGS`
    float32 steps of its values (one percentile call for both)."""
    q = np.percentile(a, [TRIM, 100 - TRIM])
    span = float(q[1] - q[0])
    step = float(np.spacing(np.float32(np.max(np.abs(q)))))
    return span, span >= MIN_SPAN_SPACINGS * step


def _check_spread(x: NDArray[np.float64], y: NDArray[np.float64],
                  angles: dict[str, NDArray[np.float64]]) -> tuple[float, float]:
    """The angular spans; refuse a degenerate field, naming the axis: rays (nearly) at one
    point or sharing one angle on an axis have no picture to find, only float32 rounding."""
    dth = []
    for name, a in angles.items():
        s, resolved = _resolved_span(a)
        if not (s > 0 and resolved):
            raise ValueError(f"{name} has no spread (99 % of the rays share one angle on that "
                             f"axis, within {s:.3g} rad): a light field needs angular spread "
                             f"on both axes to refocus")
        dth.append(s)
    (sx, rx), (sy, ry) = _resolved_span(x), _resolved_span(y)
    if not (rx or ry):
        raise ValueError(
            f"the rays have no positional spread in x or y (99 % of them at one point, within "
            f"{max(sx, sy):.3g} m, under {MIN_SPAN_SPACINGS} float32 steps): a field of rays "
            f"through one point is degenerate and holds no picture to find")
    return dth[0], dth[1]


def ray_geometry(lf: LightField | RayBundle | RaySource, *, pilot: RayBundle | None = None
                 ) -> RayGeometry:
    """Where the rays are most compact, the window there, their spread and the range.

    ``pilot`` is the spread subset to read it from (default: :data:`PILOT_RAYS` spread rays
    of ``lf``), for a caller that reads that subset once for several uses.

    Raises
    ------
    ValueError
        Fewer than :data:`MIN_RAYS` rays, no angular spread on an axis (named), or rays at
        one point (spreads below :data:`MIN_SPAN_SPACINGS` float32 steps).
    """
    b = as_source(lf)
    if len(b) < MIN_RAYS:
        raise ValueError(f"lf must hold at least {MIN_RAYS} rays to search, got {len(b)}")
    x, y, tx, ty = _pilot(b.spread(PILOT_RAYS) if pilot is None else pilot)
    dth = _check_spread(x, y, {"theta_x": tx, "theta_y": ty})
    keep = np.ones(x.size, dtype=bool)
    for a in (x, y, tx, ty):
        q1, med, q3 = np.percentile(a, [25, 50, 75])
        keep &= np.abs(a - med) <= OUTLIER_IQR * (q3 - q1)
    x, y, tx, ty = x[keep], y[keep], tx[keep], ty[keep]
    vtx, vty = float(tx.var()), float(ty.var())
    theta_rms = float(np.sqrt((vtx + vty) / 2))
    cov = float(np.mean((x - x.mean()) * (tx - tx.mean()))
                + np.mean((y - y.mean()) * (ty - ty.mean())))
    d_star = -cov / (vtx + vty)
    xs, ys = x + d_star * tx, y + d_star * ty
    window = holding_window(xs, ys)
    reach = REACH * max(_spans(xs) / dth[0], _spans(ys) / dth[1])
    d_max = abs(d_star) + reach
    return RayGeometry(window, float(d_star), theta_rms, (-d_max, d_max), dth)


def _sizes(n_total: int, n_pixels: int | None) -> list[int]:
    sizes = [int(np.clip(round(np.sqrt(min(s.pixel_rays, n_total) / s.rays_per_pixel)),
                         s.min_pixels, s.max_pixels)) for s in LEVELS]
    names = [s.name for s in LEVELS]
    if n_pixels is not None:
        n_c = positive_int("n_pixels", n_pixels)
        if n_c < 16:
            raise ValueError(f"n_pixels must be >= 16, got {n_c}")
        sizes[names.index("C")] = n_c
        if LEVELS[names.index("C")].dithered:
            check_dithered(n_c)
    c = sizes[names.index("C")]
    sizes[names.index("B")] = min(sizes[names.index("B")], c)
    sizes[names.index("A")] = min(sizes[names.index("A")], sizes[names.index("B")])
    return sizes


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
        Pixels per side at the refinement level C (default from the ray count).

    Returns
    -------
    SearchPlan

    Raises
    ------
    ValueError
        Too few rays, no angular spread on an axis, a bad override, or a survey that would
        need more than :data:`MAX_SURVEY_PASSES` refocus passes.
    paraxial.limits.ResourceLimitError
        An ``n_pixels`` whose (dithered) level C would not fit the memory budget.
    """
    b = as_source(lf)
    geo = ray_geometry(b)
    window = geo.window if window is None else window
    n_total = len(b)
    levels = []
    for spec, npx in zip(LEVELS, _sizes(n_total, n_pixels), strict=True):
        dof = window.pixel(npx) / geo.theta_rms
        levels.append(Level(spec.name, npx, min(spec.n_rays, n_total), dof * spec.step_fraction,
                            dof, spec.dithered))
    if d_range is None:
        d_max = max(geo.d_range[1], MIN_HALF_RANGE_DOF * levels[0].depth_of_field)
        d_range = (-d_max, d_max)
    else:
        lo, hi = (finite_scalar("d_range", v) for v in d_range)
        if not hi > lo:
            raise ValueError(f"d_range must be (low, high) with high > low, got {d_range!r}")
        d_range = (lo, hi)
    passes = (d_range[1] - d_range[0]) / levels[0].step
    if passes > MAX_SURVEY_PASSES:
        raise ValueError(
            f"the survey would need {passes:,.0f} refocus passes (range "
            f"{d_range[0]:.4g}..{d_range[1]:.4g} m in steps of {levels[0].step:.3g} m), more "
            f"than the cap of {MAX_SURVEY_PASSES}: the rays' positional spread is far larger "
            f"than their angular spread allows; pass d_range= (m) to search a narrower range")
    return SearchPlan(window, (float(d_range[0]), float(d_range[1])), geo.compact_distance,
                      geo.theta_rms, tuple(levels), n_total)
