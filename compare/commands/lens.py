"""``raycheck lens``: Parts 1–2 — ray diagrams and the thin-lens conjugates z2(z1), m(z1)."""

from __future__ import annotations

import argparse

from ._common import add_common_arguments, run_part

HELP = ("single-lens imaging: ray diagrams (f = 100 mm, z1 = 250 / 45 mm) and z2, m against "
        "z1 from the matrix solve vs Eq. 13 / Eq. 15")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: the common ``--out/--seed/--quick/--full/--no-progress``."""
    add_common_arguments(parser, default_out="out/lens")


def run(args: argparse.Namespace) -> int:
    """Run Parts 1–2 into ``args.out``; exit status 1 if a check failed."""
    from compare.parts.lens import run as runner

    return run_part(runner, args)
