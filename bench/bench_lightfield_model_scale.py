"""Benchmark: the model finder on streamed light fields of 10⁶, 10⁷ and 10⁸ rays.

For each size N one family-like field (``draw_spec(SEED, n_pictures=4)``, its ray count
replaced by N: four pictures at known depths) is synthesized in chunks of 10⁶ rays (each
chunk its own random stream, every picture its share of it; float32 with colour, 28 B a
ray, never more than one chunk in memory) and written to a MATLAB v7.3 (HDF5) file with
:func:`paraxial.lightfield.stream_write.write_hdf5` (``--format zarr``: a zarr store of
10⁶-ray chunks, :func:`~paraxial.lightfield.stream_write.write_zarr`, without colour: the
family's grey pictures give every ray the colour 1/3, which compresses past the reader's
expansion limit, ``paraxial/lightfield/store_checks.py``); the file is then evicted from
the page cache (``posix_fadvise(DONTNEED)``, unless ``--warm``), and a fresh process opens
it as a
:class:`~paraxial.lightfield.stream.ChunkedSource` (one NaN/inf scan over the file) and runs
:func:`paraxial.lightfield.model.find_pictures_model` on it through a
:class:`~paraxial.lightfield.source.CountingSource`. Per size it records the result's
seconds per stage, the passes (chunk iterations and rays read by the finder, spread
subsets, rays read from the file including the scan), the peak resident memory of the
process (``ru_maxrss``: interpreter and libraries included), the load average before and
after, and each true picture's depth error over the finest depth of field
(:func:`paraxial.lightfield.family.finest_depth_of_field`, the naive sweep's 200² px).
At ``--today-rays`` (10⁷) today's rule-based finder (:func:`paraxial.lightfield.search`,
no renders) runs on the same file in another fresh process. Files are deleted afterwards.

Growth: seconds per 10⁷ rays between successive sizes; targets (issue 34): 10⁸ rays
streamed in <= 60 s (opening scan + finder) and <= 2 GB peak memory. Exits 1 if a target
fails at the largest size run. About a minute on 2 shared cores (47 s at a load of 1-2),
most of it writing the 10⁸-ray file (2.8 GB; ``--dir`` must have ~8 GB free).

Usage: python bench/bench_lightfield_model_scale.py [--max-rays 1e8] [--seed 5001]
       [--format hdf5|zarr] [--dir DIR] [--warm] [--today-rays 1e7]
       [--out bench/results/lightfield_model_scale[_zarr].json]
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
SIZES = (1_000_000, 10_000_000, 100_000_000)
#: Rays synthesized and written per chunk.
CHUNK = 1_000_000
#: Family member drawn (with four pictures); 5001 is a fresh seed for the family benches.
SEED = 5001
#: Issue 34's targets at 10⁸ rays.
SECONDS_LIMIT = 60.0
MEMORY_LIMIT = 2e9
TODAY_RAYS = 10_000_000


def _spec(seed: int, n: int) -> Any:
    from paraxial.lightfield import draw_spec

    return replace(draw_spec(seed, n_pictures=4), n_rays=n)


def generate(path: Path, n: int, seed: int, fmt: str = "hdf5") -> dict[str, Any]:
    """Write ``n`` rays of field ``seed`` to ``path`` chunk by chunk (``fmt`` ``"hdf5"``,
    with colour, or ``"zarr"``, without).

    Returns
    -------
    dict
        Seconds taken, the truth depths (m) and the finest depth of field (m).
    """
    import numpy as np

    from paraxial.lightfield.family import _picture
    from paraxial.lightfield.stream_write import write_hdf5, write_zarr
    from paraxial.lightfield.synth import synthesize

    spec = _spec(seed, n)
    pics = [_picture(p) for p in spec.pictures]

    def chunks():
        for i, start in enumerate(range(0, n, CHUNK)):
            out = synthesize(pics, list(spec.distances), n_rays=min(CHUNK, n - start),
                             rng=np.random.default_rng([seed, 17, i]),
                             widths=list(spec.widths), max_angle=list(spec.half_angles),
                             law=list(spec.laws), offsets=list(spec.offsets),
                             shares=np.asarray(spec.shares))
            yield out.lightfield.rays

    t0 = time.perf_counter()
    if fmt == "zarr":
        write_zarr(path, chunks(), n, color=False, zarr_chunk=CHUNK)
    else:
        write_hdf5(path, chunks(), n, color=True)
    return {"seconds": time.perf_counter() - t0, "truth": list(spec.distances),
            "finest_dof": spec.finest_dof, "pictures": list(spec.pictures)}


def evict(path: Path) -> bool:
    """Drop ``path`` (a file, or every file under a folder) from the page cache, so the run
    reads the disk (this machine's cache; a virtual disk's host may still hold it); False
    if unsupported."""
    if not hasattr(os, "posix_fadvise"):
        return False
    for f in ([path] if path.is_file() else [q for q in path.rglob("*") if q.is_file()]):
        fd = os.open(f, os.O_RDONLY)
        try:
            os.fsync(fd)
            os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
        finally:
            os.close(fd)
    return True


def _size(path: Path) -> int:
    if path.is_file():
        return path.stat().st_size
    return sum(q.stat().st_size for q in path.rglob("*") if q.is_file())


def run_finder(path: Path, finder: str) -> dict[str, Any]:
    """Open ``path`` streamed and run ``finder`` (``"model"`` or ``"today"``) on it once."""
    from paraxial.lightfield import search
    from paraxial.lightfield.model import find_pictures_model
    from paraxial.lightfield.source import CountingSource
    from paraxial.lightfield.stream import ChunkedSource

    load0 = os.getloadavg()
    t0 = time.perf_counter()
    inner = ChunkedSource(path)
    t_open = time.perf_counter() - t0
    scan = inner.rays_read_from_file
    src = CountingSource(inner)
    t1 = time.perf_counter()
    if finder == "model":
        res = find_pictures_model(src)
        found, seconds = [la.distance for la in res.layers], dict(res.seconds)
        extra = {"finder_passes": res.passes, "pilot_rays": res.pilot_rays}
    else:
        r = search(src, render=False)
        found, seconds, extra = [f.distance for f in r.found], dict(r.seconds), {}
    t_find = time.perf_counter() - t1
    return {"finder": finder, "n_rays": len(inner), "file_bytes": _size(path),
            "storage_unit": inner.storage_unit,
            "open_seconds": t_open, "find_seconds": t_find, "total_seconds": t_open + t_find,
            "seconds": seconds, "found": found,
            "chunk_passes": src.passes, "chunks_read": src.chunks_read,
            "full_passes": src.full_passes, "spread_calls": src.spread_calls,
            "spread_rays": src.spread_rays, "scan_rays": scan,
            "file_passes": inner.rays_read_from_file / inner.n_raw,
            "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
            "load_before": list(load0), "load_after": list(os.getloadavg()), **extra}


def _child(args: list[str]) -> dict[str, Any]:
    cmd = ["nice", sys.executable, __file__, *args] if shutil.which("nice") else \
        [sys.executable, __file__, *args]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _judge(row: dict[str, Any], truth: list[float], dof: float) -> None:
    from compare.parts.light_field.family import judge

    j = judge(truth, row["found"], dof)
    row["hit"], row["spurious"] = j["hit"], j["spurious"]
    row["error_over_finest_dof"] = [e / dof for e in j["error"]]


def _growth(rows: list[dict[str, Any]], key: str) -> list[float | None]:
    out: list[float | None] = [None]
    for a, b in itertools.pairwise(rows):
        out.append((b[key] - a[key]) / (b["n_rays"] - a["n_rays"]) * 1e7)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-rays", type=float, default=1e8)
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--format", choices=("hdf5", "zarr"), default="hdf5")
    ap.add_argument("--dir", type=Path, default=None,
                    help="where the light-field files are written (default: a temporary "
                         "folder in the system's temporary directory)")
    ap.add_argument("--warm", action="store_true",
                    help="leave each file in the page cache (default: evict it)")
    ap.add_argument("--today-rays", type=float, default=TODAY_RAYS,
                    help="size at which today's finder also runs (0: never)")
    ap.add_argument("--out", type=Path, default=None,
                    help="default bench/results/lightfield_model_scale.json (hdf5), "
                         "..._scale_zarr.json (zarr)")
    ap.add_argument("--_generate", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--_find", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._generate:
        print(json.dumps(generate(Path(args._generate[0]), int(args._generate[1]), args.seed,
                                  args.format)))
        return 0
    if args._find:
        print(json.dumps(run_finder(Path(args._find[0]), args._find[1])))
        return 0

    out = args.out or HERE / "results" / ("lightfield_model_scale" +
                                          ("_zarr" if args.format == "zarr" else "") + ".json")
    sizes = [n for n in SIZES if n <= args.max_rays]
    if not sizes:
        raise SystemExit(f"--max-rays must be >= {SIZES[0]:.0e}, got {args.max_rays!r}")
    work = Path(tempfile.mkdtemp(prefix="lf-model-scale-", dir=args.dir))
    rows, today = [], []
    try:
        for n in sizes:
            need = 28 * n * 1.1
            if shutil.disk_usage(work).free < need + 5e9:
                raise SystemExit(f"under {need / 1e9 + 5:.1f} GB free in {work} for {n:,} rays")
            path = work / (f"lf_{n}.zarr" if args.format == "zarr" else f"lf_{n}.mat")
            gen = _child(["--_generate", str(path), str(n), "--seed", str(args.seed),
                          "--format", args.format])
            cold = not args.warm and evict(path)
            row = _child(["--_find", str(path), "model"])
            row |= {"generate_seconds": gen["seconds"], "cold_cache": cold}
            _judge(row, gen["truth"], gen["finest_dof"])
            rows.append(row)
            if n == int(args.today_rays):
                cold = not args.warm and evict(path)
                t = _child(["--_find", str(path), "today"]) | {"cold_cache": cold}
                _judge(t, gen["truth"], gen["finest_dof"])
                today.append(t)
            if path.is_dir():
                shutil.rmtree(path)
            else:
                path.unlink()
            s = row["seconds"]
            print(f"{n:>12,} rays  open {row['open_seconds']:5.1f} s  plan {s['plan']:5.2f}  "
                  f"histogram {s['histogram']:5.1f}  decompose {s['decompose']:5.2f}  "
                  f"total {row['total_seconds']:5.1f} s  chunk passes {row['chunk_passes']}"
                  f"  file passes {row['file_passes']:.3f}  peak RSS "
                  f"{row['peak_rss_bytes'] / 1e6:5.0f} MB  load {row['load_before'][0]:.1f}  "
                  f"found {sum(row['hit'])}/{len(row['hit'])} +{row['spurious']}",
                  flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for key in ("total_seconds", "find_seconds"):
        for r, g in zip(rows, _growth(rows, key), strict=True):
            r[f"growth_{key}_per_1e7"] = g
    big = rows[-1]
    targets = {"n_rays": big["n_rays"], "seconds": big["total_seconds"],
               "seconds_ok": big["total_seconds"] <= SECONDS_LIMIT,
               "peak_rss_bytes": big["peak_rss_bytes"],
               "memory_ok": big["peak_rss_bytes"] <= MEMORY_LIMIT}
    from paraxial.atomic import write_text

    doc = {"seed": args.seed, "format": args.format, "cpus": os.cpu_count(),
           "cold_cache": not args.warm,
           "model": rows, "today": today, "targets": targets}
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, json.dumps(doc, indent=2) + "\n")
    print(f"targets at {big['n_rays']:,} rays: {big['total_seconds']:.1f} s (<= "
          f"{SECONDS_LIMIT:.0f}: {targets['seconds_ok']}), {big['peak_rss_bytes'] / 1e9:.2f} "
          f"GB (<= 2: {targets['memory_ok']}); wrote {out}")
    for t in today:
        print(f"today's finder at {t['n_rays']:,} rays: {t['total_seconds']:.1f} s, found "
              f"{sum(t['hit'])}/{len(t['hit'])} +{t['spurious']}, peak RSS "
              f"{t['peak_rss_bytes'] / 1e6:.0f} MB")
    return 0 if targets["seconds_ok"] and targets["memory_ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
