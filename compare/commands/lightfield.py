"""``raycheck lightfield [FILE]``: Part 4 — refocus a light field and find its hidden pictures."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from ._common import add_common_arguments, run_part

HELP = ("light fields: find every hidden picture in a light-field file (MAT v5/v7/v7.3 or "
        ".npz; default: the embedded synthetic one), show each sharp, the focus curve and "
        "the raw image")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: optional ``FILE`` and the common ``--out/--seed/--quick/--full/--no-progress``."""
    parser.add_argument("file", nargs="?", type=Path, default=None, metavar="FILE",
                        help="light-field file (ray_x, ray_y, ray_theta_x, ray_theta_y "
                             "[, ray_color], or a 4×N 'rays' matrix); omit for the embedded "
                             "7.5 M-ray synthetic light field with known truth")
    add_common_arguments(parser, default_out="out/lightfield")


def run(args: argparse.Namespace) -> int:
    """Run Part 4 into ``args.out``; exit status 1 if a check failed."""
    from compare.parts.lightfield import run as runner

    return run_part(functools.partial(runner, path=args.file), args)
