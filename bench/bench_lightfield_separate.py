"""Picture separation on the embedded light field at several seeds: band SSIM to the truth.

For each seed: generate the embedded 7.5 M-ray light field, find the pictures, separate them
(:func:`paraxial.lightfield.separate.separate`) and score each picture's SSIM to its source in
the recoverable band, for the plain refocus and for the separated picture
(:func:`compare.separation.score_separation`). Seeds 11-13 are disjoint from those the
separation's constants were chosen on (1-2). Run: ``python bench/bench_lightfield_separate.py
[seed ...]``; prints one line per picture and the means.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from compare.separation import score_separation
from paraxial.lightfield import default_lightfield, search
from paraxial.lightfield.separate import separate
from paraxial.lightfield.synth import skimage_picture

SEEDS = (11, 12, 13)
N_PIXELS = 100


def main(seeds: tuple[int, ...] = SEEDS) -> None:
    """Run the seeds and print the table."""
    raw_all, sep_all = [], []
    for seed in seeds:
        lf, truth = default_lightfield(seed=seed)
        res = search(lf, render=False)
        t0 = time.perf_counter()
        sep = separate(lf, [f.distance for f in res.found], res.plan.window, N_PIXELS)
        dt = time.perf_counter() - t0
        rows = score_separation(sep, truth, [skimage_picture(t.name) for t in truth])
        print(f"seed {seed}: {len(res.found)} found, band f >= {sep.band_cutoff / 1e3:.2f} "
              f"cycles/mm, separation {dt:.1f} s ({sep.reason.split(';')[0]})")
        for r in rows:
            s = r["ssim_separated"]
            print(f"  {r['name']:<10} refocused {r['ssim_refocused']:.3f}  separated "
                  f"{'—' if s is None else f'{s:.3f}'}")
            raw_all.append(r["ssim_refocused"])
            if s is not None:
                sep_all.append(s)
    print(f"mean band SSIM: refocused {np.mean(raw_all):.3f}, separated "
          f"{np.mean(sep_all) if sep_all else float('nan'):.3f} over {len(raw_all)} pictures")


if __name__ == "__main__":
    main(tuple(int(a) for a in sys.argv[1:]) or SEEDS)
