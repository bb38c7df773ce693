"""Checks made before a light-field file is decoded, and the one float32 conversion.

Honest errors for what is not a readable file (a folder, a loop of symbolic links, a link
to nothing), for ``.npz`` members that are object arrays or declare more data than the
archive holds, and for float64 values that float32 cannot represent (converted without an
overflow warning, then refused by name).
"""

from __future__ import annotations

import errno
import os
import stat
import zipfile
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..limits import Limits, check_declared

FLOAT32_MAX = float(np.finfo(np.float32).max)

MATLAB_ITEMSIZE = {"double": 8, "single": 4, "int8": 1, "uint8": 1, "int16": 2, "uint16": 2,
                   "int32": 4, "uint32": 4, "int64": 8, "uint64": 8, "logical": 1, "char": 2}
"""Bytes per element of each MATLAB class as ``scipy.io.whosmat`` names it (others: 8)."""


class LightFieldFileError(ValueError):
    """A file that is not a readable light field (wrong format, truncated, missing data)."""


def regular_file_size(p: Path) -> int:
    """The size of the regular file ``p``; honest errors for what is not one."""
    try:
        st = p.stat()
    except FileNotFoundError:
        if p.is_symlink():
            raise FileNotFoundError(f"light-field file {p} is a symbolic link to "
                                    f"{os.readlink(p)!r}, which does not exist") from None
        raise FileNotFoundError(f"light-field file not found: {p}") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise LightFieldFileError(f"{p}: a loop of symbolic links, which never reaches a "
                                      f"file") from None
        raise LightFieldFileError(f"{p}: cannot read it ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise LightFieldFileError(f"{p} is a folder, not a light-field file")
    if not stat.S_ISREG(st.st_mode):
        raise LightFieldFileError(f"{p} is not a regular file (a device, pipe or socket)")
    if st.st_size == 0:
        raise LightFieldFileError(f"{p}: the file is empty")
    return st.st_size


def check_npy_member(p: Path, zf: zipfile.ZipFile, name: str, lim: Limits) -> None:
    """Refuse an object array or an oversized declaration from the member's .npy header."""
    info = zf.getinfo(f"{name}.npy")
    with zf.open(info) as fh:
        major, _ = np.lib.format.read_magic(fh)
        reader = getattr(np.lib.format, f"read_array_header_{major}_0", None)
        if reader is None:  # a newer header version: np.load checks it itself
            return
        shape, _, dtype = reader(fh)
    if dtype.hasobject:
        raise LightFieldFileError(f"{p}: {name} is an object array (pickled Python objects); "
                                  f"raycheck reads numeric arrays only and never unpickles")
    check_declared(str(p), name, shape, dtype.itemsize, info.compress_size, lim)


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
