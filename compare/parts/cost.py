"""The accuracy-versus-time part: runs :func:`compare.cost.run_cost_study`, draws its figures
and answers its questions from the measured numbers."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from compare.cost import (
    BLUR_TOLERANCE,
    RMSE_TOLERANCE,
    CostSettings,
    CostStudy,
    Curve,
    cheapest_meeting,
    fit_slope,
    run_cost_study,
)
from compare.parts import Check, Figure, PartResult

TITLE = "Accuracy versus time"
#: The band a Monte-Carlo convergence slope must fall in (−½ expected; wide because each
#: slope comes from a handful of noisy points, and stratified sampling may beat −½).
SLOPE_BAND = (-0.75, -0.35)
#: The reference must be clearly more converged than the best judged image.
REF_NOISE_RATIO_MAX = 0.5


def _s(x: float | None, unit: str = "s") -> str:
    if x is None or not math.isfinite(x):
        return "not reached"
    return f"{x:.3g} {unit}"


def _slope_check(c: Curve, name: str) -> Check:
    slope = c.fit.slope if c.fit is not None else math.nan
    lo, hi = SLOPE_BAND
    n = c.fit.n_points if c.fit is not None else 0
    return Check(name=name,
                 description=f"{c.engine}: fitted slope of log RMSE (reference noise removed) "
                             f"against log {c.knob} on the DOF scene ({n} noise-dominated "
                             f"points); Monte-Carlo predicts −0.5",
                 value=slope, tolerance=f"in [{lo}, {hi}]",
                 passed=bool(math.isfinite(slope) and lo <= slope <= hi))


def _ref_check(c: Curve) -> Check:
    best = min((p["rmse"] for p in c.points), default=math.nan)
    ratio = c.reference["noise_rmse"] / best if best > 0 else math.inf
    return Check(name=f"{c.engine}_reference_converged",
                 description=f"{c.engine}: noise RMSE of the reference ({c.reference['setting']} "
                             f"{c.knob}, independent seeds) over the smallest judged RMSE",
                 value=ratio, tolerance=f"<= {REF_NOISE_RATIO_MAX}",
                 passed=bool(ratio <= REF_NOISE_RATIO_MAX))


def _edge_check(c: Curve) -> Check:
    best = cheapest_meeting(c, "blur_error", BLUR_TOLERANCE)
    last = c.points[-1]["blur_error"] if c.points else math.nan
    return Check(name=f"{c.engine}_blur_tolerance_reached",
                 description=f"{c.engine}: RMS relative knife-edge radius error at the largest "
                             f"{c.knob} ({c.points[-1][c.knob] if c.points else '—'}) against "
                             f"the closed-form CoC radius",
                 value=last, tolerance=f"<= {BLUR_TOLERANCE}",
                 passed=bool(best is not None and last <= BLUR_TOLERANCE))


def _figures(study: CostStudy, out_dir: Path) -> list[Figure]:
    from compare import plotting_cost as pc

    figs = []
    pc.plot_image_error(study.image, RMSE_TOLERANCE, out_dir / "cost_image_error.png")
    slopes = ", ".join(f"{c.engine} {c.fit.slope:.2f}" for c in study.image if c.fit)
    figs.append(Figure("cost_image_error.png",
                       f"DOF scene: relative RMSE to an independent converged reference "
                       f"(its noise removed) against rays traced and against seconds, log "
                       f"axes; fitted convergence slopes {slopes} (Monte-Carlo: −0.5); stars: "
                       f"the cheapest setting within {RMSE_TOLERANCE:.0%}."))
    pc.plot_ssim(study.image, study.head_to_head, out_dir / "cost_ssim.png")
    figs.append(Figure("cost_ssim.png",
                       "Head to head: 1 − SSIM to each engine's converged image against "
                       "seconds; dotted lines at SSIM 0.95 / 0.98 / 0.99, stars where each "
                       "engine reaches them (interpolated in log seconds)."))
    pc.plot_blur_error(study.edge, BLUR_TOLERANCE, out_dir / "cost_blur_error.png")
    figs.append(Figure("cost_blur_error.png",
                       f"Knife edge ({study.edge[0].scene}): RMS relative error of the fitted "
                       f"blur radius against the closed-form CoC radius, against rays and "
                       f"seconds; stars: the cheapest setting within {BLUR_TOLERANCE:.0%}."))
    if study.resolution is not None:
        pc.plot_resolution(study.resolution, out_dir / "cost_resolution.png")
        figs.append(Figure("cost_resolution.png",
                           "Mitsuba against sensor resolution at fixed spp: render seconds "
                           "(and the one-off load/compile time) and the error to a reference "
                           "at the same resolution."))
    lf = study.lightfield
    if lf and lf.get("rows"):
        pc.plot_lightfield(lf["rows"], lf.get("tolerance"), out_dir / "cost_lightfield.png")
        figs.append(Figure("cost_lightfield.png",
                           f"Hidden-image finder on a synthetic light field with "
                           f"{lf.get('n_pictures')} pictures at known depths: largest depth "
                           f"error against search seconds for each setting and ray subset."))
    return figs


def _answers(study: CostStudy) -> list[tuple[str, str]]:
    ans = []
    parts = []
    for c in study.image:
        if c.fit is not None:
            parts.append(f"{c.engine} image RMSE ∝ {c.knob}^{c.fit.slope:.2f} "
                         f"(± {c.fit.stderr:.2f}, {c.fit.n_points} points)")
    for c in study.edge:
        if c.fit is not None:
            parts.append(f"{c.engine} blur-radius error ∝ {c.knob}^{c.fit.slope:.2f}")
    notes = []
    for c in study.image:
        if c.fit is None:
            continue
        if c.fit.slope < -0.5 - 2 * c.fit.stderr - 0.03:
            notes.append(f"{c.engine} falls faster than −0.5: its samples are not independent "
                         f"(the paraxial engine gives every texel the floor or ceiling of its "
                         f"expected ray count — stratified sampling — so in-focus regions "
                         f"converge faster than n^−½)" if c.engine == "paraxial" else
                         f"{c.engine} falls faster than −0.5 (correlated/stratified samples)")
        elif c.fit.slope > -0.5 + 2 * c.fit.stderr + 0.03:
            notes.append(f"{c.engine} falls slower than −0.5: a floor (bias or reference "
                         f"noise) flattens the curve")
        else:
            notes.append(f"{c.engine} is consistent with independent Monte-Carlo samples")
    ans.append(("How fast does the error fall as rays or samples per pixel grow?",
                "; ".join(parts) + ". Plain Monte-Carlo predicts an exponent of −0.5: "
                + "; ".join(notes) + ". Blur-radius errors are RMS over a few repeats, so "
                "their slopes are rough, and they meet a floor where the fit's own "
                "model error takes over."))
    rows = []
    for r in study.head_to_head:
        bits = [f"{k.removesuffix('_seconds')} {_s(v)}" for k, v in r.items()
                if k.endswith("_seconds")]
        first = r["first"]
        sp = r.get("speedup")
        if first == "neither":
            lead = "neither engine reached it"
        elif sp is None:
            lead = f"only {first} reached it"
        elif sp < 1.1:
            lead = f"{first} first, but a tie within 10 % ({sp:.2f}×)"
        else:
            lead = f"{first} first ({sp:.1f}× faster)"
        rows.append(f"SSIM {r['ssim_target']:g}: {', '.join(bits)} — {lead}")
    ans.append(("Which engine reaches a given SSIM to the converged image first, and how many "
                "seconds does each need for SSIM 0.95 / 0.98 / 0.99?",
                "; ".join(rows) + ". Each engine is judged against its own converged "
                "reference (convergence, not model agreement); the metrics also list SSIM "
                "to the other engine's reference (ssim_other)."))
    cheap = []
    for c in study.image:
        b = cheapest_meeting(c, "rmse_corrected", RMSE_TOLERANCE)
        none = f"none of the settings tried reach {RMSE_TOLERANCE:.0%}"
        cheap.append(f"{c.engine}: " + (f"{b[c.knob]} {c.knob} ({_s(b['seconds'])})" if b
                                        else none))
    for c in study.edge:
        b = cheapest_meeting(c, "blur_error", BLUR_TOLERANCE)
        cheap.append(f"{c.engine} blur radius within {BLUR_TOLERANCE:.0%}: " +
                     (f"{b[c.knob]} {c.knob} ({_s(b['seconds'])})" if b else "not reached"))
    ans.append((f"What is the cheapest setting that meets each tolerance (image RMSE "
                f"{RMSE_TOLERANCE:.0%}, blur radius {BLUR_TOLERANCE:.0%})?", "; ".join(cheap)))
    bias = []
    for c in study.image:
        r = c.reference
        best = min(p["rmse"] for p in c.points)
        bias.append(f"{c.engine}: reference of {r['setting']} {c.knob} (seeds independent of "
                    f"the judged renders) has noise RMSE {r['noise_rmse']:.3g} (relative), "
                    f"{r['noise_rmse'] / best:.2f} of the best judged RMSE {best:.3g}; "
                    f"SSIM between its two halves {r.get('ssim_between_halves', math.nan):.4f}")
    ans.append(("How much does the reference's own noise bias the errors?",
                "; ".join(bias) + ". The RMSE is corrected by subtracting the reference's "
                "noise variance (estimated from its two independent halves); SSIM is not "
                "corrected, so SSIM near the reference's own ceiling is underestimated."))
    if study.resolution is not None and len(study.resolution.points) >= 2:
        rc = study.resolution
        fit = fit_slope(rc.column("n_pixels"), rc.column("seconds"))
        exp = f"{fit.slope:.2f}" if fit else "n/a"
        pts = ", ".join(f"{int(p['n_pixels'])}² px {p['seconds']:.3g} s (RMSE "
                        f"{p['rmse_corrected']:.3g}, SSIM {p['ssim']:.3f})" for p in rc.points)
        rm = rc.column("rmse_corrected")
        sm = 1.0 - rc.column("ssim")
        ans.append(("What does resolution cost in Mitsuba?",
                    f"At {rc.reference.get('judged_spp')} spp render seconds grow as "
                    f"(pixels per side)^{exp} (2 = proportional to the pixel count; less "
                    f"where fixed per-call costs dominate small images): {pts}. The "
                    f"per-pixel relative RMSE stays between {np.nanmin(rm):.3g} and "
                    f"{np.nanmax(rm):.3g} (it is set by spp), while 1 − SSIM goes from "
                    f"{sm[0]:.3g} to {sm[-1]:.3g}: the same per-pixel noise over a 7-pixel "
                    f"SSIM window that spans less of the scene, and so less contrast."))
    lf = study.lightfield
    if lf:
        ans.append(("How do the light-field finder's settings trade depth accuracy for time?",
                    str(lf.get("summary", ""))))
    if study.startup_seconds:
        ans.append(("What one-off costs are left out of the curves?",
                    "Mitsuba scene load and kernel compilation: " +
                    ", ".join(f"{k} {v:.2f} s" for k, v in study.startup_seconds.items()) +
                    "; the paraxial engine has no comparable start-up."))
    return ans


def _checks(study: CostStudy) -> list[Check]:
    checks = []
    for c in study.image:
        checks.append(_slope_check(c, f"{c.engine}_mc_slope"))
        checks.append(_ref_check(c))
    for c in study.edge:
        checks.append(_edge_check(c))
    lf = study.lightfield
    if lf is not None and "check" in lf:
        checks.append(Check(**lf["check"]))
    return checks


def run(out_dir: Path, *, quick: bool, seed: int, progress: bool,
        settings: CostSettings | None = None) -> PartResult:
    """Run the accuracy-versus-time study into ``out_dir`` (figures) and return its result.

    ``settings`` overrides the quick/full presets (tests use :meth:`CostSettings.tiny`).
    """
    t0 = time.perf_counter()
    if settings is None:
        settings = CostSettings.quick() if quick else CostSettings.full()
    study = run_cost_study(settings, seed=seed, progress=progress)
    figures = _figures(study, Path(out_dir))
    metrics: dict[str, Any] = study.to_dict()
    metrics["tolerances"] = {"rmse": RMSE_TOLERANCE, "blur": BLUR_TOLERANCE,
                             "slope_band": list(SLOPE_BAND)}
    return PartResult(key="cost", title=TITLE, metrics=_round_free(metrics),
                      checks=_checks(study), figures=figures, answers=_answers(study),
                      effects=study.effects, seconds=time.perf_counter() - t0)


def _round_free(obj: Any) -> Any:
    """NumPy scalars to Python numbers (no rounding: metrics.json keeps every digit)."""
    if isinstance(obj, dict):
        return {k: _round_free(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_round_free(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj
