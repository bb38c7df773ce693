"""Arguments and behaviour shared by the part subcommands."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from compare.parts import Runner, format_summary, run_to_directory

DEFAULT_SEED = 20261213


def add_common_arguments(parser: argparse.ArgumentParser, default_out: str) -> None:
    """``--out``, ``--seed``, ``--quick/--full`` and ``--no-progress``."""
    parser.add_argument("--out", type=Path, default=Path(default_out),
                        help=f"output directory (default: {default_out}); replaced atomically")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED,
                        help=f"random seed; the same seed reproduces the numbers "
                             f"(default: {DEFAULT_SEED})")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--quick", dest="quick", action="store_true", default=True,
                      help="small ray counts / spp, a few minutes on 2 cores (default)")
    mode.add_argument("--full", dest="quick", action="store_false",
                      help="study-grade ray counts and samples per pixel")
    parser.add_argument("--no-progress", dest="progress", action="store_false",
                        help="hide progress bars")


def run_part(runner: Runner, args: argparse.Namespace) -> int:
    """Run a part into ``args.out``, print its summary; exit status 1 if a check failed."""
    result = run_to_directory(runner, args.out, quick=args.quick, seed=args.seed,
                              progress=args.progress)
    print(format_summary(result))
    print(f"wrote {args.out}/")
    if not result.passed:
        print("some checks FAILED", file=sys.stderr)
        return 1
    return 0
