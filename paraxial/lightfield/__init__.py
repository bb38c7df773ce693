"""Light fields: files, synthetic light fields with known truth, refocusing and the image finder.

A light field is a set of rays (x, y, θx, θy, colour) recorded at one plane. Refocusing at a
distance ``d`` is free-space propagation ``x' = x + d·θx`` followed by binning; the finder
sweeps ``d`` coarse to fine and reports every picture it can prove is there.
"""

from .family import FamilyField, FieldSpec, draw_spec, make_field
from .family_spec import field_spec
from .finder import (
    DetectionLimit,
    FocusCurve,
    FoundImage,
    SearchPlan,
    SearchResult,
    find_images,
    naive_sweep,
    plan_search,
    search,
)
from .focus import (
    FOCUS_MEASURES,
    focus_measure,
    gradient_energy,
    laplacian_energy,
    laplacian_energy_std,
    normalized_variance,
    split_half_laplacian,
)
from .io import LightField, LightFieldFileError, load, save
from .model import find_pictures_model
from .naive import naive_curve, naive_detect
from .refocus import Window, refocus
from .synth import (
    Synthesized,
    TruthImage,
    default_lightfield,
    noise_lightfield,
    synthesize,
)
from .truth import depth_errors, holding_window, match_depths

__all__ = [
    "FOCUS_MEASURES",
    "DetectionLimit",
    "FamilyField",
    "FieldSpec",
    "FocusCurve",
    "FoundImage",
    "LightField",
    "LightFieldFileError",
    "SearchPlan",
    "SearchResult",
    "Synthesized",
    "TruthImage",
    "Window",
    "default_lightfield",
    "depth_errors",
    "draw_spec",
    "field_spec",
    "find_images",
    "find_pictures_model",
    "focus_measure",
    "gradient_energy",
    "holding_window",
    "laplacian_energy",
    "laplacian_energy_std",
    "load",
    "make_field",
    "match_depths",
    "naive_curve",
    "naive_detect",
    "naive_sweep",
    "noise_lightfield",
    "normalized_variance",
    "plan_search",
    "refocus",
    "save",
    "search",
    "split_half_laplacian",
    "synthesize",
]
