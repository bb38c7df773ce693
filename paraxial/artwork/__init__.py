"""Procedurally drawn cartoon pictures with alpha: the study's turkey and snow globe, and an "F".

Every picture is drawn here from geometric primitives (no downloads, no image files), as a
``(H, W, 4)`` float32 array in [0, 1]: linear RGB radiance and opacity, *straight* (not
premultiplied) colour, with ``RGB = 0`` and ``A = 0`` outside the object. Row 0 is the top
(+y), column 0 the left (−x), as seen from the lens — the :class:`paraxial.scene.Picture`
convention.

The drawings are deliberately

- recognisable (a roast turkey on a platter; a snow globe with a house, a pine tree, a
  snowman and snowflakes on a wooden base; a block letter "F"),
- asymmetric: none is invariant under a left–right flip, an up–down flip or a 180° turn, so
  an orientation error in an engine shows up,
- finely detailed (lines one to two texels wide, small snowflakes, paper frills, wood grain)
  so that defocus blur is visible, and
- antialiased: each primitive's coverage comes from its signed distance, ``clip(0.5 − d/px)``.

Drawing coordinates: ``x`` runs from 0 (left edge) to 1 (right edge) across the width,
``y`` from 0 (bottom) to ``H/W`` (top); all sizes are fractions of the width, so a drawing
looks the same at any resolution ``n`` (texels across).

Modules: :mod:`.canvas` (the canvas and primitives shared by all drawings),
:mod:`.roast_turkey`, :mod:`.globe` and :mod:`.glyph` (one picture each).

Examples
--------
>>> from paraxial.artwork import turkey
>>> img = turkey(128)
>>> img.shape, img.dtype
((83, 128, 4), dtype('float32'))
"""

from .canvas import MIN_TEXELS, check_texels
from .globe import SNOW_GLOBE_ASPECT, snow_globe
from .glyph import glyph_f
from .roast_turkey import TURKEY_ASPECT, turkey

__all__ = ["MIN_TEXELS", "SNOW_GLOBE_ASPECT", "TURKEY_ASPECT", "check_texels", "glyph_f",
           "snow_globe", "turkey"]
