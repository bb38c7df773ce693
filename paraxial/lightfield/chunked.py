"""Lazy column readers for light-field files: HDF5 (MATLAB v7.3), ``.npz`` and zarr.

Each backend opens a file without reading its ray data and hands out :class:`Column` objects:
one per ray coordinate (or colour channel) with :meth:`Column.read` returning rays
``[start, stop)`` as float32. Shapes are *logical* ones, as :func:`paraxial.lightfield.load`
sees them: HDF5 datasets are transposed back from MATLAB's column-major order (an ``m×n``
matrix is an ``n×m`` dataset), ``.npz`` members and zarr arrays are taken as stored.

``.npz`` members are read through :mod:`zipfile` streams (one per contiguous run of values),
so stored and deflate-compressed archives both work without loading a member whole; reads at
increasing offsets only move forward.
"""

from __future__ import annotations

import math
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..limits import ResourceLimitError, check_expansion
from .field_checks import COLOR_NAME, COURSE_NAMES, RAYS_NAME, _wanted
from .file_checks import LightFieldFileError, as_float32, check_zip_member, shown
from .store_checks import StoreListing, check_zarr_array, hdf5_dataset

#: Raw reader of one array: ``(start, stop) -> (k, stop - start)`` values along the ray axis.
Reader = Callable[[int, int], NDArray[Any]]


@dataclass(frozen=True)
class Column:
    """One ray coordinate (or colour channel) of a file: ``read(start, stop)`` -> float32."""

    name: str
    n: int
    reader: Reader
    row: int
    path: Path
    #: Rays per storage unit along the ray axis that a read decodes whole (a zarr chunk, a
    #: filtered HDF5 chunk): reading any ray of a unit costs the whole unit. 0 where a read
    #: of rays ``[start, stop)`` costs only those rays (uncompressed HDF5, ``.npz``).
    unit: int = 0

    def read(self, start: int, stop: int) -> NDArray[np.float32]:
        """Rays ``[start, stop)`` of this column as float32 (finite float64 values beyond
        float32's range are refused by name, as ``load`` refuses them)."""
        raw = np.asarray(self.reader(start, stop)[self.row])
        try:
            return as_float32(self.name, raw, self.path)
        except LightFieldFileError as exc:
            raise LightFieldFileError(f"{exc} (index counted from ray {start}, where this "
                                      f"chunk starts)") from None


@dataclass(frozen=True)
class ArrayInfo:
    """Logical shape and dtype of one stored array, and its raw reader."""

    shape: tuple[int, ...]
    dtype: np.dtype
    reader_for_axis: Callable[[int], Reader]
    #: The storage unit (rays) along a logical axis, as :attr:`Column.unit`.
    unit_for_axis: Callable[[int], int] = lambda axis: 0


# ------------------------------------------------------------------------------ layouts


def _last_read(reader: Reader) -> Reader:
    """``reader`` remembering its last block: the rows of one array (colour channels, the
    4×N matrix) are read once per block, not once per row."""
    last: dict[tuple[int, int], NDArray[Any]] = {}

    def read(start: int, stop: int) -> NDArray[Any]:
        if (start, stop) not in last:
            last.clear()
            last[start, stop] = reader(start, stop)
        return last[start, stop]
    return read


def _ray_axis(name: str, shape: tuple[int, ...], p: Path) -> int:
    """Axis of a logical 1×N / N×1 vector that runs over the rays."""
    if len(shape) == 1:
        return 0
    if len(shape) == 2 and min(shape) <= 1:
        return 1 if shape[0] == 1 else 0
    raise LightFieldFileError(f"{p}: {name} must be 1×N or N×1, got shape {shape}")


def _numeric(name: str, info: ArrayInfo, p: Path) -> None:
    if info.dtype.kind not in "fiu":
        raise LightFieldFileError(f"{p}: {name} must be numeric, got dtype {info.dtype}")


def columns(arrays: dict[str, ArrayInfo], p: Path) -> tuple[str, list[Column], list[Column]]:
    """``(layout, [x, y, θx, θy], colour columns)`` of a file's arrays, checked as ``load``
    checks them (same layouts, shapes, lengths and messages)."""
    if all(n in arrays for n in COURSE_NAMES):
        cols = []
        for name in COURSE_NAMES:
            info = arrays[name]
            _numeric(name, info, p)
            axis = _ray_axis(name, info.shape, p)
            cols.append(Column(name, info.shape[axis] if info.shape else 0,
                               info.reader_for_axis(axis), 0, p, info.unit_for_axis(axis)))
        lengths = {c.name: c.n for c in cols}
        if len(set(lengths.values())) != 1:
            raise LightFieldFileError(f"{p}: mismatched lengths {lengths}")
        n = cols[0].n
        color: list[Column] = []
        if COLOR_NAME in arrays:
            info = arrays[COLOR_NAME]
            shape = info.shape
            if len(shape) == 2 and shape == (n, 3) and n != 3:
                axis = 0
            elif shape == (3, n):
                axis = 1
            else:
                raise LightFieldFileError(
                    f"{p}: {COLOR_NAME} must be 3×{n} (one RGB column per ray), got shape "
                    f"{shape}")
            _numeric(COLOR_NAME, info, p)
            reader = _last_read(info.reader_for_axis(axis))
            unit = info.unit_for_axis(axis)
            color = [Column(COLOR_NAME, n, reader, k, p, unit) for k in range(3)]
        return "course", cols, color
    if RAYS_NAME in arrays:
        info = arrays[RAYS_NAME]
        shape = info.shape
        if len(shape) != 2 or 4 not in shape:
            raise LightFieldFileError(
                f"{p}: {RAYS_NAME} must be 4×N with rows [x; theta_x; y; theta_y], got shape "
                f"{shape}")
        _numeric(RAYS_NAME, info, p)
        axis = 1 if shape[0] == 4 else 0
        reader = _last_read(info.reader_for_axis(axis))
        n = shape[axis]
        rows = {"ray_x": 0, "ray_theta_x": 1, "ray_y": 2, "ray_theta_y": 3}
        unit = info.unit_for_axis(axis)
        return "rays", [Column(RAYS_NAME, n, reader, rows[name], p, unit)
                        for name in COURSE_NAMES], []
    # ``arrays`` holds only the wanted names: "holds: nothing" was said of files holding x, y
    found = (f"the file holds: {', '.join(sorted(arrays))}" if arrays
             else "the file holds none of these")
    raise LightFieldFileError(
        f"{p}: no light field: expected {', '.join(COURSE_NAMES)} (+ optional {COLOR_NAME}) "
        f"or a 4×N matrix '{RAYS_NAME}'; {found}")


def _declared(p: Path, name: str, shape: tuple[int, ...], itemsize: int,
              stored_bytes: int) -> None:
    """Refuse a declaration no array can hold, or far past the bytes that store it (a
    streamed file may exceed the memory budget, so that budget is not checked here)."""
    n = math.prod(int(s) for s in shape)
    what = f"{shown(p)}: {name} declares {n:.3g} elements ({'×'.join(map(str, shape))})"
    if n > 2**62:
        raise ResourceLimitError(f"{what}, more than any array can hold")
    check_expansion(what, n * itemsize, stored_bytes)


def _slicing_reader(arr: Any, axis: int, ndim: int) -> Reader:
    """Reader of an h5py/zarr/NumPy array sliced along logical ``axis``."""
    def read(start: int, stop: int) -> NDArray[Any]:
        if ndim == 1:
            return np.asarray(arr[start:stop])[None, :]
        if axis == 0:
            return np.asarray(arr[start:stop, :]).T
        return np.asarray(arr[:, start:stop])
    return read


# ------------------------------------------------------------------------------ HDF5


def hdf5_arrays(f: Any, p: Path, stored_bytes: int) -> dict[str, ArrayInfo]:
    """Arrays of an open h5py file (logical shapes: MATLAB's, i.e. datasets transposed).

    Datasets whose data live in another file are refused
    (:func:`~paraxial.lightfield.store_checks.hdf5_dataset`), and so are declarations far past
    ``stored_bytes``, the file's size (:func:`~paraxial.limits.check_expansion`)."""
    out = {}
    for name in _wanted(list(f.keys()), p):
        ds = hdf5_dataset(f, name, p)
        if ds.attrs.get("MATLAB_empty", 0):
            raise LightFieldFileError(f"{p}: the light field holds no rays")
        _declared(p, name, ds.shape, ds.dtype.itemsize, stored_bytes)
        raw_ndim = len(ds.shape)
        shape = tuple(reversed(ds.shape))

        def for_axis(axis: int, ds=ds, raw_ndim=raw_ndim) -> Reader:
            # logical axis a is raw axis (ndim - 1 - a); the raw reader returns (k, m) in raw
            # terms, which for a transposed 2-D array is already (k, m) in logical terms
            return _slicing_reader(ds, raw_ndim - 1 - axis if raw_ndim == 2 else 0, raw_ndim)

        def unit_for_axis(axis: int, ds=ds, raw_ndim=raw_ndim) -> int:
            # a filtered (compressed, shuffled, checksummed) chunk is decoded whole; an
            # uncompressed one is read in part
            if ds.chunks is None or not (ds.compression or ds.shuffle or ds.fletcher32
                                         or ds.scaleoffset is not None
                                         or getattr(ds, "_filters", None)):
                return 0
            return int(ds.chunks[raw_ndim - 1 - axis if raw_ndim == 2 else 0])

        out[name] = ArrayInfo(shape, ds.dtype, for_axis, unit_for_axis)
    return out


# ------------------------------------------------------------------------------ zarr


def zarr_arrays(group: Any, p: Path, listing: StoreListing) -> dict[str, ArrayInfo]:
    """Arrays of an open zarr group (logical shape = stored shape), each checked against the
    store's ``listing`` (:func:`~paraxial.lightfield.store_checks.check_zarr_array`).

    Only the ray arrays the listing shows are opened, by name: zarr is never asked to list
    the group (which opens every member, and logs a traceback for each that is not a zarr
    node). Metadata zarr cannot use is refused naming its file; a chunk that cannot be
    decoded is named when it is read (:func:`_zarr_reader`).
    """
    out = {}
    for name in _wanted(listing.array_names(), p):
        meta = listing.metadata_file(name)
        try:
            arr = group[name]
        except Exception as exc:
            codec = missing_codec(exc)
            if codec is not None:
                raise codec_error(p, meta, codec) from None
            raise LightFieldFileError(f"{shown(p)}: {meta} is not zarr array metadata "
                                      f"({type(exc).__name__}: {exc})") from None
        if not hasattr(arr, "dtype"):
            raise LightFieldFileError(f"{shown(p)}: {name} is a zarr group, not an array")
        check_zarr_array(arr, name, listing)
        # zarr decodes a (inner) chunk whole, whatever part of it is read
        out[name] = ArrayInfo(tuple(arr.shape), np.dtype(arr.dtype),
                              lambda axis, arr=arr, name=name: _zarr_reader(arr, axis, name, p),
                              lambda axis, arr=arr: int(arr.chunks[axis]))
    return out


def _zarr_reader(arr: Any, axis: int, name: str, p: Path) -> Reader:
    """:func:`_slicing_reader` of a zarr array whose decoding errors name the chunk files
    (storage chunks: shards where the array is sharded) that hold the rays read."""
    raw = _slicing_reader(arr, axis, arr.ndim)
    stored = getattr(arr, "shards", None) or arr.chunks

    def read(start: int, stop: int) -> NDArray[Any]:
        try:
            return raw(start, stop)
        except Exception as exc:
            codec = missing_codec(exc)  # zarr builds numcodecs' codecs only when decoding
            if codec is not None:
                raise codec_error(p, f"{arr.path}/{_metadata_name(arr)}", codec) from None
            key, why = _bad_chunk(arr, axis, start, stop, stored[axis]) or ("", exc)
            where = f"chunk {key}" if key else f"rays {start}-{stop - 1}"
            raise LightFieldFileError(
                f"{shown(p)}: {name}: {where} cannot be decoded ({type(why).__name__}: "
                f"{why}); the store is truncated or corrupt") from None
    return read


def missing_codec(exc: BaseException) -> str | None:
    """The codec named by zarr's or numcodecs' ``UnknownCodecError`` in ``exc`` or its
    causes (a codec zarr has no implementation of here), or ``None``."""
    seen: set[int] = set()
    at: BaseException | None = exc
    while at is not None and id(at) not in seen:
        seen.add(id(at))
        if type(at).__name__ == "UnknownCodecError":
            codec = getattr(at, "codec_id", None)          # numcodecs: the id, quoted
            cause = at.__cause__
            if codec is None and isinstance(cause, KeyError) and cause.args:
                codec = cause.args[0]                      # zarr: the KeyError of its registry
            return str(codec if codec is not None else at).strip("'\"")
        at = at.__cause__ or at.__context__
    return None


def codec_error(p: Path, meta: str, codec: str) -> LightFieldFileError:
    """The one-line refusal of a zarr array whose metadata file ``meta`` names ``codec``,
    which is not installed."""
    return LightFieldFileError(
        f"{shown(p)}: {meta} names the codec {codec!r}, which is not installed here; install "
        f"the package that provides it (numcodecs' optional codecs, a zarr codec plugin) or "
        f"re-save the store without it")


def _metadata_name(arr: Any) -> str:
    return "zarr.json" if getattr(arr.metadata, "zarr_format", 3) == 3 else ".zarray"


def _bad_chunk(arr: Any, axis: int, start: int, stop: int, size: int
               ) -> tuple[str, Exception] | None:
    """The first storage chunk of rays ``[start, stop)`` that fails to decode, read alone,
    as ``(key, error)``; ``None`` if each decodes alone."""
    meta = arr.metadata
    for c in meta.chunk_grid.all_chunk_coords(arr.shape):
        if start // size <= c[axis] <= (stop - 1) // size:
            s = slice(c[axis] * size, min((c[axis] + 1) * size, arr.shape[axis]))
            try:
                arr[(s,) if arr.ndim == 1 else ((slice(None), s) if axis else (s, slice(None)))]
            except Exception as exc:
                return f"{arr.path}/{meta.encode_chunk_key(c)}", exc
    return None


# ------------------------------------------------------------------------------ npz


class _NpyMember:
    """One ``.npy`` member of a zip archive, read in contiguous runs through forward streams."""

    def __init__(self, zf: zipfile.ZipFile, member: str, p: Path) -> None:
        self.zf, self.member = zf, member
        with zf.open(member) as fh:
            try:
                version = np.lib.format.read_magic(fh)
                read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                               else np.lib.format.read_array_header_2_0)
                shape, fortran, dtype = read_header(fh)
            except ValueError as exc:
                raise LightFieldFileError(f"{p}: corrupt .npz member {member} ({exc})") from exc
            self.offset = fh.tell()
        if dtype.hasobject:
            raise LightFieldFileError(f"{p}: {member} holds Python objects, not numbers")
        self.shape, self.fortran, self.dtype = tuple(shape), fortran, dtype
        self._streams: dict[int, Any] = {}

    def _bytes(self, stream: int, start: int, count: int) -> NDArray[Any]:
        """``count`` values from value offset ``start`` through stream number ``stream``."""
        fh = self._streams.get(stream)
        pos = self.offset + start * self.dtype.itemsize
        if fh is None or fh.tell() > pos:
            if fh is not None:
                fh.close()
            fh = self._streams[stream] = self.zf.open(self.member)
        fh.seek(pos)
        nbytes = count * self.dtype.itemsize
        buf = fh.read(nbytes)
        if len(buf) != nbytes:
            raise LightFieldFileError(f"truncated .npz member {self.member}")
        return np.frombuffer(buf, dtype=self.dtype)

    def reader(self, axis: int) -> Reader:
        """Reader along logical ``axis`` (stored layout: C or Fortran order)."""
        shape = self.shape
        if len(shape) <= 1:
            return lambda s, e: self._bytes(0, s, e - s)[None, :]
        # is the ray axis the fast (contiguous) one in memory?
        fast = (axis == 1) != self.fortran
        k = shape[1 - axis]
        n = shape[axis]
        if fast:                    # k contiguous runs of n values, one stream each
            return lambda s, e: np.stack([self._bytes(r, r * n + s, e - s) for r in range(k)])
        # interleaved: rays [s, e) are the values [s*k, e*k)
        return lambda s, e: self._bytes(0, s * k, (e - s) * k).reshape(e - s, k).T

    def close(self) -> None:
        """Close the open member streams."""
        for fh in self._streams.values():
            fh.close()
        self._streams.clear()


def npz_arrays(zf: zipfile.ZipFile, p: Path) -> tuple[dict[str, ArrayInfo], list[_NpyMember]]:
    """Arrays of an open ``.npz`` archive and the members to close afterwards."""
    members = {n[:-4]: n for n in zf.namelist() if n.endswith(".npy")}
    out, opened = {}, []
    for name in _wanted(list(members), p):
        check_zip_member(p, zf.getinfo(members[name]))
        m = _NpyMember(zf, members[name], p)
        opened.append(m)
        _declared(p, name, m.shape, m.dtype.itemsize, zf.getinfo(members[name]).compress_size)
        out[name] = ArrayInfo(m.shape, m.dtype, m.reader)
    return out, opened
