"""Benchmark: paraxial.propagate on 1e7 float32 rays against the raw memory bandwidth.

The baseline is ``numpy.copyto`` of the same two input arrays (y, θ) into two preallocated
outputs: it reads and writes exactly the bytes propagate must read and write (2 × 4 B in,
2 × 4 B out per ray), with no arithmetic. propagate works on cache-sized blocks, so it also
moves each byte through memory once; what it adds is arithmetic on cached data (per output a
multiply, a multiply into a scratch block and an add: six in-cache passes for the two
outputs) and, with ``check_finite``, one reduction per input block.

Expected ratio time_propagate / time_copy (same bytes moved): about 2–3 with
``check_finite=False`` and 2.5–4 with the check, on a 2-core x86 with NumPy 2 — the
arithmetic passes cost about as much as the copy does. A ratio above 10 means something is
badly off (a hidden float64 copy, a lost in-cache blocking, a per-ray Python loop) and the
script exits 1. It also checks that the float32 result matches a float64 reference to the
float32 rounding bound, and that the output dtype stays float32.

It also times a *fused* kernel, for comparison only: ``numexpr`` evaluating ``A·y + B·θ`` and
``C·y + D·θ`` into the same outputs, each output in one pass that reads the inputs and writes
the result once, on numexpr's threads (the bandwidth limit is one read and one write of each
array). numexpr is not a dependency of raycheck: the line is printed only where it imports.
With one thread (``--threads 1``) it shows what fusing alone buys; with the default, what
fusing plus threads buys.

Usage: python bench/bench_propagate.py [--rays N] [--repeat K] [--threads T]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from _timing import best_of

from paraxial.elements import free_space, thin_lens
from paraxial.system import propagate

LIMIT = 10.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rays", type=int, default=10_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--threads", type=int, default=None,
                    help="numexpr threads for the fused kernel (default: numexpr's own)")
    args = ap.parse_args(argv)

    n = args.rays
    rng = np.random.default_rng(0)
    y = rng.normal(0.0, 0.01, n).astype(np.float32)
    th = rng.normal(0.0, 0.05, n).astype(np.float32)
    M = free_space(0.15) @ thin_lens(0.1) @ free_space(0.3)  # A, B, C, D all non-trivial
    y_out, th_out = np.empty_like(y), np.empty_like(th)
    mb = 4 * y.nbytes / 1e6  # bytes read + written per call

    t_copy, _ = best_of(lambda: (np.copyto(y_out, y), np.copyto(th_out, th)), args.repeat,
                        warmup=True)
    t_prop, _ = best_of(lambda: propagate(M, y, th, out=(y_out, th_out)), args.repeat,
                        warmup=True)
    t_fast, _ = best_of(lambda: propagate(M, y, th, check_finite=False, out=(y_out, th_out)),
                        args.repeat, warmup=True)
    t_alloc, _ = best_of(lambda: propagate(M, y, th), args.repeat, warmup=True)

    t_fused = _fused_time(M, y, th, y_out, th_out, args.repeat, args.threads)

    yo, to = propagate(M, y, th)
    (a, b), (c, d) = M
    y64, t64 = y.astype(np.float64), th.astype(np.float64)
    eps32 = float(np.finfo(np.float32).eps)
    err_y = np.max(np.abs(yo - (a * y64 + b * t64)) / (np.abs(a * y64) + np.abs(b * t64)))
    err_t = np.max(np.abs(to - (c * y64 + d * t64)) / (np.abs(c * y64) + np.abs(d * t64)))
    worst = max(float(err_y), float(err_t)) / eps32

    print(f"rays: {n:,} float32 ({mb:.0f} MB moved per call), best of {args.repeat}")
    print(f"  numpy.copyto y, θ (baseline) : {t_copy * 1e3:8.2f} ms  "
          f"({mb / 1e3 / t_copy:.1f} GB/s)")
    print(f"  propagate, check_finite=True : {t_prop * 1e3:8.2f} ms  ratio {t_prop / t_copy:.2f}")
    print(f"  propagate, check_finite=False: {t_fast * 1e3:8.2f} ms  ratio {t_fast / t_copy:.2f}")
    print(f"  propagate, new output arrays : {t_alloc * 1e3:8.2f} ms  "
          f"ratio {t_alloc / t_copy:.2f}")
    if t_fused is not None:
        print(f"  fused numexpr kernel ({t_fused[1]} thr) : {t_fused[0] * 1e3:8.2f} ms  "
              f"ratio {t_fused[0] / t_copy:.2f}  (not a dependency; comparison only)")
    print(f"  float32 error vs float64: {worst:.3f} eps32 relative to |A·y| + |B·θ| "
          f"(bound 1.5); output dtype {yo.dtype}")
    print(f"expected ratio ~2–4 (six in-cache arithmetic passes); failing above {LIMIT:g}")
    ok = True
    if t_prop / t_copy > LIMIT:
        print(f"FAIL: ratio {t_prop / t_copy:.2f} > {LIMIT:g}", file=sys.stderr)
        ok = False
    if yo.dtype != np.float32 or worst > 1.5 * (1 + 1e-6):
        print("FAIL: float32 result off the rounding bound or not float32", file=sys.stderr)
        ok = False
    return 0 if ok else 1


def _fused_time(M, y, th, y_out, th_out, repeat: int, threads: int | None
                ) -> tuple[float, int] | None:
    """Best time (s) and thread count of the numexpr kernel, or ``None`` without numexpr.

    The coefficients are float32 scalars, so numexpr computes in float32 as propagate does.
    """
    try:
        import numexpr as ne
    except ImportError:
        return None
    if threads is not None:
        ne.set_num_threads(threads)
    (a, b), (c, d) = M
    a, b, c, d = (np.float32(v) for v in (a, b, c, d))
    env = {"y": y, "t": th, "a": a, "b": b, "c": c, "d": d}

    def fused():
        ne.evaluate("a * y + b * t", local_dict=env, out=y_out, casting="same_kind")
        ne.evaluate("c * y + d * t", local_dict=env, out=th_out, casting="same_kind")

    t, _ = best_of(fused, repeat, warmup=True)
    yo = (a * y + b * th).astype(np.float32)
    if y_out.dtype != np.float32 or not np.allclose(y_out, yo, rtol=1e-6, atol=0):
        raise SystemExit("fused kernel disagrees with A·y + B·θ")
    return t, ne.get_num_threads() if hasattr(ne, "get_num_threads") else ne.nthreads


if __name__ == "__main__":
    sys.exit(main())
