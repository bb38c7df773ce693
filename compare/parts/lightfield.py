"""Part 4 — light fields: refocusing after capture and the hidden-image finder.

What it does, in order:

1. Loads a light-field file (MAT v5/v7/v7.3, ``.npz`` or zarr; streamed in chunks when it
   would not fit the memory budget), or — without one — builds the
   embedded synthetic light field: 7.5 M rays from four scikit-image pictures ~3 mm apart in
   depth (:func:`paraxial.lightfield.default_lightfield`), whose truth is then known.
2. Runs the coarse-to-fine finder (:func:`paraxial.lightfield.search`) and renders each found
   picture sharp in colour; renders the raw, unfocused image at the recording plane.
3. Checks (embedded light field only): the number found equals the truth, every depth error
   is below a quarter of the finder's depth of field, and a pure-noise light field of 2 M rays
   gives nothing. With ``quick=False`` it also times the naive 200-step, 200² px sweep over
   the same range and checks the speed ratio (≥ 15×) and that the finder is at least as
   accurate.
4. Answers the part's questions from these numbers.

Both modes use the full 7.5 M rays (generating them takes a few seconds); ``quick`` times
only 10 of the naive baseline's 200 steps and projects its time (the whole sweep takes
~20–40 s on 2 cores).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from compare.lightfield_views import add_views
from compare.parts import Check, Figure, PartResult, _jsonable
from compare.parts.lightfield_family import family_section
from compare.registry import part
from paraxial.atomic import write_text
from paraxial.lightfield import (
    default_lightfield,
    laplacian_energy,
    naive_sweep,
    noise_lightfield,
    search,
)
from paraxial.lightfield.source import RaySource, as_source
from paraxial.lightfield.stream import MEMORY_BUDGET, open_lightfield
from paraxial.lightfield.synth import DEFAULT_N_RAYS, DEFAULT_PICTURES, skimage_picture
from paraxial.lightfield.truth import depth_errors, holding_window, pairing_radius
from paraxial.plotting.lightfield import (
    CurvePanel,
    ImageTile,
    plot_focus_curves,
    plot_images,
)
from paraxial.seeds import child_seeds

KEY = "lightfield"
TITLE = part(KEY).title
#: Depth errors must stay below this fraction of the finder's finest depth of field.
DEPTH_TOLERANCE = 0.25
SPEED_TARGET = 15.0
NOISE_RAYS = 2_000_000
MM = 1e3


def run(out_dir: Path, *, quick: bool, seed: int, progress: bool,
        path: str | Path | None = None, invalid: str = "raise",
        memory_budget: float = MEMORY_BUDGET, movie: bool = True) -> PartResult:
    """Run Part 4 into ``out_dir`` (see the module notes).

    ``path`` is an optional light-field file; ``invalid`` (``"raise"`` or ``"drop"``) is what
    :func:`paraxial.lightfield.load` does with NaN/inf rays in it. A file whose rays would
    take more than ``memory_budget`` bytes in memory is streamed in chunks
    (:func:`paraxial.lightfield.stream.open_lightfield`); the naive-sweep timing is then
    skipped (each of its steps would be a pass over the file). ``movie`` also writes the
    focal-sweep movie and the report's focus-slider data (:mod:`compare.lightfield_views`).
    """
    t_start = time.perf_counter()
    out_dir = Path(out_dir)
    result = PartResult(KEY, TITLE)
    m = result.metrics

    # ---- 1. the light field
    t0 = time.perf_counter()
    truth = None
    if path is not None:
        lf, how = open_lightfield(path, invalid=invalid, memory_budget=memory_budget)
        source = f"file {path} ({lf.file_format}, layout {lf.layout}; {how})"
        if isinstance(lf, RaySource):
            print(f"lightfield: {path}: {how}", file=sys.stderr)
        if lf.n_dropped:
            source += f"; {lf.n_dropped:,} NaN/inf rays dropped"
    else:
        lf, truth = default_lightfield(DEFAULT_N_RAYS, seed=seed)
        source = (f"embedded synthetic light field (seed {seed}): "
                  f"{', '.join(DEFAULT_PICTURES)} from scikit-image")
    t_load = time.perf_counter() - t0
    m.update(source=source, n_rays=len(lf), n_dropped=lf.n_dropped, has_color=lf.has_color,
             load_or_generate_seconds=t_load)

    # ---- 2. search, renders
    res = search(lf, render=True, progress=progress)
    plan = res.plan
    la, lb, lc = (plan.level(n) for n in "ABC")
    win = plan.window
    found = list(res.found)
    m.update(search=res.to_dict(), n_found=len(found))

    # raw (unfocused) image at the recording plane
    src = as_source(lf)
    pilot = src.spread(200_000)
    raw_win = holding_window(pilot.x, pilot.y)
    cx, cy, w_raw = raw_win.center_x, raw_win.center_y, raw_win.width
    raw = src.refocus(0.0, w_raw, lc.n_pixels, center=(cx, cy))
    raw_grey = src.refocus(0.0, win.width, lc.n_pixels, color=False,
                           center=(win.center_x, win.center_y)).astype(np.float64)
    raw_score = laplacian_energy(raw_grey)
    m["raw_image_score"] = raw_score

    # ---- 3. figures
    curves_a = [c for c in res.curves if c.level == "A"]
    curves_b = [c for c in res.curves if c.level == "B"]
    survey = CurvePanel(curves_a[0].distance, curves_a[0].score, curves_a[0].noise,
                        f"survey: {la.n_pixels}² px, {la.n_rays:,} rays")
    detail = [CurvePanel(c.distance, c.score, c.noise,
                         f"detection: {lb.n_pixels}² px, {lb.n_rays:,} rays") for c in curves_b]
    marks = [(f.distance, f"{f.distance * MM:.2f} mm ({f.significance:.0f}σ)") for f in found]
    tdist = [t.distance for t in truth] if truth else []
    plot_focus_curves(out_dir / "focus_curve.png", survey, detail, marks, tdist,
                      title=f"noise-corrected Laplacian energy, {len(lf):,} rays")
    result.figures.append(Figure(
        "focus_curve.png",
        "Focus score (shot-noise-corrected Laplacian energy per ray²) against refocus distance, "
        "with ±2σ shot-noise bands: top, the survey of the whole searched range (both signs); "
        "bottom, the finer detection sweeps. Red lines: found pictures with their "
        "significance; dashed: the truth (embedded light field only)."))
    if found:
        def tile_title(f) -> str:
            title = f"d = {f.distance * MM:.3f} mm"
            if truth:
                t = min(truth, key=lambda t: abs(t.distance - f.distance))
                title += f"\n(truth: {t.name}, {t.distance * MM:.3f} mm)"
            return title

        tiles = [ImageTile(f.image, f.extent, tile_title(f)) for f in found]
        plot_images(out_dir / "found.png", tiles,
                    suptitle="found pictures, refocused in colour (display stretch)")
        result.figures.append(Figure(
            "found.png", f"Each found picture refocused at its distance, in colour, "
                         f"{lc.n_pixels}² px over the fixed {win.width * MM:.2f} mm window "
                         f"(linear sums; display stretched to the 99.5th percentile)."))
    plot_images(out_dir / "raw.png", [ImageTile(raw, (cx - w_raw / 2, cx + w_raw / 2,
                                                      cy - w_raw / 2, cy + w_raw / 2),
                                                "raw, d = 0 (recording plane)")], columns=1)
    result.figures.append(Figure(
        "raw.png", "The unfocused image: every ray binned where it was recorded (d = 0) — what "
                   "a sensor at the recording plane would have captured."))
    add_views(result, out_dir, lf, res, truth,
              [skimage_picture(t.name) for t in truth] if truth else None, movie=movie)

    # ---- 4. checks
    significance = [f.significance for f in found]
    if truth is not None:
        # a found depth pairs with the nearest picture only, one to one (NaN: not found)
        radius = pairing_radius(tdist, np.inf)
        err = depth_errors([f.distance for f in found], tdist, radius)
        dof = lc.depth_of_field
        m.update(truth=[t.to_dict() for t in truth], depth_errors=err,
                 depth_errors_over_dof=[e / dof for e in err])
        result.checks.append(Check(
            "pictures_found", "number of pictures found equals the number hidden",
            float(len(found)), f"== {len(truth)}", len(found) == len(truth)))
        worst = (max(err) if err and len(found) == len(truth) and not np.isnan(err).any()
                 else float("inf"))
        result.checks.append(Check(
            "depth_error", "largest |found − true| refocus distance, in units of the "
                           "finder's depth of field (pixel/θ_rms at its finest level)",
            worst / dof, f"< {DEPTH_TOLERANCE}", worst / dof < DEPTH_TOLERANCE))
    t0 = time.perf_counter()
    noise_seed = child_seeds(seed, 1, "noise")[0]
    noise_res = search(noise_lightfield(NOISE_RAYS, rng=noise_seed), render=False)
    m["noise_test"] = {"n_rays": NOISE_RAYS, "n_found": len(noise_res.found),
                       "seconds": time.perf_counter() - t0}
    result.checks.append(Check(
        "pure_noise", f"pictures found in a pure-noise light field of {NOISE_RAYS:,} rays",
        float(len(noise_res.found)), "== 0", len(noise_res.found) == 0))

    naive: dict[str, Any] | None = None
    if isinstance(lf, RaySource):
        m["naive"] = "not timed: the file was streamed (each step would be a pass over it)"
    elif quick:
        # quick mode: time 10 of the naive sweep's 200 steps (same range, 200² px, every ray)
        # and scale by 20 — a projection, labelled as such; --full runs the whole sweep
        t0 = time.perf_counter()
        naive_sweep(lf, plan.d_range, win, n_steps=10, n_pixels=200)
        t_proj = 20 * (time.perf_counter() - t0)
        naive = {"seconds": t_proj, "projected_from_steps": 10,
                 "search_seconds": res.seconds["search"],
                 "ratio": t_proj / res.seconds["search"]}
        m["naive"] = naive
        if truth is not None:        # the 15× target is defined on the embedded 7.5 M rays
            result.checks.append(Check(
                "speed_ratio_projected", "naive 200-step 200² px sweep time (projected from 10 "
                                         "of its steps) / finder time, same range",
                naive["ratio"], f">= {SPEED_TARGET:.0f}", naive["ratio"] >= SPEED_TARGET))
    else:
        t0 = time.perf_counter()
        curve = naive_sweep(lf, plan.d_range, win, n_steps=200, n_pixels=200,
                            progress=progress)
        t_naive = time.perf_counter() - t0
        # the finder is timed again (best of three runs: one short run is more exposed to
        # other processes than a 200-step sweep, which averages over its steps)
        t_search = min([res.seconds["search"]] + [
            search(lf, render=False).seconds["search"] for _ in range(2)])
        naive = {"seconds": t_naive, "step": float(curve.distance[1] - curve.distance[0]),
                 "search_seconds": t_search, "ratio": t_naive / t_search}
        if truth is not None:
            from scipy.signal import find_peaks

            peaks, _ = find_peaks(curve.score)
            nd = [float(curve.distance[p]) for p in peaks]
            naive["depth_errors"] = depth_errors(nd, tdist, radius)
        m["naive"] = naive
        if truth is not None:
            result.checks.append(Check(
                "speed_ratio", "naive 200-step 200² px sweep time / finder time, same range",
                naive["ratio"], f">= {SPEED_TARGET:.0f}", naive["ratio"] >= SPEED_TARGET))
            worst_naive = float(np.nanmax(naive["depth_errors"]))
            result.checks.append(Check(
                "accuracy_vs_naive", "finder's worst depth error / the naive sweep's",
                float(np.max(m["depth_errors"])) / worst_naive, "<= 1",
                float(np.max(m["depth_errors"])) <= worst_naive))

    # ---- 5. answers, from the numbers above
    lo, hi = plan.d_range
    naive_text = "."
    if naive is not None:
        projected = "projected_from_steps" in naive
        naive_text = (f"; the naive 200-step 200² px sweep over the same range "
                      f"{'would take' if projected else 'took'} {naive['seconds']:.1f} s"
                      f"{' (projected from 10 of its steps)' if projected else ''}, "
                      f"{naive['ratio']:.0f}× longer.")
    s = res.seconds
    result.answers.append((
        "How were the hidden pictures found?",
        f"Each refocus propagates every ray by d (x' = x + d·θx, y' = y + d·θy) and bins it "
        f"on a fixed {win.width * MM:.2f} mm window (one index pass, one bincount). The "
        f"search range, {lo * MM:.1f} … {hi * MM:.1f} mm (both signs), follows from the data: "
        f"the rays are most compact at d* = {plan.compact_distance * MM:.2f} mm and their "
        f"angular spread (θ_rms = {plan.theta_rms:.4f} rad) bounds how far a picture can be "
        f"from d*. The depth of field of a refocus is pixel/θ_rms, so each level steps by a "
        f"fraction of its own: survey {la.n_pixels}² px, {la.n_rays:,} rays, step "
        f"{la.step * MM:.2f} mm; detection {lb.n_pixels}² px, {lb.n_rays:,} rays, step "
        f"{lb.step * MM:.2f} mm inside the active regions only; refinement "
        f"{lc.n_pixels}² px, {lc.n_rays:,} rays, a three-point parabola. "
        f"{res.n_refocus} refocus passes in {s['search']:.2f} s "
        f"(+{s['render']:.2f} s for the {len(found)} colour renders)"
        + naive_text))
    if found:
        weakest = min(significance)
        noise_level = float(np.median([f.noise for f in found]))
        prom_txt = ", ".join(f"{f.distance * MM:.2f} mm: {f.significance:.1f}σ" for f in found)
    else:
        weakest, noise_level, prom_txt = float("nan"), float("nan"), "none"
    family = family_section(out_dir) if path is None else None   # beside the embedded field
    if family is not None:
        result.figures.extend(family.figures)
        m["family"] = family.metrics
    far = slice(0, min(5, curves_a[0].score.size))        # the far end of the survey range
    raw_far = float(np.median(curves_a[0].score[far]))
    far_sd = float(np.median(curves_a[0].noise[far]))
    far_z = raw_far / far_sd if far_sd > 0 else float("nan")
    far_txt = ("consistent with 0, as the correction promises" if abs(far_z) < 3 else
               "of unknown noise" if not np.isfinite(far_z) else
               "not consistent with 0: a picture or structure is still in view there")
    result.answers.append((
        "Which sharpness metric, and how well does it work?",
        f"The energy of the 5-point Laplacian of the ray-count image, minus its shot-noise "
        f"bias Σ(16n + 4 neighbours) ≈ 20·N, divided by N² (N = rays in the window), so that "
        f"it neither grows with noise nor drifts as rays leave the window. Its noise σ comes "
        f"from the Poisson model of the counts, floored by what two disjoint halves of the "
        f"rays disagree by (so correlated rays cannot fool it). A peak counts "
        f"when its prominence above the neighbouring dips exceeds k = "
        f"{res.thresholds['C']:.2f} σ, the one-sided Gaussian quantile for a family-wise "
        f"false-alarm rate α = {res.alpha} over all detection samples (Bonferroni). Found "
        f"{len(found)} picture(s); prominence over noise: {prom_txt} (weakest "
        f"{weakest:.1f}σ; typical noise σ = {noise_level:.2e}). A pure-noise light field of "
        f"{NOISE_RAYS:,} rays gave {len(noise_res.found)}. Far from every picture the "
        f"survey score is {raw_far:.2e} ({far_z:+.1f}σ), {far_txt}"
        + (f"; depth errors {', '.join(f'{e * MM:.3f}' for e in m['depth_errors'])} mm "
           f"against a depth of field of {lc.depth_of_field * MM:.2f} mm." if truth else ".")
        + (family.sentence if family is not None else "")))
    gaps = np.diff([f.distance for f in found]) if len(found) > 1 else np.array([])
    best = max((f.score for f in found), default=float("nan"))
    result.answers.append((
        "Why can't a conventional camera refocus after capture?",
        f"Its sensor adds up all rays reaching a pixel whatever their direction, keeping only "
        f"(x, y): that is the raw image here (d = 0), focus score {raw_score:.2e} against "
        f"{best:.2e} for the sharpest refocused picture. Refocusing needs x + d·θ for every "
        f"ray, and θ is gone once the angles are summed. With a lens, only the plane "
        f"conjugate to the sensor is sharp, within a depth of field of about pixel/θ_rms "
        f"(here {lc.depth_of_field * MM:.2f} mm at {win.pixel(lc.n_pixels) * 1e6:.0f} µm "
        f"pixels)"
        + (f", while the pictures sit {gaps.min() * MM:.2f}–{gaps.max() * MM:.2f} mm apart"
           + (": no single focus setting shows two of them sharp."
              if gaps.min() > lc.depth_of_field else
              ": the closest two lie within one depth of field, so one setting could show "
              "both, but none shows all.")
           if gaps.size else ".")))
    if found and np.isfinite(min(significance)):
        # the significance of a peak grows about in proportion to the rays (shot-noise regime)
        weakest_f = min(found, key=lambda f: f.significance)
        n_det = lb.n_rays if weakest_f.level == "B" else lc.n_rays
        n_need = n_det * res.thresholds["C"] / weakest_f.significance
        rays_text = (f"enough rays: the weakest picture ({weakest_f.distance * MM:.2f} mm) stood "
                     f"{weakest_f.significance:.1f}σ above the shot noise with "
                     f"{n_det:,} rays, so below about {n_need / 1e6:.1f} M rays "
                     f"(significance ∝ rays) it would sink under the threshold of "
                     f"{res.thresholds['C']:.2f}σ.")
    else:
        rays_text = "enough rays to lift each picture's focus peak above the shot noise."
    p = win.pixel(lc.n_pixels)
    dmax = max((abs(f.distance) for f in found), default=max(abs(lo), abs(hi)))
    dth = p / dmax
    th_span = 2 * 2.576 * plan.theta_rms
    n_ang = max(1, int(np.ceil(th_span / dth)))
    result.answers.append((
        "What would a lens-less camera have to record?",
        f"Position and direction of every ray — (x, y, θx, θy) — at one plane. To refocus "
        f"as far as the farthest picture (|d| = {dmax * MM:.0f} mm) with "
        f"{p * 1e6:.0f} µm pixels, the angles must be known to p/|d| ≈ "
        f"{dth * 1e3:.2f} mrad (else the binning blur exceeds a pixel), over the whole "
        f"angular spread (~{th_span:.2f} rad, ±2.6 θ_rms): about {n_ang}² angular samples "
        f"per pixel, i.e. {n_ang ** 2:,}× the data of a {lc.n_pixels}² px photograph; and "
        + rays_text + " The angular spread sets the depth resolution: depth of field ≈ "
        f"pixel/θ_rms = {lc.depth_of_field * MM:.2f} mm."))

    lam = 550e-9
    result.effects.append({
        "scene": "light-field refocus", "engine": "paraxial (x' = x + d·θ, binning)",
        "effects": {
            "defocus": {"needed": True, "ran": True, "modelled": True,
                        "magnitude": lc.depth_of_field, "unit": "m",
                        "reason": "refocusing is defocus: a picture at D blurs by |d − D|·θ; "
                                  "depth of field pixel/θ_rms of the finest level"},
            "color": {"needed": lf.has_color, "ran": lf.has_color, "modelled": lf.has_color,
                      "magnitude": 3 if lf.has_color else 1, "unit": "channels",
                      "reason": "rays carry RGB weights: grey counts for the search, "
                                "colour only for the final renders"},
            "occlusion": {"needed": False, "ran": False, "modelled": False,
                          "magnitude": 0, "unit": "",
                          "reason": "the recorded rays already include whatever blocked "
                                    "them; refocusing only moves them"},
            "diffraction": {"needed": False, "ran": False, "modelled": False,
                            "magnitude": lam / plan.theta_rms, "unit": "m",
                            "reason": f"λ/θ_rms = {lam / plan.theta_rms * 1e6:.1f} µm at "
                                      f"550 nm, far below the "
                                      f"{win.pixel(lc.n_pixels) * 1e6:.0f} µm pixels"},
        }})
    write_text(out_dir / "lightfield.json", json.dumps(_jsonable(
        {"source": source, "n_rays": len(lf), "n_dropped": lf.n_dropped,
         "found": [f.to_dict() for f in found],
         "truth": m.get("truth"), "depth_errors": m.get("depth_errors"),
         "plan": plan.to_dict(), "thresholds": res.thresholds, "seconds": res.seconds,
         "naive": naive}), indent=2) + "\n")
    m["results_json"] = "lightfield.json"
    result.seconds = time.perf_counter() - t_start
    return result
