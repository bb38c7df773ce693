"""Light-field files: round trips in every format and layout, and every error case."""

from __future__ import annotations

import tracemalloc

import h5py
import numpy as np
import pytest
import scipy.io

from paraxial.bundle import RayBundle
from paraxial.lightfield import LightField, LightFieldFileError, load, save


def _rays(n: int = 1000, seed: int = 0, color: bool = True) -> LightField:
    rng = np.random.default_rng(seed)
    x, y = (rng.normal(0, 5e-3, n).astype(np.float32) for _ in range(2))
    tx, ty = (rng.normal(0, 0.1, n).astype(np.float32) for _ in range(2))
    col = rng.random((3, n), dtype=np.float32) if color else None
    return LightField(RayBundle(x, y, tx, ty, color=col))


def _same(a: LightField, b: LightField) -> None:
    for name in ("x", "y", "theta_x", "theta_y"):
        np.testing.assert_array_equal(getattr(a.rays, name), getattr(b.rays, name))
        assert getattr(b.rays, name).dtype == np.float32
    if a.rays.color is None:
        assert b.rays.color is None
    else:
        np.testing.assert_array_equal(a.rays.color, b.rays.color)


def _write_v73(path, arrays: dict[str, np.ndarray]) -> None:
    """A MATLAB v7.3-like file: 512-byte MATLAB header as HDF5 user block, arrays transposed."""
    with h5py.File(path, "w", userblock_size=512) as f:
        for name, a in arrays.items():
            a = np.atleast_2d(a)
            # MATLAB is column-major: an m×n matrix is stored as an n×m dataset
            ds = f.create_dataset(name, data=np.ascontiguousarray(a.T))
            cls = "single" if a.dtype == np.float32 else "double"
            ds.attrs["MATLAB_class"] = np.bytes_(cls)
    header = (b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Sun Dec 13 12:00:00 2026 "
              b"HDF5 schema 1.00 .").ljust(116, b" ")
    header += b"\x00" * 8 + b"\x00\x02" + b"IM"
    header = header.ljust(512, b"\x00")
    with open(path, "r+b") as fh:
        fh.write(header)


@pytest.mark.parametrize("suffix", [".mat", ".npz"])
@pytest.mark.parametrize("color", [True, False])
def test_round_trip_course_layout(tmp_path, suffix, color):
    lf = _rays(color=color)
    p = save(tmp_path / f"lf{suffix}", lf, layout="course")
    back = load(p)
    _same(lf, back)
    assert back.layout == "course"
    assert back.file_format == ("npz" if suffix == ".npz" else "mat-v5")


def test_v5_file_as_matlab_writes_it(tmp_path):
    """1×N single rows and a 3×N colour, written by SciPy the way MATLAB's save does."""
    lf = _rays(500)
    b = lf.rays
    scipy.io.savemat(tmp_path / "lightField.mat", {
        "ray_x": b.x[None, :], "ray_y": b.y[None, :], "ray_theta_x": b.theta_x[None, :],
        "ray_theta_y": b.theta_y[None, :], "ray_color": b.color}, format="5")
    _same(lf, load(tmp_path / "lightField.mat"))


def test_v5_rays_4xN_row_order(tmp_path):
    """Rows of the later layout are [x; θx; y; θy] — distinct values catch any mix-up."""
    n = 50
    rows = np.stack([np.full(n, 1.0), np.full(n, 2.0), np.full(n, 3.0), np.full(n, 4.0)])
    rows[:, 0] = [10, 20, 30, 40]
    scipy.io.savemat(tmp_path / "rays.mat", {"rays": rows.astype(np.float32)})
    lf = load(tmp_path / "rays.mat")
    assert lf.layout == "rays" and lf.rays.color is None
    assert lf.rays.x[0] == 10 and lf.rays.theta_x[0] == 20
    assert lf.rays.y[0] == 30 and lf.rays.theta_y[0] == 40
    assert np.all(lf.rays.theta_y[1:] == 4.0)


@pytest.mark.parametrize("suffix", [".mat", ".npz"])
def test_save_rays_layout_round_trip(tmp_path, suffix):
    lf = _rays(color=False)
    back = load(save(tmp_path / f"r{suffix}", lf))          # grey -> "rays" layout by default
    assert back.layout == "rays"
    _same(lf, back)


def test_v73_course_layout(tmp_path):
    lf = _rays(700)
    b = lf.rays
    _write_v73(tmp_path / "lf73.mat", {"ray_x": b.x[None, :], "ray_y": b.y[None, :],
                                       "ray_theta_x": b.theta_x[None, :],
                                       "ray_theta_y": b.theta_y[None, :], "ray_color": b.color})
    with h5py.File(tmp_path / "lf73.mat") as f:          # really stored transposed
        assert f["ray_color"].shape == (700, 3) and f["ray_x"].shape == (700, 1)
    back = load(tmp_path / "lf73.mat")
    assert back.file_format == "mat-v7.3"
    _same(lf, back)


def test_v73_rays_layout_and_double(tmp_path):
    n = 40
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(4, n))                       # double in the file
    _write_v73(tmp_path / "r73.mat", {"rays": rows})
    back = load(tmp_path / "r73.mat")
    np.testing.assert_allclose(back.rays.theta_x, rows[1].astype(np.float32))
    np.testing.assert_allclose(back.rays.y, rows[2].astype(np.float32))
    assert back.rays.x.dtype == np.float32


def test_missing_variable_named(tmp_path):
    b = _rays().rays
    scipy.io.savemat(tmp_path / "m.mat", {"ray_x": b.x[None], "ray_y": b.y[None],
                                          "ray_theta_x": b.theta_x[None]})
    with pytest.raises(LightFieldFileError, match="ray_theta_y"):
        load(tmp_path / "m.mat")
    scipy.io.savemat(tmp_path / "other.mat", {"banana": np.ones(3)})
    with pytest.raises(LightFieldFileError, match="banana"):
        load(tmp_path / "other.mat")


def test_mismatched_lengths(tmp_path):
    b = _rays().rays
    scipy.io.savemat(tmp_path / "m.mat", {"ray_x": b.x[None], "ray_y": b.y[None, :-1],
                                          "ray_theta_x": b.theta_x[None],
                                          "ray_theta_y": b.theta_y[None]})
    with pytest.raises(LightFieldFileError, match="mismatched lengths"):
        load(tmp_path / "m.mat")
    scipy.io.savemat(tmp_path / "c.mat", {"ray_x": b.x[None], "ray_y": b.y[None],
                                          "ray_theta_x": b.theta_x[None],
                                          "ray_theta_y": b.theta_y[None],
                                          "ray_color": b.color[:, :-3]})
    with pytest.raises(LightFieldFileError, match="ray_color"):
        load(tmp_path / "c.mat")


def test_nan_rays_counted_refused_or_dropped(tmp_path):
    lf = _rays(1000)
    b = lf.rays
    x = b.x.copy()
    ty = b.theta_y.copy()
    x[[5, 17]] = np.nan
    ty[17] = np.inf
    ty[900] = -np.inf
    col = b.color.copy()
    col[1, 400] = np.nan
    np.savez(tmp_path / "bad.npz", ray_x=x, ray_y=b.y, ray_theta_x=b.theta_x, ray_theta_y=ty,
             ray_color=col)
    with pytest.raises(LightFieldFileError, match=r"4 of 1000 rays"):
        load(tmp_path / "bad.npz")
    good = load(tmp_path / "bad.npz", invalid="drop")
    assert good.n_dropped == 4 and len(good) == 996
    keep = np.setdiff1d(np.arange(1000), [5, 17, 400, 900])
    np.testing.assert_array_equal(good.rays.x, b.x[keep])
    np.testing.assert_array_equal(good.rays.color, b.color[:, keep])
    with pytest.raises(ValueError, match="invalid"):
        load(tmp_path / "bad.npz", invalid="ignore")


def test_truncated_and_foreign_files(tmp_path):
    lf = _rays(20_000)
    p5 = save(tmp_path / "lf.mat", lf)
    data = p5.read_bytes()
    (tmp_path / "cut.mat").write_bytes(data[: len(data) // 2])
    with pytest.raises(LightFieldFileError, match="truncated or corrupt"):
        load(tmp_path / "cut.mat")
    b = lf.rays
    _write_v73(tmp_path / "lf73.mat", {"ray_x": b.x[None], "ray_y": b.y[None],
                                       "ray_theta_x": b.theta_x[None],
                                       "ray_theta_y": b.theta_y[None]})
    data = (tmp_path / "lf73.mat").read_bytes()
    (tmp_path / "cut73.mat").write_bytes(data[: len(data) // 2])
    with pytest.raises(LightFieldFileError, match="truncated or corrupt"):
        load(tmp_path / "cut73.mat")
    (tmp_path / "hdr_only.mat").write_bytes(data[:512])
    with pytest.raises(LightFieldFileError, match=r"7\.3"):
        load(tmp_path / "hdr_only.mat")
    pz = save(tmp_path / "lf.npz", lf)
    (tmp_path / "cut.npz").write_bytes(pz.read_bytes()[:3000])
    with pytest.raises(LightFieldFileError, match="npz"):
        load(tmp_path / "cut.npz")
    (tmp_path / "notes.txt").write_text("this is not a light field\n" * 20)
    with pytest.raises(LightFieldFileError, match="not a MATLAB"):
        load(tmp_path / "notes.txt")
    (tmp_path / "empty.mat").write_bytes(b"")
    with pytest.raises(LightFieldFileError, match="empty"):
        load(tmp_path / "empty.mat")
    with pytest.raises(FileNotFoundError):
        load(tmp_path / "nothing.mat")


def test_save_is_atomic_and_checks_suffix(tmp_path, monkeypatch):
    lf = _rays()
    with pytest.raises(ValueError, match=r"\.mat or \.npz"):
        save(tmp_path / "lf.txt", lf)
    p = save(tmp_path / "lf.mat", lf)
    before = p.read_bytes()

    def half_written(path, data, **kwargs):
        with open(path, "wb") as fh:
            fh.write(b"MATLAB 5.0 partial")
        raise OSError("disk full")

    monkeypatch.setattr(scipy.io, "savemat", half_written)
    with pytest.raises(OSError, match="disk full"):
        save(p, _rays(seed=9))
    assert p.read_bytes() == before
    assert sorted(f.name for f in tmp_path.iterdir()) == ["lf.mat"]


@pytest.mark.parametrize("layout", ["course", "rays"])
def test_load_memory_at_most_two_copies(tmp_path, layout):
    n = 1_000_000
    lf = _rays(n, color=(layout == "course"))
    p = save(tmp_path / "big.mat", lf, layout=layout)
    one_copy = (4 + (3 if layout == "course" else 0)) * 4 * n
    del lf
    tracemalloc.start()
    back = load(p)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert len(back) == n
    assert peak <= 2.2 * one_copy, f"peak {peak / one_copy:.2f} copies"


@pytest.mark.parametrize("n", [3, 4])
def test_v73_with_3_or_4_rays_is_transposed_back_not_guessed(tmp_path, n):
    # with 3 or 4 rays the 3×N colour and 4×N rays matrices are square: only the reader's
    # transpose (not a shape guess) puts rows and columns right
    rng = np.random.default_rng(n)
    x, y, tx, ty = (rng.normal(size=n).astype(np.float32) for _ in range(4))
    color = rng.random((3, n)).astype(np.float32)
    _write_v73(tmp_path / "course.mat", {"ray_x": x[None], "ray_y": y[None],
                                         "ray_theta_x": tx[None], "ray_theta_y": ty[None],
                                         "ray_color": color})
    lf = load(tmp_path / "course.mat")
    np.testing.assert_array_equal(lf.rays.x, x)
    np.testing.assert_array_equal(lf.rays.color, color)
    _write_v73(tmp_path / "rays.mat", {"rays": np.stack([x, tx, y, ty])})
    lf = load(tmp_path / "rays.mat")
    for got, want in ((lf.rays.x, x), (lf.rays.theta_x, tx), (lf.rays.y, y),
                      (lf.rays.theta_y, ty)):
        np.testing.assert_array_equal(got, want)
