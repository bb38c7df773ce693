"""The rule-based finder on the family's realism (paraxial/lightfield/family.py notes): the
members 0-9 that draw any (seeds 0, 2 and 6 draw none and are in tests/test_lightfield_slice.py),
150-300 k rays each, judged as that file judges: every found picture pairs one-to-one with a
true one within a quarter of its own depth of field.

Three fail, strict expected failures with what the finder reports (at 150-300 k rays):

* seeds 1 and 4 (lenslet-quantised positions, pitch 24 and 92 µm): a picture at 0.0 and
  +1.5 mm, the lenslet grid itself, which is sharp at the recording plane; with the positions
  continuous (the same member, ``lenslet_pitch=None``) nothing is found there, and the true
  pictures found are the same;
* seed 7 (exit pupil at +1111.6 mm, vignetting at 0.068 rad, lenslets of 112 µm): a picture
  at +1111.5 mm, past every true one (≤ 500 mm): the exit pupil's image, where every
  picture's tilted cone gathers and the clip's rim is sharp (it stays with
  ``lenslet_pitch=None``); and one at 0.0 mm (the lenslet grid).
"""

from __future__ import annotations

import pytest

from paraxial.lightfield import draw_spec, find_images, make_field
from paraxial.lightfield.truth import match_depths

_LENSLET = ("the lenslet grid is sharp at the recording plane: a picture reported within "
            "1.5 mm of it")
_PUPIL = ("the exit pupil's image (every picture's tilted, clipped cone gathers there): a "
          "picture reported at +1111.5 mm, the pupil at +1111.6 mm; and the lenslet grid")
SLICE = (
    pytest.param(1, marks=pytest.mark.xfail(strict=True, reason=_LENSLET)),
    3,
    pytest.param(4, marks=pytest.mark.xfail(strict=True, reason=_LENSLET)),
    5,
    pytest.param(7, marks=pytest.mark.xfail(strict=True, reason=_PUPIL)),
    8,
    9,
)


@pytest.mark.parametrize("seed", SLICE)
def test_realistic_member_claims_only_true_pictures(seed):
    f = make_field(draw_spec(seed, n_rays_range=(150_000, 300_000)))
    assert f.spec.realism                              # the case: it draws some realism
    found = find_images(f.lightfield, render=False)
    truth = [t.distance for t in f.truth]
    pairs = match_depths([x.distance for x in found], truth,
                         [max(x.depth_of_field for x in found)] * len(truth) if found else 0.0)
    assert len(pairs) == len(found), ([x.distance for x in found], truth)
    for i, _, err in pairs:
        assert abs(err) <= 0.25 * found[i].depth_of_field, (found[i].distance, err)
