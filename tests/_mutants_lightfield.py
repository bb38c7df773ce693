"""Run tests/test_lightfield_model_cases.py under each mutation of the finders and print which
tests fail (the mutation table in tests/README.md). Not collected by pytest (leading
underscore); run from the repository root::

    PYTHONPATH=$PWD python tests/_mutants_lightfield.py [NAME ...]

Each mutant patches one module attribute for the run (``pytest.MonkeyPatch``), nothing on
disk.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import pytest


def _exclude_wide(mp: pytest.MonkeyPatch) -> None:
    """Model: a new layer's exclusion radius 10 DoF instead of 1 (greedy.py)."""
    import paraxial.lightfield.model.greedy as g
    mp.setattr(g, "EXCLUDE_DOF", 10.0)


def _place_shifted(mp: pytest.MonkeyPatch) -> None:
    """Model: every layer placed 1.5 grid steps (0.75 DoF) deeper (greedy.py ``_place``)."""
    import paraxial.lightfield.model.greedy as g
    orig = g._place

    def shifted(st, d0, step, fit):
        d, unc, s, sig = orig(st, d0, step, fit)
        return d + 1.5 * step, unc, s, sig
    mp.setattr(g, "_place", shifted)


def _model_threshold_up(mp: pytest.MonkeyPatch) -> None:
    """Model: the stopping threshold ×3 (greedy.py ``threshold``)."""
    import paraxial.lightfield.model.greedy as g
    orig = g.threshold
    mp.setattr(g, "threshold", lambda *a, **k: 3.0 * orig(*a, **k))


def _far_planes_off(mp: pytest.MonkeyPatch) -> None:
    """Model: no far plane ever chosen (find.py's call of ``far_references`` returns none)."""
    import paraxial.lightfield.model.find as f
    mp.setattr(f, "far_references", lambda *a, **k: [])


def _far_blur_ignored(mp: pytest.MonkeyPatch) -> None:
    """Model: the angle bins' own blur ignored (``bin_blur`` 1 in every histogram, as
    decompose.py calls it): a layer is modelled unblurred by the bins wherever it lies."""
    import numpy as np

    import paraxial.lightfield.model.decompose as d
    orig = d.bin_blur
    mp.setattr(d, "bin_blur", lambda hist, dist: np.ones_like(orig(hist, dist)))


def _search_place_shifted(mp: pytest.MonkeyPatch) -> None:
    """Search: every level-C picture placed 2.5 mm (0.76 model DoF, 2.4 of its own) deeper
    (core.py's call of ``place``)."""
    import paraxial.lightfield.finder.core as c
    orig = c.place

    def shifted(*a, **k):
        kept = orig(*a, **k)
        for cand in kept:
            cand.distance += 0.0025
        return kept
    mp.setattr(c, "place", shifted)


def _search_one_picture(mp: pytest.MonkeyPatch) -> None:
    """Search: only the most significant picture kept (as if every pair were merged; the
    result of core.py ``_resolve_all``, after the faint survey, which alone refills a
    picture the verdict drops)."""
    import paraxial.lightfield.finder.core as c
    orig = c._resolve_all

    def one(*a, **k):
        out = orig(*a, **k)
        return [max(out, key=lambda q: q.prominence / q.noise)] if out else out
    mp.setattr(c, "_resolve_all", one)


def _search_threshold_up(mp: pytest.MonkeyPatch) -> None:
    """Search: every Bonferroni threshold ×3 (core.py ``bonferroni_k``)."""
    import paraxial.lightfield.finder.core as c
    orig = c.bonferroni_k
    mp.setattr(c, "bonferroni_k", lambda *a, **k: 3.0 * orig(*a, **k))


MUTANTS: dict[str, Callable[[pytest.MonkeyPatch], None]] = {
    "exclude_wide": _exclude_wide, "place_shifted": _place_shifted,
    "far_planes_off": _far_planes_off, "far_blur_ignored": _far_blur_ignored,
    "model_threshold_up": _model_threshold_up, "search_place_shifted": _search_place_shifted,
    "search_one_picture": _search_one_picture, "search_threshold_up": _search_threshold_up}


class _Report:
    def __init__(self) -> None:
        self.failed: list[str] = []
        self.passed: list[str] = []

    def pytest_runtest_logreport(self, report) -> None:
        if report.when == "call":
            (self.failed if report.outcome == "failed" else self.passed).append(
                report.nodeid.split("::")[-1] + ("" if report.outcome != "skipped"
                                                 else " (xfail)"))


def main(names: list[str]) -> int:
    """Each mutant in a process of its own (a fresh import of the finders and the tests)."""
    import subprocess

    if len(names) != 1:
        for name in names or list(MUTANTS):
            subprocess.run([sys.executable, __file__, name], check=False)
        return 0
    for name in names:
        mp = pytest.MonkeyPatch()
        MUTANTS[name](mp)
        rep = _Report()
        try:
            pytest.main(["-q", "-p", "no:cacheprovider", "-p", "no:randomly",
                         "tests/test_lightfield_model_cases.py"], plugins=[rep])
        finally:
            mp.undo()
        print(f"MUTANT {name}: failed {rep.failed}; passed {rep.passed}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
