"""Benchmark: the finder against the naive full-resolution sweep on the light-field family.

Runs both on family members (``paraxial.lightfield.family``; seeds 2850..2850+N-1, a check
set run once before it was looked at, whose run ``bench/results`` holds; 1000-1049 chose
the constants, 0-949 and 1050-2849 were looked at while developing, 2950-3049 was the
second check, 950-999 are unused, and ``--first-seed 3050`` draws the next fresh set; each
drawn over 0-8 scikit-image pictures, half-angles 0.01-0.3 rad, both angle laws, widths
2-20 mm, three layouts, depths 1 mm-0.5 m of both signs, shares >= 5 %) and prints, for
each: recall, spurious pictures, depth error (in the naive sweep's depth of field) and
seconds; then the speed ratio on the embedded 7.5 M-ray light field measured in the same
run, and PASS/FAIL against the targets (recall >= 99 % of the pictures naive finds and
never below naive on a field; no spurious picture on pure noise and <= 1 % overall; depth
error <= 0.25 of the finder's own finest depth of field; >= 15x faster on 7.5 M rays).
Writes the rows and the summary as JSON and the two recall plots.

The naive curves are cached per seed in ``bench/.cache/`` (200 full passes each; the finder
is always run afresh). Without a cache, 100 fields of 0.5-10 M rays (the issue's range, the
default) take about 17 min with ``--workers 2`` on 2 cores, most of it the naive sweeps;
``--max-rays 2e6`` draws a cheaper family.

Usage: python bench/bench_lightfield_family.py [--fields 100] [--first-seed 2850] [--workers 2]
       [--max-rays 1e7]
       [--out bench/results/lightfield_family.json]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from compare.parts.light_field.family import (
    TARGET_DEPTH_ERROR_DOF,
    TARGET_RECALL_OF_NAIVE,
    TARGET_SPEED,
    TARGET_SPURIOUS,
    plot_family,
    run_family,
    write_json,
)
from paraxial.lightfield import default_lightfield, naive_curve, search
from paraxial.lightfield.finder import ray_geometry

HERE = Path(__file__).resolve().parent


def speed_ratio(timed_steps: int = 200) -> dict[str, float]:
    """Naive 200-step sweep / finder (best of three) on the embedded 7.5 M-ray field.

    ``timed_steps < 200`` times only that many of the naive sweep's steps (every ray, 200² px,
    equally spaced over its range) and scales to 200: a projection, reported as such."""
    lf, _ = default_lightfield()
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        search(lf, render=False)
        times.append(time.perf_counter() - t0)
    geo = ray_geometry(lf)
    t0 = time.perf_counter()
    naive_curve(lf, geo.d_range, geo.window, n_steps=timed_steps)
    t_naive = (time.perf_counter() - t0) * 200 / timed_steps
    return {"n_rays": len(lf), "finder_seconds": min(times), "naive_seconds": t_naive,
            "ratio": t_naive / min(times), "naive_steps_timed": timed_steps}


def _line(name: str, s: dict) -> str:
    med = s["median_error_naive_dof"]
    return (f"{name:7s} recall {s['recall']:6.1%} ({s['hits']}/{s['n_true']})  spurious "
            f"{s['spurious']} ({s['spurious_rate']:.1%})  noise fields with a detection "
            f"{s['noise_fields_with_detection']}  median |error| "
            f"{'-' if med is None else f'{med:.3f}'} naive DoF  {s['seconds']:.0f} s")


def verdicts(summary: dict, speed: dict | None) -> list[tuple[str, bool, str]]:
    """Each target with its measured value and whether it is met."""
    f = summary["finder"]
    err = summary["finder_error_over_its_dof_max"]
    out = [("recall >= 99 % of naive's detections",
            summary["recall_of_naive"] >= TARGET_RECALL_OF_NAIVE,
            f"{summary['recall_of_naive']:.1%}"),
           ("never below naive on a field", not summary["fields_below_naive"],
            f"fields below: {summary['fields_below_naive']}"),
           ("no spurious picture on pure noise", f["noise_fields_with_detection"] == 0,
            f"{f['noise_fields_with_detection']} noise fields with a detection"),
           ("<= 1 % spurious overall", f["spurious_rate"] <= TARGET_SPURIOUS,
            f"{f['spurious_rate']:.1%}"),
           ("depth error <= 0.25 finest DoF", err is not None and err <= TARGET_DEPTH_ERROR_DOF,
            "-" if err is None else f"max {err:.2f}, p95 "
                                    f"{summary['finder_error_over_its_dof_p95']:.2f}")]
    if speed is not None:
        out.append((">= 15x faster on 7.5 M rays", speed["ratio"] >= TARGET_SPEED,
                    f"{speed['ratio']:.1f}x"))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fields", type=int, default=100)
    ap.add_argument("--first-seed", type=int, default=2850)
    ap.add_argument("--max-rays", type=float, default=1e7)
    ap.add_argument("--workers", type=int, default=1,
                    help="fields run at once, in separate processes (the finder's seconds "
                         "are then measured on a shared machine)")
    ap.add_argument("--no-speed", action="store_true", help="skip the 7.5 M-ray timing")
    ap.add_argument("--no-realism", action="store_true",
                    help="the family as drawn before its realism (stray light, exit pupil, "
                         "vignetting, lenslets): the results recorded before it")
    ap.add_argument("--naive-steps-timed", type=int, default=200,
                    help="time this many of the naive sweep's 200 steps on 7.5 M rays and "
                         "project (the whole sweep takes minutes on a busy machine)")
    ap.add_argument("--cache", type=Path, default=HERE / ".cache")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "lightfield_family.json")
    args = ap.parse_args(argv)
    seeds = range(args.first_seed, args.first_seed + args.fields)
    t0 = time.perf_counter()

    def tick(done: int, total: int) -> None:
        print(f"  field {done}/{total}, {time.perf_counter() - t0:.0f} s", flush=True)

    data = run_family(seeds, cache=args.cache, n_rays_range=(500_000, int(args.max_rays)),
                      progress=tick, workers=args.workers, realism=not args.no_realism)
    speed = None if args.no_speed else speed_ratio(args.naive_steps_timed)
    data["speed"] = speed
    s = data["summary"]
    cal = data["calibration"]
    print(f"{len(data['rows'])} fields (seeds {seeds.start}-{seeds.stop - 1}, 0.5-"
          f"{args.max_rays / 1e6:.1f} M rays); naive threshold {cal['k']:.2f} sigma (noise "
          f"scale {cal['noise_scale']:.2f} on {cal['n_fields']} pure-noise fields, "
          f"{cal['fields_with_detection']} with a detection)")
    print(_line("finder", s["finder"]))
    print(_line("naive", s["naive"]))
    print(f"finder: {s['recall_of_naive']:.1%} of naive's detections; "
          f"{s['group_recall_of_naive']:.1%} counting pictures closer than 2 naive DoF as "
          f"one group (which member of an unresolved pair a sweep lands on is chance)")
    if speed is not None:
        steps = speed["naive_steps_timed"]
        note = f" (projected from {steps} of its 200 steps)" if steps < 200 else ""
        print(f"speed on {speed['n_rays']:,} rays: finder {speed['finder_seconds']:.2f} s, "
              f"naive {speed['naive_seconds']:.1f} s{note}, ratio {speed['ratio']:.1f}x "
              f"(same run, shared machine)")
    checks = verdicts(s, speed)
    data["verdicts"] = [{"target": n, "passed": ok, "value": v} for n, ok, v in checks]
    for name, ok, value in checks:
        print(f"  {'PASS' if ok else 'FAIL'}  {name}: {value}")
    write_json(args.out, data)
    plot_family(data, args.out.with_suffix(".png"))
    print(f"wrote {args.out} and {args.out.with_suffix('.png')}")
    ok = all(ok for _, ok, _ in checks)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    np.seterr(all="warn")
    sys.exit(main())
