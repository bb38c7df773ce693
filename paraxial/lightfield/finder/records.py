"""Typed records of the search: its levels, plan, curves, candidates and results."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..refocus import Window

#: ``progress(done, total)``: refocus passes made so far and the current estimate of all.
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class Level:
    """One level of the coarse-to-fine search.

    Attributes
    ----------
    name : str
        ``"A"`` survey, ``"B"`` detection, ``"C"`` resolution (the finest pixels).
    n_pixels : int
        Pixels per side of its refocus window.
    n_rays : int
        Rays it bins at each step.
    step : float
        Its sweep step (m).
    depth_of_field : float
        ``pixel / θ_rms`` (m).
    dithered : bool
        Whether each score is the mean over four half-pixel-shifted grids
        (:mod:`paraxial.lightfield.dither`), where the measure's noise model allows it.
    """

    name: str
    n_pixels: int
    n_rays: int
    step: float
    depth_of_field: float
    dithered: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)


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
        Robust r.m.s. ray angle per axis (rad), from quantiles.
    levels : tuple of Level
        Survey (A), detection (B), resolution (C).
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
        for lv in self.levels:
            if lv.name == name:
                return lv
        raise KeyError(f"no level {name!r}; the plan has {[lv.name for lv in self.levels]}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"window": dict(self.window.__dict__), "d_range": list(self.d_range),
                "compact_distance": self.compact_distance, "theta_rms": self.theta_rms,
                "levels": [lv.to_dict() for lv in self.levels], "n_rays": self.n_rays}


@dataclass(frozen=True)
class FocusCurve:
    """Focus score against refocus distance for one sweep (one region of one level).

    ``score`` is the score of all the level's rays and ``noise`` its standard deviation.
    """

    level: str
    distance: NDArray[np.float64]
    score: NDArray[np.float64]
    noise: NDArray[np.float64]
    n_pixels: int
    n_rays: int
    depth_of_field: float


class HalfWidths:
    """Width and asymmetry of a focus peak, from its ``half_widths`` (m, left and right, at
    half prominence)."""

    half_widths: tuple[float, float]

    @property
    def width(self) -> float:
        """Full width (m) at half prominence."""
        return self.half_widths[0] + self.half_widths[1]

    @property
    def asymmetry(self) -> float:
        """Larger over smaller half-width at half prominence (>= 1)."""
        a, b = sorted(self.half_widths)
        return b / a if a > 0 else float("inf")


@dataclass
class Candidate(HalfWidths):
    """A focus peak on its way from detection to a verdict (mutable while refined).

    Attributes
    ----------
    distance : float
        Current depth estimate (m).
    prominence, noise : float
        Height above the higher neighbouring dip and its σ, at detection.
    dip_left, dip_right : float
        Distances (m) of the lowest samples toward the neighbouring peaks (or the bases).
    region : int
        Index of the detection stretch it was found in (-1: a faint survey peak, -2: a
        level-C tail, :func:`~paraxial.lightfield.finder.refine.resolve`).
    score, sd : float
        Score and noise at ``distance`` on the level that refined it.
    depth_of_field : float
        Depth of field (m) of that level.
    level : str
        Level at which ``prominence_final``/``noise_final`` were measured.
    c_blind : bool
        Level C looked at it and saw nothing above its noise (placed at detection).
    prominence_final, noise_final : float
        Prominence and σ of the verdict (NaN until measured).
    half_widths : (float, float)
        Half-widths (m) of the detection peak at half its prominence, left and right, within
        its own dips (``width`` and ``asymmetry`` follow from them).
    support : (float, float)
        Distances (m) where the detection peak has fallen to a quarter of its prominence
        (:data:`~paraxial.lightfield.finder.detect.SUPPORT_FRACTION`).
    kind : str
        ``"peak"``, or ``"dip"``/``"notch"`` where level C placed it at a sub-Poisson dip
        (see :mod:`paraxial.lightfield.finder.refine`).
    """

    distance: float
    prominence: float
    noise: float
    dip_left: float
    dip_right: float
    region: int = 0
    score: float = float("nan")
    sd: float = float("nan")
    depth_of_field: float = float("nan")
    level: str = "B"
    c_blind: bool = False
    prominence_final: float = float("nan")
    noise_final: float = float("nan")
    half_widths: tuple[float, float] = (0.0, 0.0)
    support: tuple[float, float] = (float("nan"), float("nan"))
    kind: str = "peak"

    @property
    def z_detect(self) -> float:
        """Significance at detection (σ)."""
        return self.prominence / self.noise if self.noise > 0 else float("inf")

    @property
    def z_final(self) -> float:
        """Significance of the verdict (σ; -inf until measured)."""
        if not np.isfinite(self.prominence_final):
            return float("-inf")
        return self.prominence_final / self.noise_final if self.noise_final > 0 else float("inf")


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
        Height of its focus peak above the higher neighbouring dip (at ``level``), or, where
        level C placed it at a sub-Poisson dip, the depth of that dip below zero.
    noise : float
        Shot-noise standard deviation of that prominence (same level and units).
    image : ndarray or None
        ``(n, n, 3)`` float32 linear colour render at ``distance`` (``None`` if not rendered).
    extent : (float, float, float, float)
        ``(x_min, x_max, y_min, y_max)`` of ``image`` (m).
    depth_of_field : float
        Depth of field (m) of the level that refined ``distance``: the scale of its accuracy.
    level : str
        The level at which ``prominence`` and ``noise`` were measured and ``distance``
        placed: ``"C"`` (finest), ``"B"`` (detection; level C saw nothing there or was not
        needed) or ``"A"`` (the survey alone: a faint picture).
    kind : str
        ``"peak"``: ``score`` stands out above its neighbourhood; ``"dip"``: ``score`` lies
        below zero by more than the threshold, the sub-Poisson signature of a stratified
        file at the picture's depth; ``"notch"``: a significant valley between two close
        peaks, the same signature on a picture whose own signal keeps the score above zero
        (:mod:`paraxial.lightfield.finder.refine`).
    """

    distance: float
    score: float
    prominence: float
    noise: float
    image: NDArray[np.float32] | None
    extent: tuple[float, float, float, float]
    depth_of_field: float
    level: str = "C"
    kind: str = "peak"

    @property
    def significance(self) -> float:
        """``prominence / noise``: how many noise standard deviations the peak stands out."""
        return self.prominence / self.noise if self.noise > 0 else float("inf")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (without the image)."""
        return {"distance": self.distance, "score": self.score, "prominence": self.prominence,
                "noise": self.noise, "significance": self.significance,
                "depth_of_field": self.depth_of_field, "level": self.level,
                "kind": self.kind, "extent": list(self.extent)}


@dataclass(frozen=True)
class DetectionLimit:
    """What "none found" means: the faintest peak the search could have shown.

    Attributes
    ----------
    threshold : float
        Significance (σ) a peak needed.
    noise : float
        Median noise σ of the score at detection (score units).
    min_prominence : float
        ``threshold · noise``: the smallest focus peak that would have counted.
    n_rays : int
        Rays the most sensitive detection sweep binned.
    text : str
        One sentence for a user.
    """

    threshold: float
    noise: float
    min_prominence: float
    n_rays: int
    text: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)


@dataclass(frozen=True)
class SearchResult:
    """Everything :func:`~paraxial.lightfield.finder.search` did."""

    found: tuple[FoundImage, ...]
    curves: tuple[FocusCurve, ...]
    plan: SearchPlan
    measure: str
    alpha: float
    thresholds: dict[str, float]
    n_refocus: int
    seconds: dict[str, float] = field(default_factory=dict)
    limit: DetectionLimit | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"found": [f.to_dict() for f in self.found], "plan": self.plan.to_dict(),
                "measure": self.measure, "alpha": self.alpha, "thresholds": self.thresholds,
                "n_refocus": self.n_refocus, "seconds": self.seconds,
                "detection_limit": None if self.limit is None else self.limit.to_dict()}
