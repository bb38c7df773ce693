"""Figures only: every function here takes computed results and draws them; no physics.

Uses matplotlib's object-oriented API (:class:`matplotlib.figure.Figure`), so no global
backend or pyplot state is touched.
"""

from ._save import new_figure, save_figure

__all__ = ["new_figure", "save_figure"]
