"""Benchmark: paraxial.render on the depth-of-field scene, in rays per second, against a
straightforward NumPy pipeline doing the same physics in the same run.

The scene is :func:`paraxial.scenes.dof_scene` (turkey 0.2 m at 2 m, snow globe 0.2 m at
4 m, f = 0.2 m focused at 2 m, 25 mm sensor, 256² px) at the study's two f-numbers
(f/1.4, small depth of field; f/22, the largest stop). The baseline is what a first
prototype does: float64 rays, texels drawn with ``rng.choice`` over all texels, aperture
points, the ABCD matrix applied per ray, the snow globe's rays looked up on the turkey's
alpha, and ``np.histogram2d`` per colour channel. Both images must carry the same total
power (to Monte-Carlo accuracy).

Prints rays/s of both and the ratio; exits 1 if the renderer is below 5 M rays/s or the ratio
is below 2.5 (the issue's 5 M/s against a 2 M/s prototype).

Usage: python bench/bench_render.py [--rays 7500000] [--repeat 3] [--f-numbers 1.4 22]
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from paraxial.elements import free_space, thin_lens
from paraxial.rendering import render
from paraxial.scenes import dof_scene
from paraxial.system import propagate

TARGET_RAYS_PER_S = 5e6
TARGET_RATIO = 2.5


def baseline(scene, n_rays: int, rng: np.random.Generator) -> np.ndarray:
    """The straightforward pipeline (float64, rng.choice, per-ray matrix, histogram2d)."""
    a, z2, f = scene.lens.aperture_radius, scene.sensor_distance, scene.lens.f
    w, npx = scene.sensor.width, scene.sensor.n_pixels
    objs = sorted(scene.objects, key=lambda o: o.distance)
    powers = []
    for o in objs:
        rgba = o.rgba.astype(np.float64)
        p = rgba[..., :3].sum(axis=2) * rgba[..., 3]
        powers.append(p.sum() * o.texel_pitch**2 * math.pi * a * a / o.distance**2)
    total = sum(powers)
    edges = np.linspace(-w / 2, w / 2, npx + 1)
    img = np.zeros((npx, npx, 3))
    for k, o in enumerate(objs):
        n_k = round(n_rays * powers[k] / total)
        rgba = o.rgba.astype(np.float64)
        h, wt = o.shape
        bright = rgba[..., :3].sum(axis=2) * rgba[..., 3]
        t = rng.choice(h * wt, size=n_k, p=(bright / bright.sum()).ravel())
        row, col = np.divmod(t, wt)
        px = o.texel_pitch
        x = o.offset[0] - o.width / 2 + (col + rng.random(n_k)) * px
        y = o.offset[1] + o.height / 2 - (row + rng.random(n_k)) * px
        r = a * np.sqrt(rng.random(n_k))
        phi = 2 * np.pi * rng.random(n_k)
        u, v = r * np.cos(phi), r * np.sin(phi)
        weight = np.ones(n_k)
        for near in objs[:k]:                          # occlusion by nearer objects
            s = near.distance / o.distance
            qx, qy = u + (x - u) * s, v + (y - v) * s
            c = np.floor((qx - (near.offset[0] - near.width / 2)) / near.texel_pitch)
            rr = np.floor((near.offset[1] + near.height / 2 - qy) / near.texel_pitch)
            inside = (c >= 0) & (c < near.shape[1]) & (rr >= 0) & (rr < near.shape[0])
            alpha = np.zeros(n_k)
            alpha[inside] = near.rgba[rr[inside].astype(int), c[inside].astype(int), 3]
            weight *= 1 - alpha
        m = free_space(z2) @ thin_lens(f) @ free_space(o.distance)
        xs, _ = propagate(m, x, (u - x) / o.distance)
        ys, _ = propagate(m, y, (v - y) / o.distance)
        chroma = rgba[row, col, :3] / rgba[row, col, :3].sum(axis=1, keepdims=True)
        for ch in range(3):
            hh, _, _ = np.histogram2d(ys, xs, bins=[edges, edges], weights=chroma[:, ch] * weight)
            img[..., ch] += hh[::-1]
    return img * (total / n_rays) / (w / npx) ** 2


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rays", type=int, default=7_500_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--f-numbers", type=float, nargs="+", default=[1.4, 22.0])
    args = ap.parse_args(argv)
    ok = True
    for n_f in args.f_numbers:
        sc = dof_scene(n_f)
        render(sc, 100_000, rng=0)                       # warm caches (texel tables)
        best, res = math.inf, None
        for i in range(args.repeat):
            res = render(sc, args.rays, rng=i)
            best = min(best, res.seconds)
        t0 = time.perf_counter()
        base = baseline(sc, args.rays, np.random.default_rng(0))
        t_base = time.perf_counter() - t0
        fast_rate, base_rate = args.rays / best, args.rays / t_base
        p_fast = float(res.image.astype(np.float64).sum())
        p_base = float(base.sum())
        ratio = fast_rate / base_rate
        print(f"dof_scene f/{n_f:g}: render {best:6.3f} s = {fast_rate / 1e6:5.1f} M rays/s "
              f"(effects ran: {', '.join(res.effects_ran)}; on sensor {res.n_on_sensor:,})")
        print(f"  baseline {t_base:6.3f} s = {base_rate / 1e6:5.2f} M rays/s   ratio "
              f"{ratio:5.1f}x   total power render/baseline {p_fast / p_base:.4f}")
        good = (fast_rate >= TARGET_RAYS_PER_S and ratio >= TARGET_RATIO
                and abs(p_fast / p_base - 1) < 0.01)
        ok &= good
    print("PASS" if ok else f"FAIL (targets: >= {TARGET_RAYS_PER_S / 1e6:g} M rays/s, ratio >= "
          f"{TARGET_RATIO:g}x, equal power within 1 %)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
