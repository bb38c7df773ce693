"""``raycheck lens``: Parts 1–2 — ray diagrams and the thin-lens conjugates z2(z1), m(z1)."""

from __future__ import annotations

from ._common import part_command

HELP = ("single-lens imaging: ray diagrams (f = 100 mm, z1 = 250 / 45 mm) and z2, m against "
        "z1 from the matrix solve vs Eq. 13 / Eq. 15")

add_arguments, run = part_command("compare.parts.lens", "out/lens")
