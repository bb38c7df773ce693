"""What the report ran on: versions, the Mitsuba variant and why, CPUs, seeds, time, commit.

:func:`collect_environment` gathers it into a JSON-ready dictionary; nothing here computes
physics. Every probe is defensive: a missing package or a tree without git reads "not
installed" / ``None`` instead of failing the report.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

#: Distributions whose versions the report lists (distribution name, import label).
PACKAGES: tuple[tuple[str, str], ...] = (
    ("raycheck", "raycheck"),
    ("numpy", "numpy"),
    ("scipy", "scipy"),
    ("matplotlib", "matplotlib"),
    ("scikit-image", "skimage"),
    ("OpenEXR", "OpenEXR"),
    ("mitsuba", "mitsuba"),
    ("drjit", "drjit"),
    ("h5py", "h5py"),
    ("tqdm", "tqdm"),
    ("Jinja2", "jinja2"),
)


def package_versions() -> dict[str, str]:
    """Installed version of each package in :data:`PACKAGES` (``"not installed"`` if absent)."""
    out: dict[str, str] = {"python": platform.python_version()}
    for dist, label in PACKAGES:
        try:
            out[label] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[label] = "not installed"
    return out


def cpu_info() -> dict[str, Any]:
    """Logical CPUs of the machine and those this process may run on."""
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - non-Linux
        usable = os.cpu_count()
    return {"logical_cpus": os.cpu_count(), "usable_cpus": usable,
            "machine": platform.machine(), "processor": platform.processor() or None}


def git_commit(repo: str | os.PathLike[str] | None = None) -> dict[str, Any] | None:
    """``{"commit", "dirty"}`` of the git work tree holding ``repo`` (default: this package).

    Returns ``None`` when git is missing or the code is not in a work tree.
    """
    where = Path(repo) if repo is not None else Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                              text=True, timeout=10, check=True).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                cwd=where, capture_output=True, text=True, timeout=10,
                                check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": head, "dirty": bool(status.strip())}


def mitsuba_variant() -> dict[str, Any]:
    """The Mitsuba variant :func:`mitsuba_scenes.variants.select_variant` picks, and why.

    Returns ``{"name", "reason", "skipped"}``; ``name`` is ``None`` (with the error as the
    reason) when Mitsuba or the selector is unavailable.
    """
    try:
        from mitsuba_scenes.variants import select_variant

        choice = select_variant()
    except Exception as exc:  # any failure is reported, not raised: this is a diagnostic
        return {"name": None, "reason": f"{type(exc).__name__}: {exc}", "skipped": {}}
    return {"name": getattr(choice, "name", str(choice)),
            "reason": getattr(choice, "reason", ""),
            "skipped": dict(getattr(choice, "skipped", {}) or {})}


def collect_environment(*, seed: int, quick: bool, total_seconds: float | None = None,
                        part_seconds: dict[str, float] | None = None,
                        variant: dict[str, Any] | None = None) -> dict[str, Any]:
    """Everything the report's environment section shows, as a JSON-ready dictionary.

    Parameters
    ----------
    seed : int
        The master seed every part received.
    quick : bool
        Whether the quick (``True``) or full settings ran.
    total_seconds : float, optional
        Wall-clock time of the whole run (s).
    part_seconds : dict, optional
        Wall-clock seconds per part key.
    variant : dict, optional
        A pre-computed :func:`mitsuba_variant` record; probed here when omitted.
    """
    return {
        "date_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "mode": "quick" if quick else "full",
        "seed": int(seed),
        "seeds": {key: int(seed) for key in (part_seconds or {})},
        "seed_note": "every part receives the master seed and derives its own random streams "
                     "from it; the same seed reproduces every number except timings",
        "total_seconds": total_seconds,
        "part_seconds": dict(part_seconds or {}),
        "versions": package_versions(),
        "mitsuba_variant": variant if variant is not None else mitsuba_variant(),
        "cpu": cpu_info(),
        "platform": platform.platform(),
        "python_executable": sys.executable,
        "git": git_commit(),
    }
