"""mitsuba_scenes — Mitsuba 3 thin-lens scenes built from :class:`paraxial.scene.Scene`.

Importing this package does not import Mitsuba or set a variant.
"""
