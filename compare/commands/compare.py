"""``raycheck compare``: the Mitsuba cross-check — measured circle of confusion and SSIM."""

from __future__ import annotations

import argparse

from ._common import add_common_arguments, run_part

HELP = ("cross-check against Mitsuba 3's thin lens: knife-edge blur radius vs the CoC formula "
        "over f/1.4 – f/22, SSIM and radiometric gain on the DOF scene; EXRs, previews, "
        "validation table and figures")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: the common ``--out/--seed/--quick/--full/--no-progress``."""
    add_common_arguments(parser, default_out="out/compare")


def run(args: argparse.Namespace) -> int:
    """Run the cross-check into ``args.out``; exit status 1 if a check failed."""
    from compare.parts.crosscheck import run as runner

    return run_part(runner, args)
