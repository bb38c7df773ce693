"""Checks made before a light-field file is decoded, and the one float32 conversion.

Honest errors for what is not a readable file (a folder, a loop of symbolic links, a link
to nothing, a named pipe or device file — recognised from ``stat``, never opened; the checks
are :mod:`paraxial.user_files`, shared with the other readers of user files), file names
shown with escapes where they are not printable, and errors for ``.npz`` members that are
object arrays or declare more data than the archive holds, and for float64 values that
float32 cannot represent (converted without an overflow warning, then refused by name).
"""

from __future__ import annotations

import os
import stat
import zipfile
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray

from ..limits import Limits, check_declared
from ..user_files import Kind, check_user_path, kind_of, open_user_file, printable, shown

__all__ = ["FLOAT32_MAX", "MATLAB_ITEMSIZE", "ZIP_METHODS", "LightFieldFileError",
           "as_float32", "check_npy_member", "check_zip_member", "kind_of", "open_checked",
           "path_stat", "printable", "regular_file_stat", "shown"]

FLOAT32_MAX = float(np.finfo(np.float32).max)

MATLAB_ITEMSIZE = {"double": 8, "single": 4, "int8": 1, "uint8": 1, "int16": 2, "uint16": 2,
                   "int32": 4, "uint32": 4, "int64": 8, "uint64": 8, "logical": 1, "char": 2}
"""Bytes per element of each MATLAB class as ``scipy.io.whosmat`` names it (others: 8)."""


class LightFieldFileError(ValueError):
    """A file that is not a readable light field (wrong format, truncated, missing data).

    The message is made :func:`printable`: a file name that is not UTF-8, or holds control
    characters, is shown with escapes instead of breaking the terminal or the error report.
    """

    def __init__(self, message: object = "", *args: object) -> None:
        super().__init__(printable(str(message)), *args)


def _error(message: str, kind: Kind) -> Exception:
    if kind in ("missing", "dangling"):
        return FileNotFoundError(printable(message))
    return LightFieldFileError(message)


def path_stat(p: Path) -> os.stat_result:
    """``stat`` of the light-field path ``p`` (links followed), a regular file or a folder;
    one honest error for each other thing (:func:`paraxial.user_files.check_user_path`).
    Never opens ``p`` (a named pipe would block).

    Raises
    ------
    FileNotFoundError
        Nothing there, or a symbolic link to nothing (its target named).
    LightFieldFileError
        A loop of symbolic links, a named pipe, a device file or a socket, or unreadable.
    """
    return check_user_path(p, what="light-field file", folders=True, error=_error)


def open_checked(p: Path, st: os.stat_result) -> IO[bytes]:
    """``p`` opened for reading, refused if it is no longer the regular file ``st`` was
    taken of (:func:`paraxial.user_files.open_user_file`)."""
    return open_user_file(p, st, what="light-field file", error=_error)


def regular_file_stat(p: Path) -> os.stat_result:
    """``stat`` of the regular, non-empty file ``p``; honest errors for what is not one."""
    st = path_stat(p)
    if stat.S_ISDIR(st.st_mode):
        raise LightFieldFileError(f"{p} is a folder, not a light-field file")
    if st.st_size == 0:
        raise LightFieldFileError(f"{p}: the file is empty")
    return st


ZIP_METHODS = {9: "Deflate64", 12: "BZIP2", 14: "LZMA", 93: "Zstandard", 95: "XZ",
               98: "PPMd"}
"""Names of zip compression methods beyond stored (0) and deflate (8), for the message
about one this Python cannot decompress."""


def _zip_methods() -> set[int]:
    """The zip compression methods :mod:`zipfile` can decompress here (bz2, lzma and
    zstandard are optional parts of a Python build)."""
    out = {zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED}
    for method, module in ((zipfile.ZIP_BZIP2, "bz2"), (zipfile.ZIP_LZMA, "lzma"),
                           (getattr(zipfile, "ZIP_ZSTANDARD", None), "compression.zstd")):
        try:
            if method is not None:
                __import__(module)
                out.add(method)
        except ImportError:
            pass
    return out


def check_zip_member(p: Path, info: zipfile.ZipInfo) -> None:
    """Refuse a ``.npz`` member that is encrypted or compressed with a method this Python's
    :mod:`zipfile` cannot decompress, naming the member and the method (zipfile's own
    errors, ``NotImplementedError`` and ``RuntimeError``, read as a corrupt archive)."""
    if info.flag_bits & 0x1:
        raise LightFieldFileError(f"{p}: {info.filename} is encrypted; raycheck reads no "
                                  f"password-protected archives: save it again without one")
    method = info.compress_type
    if method not in _zip_methods():
        known = ZIP_METHODS.get(method)
        raise LightFieldFileError(
            f"{p}: {info.filename} is compressed with zip method {method}"
            f"{f' ({known})' if known else ''}, which this Python cannot decompress; save "
            f"it again with numpy.savez or numpy.savez_compressed")


def check_npy_member(p: Path, zf: zipfile.ZipFile, name: str, lim: Limits) -> None:
    """Refuse an object array or an oversized declaration from the member's .npy header
    (and a member :func:`check_zip_member` refuses)."""
    info = zf.getinfo(f"{name}.npy")
    check_zip_member(p, info)
    with zf.open(info) as fh:
        major, _ = np.lib.format.read_magic(fh)
        reader = getattr(np.lib.format, f"read_array_header_{major}_0", None)
        if reader is None:  # a newer header version: np.load checks it itself
            return
        shape, _, dtype = reader(fh)
    if dtype.hasobject:
        raise LightFieldFileError(f"{p}: {name} is an object array (pickled Python objects); "
                                  f"raycheck reads numeric arrays only and never unpickles")
    check_declared(shown(p), name, shape, dtype.itemsize, info.compress_size, lim)


def as_float32(name: str, arr: NDArray, p: Path) -> NDArray[np.float32]:
    """``arr`` as float32; finite values beyond float32's range are refused by name."""
    if arr.dtype == np.float32:
        return arr
    with np.errstate(over="ignore"):
        out = arr.astype(np.float32)
    if arr.dtype.kind == "f" and arr.dtype.itemsize > 4:
        beyond = np.isinf(out) & np.isfinite(arr)
        if beyond.any():
            first = int(np.argmax(beyond.ravel()))
            raise LightFieldFileError(
                f"{p}: {name} has {int(np.count_nonzero(beyond))} finite value(s) beyond "
                f"float32's range ±{FLOAT32_MAX:.3g} (first at index {first}: "
                f"{float(arr.ravel()[first])!r}); light fields are held in float32, so "
                f"rescale the data (metres, radians)")
    return out
