"""``raycheck cost``: the accuracy-versus-time study on its own."""

from __future__ import annotations

from ._common import part_command

HELP = "accuracy versus time: error against seconds for both engines and the light-field finder"

add_arguments, run = part_command("compare.parts.cost", "out/cost")
