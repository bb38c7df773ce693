"""paraxial — a NumPy ray-transfer-matrix (ABCD) engine for thin-lens imaging.

SI units throughout (metres, radians, seconds). This package never imports Mitsuba.

Examples
--------
>>> import paraxial as px
>>> px.image_distance(0.25, 0.1)
0.16666666666666669
>>> s = px.imaging_system(0.25, 0.1)
>>> s.kind
'real, inverted'
"""

from .bundle import RayBundle
from .elements import Aperture, free_space, interface, mirror, thick_lens, thin_lens
from .imaging import (
    ImagingSolution,
    image_distance,
    imaging_system,
    is_real,
    is_upright,
    magnification,
)
from .scene import Picture, Scene, Sensor, ThinLens
from .system import System, propagate

__all__ = [
    "Aperture",
    "ImagingSolution",
    "Picture",
    "RayBundle",
    "Scene",
    "Sensor",
    "System",
    "ThinLens",
    "free_space",
    "image_distance",
    "imaging_system",
    "interface",
    "is_real",
    "is_upright",
    "magnification",
    "mirror",
    "propagate",
    "thick_lens",
    "thin_lens",
]

__version__ = "0.1.0"
