"""``raycheck compare``: the Mitsuba cross-check — measured circle of confusion and SSIM."""

from __future__ import annotations

from ._common import part_command

HELP = ("cross-check against Mitsuba 3's thin lens: knife-edge blur radius vs the CoC formula "
        "over f/1.4 – f/22, SSIM and radiometric gain on the DOF scene; EXRs, previews, "
        "validation table and figures")

add_arguments, run = part_command("compare.parts.crosscheck", "out/compare")
