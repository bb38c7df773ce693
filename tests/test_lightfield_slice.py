"""A slice of the light-field family and the issue's two hard cases, judged against the truth.

The family members (:func:`paraxial.lightfield.family.make_field`, the first ten seeds and the
first pure-noise one, few rays) check what the finder claims: every picture it reports pairs
one-to-one with a true picture (no spurious ones) within a quarter of its own depth of field,
and pure noise gives nothing. The two hard cases are the issue's: two pictures 1.85 depths of
field apart (at the full 200² px resolution) under a 0.03 rad cone, and a picture holding
10 % of the rays far from the others. Both failed on the finder before its level C and its
faint-picture survey (it merged the pair into one picture between them and missed the 10 %
picture), as did family member 6 (found 0.35 of the finder's depth of field off, on a notch
its coarse refinement level could not resolve); they pass now.
"""

from __future__ import annotations

import numpy as np
import pytest
import skimage.data

from paraxial.lightfield import draw_spec, find_images, make_field, synthesize
from paraxial.lightfield.truth import match_depths

#: The family's first ten members and its first pure-noise one (seed 19), 150-300 k rays
#: each (seed 6 is one picture under a 0.027 rad cone). Seeds 0 and 2 each hold a pair of
#: pictures one level-C depth of field apart (1.02 and 0.99). Seed 2's pairs are resolved since
#: level C scores on four dithered grids (at 259.2 and 265.8 mm, and 357.0 and 364.8 mm).
#: Seed 0's pair shows as one peak whose top splits in two at the placement sweep; it was
#: reported between its members (a strict expected failure) until the texture test
#: (:mod:`paraxial.lightfield.finder.texture`) read the two tops as different pictures, and it
#: is now reported once, on its brighter member (docs/lightfield_search.md).
#: These are the members as drawn before the family's realism (``realism=False``: the notes
#: above describe those fields); the realism's own slice is
#: tests/test_lightfield_realism_slice.py.
SLICE = (0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 19)


@pytest.mark.parametrize("seed", SLICE)
def test_family_member_claims_only_true_pictures(seed):
    f = make_field(draw_spec(seed, n_rays_range=(150_000, 300_000), realism=False))
    found = find_images(f.lightfield, render=False)
    truth = [t.distance for t in f.truth]
    if not truth:
        assert found == []
        return
    # each found depth pairs with a true one within its own depth of field (no spurious
    # picture), and lies within a quarter of it (the depth-error target)
    pairs = match_depths([x.distance for x in found], truth,
                         [max(x.depth_of_field for x in found)] * len(truth) if found else 0.0)
    assert len(pairs) == len(found), ([x.distance for x in found], truth)
    for i, _, err in pairs:
        assert abs(err) <= 0.25 * found[i].depth_of_field, (found[i].distance, err)


def _pic(name: str) -> np.ndarray:
    return np.asarray(getattr(skimage.data, name)())


def test_two_pictures_two_depths_of_field_apart_under_a_narrow_cone():
    lf, truth = synthesize([_pic("coffee"), _pic("astronaut")], [-0.0400, -0.0475],
                           n_rays=1_000_000, rng=31, widths=0.010, max_angle=0.03)
    found = find_images(lf, render=False)
    assert len(match_depths([f.distance for f in found], [t.distance for t in truth],
                            0.002)) == 2


def test_a_picture_with_ten_percent_of_the_rays():
    lf, truth = synthesize([_pic("coffee"), _pic("astronaut"), _pic("camera")],
                           [-0.030, -0.036, -0.080], n_rays=1_000_000, rng=33, widths=0.008,
                           max_angle=0.15, shares=[0.45, 0.45, 0.10])
    found = find_images(lf, render=False)
    assert len(match_depths([f.distance for f in found], [t.distance for t in truth],
                            0.002)) == 3


def test_a_picture_at_the_bound_of_the_range_is_found():
    """Family seed 1583 (at 200 k rays): a picture at −255 mm, under a 0.022 rad cone
    narrower than the bundle's, lies 1.4 mm inside the bound its rays set (the range
    :func:`~paraxial.lightfield.finder.plan.ray_geometry` derives). At the survey's 20 mm
    step the bound's sample was the highest, a rising end and no maximum, and the picture
    was missed; detection now reaches one survey depth of field past the range where its
    curve still stands high at the end."""
    from paraxial.lightfield.finder.plan import ray_geometry

    # the member as drawn before the realism (stray light and a tilted cone move its bound)
    f = make_field(draw_spec(1583, n_rays_range=(150_000, 300_000), realism=False))
    far = min(t.distance for t in f.truth)
    bound = ray_geometry(f.lightfield).d_range[0]
    assert 0 < far - bound < 0.005                          # the case: at the bound
    found = [x.distance for x in find_images(f.lightfield, render=False)]
    assert any(abs(x - far) < 0.002 for x in found), found
