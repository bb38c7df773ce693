"""The planner's aberration effect: verdicts for real lenses in place of the ideal thin lens."""

from __future__ import annotations

import pytest

from paraxial import lens
from paraxial.lens.first_order import first_order
from paraxial.lens.seidel import predicted_blur
from paraxial.planning import EFFECT_NAMES, plan
from paraxial.scene import Scene, Sensor, ThinLens, uniform_picture
from paraxial.scenes import dof_scene


def point_scene(f_number, distance, focus=2.0, n_pixels=64):
    """A small grey patch on the axis (field ≈ 0), 25 mm sensor, f = 200 mm."""
    pic = uniform_picture(0.5, (4, 4), 0.004, distance)
    return Scene(ThinLens(0.2, f_number), focus, Sensor(0.025, n_pixels), (pic,))


def test_thin_lens_has_no_aberration():
    p = plan(dof_scene(2.8, n_pixels=32, texture_pixels=16))
    assert "aberration" in EFFECT_NAMES
    e = p.effects["aberration"]
    assert e.magnitude == 0.0 and not e.needed and not e.modelled


def test_wide_open_singlet_needs_it_in_focus():
    # in focus the paraxial CoC is 0, but a best-form singlet's spherical aberration at f/1.4
    # is a third-order transverse blur of ~10 mm on a 200 mm lens (|S_I|/(2u') with the
    # thin-lens sum y⁴K³/4·(...)): hundreds of 0.39 mm pixels
    sc = point_scene(1.4, 2.0)
    e = plan(sc, lens=lens.best_form_singlet()).effects["aberration"]
    assert e.needed and e.reason.startswith("needed")
    assert e.magnitude > 10.0
    assert any(w.startswith("aberration not modelled") for w in
               plan(sc, lens=lens.best_form_singlet()).warnings)


def test_stopped_down_defocused_singlet_is_negligible():
    # issue 10: at f/22 the singlet's blur is 1.01x the thin-lens CoC of a point at 4 m
    # (focus 2 m): an excess of ~1 % of the CoC, below the 5 % threshold
    e = plan(point_scene(22.0, 4.0), lens=lens.best_form_singlet()).effects["aberration"]
    assert not e.needed and e.reason.startswith("negligible")
    assert e.magnitude < 0.5


def test_magnitude_is_the_excess_in_pixels():
    sc = point_scene(2.8, 4.0)
    e = plan(sc, lens=lens.equiconvex_singlet()).effects["aberration"]
    p = lens.equiconvex_singlet().scaled(0.2).at_f_number(2.8)
    h = first_order(p).principal_planes[0]
    b = predicted_blur(p, 2.0 - h, 4.0 - h, 0.0)
    assert b.excess > 0
    # the patch is 2 mm from the axis at most: its coma and astigmatism are tiny
    assert e.magnitude == pytest.approx(b.excess / sc.sensor.pixel_pitch, rel=0.05)


def test_thresholds():
    sc = point_scene(8.0, 4.0)
    loose = plan(sc, lens=lens.best_form_singlet(), aberration_threshold=0.5)
    strict = plan(sc, lens=lens.best_form_singlet(), aberration_threshold=0.0,
                  blur_threshold_px=1e-3)
    assert not loose.needed("aberration") and strict.needed("aberration")
    with pytest.raises(ValueError, match="aberration_threshold"):
        plan(sc, aberration_threshold=-1.0)
    with pytest.raises(TypeError, match="Prescription"):
        plan(sc, lens="doublet")


@pytest.mark.parametrize("name", ["best_form_singlet", "equiconvex_singlet"])
@pytest.mark.parametrize("f_number", [1.4, 2.8, 8.0, 22.0])
def test_verdict_agrees_with_exact_rays(name, f_number):
    # independent check by the exact trace (h10b's spot diagrams): where the planner says
    # negligible, the real blur (disk-equivalent radius of the exact spot) is within the
    # pixel threshold of the paraxial CoC; where it says needed, it is not, and it differs
    # from the CoC by more than the relative threshold
    from paraxial.lens.layout import camera_layout
    from paraxial.lens.spot import disk_equivalent_radius, spot

    sc = point_scene(f_number, 4.0)
    e = plan(sc, lens=lens.builtin(name, 0.2)).effects["aberration"]
    lay = camera_layout(lens.builtin(name, 0.2, f_number=f_number), 2.0)
    real = disk_equivalent_radius(spot(lay, 4.0, n_rays=20_000, rng=1))
    coc = lay.coc_radius(4.0)
    off_px = (real - coc) / sc.sensor.pixel_pitch
    if e.needed:
        assert off_px > 0.5 and real / coc - 1 > 0.05
    else:
        assert abs(off_px) < 0.5


def test_clipping_by_a_clear_aperture_is_reported():
    # the achromat (25.4 mm for f = 100 mm) cannot open to f/1.4: its rear surfaces clip
    e = plan(point_scene(1.4, 4.0), lens=lens.cemented_achromat()).effects["aberration"]
    assert e.needed and "clipped by the clear aperture" in e.reason
    calm = plan(point_scene(8.0, 4.0), lens=lens.cemented_achromat()).effects["aberration"]
    assert "clipped" not in calm.reason
