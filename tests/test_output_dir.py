"""``--out`` safety: what may be replaced, the marker, leftovers of killed runs, the lock,
signals, and the fsync-before-rename order of the atomic writers."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading

import pytest

import paraxial.atomic as atomic
from compare.cli import main
from paraxial.atomic import atomic_path, staged_directory
from paraxial.output_dir import (
    MARKER,
    OutputDirError,
    resolve_output_dir,
    sweep_leftovers,
    target_lock,
)


def _refused(capsys, out: str) -> str:
    """Run ``raycheck lens --out OUT``; it must exit 2 and name --out; return stderr."""
    assert main(["lens", "--out", out, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "Traceback" not in err
    return err


def test_refuses_a_regular_file_and_keeps_it(tmp_path, capsys):
    f = tmp_path / "F"
    f.write_text("data\n")
    assert "not a folder" in _refused(capsys, str(f))
    assert f.read_text() == "data\n"


def test_refuses_a_folder_of_the_users_files(tmp_path, capsys):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "thesis.tex").write_text("precious")
    err = _refused(capsys, str(d))
    assert "did not write" in err and MARKER in err
    assert (d / "thesis.tex").read_text() == "precious"


def test_refuses_the_current_folder_dot_and_empty(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("keep")
    assert "current folder" in _refused(capsys, ".")
    assert "current folder" in _refused(capsys, str(tmp_path.parent))  # contains the cwd
    with pytest.raises(SystemExit) as exc:
        main(["lens", "--out", "", "--no-progress"])
    assert exc.value.code == 2
    assert "--out" in capsys.readouterr().err
    with pytest.raises(OutputDirError, match="current folder"):
        resolve_output_dir("")
    assert (tmp_path / "notes.txt").read_text() == "keep"


def test_refuses_root_and_a_path_through_a_file(tmp_path, capsys):
    assert "root of the file system" in _refused(capsys, "/")
    f = tmp_path / "passwd"
    f.write_text("root:x:0:0\n")
    err = _refused(capsys, str(f / "x"))
    assert f"{f} is a file, not a folder" in err
    assert f.read_text() == "root:x:0:0\n"


def test_refuses_a_symlink_and_leaves_its_target_alone(tmp_path, capsys):
    real = tmp_path / "real"
    real.mkdir()
    (real / MARKER).write_text("an earlier result")
    (real / "old.png").write_text("old")
    link = tmp_path / "link"
    link.symlink_to(real)
    assert "symbolic link" in _refused(capsys, str(link))
    assert sorted(p.name for p in real.iterdir()) == sorted([MARKER, "old.png"])
    assert link.is_symlink()


def test_a_marked_result_is_replaced_and_says_who_wrote_it(tmp_path):
    out = tmp_path / "out"
    assert main(["lens", "--out", str(out), "--no-progress"]) == 0
    marker = (out / MARKER).read_text()
    assert '"command"' in marker and "lens" in marker
    (out / "stale.txt").write_text("from the first run")
    assert main(["lens", "--out", str(out), "--no-progress"]) == 0
    assert not (out / "stale.txt").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_leftovers_of_killed_runs_are_swept_and_a_stranded_result_restored(tmp_path):
    out = tmp_path / "out"
    (tmp_path / ".out.staging-k1").mkdir()
    (tmp_path / ".out.staging-k1" / "half.png").write_text("half")
    stranded = tmp_path / ".out.old-k2" / "previous"
    stranded.mkdir(parents=True)
    (stranded / MARKER).write_text("")
    (stranded / "result.json").write_text("{}")
    (tmp_path / ".other.staging-k3").mkdir()  # another target's: not ours to touch
    notes: list[str] = []
    sweep_leftovers(out, notice=notes.append)
    assert (out / "result.json").read_text() == "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.staging-k3", "out"]
    assert any("restored" in n for n in notes) and any("staging-k1" in n for n in notes)
    # a later run (its swap completed, the old folder not yet removed): the old one goes
    (tmp_path / ".out.old-k4" / "previous").mkdir(parents=True)
    with staged_directory(out) as stage:
        (stage / "new.txt").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == sorted([MARKER, "new.txt"])
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.staging-k3", "out"]


def test_a_second_run_on_the_same_target_waits_for_the_first(tmp_path):
    out = tmp_path / "out"
    done = threading.Event()
    errors: list[BaseException] = []

    def second() -> None:
        try:
            with staged_directory(out) as stage:
                (stage / "second.txt").write_text("2")
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)
        done.set()

    with target_lock(out.resolve(), notice=lambda line: None):
        t = threading.Thread(target=second)
        t.start()
        assert not done.wait(0.5)  # blocked on the lock, not failing
    t.join(10)
    assert done.is_set() and not errors
    assert (out / "second.txt").read_text() == "2"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_two_concurrent_cli_runs_both_succeed(tmp_path):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "compare.cli", "lens", "--out", str(out), "--no-progress"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    results = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], results
    assert (out / MARKER).is_file() and (out / "result.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


_SLOW_RUN = """
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal (xdist ignores it)
from pathlib import Path
import compare.parts.lens as lens

def slow(out_dir, **kw):
    (Path(out_dir) / "half-written.png").write_text("half")
    print("started", flush=True)
    time.sleep(60)

lens.run = slow
from compare.cli import main
sys.exit(main(["lens", "--out", sys.argv[1], "--no-progress"]))
"""


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_signal_aborts_cleanly(tmp_path, sig):
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("")
    (out / "previous.txt").write_text("kept")
    p = subprocess.Popen([sys.executable, "-c", _SLOW_RUN, str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 128 + sig
    lines = err.strip().splitlines()
    assert len(lines) == 1 and signal.Signals(sig).name in lines[0], err
    assert "Traceback" not in err
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out"]  # staging removed
    assert (out / "previous.txt").read_text() == "kept"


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
