r"""Close pairs and a faint picture, for the model finder (paraxial/lightfield/model/) and the
rule-based one (:func:`paraxial.lightfield.search`), in the model's depth of field (DoF,
``ModelResult.depth_of_field``: its histogram pixel over the rays' r.m.s. slope, 3.2-3.4 mm
here; the rule-based finder's own level-C DoF is ~1.05 mm).

* **Close pairs**: two textured pictures (coffee, astronaut; 8 mm, 0.1 rad cone, 500 k rays
  each) 3 and 4 model DoF apart. At 3 DoF each picture's blur at the other's depth is three
  pixels of the model's grid, and each holds ~60 rays a pixel, so both focus peaks stand
  clear (each ~30σ with the other present, measured). Both finders must report exactly two
  pictures, each within half a model DoF of its truth (the model's grid step: a placement
  can do no worse than its nearest grid depth).
* **A faint picture**: coffee with 12 % of 1 M rays, 8 model DoF from an astronaut with 88 %.
  The data show it: the rule-based finder reports it at 8σ beside the bright one, and at 29σ
  alone (the same 120 k rays, no bright picture). Both finders must report both, within half
  a model DoF, and nothing else. The model finder misses it today (a strict expected
  failure, below).

* **Pictures far from the reference plane** ``d*``: family member 3409 (683 k rays, from the
  set the far planes' constants were chosen on): three pictures 2.3, 3.6 and 5.3 mm deep,
  1.3-1.7 mm apart, about 13 mm from ``d*``, where the 16 angle bins blur them by more than
  ``BLUR_PIXELS`` (asserted). With far planes (``max_planes=4``) the model finder reports the
  three, each within half a model DoF, and nothing else; with ``d*`` alone (the default) it
  reports one (a strict expected failure).

Each test fails on a broken finder (tests/README.md, "Mutations these tests catch", run
with tests/_mutants_lightfield.py).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import skimage.data

from paraxial.lightfield import draw_spec, make_field, search, synthesize
from paraxial.lightfield.finder.plan import PILOT_RAYS, ray_geometry
from paraxial.lightfield.model import find_pictures_model
from paraxial.lightfield.model.histogram import build_histogram
from paraxial.lightfield.model.references import BLUR_PIXELS, MAX_PLANES, blur_rate
from paraxial.lightfield.source import CountingSource, InMemorySource

#: Depth of the first picture (m) and the model's DoF (m) the separations are laid out in
#: (measured on these pictures; each test checks the finder's own value is within 15 %).
DEPTH = -0.040
DOF_GUESS = 0.0033
#: Tolerance of a found depth, in model DoF.
TOLERANCE_DOF = 0.5


def _pic(name: str) -> np.ndarray:
    return np.asarray(getattr(skimage.data, name)())[::2, ::2]


@lru_cache(maxsize=4)
def _field(case: str):
    """``(light field, true depths)`` of a case: ``"pair3"``, ``"pair4"``, ``"faint"`` or
    ``"far"``."""
    if case == "far":
        field = make_field(draw_spec(3409))
        return field.lightfield, tuple(t.distance for t in field.truth)
    elif case.startswith("pair"):
        sep = float(case[4:])
        lf, truth = synthesize([_pic("coffee"), _pic("astronaut")],
                               [DEPTH, DEPTH - sep * DOF_GUESS], n_rays=1_000_000, rng=2,
                               widths=0.008, max_angle=0.1)
    else:
        lf, truth = synthesize([_pic("astronaut"), _pic("coffee")],
                               [DEPTH, DEPTH - 8 * DOF_GUESS], n_rays=1_000_000, rng=3,
                               widths=0.008, max_angle=0.1, shares=[0.88, 0.12])
    return lf, tuple(t.distance for t in truth)


@lru_cache(maxsize=4)
def _model_dof(case: str) -> float:
    return find_pictures_model(_field(case)[0]).depth_of_field


def _found(finder: str, case: str) -> list[float]:
    lf = _field(case)[0]
    res = find_pictures_model(lf) if finder == "model" else search(lf, render=False)
    return sorted(f.distance for f in res.found)


def _check(found: list[float], truth: tuple[float, ...], dof: float) -> None:
    """Exactly one found depth per true one, each within TOLERANCE_DOF·dof of it."""
    assert len(found) == len(truth), (found, truth, dof)
    for f, t in zip(found, sorted(truth), strict=True):
        assert abs(f - t) <= TOLERANCE_DOF * dof, (found, truth, dof)


_FAINT_MODEL = ("the model finder misses the 12 % picture 8 model DoF from the bright one: with "
                "the bright layer fitted, the faint picture's residual stands 1.9σ at the "
                "model's 64 px (a prominence of ~2.7σ, threshold 3.8σ), the bright picture's "
                "shot noise swamping its texture, which today's finder sees at 8σ at 200 px; "
                "24 or 32 angle bins or 3-4x oversampling change nothing. "
                "docs/lightfield_model.md 'Where it falls short'")


@pytest.mark.parametrize("finder", ["model", "search"])
@pytest.mark.parametrize("case", ["pair3", "pair4"])
def test_a_close_pair_is_two_pictures_each_in_place(finder, case):
    truth = _field(case)[1]
    dof = _model_dof(case)
    assert abs(dof / DOF_GUESS - 1) < 0.15                   # the case is what it says
    assert abs(truth[1] - truth[0]) / dof >= 0.97 * float(case[4:])
    _check(_found(finder, case), truth, dof)


@pytest.mark.parametrize("finder", [
    pytest.param("model", marks=pytest.mark.xfail(strict=True, reason=_FAINT_MODEL)),
    "search",
])
def test_a_faint_picture_beside_a_bright_one_is_found(finder):
    truth = _field("faint")[1]
    dof = _model_dof("faint")
    assert abs(dof / DOF_GUESS - 1) < 0.15
    assert abs(truth[1] - truth[0]) / dof >= 7
    _check(_found(finder, "faint"), truth, dof)


_FAR_ONE_PLANE = ("with d* alone the three pictures' focus peaks are flattened by the angle "
                  "bins (blur over BLUR_PIXELS) into one; docs/lightfield_model_trials.md "
                  "'Far planes'")


@pytest.mark.parametrize("planes", [
    pytest.param(1, marks=pytest.mark.xfail(strict=True, reason=_FAR_ONE_PLANE)),
    MAX_PLANES,
])
def test_pictures_far_from_the_reference_plane_are_found(planes):
    lf, truth = _field("far")
    counted = CountingSource(InMemorySource(lf))
    r = find_pictures_model(counted, max_planes=planes)
    # one pass for the histogram at d*, one more when far planes were added
    assert counted.passes == r.passes == 1 + (len(r.decomposition.references) > 1)
    src = InMemorySource(lf)
    pilot = src.spread(PILOT_RAYS)
    geo = ray_geometry(src, pilot=pilot)
    h = build_histogram(src, geo.compact_distance, geo.window,
                        pilot=(pilot.theta_x, pilot.theta_y))
    assert min(abs(t - geo.compact_distance) for t in truth) * blur_rate(h) > BLUR_PIXELS
    _check(sorted(la.distance for la in r.layers), truth, r.depth_of_field)
