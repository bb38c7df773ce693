"""Part 4's frontier figure (bench/bench_lightfield_frontier.py's results): its numbers worked
out by hand from tiny tables, today's finder joined on the same seeds, its "not run" path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from compare.parts.light_field.bench_report import FRONTIER_PNG, frontier_figure
from compare.parts.light_field.bench_results import frontier_rows, frontier_summary, today_on
from compare.report.embed import MIN_TEXT_PX, figure_layout
from paraxial.plotting.lightfield_bench import plot_frontier

T, F = True, False


def _entry(hit: tuple[bool, ...], spurious: int, seconds: float) -> dict:
    return {"hit": list(hit), "spurious": spurious, "seconds": seconds}


#: The reference's hits: 2 of field 10's three pictures, field 11's one (3 in all).
#: cheap: 1 of them (field 10's first), 1 spurious; speed-ups 10/5 = 2, 30/10 = 3.
#: fast: all 3 and field 10's third, 2 spurious; speed-ups 10, 20.
ROWS = [
    {"seed": 10, "n_rays": 2_000_000, "naive": _entry((T, T, F), 0, 10.0),
     "cheap": _entry((T, F, F), 1, 5.0), "fast": _entry((T, T, T), 0, 1.0)},
    {"seed": 11, "n_rays": 6_000_000, "naive": _entry((T,), 0, 30.0),
     "cheap": _entry((F,), 0, 10.0), "fast": _entry((T,), 2, 1.5)},
]


def test_frontier_summary_from_a_hand_table():
    s = frontier_summary(ROWS, ["cheap", "fast"])
    assert (s["naive_hits"], s["fields"]) == (3, 2)
    c, f = s["cheap"], s["fast"]
    assert c["recall_of_naive"] == pytest.approx(1 / 3)
    assert (c["true_found"], c["spurious"], c["spurious_rate"]) == (1, 1, 0.5)
    assert (c["speed_median"], c["speed_worst"]) == (2.5, 2.0)
    assert [(r["target"], r["fields"], r["meeting"]) for r in c["ranges"]] == \
        [(15.0, 1, 0), (5.0, 1, 0)]
    assert f["recall_of_naive"] == 1.0
    assert (f["true_found"], f["spurious"]) == (4, 2)
    assert f["spurious_rate"] == pytest.approx(1 / 3)
    assert (f["speed_median"], f["speed_worst"]) == (15.0, 10.0)
    assert [r["meeting"] for r in f["ranges"]] == [1, 1]
    with pytest.raises(ValueError, match="rows"):
        frontier_summary([], ["cheap"])


def _frontier_file(path: Path, rows: list[dict], kinds: dict[str, str]) -> Path:
    path.write_text(json.dumps({"variants": {n: {"kind": k, "options": {}}
                                             for n, k in kinds.items()}, "rows": rows}))
    return path


def _files(tmp_path: Path) -> tuple[list[Path], Path]:
    a = _frontier_file(tmp_path / "lightfield_frontier_a.json",
                       [ROWS[0] | {"extra": _entry((T, T, T), 0, 1.0)}],
                       {"cheap": "naive", "fast": "model", "extra": "model"})
    b = _frontier_file(tmp_path / "lightfield_frontier_b.json", [ROWS[1]],
                       {"cheap": "naive", "fast": "model"})
    # today's finder: on 10 all the reference's hits in 5 s (2x), on 11 in 30 s (1x); seed
    # 99 is not in the frontier's rows and must not count
    model = tmp_path / "lightfield_model_x.json"
    model.write_text(json.dumps({"rows": [
        {"seed": 10, "n_rays": 2_000_000, "naive": ROWS[0]["naive"],
         "today": _entry((T, T, F), 0, 5.0)},
        {"seed": 11, "n_rays": 6_000_000, "naive": ROWS[1]["naive"],
         "today": _entry((T,), 0, 30.0)},
        {"seed": 99, "n_rays": 6_000_000, "naive": _entry((T,), 0, 1.0),
         "today": _entry((F,), 5, 100.0)}]}))
    return [a, b], model


def test_frontier_rows_keep_the_variants_every_file_holds(tmp_path):
    files, model = _files(tmp_path)
    rows, kinds = frontier_rows(files)
    assert [r["seed"] for r in rows] == [10, 11]
    assert kinds == {"cheap": "naive", "fast": "model"}
    today = today_on({10, 11}, [model, tmp_path / "absent.json"])
    assert today is not None
    assert (today["recall_of_naive"], today["spurious"], today["speed_median"]) == \
        (1.0, 0, 1.5)
    assert today_on({12}, [model]) is None


def test_frontier_figure_caption_and_legibility(tmp_path):
    files, model = _files(tmp_path)
    fig, met = frontier_figure(tmp_path, files, [model])
    assert fig.path == FRONTIER_PNG
    cap = fig.caption
    assert "on 2 family fields (10–11)" in cap and "sweep's 3 detections" in cap
    assert "cheap: 33.3 %, 1 spurious, median 2.5×" in cap
    assert "fast: 100.0 %, 2 spurious, median 15.0×" in cap
    assert "today's finder: 100.0 %, 0 spurious, median 1.5×" in cap
    assert cap.endswith("Reaching the target (≥ 99 % at ≥ 5×): fast.")
    assert "Today's finder's seconds come from the model bench's runs" in cap
    assert "extra" not in cap
    assert met["frontier"]["fast"]["recall_of_naive"] == 1.0
    lay = figure_layout(tmp_path / FRONTIER_PNG)
    assert lay["wide"] and lay["text_px"] >= MIN_TEXT_PX
    # without the one that meets it, none does
    only_cheap = _frontier_file(tmp_path / "c.json", ROWS, {"cheap": "naive"})
    fig, _ = frontier_figure(tmp_path, [only_cheap], [model])
    assert fig.caption.endswith("Reaching the target (≥ 99 % at ≥ 5×): none.")
    fig, met = frontier_figure(tmp_path, [only_cheap], [tmp_path / "absent.json"])
    assert "today" not in met["frontier"] and "Today's finder" not in fig.caption


def test_frontier_not_run_and_bad_points(tmp_path):
    fig, met = frontier_figure(tmp_path, [tmp_path / "missing.json"])
    assert "not run" in fig.caption and met == {"frontier": None}
    assert figure_layout(tmp_path / FRONTIER_PNG)["text_px"] >= MIN_TEXT_PX
    with pytest.raises(ValueError, match="points"):
        plot_frontier(tmp_path / "f.png", [])
    with pytest.raises(ValueError, match="point 'x'"):
        plot_frontier(tmp_path / "f.png", [("x", "naive", 2.0, 1.5)])
    with pytest.raises(ValueError, match="point 'y'"):
        plot_frontier(tmp_path / "f.png", [("y", "naive", 0.0, 0.5)])
