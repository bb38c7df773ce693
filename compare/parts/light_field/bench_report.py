"""Part 4's three bench figures: close-pair resolution, speed over the family and the
trade-off frontier.

All read committed bench results (nothing is run here): the resolution bench's
(:data:`~compare.parts.light_field.bench_results.RESOLUTION_JSON`, written by
``bench/bench_lightfield_resolution.py``), the model bench's two fresh sets
(:data:`~compare.parts.light_field.bench_results.SPEED_JSONS`,
``bench/bench_lightfield_model.py``) and the frontier bench's
(:data:`~compare.parts.light_field.bench_results.FRONTIER_JSONS`,
``bench/bench_lightfield_frontier.py``). Where a file is absent the figure says "not run" and
how to run it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from compare.parts import Figure
from compare.parts.light_field.bench_results import (
    FINDERS,
    FRONTIER_JSONS,
    RECALL_TARGET,
    RESOLUTION_JSON,
    RESULTS,
    SPEED_JSONS,
    SPEED_TARGETS,
    frontier_rows,
    frontier_summary,
    speed_rows,
    speed_stats,
    today_on,
)

RESOLUTION_PNG = "lightfield_resolution.png"
SPEED_PNG = "lightfield_speed.png"
FRONTIER_PNG = "lightfield_frontier.png"
#: Shown names of the finders.
NAMES = {"naive": "naive 200-step sweep", "today": "today's finder", "model": "model finder"}
#: Shown names of the frontier bench's variants (bench/bench_lightfield_frontier.py).
FRONTIER_NAMES = {"naive_steps100": "naive, 100 steps", "naive_half_rays": "naive, half the rays",
                  "naive_px100": "naive, 100² px", "naive_px64": "naive, 64² px",
                  "model": "model finder",
                  "model_nodes2": "model, 2 nodes", "model_24_nodes2": "model, 24 bins, 2 nodes",
                  "model_32_nodes2": "model, 32 bins, 2 nodes", "today": "today's finder"}


def _limits(summary: dict[str, Any]) -> str:
    """Each finder's limit per share in words (``> largest`` where even that is not), and
    where the summary has it, the limit over the cases it resolves at the largest
    separation."""
    far = summary.get("far_dof")
    grid = [v for v in summary["separations_dof"] if far is None or v != far]
    top = f"> {max(grid):g}"

    def one(values: list[float | None], counts: list[int] | None = None) -> str:
        return ", ".join(("-" if counts is not None and not counts[i] else
                          top if v is None else format(v, "g"))
                         + f" at share {s:g}"
                         + ("" if counts is None else
                            f" ({counts[i]} case{'' if counts[i] == 1 else 's'})")
                         for i, (s, v) in enumerate(zip(summary["shares"], values,
                                                        strict=True)))

    parts = []
    for who in FINDERS:
        d = summary[who]
        text = f"{NAMES[who]} {one(d['limit_dof'])} (spurious {d['spurious_total']})"
        if "limit_given_far_dof" in d:
            text += (f" [over the cases it resolves at {far:g}: "
                     f"{one(d['limit_given_far_dof'], d['cases_given_far'])}]")
        parts.append(text)
    return "; ".join(parts)


def resolution_figure(out_dir: Path, path: Path = RESOLUTION_JSON
                      ) -> tuple[Figure, dict[str, Any]]:
    """The resolution figure from the bench's JSON (or a "not run" one) and its metrics."""
    from paraxial.plotting.lightfield_bench import plot_not_run, plot_resolution

    if not path.is_file():
        plot_not_run(out_dir / RESOLUTION_PNG, "close-pair resolution",
                     f"{path.name} is absent: run python bench/bench_lightfield_resolution.py")
        return Figure(RESOLUTION_PNG, f"Close-pair resolution: not run ({path.name} is "
                                      f"absent; bench/bench_lightfield_resolution.py writes "
                                      f"it)."), {"resolution": None}
    data = json.loads(path.read_text())
    s = data["summary"]
    plot_resolution(out_dir / RESOLUTION_PNG, s["separations_dof"], s["shares"],
                    {NAMES[w]: [[float("nan") if v is None else v for v in row]
                                for row in s[w]["resolved"]] for w in FINDERS},
                    level=s["level"], far=s.get("far_dof"),
                    colours=("0.4", "tab:blue", "tab:orange"),
                    title=f"two {data['layout']} pictures, {data['cases_per_cell']} cases "
                          f"per point: both found")
    far = s.get("far_dof")
    cap = (f"Close-pair resolution ({path.name}): two {data['layout']} pictures at a "
           f"separation in finest depths of field (the family's, 200² px), the fainter "
           f"holding a share of the rays; the fraction of {data['cases_per_cell']} cases per "
           f"point (varied picture, cone, 1–3 M rays, depth) in which both were found within "
           f"the pairing radius"
           + ("" if far is None else f"; {far:g} is a far reference, where the pair hardly "
                                     f"interacts")
           + ". Resolution limit (smallest separation from which every larger one"
           + ("" if far is None else f" below {far:g}")
           + f" is resolved in ≥ {s['level']:.0%} of cases): {_limits(s)}.")
    return Figure(RESOLUTION_PNG, cap), {"resolution": {w: s[w]["limit_dof"] for w in FINDERS}
                                         | {"shares": s["shares"]}}


def speed_figure(out_dir: Path, paths: Sequence[Path] | None = None
                 ) -> tuple[Figure, dict[str, Any]]:
    """The speed figure from the model bench's files (default :data:`SPEED_JSONS` in
    ``bench/results``), or a "not run" one when there are none, and its metrics."""
    from paraxial.plotting.lightfield_bench import plot_not_run, plot_speed

    files = [RESULTS / n for n in SPEED_JSONS] if paths is None else [Path(p) for p in paths]
    files = [p for p in files if p.is_file()]
    if not files:
        plot_not_run(out_dir / SPEED_PNG, "speed over the family",
                     f"no {' or '.join(SPEED_JSONS)}: run python bench/bench_lightfield_model.py")
        return Figure(SPEED_PNG, f"Speed over the family: not run (no bench/results/"
                                 f"{' or '.join(SPEED_JSONS)})."), {"speed": None}
    rows = speed_rows(files)
    _, stats = plot_speed(out_dir / SPEED_PNG, [r["n_rays"] for r in rows],
                          {NAMES[w]: [r[w] for r in rows] for w in ("today", "model")},
                          SPEED_TARGETS, title=f"speed over the family ({len(rows)} fields)")
    ranges = {w: speed_stats(rows, w)["ranges"] for w in ("today", "model")}

    def rng(w: str) -> str:
        return "; ".join(
            ("≥ " if r["n_rays"][1] is None else f"{r['n_rays'][0] / 1e6:g}–")
            + f"{(r['n_rays'][1] or r['n_rays'][0]) / 1e6:g} M rays, {r['fields']} fields: "
            f"worst {r['worst']:.1f}×, {r['meeting']} reach {r['target']:g}×"
            for r in ranges[w] if r["fields"])

    cap = (f"Speed over the family: per field, the naive sweep's seconds over the finder's in "
           f"the same run, against the field's rays ({len(rows)} fields from "
           f"{', '.join(p.name for p in files)}; a seed in two files is two runs), with "
           f"the targets 15× (≥ 5 M rays) and 5× (1–5 M rays) dashed. "
           + "; ".join(f"{NAMES[w]}: median {stats[NAMES[w]]['median']:.1f}×, worst "
                       f"{stats[NAMES[w]]['worst']:.1f}× ({rng(w)})" for w in ("today", "model"))
           + ". Seconds on a shared 2-core machine: compare within a run only.")
    return Figure(SPEED_PNG, cap), {"speed": {w: {**stats[NAMES[w]], "ranges": ranges[w]}
                                              for w in ("today", "model")}}


def frontier_figure(out_dir: Path, paths: Sequence[Path] | None = None,
                    model_paths: Sequence[Path] | None = None
                    ) -> tuple[Figure, dict[str, Any]]:
    """The frontier figure from the frontier bench's files (default :data:`FRONTIER_JSONS`),
    with today's finder on the same seeds from the model bench's (default
    :data:`SPEED_JSONS`), or a "not run" one, and its metrics."""
    from paraxial.plotting.lightfield_bench import plot_frontier, plot_not_run

    files = [RESULTS / n for n in FRONTIER_JSONS] if paths is None else [Path(p) for p in paths]
    files = [p for p in files if p.is_file()]
    if not files:
        plot_not_run(out_dir / FRONTIER_PNG, "the trade-off frontier",
                     f"no {' or '.join(FRONTIER_JSONS)}: run python "
                     f"bench/bench_lightfield_frontier.py")
        return Figure(FRONTIER_PNG, f"The trade-off frontier: not run (no bench/results/"
                                    f"{' or '.join(FRONTIER_JSONS)})."), {"frontier": None}
    rows, kinds = frontier_rows(files)
    summary = frontier_summary(rows, list(kinds))
    models = ([RESULTS / n for n in SPEED_JSONS] if model_paths is None
              else [Path(p) for p in model_paths])
    today = today_on({int(r["seed"]) for r in rows}, models)
    order = list(FRONTIER_NAMES)                 # the names' order, unknown ones last
    entries = [(n, kinds[n], summary[n]) for n in
               sorted(kinds, key=lambda n: order.index(n) if n in order else len(order))]
    if today is not None:
        summary["today"] = today
        entries.append(("today", "today", today))
    seeds = sorted(int(r["seed"]) for r in rows)
    plot_frontier(out_dir / FRONTIER_PNG,
                  [(FRONTIER_NAMES.get(n, n), k, s["speed_median"], s["recall_of_naive"])
                   for n, k, s in entries],
                  recall_target=RECALL_TARGET,
                  speed_targets=sorted({t for _, _, t in SPEED_TARGETS}),
                  colours={"naive": "tab:orange", "model": "tab:blue", "today": "tab:green"},
                  title=f"what the sweep's detections cost ({len(rows)} fields, "
                        f"{seeds[0]}-{seeds[-1]})")
    meeting = [FRONTIER_NAMES.get(n, n) for n, _, s in entries
               if s["recall_of_naive"] >= RECALL_TARGET
               and s["speed_median"] >= min(t for _, _, t in SPEED_TARGETS)]
    cap = (f"The trade-off frontier ({', '.join(p.name for p in files)}): on {len(rows)} "
           f"family fields ({seeds[0]}–{seeds[-1]}), the share of the naive 200-step 200² px "
           f"sweep's {summary['naive_hits']} detections of true pictures that each variant "
           f"also makes, against its median speed-up over the sweep (the sweep's seconds "
           f"from its own first run of each field). "
           + "; ".join(f"{FRONTIER_NAMES.get(n, n)}: {100 * s['recall_of_naive']:.1f} %, "
                       f"{s['spurious']} spurious, median {s['speed_median']:.1f}×"
                       for n, _, s in entries)
           + (". Today's finder's seconds come from the model bench's runs of those seeds, "
              "the others' from this bench's (compare speeds within a run)" if today else "")
           + ". Reaching the target (≥ 99 % at ≥ 5×): "
           + (", ".join(meeting) if meeting else "none") + ".")
    return Figure(FRONTIER_PNG, cap), {"frontier": summary}
