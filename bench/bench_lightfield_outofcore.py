"""Benchmark: searching light fields on disk, 10⁶ … 10⁸ rays, with bounded memory.

For each size N the embedded light field's four pictures (known depths) are generated in
chunks of 10⁶ rays (each chunk a shuffled mix of all four, float32 with colour: 28 B a ray)
and written to a MATLAB v7.3 (HDF5) file; a fresh process then opens it as a
:class:`paraxial.lightfield.stream.ChunkedSource` (one NaN/inf pass over the file), runs the
finder (:func:`paraxial.lightfield.search`: subsets of at most 3 M rays read from 64 blocks
spread over the file, then one streamed colour pass for all found pictures) and reports its
wall time and peak resident memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``, which
includes the interpreter and libraries). The file is deleted afterwards.

Prints one row per size and the ratios time/N and memory against the smallest size (linear
time is the goal; memory should not grow with N); writes ``outofcore.json`` and
``outofcore.png`` to ``--out``. Exits 1 if the peak memory of any size exceeds 2 GB or a
picture is missed at 7.5 M rays or more. With the default sizes (up to 10⁸ rays, a 2.8 GB
file) it takes about 10 minutes on 2 shared cores, most of it generating the rays;
``--max-rays 1e7`` about one.

Usage: python bench/bench_lightfield_outofcore.py [--max-rays 1e8] [--dir DIR] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SIZES = (1_000_000, 3_000_000, 10_000_000, 100_000_000)
CHUNK = 1_000_000
MEMORY_LIMIT = 2e9


def generate(path: Path, n: int, seed: int) -> float:
    """Write ``n`` rays of the embedded light field to ``path`` in chunks; seconds taken."""
    from paraxial.lightfield import default_lightfield
    from paraxial.lightfield.stream_write import write_hdf5

    def chunks():
        for i, start in enumerate(range(0, n, CHUNK)):
            yield default_lightfield(min(CHUNK, n - start), seed=seed + i).lightfield.rays

    t0 = time.perf_counter()
    write_hdf5(path, chunks(), n, color=True)
    return time.perf_counter() - t0


def search_file(path: Path) -> dict:
    """Open and search ``path`` streamed; timings, peak RSS and depth errors."""
    import resource

    from paraxial.lightfield import search
    from paraxial.lightfield.stream import ChunkedSource
    from paraxial.lightfield.synth import DEFAULT_DISTANCES

    t0 = time.perf_counter()
    src = ChunkedSource(path)
    t_open = time.perf_counter() - t0
    res = search(src, render=True)
    total = time.perf_counter() - t0
    found = [f.distance for f in res.found]
    errors = [min((abs(f - t) for f in found), default=float("inf"))
              for t in DEFAULT_DISTANCES]
    dof = res.plan.level("C").depth_of_field
    return {"n_rays": len(src), "open_seconds": t_open, "search_seconds": res.seconds["search"],
            "render_seconds": res.seconds["render"], "total_seconds": total,
            "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
            "n_found": len(found), "worst_error_over_dof": max(errors) / dof,
            "file_bytes": path.stat().st_size}


def _child(args: list[str]) -> dict:
    out = subprocess.run([sys.executable, __file__, *args], check=True, capture_output=True,
                         text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-rays", type=float, default=1e8)
    ap.add_argument("--dir", type=Path, default=None,
                    help="where the light-field files are written (default: a temporary "
                         "folder beside --out)")
    ap.add_argument("--out", type=Path, default=Path("out/bench_outofcore"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--_generate", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--_search", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._generate:
        print(json.dumps({"seconds": generate(Path(args._generate[0]), int(args._generate[1]),
                                              args.seed)}))
        return 0
    if args._search:
        print(json.dumps(search_file(Path(args._search))))
        return 0

    sizes = [n for n in SIZES if n <= args.max_rays]
    args.out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="outofcore-", dir=args.dir or args.out))
    rows = []
    try:
        for n in sizes:
            need = 28 * n * 1.1
            if shutil.disk_usage(work).free < need + 5e9:
                print(f"skipping {n:,} rays: under {need / 1e9 + 5:.1f} GB free in {work}")
                continue
            path = work / f"lf_{n}.mat"
            gen = _child(["--_generate", str(path), str(n), "--seed", str(args.seed)])
            row = _child(["--_search", str(path)]) | {"generate_seconds": gen["seconds"]}
            path.unlink()
            rows.append(row)
            print(f"{n:>12,} rays  file {row['file_bytes'] / 1e9:6.2f} GB  open "
                  f"{row['open_seconds']:6.1f} s  search {row['search_seconds']:6.1f} s  "
                  f"render {row['render_seconds']:6.1f} s  total {row['total_seconds']:6.1f} s"
                  f"  peak RSS {row['peak_rss_bytes'] / 1e6:7.0f} MB  found {row['n_found']}"
                  f"  worst error {row['worst_error_over_dof']:.2f} DoF", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if not rows:
        return 1
    base = rows[0]
    for r in rows:
        k = r["n_rays"] / base["n_rays"]
        r["time_ratio"] = r["total_seconds"] / base["total_seconds"]
        r["time_ratio_over_rays"] = r["time_ratio"] / k
        r["memory_ratio"] = r["peak_rss_bytes"] / base["peak_rss_bytes"]
        print(f"{r['n_rays']:>12,} rays: {k:5.0f}x the rays, {r['time_ratio']:6.2f}x the time "
              f"({r['time_ratio_over_rays']:.2f} of linear), {r['memory_ratio']:.2f}x the peak "
              f"memory")
    from paraxial.atomic import write_text
    from paraxial.plotting.scaling import plot_rays_scaling

    write_text(args.out / "outofcore.json", json.dumps(rows, indent=2) + "\n")
    plot_rays_scaling(args.out / "outofcore.png", [r["n_rays"] for r in rows],
                      [r["total_seconds"] for r in rows], [r["peak_rss_bytes"] for r in rows],
                      parts={"open (NaN/inf pass)": [r["open_seconds"] for r in rows],
                             "search (subsets)": [r["search_seconds"] for r in rows],
                             "colour renders (one pass)": [r["render_seconds"] for r in rows]},
                      title=f"streamed light-field search ({os.cpu_count()} CPUs, shared)")
    print(f"wrote {args.out}/outofcore.json and outofcore.png "
          f"(machine shared with other jobs: compare ratios, not seconds)")
    # all four pictures are expected from the embedded light field's own 7.5 M rays on
    ok = all(r["peak_rss_bytes"] <= MEMORY_LIMIT and (r["n_found"] == 4 or r["n_rays"] < 7.5e6)
             for r in rows)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
