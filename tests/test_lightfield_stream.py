"""Light fields read in chunks: same rays, same refusals and the same images as in memory."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from _read_log import record_reads

from paraxial.bundle import RayBundle
from paraxial.lightfield import (
    LightField,
    LightFieldFileError,
    load,
    refocus,
    save,
    search,
)
from paraxial.lightfield.refocus import CHUNK_RAYS
from paraxial.lightfield.source import InMemorySource
from paraxial.lightfield.stream import SPREAD_BLOCKS, ChunkedSource, open_lightfield
from paraxial.lightfield.stream_write import write_hdf5, write_zarr
from paraxial.lightfield.synth import synthesize

#: More rays than one refocus chunk, so the streamed pass re-buffers across file chunks.
N = CHUNK_RAYS + 40_000
#: A small, odd read chunk: file chunks never line up with the refocus chunks.
SMALL = 10_007


def _rays(n: int = N, seed: int = 0, color: bool = True) -> RayBundle:
    rng = np.random.default_rng(seed)
    x, y = (rng.normal(0, 4e-3, n).astype(np.float32) for _ in range(2))
    tx, ty = (rng.normal(0, 0.05, n).astype(np.float32) for _ in range(2))
    col = rng.random((3, n), dtype=np.float32) if color else None
    return RayBundle(x, y, tx, ty, color=col)


def _pieces(b: RayBundle, k: int = 30_011):
    for i in range(0, len(b), k):
        yield b[i:i + k]


def _write(fmt: str, path, b: RayBundle):
    """Write ``b`` in the format ``fmt``; returns the path."""
    color = b.color is not None
    if fmt == "hdf5":
        return write_hdf5(path / "lf.mat", _pieces(b), len(b), color=color, hdf5_chunk=4096)
    if fmt == "zarr":
        return write_zarr(path / "lf.zarr", _pieces(b), len(b), color=color, zarr_chunk=5000)
    if fmt == "npz":
        return save(path / "lf.npz", LightField(b))
    p = path / "lfc.npz"                       # deflate-compressed members
    np.savez_compressed(p, ray_x=b.x[None], ray_y=b.y[None], ray_theta_x=b.theta_x[None],
                        ray_theta_y=b.theta_y[None], ray_color=b.color)
    return p


FORMATS = ("hdf5", "zarr", "npz", "npz-deflate")


@pytest.mark.parametrize("fmt", FORMATS)
def test_streamed_refocus_equals_in_memory_exactly(tmp_path, fmt):
    b = _rays()
    src = ChunkedSource(_write(fmt, tmp_path, b), chunk_rays=SMALL)
    assert len(src) == N and src.has_color and src.n_dropped == 0
    ds = [-0.02, 0.0, 0.013]
    streamed = src.refocus_many(ds, 0.012, 48, center=(3e-4, -1e-4))
    for d, img in zip(ds, streamed, strict=True):
        want = refocus(LightField(b), d, 0.012, 48, center=(3e-4, -1e-4))
        np.testing.assert_array_equal(img, want)          # bit for bit, colour sums too
    grey = src.refocus(0.004, 0.012, 48, color=False)
    np.testing.assert_array_equal(grey, refocus(LightField(b), 0.004, 0.012, 48, color=False))
    assert grey.sum() > 0.5 * N                           # most rays land: not a blank pass


@pytest.mark.parametrize("fmt", ["hdf5", "zarr", "npz"])
def test_nan_rays_refused_or_dropped_as_load_does(tmp_path, fmt):
    b = _rays()
    bad = [5, SMALL - 1, SMALL, 3 * SMALL + 17, N - 1]    # chunk edges and the last ray
    b.x[bad[0]] = np.nan
    b.theta_y[bad[1]] = np.inf
    b.y[bad[2]] = -np.inf
    b.color[1, bad[3]] = np.nan                           # colour counts too
    b.theta_x[bad[4]] = np.nan
    p = _write(fmt, tmp_path, b)
    with pytest.raises(LightFieldFileError) as err_stream:
        ChunkedSource(p, chunk_rays=SMALL)
    msg = str(err_stream.value)
    assert f"{len(bad)} of {N} rays" in msg and f"first at ray {bad[0]}" in msg
    if fmt != "zarr":                                     # load reads HDF5 and npz
        with pytest.raises(LightFieldFileError) as err_load:
            load(p)
        assert msg == str(err_load.value)
    src = ChunkedSource(p, invalid="drop", chunk_rays=SMALL)
    assert src.n_dropped == len(bad) and len(src) == N - len(bad)
    keep = np.ones(N, bool)
    keep[bad] = False
    want = LightField(b[keep])
    got = src.to_lightfield()
    for name in ("x", "y", "theta_x", "theta_y"):
        np.testing.assert_array_equal(getattr(got.rays, name), getattr(want.rays, name))
    np.testing.assert_array_equal(got.rays.color, want.rays.color)
    np.testing.assert_array_equal(src.refocus(0.01, 0.012, 32), refocus(want, 0.01, 0.012, 32))
    if fmt != "zarr":
        assert load(p, invalid="drop").n_dropped == len(bad)


def test_rays_layouts_and_orders_read_like_load(tmp_path):
    b = _rays(50_000, color=False)
    four = np.stack([b.x, b.theta_x, b.y, b.theta_y])
    for name, arr in {"c": four, "t": four.T.copy(), "f": np.asfortranarray(four)}.items():
        p = tmp_path / f"rays_{name}.npz"
        np.savez(p, rays=arr)
        got = ChunkedSource(p, chunk_rays=SMALL).to_lightfield()
        want = load(p)
        assert got.layout == want.layout == "rays" and got.rays.color is None
        for attr in ("x", "y", "theta_x", "theta_y"):
            np.testing.assert_array_equal(getattr(got.rays, attr), getattr(want.rays, attr))


def test_corrupt_and_mismatched_files_are_refused(tmp_path):
    p = tmp_path / "short.npz"
    np.savez(p, ray_x=np.zeros(10), ray_y=np.zeros(10), ray_theta_x=np.zeros(10),
             ray_theta_y=np.zeros(9))
    with pytest.raises(LightFieldFileError, match="mismatched lengths"):
        ChunkedSource(p)
    q = tmp_path / "cut.npz"
    save(q, LightField(_rays(20_000)))
    q.write_bytes(q.read_bytes()[: q.stat().st_size // 2])
    with pytest.raises(LightFieldFileError, match="corrupt"):
        ChunkedSource(q)
    with pytest.raises(FileNotFoundError):
        ChunkedSource(tmp_path / "missing.mat")
    with pytest.raises(ValueError, match="invalid"):
        ChunkedSource(p, invalid="ignore")
    assert zipfile.is_zipfile(p)


def test_float64_beyond_float32_is_refused_by_name(tmp_path):
    b = _rays(30_000, color=False)
    y = b.y.astype(np.float64)
    y[25_000] = 1e39                                      # finite, but not in float32
    p = tmp_path / "wide.npz"
    np.savez(p, ray_x=b.x, ray_y=y, ray_theta_x=b.theta_x, ray_theta_y=b.theta_y)
    with pytest.raises(LightFieldFileError, match=r"ray_y .*beyond float32"):
        load(p)
    with pytest.raises(LightFieldFileError, match=r"ray_y .*beyond float32"):
        ChunkedSource(p, chunk_rays=SMALL)


def test_spread_subset_reaches_every_part_of_an_ordered_file(tmp_path):
    """A file written one part after another: each quarter gets its share of the subset."""
    n = 400_000
    b = _rays(n, color=False)
    part = np.repeat(np.arange(4, dtype=np.float32), n // 4)
    b = RayBundle(part, b.y, b.theta_x, b.theta_y)        # x tells which quarter a ray is in
    src = ChunkedSource(_write("hdf5", tmp_path, b), chunk_rays=SMALL)
    sub = src.spread(20_000)
    assert len(sub) == 20_000
    share = np.bincount(sub.x.astype(int), minlength=4) / len(sub)
    one_block = 1 / SPREAD_BLOCKS
    assert np.all(np.abs(share - 0.25) <= one_block), share
    # fresh arrays: the caller may shift them in place
    sub.x[:] = -1
    assert src.spread(20_000).x.min() >= 0


@pytest.mark.parametrize("invalid", ["raise", "drop"])
def test_spread_decodes_each_zarr_chunk_once_and_keeps_its_rays(tmp_path, monkeypatch,
                                                               invalid):
    """A zarr chunk is decoded whole: a 20 k-ray spread of 200 k rays in 4 chunks read its
    64 blocks one by one, 16 decodes of each chunk; now each is read once, for the same rays
    as an uncompressed HDF5 file gives (read block by block)."""
    n, unit = 200_000, 50_000
    b = _rays(n)
    if invalid == "drop":
        b.x[[0, 3, unit - 1, unit, n - 1]] = np.nan          # in blocks, and at unit edges
        b.color[2, 7] = np.inf
    zpath = write_zarr(tmp_path / "lf.zarr", _pieces(b), n, color=True, zarr_chunk=unit)
    hpath = write_hdf5(tmp_path / "lf.mat", _pieces(b), n, color=True)
    zsrc, hsrc = ChunkedSource(zpath, invalid="drop"), ChunkedSource(hpath, invalid="drop")
    assert (zsrc.storage_unit, hsrc.storage_unit) == (unit, 0)
    reads = record_reads(monkeypatch)
    got = zsrc.spread(20_000)
    per_unit = np.zeros(n // unit, dtype=int)
    for s, e in reads:
        per_unit[s // unit:-(-e // unit)] += 1
    assert per_unit.max() == 1, per_unit
    want = hsrc.spread(20_000)
    assert len(got) == len(want) > 19_900
    for name in ("x", "y", "theta_x", "theta_y"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))


def test_a_compressed_hdf5_chunk_is_a_storage_unit(tmp_path):
    """gzip HDF5 chunks are decoded whole (a unit, read once by a spread); uncompressed
    ones are read in part (no unit); both give the same subset."""
    import h5py

    from paraxial.lightfield.io import COURSE_NAMES

    n = 60_000
    b = _rays(n, color=False)
    cols = dict(zip(COURSE_NAMES, (b.x, b.y, b.theta_x, b.theta_y), strict=True))
    paths = {}
    for name, opts in (("gzip", {"compression": "gzip"}), ("plain", {})):
        paths[name] = tmp_path / f"{name}.mat"
        with h5py.File(paths[name], "w", userblock_size=512) as f:
            for key, col in cols.items():
                f.create_dataset(key, data=col[:, None], chunks=(4000, 1), **opts)
    gz, plain = ChunkedSource(paths["gzip"]), ChunkedSource(paths["plain"])
    assert (gz.storage_unit, plain.storage_unit) == (4000, 0)
    got, want = gz.spread(5000), plain.spread(5000)
    assert gz.rays_read_from_file == 2 * n    # the scan, then 64 blocks in 15 units: each once
    for name in ("x", "y", "theta_x", "theta_y"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))


def test_passes_read_whole_storage_units(tmp_path):
    """3000-ray zarr chunks read 10 007 rays at a time: a read ending inside a chunk would
    decode it twice, so the reads are whole chunks (9000 rays); same rays, same order."""
    b = _rays(40_000)
    p = write_zarr(tmp_path / "lf.zarr", _pieces(b), len(b), color=True, zarr_chunk=3000)
    src = ChunkedSource(p, chunk_rays=SMALL)
    ranges = src._all_ranges()
    assert all(s % 3000 == 0 and e - s <= SMALL for s, e in ranges)
    assert ranges[-1][1] == len(b)
    got = src.to_lightfield().rays
    np.testing.assert_array_equal(got.x, b.x)
    np.testing.assert_array_equal(got.color, b.color)


def test_open_lightfield_streams_only_above_the_budget(tmp_path):
    p = _write("npz", tmp_path, _rays(20_000))
    lf, how = open_lightfield(p)
    assert isinstance(lf, LightField) and "read whole" in how
    src, how = open_lightfield(p, memory_budget=1e5)
    assert isinstance(src, ChunkedSource) and "streamed" in how
    with pytest.raises(ValueError, match="memory_budget"):
        open_lightfield(p, memory_budget=0)


def test_search_on_a_streamed_file_finds_the_pictures(tmp_path):
    """Two pictures 8 mm apart, written in order (not shuffled): found at their depths."""
    rng = np.random.default_rng(5)
    pics = [rng.random((40, 40)) > 0.5 for _ in range(2)]
    truth = [-0.020, -0.012]
    lf = synthesize(pics, truth, n_rays=1_200_000, rng=2, widths=0.008,
                    shuffle=False).lightfield
    p = write_hdf5(tmp_path / "two.mat", _pieces(lf.rays, 100_000), len(lf), color=True)
    src = ChunkedSource(p)
    res = search(src, render=True)
    found = [f.distance for f in res.found]
    assert len(found) == 2
    dof = res.plan.level("C").depth_of_field
    assert max(abs(f - t) for f, t in zip(sorted(found), truth, strict=True)) < 0.25 * dof
    mem = search(InMemorySource(lf), render=False)
    assert len(mem.found) == 2


@pytest.mark.parametrize("writer, name", [(write_hdf5, "lf.mat"), (write_zarr, "lf.zarr")])
def test_chunk_writers_refuse_a_wrong_total_or_a_missing_colour(tmp_path, writer, name):
    b = _rays(1000)
    with pytest.raises(ValueError, match="declared as 999 but the chunks held 1000"):
        writer(tmp_path / name, _pieces(b, 300), 999, color=True)
    with pytest.raises(ValueError, match="declared as 1001 but the chunks held 1000"):
        writer(tmp_path / name, _pieces(b, 300), 1001, color=True)
    with pytest.raises(ValueError, match="a chunk has no colour"):
        writer(tmp_path / name, _pieces(_rays(1000, color=False), 300), 1000, color=True)
    assert not (tmp_path / name).exists()          # nothing half-written is left in place
