"""Part 4's resolution and speed figures: the numbers they show, their "not run" path, and
that the part includes them (expected values worked out by hand from tiny tables)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from compare.parts.light_field.bench_report import (
    FRONTIER_PNG,
    RESOLUTION_PNG,
    SPEED_PNG,
    _limits,
    resolution_figure,
    speed_figure,
)
from compare.parts.light_field.bench_results import (
    resolution_limit,
    resolved_fractions,
    speed_rows,
    speed_stats,
    summarise_resolution,
)
from compare.report.embed import MIN_TEXT_PX, figure_layout
from paraxial.plotting.lightfield_bench import plot_resolution, plot_speed

SEPS = (1.0, 2.0, 3.0)
SHARES = (0.5, 0.1)


def _row(sep: float, share: float, naive: tuple[bool, bool], today: tuple[bool, bool],
         model: tuple[bool, bool], spurious: int = 0) -> dict:
    return {"separation_dof": sep, "share": share,
            "naive": {"hit": list(naive), "spurious": 0},
            "today": {"hit": list(today), "spurious": 0},
            "model": {"hit": list(model), "spurious": spurious}}


YES, HALF = (True, True), (True, False)
#: share 0.5: model resolves 1 of 2 at sep 1, both at 2 and 3 -> limit 2; share 0.1: both at
#: sep 1, 1 of 2 at sep 2, both at 3 -> limit 3 (the break at 2 counts). Naive: never both.
ROWS = [_row(1.0, 0.5, HALF, YES, YES), _row(1.0, 0.5, HALF, YES, HALF, spurious=2),
        _row(2.0, 0.5, HALF, YES, YES), _row(2.0, 0.5, HALF, YES, YES),
        _row(3.0, 0.5, HALF, YES, YES), _row(3.0, 0.5, HALF, YES, YES, spurious=1),
        _row(1.0, 0.1, HALF, HALF, YES), _row(1.0, 0.1, HALF, YES, YES),
        _row(2.0, 0.1, HALF, YES, HALF), _row(2.0, 0.1, HALF, YES, YES),
        _row(3.0, 0.1, HALF, YES, YES), _row(3.0, 0.1, HALF, YES, YES)]


def test_resolved_fractions_and_limits_from_a_hand_table():
    frac, count, spur = resolved_fractions(ROWS, SEPS, SHARES, "model")
    assert frac == [[0.5, 1.0, 1.0], [1.0, 0.5, 1.0]]
    assert count == [[2, 2, 2], [2, 2, 2]]
    assert spur == [[2, 0, 1], [0, 0, 0]]
    s = summarise_resolution(ROWS, SEPS, SHARES)
    assert s["model"]["limit_dof"] == [2.0, 3.0]
    assert s["model"]["spurious_total"] == 3
    assert s["today"]["limit_dof"] == [1.0, 2.0]
    assert s["naive"]["limit_dof"] == [None, None]


def test_resolution_given_the_far_reference_from_a_hand_table():
    # model, share 0.5, far reference 3: case 0 resolves at 2 and 3, case 1 never (it misses a
    # picture even far apart): all cases [0, 0.5 | 0.5], no limit over (1, 2); given far,
    # only case 0: [0, 1 | 1], limit 2
    rows = []
    for case, model in ((0, (HALF, YES, YES)), (1, (HALF, HALF, HALF))):
        for sep, m in zip(SEPS, model, strict=True):
            rows.append(_row(sep, 0.5, HALF, YES, m) | {"case": case})
    s = summarise_resolution(rows, SEPS, (0.5,), far=3.0)
    assert s["model"]["resolved"] == [[0.0, 0.5, 0.5]] and s["model"]["limit_dof"] == [None]
    assert s["model"]["resolved_given_far"] == [[0.0, 1.0, 1.0]]
    assert s["model"]["cases_given_far"] == [1] and s["model"]["limit_given_far_dof"] == [2.0]
    assert s["naive"]["cases_given_far"] == [0] and s["naive"]["limit_given_far_dof"] == [None]
    assert "resolved_given_far" not in summarise_resolution(ROWS, SEPS, SHARES)["model"]
    # the far reference is not in the limit's grid: today misses one of three cases at 3
    more = [*rows, _row(3.0, 0.5, HALF, HALF, YES) | {"case": 2}]
    with_far = summarise_resolution(more, SEPS, (0.5,), far=3.0)
    assert with_far["today"]["resolved"] == [[1.0, 1.0, 2 / 3]]
    assert with_far["today"]["limit_dof"] == [1.0]
    assert summarise_resolution(more, SEPS, (0.5,))["today"]["limit_dof"] == [None]
    with pytest.raises(ValueError, match="far 5"):
        summarise_resolution(rows, SEPS, (0.5,), far=5.0)
    text = _limits(s)
    assert "model finder > 2 at share 0.5 (spurious 0) [over the cases it resolves at 3: 2 " \
           "at share 0.5 (1 case)]" in text
    assert "naive 200-step sweep > 2 at share 0.5 (spurious 0) [over the cases it resolves " \
           "at 3: - at share 0.5 (0 cases)]" in text


def test_resolution_limit_edges():
    assert resolution_limit((3.0, 1.0, 2.0), (0.95, 0.8, 0.9)) == 2.0   # unsorted input
    assert resolution_limit((1.0, 2.0), (1.0, float("nan"))) is None     # empty largest cell
    assert resolution_limit((1.0, 2.0), (1.0, 0.89)) is None
    with pytest.raises(ValueError, match="level"):
        resolution_limit((1.0,), (1.0,), level=0.0)
    with pytest.raises(ValueError, match="separations and fractions"):
        resolution_limit((1.0, 2.0), (1.0,))
    with pytest.raises(ValueError, match=r"separation_dof 1\.5"):
        resolved_fractions([_row(1.5, 0.5, YES, YES, YES)], SEPS, SHARES, "model")
    with pytest.raises(ValueError, match="finder"):
        resolved_fractions(ROWS, SEPS, SHARES, "oracle")


def _model_json(path: Path, rows: list[tuple[int, float, float, float]]) -> Path:
    """A model-bench file: rows of (n_rays, naive s, today s, model s)."""
    path.write_text(json.dumps({"rows": [
        {"seed": i, "n_rays": n, "naive": {"seconds": a}, "today": {"seconds": b},
         "model": {"seconds": c}} for i, (n, a, b, c) in enumerate(rows)]}))
    return path


#: speed-ups (naive / finder): today 2, 1, 4, 8, 0.5; model 5, 2, 8, 20, 10
SPEED = [(500_000, 10.0, 5.0, 2.0), (2_000_000, 4.0, 4.0, 2.0), (3_000_000, 8.0, 2.0, 1.0),
         (6_000_000, 16.0, 2.0, 0.8), (9_000_000, 5.0, 10.0, 0.5)]


def test_speed_rows_and_stats_from_a_hand_table(tmp_path):
    rows = speed_rows([_model_json(tmp_path / "lightfield_model.json", SPEED)])
    assert [r["today"] for r in rows] == [2.0, 1.0, 4.0, 8.0, 0.5]
    assert [r["model"] for r in rows] == [5.0, 2.0, 8.0, 20.0, 10.0]
    t = speed_stats(rows, "today")
    assert (t["median"], t["worst"]) == (2.0, 0.5)
    big, mid = t["ranges"]
    assert (big["target"], big["fields"], big["worst"], big["meeting"]) == (15.0, 2, 0.5, 0)
    assert (mid["target"], mid["fields"], mid["worst"], mid["meeting"]) == (5.0, 2, 1.0, 0)
    m = speed_stats(rows, "model")
    assert (m["median"], m["worst"]) == (8.0, 2.0)
    assert (m["ranges"][0]["meeting"], m["ranges"][1]["meeting"]) == (1, 1)
    with pytest.raises(ValueError, match="rows"):
        speed_stats([], "model")


def test_plot_speed_prints_median_and_worst_and_is_legible(tmp_path):
    path, stats = plot_speed(tmp_path / "s.png", [1e6, 2e6, 6e6, 8e6],
                             {"a": [3.0, 1.0, 2.0, 10.0], "b": [4.0, 4.0, 4.0, 0.25]},
                             [(5e6, math.inf, 15.0), (1e6, 5e6, 5.0)])
    assert stats == {"a": {"median": 2.5, "worst": 1.0}, "b": {"median": 4.0, "worst": 0.25}}
    assert figure_layout(path)["text_px"] >= MIN_TEXT_PX
    with pytest.raises(ValueError, match=r"speedups\['a'\]"):
        plot_speed(tmp_path / "t.png", [1e6, 2e6], {"a": [1.0]}, [])
    with pytest.raises(ValueError, match="n_rays"):
        plot_speed(tmp_path / "t.png", [0.0], {"a": [1.0]}, [])


def test_plot_resolution_is_legible_and_checks_shapes(tmp_path):
    path = plot_resolution(tmp_path / "r.png", SEPS, SHARES,
                           {"x": [[0.0, 0.5, 1.0], [0.0, float("nan"), 1.0]],
                            "y": [[1.0, 1.0, 1.0], [0.5, 1.0, 1.0]],
                            "z": [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]})
    lay = figure_layout(path)
    assert lay["wide"] and lay["text_px"] >= MIN_TEXT_PX
    with pytest.raises(ValueError, match=r"resolved\['x'\] must have shape \(2, 3\)"):
        plot_resolution(tmp_path / "r.png", SEPS, SHARES, {"x": [[1.0, 1.0, 1.0]]})
    with pytest.raises(ValueError, match="separations"):
        plot_resolution(tmp_path / "r.png", (0.0, 1.0), SHARES, {"x": [[1, 1], [1, 1]]})


def test_tick_labels_skip_crowded_ticks_and_name_the_far_reference():
    from paraxial.plotting.lightfield_bench import _tick_labels

    got = _tick_labels(np.array([0.75, 1.0, 1.25, 1.5, 2.0, 12.0]), 12.0)
    assert got == ["0.75", "1", "", "1.5", "2", "12\n(far)"]


def test_not_run_when_the_files_are_absent(tmp_path):
    fig, met = resolution_figure(tmp_path, tmp_path / "lightfield_resolution.json")
    assert "not run" in fig.caption and met == {"resolution": None}
    assert (tmp_path / RESOLUTION_PNG).is_file()
    fig, met = speed_figure(tmp_path, [tmp_path / "missing.json"])
    assert "not run" in fig.caption and met == {"speed": None}
    assert figure_layout(tmp_path / SPEED_PNG)["text_px"] >= MIN_TEXT_PX


def _resolution_json(path: Path) -> Path:
    data = {"layout": "concentric", "cases_per_cell": 2,
            "summary": summarise_resolution(ROWS, SEPS, SHARES)}
    path.write_text(json.dumps(data).replace("NaN", "null"))
    return path


def test_the_part_includes_both_figures_when_the_files_exist(tmp_path):
    from compare.parts.light_field.family_report import BENCH_JSON, family_section

    res = _resolution_json(tmp_path / "lightfield_resolution.json")
    speed = _model_json(tmp_path / "lightfield_model_x.json", SPEED)
    sec = family_section(tmp_path, bench_json=BENCH_JSON, resolution_json=res,
                         speed_jsons=[speed], frontier_jsons=[tmp_path / "none.json"])
    figs = {f.path: f for f in sec.figures}
    assert RESOLUTION_PNG in figs and SPEED_PNG in figs and FRONTIER_PNG in figs
    assert "not run" in figs[FRONTIER_PNG].caption        # its file was not given
    assert (tmp_path / RESOLUTION_PNG).is_file() and (tmp_path / SPEED_PNG).is_file()
    assert "not run" not in figs[RESOLUTION_PNG].caption
    assert "model finder 2 at share 0.5, 3 at share 0.1 (spurious 3)" in \
        figs[RESOLUTION_PNG].caption
    assert "naive 200-step sweep > 3 at share 0.5" in figs[RESOLUTION_PNG].caption
    assert "model finder: median 8.0×, worst 2.0×" in figs[SPEED_PNG].caption
    assert sec.metrics["resolution"]["model"] == [2.0, 3.0]
    assert sec.metrics["speed"]["today"]["median"] == 2.0
