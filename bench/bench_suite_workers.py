"""Benchmark: the cross-check suite's tasks in-process against a LocalCluster of 2 workers.

Runs :func:`compare.suite.coc_validation` and :func:`compare.suite.dof_comparison` at the
``--quick`` settings twice in one process — first in-process, then on a ``dask.distributed``
LocalCluster of ``--workers`` single-threaded worker processes (started before the clock
starts) — checks that both give the same numbers, and prints the wall-time ratio, the
modelled time for N workers from the in-process task durations (longest task first to the
least-loaded worker) and how far the measured 2-worker time is from that model. Mitsuba's
LLVM variant already uses every core for one render, so on a 2-core machine the speed-up
comes from overlapping the single-threaded NumPy work (paraxial renders, fits) with it.

Usage: python bench/bench_suite_workers.py [--workers 2] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys
import time

from compare import suite, tasks


def run_suite(seed: int) -> list:
    """The quick cross-check: its records with timings removed (to compare runs)."""
    cfg = suite.QUICK
    table = suite.coc_validation(cfg.f_numbers, cfg.distances, n_pixels=cfg.edge_pixels,
                                 spp=cfg.edge_spp, n_rays=cfg.edge_rays, seed=seed)
    dof = suite.dof_comparison(cfg.dof_f_numbers, n_pixels=cfg.dof_pixels, spp=cfg.dof_spp,
                               n_rays=cfg.dof_rays, texture_pixels=cfg.dof_texture, seed=seed)
    recs = table.records() + [c.summary() for c in dof]
    return [{k: v for k, v in r.items() if not k.endswith("seconds")} for r in recs]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    here = tasks.InProcess()
    with tasks.using(here):
        t0 = time.perf_counter()
        a = run_suite(args.seed)
        t_in = time.perf_counter() - t0
    with tasks.runner_for(workers=args.workers) as runner, tasks.using(runner):
        runner.map(abs, [0] * args.workers, group="warm-up")     # workers up before timing
        t0 = time.perf_counter()
        b = run_suite(args.seed)
        t_w = time.perf_counter() - t0
        variants = runner.summary()["mitsuba_variant_per_worker"]
    same = a == b
    durations = [r.seconds for r in here.records]
    print(f"in-process: {t_in:.1f} s for {len(durations)} tasks "
          f"(longest {max(durations):.1f} s)")
    print(f"{args.workers} workers: {t_w:.1f} s  (variants {sorted(set(variants.values()))})")
    print(f"speed-up: {t_in / t_w:.2f}x  (same numbers: {same})")
    for n in (1, 2, 4, 8, 16):
        print(f"  modelled {n:>2} workers: {tasks.modelled_seconds(durations, n):6.1f} s")
    print(f"measured {args.workers}-worker time / modelled: "
          f"{t_w / tasks.modelled_seconds(durations, args.workers):.2f} "
          "(> 1: the workers share the cores; the machine is shared, compare ratios)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
