"""``raycheck cost``: the accuracy-versus-time study on its own."""

from __future__ import annotations

import argparse

from ._common import add_common_arguments, run_part

HELP = "accuracy versus time: error against seconds for both engines and the light-field finder"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: the common ``--out/--seed/--quick/--full/--no-progress``."""
    add_common_arguments(parser, default_out="out/cost")


def run(args: argparse.Namespace) -> int:
    """Run the study into ``args.out``; exit status 1 if a check failed."""
    from compare.parts.cost import run as runner

    return run_part(runner, args)
