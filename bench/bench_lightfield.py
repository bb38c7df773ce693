"""Benchmark: coarse-to-fine light-field search vs a naive full-resolution sweep.

Both run on the embedded 7.5 M-ray light field (four pictures ~3 mm apart, known depths) in
the same process. The naive sweep refocuses every ray at 200 equal steps over the same range
the search derives, at 200² px, scoring each with the same noise-corrected Laplacian energy;
its depth estimate for each picture is the best sampled local maximum near the truth. The
search is timed from the light field in memory (no file loading), including the plan, as the
best of three runs; the colour renders of the found pictures are timed separately.

Prints the speed ratio and the depth errors of both; exits 1 if the ratio is below 15 or the
search's worst depth error exceeds the naive sweep's.

Usage: python bench/bench_lightfield.py [--rays N] [--steps 200] [--pixels 200]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from scipy.signal import find_peaks

from paraxial.lightfield import default_lightfield, naive_sweep, search

TARGET_RATIO = 15.0


def _nearest_peaks(d: np.ndarray, score: np.ndarray, truth: list[float]) -> list[float]:
    """For each true depth, the sampled local maximum closest to it (NaN if none within 3 mm)."""
    peaks, _ = find_peaks(score)
    out = []
    for t in truth:
        if peaks.size == 0:
            out.append(float("nan"))
            continue
        j = peaks[np.argmin(np.abs(d[peaks] - t))]
        out.append(float(d[j]) if abs(d[j] - t) < 3e-3 else float("nan"))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rays", type=int, default=7_500_000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--pixels", type=int, default=200)
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    lf, truth = default_lightfield(args.rays)
    print(f"light field: {len(lf):,} rays, {len(truth)} pictures, generated in "
          f"{time.perf_counter() - t0:.1f} s")
    true_d = [t.distance for t in truth]

    times = []
    for _ in range(3):                     # best of three: a ~1 s run is exposed to other
        t0 = time.perf_counter()           # processes more than the 200-step sweep is
        res = search(lf, render=False)
        times.append(time.perf_counter() - t0)
    t_search = min(times)
    t0 = time.perf_counter()
    res_r = search(lf, render=True)
    t_with_render = time.perf_counter() - t0
    found = [f.distance for f in res.found]

    plan = res.plan
    t0 = time.perf_counter()
    curve = naive_sweep(lf, plan.d_range, plan.window, n_steps=args.steps, n_pixels=args.pixels)
    t_naive = time.perf_counter() - t0
    naive_d = _nearest_peaks(curve.distance, curve.score, true_d)

    def errs(est: list[float]) -> list[float]:
        return [min((abs(e - t) for e in est), default=float("nan")) for t in true_d]

    err_s = errs(found)
    err_n = [abs(a - t) if np.isfinite(a) else float("nan") for a, t in zip(naive_d, true_d,
                                                                            strict=True)]
    ratio = t_naive / t_search
    dof = res.found[0].depth_of_field if res.found else float("nan")
    print(f"range searched: {plan.d_range[0] * 1e3:.1f} .. {plan.d_range[1] * 1e3:.1f} mm; "
          f"window {plan.window.width * 1e3:.2f} mm")
    print(f"search: {t_search:.2f} s ({res.n_refocus} refocus passes; "
          f"{t_with_render:.2f} s with colour renders), found {len(found)} of {len(true_d)}")
    print(f"naive:  {t_naive:.2f} s ({args.steps} steps at {args.pixels}² px, step "
          f"{(curve.distance[1] - curve.distance[0]) * 1e3:.3f} mm, DoF "
          f"{curve.depth_of_field * 1e3:.3f} mm)")
    print(f"speed ratio naive/search: {ratio:.1f}x (target >= {TARGET_RATIO:.0f}x); "
          f"including renders: {t_naive / t_with_render:.1f}x")
    print("depth errors (mm)   truth     search    naive")
    for t, es, en in zip(true_d, err_s, err_n, strict=True):
        print(f"                 {t * 1e3:8.3f}  {es * 1e3:8.3f}  {en * 1e3:8.3f}")
    worst_s = max(err_s) if len(found) == len(true_d) else float("inf")
    worst_n = np.nanmax(err_n) if np.any(np.isfinite(err_n)) else float("inf")
    print(f"worst |error|: search {worst_s * 1e3:.3f} mm (DoF of its final level "
          f"{dof * 1e3:.3f} mm), naive {worst_n * 1e3:.3f} mm; naive missed "
          f"{int(np.sum(~np.isfinite(err_n)))}")
    ok = ratio >= TARGET_RATIO and worst_s <= worst_n and len(res_r.found) == len(true_d)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
