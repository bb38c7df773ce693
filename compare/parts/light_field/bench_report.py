"""Part 4's two bench figures: close-pair resolution and speed over the family.

Both read committed bench results (nothing is run here): the resolution bench's
(:data:`~compare.parts.light_field.bench_results.RESOLUTION_JSON`, written by
``bench/bench_lightfield_resolution.py``) and every slice of the model bench's
(``bench/results/lightfield_model*.json``, ``bench/bench_lightfield_model.py``). Where a file is
absent the figure says "not run" and how to run it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from compare.parts import Figure
from compare.parts.light_field.bench_results import (
    FINDERS,
    RESOLUTION_JSON,
    RESULTS,
    SPEED_JSONS,
    SPEED_TARGETS,
    speed_rows,
    speed_stats,
)

RESOLUTION_PNG = "lightfield_resolution.png"
SPEED_PNG = "lightfield_speed.png"
#: Shown names of the finders.
NAMES = {"naive": "naive 200-step sweep", "today": "today's finder", "model": "model finder"}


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
