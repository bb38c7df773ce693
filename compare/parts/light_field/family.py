"""The finder against the naive full-resolution sweep on the generated light-field family.

For each member (:func:`paraxial.lightfield.family.make_field`): the naive sweep (every ray,
200 steps, 200² px, over the range :func:`~paraxial.lightfield.finder.ray_geometry` derives,
detections above a threshold calibrated on pure-noise fields) and the finder, both judged
against the truth with :func:`paraxial.lightfield.truth.match_depths`. A true picture counts as
found when a found depth pairs with it within half the gap to its nearest neighbour and within
the naive sweep's resolution (the larger of its depth of field and its step).

The naive curves are cached on disk per seed (they cost ~200 full passes each and do not
depend on the finder).
"""

from __future__ import annotations

import concurrent.futures
import functools
import hashlib
import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from paraxial import limits
from paraxial.atomic import write_text
from paraxial.bundle import RayBundle
from paraxial.lightfield.family import FamilyField, draw_spec, make_field
from paraxial.lightfield.finder import FocusCurve, ray_geometry, search
from paraxial.lightfield.io import LightField
from paraxial.lightfield.naive import (
    NAIVE_STEPS,
    calibrate_noise_scale,
    naive_curve,
    naive_detect,
    threshold,
)
from paraxial.lightfield.refocus import Window
from paraxial.lightfield.truth import match_depths, pairing_radius

#: Family-wise false-alarm rate both finders are held to.
ALPHA = 0.01
#: Seeds of the pure-noise fields the naive threshold is calibrated on (disjoint from the
#: family seeds the benchmark judges).
CALIBRATION_SEEDS: tuple[int, ...] = (10_000, 10_001)
#: Targets of the issue.
TARGET_RECALL_OF_NAIVE = 0.99
TARGET_SPURIOUS = 0.01
TARGET_DEPTH_ERROR_DOF = 0.25
TARGET_SPEED = 15.0


def reference_naive_curve(lf: LightField | RayBundle, d_range: tuple[float, float],
                          window: Window, **kwargs: Any) -> FocusCurve:
    """:func:`~paraxial.lightfield.naive.naive_curve` as the benches' reference: the sweep
    bins every ray at each of its steps by design (its cost is what they measure), so its ray
    budget is raised to exactly that, for this call only."""
    with limits.raised(max_rays=max(limits.current().max_rays, NAIVE_STEPS * len(lf))):
        return naive_curve(lf, d_range, window, **kwargs)


def cached_naive(field: FamilyField, cache: Path | None, *,
                 full_noise: bool = False) -> tuple[FocusCurve, float]:
    """The naive curve of ``field`` and the seconds it took (from the cache when there; the
    cache key is the seed and a hash of the drawn spec, so a changed family is recomputed)."""
    spec = field.spec
    key = hashlib.sha1(json.dumps(spec.to_dict(), sort_keys=True).encode()).hexdigest()[:12]
    path = None if cache is None else cache / f"naive_{spec.seed}_{key}.npz"
    if path is not None and path.exists():
        z = np.load(path)
        return FocusCurve("naive", z["distance"], z["score"], z["noise"], int(z["n_pixels"]),
                          int(z["n_rays"]), float(z["dof"])), float(z["seconds"])
    geo = ray_geometry(field.lightfield)
    t0 = time.perf_counter()
    curve = reference_naive_curve(field.lightfield, geo.d_range, geo.window,
                                  full_noise=full_noise)
    seconds = time.perf_counter() - t0
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, distance=curve.distance, score=curve.score, noise=curve.noise,
                 n_pixels=curve.n_pixels, n_rays=curve.n_rays, dof=curve.depth_of_field,
                 seconds=seconds)
        tmp.replace(path)
    return curve, seconds


def calibrate(cache: Path | None, seeds: Sequence[int] = CALIBRATION_SEEDS,
              n_rays_range: tuple[int, int] = (500_000, 2_000_000)) -> dict[str, Any]:
    """Noise scale of the naive z-scores on pure-noise fields and the threshold it gives."""
    curves = [cached_naive(make_field(draw_spec(s, n_pictures=0, n_rays_range=n_rays_range)),
                           cache, full_noise=True)[0] for s in seeds]
    scale = calibrate_noise_scale(curves)
    k = threshold(ALPHA, curves[0].distance.size, max(scale, 1.0))
    false = sum(bool(naive_detect(c, k)) for c in curves)
    return {"seeds": list(seeds), "noise_scale": scale, "k": k, "alpha": ALPHA,
            "fields_with_detection": false, "n_fields": len(curves)}


def judge(truth: Sequence[float], found: Sequence[float], reach: float) -> dict[str, Any]:
    """Pairs, errors and spurious count of ``found`` against ``truth`` (m)."""
    pairs = match_depths(found, truth, pairing_radius(truth, reach))
    hit = [False] * len(truth)
    err = [float("nan")] * len(truth)
    for _, j, e in pairs:
        hit[j], err[j] = True, abs(e)
    return {"hit": hit, "error": err, "spurious": len(found) - len(pairs)}


def run_field(seed: int, *, cache: Path | None, k_naive: float,
              n_rays_range: tuple[int, int], realism: bool = True) -> dict[str, Any]:
    """Both finders on family member ``seed`` (``realism``: :func:`draw_spec`'s); one
    JSON-ready row."""
    field = make_field(draw_spec(seed, n_rays_range=n_rays_range, realism=realism))
    curve, t_naive = cached_naive(field, cache)
    naive_d = [p.distance for p in naive_detect(curve, k_naive)]
    t0 = time.perf_counter()
    res = search(field.lightfield, render=False)
    t_finder = time.perf_counter() - t0
    truth = [t.distance for t in field.truth]
    reach = max(curve.depth_of_field, float(curve.distance[1] - curve.distance[0]))
    fd = [f.distance for f in res.found]
    jf, jn = judge(truth, fd, reach), judge(truth, naive_d, reach)
    dof_f = [float("nan")] * len(truth)
    for i, j, _ in match_depths(fd, truth, pairing_radius(truth, reach)):
        dof_f[j] = res.found[i].depth_of_field
    sep = [float(g) for g in neighbour_gaps(truth)]
    return {"seed": seed, "n_rays": field.spec.n_rays, "n_pictures": len(truth),
            "spec": field.spec.to_dict(), "truth": truth,
            "shares": [t.n_rays / field.spec.n_rays for t in field.truth],
            "separation_dof": [s / curve.depth_of_field for s in sep],
            "naive_dof": curve.depth_of_field, "finder": {**jf, "found": fd,
                                                          "dof": dof_f,
                                                          "seconds": t_finder},
            "naive": {**jn, "found": naive_d, "seconds": t_naive},
            "limit": None if res.limit is None else res.limit.to_dict()}


def neighbour_gaps(truth: Sequence[float]) -> list[float]:
    t = np.asarray(truth, dtype=np.float64)
    out = []
    for i, v in enumerate(t):
        others = np.delete(t, i)
        out.append(float(np.min(np.abs(others - v))) if others.size else float("inf"))
    return out


#: Pictures closer than this many naive depths of field to a neighbour form a group for
#: :func:`group_recall_of_naive`: at 1.5-2 (the family's closest) a sweep that resolves only
#: one member of a pair lands on either, by the phase of its grid and the noise.
GROUP_DOF = 2.0


def groups(truth: Sequence[float], dof: float) -> list[list[int]]:
    """Indices of ``truth`` (m) in chains, sorted by depth, whose consecutive gaps are below
    :data:`GROUP_DOF` times ``dof`` (m, the naive sweep's depth of field)."""
    t = np.asarray(truth, dtype=np.float64)
    order = [int(i) for i in np.argsort(t)]
    out: list[list[int]] = []
    for i in order:
        if out and t[i] - t[out[-1][-1]] < GROUP_DOF * dof:
            out[-1].append(i)
        else:
            out.append([i])
    return out


def group_recall_of_naive(rows: list[dict[str, Any]]) -> float:
    """Naive's detections the finder matches, counted per group (:func:`groups`): in each,
    the finder is credited with as many of naive's pictures as it finds itself. The
    per-picture :func:`summarise` figure counts a pair whose one resolvable member naive and
    the finder place on different sides as a miss."""
    both = n_naive = 0
    for r in rows:
        for g in groups(r["truth"], r["naive_dof"]):
            nh = sum(r["naive"]["hit"][i] for i in g)
            both += min(nh, sum(r["finder"]["hit"][i] for i in g))
            n_naive += nh
    return both / max(n_naive, 1)


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Recall, spurious, depth error and seconds of both, and the verdict on each target."""
    out: dict[str, Any] = {}
    for who in ("finder", "naive"):
        hits = sum(sum(r[who]["hit"]) for r in rows)
        n_true = sum(r["n_pictures"] for r in rows)
        found = sum(len(r[who]["found"]) for r in rows)
        spur = sum(r[who]["spurious"] for r in rows)
        noise = [r for r in rows if r["n_pictures"] == 0]
        errs = [e / r["naive_dof"] for r in rows for e in r[who]["error"] if np.isfinite(e)]
        out[who] = {"recall": hits / max(n_true, 1), "hits": hits, "n_true": n_true,
                    "spurious": spur, "spurious_rate": spur / max(found, 1),
                    "noise_fields_with_detection": sum(bool(r[who]["found"]) for r in noise),
                    "median_error_naive_dof": float(np.median(errs)) if errs else None,
                    "p95_error_naive_dof": float(np.percentile(errs, 95)) if errs else None,
                    "seconds": sum(r[who]["seconds"] for r in rows)}
    both = sum(h and g for r in rows for h, g in zip(r["finder"]["hit"], r["naive"]["hit"],
                                                      strict=True))
    n_naive = out["naive"]["hits"]
    worse = [r["seed"] for r in rows if sum(r["finder"]["hit"]) < sum(r["naive"]["hit"])]
    rel = [e / d for r in rows for e, d in zip(r["finder"]["error"], r["finder"]["dof"],
                                               strict=True) if np.isfinite(e)]
    out["recall_of_naive"] = both / max(n_naive, 1)
    out["group_recall_of_naive"] = group_recall_of_naive(rows)
    out["fields_below_naive"] = worse
    out["finder_error_over_its_dof_p95"] = float(np.percentile(rel, 95)) if rel else None
    out["finder_error_over_its_dof_max"] = float(np.max(rel)) if rel else None
    return out


def run_family(seeds: Sequence[int], *, cache: Path | None,
               n_rays_range: tuple[int, int] = (500_000, 10_000_000),
               calibration: dict[str, Any] | None = None,
               progress: Callable[[int, int], None] | None = None,
               workers: int = 1, realism: bool = True) -> dict[str, Any]:
    """Rows for ``seeds`` and their summary (calibrating the naive threshold first).

    ``workers > 1`` runs that many fields at once in separate processes (the finder's
    seconds are then measured on a machine they share); the rows keep the order of
    ``seeds``. ``realism=False`` draws the family as it was before its realism
    (:func:`paraxial.lightfield.family.draw_spec`)."""
    cal = calibration or calibrate(cache)
    one = functools.partial(run_field, cache=cache, k_naive=cal["k"],
                            n_rays_range=n_rays_range, realism=realism)
    seeds = [int(s) for s in seeds]
    rows: list[dict[str, Any]] = []
    if workers <= 1:
        for s in seeds:
            rows.append(one(s))
            if progress is not None:
                progress(len(rows), len(seeds))
    else:
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(one, s) for s in seeds]
            for done, _ in enumerate(concurrent.futures.as_completed(futures), 1):
                if progress is not None:
                    progress(done, len(seeds))
            rows = [f.result() for f in futures]
    return {"calibration": cal, "n_rays_range": list(n_rays_range), "realism": realism,
            "rows": rows,
            "summary": summarise(rows)}


def write_json(path: Path, data: dict[str, Any]) -> Path:
    """Write ``data`` atomically as JSON (NaN/inf as null)."""
    def clean(o: Any) -> Any:
        if isinstance(o, float):
            return o if np.isfinite(o) else None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [clean(v) for v in o]
        if isinstance(o, np.generic):
            return clean(o.item())
        return o

    write_text(path, json.dumps(clean(data), indent=1) + "\n")
    return Path(path)


def recall_by(rows: list[dict[str, Any]], key: str, edges: Sequence[float]
              ) -> dict[str, list[float]]:
    """Recall of both finders in bins of a per-picture variable (``"separation_dof"`` or
    ``"shares"``); pictures outside the edges are left out (an isolated picture's
    separation is infinite: it is put in the last bin)."""
    e = np.asarray(edges, dtype=np.float64)
    vals, hf, hn = [], [], []
    for r in rows:
        for v, a, b in zip(r[key], r["finder"]["hit"], r["naive"]["hit"], strict=True):
            vals.append(min(float(v), float(e[-1]) * (1 - 1e-12)) if v is not None
                        else float(e[-1]) * (1 - 1e-12))
            hf.append(a)
            hn.append(b)
    idx = np.digitize(vals, e) - 1
    out: dict[str, list[float]] = {"edges": e.tolist(), "finder": [], "naive": [],
                                   "counts": []}
    for i in range(e.size - 1):
        sel = idx == i
        n = int(sel.sum())
        out["counts"].append(n)
        out["finder"].append(float(np.mean(np.asarray(hf)[sel])) if n else float("nan"))
        out["naive"].append(float(np.mean(np.asarray(hn)[sel])) if n else float("nan"))
    return out


#: Bin edges of the two recall plots.
SEPARATION_EDGES: tuple[float, ...] = (1.0, 2.0, 3.0, 5.0, 10.0, 30.0, 100.0, 1e9)
SHARE_EDGES: tuple[float, ...] = (0.04, 0.08, 0.12, 0.2, 0.35, 0.6, 1.01)


def plot_family(data: dict[str, Any], path: Path) -> Path:
    """The two recall plots (against separation in naive depths of field, and ray share)."""
    from paraxial.plotting.lightfield_family import RecallPanel, plot_recall

    rows = [r for r in data["rows"] if r["n_pictures"]]
    panels = []
    for key, edges, label, log in (
            ("separation_dof", SEPARATION_EDGES, "separation to the nearest picture "
             "(naive depths of field; last bin: isolated)", True),
            ("shares", SHARE_EDGES, "share of the field's rays", True)):
        b = recall_by(rows, key, edges)
        e = np.asarray(b["edges"])
        if key == "separation_dof":
            e[-1] = 300.0                          # isolated pictures plotted at the far end
        panels.append(RecallPanel(e, np.asarray(b["finder"]), np.asarray(b["naive"]),
                                  np.asarray(b["counts"]), label, log))
    n = len(data["rows"])
    return plot_recall(path, panels, title=f"light-field family: {n} fields, recall of the "
                                               f"finder and of the naive 200-step sweep")
