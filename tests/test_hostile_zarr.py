"""Hostile zarr stores, continued: metadata zarr cannot use and chunks it cannot decode.

Each error must name the store and the file at fault (``ray_x/zarr.json``, ``ray_x/c/3``)
in one line, never a bare "truncated or corrupt" or an asyncio traceback on stderr; the
hostile-input table in ``tests/README.md`` lists them. The store-level cases (links, pipes,
bombs, holes, rewrites) are in ``test_hostile_stores.py``.
"""

from __future__ import annotations

import json
import logging
import os

import h5py
import numpy as np
import pytest

from compare.cli import main
from paraxial.bundle import RayBundle
from paraxial.lightfield import LightFieldFileError, load
from paraxial.lightfield.stream import ChunkedSource, open_lightfield
from paraxial.lightfield.stream_write import write_zarr
from paraxial.limits import ResourceLimitError, raised

N = 1000


def _store(path, chunk: int = 100):
    rng = np.random.default_rng(0)
    b = RayBundle(*(rng.normal(0, 4e-3, N).astype(np.float32) for _ in range(4)))
    return write_zarr(path, [b], N, color=False, zarr_chunk=chunk)


def _edit_meta(store, name, **changes):
    meta = store / name / "zarr.json"
    doc = json.loads(meta.read_text())
    for key, value in changes.items():
        if key == "chunk_shape":
            doc["chunk_grid"]["configuration"]["chunk_shape"] = value
        else:
            doc[key] = value
    meta.write_text(json.dumps(doc))


@pytest.mark.parametrize(("changes", "why"), [
    ({"shape": [-5]}, "non-negative"),
    ({"data_type": "float99"}, "float99"),
    ({"zarr_format": 7}, "zarr_format"),
])
def test_array_metadata_zarr_refuses_is_named(tmp_path, changes, why):
    # a codec zarr does not know: test_hostile_fields.py (named as not installed)
    store = _store(tmp_path / "lf.zarr")
    _edit_meta(store, "ray_y", **changes)
    for read in (ChunkedSource, open_lightfield):     # was: "truncated or corrupt zarr file"
        with pytest.raises(LightFieldFileError,
                           match=rf"lf\.zarr: ray_y/zarr\.json is not zarr array metadata.*{why}"):
            read(store)


def test_chunks_of_side_zero_are_refused_by_name(tmp_path):
    store = _store(tmp_path / "lf.zarr")
    _edit_meta(store, "ray_x", chunk_shape=[0])
    with pytest.raises(LightFieldFileError, match=r"ray_x/zarr\.json declares chunks of shape "
                                                  r"\(0,\)"):
        ChunkedSource(store)                           # was: ZeroDivisionError, wrapped


def test_root_metadata_of_an_array_is_not_a_group(tmp_path):
    store = _store(tmp_path / "lf.zarr")
    (store / "zarr.json").write_text('{"zarr_format": 3, "node_type": "array"}')
    with pytest.raises(LightFieldFileError, match=r"zarr\.json is not zarr group metadata"):
        open_lightfield(store)


@pytest.mark.parametrize("damage", ["truncate", "empty", "garbage", "doubled"])
def test_chunk_that_cannot_be_decoded_is_named(tmp_path, damage):
    store = _store(tmp_path / "lf.zarr")
    chunk = store / "ray_theta_x" / "c" / "7"
    data = chunk.read_bytes()
    chunk.write_bytes({"truncate": data[:10], "empty": b"",
                       "garbage": np.random.default_rng(1).bytes(len(data)),
                       "doubled": data * 2}[damage])
    for read in (ChunkedSource, open_lightfield):      # was: no chunk named
        with pytest.raises(LightFieldFileError,
                           match=r"ray_theta_x: chunk ray_theta_x/c/7 cannot be decoded"):
            read(store)


def test_files_that_are_not_zarr_nodes_log_no_traceback(tmp_path, caplog, capfd):
    store = _store(tmp_path / "lf.zarr")
    (store / "README.txt").write_text("notes beside the arrays")
    (store / "notes").mkdir()
    (store / "notes" / "a.txt").write_text("more")
    _edit_meta(store, "ray_x", data_type="float99")   # a failure while zarr lists the group
    with caplog.at_level(logging.DEBUG), pytest.raises(LightFieldFileError):
        ChunkedSource(store)
    ok = _store(tmp_path / "ok.zarr")
    (ok / "README.txt").write_text("notes")
    assert len(ChunkedSource(ok)) == N
    logged = caplog.text + capfd.readouterr().err
    assert "Task exception" not in logged and "Traceback" not in logged


def test_metadata_past_the_memory_budget_is_refused_before_parsing(tmp_path):
    store = _store(tmp_path / "lf.zarr")
    doc = json.loads((store / "zarr.json").read_text())
    doc["attributes"] = {"pad": "x" * 2_000_000}
    (store / "zarr.json").write_text(json.dumps(doc))
    with raised(memory_bytes=2**25), pytest.raises(ResourceLimitError,
                                                   match=r"zarr\.json, a zarr metadata file"):
        ChunkedSource(store)
    assert len(ChunkedSource(store)) == N            # within the default budget: read


def test_a_scalar_dataset_is_refused_alike_by_load_and_the_stream(tmp_path):
    with h5py.File(tmp_path / "scalar.mat", "w") as f:
        for n in ("ray_x", "ray_y", "ray_theta_x", "ray_theta_y"):
            f[n] = 1.0
    for read in (load, ChunkedSource):                 # load read one ray before
        with pytest.raises(LightFieldFileError, match=r"ray_x must be 1×N or N×1, got shape "
                                                      r"\(\)"):
            read(tmp_path / "scalar.mat")


def test_chunk_rewritten_mid_pass_is_reported_as_a_rewrite_not_corruption(tmp_path):
    store = _store(tmp_path / "lf.zarr")
    src = ChunkedSource(store, chunk_rays=100)
    chunk = store / "ray_x" / "c" / "9"
    with pytest.raises(LightFieldFileError, match="rewritten while it was read"):
        for i, _ in enumerate(src._pieces(src._all_ranges(), False)):
            if i == 2:                                  # a writer starts on the last chunk
                chunk.write_bytes(b"\x00" * 5)
                st = os.stat(chunk)
                os.utime(chunk, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))


@pytest.mark.parametrize("make", ["missing", "folder", "text", "bad-meta"])
def test_cli_exit_2_with_one_line_for_each_bad_store(tmp_path, capsys, make):
    path = tmp_path / "in.zarr"
    if make == "missing":
        pass
    elif make == "folder":
        path.mkdir()
    elif make == "text":
        path = tmp_path / "in.mat"
        path.write_text("not a light field\n")
    else:
        _store(path)
        _edit_meta(path, "ray_x", shape=["a"])
    assert main(["lightfield", str(path), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err and path.name in err


@pytest.mark.parametrize("fmt", [2, 3])
def test_blosc_chunk_cut_short_is_refused_not_read_from_past_its_end(tmp_path, fmt):
    import zarr

    rng = np.random.default_rng(4)
    g = zarr.open_group(tmp_path / "lf.zarr", mode="w", zarr_format=fmt)
    kw = {} if fmt == 2 else {"compressors": zarr.codecs.BloscCodec()}   # v2: Blosc default
    for name in ("ray_x", "ray_y", "ray_theta_x", "ray_theta_y"):
        g.create_array(name, shape=(N,), chunks=(250,), dtype="f4", **kw)[:] = (
            rng.normal(0, 1e-3, N))
    chunk = next(p for p in (tmp_path / "lf.zarr" / "ray_theta_x").rglob("*")
                 if p.is_file() and p.name[0].isdigit())
    chunk.write_bytes(chunk.read_bytes()[:-40])        # was: rays from past the buffer's end
    with pytest.raises(LightFieldFileError, match=rf"chunk ray_theta_x/{'' if fmt == 2 else 'c/'}"
                                                  rf"\d is \d+ bytes but its Blosc header says"):
        ChunkedSource(tmp_path / "lf.zarr")



def _sharded(path, n=N, hole=False):
    import zarr

    rng = np.random.default_rng(5)
    g = zarr.open_group(path, mode="w")
    for name in ("ray_x", "ray_y", "ray_theta_x", "ray_theta_y"):
        v = rng.normal(0, 1e-3, n).astype(np.float32)
        if hole and name == "ray_y":
            v[200:300] = 0.0                            # zarr's default leaves this chunk out
        g.create_array(name, shape=(n,), chunks=(100,), shards=(500,), dtype="f4")[:] = v
    return path


def test_shard_without_an_inner_chunk_is_refused_by_name(tmp_path):
    store = _sharded(tmp_path / "lf.zarr", hole=True)
    with pytest.raises(LightFieldFileError, match=r"shard ray_y/c/0 has no inner chunk \(2,\) "
                                                  r"\(elements from \(200,\)\)"):
        ChunkedSource(store)                           # was: rays 200-299 read with y = 0
    assert len(ChunkedSource(_sharded(tmp_path / "ok.zarr", n=900))) == 900  # a short last shard


def test_truncated_shard_is_refused(tmp_path):
    store = _sharded(tmp_path / "lf.zarr")
    shard = store / "ray_x" / "c" / "1"
    shard.write_bytes(shard.read_bytes()[:300])
    with pytest.raises(LightFieldFileError, match=r"shard ray_x/c/1.*truncated"):
        ChunkedSource(store)
