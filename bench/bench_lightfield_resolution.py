"""Benchmark: how close two pictures can lie in depth and still both be found.

Two concentric pictures (same centre, same width: they overlap everywhere, the hardest
layout), two different scikit-image pictures, one cone (half-angle and angle law shared),
at separations of :data:`SEPARATIONS` finest depths of field (the family's,
:func:`paraxial.lightfield.family.finest_depth_of_field`, 200² px) and with the fainter
picture holding :data:`SHARES` of the rays (the near or the far one, drawn). Each case
``k`` draws the pictures, width, cone, ray count (1-3 M, log-uniform) and the nearer depth
(signed, 1 mm-0.5 m, log-uniform) once, from seed ``[FIRST_SEED, k]``, and uses them in every
(separation, share) cell: the cells differ only in what they vary. The fields are built from
an explicit :func:`paraxial.lightfield.family.field_spec` by
:func:`paraxial.lightfield.family.make_field`.

For the naive 200-step 200² px sweep, today's finder (:func:`paraxial.lightfield.search`) and
the model finder (:func:`paraxial.lightfield.find_pictures_model`): whether both pictures are
found (each matched to the truth within the pairing radius, as the other benches judge,
:func:`compare.parts.light_field.family.judge`) and the spurious count; the summary gives the
resolved fraction per cell and the resolution limit (the smallest separation from which every
larger one up to 6 is resolved in >= 90 % of cases,
:func:`compare.parts.light_field.bench_results.resolution_limit`), over all cases and over
those the finder resolves at the far reference :data:`FAR`. Naive curves are cached in
``bench/.cache`` (108 fields: 11 min on 2 shared cores the first time, 4 min with the cache).

Usage: python bench/bench_lightfield_resolution.py [--cases 4]
       [--out bench/results/lightfield_resolution.json]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from compare.parts.light_field.bench_results import FINDERS, summarise_resolution
from compare.parts.light_field.family import cached_naive, calibrate, judge, write_json
from paraxial.lightfield import field_spec, find_pictures_model, make_field, search
from paraxial.lightfield.family import (
    HALF_ANGLE,
    LAWS,
    NEAREST_DEPTH,
    PICTURES,
    WIDTH,
    FieldSpec,
    finest_depth_of_field,
)
from paraxial.lightfield.naive import naive_detect

HERE = Path(__file__).resolve().parent
#: Separations of the two pictures (finest depths of field); 4.5 and 6 reach past the model
#: finder's own depth of field (64 px over the window: about 3 finest ones,
#: docs/lightfield_model.md); 12 is a far reference: how often a finder finds both when they
#: hardly interact (a picture it misses even alone caps the fraction at every separation).
SEPARATIONS: tuple[float, ...] = (0.75, 1.0, 1.25, 1.5, 2.0, 3.0, 4.5, 6.0, 12.0)
FAR = 12.0
#: Share of the rays the fainter picture holds.
SHARES: tuple[float, ...] = (0.5, 0.25, 0.1)
#: Range of total rays (log-uniform).
N_RAYS = (1_000_000, 3_000_000)
#: Seeds: case k draws from [FIRST_SEED, k]; its field at share i, separation j has seed
#: FIRST_SEED + 100 k + 10 i + j (disjoint from the other benches' seeds,
#: bench/bench_lightfield_model.py).
FIRST_SEED = 60_000


def _log_uniform(gen: np.random.Generator, lo: float, hi: float) -> float:
    return float(np.exp(gen.uniform(np.log(lo), np.log(hi))))


def case_specs(k: int) -> list[FieldSpec]:
    """The specs of case ``k`` in every cell, shares outer, separations inner."""
    gen = np.random.default_rng([FIRST_SEED, k])
    pics = tuple(str(p) for p in gen.choice(PICTURES, 2, replace=False))
    angle = _log_uniform(gen, *HALF_ANGLE)
    law = str(gen.choice(LAWS))
    width = _log_uniform(gen, *WIDTH)
    n_rays = int(_log_uniform(gen, *N_RAYS))
    dof = finest_depth_of_field(width, (angle, angle), (law, law))
    room = NEAREST_DEPTH[1] - max(SEPARATIONS) * dof   # both depths within NEAREST_DEPTH[1]
    nearest = _log_uniform(gen, NEAREST_DEPTH[0], max(NEAREST_DEPTH[0], room))
    sign = 1.0 if gen.random() < 0.5 else -1.0
    faint_near = bool(gen.random() < 0.5)
    specs = []
    for i, share in enumerate(SHARES):
        for j, sep in enumerate(SEPARATIONS):
            shares = (share, 1 - share) if faint_near else (1 - share, share)
            specs.append(field_spec(
                FIRST_SEED + 100 * k + 10 * i + j, n_rays, pics,
                (sign * nearest, sign * (nearest + sep * dof)), widths=(width, width),
                half_angles=(angle, angle), laws=(law, law), shares=shares))
    return specs


def _timed(f: Any) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t0


def run_case(spec: FieldSpec, case: int, sep: float, share: float, cache: Path,
             k_naive: float) -> dict[str, Any]:
    """The three finders on one field of case ``case``: a JSON-ready row."""
    field = make_field(spec)
    curve, t_naive = cached_naive(field, cache)
    naive_d = [p.distance for p in naive_detect(curve, k_naive)]
    res, t_today = _timed(lambda: search(field.lightfield, render=False))
    mod, t_model = _timed(lambda: find_pictures_model(field.lightfield))
    truth = [t.distance for t in field.truth]
    reach = max(curve.depth_of_field, float(curve.distance[1] - curve.distance[0]))
    row: dict[str, Any] = {"seed": spec.seed, "case": case, "separation_dof": sep,
                           "share": share,
                           "n_rays": spec.n_rays, "truth": truth, "spec": spec.to_dict(),
                           "finest_dof": spec.finest_dof, "naive_dof": curve.depth_of_field}
    for name, found, secs in (("naive", naive_d, t_naive),
                              ("today", [f.distance for f in res.found], t_today),
                              ("model", [la.distance for la in mod.layers], t_model)):
        row[name] = {**judge(truth, found, reach), "found": found, "seconds": secs}
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=4, help="cases (seeds) per cell")
    ap.add_argument("--cache", type=Path, default=HERE / ".cache")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "lightfield_resolution.json")
    args = ap.parse_args(argv)
    if args.cases < 1:
        ap.error(f"--cases must be >= 1, got {args.cases}")
    t0 = time.perf_counter()
    cal = calibrate(args.cache)
    cells = [(sep, share) for share in SHARES for sep in SEPARATIONS]
    rows = []
    for k in range(args.cases):
        for spec, (sep, share) in zip(case_specs(k), cells, strict=True):
            r = run_case(spec, k, sep, share, args.cache, cal["k"])
            rows.append(r)
            print(f"  case {k} sep {sep:g} share {share:g}: {r['n_rays'] / 1e6:.1f} M rays; "
                  + "; ".join(f"{w} {sum(r[w]['hit'])}+{r[w]['spurious']}" for w in FINDERS)
                  + f"  ({time.perf_counter() - t0:.0f} s)", flush=True)
    summary = summarise_resolution(rows, SEPARATIONS, SHARES, far=FAR)
    data = {"calibration": cal, "layout": "concentric", "separations_dof": list(SEPARATIONS),
            "shares": list(SHARES), "cases_per_cell": args.cases, "n_rays_range": list(N_RAYS),
            "first_seed": FIRST_SEED, "seconds": time.perf_counter() - t0, "rows": rows,
            "summary": summary}
    for who in FINDERS:
        d = summary[who]
        lim = ", ".join(f"share {s:g}: {'-' if v is None else f'{v:g}'} (given far "
                        f"{'-' if g is None else f'{g:g}'}, {n} cases)"
                        for s, v, g, n in zip(SHARES, d["limit_dof"], d["limit_given_far_dof"],
                                              d["cases_given_far"], strict=True))
        print(f"{who}: limit (finest DoF) {lim}; spurious {d['spurious_total']}")
    write_json(args.out, data)
    print(f"wrote {args.out} ({data['seconds']:.0f} s)")
    return 0


if __name__ == "__main__":
    np.seterr(all="warn")
    sys.exit(main())
