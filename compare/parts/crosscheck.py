"""The Mitsuba cross-check part: measured circle of confusion and SSIM, paraxial vs thin lens.

Runs :func:`compare.suite.coc_validation` (knife edges over f/1.4 – f/22 on both sides of
the focus) and :func:`compare.suite.dof_comparison` (the turkey and snow-globe scene at two
f-numbers), then writes into ``out_dir``:

* ``exr/`` — the DOF renders of both engines (upright; paraxial in E/L, Mitsuba in radiance)
  and the knife edges at the extreme stops, with metadata in the headers; ``previews/`` —
  PNG previews of those EXRs (tone-mapped for display only);
* ``dof_f<N>.png`` — side by side: paraxial (uniform law), Mitsuba, reference law; below,
  the difference maps ``Mitsuba − g·paraxial`` and ``Mitsuba − g·reference`` and the local
  SSIM map;
* ``coc.png`` — predicted blur radius against f-number with both engines' measurements and
  error bars, and the errors in units of the tolerance; ``edge_profiles.png`` — fitted
  knife-edge profiles (both engines, and the reference law with both kernel models);
* ``coc_table.csv`` / ``coc_table.json`` and ``dof_summary.json``.

``--quick`` (default) uses :data:`compare.suite.QUICK` (≈ 20–60 s on 2 cores, depending on
the Mitsuba variant); ``--full`` uses :data:`compare.suite.FULL` (all nine stops × six
distances on 128² px at 1024 spp, the DOF scene at 256² px and 2048 spp; several minutes).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from compare import suite
from compare.parts import Check, Figure, PartResult
from compare.registry import part
from paraxial.atomic import atomic_path, write_text
from paraxial.seeds import child_seeds

KEY = "crosscheck"
TITLE = part(KEY).title


# ------------------------------------------------------------------------- images


def _tone(img: NDArray[Any], scale: float) -> NDArray[np.float64]:
    """Linear image → display RGB in [0, 1]: divide by ``scale``, clip, sRGB-like gamma."""
    x = np.clip(np.asarray(img, dtype=np.float64) / scale, 0.0, 1.0)
    return x ** (1 / 2.2)


def _display_scale(img: NDArray[Any]) -> float:
    v = float(np.percentile(img, 99.5))
    return v if v > 0 else (float(np.max(img)) or 1.0)


def _write_preview(path: Path, img: NDArray[Any]) -> None:
    from matplotlib.image import imsave

    with atomic_path(path) as tmp:
        imsave(tmp, _tone(img, _display_scale(img)), format="png")


def _write_exr_and_preview(out: Path, stem: str, image: NDArray[Any], meta: dict[str, Any],
                           result: Any | None = None) -> list[str]:
    from mitsuba_scenes.exr import write_exr

    exr = out / "exr" / f"{stem}.exr"
    png = out / "previews" / f"{stem}.png"
    write_exr(exr, result if result is not None else np.ascontiguousarray(image), metadata=meta)
    _write_preview(png, image)
    return [str(exr.relative_to(out)), str(png.relative_to(out))]


# ------------------------------------------------------------------------- figures


def _diff_panel(fig: Any, ax: Any, d: NDArray[Any], lim: float, title: str) -> None:
    h = ax.imshow(d, cmap="RdBu_r", vmin=-lim, vmax=lim, interpolation="nearest")
    ax.set_title(title, fontsize=9)
    fig.colorbar(h, ax=ax, shrink=0.8)


def _fig_dof(path: Path, cmp: suite.DofComparison) -> None:
    """Two rows: the three renders on one display scale; below, both difference maps (on
    one colour scale) and the local SSIM of the uniform law."""
    from paraxial.plotting import new_figure, save_figure

    mit = cmp.mitsuba.image
    scale = _display_scale(mit)
    g_ref = cmp.ssim_reference.gain
    panels = [
        (_tone(cmp.ssim.gain * cmp.paraxial.upright, scale),
         f"paraxial (uniform law) × {cmp.ssim.gain:.4g}"),
        (_tone(mit, scale), f"Mitsuba thinlens ({cmp.mitsuba.spp} spp)"),
        (_tone(g_ref * cmp.reference.upright, scale), f"reference law × {g_ref:.4g}"),
    ]
    fig = new_figure(figsize=(11.0, 7.6))
    axs = fig.subplots(2, 3)
    for ax, (im, title) in zip(axs[0], panels, strict=True):
        ax.imshow(im, interpolation="nearest")
        ax.set_title(title, fontsize=9)
    d, d_ref = cmp.ssim.diff_map, cmp.ssim_reference.diff_map
    lim = float(np.percentile(np.abs(np.concatenate([d.ravel(), d_ref.ravel()])), 99.5)) or 1.0
    _diff_panel(fig, axs[1, 0], d, lim, "Mitsuba − gain·paraxial (radiance)")
    _diff_panel(fig, axs[1, 1], d_ref, lim, "Mitsuba − gain·reference law")
    h = axs[1, 2].imshow(cmp.ssim.ssim_map, cmap="viridis", vmin=0, vmax=1,
                         interpolation="nearest")
    axs[1, 2].set_title(f"local SSIM, uniform law (mean {cmp.ssim.ssim:.4f})", fontsize=9)
    fig.colorbar(h, ax=axs[1, 2], shrink=0.8)
    for ax in axs.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(f"DOF scene at f/{cmp.f_number:g}: SSIM {cmp.ssim.ssim:.4f} (reference law "
                 f"{cmp.ssim_reference.ssim:.4f}); gain {cmp.ssim.gain:.4g} vs predicted "
                 f"z2²/(πa²) = {cmp.gain_predicted:.4g}", fontsize=10)
    save_figure(fig, path)


def _fig_coc(path: Path, table: suite.CocTable) -> None:
    from paraxial.plotting import new_figure, save_figure

    fig = new_figure(figsize=(8.0, 7.0))
    ax, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[2.2, 1.0])
    dists = sorted({r.distance for r in table.rows})
    colors = [f"C{i}" for i in range(len(dists))]
    for d, c in zip(dists, colors, strict=True):
        rows = sorted((r for r in table.rows if r.distance == d), key=lambda r: r.f_number)
        n = np.array([r.f_number for r in rows])
        p = np.array([r.pixel_pitch for r in rows])
        ax.plot(n, [r.predicted / q for r, q in zip(rows, p, strict=True)], "-", color=c,
                lw=1.2, label=f"d = {d:g} m, predicted")
        ax.errorbar(n * 0.97, [r.paraxial / q for r, q in zip(rows, p, strict=True)],
                    yerr=[r.paraxial_unc / q for r, q in zip(rows, p, strict=True)],
                    fmt="o", mfc="none", color=c, ms=5, capsize=2)
        ax.errorbar(n * 1.03, [r.mitsuba / q for r, q in zip(rows, p, strict=True)],
                    yerr=[r.mitsuba_unc / q for r, q in zip(rows, p, strict=True)],
                    fmt="s", color=c, ms=4, capsize=2)
        judged = [r for r in rows if r.resolvable]
        ax2.errorbar([r.f_number * 0.97 for r in judged],
                     [(r.paraxial - r.predicted) / r.tolerance for r in judged],
                     yerr=[r.paraxial_unc / r.tolerance for r in judged],
                     fmt="o", mfc="none", color=c, ms=5, capsize=2)
        ax2.errorbar([r.f_number * 1.03 for r in judged],
                     [(r.mitsuba - r.predicted) / r.tolerance for r in judged],
                     yerr=[r.mitsuba_unc / r.tolerance for r in judged],
                     fmt="s", color=c, ms=4, capsize=2)
    ax.plot([], [], "ko", mfc="none", label="paraxial (aperture law), measured")
    ax.plot([], [], "ks", label="Mitsuba thinlens, measured")
    ax.axhline(suite.RESOLVABLE_MIN_PX, color="0.6", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    lo = min(r.predicted_px for r in table.rows)
    hi = max(r.predicted_px for r in table.rows)
    ax.set_ylim(0.5 * lo, 1.6 * hi)      # a pinhole render (R = 0) falls off the bottom
    ax.set_ylabel("blur radius R (pixels)")
    ax.set_title(f"Knife-edge blur radius vs f-number ({table.n_pixels}² px, {table.spp} spp, "
                 f"{table.n_rays / 1e6:g} M rays)\ndotted: resolvable limit "
                 f"{suite.RESOLVABLE_MIN_PX} px", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax2.axhspan(-1, 1, color="0.9")
    ax2.axhline(0, color="0.5", lw=0.8)
    ax2.set_ylabel("(R_meas − R_pred) / tol")
    ax2.set_xlabel("f-number N")
    from matplotlib.ticker import NullFormatter

    ticks = sorted({r.f_number for r in table.rows})
    ax2.xaxis.set_minor_formatter(NullFormatter())
    ax2.set_xticks(ticks)
    ax2.set_xticklabels([f"{t:g}" for t in ticks])
    save_figure(fig, path)


def _fig_profiles(path: Path, table: suite.CocTable, key: tuple[float, float],
                  ref: dict[str, Any]) -> None:
    from paraxial.plotting import new_figure, save_figure

    fig = new_figure(figsize=(10.0, 8.0))
    mosaic = fig.subplot_mosaic([["paraxial", "mitsuba"], ["reference", "reference"]])
    axs = [mosaic["paraxial"], mosaic["mitsuba"], mosaic["reference"]]
    fits = table.fits[key]
    for ax, name in zip(axs[:2], ("paraxial", "mitsuba"), strict=True):
        ft = fits[name]
        x = ft.columns + 0.5
        ax.errorbar(x, ft.profile, yerr=ft.sigma, fmt=".", ms=3, color="k", label="measured")
        ax.plot(x, ft.model, "-", color="C3",
                label=f"uniform-disk fit R = {ft.radius_px:.3f} ± {ft.uncertainty_px:.3f} px")
        ax.set_title(f"{name}: f/{key[0]:g}, d = {key[1]:g} m", fontsize=10)
        ax.set_xlabel("column (pixels)")
        ax.legend(fontsize=7)
    axs[0].set_ylabel("row-averaged value")
    ax = axs[2]
    fu, fr = ref["fit_uniform"], ref["fit_reference"]
    prof_ref = ref["profile"]
    cols = np.arange(prof_ref.size) + 0.5
    ap = table.images.get((ref["f_number"], ref["distance"]), {}).get("paraxial")
    if ap is not None and ap.shape[1] == prof_ref.size:
        prof_ap = np.asarray(ap, dtype=np.float64).mean(axis=(0, 2))
        ax.plot(cols, prof_ap / prof_ap.max(), "-", color="C0", label="aperture law (uniform disk)")
    ax.plot(cols, prof_ref / prof_ref.max(), ".-", ms=3, color="k",
            label=f"reference law ({ref['n_on_sensor'] / ref['n_rays']:.2%} of rays on sensor)")
    ax.plot(fr.columns + 0.5, fr.model / prof_ref.max(), "-", color="C2",
            label=f"1/r kernel fit R = {fr.radius_px:.2f} ± {fr.uncertainty_px:.2f} px")
    ax.plot(fu.columns + 0.5, fu.model / prof_ref.max(), "--", color="C3",
            label=f"uniform-disk fit R = {fu.radius_px:.2f} ± {fu.uncertainty_px:.2f} px")
    ax.set_title(f"reference law, f/{ref['f_number']:g}, d = {ref['distance']:g} m "
                 f"(predicted R {ref['predicted_px']:.2f} px)", fontsize=10)
    ax.set_xlabel("column (pixels)")
    ax.set_ylabel("profile / its maximum")
    ax.legend(fontsize=7)
    save_figure(fig, path)


# ------------------------------------------------------------------------- checks


def _coc_check(table: suite.CocTable, engine: str) -> Check:
    judged = table.judged
    worst = table.worst(engine)
    label = "Mitsuba thinlens" if engine == "mitsuba" else "paraxial (aperture law)"
    return Check(
        name=f"coc_{engine}",
        description=(f"{label}: knife-edge blur radius vs coc_radius at {len(judged)} resolvable "
                     f"(N, d) points (R ≥ {suite.RESOLVABLE_MIN_PX} px), worst |ΔR| / tolerance"),
        value=worst,
        tolerance=(f"<= 1 with tolerance max({suite.TOL_REL:.0%}·R, {suite.TOL_PX} px) "
                   f"everywhere"),
        passed=bool(judged) and bool(worst <= 1.0))


def _dof_checks(c: suite.DofComparison) -> list[Check]:
    tag = f"f{c.f_number:g}"
    worst_b = max(abs(v - 1.0) for v in c.brightness.values())
    return [
        Check(name=f"ssim_{tag}",
              description=(f"SSIM of the paraxial (uniform law) and Mitsuba renders of the DOF "
                           f"scene at f/{c.f_number:g}, exposure matched by the least-squares "
                           f"gain, matched noise ({c.paraxial.n_on_sensor / 1e6:.3g} M rays on "
                           f"the sensor, {c.mitsuba.spp} spp)"),
              value=c.ssim.ssim, tolerance=f">= {suite.SSIM_TARGET}",
              passed=bool(c.ssim.ssim >= suite.SSIM_TARGET)),
        Check(name=f"gain_{tag}",
              description=(f"fitted gain Mitsuba/paraxial {c.gain_fit:.5g} vs predicted "
                           f"z2²/(π·a²) = {c.gain_predicted:.5g} at f/{c.f_number:g} "
                           f"(relative error)"),
              value=c.gain_rel_err, tolerance=f"|x| <= {suite.GAIN_TOL:.0%}",
              passed=bool(abs(c.gain_rel_err) <= suite.GAIN_TOL)),
        Check(name=f"brightness_{tag}",
              description=(f"per-object mean brightness, Mitsuba / (predicted gain × paraxial), "
                           f"worst of {', '.join(f'{k} {v:.4f}' for k, v in c.brightness.items())}"
                           f" at f/{c.f_number:g} (|ratio − 1|)"),
              value=worst_b, tolerance=f"<= {suite.BRIGHTNESS_TOL:.0%}",
              passed=bool(worst_b <= suite.BRIGHTNESS_TOL)),
    ]


def _orientation_check(c: suite.DofComparison) -> Check:
    from compare.metrics import ssim

    as_fallen = ssim(np.ascontiguousarray(c.paraxial.image), c.mitsuba.image).ssim
    return Check(
        name="orientation",
        description=(f"upright paraxial view matches Mitsuba's film (SSIM {c.ssim.ssim:.4f}) "
                     f"far better than the image as it falls, unrotated (SSIM {as_fallen:.4f}); "
                     f"value: the difference"),
        value=c.ssim.ssim - as_fallen, tolerance=">= 0.3",
        passed=bool(c.ssim.ssim - as_fallen >= 0.3))


# ------------------------------------------------------------------------- runner


def _reference_edge(cfg: suite.SuiteSettings, seed: int) -> dict[str, Any]:
    """A knife edge through the reference angle law, fitted with both kernels.

    The window is fixed at ``R_pred + 2 px`` around the edge: the law's brightness falls off
    away from the axis, so there is no flat plateau to fit far from the edge.
    """
    from compare.blur import fit_edge_radius
    from paraxial.dof import coc_radius
    from paraxial.render import render as paraxial_render
    from paraxial.scenes import knife_edge

    n_f, d = 2.8, 4.0
    scene = knife_edge(d, f_number=n_f, n_pixels=cfg.edge_pixels, texture_pixels=2)
    res = paraxial_render(scene, 4 * cfg.edge_rays, rng=seed, law="reference")
    pitch = scene.sensor.pixel_pitch
    pred = float(coc_radius(scene.lens.f, n_f, scene.focus_distance, d))
    win = pred / pitch + 2.0
    fr = fit_edge_radius(res, law="reference", window_px=win)
    fu = fit_edge_radius(res, law="uniform", window_px=win)
    prof = np.asarray(res.upright, dtype=np.float64).mean(axis=(0, 2))
    peak = float(prof.max())
    return {"f_number": n_f, "distance": d, "predicted": pred, "predicted_px": pred / pitch,
            "fit_reference": fr, "fit_uniform": fu, "n_rays": res.n_rays,
            "n_on_sensor": res.n_on_sensor, "seconds": res.seconds, "profile": prof,
            "edge_falloff": float(prof[-1] / peak) if peak > 0 else math.nan}


def _effects(cmp: list[suite.DofComparison], table: suite.CocTable) -> list[dict[str, Any]]:
    """Effect records of every render: the plan each result carried and what it ran."""
    recs: list[dict[str, Any]] = []
    for c in cmp:
        for label, r in (("paraxial uniform law", c.paraxial), ("paraxial reference law",
                                                                 c.reference)):
            recs.append({"render": f"dof scene f/{c.f_number:g}, {label}", "law": r.law,
                         "plan": r.effects.to_dict()})
        recs.append({"render": f"dof scene f/{c.f_number:g}, Mitsuba {c.mitsuba.variant}",
                     "camera": c.mitsuba.camera, "plan": c.mitsuba.effects_record()})
    n = len(table.rows)
    runs: dict[str, dict[str, int]] = {"paraxial": {}, "mitsuba": {}}
    for ran in table.effects.values():
        for eng, names in ran.items():
            for name in names:
                runs[eng][name] = runs[eng].get(name, 0) + 1
    pinhole = sorted(f"f/{k[0]:g} at {k[1]:g} m" for k, v in table.effects.items()
                     if "defocus" not in v["paraxial"])
    rec: dict[str, Any] = {
        "render": f"knife edges ({n} renders per engine)",
        "paraxial_ran": ", ".join(f"{k} {v}/{n}" for k, v in runs["paraxial"].items()) or "none",
        "mitsuba_ran": ", ".join(f"{k} {v}/{n}" for k, v in runs["mitsuba"].items()) or "none",
        "note": "Mitsuba keeps the thin lens for the f-number sweep (mi.traverse) even where "
                "the blur is below the plan's threshold"}
    if pinhole:
        rec["paraxial_pinhole"] = (f"paraxial renders without defocus (blur under the plan's "
                                   f"threshold, not judged): {', '.join(pinhole)}")
    recs.append(rec)
    return recs


def run(out_dir: Path, *, quick: bool, seed: int, progress: bool) -> PartResult:
    """Run the cross-check into ``out_dir`` (see the module notes)."""
    from mitsuba_scenes.variants import select_variant

    t0 = time.perf_counter()
    out = Path(out_dir)
    cfg = suite.settings(quick)
    choice = select_variant()
    seeds = child_seeds(int(seed), 3)

    table = suite.coc_validation(cfg.f_numbers, cfg.distances, n_pixels=cfg.edge_pixels,
                                 spp=cfg.edge_spp, n_rays=cfg.edge_rays, seed=seeds[0],
                                 variant=choice.name, progress=progress)
    comps = suite.dof_comparison(cfg.dof_f_numbers, n_pixels=cfg.dof_pixels, spp=cfg.dof_spp,
                                 n_rays=cfg.dof_rays, texture_pixels=cfg.dof_texture,
                                 seed=seeds[1], variant=choice.name, progress=progress)
    ref = _reference_edge(cfg, seeds[2])

    # ---- files
    files: list[str] = []
    for c in comps:
        tag = f"f{c.f_number:g}"
        files += _write_exr_and_preview(out, f"dof_{tag}_mitsuba", c.mitsuba.image, {},
                                        result=c.mitsuba)
        files += _write_exr_and_preview(out, f"dof_{tag}_paraxial", c.paraxial.upright, {},
                                        result=c.paraxial)
        files += _write_exr_and_preview(out, f"dof_{tag}_reference", c.reference.upright, {},
                                        result=c.reference)
    extremes = {min(cfg.f_numbers), max(cfg.f_numbers)}
    for (n_f, d), ims in table.images.items():
        if n_f not in extremes:
            continue
        row = next(r for r in table.rows if r.f_number == n_f and r.distance == d)
        meta = {"scene_name": f"knife edge at {d:g} m", "f_number": n_f, "distance": d,
                "predicted_radius": row.predicted, "variant": table.variant,
                "spp": table.spp, "n_rays": table.n_rays}
        for eng in ("mitsuba", "paraxial"):
            files += _write_exr_and_preview(out, f"knife_f{n_f:g}_d{d:g}_{eng}", ims[eng],
                                            meta | {"engine": eng})
    write_text(out / "coc_table.csv", table.to_csv())
    write_text(out / "coc_table.json", json.dumps(
        {"tolerance": {"relative": suite.TOL_REL, "pixels": suite.TOL_PX,
                       "resolvable_min_px": suite.RESOLVABLE_MIN_PX},
         "variant": table.variant, "n_pixels": table.n_pixels, "spp": table.spp,
         "n_rays": table.n_rays, "rows": table.records()}, indent=2, default=float) + "\n")
    write_text(out / "dof_summary.json",
               json.dumps([c.summary() for c in comps], indent=2, default=float) + "\n")

    # ---- figures
    figures = [Figure("coc.png", "Blur radius vs f-number on both sides of the focus: closed "
                                 "form (lines), paraxial (open circles) and Mitsuba (squares) "
                                 "knife-edge fits with one-sigma error bars; below, the errors "
                                 "in units of the tolerance (grey band = pass).")]
    _fig_coc(out / "coc.png", table)
    for c in comps:
        name = f"dof_f{c.f_number:g}.png"
        _fig_dof(out / name, c)
        figures.append(Figure(name, f"DOF scene at f/{c.f_number:g}: paraxial (uniform law), "
                                    f"Mitsuba and the reference law, each at its fitted gain; "
                                    f"below, both laws' difference maps to Mitsuba (one colour "
                                    f"scale) and the local SSIM of the uniform law."))
    key = next(((r.f_number, r.distance) for r in table.judged
                if r.f_number == 2.8 and r.distance == 4.0),
               (table.judged[0].f_number, table.judged[0].distance) if table.judged
               else (table.rows[0].f_number, table.rows[0].distance))
    _fig_profiles(out / "edge_profiles.png", table, key, ref)
    figures.append(Figure("edge_profiles.png",
                          f"Row-averaged knife-edge profiles with the exact pixel-integrated "
                          f"uniform-disk model (f/{key[0]:g}, d = {key[1]:g} m), and the "
                          f"reference angle law fitted with its own 1/r kernel and with the "
                          f"uniform disk."))

    # ---- checks, metrics, answers
    checks = [_coc_check(table, "mitsuba"), _coc_check(table, "paraxial")]
    for c in comps:
        checks += _dof_checks(c)
    checks.append(_orientation_check(comps[-1]))

    judged = table.judged
    mit_err_px = [abs(r.mitsuba_err_px) for r in judged]
    metrics: dict[str, Any] = {
        "settings": cfg.to_dict(),
        "variant": {"name": choice.name, "reason": choice.reason, "skipped": choice.skipped},
        "coc": {
            "n_rows": len(table.rows), "n_resolvable": len(judged),
            "mitsuba_max_rel_err": table.max_rel_err("mitsuba"),
            "paraxial_max_rel_err": table.max_rel_err("paraxial"),
            "mitsuba_max_abs_err_px": max(mit_err_px) if mit_err_px else math.nan,
            "mitsuba_worst_over_tol": table.worst("mitsuba"),
            "paraxial_worst_over_tol": table.worst("paraxial"),
            "seconds": table.seconds,
            "mitsuba_seconds": sum(r.mitsuba_seconds for r in table.rows),
            "paraxial_seconds": sum(r.paraxial_seconds for r in table.rows),
        },
        "dof": [c.summary() for c in comps],
        "reference_edge": {k: (v.radius if hasattr(v, "radius") else v) for k, v in ref.items()}
        | {"chi2_reference_model": ref["fit_reference"].chi2_red,
           "chi2_uniform_model": ref["fit_uniform"].chi2_red,
           "uncertainty_reference_model": ref["fit_reference"].uncertainty,
           "uncertainty_uniform_model": ref["fit_uniform"].uncertainty,
           "profile": None},
        "files": files,
    }
    answers = _answers(table, comps, ref, choice.name)
    return PartResult(key=KEY, title=TITLE, metrics=metrics, checks=checks, figures=figures,
                      answers=answers, effects=_effects(comps, table),
                      seconds=time.perf_counter() - t0)


def _answers(table: suite.CocTable, comps: list[suite.DofComparison], ref: dict[str, Any],
             variant: str) -> list[tuple[str, str]]:
    judged = table.judged
    ok_m = sum(bool(r.mitsuba_pass) for r in judged)
    ok_p = sum(bool(r.paraxial_pass) for r in judged)
    worst = max(judged, key=lambda r: abs(r.mitsuba_rel_err)) if judged else None
    a1 = (f"Over {len(judged)} resolvable (N, d) points from f/{min(r.f_number for r in judged):g} "
          f"to f/{max(r.f_number for r in judged):g}, the Mitsuba-measured radius is within "
          f"tolerance at {ok_m}/{len(judged)} and the paraxial one at {ok_p}/{len(judged)}; the "
          f"largest Mitsuba relative error is {worst.mitsuba_rel_err:+.2%} (f/{worst.f_number:g}, "
          f"d = {worst.distance:g} m, {worst.mitsuba_err_px:+.3f} px against a tolerance of "
          f"{worst.tolerance / worst.pixel_pitch:.3f} px)." if worst else
          "No point of the sweep was resolvable.")
    parts, rparts = [], []
    for c in comps:
        b = ", ".join(f"{k} {v:.4f}" for k, v in c.brightness.items())
        b_ref = ", ".join(f"{k} ×{v:.3g}" for k, v in c.brightness_reference.items())
        parts.append(f"f/{c.f_number:g}: SSIM {c.ssim.ssim:.4f}, gain {c.gain_fit:.5g} vs "
                     f"predicted {c.gain_predicted:.5g} ({c.gain_rel_err:+.3%}), brightness "
                     f"ratios {b}")
        rparts.append(f"at f/{c.f_number:g} its SSIM is {c.ssim_reference.ssim:.3f} (uniform "
                      f"law {c.ssim.ssim:.3f}) and Mitsuba is brighter than it by {b_ref} at "
                      f"the predicted gain")
    a2 = "; ".join(parts) + "."
    fr, fu = ref["fit_reference"], ref["fit_uniform"]
    a3 = (f"On a knife edge at f/{ref['f_number']:g}, d = {ref['distance']:g} m (predicted "
          f"R = {ref['predicted_px']:.2f} px) only {ref['n_on_sensor'] / ref['n_rays']:.2%} of "
          f"its rays reach the sensor, its brightness falls to {ref['edge_falloff']:.0%} of the "
          f"peak at the frame edge (no flat plateau: a physical thin lens has none of this "
          f"fall-off), and its centre-peaked blur fitted as a uniform disk reads "
          f"R = {fu.radius_px:.2f} ± {fu.uncertainty_px:.2f} px "
          f"({fu.radius_px / ref['predicted_px'] - 1:+.0%}); its own 1/r kernel gives "
          f"{fr.radius_px:.2f} ± {fr.uncertainty_px:.2f} px. On the DOF scene "
          + "; ".join(rparts) + ".")
    return [
        ("Does Mitsuba's thin lens reproduce the circle-of-confusion formula "
         "R = a·z2·|1/s − 1/d|?", a1),
        (f"Do the paraxial and Mitsuba ({variant}) renders of the DOF scene agree, "
         f"and is the radiometry right?", a2),
        ("What does the course's reference angle law get wrong?", a3),
    ]
