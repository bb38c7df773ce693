"""One resource gate (paraxial.limits): every public callable with a count-like parameter
refuses a request far past the budget at once, without MemoryError.

The walk enumerates, with :mod:`inspect`, the public names of ``paraxial``, ``paraxial.lens``,
``paraxial.lightfield`` and ``mitsuba_scenes`` and then every public module of the two
packages (found with :mod:`pkgutil`; a module is public when no part of its dotted name starts
with ``_``); a callable is keyed by the first public name it is found under. Every
``(callable, count parameter)`` pair must have a request in :data:`REQUESTS` or a reason in
:data:`EXEMPT`, so a new public function with such a parameter and no gate fails here.
By rule, records (dataclasses whose ``__init__`` is generated: they store a number, allocate
nothing), :mod:`paraxial.limits` (the gate itself) and :mod:`paraxial.plotting` (draws the
arrays it is given; its ``n_*`` parameters are f-number arrays) are not walked.

Each request runs in a daemon thread joined with a 5 s hang guard and must be refused within
1 s, its small setup included (measured: 30 ms at most; an ungated request runs for minutes or
raises MemoryError).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _gate_requests import REQUESTS

from paraxial.limits import ResourceLimitError, raised

NAMESPACES = ("paraxial", "paraxial.lens", "paraxial.lightfield", "mitsuba_scenes")
PACKAGES = ("paraxial", "mitsuba_scenes")
NOT_WALKED = ("paraxial.limits", "paraxial.plotting")
#: Parameter names that size an allocation or a loop: counts of rays, samples, pixels,
#: steps, iterations, workers, chunks, and budgets.
COUNT = re.compile(r"^(n_\w+|\w+_rays|\w*spp|\w*pixels|workers|iterations|"
                   r"max_(rays|memory|workers|bytes|steps|passes)|chunk_\w+|\w+_chunk)$")

#: (callable, parameter) pairs that allocate nothing by that count, each with why.
EXEMPT: dict[tuple[str, str], str] = {
    ("paraxial.lightfield.model.decompose.threshold", "n_tests"):
        "a Bonferroni count in a formula; allocates nothing",
    ("paraxial.lightfield.model.spectra.score", "n_rays"):
        "the Poisson noise power in a formula (counted rays); allocates nothing",
    ("paraxial.lightfield.model.spectra.corrected_energy", "n_rays"):
        "the Poisson noise power in a formula (counted rays); allocates nothing",
    ("paraxial.thick_lens", "n_outside"): "a refractive index, not a count",
    ("paraxial.lightfield.Window.pixel", "n_pixels"): "arithmetic: the window's pixel size",
    ("paraxial.lightfield.draw_spec", "n_rays_range"): "draws numbers only; the rays are "
                                                       "made by synthesize (gated)",
    ("paraxial.lightfield.field_spec", "n_rays"): "states numbers only; the rays are made "
                                                  "by synthesize (gated)",
    ("paraxial.lens.trace.check_trace", "n_rays"): "the gate itself",
    ("paraxial.lens.trace.check_trace", "n_surfaces"): "the gate itself",
    ("mitsuba_scenes.render.check_spp", "spp"): "the gate itself",
    ("mitsuba_scenes.render.check_spp", "pass_spp"): "the gate itself",
    ("paraxial.lightfield.dither.check_dithered", "n_pixels"): "the gate itself",
    ("paraxial.lightfield.finder.texture.TextureDifference.exceeds", "n_sigma"):
        "a threshold in standard deviations, not a count",
    ("paraxial.lightfield.naive.threshold", "n_samples"): "arithmetic: a Bonferroni threshold",
    ("paraxial.lightfield.stream.declared_bytes", "n_rays"): "arithmetic: bytes for n rays",
    ("paraxial.lightfield.source.spread_index", "n_total"):
        "indexes at most min(n, n_total) rays of a source that holds n_total already",
    ("paraxial.lightfield.separate.layer_transfer", "n_kernel_rays"):
        "a cap: at most the given rays are used (gated: test_layer_transfer_kernel_rays)",
    ("paraxial.lightfield.separate.picture_on_grid", "n_rays"):
        "a scale factor: the expected image is multiplied by it",
    ("paraxial.lightfield.stream_write.write_hdf5", "hdf5_chunk"):
        "clamped to n_rays (min(hdf5_chunk, n_rays)); the chunks come from the caller",
    ("paraxial.lightfield.stream_write.write_zarr", "zarr_chunk"):
        "clamped to n_rays (min(zarr_chunk, n_rays)); the chunks come from the caller",
    ("paraxial.rendering.forward_budget.ray_budget", "n_rays"):
        "shares n_rays among the texels (allocates by texel); render, which traces them, "
        "is gated",
    ("paraxial.lightfield.finder.detect.sweep_regions", "n_ext"):
        "a finder step: n_ext is computed from the plan, each sample a gated refocus",
    ("paraxial.lightfield.finder.tails.extend_rising", "n_ext"):
        "a finder step: n_ext is computed from the plan, each sample a gated refocus",
    ("paraxial.lightfield.finder.sweep.SplitSweeper", "n_pixels"):
        "stores it; every sweep bins through paraxial.binning.accumulate (gated)",
}


def _is_record(cls: type) -> bool:
    init = vars(cls).get("__init__")
    return (dataclasses.is_dataclass(cls)
            and (init is None or init.__code__.co_filename == "<string>"))


def _modules() -> list[str]:
    """The namespaces, then every public module of the packages (sorted)."""
    found = set()
    for pkg in PACKAGES:
        for info in pkgutil.walk_packages(importlib.import_module(pkg).__path__, pkg + "."):
            if not any(part.startswith("_") for part in info.name.split(".")) and \
                    not info.name.startswith(NOT_WALKED):
                found.add(info.name)
    return list(NAMESPACES) + sorted(found - set(NAMESPACES))


def public_callables() -> dict[str, Callable[..., Any]]:
    """Qualified name -> callable, for the walked namespaces and modules."""
    out: dict[str, Callable[..., Any]] = {}
    seen: set[int] = set()
    for name in _modules():
        mod = importlib.import_module(name)
        names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
        for n in names:
            obj = getattr(mod, n)
            home = getattr(obj, "__module__", None) or ""
            if id(obj) in seen or not home.startswith(PACKAGES) or home.startswith(NOT_WALKED):
                continue
            if name not in NAMESPACES and home != name:
                continue  # imported from elsewhere: walked where it is defined
            seen.add(id(obj))
            if inspect.isfunction(obj):
                out[f"{name}.{n}"] = obj
            elif inspect.isclass(obj):
                if "__init__" in vars(obj) and not _is_record(obj):
                    out[f"{name}.{n}"] = obj
                for k, v in vars(obj).items():
                    f = v.__func__ if isinstance(v, classmethod | staticmethod) else v
                    if not k.startswith("_") and inspect.isfunction(f):
                        out[f"{name}.{n}.{k}"] = f
    return out


def count_parameters() -> set[tuple[str, str]]:
    """Every (callable, count-like parameter) pair of the public API."""
    return {(q, p) for q, f in public_callables().items()
            for p in inspect.signature(f).parameters if COUNT.match(p)}


def _run_guarded(fn: Callable[[], Any], timeout: float = 5.0
                 ) -> tuple[BaseException | str, float]:
    """The exception ``fn`` raised, ``"returned"``, or ``"hung"`` after ``timeout`` s; and the
    seconds it took (``timeout`` when it hung)."""
    box: list[BaseException | str] = []
    took = [timeout]

    def target() -> None:
        t0 = time.perf_counter()
        try:
            fn()
            box.append("returned")
        except BaseException as exc:  # MemoryError included: it is what we look for
            box.append(exc)
        took[0] = time.perf_counter() - t0

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(timeout)
    return (box[0] if box else "hung"), took[0]


def test_every_count_parameter_is_gated_or_exempt() -> None:
    """A new public callable with a count parameter must get a request here (or a reason)."""
    found = count_parameters()
    missing = found - set(REQUESTS) - set(EXEMPT)
    assert not missing, f"public count parameters with no gate test: {sorted(missing)}"
    stale = (set(REQUESTS) | set(EXEMPT)) - found
    assert not stale, f"entries for parameters the API no longer has: {sorted(stale)}"
    assert len(EXEMPT) <= 24


@pytest.mark.parametrize("key", sorted(REQUESTS), ids=lambda k: f"{k[0]}:{k[1]}")
def test_a_request_past_the_budget_is_refused_at_once(key: tuple[str, str]) -> None:
    outcome, seconds = _run_guarded(REQUESTS[key])
    assert outcome != "hung", f"{key}: still running after 5 s"
    assert outcome != "returned", f"{key}: a request far past the budget was accepted"
    assert not isinstance(outcome, MemoryError), f"{key}: MemoryError"
    assert seconds < 1.0, f"{key}: refused after {seconds:.2f} s (setup included), not at once"
    assert isinstance(outcome, ValueError), f"{key}: {type(outcome).__name__}: {outcome}"
    msg = str(outcome)
    assert key[1] in msg, f"{key}: the message does not name {key[1]}: {msg}"
    if isinstance(outcome, ResourceLimitError) and "budget" in msg:
        assert re.search(r"--max-(memory|rays)", msg) and "Limits(" in msg, \
            f"{key}: the message does not say how to raise the budget: {msg}"


# ------------------------------------------------------------------ files


#: Callables with a ``path`` that write what they are given, or read only a few header bytes.
FILE_EXEMPT: dict[str, str] = {
    "mitsuba_scenes.exr.write_exr": "writes the image it is given",
    "paraxial.atomic.atomic_path": "names a temporary path; writes nothing itself",
    "paraxial.atomic.write_bytes": "writes the bytes it is given",
    "paraxial.atomic.write_text": "writes the text it is given",
    "paraxial.output_dir.check_output_file": "stat only, and an empty probe file beside it: "
                                             "reads no byte of the path",
    "paraxial.lens.save": "writes the prescription it is given",
    "paraxial.lightfield.save": "writes the light field it is given",
    "paraxial.user_files.check_user_path": "stat only: reads no byte of the file",
    "paraxial.user_files.open_user_file": "opens the file; its caller sizes what it reads",
    "paraxial.user_files.shown": "formats the path; touches no file",
    "paraxial.lightfield.stream_write.write_hdf5": "writes the chunks it is given",
    "paraxial.lightfield.stream_write.write_zarr": "writes the chunks it is given",
    "paraxial.lightfield.stream.file_format": "reads the first bytes (the format's magic)",
    "paraxial.lightfield.stream.declared_size": "reads the metadata: the sizes the readers "
                                                "check against the budget",
}
#: The budget the file requests run under: every file below needs more to be read.
FILE_BUDGET = 10_000


def _lens_file(d: Path) -> Path:
    from paraxial import lens

    p = d / "padded.lens"  # 100 kB: a valid prescription after 2000 comment lines
    p.write_text("# padding\n" * 10_000 + lens.to_text(lens.builtin("best_form_singlet", 0.05,
                                                                     f_number=4.0)))
    return p


def _field_file(d: Path) -> Path:
    from paraxial.lightfield import noise_lightfield, save

    return save(d / "field.npz", noise_lightfield(5000, rng=0))  # 4 x 20 kB of rays


def _exr_file(d: Path) -> Path:
    from mitsuba_scenes.exr import write_exr

    return write_exr(d / "image.exr", np.ones((100, 100, 3), np.float32))  # 270 kB to read


def _junk_file(d: Path) -> Path:
    """100 kB that no lens reader gets to parse: its size is refused first."""
    p = d / "junk.txt"
    p.write_text("x" * 100_000)
    return p


#: name -> (make the file, read it, whether it reads within the default budget).
FILE_REQUESTS: dict[str, tuple[Callable[[Path], Path], Callable[[Path], Any], bool]] = {
    "mitsuba_scenes.exr.read_exr": (_exr_file, lambda p: _call("mitsuba_scenes.exr.read_exr",
                                                               p)(), True),
    "paraxial.lens.load": (_lens_file, lambda p: _call("paraxial.lens.load", p)(), True),
    "paraxial.lightfield.load": (_field_file, lambda p: _call("paraxial.lightfield.load", p)(),
                                 True),
    "paraxial.lightfield.stream.ChunkedSource":
        (_field_file, lambda p: _call("paraxial.lightfield.stream.ChunkedSource", p)(), True),
    "paraxial.lightfield.stream.open_lightfield":
        (_field_file, lambda p: _call("paraxial.lightfield.stream.open_lightfield", p)(), True),
    **{f"paraxial.lens.readers.{name}": (_junk_file, (lambda n: lambda p: _call(
        f"paraxial.lens.readers.{n}", p)())(name), name.startswith("common."))
       for name in ("codev.read_codev", "zemax.read_zemax", "lens_table.read_lens_table",
                    "common.read_lens_bytes", "common.read_lens_text")},
}


def _call(path: str, *args: Any) -> Callable[[], Any]:
    def run() -> Any:
        mod, _, name = path.rpartition(".")
        obj = importlib.import_module(mod)
        for part in name.split("."):
            obj = getattr(obj, part)
        return obj(*args)
    return run


def file_parameters() -> set[str]:
    """Every public callable with a ``path`` parameter."""
    return {q for q, f in public_callables().items() if "path" in inspect.signature(f).parameters}


def test_every_file_parameter_is_gated_or_exempt() -> None:
    found = file_parameters()
    missing = found - set(FILE_REQUESTS) - set(FILE_EXEMPT)
    assert not missing, f"public callables reading a path with no gate test: {sorted(missing)}"
    stale = (set(FILE_REQUESTS) | set(FILE_EXEMPT)) - found
    assert not stale, f"entries for callables the API no longer has: {sorted(stale)}"


@pytest.mark.parametrize("name", sorted(FILE_REQUESTS))
def test_a_file_past_the_budget_is_refused_naming_it(name: str, tmp_path: Path) -> None:
    make, read, reads = FILE_REQUESTS[name]
    path = make(tmp_path)
    if reads:
        read(path)  # within the default budget it reads
    with raised(memory_bytes=FILE_BUDGET):
        outcome, seconds = _run_guarded(lambda: read(path))
    assert isinstance(outcome, ResourceLimitError), f"{name}: {outcome!r}"
    assert str(path) in str(outcome) and "--max-memory" in str(outcome), str(outcome)
    assert seconds < 1.0, f"{name}: refused after {seconds:.2f} s"
