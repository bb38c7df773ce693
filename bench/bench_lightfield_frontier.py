"""Benchmark: what the naive sweep's own detections cost (issue 34's trade-off frontier).

Issue 34 asks a finder to make 99 % of the naive 200-step 200² px sweep's detections at 5-15×
its speed. This bench measures how much of that set survives when the sweep itself is made
cheaper, and where the model finder's variants sit, on the same family fields (with their
realism):

* the naive sweep with 100 steps (its depth sampling halved), with a random half of the rays
  (its shot noise up by √2; ``numpy`` Generator seeded by the field's seed), at 100² px
  (its pixels halved) and at 64² px (the model finder's), each at its own Bonferroni
  threshold at the calibrated noise scale;
* the model finder at its defaults, with ``weight_nodes=2``, and with 24 and 32 angle bins
  (both with ``weight_nodes=2``).

Each variant's detections are judged against the truth as the other benches judge
(``compare.parts.light_field.family.judge``, the reference sweep's pairing radius); "recall
of naive" counts the reference sweep's hits the variant also makes. Speed is the reference
sweep's seconds (from the bench's cache: its own first run of the seed) over the variant's.

Usage: python bench/bench_lightfield_frontier.py [--first-seed 4210] [--fields 100]
       [--variants naive_steps100,model] [--out FILE] [--add-to FILE]
       python bench/bench_lightfield_frontier.py --plot FILE.json [FILE.json ...]
(the figure ``bench/results/lightfield_frontier.png``, Part 4's third, and the summary over
all the files' rows, with today's finder on the same seeds from the model bench's files).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from compare.parts.light_field import family
from compare.parts.light_field.bench_report import frontier_figure
from compare.parts.light_field.bench_results import frontier_summary, hits_of_naive
from paraxial.bundle import RayBundle
from paraxial.lightfield import draw_spec, make_field
from paraxial.lightfield.finder import ray_geometry
from paraxial.lightfield.finder.plan import RayGeometry
from paraxial.lightfield.io import LightField
from paraxial.lightfield.model import find_pictures_model
from paraxial.lightfield.model.decompose import threshold
from paraxial.lightfield.naive import NAIVE_PIXELS, NAIVE_STEPS, naive_detect

HERE = Path(__file__).resolve().parent

#: name: (kind, options). Naive options: n_steps, n_pixels, keep (the share of rays kept).
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "naive_steps100": ("naive", {"n_steps": 100}),
    "naive_half_rays": ("naive", {"keep": 0.5}),
    "naive_px100": ("naive", {"n_pixels": 100}),
    "naive_px64": ("naive", {"n_pixels": 64}),
    "model": ("model", {}),
    "model_nodes2": ("model", {"weight_nodes": 2}),
    "model_24_nodes2": ("model", {"n_angles": 24, "weight_nodes": 2}),
    "model_32_nodes2": ("model", {"n_angles": 32, "weight_nodes": 2}),
}


def _kept(lf: LightField, keep: float, seed: int) -> LightField:
    """A random share ``keep`` of ``lf``'s rays (seeded by the field's seed)."""
    r = lf.rays
    mask = np.random.default_rng(seed).random(len(r)) < keep
    return LightField(RayBundle(r.x[mask], r.y[mask], r.theta_x[mask], r.theta_y[mask]))


def _naive_variant(lf: LightField, geo: RayGeometry, seed: int, cal: dict[str, Any],
                   n_steps: int = NAIVE_STEPS, n_pixels: int = NAIVE_PIXELS, keep: float = 1.0
                   ) -> tuple[list[float], float]:
    """One cheaper sweep over ``geo``'s range and window (the reference's): its detections
    (m) at its own threshold, and its seconds."""
    sub = _kept(lf, keep, seed) if keep < 1.0 else lf
    t0 = time.perf_counter()
    curve = family.reference_naive_curve(sub, geo.d_range, geo.window, n_steps=n_steps,
                                         n_pixels=n_pixels)
    secs = time.perf_counter() - t0
    k = threshold(cal["alpha"], n_steps, max(cal["noise_scale"], 1.0))
    return [p.distance for p in naive_detect(curve, k)], secs


def run_field(seed: int, cache: Path, cal: dict[str, Any], names: list[str]
              ) -> dict[str, Any]:
    """The reference sweep (cached) and each variant in ``names`` on family member
    ``seed``: one JSON-ready row."""
    field = make_field(draw_spec(seed))
    curve, t_naive = family.cached_naive(field, cache)
    truth = [t.distance for t in field.truth]
    reach = max(curve.depth_of_field, float(curve.distance[1] - curve.distance[0]))
    naive_d = [p.distance for p in naive_detect(curve, cal["k"])]
    row: dict[str, Any] = {"seed": seed, "n_rays": field.spec.n_rays, "truth": truth,
                           "naive": {**family.judge(truth, naive_d, reach), "seconds": t_naive}}
    geo: RayGeometry | None = None          # the reference's range and window, found once
    for name in names:
        kind, options = VARIANTS[name]
        if kind == "naive":
            geo = geo or ray_geometry(field.lightfield)
            found, secs = _naive_variant(field.lightfield, geo, seed, cal, **options)
        else:
            t0 = time.perf_counter()
            res = find_pictures_model(field.lightfield, **options)
            found, secs = [la.distance for la in res.layers], time.perf_counter() - t0
        row[name] = {**family.judge(truth, found, reach), "seconds": secs}
    return row


def _print(summary: dict[str, Any], names: list[str]) -> None:
    for name in names:
        s = summary[name]
        print(f"{name}: recall of naive {100 * s['recall_of_naive']:.1f} % of "
              f"{summary['naive_hits']}, spurious {s['spurious']} "
              f"({100 * s['spurious_rate']:.1f} %), speed median {s['speed_median']:.1f}x "
              f"(worst {s['speed_worst']:.2f}x); " + ", ".join(
                  f"{r['meeting']} of {r['fields']} at {r['target']:g}x" for r in s["ranges"]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first-seed", type=int, default=4210)
    ap.add_argument("--fields", type=int, default=100)
    ap.add_argument("--variants", default=",".join(VARIANTS),
                    help=f"comma-separated, of {', '.join(VARIANTS)}")
    ap.add_argument("--cache", type=Path, default=HERE / ".cache")
    ap.add_argument("--out", type=Path, default=None,
                    help="default bench/results/lightfield_frontier_FIRST-SEED.json")
    ap.add_argument("--plot", type=Path, nargs="+", default=None,
                    help="only draw the figure from these result files")
    ap.add_argument("--add-to", type=Path, default=None,
                    help="run --variants on the seeds of this result file and add them to "
                         "its rows (written to --out, default the file itself)")
    args = ap.parse_args(argv)
    if args.plot:
        fig, met = frontier_figure(HERE / "results", args.plot)
        if met["frontier"] is not None:
            _print(met["frontier"], [n for n in met["frontier"] if n in VARIANTS or n == "today"])
        print(f"wrote {HERE / 'results' / fig.path}")
        return 0
    names = [v.strip() for v in args.variants.split(",") if v.strip()]
    unknown = [v for v in names if v not in VARIANTS]
    if unknown:
        ap.error(f"--variants: unknown {', '.join(unknown)} (of {', '.join(VARIANTS)})")
    if args.fields < 1:
        ap.error(f"--fields must be >= 1, got {args.fields}")
    base: dict[str, Any] | None = None
    if args.add_to is not None:
        base = json.loads(args.add_to.read_text())
        args.first_seed, args.fields = int(base["first_seed"]), int(base["fields"])
        names = [n for n in names if n not in base["variants"]]
        if not names:
            ap.error(f"--add-to: {args.add_to} already holds every variant asked")
    if args.out is None:
        args.out = (args.add_to if args.add_to is not None else
                    HERE / "results" / f"lightfield_frontier_{args.first_seed}.json")
    cal = family.calibrate(args.cache)
    rows = []
    for i, s in enumerate(range(args.first_seed, args.first_seed + args.fields)):
        rows.append(run_field(s, args.cache, cal, names))
        if base is not None:             # the same field and reference, more variants
            old = base["rows"][i]
            if old["seed"] != s or old["naive"]["hit"] != rows[-1]["naive"]["hit"]:
                raise SystemExit(f"--add-to: seed {s}'s reference differs from the file's "
                                 f"(a changed family or cache); rerun the whole set")
            rows[-1] = old | {n: rows[-1][n] for n in names}
        r = rows[-1]
        print(f"  seed {s}: {r['n_rays'] / 1e6:.1f} M rays; naive hits "
              f"{sum(r['naive']['hit'])}; "
              + ", ".join(f"{n} {hits_of_naive(r, n)}" for n in names), flush=True)
    variants = {**(base["variants"] if base is not None else {}),
                **{n: {"kind": VARIANTS[n][0], "options": VARIANTS[n][1]} for n in names}}
    summary = frontier_summary(rows, list(variants))
    _print(summary, list(variants))
    family.write_json(args.out, {"first_seed": args.first_seed, "fields": args.fields,
                                 "calibration": cal, "variants": variants,
                                 "summary": summary, "rows": rows})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
