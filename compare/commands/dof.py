"""``raycheck dof``: Part 3 — depth of field (blur against f-number, scene images, blur laws)."""

from __future__ import annotations

from ._common import part_command

HELP = ("depth of field: blur radius against f-number (closed form, traced, measured), the "
        "turkey and snow globe at a small and a large depth of field (and at f/22), reference "
        "vs uniform blur law")

add_arguments, run = part_command("compare.parts.dof", "out/dof")
