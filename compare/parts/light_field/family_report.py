"""Part 4's family results: the finder and the naive sweep on generated light fields.

The report shows the benchmark's results (``bench/bench_lightfield_family.py`` writes
:data:`BENCH_JSON`) beside the embedded light field: the two recall plots, a table of the
targets, and a sentence for the "how well does the metric work" answer. Where the benchmark
has not been run, a small slice of the family is run here instead (finder only, judged against
the truth; :data:`SLICE_SEEDS`, :data:`SLICE_RAYS`), and the page says which it shows.
Two more figures come from other benches' committed results
(:mod:`compare.parts.light_field.bench_report`): close-pair resolution and speed over the
family.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from compare.parts import Figure
from compare.parts.light_field.bench_report import (
    frontier_figure,
    resolution_figure,
    speed_figure,
)
from compare.parts.light_field.bench_results import RESOLUTION_JSON
from compare.parts.light_field.family import (
    TARGET_DEPTH_ERROR_DOF,
    TARGET_RECALL_OF_NAIVE,
    TARGET_SPURIOUS,
    judge,
    neighbour_gaps,
    plot_family,
    recall_by,
    summarise,
    write_json,
)

#: Where the benchmark writes its results (read when present).
BENCH_JSON = Path(__file__).resolve().parents[3] / "bench" / "results" / "lightfield_family.json"
#: The slice run when there are no benchmark results: six members with few rays (~10 s).
SLICE_SEEDS: tuple[int, ...] = (2, 3, 4, 6, 10, 11)
SLICE_RAYS = (200_000, 400_000)


@dataclass
class FamilySection:
    """What Part 4 adds from the family: figures, a table file, a sentence, metrics."""

    figures: list[Figure] = field(default_factory=list)
    sentence: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)


def _slice() -> dict[str, Any]:
    """Finder-only results on :data:`SLICE_SEEDS` (no naive sweep: it costs ~200 passes)."""
    from paraxial.lightfield.family import draw_spec, make_field
    from paraxial.lightfield.finder import search

    rows = []
    for s in SLICE_SEEDS:
        f = make_field(draw_spec(s, n_rays_range=SLICE_RAYS))
        res = search(f.lightfield, render=False)
        truth = [t.distance for t in f.truth]
        reach = res.plan.level("C").depth_of_field
        jf = judge(truth, [x.distance for x in res.found], reach)
        none = {"hit": [False] * len(truth), "error": [float("nan")] * len(truth),
                "spurious": 0, "found": [], "seconds": 0.0}
        rows.append({"seed": s, "n_rays": f.spec.n_rays, "n_pictures": len(truth),
                     "truth": truth, "naive_dof": reach,
                     "shares": [t.n_rays / f.spec.n_rays for t in f.truth],
                     "separation_dof": [g / reach for g in neighbour_gaps(truth)],
                     "finder": {**jf, "found": [x.distance for x in res.found],
                                "dof": [reach] * len(truth),
                                "seconds": res.seconds["search"]},
                     "naive": none})
    return {"rows": rows, "summary": summarise(rows), "slice": True}


def _table(data: dict[str, Any]) -> list[dict[str, Any]]:
    s = data["summary"]
    f, n = s["finder"], s["naive"]
    rows = [{"measure": "recall (true pictures found)", "finder": f"{f['recall']:.1%}",
             "naive": f"{n['recall']:.1%}", "target": ""},
            {"measure": "spurious pictures", "finder": f"{f['spurious']} "
             f"({f['spurious_rate']:.1%})", "naive": f"{n['spurious']} "
             f"({n['spurious_rate']:.1%})", "target": f"<= {TARGET_SPURIOUS:.0%}"},
            {"measure": "pure-noise fields with a detection",
             "finder": str(f["noise_fields_with_detection"]),
             "naive": str(n["noise_fields_with_detection"]), "target": "0"},
            {"measure": "seconds, all fields (naive: its cached runs; busy shared machine)",
             "finder": f"{f['seconds']:.0f}",
             "naive": f"{n['seconds']:.0f}", "target": ""}]
    if not data.get("slice"):
        rows.insert(1, {"measure": "recall of the pictures naive finds",
                        "finder": f"{s['recall_of_naive']:.1%}", "naive": "100 %",
                        "target": f">= {TARGET_RECALL_OF_NAIVE:.0%}"})
        if s.get("group_recall_of_naive") is not None:
            rows.insert(2, {"measure": "the same, pictures closer than 2 naive depths of field "
                                       "counted as a group",
                            "finder": f"{s['group_recall_of_naive']:.1%}", "naive": "100 %",
                            "target": ""})
    err = s["finder_error_over_its_dof_max"]
    rows.append({"measure": "largest depth error / finder's depth of field",
                 "finder": "-" if err is None else f"{err:.2f}", "naive": "",
                 "target": f"<= {TARGET_DEPTH_ERROR_DOF}"})
    if data.get("speed"):
        rows.append({"measure": f"speed ratio on {data['speed']['n_rays']:,} rays",
                     "finder": f"{data['speed']['ratio']:.1f}x", "naive": "1x",
                     "target": ">= 15x"})
    return rows


def family_section(out_dir: Path, *, bench_json: Path = BENCH_JSON,
                   resolution_json: Path = RESOLUTION_JSON,
                   speed_jsons: Sequence[Path] | None = None,
                   frontier_jsons: Sequence[Path] | None = None) -> FamilySection:
    """Read the benchmark's results (or run the slice) and write the plots and the table;
    add the resolution figure (from ``resolution_json``), the speed figure (from
    ``speed_jsons``, default :data:`~compare.parts.light_field.bench_results.SPEED_JSONS`) and
    the frontier figure (from ``frontier_jsons``, default
    :data:`~compare.parts.light_field.bench_results.FRONTIER_JSONS`, with today's finder from
    the speed files)."""
    sec = FamilySection()
    if bench_json.exists():
        data = json.loads(bench_json.read_text())
        seeds = [r["seed"] for r in data["rows"]]
        span = f", seeds {min(seeds)}–{max(seeds)}" if seeds else ""
        origin = f"the benchmark's results ({bench_json.name}, {len(seeds)} fields{span})"
    else:
        data = _slice()
        origin = (f"a slice of {len(data['rows'])} family members run here (finder only; the "
                  f"benchmark bench/bench_lightfield_family.py has not been run)")
    plot_family(data, out_dir / "family_recall.png")
    write_json(out_dir / "family_table.json", {"rows": _table(data)}["rows"])
    sec.figures.append(Figure(
        "family_recall.png",
        f"Generated light-field family, from {origin}: recall of the finder (blue) and of "
        f"the naive 200-step 200² px sweep (grey) against the separation to the nearest "
        f"picture in naive depths of field (left) and against the picture's share of the "
        f"rays (right); numbers: pictures per bin."))
    s = data["summary"]
    f = s["finder"]
    rows = [r for r in data["rows"] if r["n_pictures"]]
    near = recall_by(rows, "separation_dof", (0.0, 3.0, 1e9))
    faint = recall_by(rows, "shares", (0.0, 0.15, 1.01))
    unit = "the finder's depths of field" if data.get("slice") else "naive depths of field"

    def pct(v: float) -> str:
        return "-" if v != v else f"{v:.0%}"

    sec.sentence = (
        f" On the generated family ({origin}) the finder found {f['recall']:.0%} of "
        f"{f['n_true']} hidden pictures"
        + ("" if data.get("slice") else
           f" (the naive sweep {s['naive']['recall']:.0%}; of the pictures naive found, the "
           f"finder found {s['recall_of_naive']:.0%})")
        + f", with {f['spurious']} spurious and {f['noise_fields_with_detection']} detections "
          f"on pure noise. Pictures within 3 {unit} of a neighbour: {pct(near['finder'][0])} "
          f"found ({near['counts'][0]}), farther: {pct(near['finder'][1])} "
          f"({near['counts'][1]}); holding < 15 % of the rays: {pct(faint['finder'][0])} "
          f"({faint['counts'][0]}), more: {pct(faint['finder'][1])} ({faint['counts'][1]}).")
    sec.metrics = {"origin": origin, "summary": s}
    for fig, met in (resolution_figure(out_dir, resolution_json),
                     speed_figure(out_dir, speed_jsons),
                     frontier_figure(out_dir, frontier_jsons, speed_jsons)):
        sec.figures.append(fig)
        sec.metrics |= met
    return sec
