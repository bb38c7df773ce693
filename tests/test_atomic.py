"""Atomic writes: all-or-nothing files and directories, ordinary permissions, no debris."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

import paraxial.atomic as atomic
from paraxial.atomic import atomic_path, staged_directory, write_bytes, write_text
from paraxial.output_dir import MARKER


def umask() -> int:
    m = os.umask(0o022)
    os.umask(m)
    return m


def test_write_text_and_bytes(tmp_path):
    p = write_text(tmp_path / "a" / "b.txt", "héllo\n")
    assert p.read_text(encoding="utf-8") == "héllo\n"
    write_bytes(p, b"\x00\x01")
    assert p.read_bytes() == b"\x00\x01"
    assert sorted(x.name for x in p.parent.iterdir()) == ["b.txt"]  # no temp files left
    mode = stat.S_IMODE(os.stat(p).st_mode)
    assert mode == 0o666 & ~umask()


def test_atomic_path_keeps_suffix_and_old_content_on_failure(tmp_path):
    target = tmp_path / "fig.png"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_text("half-writ")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [x.name for x in tmp_path.iterdir()] == ["fig.png"]
    with atomic_path(target, suffix=".exr") as tmp:
        assert tmp.name.endswith(".exr")
        tmp.write_text("new")
    assert target.read_text() == "new"


def test_staged_directory_replaces_only_on_success(tmp_path):
    out = tmp_path / "out"
    with staged_directory(out) as stage:
        assert stage.parent == tmp_path and not any(stage.iterdir())
        (stage / "one.txt").write_text("1")
    assert (out / "one.txt").read_text() == "1"
    assert (out / MARKER).is_file()
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o777 & ~umask()
    with pytest.raises(ValueError), staged_directory(out) as stage:
        (stage / "two.txt").write_text("2")
        raise ValueError("part failed")
    assert sorted(x.name for x in out.iterdir()) == sorted([MARKER, "one.txt"])
    with staged_directory(out) as stage:
        (stage / "three.txt").write_text("3")
    assert sorted(x.name for x in out.iterdir()) == sorted([MARKER, "three.txt"])
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out"]  # no staging/old/lock debris


def test_staged_directory_restores_old_output_if_the_swap_fails(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("an earlier result")
    (out / "keep.txt").write_text("precious")
    real_replace = os.replace
    calls = []

    def flaky_replace(src, dst):
        calls.append((Path(src), Path(dst)))
        if Path(src).name.startswith(".out.staging-"):  # moving the stage into place
            raise OSError("disk hiccup")
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", flaky_replace)
    with pytest.raises(OSError, match="hiccup"), staged_directory(out) as stage:
        (stage / "new.txt").write_text("new")
    monkeypatch.setattr(atomic.os, "replace", real_replace)
    assert (out / "keep.txt").read_text() == "precious"
    assert [d.name for s, d in calls if s.name.startswith(".out.staging-")] == ["out"]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out"]


def _record_calls(monkeypatch) -> list[tuple[str, int]]:
    """Record os.fsync and os.replace in order, each with the inode it acted on."""
    calls: list[tuple[str, int]] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        calls.append(("fsync", os.fstat(fd).st_ino))
        return real_fsync(fd)

    def replace(src, dst):
        calls.append(("replace", os.stat(src).st_ino))
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "fsync", fsync)
    monkeypatch.setattr(atomic.os, "replace", replace)
    return calls


def test_atomic_file_is_fsynced_before_the_rename_then_its_folder(tmp_path, monkeypatch):
    calls = _record_calls(monkeypatch)
    target = tmp_path / "a.json"
    with atomic_path(target) as tmp:
        tmp.write_text("{}")
    ino = os.stat(target).st_ino
    dir_ino = os.stat(tmp_path).st_ino
    assert calls == [("fsync", ino), ("replace", ino), ("fsync", dir_ino)]


def test_staged_folder_is_fsynced_before_the_swap(tmp_path, monkeypatch):
    out = tmp_path / "out"
    with staged_directory(out) as stage:
        stage_ino = os.stat(stage).st_ino
    calls = _record_calls(monkeypatch)
    with staged_directory(out) as stage:
        stage_ino = os.stat(stage).st_ino
    swap = calls.index(("replace", stage_ino))
    assert ("fsync", stage_ino) in calls[:swap]
    assert calls[swap + 1:] == [("fsync", os.stat(tmp_path).st_ino)]
