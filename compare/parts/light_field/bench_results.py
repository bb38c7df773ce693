"""Numbers the report's Part 4 reads from two bench results: close-pair resolution and speed.

* Resolution (``bench/bench_lightfield_resolution.py`` writes :data:`RESOLUTION_JSON`): per
  finder, the fraction of two-picture cases in which both pictures are found, per separation
  and share, and the resolution limit (:func:`resolution_limit`).
* Speed (``bench/bench_lightfield_model.py`` writes :data:`SPEED_JSONS`): per field, the naive
  sweep's seconds over each finder's, both from the same run (:func:`speed_rows`,
  :func:`speed_stats`).

Numbers only; the figures are drawn by :mod:`paraxial.plotting.lightfield_bench`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

RESULTS = Path(__file__).resolve().parents[3] / "bench" / "results"
#: Where the resolution bench writes its results.
RESOLUTION_JSON = RESULTS / "lightfield_resolution.json"
#: The model bench's result files for the code as it stands (its two fresh sets of 100), read
#: for the speed figure; earlier slices (the first stage's) lie in bench/results/stage1/.
SPEED_JSONS: tuple[str, ...] = ("lightfield_model_4210.json", "lightfield_model_4310.json")
#: Finders of the resolution bench, in the order shown.
FINDERS: tuple[str, ...] = ("naive", "today", "model")
#: Fraction of cases a separation must be resolved in to count as resolved.
RESOLVED_LEVEL = 0.9
#: Speed targets of issue 34: (lowest rays, highest rays, least speed-up over naive).
SPEED_TARGETS: tuple[tuple[float, float, float], ...] = ((5e6, float("inf"), 15.0),
                                                         (1e6, 5e6, 5.0))


def resolved_fractions(rows: Sequence[dict[str, Any]], separations: Sequence[float],
                       shares: Sequence[float], finder: str
                       ) -> tuple[list[list[float]], list[list[int]], list[list[int]]]:
    """Per share (outer) and separation (inner): the fraction of rows in which ``finder``
    found both pictures, the rows counted, and its spurious pictures summed (NaN fraction
    where a cell holds no row).

    Each row has ``separation_dof``, ``share`` and ``row[finder]["hit"]`` (one bool per true
    picture) and ``row[finder]["spurious"]``.
    """
    if finder not in FINDERS:
        raise ValueError(f"finder must be one of {FINDERS!r}, got {finder!r}")
    both = [[0] * len(separations) for _ in shares]
    count = [[0] * len(separations) for _ in shares]
    spur = [[0] * len(separations) for _ in shares]
    for r in rows:
        i = _index(shares, r["share"], "share")
        j = _index(separations, r["separation_dof"], "separation_dof")
        both[i][j] += all(r[finder]["hit"])
        count[i][j] += 1
        spur[i][j] += int(r[finder]["spurious"])
    frac = [[b / n if n else float("nan") for b, n in zip(bi, ni, strict=True)]
            for bi, ni in zip(both, count, strict=True)]
    return frac, count, spur


def _index(values: Sequence[float], v: float, name: str) -> int:
    hit = [i for i, u in enumerate(values) if abs(float(u) - float(v)) <= 1e-9 * abs(float(u))]
    if not hit:
        raise ValueError(f"{name} {v!r} is not one of the bench's values {list(values)!r}")
    return hit[0]


def resolution_limit(separations: Sequence[float], fractions: Sequence[float], *,
                     level: float = RESOLVED_LEVEL) -> float | None:
    """The smallest separation from which every separation up to the largest is resolved in
    at least ``level`` of its cases; None when the largest is not (an empty cell, NaN, breaks
    the run)."""
    s = np.asarray(separations, dtype=np.float64)
    f = np.asarray(fractions, dtype=np.float64)
    if s.shape != f.shape or s.ndim != 1:
        raise ValueError(f"separations and fractions must be 1-D of one length, got "
                         f"{s.shape} and {f.shape}")
    if not 0 < level <= 1:
        raise ValueError(f"level must be in (0, 1], got {level!r}")
    order = np.argsort(s)
    out = None
    for k in order[::-1]:
        if not f[k] >= level:
            break
        out = float(s[k])
    return out


def summarise_resolution(rows: Sequence[dict[str, Any]], separations: Sequence[float],
                         shares: Sequence[float], *, far: float | None = None
                         ) -> dict[str, Any]:
    """Per finder: resolved fractions, counts, spurious pictures and the limit per share.

    With ``far`` (one of ``separations``, finest DoF), that separation is a reference, not
    part of the limit's grid: the limit runs over the others, and where the rows carry
    ``case`` (one draw of pictures, cone, rays and depth used in every cell) the summary also
    gives, per share, the fractions and the limit over only the cases in which the finder
    found both pictures at ``far`` (``resolved_given_far``, ``cases_given_far``,
    ``limit_given_far_dof``): the resolution of the pairs it can see at all.
    """
    sep = [float(s) for s in separations]
    if far is not None:
        _index(sep, far, "far")
    close = [i for i, s in enumerate(sep) if far is None or not np.isclose(s, far)]

    def limit(frac: list[float]) -> float | None:
        return resolution_limit([sep[i] for i in close], [frac[i] for i in close])

    out: dict[str, Any] = {"separations_dof": sep, "shares": [float(s) for s in shares],
                           "level": RESOLVED_LEVEL, "far_dof": far}
    for who in FINDERS:
        frac, count, spur = resolved_fractions(rows, sep, shares, who)
        out[who] = {"resolved": frac, "cases": count, "spurious": spur,
                    "spurious_total": int(sum(map(sum, spur))),
                    "limit_dof": [limit(f) for f in frac]}
        if far is None or not rows or not all("case" in r for r in rows):
            continue
        given, n_given = [], []
        for share in shares:
            mine = [r for r in rows if np.isclose(r["share"], share, rtol=1e-9, atol=0)]
            seen = {r["case"] for r in mine
                    if np.isclose(r["separation_dof"], far, rtol=1e-9, atol=0)
                    and all(r[who]["hit"])}
            sub = [r for r in mine if r["case"] in seen]
            given.append(resolved_fractions(sub, sep, (share,), who)[0][0])
            n_given.append(len(seen))
        out[who] |= {"resolved_given_far": given, "cases_given_far": n_given,
                     "limit_given_far_dof": [limit(f) if n else None
                                             for f, n in zip(given, n_given, strict=True)]}
    return out


def speed_rows(paths: Sequence[Path]) -> list[dict[str, Any]]:
    """One entry per field of the model bench's files: ``file``, ``seed``, ``n_rays`` and
    ``today``/``model`` speed-up over naive (naive seconds / finder seconds, same run)."""
    out = []
    for p in paths:
        data = json.loads(Path(p).read_text())
        for r in data["rows"]:
            t_naive = float(r["naive"]["seconds"])
            out.append({"file": Path(p).name, "seed": r["seed"], "n_rays": int(r["n_rays"]),
                        **{who: t_naive / float(r[who]["seconds"]) for who in ("today",
                                                                                 "model")}})
    return out


def speed_stats(rows: Sequence[dict[str, Any]], finder: str) -> dict[str, Any]:
    """Median and worst speed-up of ``finder`` over all ``rows``, and per target range (its
    ``n_rays`` bounds, None for no upper one): the fields, their worst and median, and how
    many reach the target."""
    if not rows:
        raise ValueError("rows must hold at least one field, got none")
    q = np.array([r[finder] for r in rows], dtype=np.float64)
    n = np.array([r["n_rays"] for r in rows], dtype=np.float64)
    return {"fields": int(q.size), "median": float(np.median(q)), "worst": float(q.min()),
            "ranges": target_ranges(q, n)}


def target_ranges(speedups: NDArray[np.float64], n_rays: NDArray[np.float64]
                  ) -> list[dict[str, Any]]:
    """Per target range of :data:`SPEED_TARGETS`: its ``n_rays`` bounds (None for no upper
    one), target, fields, their worst and median speed-up and how many reach the target."""
    out = []
    for lo, hi, target in SPEED_TARGETS:
        sel = speedups[(n_rays >= lo) & (n_rays < hi)]
        out.append({"n_rays": [lo, hi if np.isfinite(hi) else None], "target": target,
                    "fields": int(sel.size),
                    "worst": float(sel.min()) if sel.size else None,
                    "median": float(np.median(sel)) if sel.size else None,
                    "meeting": int((sel >= target).sum())})
    return out


def hits_of_naive(row: dict[str, Any], name: str) -> int:
    """How many of the naive sweep's hits in ``row`` finder ``name`` also made."""
    return sum(h and g for h, g in zip(row[name]["hit"], row["naive"]["hit"], strict=True))


#: The frontier bench's result files (``bench/bench_lightfield_frontier.py``: the naive
#: sweep's cheaper variants and the model finder's on the same fields), pooled.
FRONTIER_JSONS: tuple[str, ...] = ("lightfield_frontier_4210.json",
                                   "lightfield_frontier_4310.json")
#: Least share of the naive sweep's detections issue 34 asks of a finder.
RECALL_TARGET = 0.99


def frontier_summary(rows: Sequence[dict[str, Any]], names: Sequence[str]
                     ) -> dict[str, Any]:
    """Per variant in ``names``: the share of the reference sweep's detections it also
    makes, its true and spurious pictures, and its speed-up over the reference (median,
    worst, and how many fields of each target range reach the target).

    Each row has ``n_rays``, ``naive`` and every name, each with ``hit`` (one bool per true
    picture), ``spurious`` and ``seconds``.
    """
    if not rows:
        raise ValueError("rows must hold at least one field, got none")
    n_naive = sum(sum(r["naive"]["hit"]) for r in rows)
    n = np.array([r["n_rays"] for r in rows], dtype=np.float64)
    out: dict[str, Any] = {"naive_hits": n_naive, "fields": len(rows)}
    for name in names:
        both = sum(hits_of_naive(r, name) for r in rows)
        true = sum(sum(r[name]["hit"]) for r in rows)
        spur = sum(int(r[name]["spurious"]) for r in rows)
        q = np.array([r["naive"]["seconds"] / r[name]["seconds"] for r in rows])
        out[name] = {"recall_of_naive": both / max(n_naive, 1), "true_found": true,
                     "spurious": spur, "spurious_rate": spur / max(true + spur, 1),
                     "speed_median": float(np.median(q)), "speed_worst": float(q.min()),
                     "ranges": target_ranges(q, n)}
    return out


def frontier_rows(paths: Sequence[Path]) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """The rows of the frontier bench's files, pooled, and each variant's kind
    (``"naive"`` or ``"model"``) from the files; only variants every file holds."""
    rows: list[dict[str, Any]] = []
    kinds: dict[str, str] | None = None
    for p in paths:
        data = json.loads(Path(p).read_text())
        mine = {k: v["kind"] for k, v in data["variants"].items()}
        kinds = mine if kinds is None else {k: v for k, v in kinds.items() if k in mine}
        rows += data["rows"]
    return rows, kinds or {}


def today_on(seeds: set[int], paths: Sequence[Path]) -> dict[str, Any] | None:
    """Today's finder on ``seeds``, from the model bench's files ``paths`` (their rows with
    a ``today`` entry), summarised as :func:`frontier_summary` does; None where none is
    there."""
    rows = []
    for p in paths:
        if Path(p).is_file():
            rows += [r for r in json.loads(Path(p).read_text()).get("rows", [])
                     if r["seed"] in seeds and "today" in r]
    return frontier_summary(rows, ["today"])["today"] if rows else None
