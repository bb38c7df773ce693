"""Properties of the procedural artwork: shape, range, alpha, asymmetry and fine detail."""

from __future__ import annotations

import numpy as np
import pytest

from paraxial import artwork
from paraxial.pixels import as_rgba

DRAWINGS = {
    "turkey": (artwork.turkey, artwork.TURKEY_ASPECT),
    "snow_globe": (artwork.snow_globe, artwork.SNOW_GLOBE_ASPECT),
    "glyph_f": (artwork.glyph_f, 1.0),
}
N = 160


@pytest.fixture(scope="module", params=sorted(DRAWINGS))
def drawing(request):
    fn, aspect = DRAWINGS[request.param]
    return request.param, fn(N), aspect


def _premultiplied(img):
    return img[..., :3] * img[..., 3:]


def test_shape_dtype_range(drawing):
    _, img, aspect = drawing
    assert img.dtype == np.float32
    assert img.shape == (round(N * aspect), N, 4)
    assert np.isfinite(img).all()
    assert img.min() >= 0.0 and img.max() <= 1.0
    # it is a valid Picture texture as is
    np.testing.assert_array_equal(as_rgba(img), img)


def test_alpha_has_transparent_and_opaque_regions(drawing):
    _, img, _ = drawing
    a = img[..., 3]
    assert (a == 0.0).mean() > 0.05, "needs a transparent background"
    assert (a == 1.0).mean() > 0.2, "needs an opaque body"
    # colour is zero where the picture is fully transparent (no hidden radiance)
    assert (img[a == 0.0, :3] == 0.0).all()
    # the border is transparent: the object does not fill the rectangle
    border = np.concatenate([a[0], a[-1], a[:, 0], a[:, -1]])
    assert (border == 0.0).mean() > 0.5


@pytest.mark.parametrize("op", ["fliplr", "flipud", "rot180"])
def test_not_invariant_under_flips(drawing, op):
    _, img, _ = drawing
    p = _premultiplied(img)
    q = {"fliplr": np.fliplr, "flipud": np.flipud, "rot180": lambda a: np.rot90(a, 2)}[op](p)
    # relative L1 difference: a symmetric drawing would give ~0
    diff = np.abs(p - q).sum() / np.abs(p).sum()
    assert diff > 0.15, f"{op} changes the picture by only {diff:.3f}"


@pytest.mark.parametrize("name", ["turkey", "snow_globe"])
def test_fine_detail(name):
    """A sizeable share of the picture's energy lies at high spatial frequency.

    Independent measure: the luminance after subtracting a 5×5 box blur; a picture of large
    flat patches only (edges of big shapes) leaves a small residual.
    """
    from scipy.ndimage import uniform_filter

    img = DRAWINGS[name][0](256)
    lum = _premultiplied(img) @ np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
    hf = lum - uniform_filter(lum, size=5)
    ratio = float(np.sqrt((hf**2).mean()) / lum.std())
    assert ratio > 0.17, f"high-frequency share {ratio:.3f}"  # a plain block "F" gives 0.13
    # thin lines exist: pixels brighter (or darker) than both neighbours two texels away
    c = lum[:, 2:-2]
    dl, dr = c - lum[:, :-4], c - lum[:, 4:]
    ridges = (dl * dr > 0) & (np.minimum(np.abs(dl), np.abs(dr)) > 0.15)
    assert ridges.sum() > 200  # 0 for the block "F"


def test_glyph_f_layout():
    """The stem is on the left (column 0 is −x) and the long arm at the top (row 0 is +y)."""
    a = artwork.glyph_f(100)[..., 3]
    left, right = a[:, :50].sum(), a[:, 50:].sum()
    top, bottom = a[:50].sum(), a[50:].sum()
    assert left > 1.5 * right
    assert top > 1.2 * bottom
    # the top arm is longer than the middle arm
    top_row = a[18]
    mid_row = a[51]
    assert top_row.sum() > mid_row.sum() + 10


def test_resolution_independent_coverage():
    """Coverage (mean alpha) is a property of the drawing, not of the texel count."""
    for fn, _ in DRAWINGS.values():
        a1 = fn(96)[..., 3].mean()
        a2 = fn(384)[..., 3].mean()
        assert abs(a1 - a2) < 0.02


def test_returns_independent_copies():
    a = artwork.turkey(64)
    a[:] = 0
    assert artwork.turkey(64).max() > 0


@pytest.mark.parametrize("bad", [0, -3, 8, 2.5, True])
def test_bad_n(bad):
    with pytest.raises((ValueError, TypeError), match=r"^n must be"):
        artwork.snow_globe(bad)
