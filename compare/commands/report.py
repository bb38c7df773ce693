"""``raycheck report``: run every part and write the validation report (HTML + metrics.json)."""

from __future__ import annotations

import argparse
import sys

from ._common import add_common_arguments

HELP = "run every part and the cross-check; write DIR/index.html and DIR/metrics.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments: the common ``--out/--seed/--quick/--full/--no-progress``."""
    add_common_arguments(parser, default_out="report")


def run(args: argparse.Namespace) -> int:
    """Build the report; exit status 1 if any check failed (or a part is missing)."""
    from compare.report import build_report, format_report_summary

    report = build_report(args.out, quick=args.quick, seed=args.seed, progress=args.progress)
    print(format_report_summary(report))
    print(f"wrote {args.out}/index.html and {args.out}/metrics.json")
    if not report.passed:
        print(f"{report.n_failed} check(s) FAILED", file=sys.stderr)
        return 1
    return 0
