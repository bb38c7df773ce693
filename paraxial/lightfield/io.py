"""Reading and writing light-field files: MATLAB v5/v7 (SciPy), v7.3 (HDF5, h5py) and ``.npz``.

Two layouts are understood:

``"course"``
    ``ray_x``, ``ray_y``, ``ray_theta_x``, ``ray_theta_y`` (1×N, usually single precision)
    and ``ray_color`` (3×N linear RGB weights; optional — without it the rays are grey).
``"rays"``
    One 4×N matrix ``rays`` with rows ``[x; θx; y; θy]`` and no colour (later course years).

Positions are metres and angles radians at the recording plane. Light fields are held in
``float32`` (the course's files are single precision; a double file is converted once).

MATLAB v7.3 files are HDF5 files behind a 512-byte MATLAB header; MATLAB writes arrays in
column-major order, so an ``m×n`` MATLAB matrix appears in HDF5 (and h5py) as ``n×m``. The
reader transposes every dataset back.

Memory: loading a file holds at most about two copies of the ray arrays at once (the
decoded file and, for the 4×N layout or when NaN rays are dropped, the rows split out of it).
"""

from __future__ import annotations

import os
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..atomic import atomic_path
from ..bundle import RayBundle
from ..limits import Limits, ResourceLimitError, check_declared, current
from ..user_files import file_identity
from .field_checks import (
    COLOR_NAME,
    COURSE_NAMES,
    RAYS_NAME,
    _labels,
    _non_finite_error,
    _wanted,
    check_color_weights,
    first_non_finite,
)
from .file_checks import (
    MATLAB_ITEMSIZE,
    LightFieldFileError,
    as_float32,
    check_npy_member,
    open_checked,
    regular_file_stat,
    shown,
)
from .mat5_check import check_mat5
from .store_checks import hdf5_dataset

Invalid = Literal["raise", "drop"]


@dataclass(frozen=True, eq=False)
class LightField:
    """Rays recorded at one plane, with where they came from.

    Attributes
    ----------
    rays : RayBundle
        ``x, y`` (m), ``theta_x, theta_y`` (rad), float32, and ``color`` ((3, N) float32
        linear RGB weights) or ``None`` for grey rays.
    source : str
        File path, or a description such as ``"synthetic"``.
    layout : str
        ``"course"``, ``"rays"`` (4×N) or ``"synthetic"``.
    file_format : str
        ``"mat-v5"``, ``"mat-v7.3"``, ``"npz"`` or ``"memory"``.
    n_dropped : int
        Rays dropped on loading because a coordinate or colour was NaN/inf.
    """

    rays: RayBundle
    source: str = "memory"
    layout: str = "course"
    file_format: str = "memory"
    n_dropped: int = 0

    def __len__(self) -> int:
        return len(self.rays)

    @property
    def n_rays(self) -> int:
        """Number of rays."""
        return len(self.rays)

    @property
    def has_color(self) -> bool:
        """True if the rays carry RGB weights."""
        return self.rays.color is not None

    @classmethod
    def from_arrays(cls, x: Any, y: Any, theta_x: Any, theta_y: Any, color: Any = None, *,
                    source: str = "memory", layout: str = "course") -> LightField:
        """Build a light field from arrays (converted to float32; NaN/inf and negative
        colour weights refused)."""
        arrs = [np.asarray(a, dtype=np.float32).ravel() for a in (x, y, theta_x, theta_y)]
        col = None if color is None else np.asarray(color, dtype=np.float32)
        rays = RayBundle(*arrs, color=col)
        if rays.color is not None:
            check_color_weights(rays.color, source)
        return cls(rays, source=source, layout=layout)


def as_bundle(lf: LightField | RayBundle) -> RayBundle:
    """The :class:`RayBundle` of a light field (a bundle passes through)."""
    if isinstance(lf, LightField):
        return lf.rays
    if isinstance(lf, RayBundle):
        return lf
    raise TypeError(f"lf must be a LightField or RayBundle, got {type(lf).__name__}")


# --------------------------------------------------------------------------------------------
# loading


def load(path: str | os.PathLike[str], *, invalid: Invalid = "raise",
         limits: Limits | None = None) -> LightField:
    """Read a light field from a MATLAB (v5/v7 or v7.3) or ``.npz`` file.

    Parameters
    ----------
    path : path-like
        The file. Its format is recognised from its content, not its name.
    invalid : {"raise", "drop"}
        What to do with rays whose position, angle or colour is NaN or infinite: refuse the
        file (the error says how many there are) or drop those rays (counted in
        :attr:`LightField.n_dropped`).
    limits : paraxial.limits.Limits, optional
        Memory budget (default: the one in force); the datasets' declared sizes are checked
        against it, and against the file's size, before anything is decoded.

    Returns
    -------
    LightField

    Raises
    ------
    FileNotFoundError
        No such file (or a symbolic link to nothing).
    paraxial.limits.ResourceLimitError
        Declared datasets past the memory budget, or far larger than the file could hold
        (a decompression bomb).
    LightFieldFileError
        Not a MAT/HDF5/npz file, a truncated or corrupt one, a missing variable, arrays of
        mismatched lengths or shapes, no rays, NaN/inf rays with ``invalid="raise"``,
        negative ``ray_color`` weights (whatever ``invalid`` says), both ``ray_*`` fields and
        a ``rays`` matrix in one file, or an HDF5 dataset compressed with a filter that is
        not installed.
    """
    if invalid not in ("raise", "drop"):
        raise ValueError(f"invalid must be 'raise' or 'drop', got {invalid!r}")
    p = Path(path)
    st = regular_file_stat(p)
    size = st.st_size
    lim = current(limits)
    with open_checked(p, st) as fh:
        head = fh.read(128)
        if head.startswith(b"PK"):
            arrays, fmt = _read_npz(p, lim), "npz"
        elif _is_hdf5(p):
            arrays, fmt = _read_hdf5(p, lim, size), "mat-v7.3"
        else:
            if 0 not in head[:4] and not head.startswith(b"MATLAB 7.3"):  # v5, not v4
                check_mat5(p, fh, size, (*COURSE_NAMES, COLOR_NAME, RAYS_NAME), lim)
            arrays, fmt = _read_mat5(p, head, lim, size), "mat-v5"
    if file_identity(os.stat(p)) != file_identity(st):  # one pass, but a writer may be busy
        raise LightFieldFileError(f"{shown(p)}: the file was rewritten while it was read "
                                  f"(size, modification time or inode changed); run again "
                                  f"once it is written")
    return _assemble(arrays, p, fmt, invalid)


def _is_hdf5(p: Path) -> bool:
    import h5py

    try:
        return bool(h5py.is_hdf5(p))
    except OSError:  # pragma: no cover - unreadable file
        return False


def _read_mat5(p: Path, head: bytes, lim: Limits, size: int) -> dict[str, Any]:
    import scipy.io

    if head.startswith(b"MATLAB 7.3"):
        raise LightFieldFileError(
            f"{p}: the header says MATLAB 7.3 (HDF5) but no HDF5 data follows; "
            "the file is truncated or corrupt")
    try:
        listing = scipy.io.whosmat(p)
    except Exception as exc:
        kind = "truncated or corrupt MAT-file" if head.startswith(b"MATLAB") else (
            "not a MATLAB (v5/v7/v7.3), HDF5 or .npz file")
        raise LightFieldFileError(f"{p}: {kind} ({type(exc).__name__}: {exc})") from exc
    names = [n for n, _, _ in listing]
    wanted = _wanted(names, p)
    for name, shape, cls in listing:
        if name in wanted:
            check_declared(shown(p), name, tuple(shape), MATLAB_ITEMSIZE.get(cls, 8), size, lim)
    try:
        data = scipy.io.loadmat(p, variable_names=wanted or None, squeeze_me=False,
                                mat_dtype=False)
    except Exception as exc:
        raise LightFieldFileError(
            f"{p}: truncated or corrupt MAT-file ({type(exc).__name__}: {exc})") from exc
    return {k: v for k, v in data.items() if not k.startswith("__")} | {
        "__listing__": names}


def _read_hdf5(p: Path, lim: Limits, size: int) -> dict[str, Any]:
    import h5py

    try:
        with h5py.File(p, "r") as f:
            names = list(f.keys())
            out: dict[str, Any] = {"__listing__": names}
            for name in _wanted(names, p):
                ds = hdf5_dataset(f, name, p)
                if ds.attrs.get("MATLAB_empty", 0):
                    out[name] = np.zeros((0, 0), dtype=np.float32)
                    continue
                check_declared(shown(p), name, ds.shape, ds.dtype.itemsize, size, lim)
                # MATLAB stores column-major: an m×n matrix is an n×m dataset. Transpose back.
                out[name] = np.asarray(ds[()]).T
    except (LightFieldFileError, ResourceLimitError):
        raise
    except Exception as exc:
        raise LightFieldFileError(
            f"{p}: truncated or corrupt HDF5 (MATLAB v7.3) file ({type(exc).__name__}: {exc})"
        ) from exc
    return out


def _read_npz(p: Path, lim: Limits) -> dict[str, Any]:
    try:  # our own handle: np.load(path) leaks its file when the zip directory is bad
        with open(p, "rb") as fh, np.load(fh, allow_pickle=False) as z:
            names = list(z.files)
            wanted = _wanted(names, p)
            for n in wanted:
                check_npy_member(p, z.zip, n, lim)
            return {n: z[n] for n in wanted} | {"__listing__": names}
    except (LightFieldFileError, ResourceLimitError):
        raise
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, zlib.error,
            NotImplementedError, RuntimeError) as exc:  # zipfile: odd flags, encryption
        raise LightFieldFileError(
            f"{p}: truncated or corrupt .npz file ({type(exc).__name__}: {exc})") from exc


def _vector(name: str, a: Any, p: Path) -> NDArray[np.float32]:
    arr = np.asarray(a)
    if arr.dtype.kind not in "fiu":
        raise LightFieldFileError(f"{p}: {name} must be numeric, got dtype {arr.dtype}")
    if arr.ndim == 0 or arr.ndim > 2 or (arr.ndim == 2 and min(arr.shape) > 1):
        raise LightFieldFileError(f"{p}: {name} must be 1×N or N×1, got shape {arr.shape}")
    return as_float32(name, arr.reshape(-1), p)


def _assemble(arrays: Mapping[str, Any], p: Path, fmt: str, invalid: Invalid) -> LightField:
    present = arrays.get("__listing__", [])
    color = None
    if all(n in arrays for n in COURSE_NAMES):
        layout = "course"
        cols = [_vector(n, arrays[n], p) for n in COURSE_NAMES]
        x, y, tx, ty = cols
        lengths = {n: c.size for n, c in zip(COURSE_NAMES, cols, strict=True)}
        if len(set(lengths.values())) != 1:
            raise LightFieldFileError(f"{p}: mismatched lengths {lengths}")
        n = x.size
        if COLOR_NAME in arrays:
            c = np.asarray(arrays[COLOR_NAME])
            if c.ndim == 2 and c.shape == (n, 3) and n != 3:
                c = c.T
            if c.shape != (3, n):
                raise LightFieldFileError(
                    f"{p}: {COLOR_NAME} must be 3×{n} (one RGB column per ray), got shape "
                    f"{c.shape}")
            if c.dtype.kind not in "fiu":
                raise LightFieldFileError(f"{p}: {COLOR_NAME} must be numeric, got {c.dtype}")
            color = np.ascontiguousarray(as_float32(COLOR_NAME, c, p))
            check_color_weights(color, p)  # every ray, also those invalid="drop" drops
    elif RAYS_NAME in arrays:
        layout = "rays"
        r = np.asarray(arrays[RAYS_NAME])
        if r.ndim != 2 or 4 not in r.shape:
            raise LightFieldFileError(
                f"{p}: {RAYS_NAME} must be 4×N with rows [x; theta_x; y; theta_y], got shape "
                f"{r.shape}")
        if r.shape[0] != 4:
            r = r.T
        if r.dtype.kind not in "fiu":
            raise LightFieldFileError(f"{p}: {RAYS_NAME} must be numeric, got {r.dtype}")
        x, tx, y, ty = (np.ascontiguousarray(as_float32(f"{RAYS_NAME}[{i}]", r[i], p))
                        for i in range(4))
        del r
    else:
        have = [n for n in COURSE_NAMES if n in arrays]
        missing = [n for n in COURSE_NAMES if n not in arrays]
        found = ", ".join(sorted(str(v) for v in present)) or "nothing"
        if have:
            msg = f"missing variable(s) {', '.join(missing)}"
        else:
            msg = (f"no light field: expected {', '.join(COURSE_NAMES)} (+ optional "
                   f"{COLOR_NAME}) or a 4×N matrix '{RAYS_NAME}'")
        raise LightFieldFileError(f"{p}: {msg}; the file holds: {found}")
    n = x.size
    if n == 0:
        raise LightFieldFileError(f"{p}: the light field holds no rays")
    good = np.isfinite(x)
    for a in (y, tx, ty):
        good &= np.isfinite(a)
    if color is not None:
        good &= np.isfinite(color).all(axis=0)
    n_bad = n - int(np.count_nonzero(good))
    if n_bad:
        if invalid == "raise":
            first = int(np.argmin(good))
            named = list(zip(_labels(layout), (x, y, tx, ty), strict=True))
            if color is not None:
                named += [(f"{COLOR_NAME}[{k}]", color[k]) for k in range(3)]
            raise _non_finite_error(p, n_bad, n, first, first_non_finite(named, first))
        x, y, tx, ty = (a[good] for a in (x, y, tx, ty))
        if color is not None:
            color = color[:, good]
        if x.size == 0:
            raise LightFieldFileError(f"{p}: every ray is NaN/inf")
    del good
    rays = RayBundle._unchecked(x, y, tx, ty, color)
    return LightField(rays, source=str(p), layout=layout, file_format=fmt, n_dropped=n_bad)


# --------------------------------------------------------------------------------------------
# saving


def save(path: str | os.PathLike[str], lf: LightField | RayBundle, *,
         layout: Literal["course", "rays"] | None = None) -> Path:
    """Write a light field atomically as a MATLAB v5 ``.mat`` or a NumPy ``.npz`` file.

    Parameters
    ----------
    path : path-like
        Destination; the suffix picks the format (``.mat`` → MATLAB v5, readable by MATLAB,
        Octave and SciPy; ``.npz`` → uncompressed NumPy archive).
    lf : LightField or RayBundle
    layout : {"course", "rays"}, optional
        ``"course"``: ``ray_x`` … as 1×N single and ``ray_color`` 3×N (if the rays have
        colour); ``"rays"``: one 4×N single matrix ``[x; θx; y; θy]`` (colour is not stored).
        Default: ``"course"`` with colour, ``"rays"`` for grey rays.

    Returns
    -------
    Path
    """
    b = as_bundle(lf)
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".mat", ".npz"):
        raise ValueError(f"path must end in .mat or .npz, got {str(p)!r}")
    if layout is None:
        layout = "course" if b.color is not None else "rays"
    if layout not in ("course", "rays"):
        raise ValueError(f"layout must be 'course' or 'rays', got {layout!r}")
    f32 = [np.asarray(a, dtype=np.float32) for a in (b.x, b.y, b.theta_x, b.theta_y)]
    if layout == "course":
        data: dict[str, NDArray] = {n: a.reshape(1, -1)
                                    for n, a in zip(COURSE_NAMES, f32, strict=True)}
        if b.color is not None:
            data[COLOR_NAME] = np.asarray(b.color, dtype=np.float32)
    else:
        x, y, tx, ty = f32
        data = {RAYS_NAME: np.stack([x, tx, y, ty])}
    with atomic_path(p) as tmp:
        if suffix == ".npz":
            with open(tmp, "wb") as fh:
                np.savez(fh, **data)
        else:
            import scipy.io

            scipy.io.savemat(tmp, data, format="5", do_compression=False, oned_as="row")
    return p
