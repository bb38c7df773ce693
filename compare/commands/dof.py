"""``raycheck dof``: Part 3 — depth of field (blur against f-number, scene images, blur laws)."""

from __future__ import annotations

import argparse

from ._common import add_common_arguments, run_part

HELP = ("depth of field: blur radius against f-number (closed form, traced, measured), the "
        "turkey and snow globe at a small and a large depth of field, reference vs uniform "
        "blur law")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: the common ``--out/--seed/--quick/--full/--no-progress``."""
    add_common_arguments(parser, default_out="out/dof")


def run(args: argparse.Namespace) -> int:
    """Run Part 3 into ``args.out``; exit status 1 if a check failed."""
    from compare.parts.dof import run as runner

    return run_part(runner, args)
