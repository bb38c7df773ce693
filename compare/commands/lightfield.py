"""``raycheck lightfield [FILE]``: Part 4 — refocus a light field and find its hidden pictures."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from ._common import add_common_arguments, run_part

HELP = ("light fields: find every hidden picture in a light-field file (MAT v5/v7/v7.3, "
        ".npz or zarr, streamed in chunks when larger than the memory budget; default: the "
        "embedded synthetic one), show each sharp, the focus curve and the raw image")


def _gigabytes(text: str) -> float:
    """A ``--memory-budget`` value: a positive number of GB."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of GB, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number of GB, got {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: optional ``FILE``, ``--drop-invalid`` and the common options."""
    parser.add_argument("file", nargs="?", type=Path, default=None, metavar="FILE",
                        help="light-field file (ray_x, ray_y, ray_theta_x, ray_theta_y "
                             "[, ray_color], or a 4×N 'rays' matrix); omit for the embedded "
                             "7.5 M-ray synthetic light field with known truth")
    parser.add_argument("--drop-invalid", action="store_true",
                        help="drop rays whose position, angle or colour is NaN/inf (counted "
                             "in the results) instead of refusing the file")
    parser.add_argument("--memory-budget", type=_gigabytes, default=None, metavar="GB",
                        help="a file whose rays would take more than this in memory is "
                             "streamed in chunks (MAT v7.3, .npz, zarr) with bounded memory "
                             "(default: paraxial.lightfield.stream.MEMORY_BUDGET, 2 GiB)")
    add_common_arguments(parser, default_out="out/lightfield")


def run(args: argparse.Namespace) -> int:
    """Run Part 4 into ``args.out``; exit status 1 if a check failed."""
    from compare.parts.lightfield import run as runner

    invalid = "drop" if args.drop_invalid else "raise"
    budget = {} if args.memory_budget is None else {"memory_budget": args.memory_budget * 1e9}
    return run_part(functools.partial(runner, path=args.file, invalid=invalid, **budget), args)
