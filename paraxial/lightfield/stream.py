"""Light fields larger than memory: a file read lazily, chunk by chunk (:class:`ChunkedSource`).

A refocused image is a sum of per-chunk histograms (``bincount`` is additive), and the
finder's coarse levels use subsets of a few million rays, so neither needs the file in
memory. :class:`ChunkedSource` reads MATLAB v7.3 (HDF5), ``.npz`` and zarr files through
:mod:`paraxial.lightfield.chunked`:

- on opening, one pass checks every ray for NaN/inf exactly as
  :func:`~paraxial.lightfield.load` does (refuse the file, or drop and count them);
- :meth:`~ChunkedSource.chunks` yields the valid rays re-buffered into bundles of exactly
  :data:`~paraxial.lightfield.refocus.CHUNK_RAYS`, the chunks the in-memory refocus uses, so a
  streamed refocus adds the same histograms in the same order: its image is bit-identical;
- :meth:`~ChunkedSource.spread` reads :data:`SPREAD_BLOCKS` contiguous blocks spread evenly
  over the file, not the file; where a read decodes a storage unit whole (zarr chunks,
  filtered HDF5 chunks) it reads each unit the blocks touch once, so a subset never costs
  more than one pass.

Memory: one read chunk (``chunk_rays`` rays, 16 B each plus 12 B of colour) and its
re-buffered copy, plus whatever subsets the caller keeps. :func:`open_lightfield` picks
streaming when loading the file would take more than a memory budget.
"""

from __future__ import annotations

import math
import os
import stat
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..bundle import RayBundle
from ..limits import ResourceLimitError, check_count, check_expansion
from .chunked import Column, columns, hdf5_arrays, npz_arrays, zarr_arrays
from .field_checks import (
    COURSE_NAMES,
    _negative_color_error,
    _non_finite_error,
    first_non_finite,
    negative_colors,
)
from .file_checks import open_checked, path_stat, shown
from .io import Invalid, LightField, LightFieldFileError, load
from .refocus import CHUNK_RAYS
from .source import RaySource, spread_index
from .store_checks import check_identity, identity, store_listing

#: Rays per read from the file (4 × the refocus chunk: 28 MB with colour).
DEFAULT_CHUNK_RAYS = 4 * CHUNK_RAYS
#: Blocks a spread subset is read from: any of up to this many parts written one after
#: another (a picture at a time, say) still gets at least one block.
SPREAD_BLOCKS = 64
#: Default memory budget (bytes) above which :func:`open_lightfield` streams the file.
MEMORY_BUDGET = 2 * 1024**3


def file_format(path: str | os.PathLike[str]) -> str:
    """``"zarr"``, ``"npz"``, ``"mat-v7.3"`` or ``"mat-v5"`` (from the content, not the name)."""
    p = Path(path)
    st = path_stat(p)  # honest errors for links to nothing, loops, pipes and devices
    if stat.S_ISDIR(st.st_mode):
        if (p / "zarr.json").is_file() or (p / ".zgroup").is_file():
            return "zarr"
        raise LightFieldFileError(f"{p}: a directory, but not a zarr group")
    if st.st_size == 0:
        raise LightFieldFileError(f"{p}: the file is empty")
    with open_checked(p, st) as fh:
        head = fh.read(4)
    if head.startswith(b"PK"):
        return "npz"
    import h5py

    return "mat-v7.3" if h5py.is_hdf5(p) else "mat-v5"


class ChunkedSource(RaySource):
    """A light-field file read lazily in chunks (see the module notes).

    Parameters
    ----------
    path : path-like
        MATLAB v7.3 (HDF5), ``.npz`` file or zarr group directory.
    invalid : {"raise", "drop"}
        As for :func:`~paraxial.lightfield.load`.
    chunk_rays : int
        Rays per read.

    Attributes
    ----------
    rays_read_from_file : int
        Rays read from the file so far (each counted once per read, whatever the columns),
        the opening's NaN/inf scan included: over ``n_raw``, the passes over the file.
    storage_unit : int
        Rays of the largest storage unit a read decodes whole (a zarr chunk, a filtered HDF5
        chunk; :attr:`~paraxial.lightfield.chunked.Column.unit`), 0 where a read costs only
        the rays read. Reads are cut to whole units when a unit fits in ``chunk_rays``.
    """

    def __init__(self, path: str | os.PathLike[str], *, invalid: Invalid = "raise",
                 chunk_rays: int = DEFAULT_CHUNK_RAYS) -> None:
        if invalid not in ("raise", "drop"):
            raise ValueError(f"invalid must be 'raise' or 'drop', got {invalid!r}")
        if int(chunk_rays) < 1:
            raise ValueError(f"chunk_rays must be >= 1, got {chunk_rays!r}")
        self.path = Path(path)
        self.source = str(self.path)
        self.file_format = file_format(self.path)
        if self.file_format == "mat-v5":
            raise LightFieldFileError(
                f"{self.path}: MATLAB v5/v7 files cannot be read in chunks (save with -v7.3, "
                "or as .npz or zarr); paraxial.lightfield.load reads them whole")
        self.chunk_rays = int(chunk_rays)
        self.invalid = invalid
        self._identity = identity(self.path)
        with self._pass() as (layout, cols, color):
            self.layout = layout
            self.n_raw = cols[0].n
            self._has_color = bool(color)
            # the largest unit a read decodes whole (0: reads cost only the rays read)
            self.storage_unit = max(c.unit for c in cols + color)
        # one read chunk in memory (two copies while decoding, as declared_bytes)
        check_count(f"{self.source}: chunk_rays={self.chunk_rays} of {self.n_raw} rays: "
                    f"rays a read", min(self.chunk_rays, self.n_raw),
                    declared_bytes(1, self._has_color))
        if self.n_raw == 0:
            raise LightFieldFileError(f"{self.path}: the light field holds no rays")
        self.rays_read_from_file = 0
        self.n_dropped = self._scan()
        self.n_rays = self.n_raw - self.n_dropped

    # ---------------------------------------------------------------- the RaySource interface

    def __len__(self) -> int:
        return self.n_rays

    @property
    def has_color(self) -> bool:
        """True if the rays carry RGB weights."""
        return self._has_color

    @property
    def bytes_in_memory(self) -> int:
        """What :func:`~paraxial.lightfield.load` would hold for this file (two copies)."""
        return declared_bytes(self.n_raw, self._has_color)

    def chunks(self, *, color: bool) -> Iterator[RayBundle]:
        """Valid rays in file order, in bundles of exactly ``CHUNK_RAYS`` (the last shorter)."""
        use_color = color and self._has_color
        pending: list[list[NDArray]] = []
        count = 0
        for piece in self._pieces(self._all_ranges(), use_color):
            pending.append(piece)
            count += piece[0].size
            while count >= CHUNK_RAYS:
                joined = _join(pending)
                yield _bundle([a[:CHUNK_RAYS] for a in joined])
                pending = [[a[CHUNK_RAYS:] for a in joined]]
                count -= CHUNK_RAYS
        if count:
            yield _bundle(_join(pending))

    def spread(self, n: int) -> RayBundle:
        """About ``min(n, len)`` rays from :data:`SPREAD_BLOCKS` blocks spread over the file
        (fewer where invalid rays fell in them)."""
        n = max(int(n), 1)
        if 2 * n >= self.n_raw:              # most of the file: read it and stride
            allr = _join(list(self._pieces(self._all_ranges(), False)))
            return _bundle([np.array(a[spread_index(a.size, n)], copy=True) for a in allr])
        blocks = min(SPREAD_BLOCKS, n)
        length = math.ceil(n / blocks)
        starts = np.linspace(0, self.n_raw - length, blocks).round().astype(np.int64)
        ranges = [(int(s), int(s) + length) for s in starts]
        if 0 < self.storage_unit <= self.chunk_rays:
            got = self._blocks_by_unit(ranges)
        else:
            got = _join(list(self._pieces(ranges, False)))
        idx = spread_index(got[0].size, n)
        return _bundle([np.array(a[idx], copy=True) for a in got])

    # ---------------------------------------------------------------- reading

    def _pieces(self, ranges: list[tuple[int, int]], color: bool
                ) -> Iterator[list[NDArray[np.float32]]]:
        """Rays of each ``[start, stop)`` in ``ranges`` (increasing), invalid ones dropped,
        through one open file: (x, y, θx, θy [, r, g, b])."""
        need_color = color or (self.n_dropped > 0 and self._has_color)
        with self._pass() as (_, cols, col_cols):
            use = cols + (col_cols if need_color else [])
            for start, stop in ranges:
                arrs = [c.read(start, stop) for c in use]
                self.rays_read_from_file += stop - start
                if self.n_dropped:
                    good = np.logical_and.reduce([np.isfinite(a) for a in arrs])
                    arrs = [a[good] for a in arrs]
                yield arrs if color else arrs[:4]

    def _blocks_by_unit(self, blocks: list[tuple[int, int]]) -> list[NDArray[np.float32]]:
        """The rays of ``blocks`` (increasing ``[start, stop)``), invalid ones dropped, as
        :meth:`_pieces` joined gives them, but each storage unit read once: a unit is decoded
        whole (zarr, filtered HDF5), so reading 64 blocks block by block from a file of a
        few units decoded each unit once per block it holds (a 250 k-ray spread of a
        10⁶-ray zarr store in one unit: 1.7 s, against 0.04 s read by unit and 0.05 s for
        the opening's whole scan; bench/bench_lightfield_model_scale.py's field)."""
        unit, n_raw = self.storage_unit, self.n_raw
        reads: list[list[int]] = []
        for u in sorted({u for s, e in blocks for u in range(s // unit, (e - 1) // unit + 1)}):
            s, e = u * unit, min((u + 1) * unit, n_raw)
            if reads and reads[-1][1] == s and e - reads[-1][0] <= self.chunk_rays:
                reads[-1][1] = e                 # consecutive units, one read of chunk_rays
            else:
                reads.append([s, e])
        need_color = self.n_dropped > 0 and self._has_color
        parts: list[list[list[NDArray[np.float32]]]] = [[] for _ in blocks]
        with self._pass() as (_, cols, col_cols):
            use = cols + (col_cols if need_color else [])
            for s, e in reads:
                arrs = [c.read(s, e) for c in use]
                self.rays_read_from_file += e - s
                for j, (bs, be) in enumerate(blocks):
                    if bs < e and be > s:
                        parts[j].append([a[max(bs, s) - s:min(be, e) - s].copy()
                                         for a in arrs])     # not views of the unit
        got = _join([piece for block in parts for piece in block])
        if self.n_dropped:
            good = np.logical_and.reduce([np.isfinite(a) for a in got])
            got = [a[good] for a in got]
        return got[:4]

    @contextmanager
    def _pass(self) -> Iterator[tuple[str, list[Column], list[Column]]]:
        """The file's columns for one pass, refused if the file is not the one opened (its
        size, ``mtime_ns``, inode and device are checked before the pass and after it, and
        when a read fails: a file rewritten under the reader is reported as that, not as
        the corrupt data a half-written file shows)."""
        check_identity(self.path, self._identity)
        try:
            with _open_columns(self.path, self.file_format) as opened:
                yield opened
        except (LightFieldFileError, ResourceLimitError):
            check_identity(self.path, self._identity)
            raise
        check_identity(self.path, self._identity)

    def _all_ranges(self) -> list[tuple[int, int]]:
        """Reads of at most ``chunk_rays`` covering the file; whole storage units where a
        unit is decoded whole and fits (a read ending inside a unit decodes it twice: reads
        of 2²⁰ rays from 10⁶-ray zarr chunks touch two units each)."""
        step = self.chunk_rays
        if 0 < self.storage_unit <= step:
            step -= step % self.storage_unit
        return [(s, min(s + step, self.n_raw)) for s in range(0, self.n_raw, step)]

    def _scan(self) -> int:
        """Count the NaN/inf rays (one pass); refuse the file for ``invalid="raise"``, and
        whatever ``invalid`` says when a colour weight is negative (counted over the whole
        file, as :func:`~paraxial.lightfield.load` counts them, the first one's chunk named).
        """
        n_bad, first, value = 0, -1, ""
        n_neg, first_neg, where = 0, None, ""
        with self._pass() as (_, cols, col_cols):
            labels = [c.name if c.name in COURSE_NAMES else f"{c.name}[{c.row}]"
                      for c in cols + col_cols]
            for s, e in self._all_ranges():
                arrs = [c.read(s, e) for c in cols + col_cols]
                good = np.logical_and.reduce([np.isfinite(a) for a in arrs])
                self.rays_read_from_file += e - s
                bad = good.size - int(np.count_nonzero(good))
                if bad and first < 0:
                    at = int(np.argmin(good))
                    first = s + at
                    value = first_non_finite(list(zip(labels, arrs, strict=True)), at)
                n_bad += bad
                if col_cols:
                    count, at = negative_colors(arrs[4:])
                    if at is not None and first_neg is None:
                        first_neg = (s + at[0], *at[1:])
                        where = f", in the chunk of rays {s}-{e - 1}"
                    n_neg += count
        if first_neg is not None:
            raise _negative_color_error(self.path, n_neg, first_neg, where)
        if n_bad and self.invalid == "raise":
            raise _non_finite_error(self.path, n_bad, self.n_raw, first, value)
        if n_bad == self.n_raw:
            raise LightFieldFileError(f"{self.path}: every ray is NaN/inf")
        return n_bad

    def to_lightfield(self) -> LightField:
        """Every valid ray in memory (for files that fit)."""
        arrs = _join(list(self._pieces(self._all_ranges(), True)))
        return LightField(_bundle(arrs), source=self.source, layout=self.layout,
                          file_format=self.file_format, n_dropped=self.n_dropped)


@contextmanager
def _open_columns(p: Path, fmt: str) -> Iterator[tuple[str, list[Column], list[Column]]]:
    """``(layout, coordinate columns, colour columns)`` of an open file (closed on exit)."""
    try:
        if fmt == "mat-v7.3":
            import h5py

            with h5py.File(p, "r") as f:
                yield columns(hdf5_arrays(f, p, os.path.getsize(p)), p)
        elif fmt == "npz":
            with zipfile.ZipFile(p) as zf:
                arrays, members = npz_arrays(zf, p)
                try:
                    yield columns(arrays, p)
                finally:
                    for m in members:
                        m.close()
        else:
            import zarr

            listing = store_listing(p)  # before zarr opens anything in it
            try:
                group = zarr.open_group(p, mode="r")
            except Exception as exc:
                meta = "zarr.json" if "zarr.json" in listing.files else ".zgroup"
                raise LightFieldFileError(f"{shown(p)}: {meta} is not zarr group metadata "
                                          f"({type(exc).__name__}: {exc})") from None
            yield columns(zarr_arrays(group, p, listing), p)
    except (LightFieldFileError, ResourceLimitError, GeneratorExit):
        raise
    except Exception as exc:
        raise LightFieldFileError(
            f"{p}: truncated or corrupt {fmt} file ({type(exc).__name__}: {exc})") from exc


def declared_size(path: str | os.PathLike[str]) -> tuple[int, bool]:
    """``(rays, has_color)`` a file declares, from its array shapes (no ray data read)."""
    p = Path(path)
    with _open_columns(p, file_format(p)) as (_, cols, color):
        return cols[0].n, bool(color)


def _join(pieces: list[list[NDArray]]) -> list[NDArray]:
    if len(pieces) == 1:
        return pieces[0]
    return [np.concatenate(parts) for parts in zip(*pieces, strict=True)]


def _bundle(arrs: list[NDArray]) -> RayBundle:
    x, y, tx, ty = (np.ascontiguousarray(a) for a in arrs[:4])
    color = np.stack(arrs[4:7]) if len(arrs) == 7 else None
    return RayBundle._unchecked(x, y, tx, ty, color)


def declared_bytes(n_rays: int, has_color: bool) -> int:
    """Bytes :func:`~paraxial.lightfield.load` holds for ``n_rays`` float32 rays (it keeps up
    to two copies of the ray arrays while decoding)."""
    return 2 * 4 * (7 if has_color else 4) * int(n_rays)


def open_lightfield(path: str | os.PathLike[str], *, invalid: Invalid = "raise",
                    memory_budget: float = MEMORY_BUDGET,
                    chunk_rays: int = DEFAULT_CHUNK_RAYS) -> tuple[Any, str]:
    """Load a light-field file, or open it for streaming if loading would exceed the budget.

    Parameters
    ----------
    path : path-like
        MATLAB v5/v7/v7.3, ``.npz`` or a zarr group.
    invalid : {"raise", "drop"}
        As for :func:`~paraxial.lightfield.load`.
    memory_budget : float
        Bytes. A file whose rays would take more than this in memory
        (:func:`declared_bytes`) is streamed.
    chunk_rays : int
        Rays per read when streaming.

    Returns
    -------
    (LightField or ChunkedSource, str)
        The light field, and one sentence saying how it was read and why.
    """
    if not memory_budget > 0:
        raise ValueError(f"memory_budget must be > 0 bytes, got {memory_budget!r}")
    fmt = file_format(path)
    if fmt == "mat-v5":
        return load(path, invalid=invalid), "read whole (MATLAB v5/v7 cannot be read in chunks)"
    n_raw, has_color = declared_size(path)
    need = declared_bytes(n_raw, has_color)
    if fmt != "zarr":  # a folder of chunk files; the others are one file
        check_expansion(f"{path}: declares {n_raw:.3g} rays", need, os.path.getsize(path))
    gb = f"{need / 1e9:.2f} GB in memory against a budget of {memory_budget / 1e9:.2f} GB"
    if need > memory_budget:
        src = ChunkedSource(path, invalid=invalid, chunk_rays=chunk_rays)
        return src, (f"streamed in chunks of {src.chunk_rays:,} rays: its {n_raw:,} rays "
                     f"would take {gb}")
    if fmt == "zarr":
        src = ChunkedSource(path, invalid=invalid, chunk_rays=chunk_rays)
        return src.to_lightfield(), f"read whole ({gb})"
    return load(path, invalid=invalid), f"read whole ({gb})"
