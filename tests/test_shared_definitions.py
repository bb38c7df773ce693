"""The concepts defined once: the seeding rule, the opaque box, the texel-table cache."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from paraxial.planning import emitting_table, opaque_bounds
from paraxial.scene import Picture
from paraxial.seeds import child_seeds


def test_root_stream_is_numpys_seed_sequence_state():
    expected = np.random.SeedSequence(20261213).generate_state(5, np.uint32)
    assert child_seeds(20261213, 5) == [int(s) for s in expected]


@given(st.integers(0, 2**64), st.integers(0, 20), st.integers(0, 20))
@settings(max_examples=30, deadline=None)
def test_prefix_does_not_depend_on_how_many_are_asked_for(seed, n, m):
    k = min(n, m)
    assert child_seeds(seed, n, "x")[:k] == child_seeds(seed, m, "x")[:k]


def test_labels_give_unrelated_streams():
    streams = {label: tuple(child_seeds(3, 4, label)) for label in ("", "a", "b", "ab", "ba")}
    assert len(set(streams.values())) == len(streams)
    assert all(0 <= s < 2**32 for v in streams.values() for s in v)


@pytest.mark.parametrize(("kw", "name"), [({"seed": -1}, "seed"), ({"seed": True}, "seed"),
                                           ({"seed": 1.5}, "seed"), ({"n": -2}, "n")])
def test_bad_seed_arguments_are_named(kw, name):
    args = {"seed": 1, "n": 2} | kw
    with pytest.raises(ValueError, match=rf"^{name} must be a non-negative integer"):
        child_seeds(**args)


@given(arrays(np.float32, st.tuples(st.integers(1, 9), st.integers(1, 9)),
              elements=st.sampled_from([0.0, 0.0, 0.5, 1.0])))
@settings(max_examples=60, deadline=None)
def test_opaque_box_is_the_smallest_block_holding_every_visible_texel(alpha):
    rgba = np.zeros((*alpha.shape, 4), np.float32)
    rgba[..., 3] = alpha
    pic = Picture(rgba, 0.09, 1.0, (0.01, -0.02))
    box = pic.opaque_box()
    if not (alpha > 0).any():
        assert box is None and opaque_bounds(pic) is None
        return
    r0, r1, c0, c1 = box
    inside = np.zeros(alpha.shape, bool)
    inside[r0:r1, c0:c1] = True
    assert not (alpha[~inside] > 0).any()                   # holds every visible texel
    assert (alpha[r0] > 0).any() and (alpha[r1 - 1] > 0).any()  # and no smaller block does
    assert (alpha[:, c0] > 0).any() and (alpha[:, c1 - 1] > 0).any()
    x0, x1, y0, y1 = opaque_bounds(pic)
    p = pic.texel_pitch
    assert np.isclose(x1 - x0, (c1 - c0) * p) and np.isclose(y1 - y0, (r1 - r0) * p)
    # row 0 is +y, column 0 is -x: the box's top edge is row r0 below the picture's top
    assert np.isclose(y1, pic.bounds[3] - r0 * p) and np.isclose(x0, pic.bounds[0] + c0 * p)


def test_texel_table_is_cached_without_touching_the_frozen_picture():
    pic = Picture(np.ones((4, 6, 4), np.float32), 0.06, 2.0)
    before = dict(vars(pic))
    assert emitting_table(pic) is emitting_table(pic)
    assert vars(pic).keys() == before.keys()
    other = Picture(np.ones((4, 6, 4), np.float32), 0.06, 2.0)
    assert emitting_table(other) is not emitting_table(pic)
