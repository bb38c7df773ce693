"""Benchmark: paraxial.rays.rays2img against np.histogram2d on the same 7.5 M rays.

Both bin the same float32 rays (a blurred, partly off-sensor spread, like a defocused scene)
onto the same 256² grid, once counting rays (grey) and once summing three colour weights.
Prints the best-of-``--repeat`` times and the ratios; checks the two give the same image up to
rays within float32 rounding of a pixel edge (rays2img indexes float32 rays in float32,
histogram2d in float64: a few rays in 10⁵ move to the neighbouring pixel; the totals agree
exactly); exits 1 if the colour ratio is below 8 or more than 1e-4 of the rays differ.

Usage: python bench/bench_rays2img.py [--rays 7500000] [--pixels 256] [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from _timing import best_of

from paraxial.rays import rays2img

TARGET_RATIO = 8.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rays", type=int, default=7_500_000)
    ap.add_argument("--pixels", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    n, w, npx = args.rays, 0.025, args.pixels
    x = (rng.normal(0.0, 0.3, n) * w).astype(np.float32)
    y = (rng.normal(0.0, 0.3, n) * w).astype(np.float32)
    color = rng.random((3, n), dtype=np.float32)
    color /= color.sum(axis=0)
    edges = np.linspace(-w / 2, w / 2, npx + 1)

    def hist(weights):
        h, _, _ = np.histogram2d(y, x, bins=[edges, edges], weights=weights)
        return h[::-1]                                  # row 0 = +y

    t_hg, hg = best_of(lambda: hist(None), args.repeat)
    t_fg, fg = best_of(lambda: rays2img(x, y, None, w, npx)[0], args.repeat)
    t_hc, hc = best_of(lambda: np.stack([hist(color[c]) for c in range(3)], axis=-1),
                     max(1, args.repeat - 1))
    t_fc, fc = best_of(lambda: rays2img(x, y, color, w, npx)[0], args.repeat)
    on = float(hg.sum())
    moved_grey = float(np.abs(hg - fg[..., 0]).sum()) / 2 / on
    moved_colour = float(np.abs(hc - fc).sum()) / 2 / on
    same_grey = bool(fg[..., 0].sum() == on and moved_grey < 1e-4)
    same_colour = bool(abs(fc.sum() / hc.sum() - 1) < 1e-6 and moved_colour < 1e-4)
    r_grey, r_col = t_hg / t_fg, t_hc / t_fc
    print(f"rays: {n:,}  pixels: {npx}²  on grid: {int(fg[..., 0].sum()):,}")
    print(f"grey   histogram2d {t_hg:7.3f} s   rays2img {t_fg:7.3f} s   ratio {r_grey:6.1f}x"
          f"   rays in other pixel: {moved_grey:.1e}")
    print(f"colour histogram2d {t_hc:7.3f} s   rays2img {t_fc:7.3f} s   ratio {r_col:6.1f}x"
          f"   weight in other pixel: {moved_colour:.1e}")
    print(f"rays2img throughput: {n / t_fc / 1e6:.1f} M rays/s (colour)")
    ok = r_col >= TARGET_RATIO and same_grey and same_colour
    print("PASS" if ok else f"FAIL (target colour ratio >= {TARGET_RATIO:g}x, images equal)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
