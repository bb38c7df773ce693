"""Checks of HDF5 datasets and zarr stores before their ray data are read.

A light-field file must hold its rays itself. HDF5 can point elsewhere — a dataset in
*external storage* (raw bytes in another file), a *virtual* dataset (a view of datasets in
other files) or an *external link* (the name resolves in another file) — and a zarr store is
a folder whose chunk files may be symbolic links out of it, device files or named pipes
(a read that never returns). Each is refused by name before anything is decoded, and so
is a dataset compressed with an HDF5 filter this HDF5 cannot run (named, with its id).

Declared sizes are checked against the bytes that can hold them (``paraxial.limits``'s
:func:`~paraxial.limits.check_expansion`): the whole file for HDF5, the array's own folder
for zarr. A zarr chunk that is not on disk reads as the fill value (zeros: rays at the
origin, an extra "picture"); it is refused, naming the array and the chunk.

:func:`store_listing` walks a zarr store once (each regular file's size, modification time,
inode and device); that listing is also the store's identity between the passes of the
streaming reader (:func:`identity`).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import stat
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..limits import ResourceLimitError, check_expansion, check_memory
from ..user_files import file_identity
from .file_checks import LightFieldFileError, kind_of, shown

ZARR_METADATA = ("zarr.json", ".zarray", ".zgroup", ".zattrs")
"""Names of the JSON metadata files of zarr formats 3 and 2."""
JSON_BYTES_PER_BYTE = 32
"""Peak memory of parsing a JSON file, per byte: measured with :mod:`tracemalloc` on 1-2 MB
documents, 2 (one long string) to 23 (a list of empty lists) B/B; the decoded text and
zarr's own parse of the same file come on top. Rounded up."""
ARRAY_METADATA = ("zarr.json", ".zarray")
"""Names of the files that make a folder a zarr array (formats 3 and 2)."""


# ------------------------------------------------------------------------------ HDF5


def hdf5_dataset(f: Any, name: str, p: Path) -> Any:
    """The dataset ``name`` of the open h5py file ``f``, refused when its data live elsewhere.

    Raises
    ------
    LightFieldFileError
        ``name`` is an external (or user-defined) link, a group, a virtual dataset or a
        dataset in external storage; the message names the dataset, the file and where the
        data would come from.
    """
    import h5py

    link = f.get(name, getlink=True)
    if isinstance(link, h5py.ExternalLink):
        raise LightFieldFileError(
            f"{p}: {name} is an external link to {link.path!r} in {link.filename!r}; "
            f"raycheck reads ray data only from the file it is given")
    if not isinstance(link, h5py.HardLink | h5py.SoftLink):
        raise LightFieldFileError(f"{p}: {name} is a {type(link).__name__}, not a dataset")
    ds = f[name]
    if not isinstance(ds, h5py.Dataset):
        raise LightFieldFileError(f"{p}: {name} is a {type(ds).__name__}, not a numeric "
                                  "matrix")
    if ds.is_virtual:
        files = sorted({vs.file_name for vs in ds.virtual_sources()})
        raise LightFieldFileError(
            f"{p}: {name} is a virtual dataset mapping data from {', '.join(files)}; "
            f"raycheck reads ray data only from the file it is given")
    if ds.external:
        files = sorted({os.fsdecode(e[0]) for e in ds.external})
        raise LightFieldFileError(
            f"{p}: {name} keeps its data in external storage ({', '.join(files)}); "
            f"raycheck reads ray data only from the file it is given")
    _check_filters(ds, name, p)
    return ds


HDF5_FILTERS = {1: "deflate", 2: "shuffle", 3: "fletcher32", 4: "szip", 5: "nbit",
                6: "scaleoffset", 305: "LZO", 307: "BZIP2", 32000: "LZF", 32001: "Blosc",
                32004: "LZ4", 32008: "bitshuffle", 32013: "zfp", 32015: "Zstandard",
                32017: "SZ", 32026: "Blosc2"}
"""Names of common HDF5 filter ids (HDF5's own 1-6 and registered third-party ones), for
the message about a filter that is not installed when the file names none."""


def _check_filters(ds: Any, name: str, p: Path) -> None:
    """Refuse a dataset whose filter pipeline holds a filter this HDF5 library cannot run.

    HDF5 reports such a read as a failure to open its plugin folder, which the readers
    would call a corrupt file; the filter is named instead (its id, and its name as the
    file records it, cut to 40 characters, or from :data:`HDF5_FILTERS`). ``hdf5plugin``,
    where installed, is imported first, so that its filters are available. A chunk written
    with an optional filter skipped would read without it; such a dataset is refused all
    the same."""
    from h5py import h5z

    dcpl = ds.id.get_create_plist()
    for i in range(dcpl.get_nfilters()):
        code, _, _, label = dcpl.get_filter(i)
        if h5z.filter_avail(code) or (_load_hdf5plugin() and h5z.filter_avail(code)):
            continue
        known = (label.decode("utf-8", "replace").strip("\x00 ")[:40]
                 or HDF5_FILTERS.get(code))
        raise LightFieldFileError(
            f"{p}: {name} is compressed with HDF5 filter {code}"
            f"{f' ({known})' if known else ''}, which is not installed here; install "
            f"hdf5plugin or re-save the file without it")


def _load_hdf5plugin() -> bool:
    """Import ``hdf5plugin`` where it is installed (it registers its filters with HDF5 on
    import); whether it is."""
    try:
        import hdf5plugin  # noqa: F401
    except ImportError:
        return False
    return True


# ------------------------------------------------------------------------------ zarr


@dataclass(frozen=True)
class StoreListing:
    """The regular files of a zarr store, by path relative to its root (``/``-separated).

    Attributes
    ----------
    root : Path
        The store's folder.
    files : dict
        ``relative path -> (size, mtime_ns, inode, device)``.
    """

    root: Path
    files: dict[str, tuple[int, int, int, int]] = field(default_factory=dict)

    def array_names(self) -> list[str]:
        """Names of the folders at the root that hold zarr array metadata."""
        return sorted({k.split("/")[0] for k in self.files
                       if k.count("/") == 1 and k.split("/")[1] in ARRAY_METADATA})

    def metadata_file(self, name: str) -> str:
        """The metadata file of the array ``name`` (relative path)."""
        return next((f"{name}/{m}" for m in ARRAY_METADATA if f"{name}/{m}" in self.files),
                    f"{name}/zarr.json")

    def bytes_under(self, prefix: str) -> int:
        """Bytes of the files under the folder ``prefix`` (relative to the root)."""
        head = prefix.rstrip("/") + "/" if prefix else ""
        return sum(v[0] for k, v in self.files.items() if k.startswith(head))


def store_listing(root: Path) -> StoreListing:
    """Walk the zarr store ``root``, refusing what no store may hold (see module notes).

    Raises
    ------
    LightFieldFileError
        A symbolic link whose target is outside the store (or missing, or a loop), a device
        file, named pipe or socket, or a metadata file that is not a JSON object (each named).
    """
    real_root = Path(os.path.realpath(root))
    out: dict[str, tuple[int, int, int, int]] = {}
    for folder, dirs, names in os.walk(root, onerror=_walk_error(root)):
        for name in dirs + names:
            full = Path(folder, name)
            rel = full.relative_to(root).as_posix()
            st = os.lstat(full)
            if stat.S_ISLNK(st.st_mode):
                st = _inside(full, real_root, root)
            if stat.S_ISDIR(st.st_mode):
                continue
            if not stat.S_ISREG(st.st_mode):
                raise LightFieldFileError(
                    f"{shown(root)}: {rel} is {kind_of(st.st_mode)}, not a chunk or metadata "
                    f"file; refusing to read it (it may never return)")
            out[rel] = file_identity(st)
            if name in ZARR_METADATA:
                _check_json(full, rel, root, st.st_size)
    return StoreListing(root, out)


def _walk_error(root: Path):
    def fail(exc: OSError) -> None:
        raise LightFieldFileError(f"{shown(root)}: cannot list {shown(exc.filename)} "
                                  f"({exc.strerror})")
    return fail


def _inside(link: Path, real_root: Path, root: Path) -> os.stat_result:
    """``stat`` of the target of the link ``link``, which must lie inside the store."""
    rel = link.relative_to(root).as_posix()
    try:
        target = Path(os.path.realpath(link, strict=True))
    except OSError as exc:
        raise LightFieldFileError(
            f"{shown(root)}: {rel} is a symbolic link to {shown(os.readlink(link))}, which "
            f"cannot be followed ({exc.strerror or exc})") from None
    if not target.is_relative_to(real_root):
        raise LightFieldFileError(
            f"{shown(root)}: {rel} is a symbolic link leaving the store (to {shown(target)}); "
            f"raycheck reads a store's data only from inside it")
    return os.stat(target)


def _check_json(full: Path, rel: str, root: Path, size: int) -> None:
    """Refuse a metadata file that is not a UTF-8 JSON object, naming it, or one whose
    parsing would take more than the memory budget (:data:`JSON_BYTES_PER_BYTE`)."""
    check_memory(f"{shown(root)}: {rel}, a zarr metadata file of {size} bytes",
                 size * JSON_BYTES_PER_BYTE)
    try:
        doc = json.loads(full.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        why = str(exc)[:120] if not isinstance(exc, RecursionError) else "nested too deeply"
        raise LightFieldFileError(f"{shown(root)}: {rel} is not valid JSON ({why})") from None
    if not isinstance(doc, dict):
        raise LightFieldFileError(f"{shown(root)}: {rel} must hold a JSON object, got "
                                  f"{type(doc).__name__}")


def check_zarr_array(arr: Any, name: str, listing: StoreListing) -> None:
    """Refuse an array declaring far more than its folder holds, or missing a chunk.

    Raises
    ------
    paraxial.limits.ResourceLimitError
        Declared bytes past :data:`~paraxial.limits.EXPANSION_LIMIT` times the bytes in the
        array's folder.
    LightFieldFileError
        A chunk (or shard) of the array's grid has no file: zarr would read it as the fill
        value.
    """
    root = shown(listing.root)
    meta = arr.metadata
    n = 1
    for s in arr.shape:
        n *= int(s)
    what = f"{root}: {name} declares {n:.3g} elements ({'×'.join(map(str, arr.shape))})"
    if n > 2**62:
        raise ResourceLimitError(f"{what}, more than any array can hold")
    prefix = arr.path
    check_expansion(what, n * arr.dtype.itemsize, listing.bytes_under(prefix))
    grid = meta.chunk_grid
    stored = getattr(arr, "shards", None) or arr.chunks
    if n and min(stored) < 1:
        raise LightFieldFileError(f"{root}: {listing.metadata_file(name)} declares chunks of "
                                  f"shape {tuple(stored)}; each side must be at least 1")
    blosc = _uses_blosc(meta)
    sharding = next((c for c in getattr(meta, "codecs", ()) or ()
                     if type(c).__name__ == "ShardingCodec"), None)
    # stops at the first chunk without a file, so at most one step more than the files
    for coords in grid.all_chunk_coords(arr.shape):
        key = f"{prefix}/{meta.encode_chunk_key(coords)}"
        if blosc and key in listing.files:
            _check_blosc_frame(listing, key)
        if sharding is not None and key in listing.files:
            _check_shard_index(listing, key, sharding, coords, arr.shape, stored)
        if key not in listing.files:
            raise LightFieldFileError(
                f"{root}: {name} has no chunk {key} (of {grid.get_nchunks(arr.shape)}); zarr "
                f"would read it as the fill value {meta.fill_value}, rays that were never "
                f"recorded (write stores with write_empty_chunks=True so that no chunk is "
                f"left out)")


def _uses_blosc(meta: Any) -> bool:
    """Whether the array's chunks are Blosc frames (format 2 compressor or format 3 codec)."""
    codecs = [getattr(meta, "compressor", None), *(getattr(meta, "codecs", None) or ())]
    return any(type(c).__name__ in ("Blosc", "BloscCodec") for c in codecs)


def _check_blosc_frame(listing: StoreListing, key: str) -> None:
    """Refuse a Blosc chunk file whose length is not the one its header records.

    Blosc decodes a frame cut short without an error, from memory past the end of the
    buffer: the rays read are whatever was there, and differ between passes. Its 16-byte
    header holds the frame's length at bytes 12-16 (little-endian)."""
    size = listing.files[key][0]
    with open(listing.root / key, "rb") as fh:
        head = fh.read(16)
    stored = int.from_bytes(head[12:16], "little") if len(head) == 16 else -1
    if stored != size:
        raise LightFieldFileError(
            f"{shown(listing.root)}: chunk {key} is {size} bytes but its Blosc header says "
            f"{stored if stored >= 0 else 'nothing (no header)'}; the chunk is truncated or "
            f"corrupt")


def _check_shard_index(listing: StoreListing, key: str, codec: Any, coords: tuple[int, ...],
                       shape: tuple[int, ...], shard: tuple[int, ...]) -> None:
    """Refuse a shard whose index has no entry for an inner chunk inside the array (read as
    the fill value, as a missing chunk file is) or points past the shard's end.

    The index is the shard's first or last ``16·n`` bytes (``n`` inner chunks in C order,
    each ``(offset, nbytes)`` as little-endian uint64; ``2**64 - 1`` twice for none), plus a
    4-byte CRC32C where the index codecs have one. Other index codecs are not read here."""
    names = [type(c).__name__ for c in codec.index_codecs]
    if names not in (["BytesCodec"], ["BytesCodec", "Crc32cCodec"]):
        return
    inner = tuple(int(c) for c in codec.chunk_shape)
    grid = [-(-int(s) // int(c)) for s, c in zip(shard, inner, strict=True)]
    n = math.prod(grid)
    size = listing.files[key][0]
    length = 16 * n + (4 if len(names) == 2 else 0)
    at = 0 if str(getattr(codec.index_location, "value", codec.index_location)) == "start" \
        else size - length
    with open(listing.root / key, "rb") as fh:
        fh.seek(max(at, 0))
        raw = fh.read(16 * n)
    if at < 0 or len(raw) != 16 * n:
        raise LightFieldFileError(f"{shown(listing.root)}: shard {key} is {size} bytes, too "
                                  f"short for its index of {n} chunks; it is truncated")
    entries = struct.unpack(f"<{2 * n}Q", raw)
    for i, inner_at in enumerate(itertools.product(*(range(g) for g in grid))):
        start = [c * s + k * q for c, s, k, q in zip(coords, shard, inner_at, inner,
                                                      strict=True)]
        off, nbytes = entries[2 * i], entries[2 * i + 1]
        if any(a >= int(d) for a, d in zip(start, shape, strict=True)):
            continue                                   # beyond the array: none expected
        if off == nbytes == 2**64 - 1:
            raise LightFieldFileError(
                f"{shown(listing.root)}: shard {key} has no inner chunk {inner_at} (elements "
                f"from {tuple(start)}); zarr would read it as the fill value, rays that were "
                f"never recorded (write with write_empty_chunks=True)")
        if off + nbytes > size:
            raise LightFieldFileError(f"{shown(listing.root)}: shard {key}'s inner chunk "
                                      f"{inner_at} ends past the shard's {size} bytes; it is "
                                      f"truncated")


# ------------------------------------------------------------------------------ identity


def identity(p: Path) -> tuple[Any, ...]:
    """What changes when the file (or zarr store) ``p`` is rewritten: size, ``mtime_ns``,
    inode and device of the file, or of every file of the store."""
    if p.is_dir():
        return tuple(sorted(store_listing(p).files.items()))
    return file_identity(os.stat(p))


def check_identity(p: Path, before: tuple[Any, ...]) -> None:
    """Refuse to go on reading ``p`` if it changed since ``before`` (:func:`identity`)."""
    try:
        now = identity(p)
    except (OSError, LightFieldFileError) as exc:
        raise LightFieldFileError(f"{shown(p)}: the light field changed while it was read "
                                  f"({exc}); refusing to mix data from two files") from None
    if now != before:
        raise LightFieldFileError(
            f"{shown(p)}: the light field was rewritten while it was read (its size, "
            f"modification time or inode changed between two passes); a result would mix "
            f"old and new rays, so reading stopped — run again once it is written")
