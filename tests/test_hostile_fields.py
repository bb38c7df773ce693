"""Light-field files whose fields are wrong in ways the file format cannot see.

Negative ``ray_color`` weights, a file holding both layouts (``ray_*`` and ``rays``), and
data compressed with an HDF5 filter or a zarr codec that is not installed: each is refused
in one line naming the file, the field and the value, by ``load`` (in memory), by the
streaming reader (chunk by chunk) and by the command line (exit 2). The hostile-input table
in ``tests/README.md`` lists them.
"""

from __future__ import annotations

import json
import re

import h5py
import numpy as np
import pytest
import scipy.io
import zarr

from compare.cli import main
from paraxial.lightfield import LightField, LightFieldFileError, load
from paraxial.lightfield.stream import ChunkedSource, open_lightfield
from paraxial.lightfield.stream_write import write_zarr

NAMES = ("ray_x", "ray_y", "ray_theta_x", "ray_theta_y")
N = 1000
FORMATS = ("mat-v5", "mat-v7.3", "npz", "zarr")


def _arrays(n: int = N, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    out = {k: rng.normal(0, 4e-3 if "theta" not in k else 0.05, n).astype(np.float32)
           for k in NAMES}
    out["ray_color"] = rng.random((3, n), dtype=np.float32)
    return out


def _write(fmt: str, d, arrays: dict[str, np.ndarray]):
    """``arrays`` (logical shapes: ``(N,)`` vectors, ``(3, N)``, ``(4, N)``) as a file."""
    row = {k: (a[None, :] if a.ndim == 1 else a) for k, a in arrays.items()}
    if fmt == "mat-v5":
        path = d / "lf.mat"
        scipy.io.savemat(path, row, format="5")
    elif fmt == "mat-v7.3":
        path = d / "lf73.mat"
        with h5py.File(path, "w") as f:
            for k, a in row.items():          # MATLAB is column-major: m×n stored as n×m
                f[k] = np.ascontiguousarray(a.T)
    elif fmt == "npz":
        path = d / "lf.npz"
        np.savez(path, **arrays)
    else:
        path = d / "lf.zarr"
        g = zarr.open_group(path, mode="w")
        every = {"write_empty_chunks": True}
        for k, a in arrays.items():
            chunks = (100,) if a.ndim == 1 else (a.shape[0], 100)
            g.create_array(k, data=a, chunks=chunks, config=every)
    return path


def _readers(fmt: str):
    """Each way of reading a file of ``fmt``: whole, and streamed in chunks of 200 rays."""
    out = []
    if fmt != "zarr":
        out.append(load)
    if fmt != "mat-v5":
        out.append(lambda p, **kw: ChunkedSource(p, chunk_rays=200, **kw))
    return out


def _cli_one_line(path, tmp_path, capsys, text: str) -> None:
    assert main(["lightfield", str(path), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert path.name in err and text in err, err


# ------------------------------------------------------------------ negative colour weights


@pytest.mark.parametrize("fmt", FORMATS)
def test_negative_colour_weights_are_refused_naming_count_and_first_ray(tmp_path, fmt):
    arrays = _arrays()
    arrays["ray_color"][1, 250] = -0.5           # the first, in ray order
    arrays["ray_color"][0, 700] = -1e-3
    arrays["ray_color"][2, 700] = -2.0
    arrays["ray_color"][0, 100] = -0.0           # not negative
    arrays["ray_color"][:, 101] = 0.0
    path = _write(fmt, tmp_path, arrays)
    for read in _readers(fmt):
        for invalid in ("raise", "drop"):        # not NaN/inf: "drop" does not drop them
            with pytest.raises(LightFieldFileError) as err:   # were read silently
                read(path, invalid=invalid)
            msg = str(err.value)
            assert "\n" not in msg and path.name in msg
            assert "ray_color has 3 negative value(s) (first at ray 250, G channel" in msg
            assert "-0.5" in msg
            if read is not load:                 # the stream names the chunk it read
                assert "in the chunk of rays 200-399" in msg


@pytest.mark.parametrize("fmt", ["npz", "zarr"])
def test_colour_weights_of_zero_and_nan_colour_behave_as_before(tmp_path, fmt):
    arrays = _arrays()
    arrays["ray_color"][:, 5] = [0.0, -0.0, 0.0]
    ok = _write(fmt, tmp_path, arrays)
    for read in _readers(fmt):
        got = read(ok)
        assert len(got) == N
    arrays["ray_color"][2, 9] = np.nan           # NaN colour: refused (or dropped) already
    (tmp_path / "nan").mkdir()
    bad = _write(fmt, tmp_path / "nan", arrays)
    for read in _readers(fmt):
        with pytest.raises(LightFieldFileError,
                           match=r"1 of 1000 rays have NaN/inf .*ray 9: ray_color\[2\] = nan\)"):
            read(bad)
        assert len(read(bad, invalid="drop")) == N - 1


@pytest.mark.parametrize("fmt", ["mat-v7.3", "npz", "zarr"])
@pytest.mark.parametrize("layout", ["course", "rays"])
def test_nan_ray_refusal_names_the_field_and_value_of_the_first(tmp_path, fmt, layout):
    a = _arrays()
    a["ray_theta_y"][420] = -np.inf                # the first bad ray: θy, row 3 of rays
    a["ray_x"][600] = np.nan
    a["ray_color"][0, 800] = np.inf
    if layout == "rays":
        a = {"rays": np.stack([a["ray_x"], a["ray_theta_x"], a["ray_y"], a["ray_theta_y"]])}
    field = "ray_theta_y" if layout == "course" else "rays[3]"
    path = _write(fmt, tmp_path, a)
    n_bad = 3 if layout == "course" else 2
    for read in _readers(fmt):                    # was: the ray's index only
        with pytest.raises(LightFieldFileError,
                           match=rf"{n_bad} of 1000 rays have NaN/inf coordinates or colour "
                                 rf"\(first at ray 420: {re.escape(field)} = -inf\)"):
            read(path)


def test_light_field_from_arrays_refuses_negative_colour():
    a = _arrays(10)
    a["ray_color"][0, 3] = -1.0
    with pytest.raises(ValueError, match=r"memory: ray_color has 1 negative .*ray 3, R channel"):
        LightField.from_arrays(*(a[k] for k in NAMES), a["ray_color"])


def test_cli_negative_colour_exit_2_one_line(tmp_path, capsys):
    arrays = _arrays()
    arrays["ray_color"][0, 7] = -3.0
    path = _write("npz", tmp_path, arrays)
    _cli_one_line(path, tmp_path, capsys, "ray_color has 1 negative value(s)")


# ------------------------------------------------------------------ two layouts in one file


def _both(with_coords: bool = True) -> dict[str, np.ndarray]:
    a = _arrays()
    rays = np.stack([a["ray_x"], a["ray_theta_x"], a["ray_y"], a["ray_theta_y"]])
    if not with_coords:                           # colour beside the 4×N matrix only
        a = {"ray_color": a["ray_color"]}
    return a | {"rays": rays}


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("with_coords", [True, False])
def test_file_with_both_layouts_is_refused_naming_both(tmp_path, fmt, with_coords):
    path = _write(fmt, tmp_path, _both(with_coords))
    named = "ray_x, ray_y, ray_theta_x, ray_theta_y, ray_color" if with_coords else "ray_color"
    for read in _readers(fmt):                   # was: ray_* (or rays) read without a word
        with pytest.raises(LightFieldFileError) as err:
            read(path)
        msg = str(err.value)
        assert "\n" not in msg and path.name in msg
        assert f"holds both {named} and a 4×N 'rays' matrix" in msg
        assert "save the file again with only one of them" in msg
    if fmt != "mat-v5":
        with pytest.raises(LightFieldFileError, match="holds both"):
            open_lightfield(path, memory_budget=1)


def test_cli_both_layouts_exit_2_one_line(tmp_path, capsys):
    path = _write("mat-v5", tmp_path, _both())
    _cli_one_line(path, tmp_path, capsys, "'rays' matrix")


# ------------------------------------------------------------------ filters not installed


def _unknown_filter(path, code: int):
    """An HDF5 file whose ``ray_theta_x`` is compressed with filter ``code``, which this
    HDF5 cannot run.

    h5py refuses to create a dataset with a filter that is not available unless
    ``allow_unknown_filter=True``; even then, HDF5 skips an unavailable optional filter when
    it writes (and marks the chunk so, which reads back fine). ``write_direct_chunk`` with
    ``filter_mask=0`` stores bytes as if the filter had run, as a file written where the
    filter is installed (hdf5plugin's Blosc, say) holds them: reading needs the filter."""
    a = _arrays()
    with h5py.File(path, "w") as f:
        for k in NAMES:
            if k != "ray_theta_x":
                f[k] = a[k][:, None]
                continue
            ds = f.create_dataset(k, shape=(N, 1), dtype="<f4", chunks=(250, 1),
                                  compression=code, allow_unknown_filter=True)
            for i in range(N // 250):
                ds.id.write_direct_chunk((250 * i, 0), a[k][250 * i:250 * (i + 1)].tobytes(),
                                         filter_mask=0)
    return path


@pytest.mark.parametrize(("code", "name"), [(32001, " (Blosc)"), (32015, " (Zstandard)"),
                                            (39999, "")])
def test_hdf5_filter_not_installed_is_named_not_called_corrupt(tmp_path, code, name):
    if h5py.h5z.filter_avail(code):
        pytest.skip(f"HDF5 filter {code} is installed here (hdf5plugin loaded)")
    path = _unknown_filter(tmp_path / "blosc.mat", code)
    with h5py.File(path) as f, pytest.raises(OSError):    # what the readers saw: "corrupt"
        f["ray_theta_x"][()]
    want = (f"blosc.mat: ray_theta_x is compressed with HDF5 filter {code}{name}, which is "
            f"not installed here; install hdf5plugin or re-save the file without it")
    for read in (load, ChunkedSource, lambda p: open_lightfield(p, memory_budget=1)):
        with pytest.raises(LightFieldFileError) as err:
            read(path)
        assert str(err.value).endswith(want) and "corrupt" not in str(err.value)


def test_cli_hdf5_filter_not_installed_exit_2_one_line(tmp_path, capsys):
    if h5py.h5z.filter_avail(32001):
        pytest.skip("HDF5 filter 32001 is installed here (hdf5plugin loaded)")
    path = _unknown_filter(tmp_path / "b.mat", 32001)
    _cli_one_line(path, tmp_path, capsys, "HDF5 filter 32001 (Blosc), which is not installed")


def _zarr_store(path, fmt: int):
    a = _arrays()
    g = zarr.open_group(path, mode="w", zarr_format=fmt)
    for k in NAMES:
        g.create_array(k, data=a[k], chunks=(100,), config={"write_empty_chunks": True})
    return path


def _zfpy_missing() -> bool:
    try:
        import zfpy  # noqa: F401
    except ImportError:
        return True
    return False


@pytest.mark.filterwarnings("ignore:Numcodecs codecs are not in the Zarr")
@pytest.mark.parametrize(("fmt", "codec", "codecs"), [
    (3, "no-such-codec", [{"name": "bytes", "configuration": {"endian": "little"}},
                          {"name": "no-such-codec"}]),           # refused on opening
    (3, "zfpy", [{"name": "numcodecs.zfpy", "configuration": {"mode": 4}}]),  # on decoding
    (2, "zfpy", {"id": "zfpy", "mode": 4}),
])
def test_zarr_codec_not_installed_is_named_not_called_corrupt(tmp_path, fmt, codec, codecs):
    if codec == "zfpy" and not _zfpy_missing():
        pytest.skip("zfpy is installed here")
    store = _zarr_store(tmp_path / "lf.zarr", fmt)
    meta = store / "ray_y" / ("zarr.json" if fmt == 3 else ".zarray")
    doc = json.loads(meta.read_text())
    doc["codecs" if fmt == 3 else "compressor"] = codecs
    meta.write_text(json.dumps(doc))
    want = (f"lf.zarr: ray_y/{meta.name} names the codec '{codec}', which is not installed "
            f"here")
    for read in (ChunkedSource, open_lightfield):   # was: "truncated or corrupt" or "not
        with pytest.raises(LightFieldFileError) as err:      # zarr array metadata"
            read(store)
        msg = str(err.value)
        assert want in msg and "corrupt" not in msg and "\n" not in msg, msg


def test_zarr_writer_stores_read_back_with_their_colour(tmp_path):
    """Control: the zarr stores raycheck writes (non-negative colour, one layout) read."""
    a = _arrays()
    from paraxial.bundle import RayBundle

    b = RayBundle(*(a[k] for k in NAMES), color=a["ray_color"])
    store = write_zarr(tmp_path / "w.zarr", [b], N, color=True, zarr_chunk=300)
    got = ChunkedSource(store, chunk_rays=200).to_lightfield()
    np.testing.assert_array_equal(got.rays.color, a["ray_color"])


def _patch_member(path, member: bytes, *, method: int | None = None, flags: int = 0) -> None:
    """Set the compression method (and OR ``flags`` into the flag bits) of ``member`` in both
    its local header and the central directory, as another zip tool would have written
    them (``zipfile`` takes the central directory's; numpy's writer uses stored, 0)."""
    import struct

    b = bytearray(path.read_bytes())
    for sig, name_len, name_at, flag_at, method_at in ((b"PK\x03\x04", 26, 30, 6, 8),
                                                       (b"PK\x01\x02", 28, 46, 8, 10)):
        i = b.find(sig)
        while i >= 0:
            n = struct.unpack_from("<H", b, i + name_len)[0]
            if bytes(b[i + name_at:i + name_at + n]) == member:
                if method is not None:
                    struct.pack_into("<H", b, i + method_at, method)
                old = struct.unpack_from("<H", b, i + flag_at)[0]
                struct.pack_into("<H", b, i + flag_at, old | flags)
            i = b.find(sig, i + 4)
    path.write_bytes(bytes(b))


@pytest.mark.parametrize(("method", "flags", "want"), [
    (93, 0, "ray_y.npy is compressed with zip method 93 (Zstandard), which this Python "
            "cannot decompress"),
    (9, 0, "ray_y.npy is compressed with zip method 9 (Deflate64)"),
    (None, 1, "ray_y.npy is encrypted; raycheck reads no password-protected archives"),
])
def test_npz_member_zipfile_cannot_decompress_is_named_not_called_corrupt(tmp_path, method,
                                                                          flags, want):
    import zipfile

    if method is not None and method == getattr(zipfile, "ZIP_ZSTANDARD", None):
        pytest.skip("this Python's zipfile reads Zstandard")
    a = _arrays()
    del a["ray_color"]
    path = _write("npz", tmp_path, a)
    _patch_member(path, b"ray_y.npy", method=method, flags=flags)
    for read in _readers("npz"):      # was: "truncated or corrupt .npz file (NotImplemented...
        with pytest.raises(LightFieldFileError) as err:
            read(path)
        assert want in str(err.value) and "corrupt" not in str(err.value)
