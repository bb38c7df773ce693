"""Special rays: traced polylines obey the ray-diagram rules and meet at Eq. 13/15's image."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paraxial.imaging import image_distance, magnification
from paraxial.special_rays import special_rays


def line_at(seg, z):
    """Height of the (extended) straight segment at axial position z."""
    return seg.y0 + (seg.y1 - seg.y0) * (z - seg.z0) / (seg.z1 - seg.z0)


def slope(seg):
    return (seg.y1 - seg.y0) / (seg.z1 - seg.z0)


@st.composite
def cases(draw):
    f = draw(st.one_of(st.floats(0.01, 1.0), st.floats(-1.0, -0.01)))
    ratio = draw(st.one_of(st.floats(0.05, 0.95), st.floats(1.05, 20.0)))
    y1 = draw(st.one_of(st.floats(1e-4, 0.05), st.floats(-0.05, -1e-4)))
    return abs(f) * ratio, y1, f


@settings(max_examples=150, deadline=None)
@given(cases())
def test_rays_follow_the_rules_and_meet_at_the_image(c):
    z1, y1, f = c
    d = special_rays(z1, y1, f)
    z2, y2 = image_distance(z1, f), magnification(z1, f) * y1  # closed forms, independent
    assert d.z2 == pytest.approx(z2, rel=1e-12)
    assert d.y2 == pytest.approx(y2, rel=1e-12)
    scale = abs(y1) + abs(y2)
    par, chief, foc = d["parallel"], d["chief"], d["focal"]
    for r in d.rays:
        first, out = r.segments[0], r.segments[1]
        assert (first.z0, first.y0, first.z1) == (-z1, y1, 0.0) and not first.virtual
        assert out.z0 == 0.0 and out.y0 == first.y1 and not out.virtual
        # the outgoing ray (or its back-extension) passes through P2
        assert line_at(out, z2) == pytest.approx(y2, abs=1e-9 * scale)
        if d.real:
            assert not r.virtual_segments
        else:
            back = next(s for s in r.virtual_segments if s.z0 == 0.0)
            assert line_at(back, z2) == pytest.approx(y2, abs=1e-9 * scale)
            assert z2 < 0
    assert slope(par.segments[0]) == 0.0
    assert line_at(par.segments[1], f) == pytest.approx(0.0, abs=1e-9 * abs(y1))  # via F'
    assert chief.segments[0].y1 == pytest.approx(0.0, abs=1e-15)  # through the centre
    assert slope(chief.segments[1]) == pytest.approx(slope(chief.segments[0]), rel=1e-12)
    assert line_at(foc.segments[0], -f) == pytest.approx(0.0, abs=1e-9 * abs(y1))  # via F
    assert slope(foc.segments[1]) == pytest.approx(0.0, abs=1e-9 * abs(y1) / abs(f))


def test_part_cases():
    real = special_rays(0.25, 0.01, 0.1)
    assert real.kind == "real, inverted" and real.z2 > 0 and real.y2 < 0
    virt = special_rays(0.045, 0.01, 0.1)
    assert virt.kind == "virtual, upright" and virt.z2 < 0 and virt.y2 > 0.01
    # dashed back-extensions end exactly at the virtual image
    for r in virt.rays:
        back = next(s for s in r.virtual_segments if s.z0 == 0.0)
        assert back.z1 == pytest.approx(virt.z2) and back.y1 == pytest.approx(virt.y2, rel=1e-12)
    # the focal ray's focal point lies behind the object: a virtual piece back to F
    extra = [s for s in virt["focal"].virtual_segments if s.z0 == -0.045]
    assert extra and extra[0].z1 == -0.1 and abs(extra[0].y1) < 1e-15
    assert virt.object_point == (-0.045, 0.01)
    assert virt.front_focal_point == (-0.1, 0.0) and virt.back_focal_point == (0.1, 0.0)
    with pytest.raises(KeyError):
        virt["nope"]


def test_diverging_lens_extensions():
    d = special_rays(0.2, 0.01, -0.1)
    assert d.kind == "virtual, upright"
    par_back = next(iter(d["parallel"].virtual_segments))
    assert par_back.z1 == pytest.approx(-0.1)  # back to F' = (f, 0) in front of the lens
    assert abs(par_back.y1) < 1e-15
    foc_ext = [s for s in d["focal"].virtual_segments if s.z1 == 0.1]
    assert foc_ext and abs(foc_ext[0].y1) < 1e-15


def test_z_end_and_errors():
    assert special_rays(0.25, 0.01, 0.1, z_end=0.5)["chief"].segments[1].z1 == 0.5
    for kwargs, name in [({"z1": 0.1}, "z1"), ({"z1": -0.2}, "z1"), ({"z1": np.nan}, "z1"),
                         ({"y1": 0.0}, "y1"), ({"f": 0.0}, "f"), ({"f": np.inf}, "f"),
                         ({"z_end": -1.0}, "z_end")]:
        args = {"z1": 0.25, "y1": 0.01, "f": 0.1} | kwargs
        with pytest.raises(ValueError, match=rf"^{name}\b"):  # named first ("f" alone is
            special_rays(**args)                                # in every "finite")
