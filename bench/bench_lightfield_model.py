"""Benchmark: the model finder against the naive sweep and today's finder.

On (a) the embedded 7.5 M-ray light field and (b) family members
(``paraxial.lightfield.family``, with its realism) on fresh seeds, and (c) pure-noise family
fields (``draw_spec(seed, n_pictures=0)``; tuning 20000-20019 measure the noise scale, fresh
ones from ``--check-noise``). Seeds used: 3150-3209 by the first stage (slices of 20,
``bench/results/stage1/``), 3210-3409 by the second (two sets of 100,
``bench/results/lightfield_model_3210.json``, ``_3310.json``; then the far planes' constants
were chosen on them), 3410-3609 (``_3410.json``, ``_3510.json``, with ``--max-planes 4``;
then the tests of docs/lightfield_model_trials.md were tried on them), 3610-3809 by the
code before its histogram's float32 band (``_3610.json``, ``_3710.json``,
``OPENBLAS_NUM_THREADS=1``), 3810-4009 by the code as it stands, with ``--n-angles 32``
(``_3810.json``, ``_3910.json``), 4010-4209 with ``--n-angles 32 --weight-nodes 2``
(``_4010.json``, ``_4110.json``, no embedded field), 4210-4409 by the code as it stands
(``_4210.json``, ``_4310.json``, Part 4's speed figure; then the variants of
``bench/bench_lightfield_frontier.py`` ran on them); noise 22000-22279. Next fresh: 4410 and
22280. See ``bench/bench_lightfield_family.py`` for the family bench's seeds.
For each: recall of naive's detections, spurious pictures, noise fields with a detection,
depth error over the finest depth of field (the naive sweep's, 200² px), seconds and passes
over the rays. The naive curves are cached in ``bench/.cache`` (100 fields: ~25 min on 2
shared cores, ~12 with the cache).

Usage: python bench/bench_lightfield_model.py [--first-seed 4410] [--fields 100]
       [--noise-fields 20] [--check-noise 22280] [--no-realism] [--max-planes 4]
       [--n-angles 32] [--weight-nodes 2] [--out FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from compare.parts.light_field.bench_results import hits_of_naive
from compare.parts.light_field.family import (
    cached_naive,
    calibrate,
    judge,
    reference_naive_curve,
    write_json,
)
from paraxial.lightfield import default_lightfield, draw_spec, make_field, search
from paraxial.lightfield.finder import ray_geometry
from paraxial.lightfield.model import find_pictures_model
from paraxial.lightfield.naive import naive_detect
from paraxial.lightfield.truth import match_depths, pairing_radius

HERE = Path(__file__).resolve().parent
#: Noise seeds: tuning (the family's tuning noise set) and a fresh check block.
TUNING_NOISE = 20_000
CHECK_NOISE = 22_280


def _timed(f: Any) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t0


#: The model finder's optional variants beside its defaults: far planes, and the options
#: (angle bins, position nodes) given on the command line (named "angles" in the files 3810
#: and 3910, written when the options held angle bins only).
VARIANTS = ("planes", "options")


def _variants(max_planes: int, n_angles: int, weight_nodes: int = 0
              ) -> list[tuple[str, dict[str, int]]]:
    """``("planes", {max_planes})`` when ``max_planes`` > 1, and ``("options", {n_angles,
    weight_nodes})`` with those of the two given (> 0)."""
    options = {k: v for k, v in (("n_angles", n_angles), ("weight_nodes", weight_nodes))
               if v > 0}
    return ([("planes", {"max_planes": max_planes})] if max_planes > 1 else []) + \
        ([("options", options)] if options else [])


def run_field(seed: int, cache: Path, k_naive: float, realism: bool = True,
              max_planes: int = 0, n_angles: int = 0, weight_nodes: int = 0
              ) -> dict[str, Any]:
    """The three finders on family member ``seed`` (``realism``: :func:`draw_spec`'s), and
    the model finder's variants (:func:`_variants`): one JSON-ready row."""
    field = make_field(draw_spec(seed, realism=realism))
    curve, t_naive = cached_naive(field, cache)
    naive_d = [p.distance for p in naive_detect(curve, k_naive)]
    res, t_today = _timed(lambda: search(field.lightfield, render=False))
    mod, t_model = _timed(lambda: find_pictures_model(field.lightfield))
    runs = [("naive", naive_d, t_naive), ("today", [f.distance for f in res.found], t_today),
            ("model", [la.distance for la in mod.layers], t_model)]
    found_by = {}
    for name, options in _variants(max_planes, n_angles, weight_nodes):
        found_by[name], t_var = _timed(lambda o=options: find_pictures_model(field.lightfield,
                                                                            **o))
        runs.append((name, [la.distance for la in found_by[name].layers], t_var))
    truth = [t.distance for t in field.truth]
    reach = max(curve.depth_of_field, float(curve.distance[1] - curve.distance[0]))
    row: dict[str, Any] = {"seed": seed, "n_rays": field.spec.n_rays, "truth": truth,
                           "n_pictures": len(truth), "naive_dof": curve.depth_of_field,
                           "shares": [t.n_rays / field.spec.n_rays for t in field.truth]}
    for name, found, secs in runs:
        row[name] = {**judge(truth, found, reach), "found": found, "seconds": secs}
    if "planes" in found_by:
        row["planes"]["references"] = list(found_by["planes"].decomposition.references)
    row["model"]["uncertainty"] = [la.uncertainty for la in mod.layers]
    row["model"]["passes"] = mod.passes
    row["model"]["covered"] = [abs(e) <= 2 * mod.layers[i].uncertainty for i, _, e in
                               match_depths(row["model"]["found"], truth,
                                            pairing_radius(truth, reach))]
    return row


def noise_run(seeds: range, max_planes: int = 0, n_angles: int = 0, weight_nodes: int = 0
              ) -> dict[str, Any]:
    """The model finder on pure-noise family fields: detections and the first test's z (and
    the detections of its variants, :func:`_variants`)."""
    out = []
    for s in seeds:
        lf = make_field(draw_spec(s, n_pictures=0)).lightfield
        r = find_pictures_model(lf, full_curve=True)
        d = r.decomposition
        z = np.max(d.first_score / d.first_noise)
        var = {f"detections_{name}": len(find_pictures_model(lf, **o).layers)
               for name, o in _variants(max_planes, n_angles, weight_nodes)}
        out.append({"seed": s, "n_rays": len(lf), "detections": len(r.layers), **var,
                    "max_z": float(z), "threshold": d.threshold,
                    "z_mad": float(1.4826 * np.median(np.abs(d.first_score / d.first_noise
                                                             - np.median(d.first_score /
                                                                         d.first_noise))))})
    return {"seeds": [seeds.start, seeds.stop - 1], "fields": out,
            "fields_with_detection": sum(f["detections"] > 0 for f in out),
            **{f"fields_with_detection_{name}": sum(bool(f[f"detections_{name}"])
                                                    for f in out)
               for name, _ in _variants(max_planes, n_angles, weight_nodes)},
            "median_z_spread": float(np.median([f["z_mad"] for f in out]))}


def embedded() -> dict[str, Any]:
    """Seconds of the three finders on the embedded field (best of 3 for the two finders)."""
    lf, truth = default_lightfield()
    geo = ray_geometry(lf)
    t_today = min(_timed(lambda: search(lf, render=False))[1] for _ in range(3))
    runs = [_timed(lambda: find_pictures_model(lf)) for _ in range(3)]
    mod = runs[0][0]
    t_model = min(t for _, t in runs)
    _, t_naive = _timed(lambda: reference_naive_curve(lf, geo.d_range, geo.window))
    tr = sorted(t.distance for t in truth)
    return {"n_rays": len(lf), "truth": tr, "model_found": [la.distance for la in mod.layers],
            "model_uncertainty": [la.uncertainty for la in mod.layers],
            "model_seconds": t_model, "today_seconds": t_today, "naive_seconds": t_naive,
            "model_ratio": t_naive / t_model, "today_ratio": t_naive / t_today,
            "passes": mod.passes}


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per finder: recall of naive's detections, spurious, depth error, speed."""
    out: dict[str, Any] = {}
    n_naive = sum(sum(r["naive"]["hit"]) for r in rows)
    for who in [w for w in ("today", "model", *VARIANTS) if w in rows[0]]:
        both = sum(hits_of_naive(r, who) for r in rows)
        found = sum(len(r[who]["found"]) for r in rows)
        spur = sum(r[who]["spurious"] for r in rows)
        errs = [e / r["naive_dof"] for r in rows for e in r[who]["error"] if np.isfinite(e)]
        ratio = [r["naive"]["seconds"] / r[who]["seconds"] for r in rows]
        big = [q for q, r in zip(ratio, rows, strict=True) if r["n_rays"] >= 5e6]
        mid = [q for q, r in zip(ratio, rows, strict=True) if 1e6 <= r["n_rays"] < 5e6]
        out[who] = {
            "recall_of_naive": both / max(n_naive, 1),
            "recall_of_truth": sum(sum(r[who]["hit"]) for r in rows)
            / max(sum(r["n_pictures"] for r in rows), 1),
            "fields_below_naive": [r["seed"] for r in rows
                                   if sum(r[who]["hit"]) < sum(r["naive"]["hit"])],
            "spurious": spur, "spurious_rate": spur / max(found, 1),
            "error_naive_dof_max": max(errs) if errs else None,
            "error_naive_dof_p95": float(np.percentile(errs, 95)) if errs else None,
            "error_naive_dof_median": float(np.median(errs)) if errs else None,
            "seconds": sum(r[who]["seconds"] for r in rows),
            "speed_ratio_median": float(np.median(ratio)), "speed_ratio_worst": min(ratio),
            "speed_ratio_worst_5M_up": min(big) if big else None,
            "speed_ratio_worst_1_5M": min(mid) if mid else None}
    cov = [c for r in rows for c in r["model"]["covered"]]
    out["model"]["within_2_sigma"] = float(np.mean(cov)) if cov else None
    out["model"]["passes"] = sorted({r["model"]["passes"] for r in rows})
    out["naive"] = {"hits": n_naive, "spurious": sum(r["naive"]["spurious"] for r in rows),
                    "seconds": sum(r["naive"]["seconds"] for r in rows)}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first-seed", type=int, default=4410)
    ap.add_argument("--fields", type=int, default=100)
    ap.add_argument("--noise-fields", type=int, default=20)
    ap.add_argument("--check-noise", type=int, default=CHECK_NOISE,
                    help="first seed of the fresh pure-noise fields")
    ap.add_argument("--no-embedded", action="store_true")
    ap.add_argument("--no-realism", action="store_true",
                    help="the family as drawn before its realism (the results recorded "
                         "before it)")
    ap.add_argument("--max-planes", type=int, default=0,
                    help="also run the model finder with far planes (max_planes=N > 1), "
                         "as 'planes'")
    ap.add_argument("--n-angles", type=int, default=0,
                    help="also run the model finder with n_angles=N angle bins per axis, "
                         "as 'options' (with --weight-nodes if given)")
    ap.add_argument("--weight-nodes", type=int, default=0,
                    help="also run the model finder with weight_nodes=N position nodes, "
                         "as 'options' (with --n-angles if given)")
    ap.add_argument("--cache", type=Path, default=HERE / ".cache")
    ap.add_argument("--out", type=Path, default=None,
                    help="default bench/results/lightfield_model_FIRST-SEED.json")
    args = ap.parse_args(argv)
    if args.out is None:
        args.out = HERE / "results" / f"lightfield_model_{args.first_seed}.json"
    t0 = time.perf_counter()
    cal = calibrate(args.cache)
    data: dict[str, Any] = {"calibration": cal}
    data["noise_tuning"] = noise_run(range(TUNING_NOISE, TUNING_NOISE + args.noise_fields),
                                     args.max_planes, args.n_angles, args.weight_nodes)
    data["noise_check"] = noise_run(range(args.check_noise,
                                          args.check_noise + args.noise_fields),
                                    args.max_planes, args.n_angles, args.weight_nodes)
    print(f"noise fields with a model detection: tuning "
          f"{data['noise_tuning']['fields_with_detection']}/{args.noise_fields}, check "
          f"{data['noise_check']['fields_with_detection']}/{args.noise_fields} "
          f"(z spread {data['noise_tuning']['median_z_spread']:.2f})", flush=True)
    rows = []
    for s in range(args.first_seed, args.first_seed + args.fields):
        rows.append(run_field(s, args.cache, cal["k"], realism=not args.no_realism,
                              max_planes=args.max_planes, n_angles=args.n_angles,
                              weight_nodes=args.weight_nodes))
        r = rows[-1]
        print(f"  seed {s}: {r['n_rays'] / 1e6:.1f} M rays, {r['n_pictures']} pictures; hits "
              f"naive {sum(r['naive']['hit'])} today {sum(r['today']['hit'])} model "
              f"{sum(r['model']['hit'])}; spurious model {r['model']['spurious']}; seconds "
              f"{r['naive']['seconds']:.1f} / {r['today']['seconds']:.2f} / "
              f"{r['model']['seconds']:.2f}  ({time.perf_counter() - t0:.0f} s)", flush=True)
    data["seeds"] = [args.first_seed, args.first_seed + args.fields - 1]
    data["realism"] = not args.no_realism
    data["rows"] = rows
    data["summary"] = summarise(rows)
    write_json(args.out, data)                  # the family's rows are kept whatever follows
    if not args.no_embedded:
        data["embedded"] = embedded()
        e = data["embedded"]
        print(f"embedded: model {e['model_seconds']:.2f} s, today {e['today_seconds']:.2f} s, "
              f"naive {e['naive_seconds']:.1f} s: {e['model_ratio']:.1f}x / "
              f"{e['today_ratio']:.1f}x", flush=True)
    for who in [w for w in ("today", "model", *VARIANTS) if w in data["summary"]]:
        s = data["summary"][who]
        print(f"{who}: recall of naive {s['recall_of_naive']:.1%}, of truth "
              f"{s['recall_of_truth']:.1%}; below naive {s['fields_below_naive']}; spurious "
              f"{s['spurious']} ({s['spurious_rate']:.1%}); error/DoF max "
              f"{s['error_naive_dof_max']}, p95 {s['error_naive_dof_p95']}; speed median "
              f"{s['speed_ratio_median']:.1f}x worst {s['speed_ratio_worst']:.1f}x")
    write_json(args.out, data)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    np.seterr(all="warn")
    sys.exit(main())
