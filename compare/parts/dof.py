"""Part 3 — depth of field: blur radius against f-number, scene images, and the blur law.

What it does, in order:

1. The blur radius ``R(N)`` of an object at 4 m (lens f = 200 mm focused at 2 m) from the
   closed form :func:`paraxial.dof.coc_radius`, at every third stop f/1.4 … f/22 traced
   through the ABCD system (:func:`paraxial.dof.traced_coc_radius`), and *measured* two
   ways at a few f-numbers: the rms radius of a rendered point source
   (``R = √2·r_rms`` for a uniform disk) and a knife-edge fit
   (:func:`compare.blur.fit_edge_radius`).
2. The acceptable blur ``c`` (one sensor pixel, justified in the answers) and the f-numbers
   of a small and a large depth of field: wide open (f/1.4) and the smallest stop keeping the
   snow globe within ``c`` (:func:`paraxial.dof.f_number_for`); the turkey and snow globe
   rendered at both, shown upright with axes in metres, and how sharp each object is,
   measured from the images (split-half gradient energy).
3. The course's reference angle law against the aperture law (uniform over the aperture,
   as a real lens and Mitsuba): the scene side by side, and the blur of a point source
   compared by rms radius, energy inside ``R/2`` and central peak — against the closed forms
   for a uniform disk (``r_rms = R/√2``, 25 % inside ``R/2``, flat) and for the reference
   law's ``1/r`` profile (``r_rms = R/√3``, 50 % inside ``R/2``, peak ``R/(2r)``).
4. Answers to the part's questions, written from these numbers.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from compare.parts import Check, Figure, PartResult
from compare.registry import part
from paraxial.dof import (
    FULL_STOPS,
    THIRD_STOPS,
    coc_radius,
    dof_limits,
    f_number_for,
    traced_coc_radius,
)
from paraxial.render import RenderResult, render
from paraxial.scene import Scene
from paraxial.scenes import (
    DOF_FOCAL_LENGTH,
    DOF_FOCUS_DISTANCE,
    DOF_SENSOR_WIDTH,
    GLOBE_DISTANCE,
    TURKEY_DISTANCE,
    dof_scene,
    footprint,
    knife_edge,
    point_source,
)

KEY = "dof"
TITLE = part(KEY).title

F = DOF_FOCAL_LENGTH
S = DOF_FOCUS_DISTANCE
D_FAR = GLOBE_DISTANCE
#: Stops beyond f/22 offered to :func:`f_number_for` for the large depth of field.
EXTRA_STOPS: tuple[float, ...] = (32.0, 45.0, 64.0, 90.0)
WAVELENGTH = 550e-9
#: Independent renders each scene image is split into (for the noise-free sharpness).
SPLITS = 4
#: Z-score allowed between a Monte-Carlo measurement and the closed form.
Z_MAX = 4.0


@dataclass(frozen=True)
class Settings:
    """Ray counts and resolutions for one run.

    ``scene_rays`` is the total per scene image, rendered as :data:`SPLITS` independent
    renders (for the noise-free sharpness measure) whose sum is shown. The paraxial engine
    traces ~20 M rays/s here, so even the quick mode affords several million.
    """

    scene_rays: int
    scene_pixels: int
    texture_pixels: int
    psf_rays: int
    psf_pixels: int
    edge_rays: int
    edge_pixels: int
    measure_stops: tuple[float, ...]

    @classmethod
    def for_mode(cls, quick: bool) -> Settings:
        """The quick (report, tests) or full ray budgets."""
        if quick:
            return cls(scene_rays=4_000_000, scene_pixels=256, texture_pixels=384,
                       psf_rays=1_000_000, psf_pixels=96, edge_rays=1_000_000, edge_pixels=64,
                       measure_stops=(1.4, 4.0, 11.0, 22.0))
        return cls(scene_rays=16_000_000, scene_pixels=256, texture_pixels=512,
                   psf_rays=4_000_000, psf_pixels=128, edge_rays=4_000_000, edge_pixels=96,
                   measure_stops=FULL_STOPS)


# ------------------------------------------------------------------------------------------
# measurements on images (analysis, not rendering)
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpotStats:
    """Moments and profile of a rendered point spread, in metres on the sensor.

    Attributes
    ----------
    r_rms : float
        Root-mean-square radius about the centroid, corrected for pixel binning (``p²/6``)
        and for the source's own image (side ``s``: ``s²/6``).
    r_rms_err : float
        One-sigma Monte-Carlo error of ``r_rms`` from ``n_rays`` equal-weight rays.
    centroid : (float, float)
        Centroid (m) in the image's own frame.
    inside_half : float
        Fraction of the energy within ``R/2`` of the centroid (``R`` given).
    inside_half_err : float
        Binomial error of ``inside_half``.
    peak_to_mean : float
        Mean irradiance within ``R/8`` over the mean within ``R`` (1 for a flat disk).
    outside : float
        Fraction of the energy beyond ``1.1·R``.
    profile_r, profile : ndarray
        Radial profile: bin centres in units of ``R`` and irradiance over the disk mean
        (NaN for a bin that holds no pixel centre, e.g. beyond the image).
    """

    r_rms: float
    r_rms_err: float
    centroid: tuple[float, float]
    inside_half: float
    inside_half_err: float
    peak_to_mean: float
    outside: float
    profile_r: NDArray[np.float64]
    profile: NDArray[np.float64]


def spot_stats(image: NDArray, pixel_pitch: float, radius: float, n_rays: int, *,
               source_size: float = 0.0, centre: tuple[float, float] | None = None,
               n_bins: int = 25) -> SpotStats:
    """Measure a point-spread image against a nominal blur radius ``radius`` (m).

    Parameters
    ----------
    image : ndarray (n, n) or (n, n, 3)
        Linear pixel values (channels summed); the spot must lie well inside.
    pixel_pitch : float
        Pixel side (m).
    radius : float
        The nominal ``R`` used for ``inside_half``, ``peak_to_mean`` and the profile (m).
    n_rays : int
        Rays that landed (for the Monte-Carlo errors).
    source_size : float
        Side of the source's sharp image (m).
    centre : (float, float), optional
        Centre (m, in the image's frame: x right of the middle, y up) about which the radial
        quantities are taken; default the centroid. The rms radius is always about the
        centroid.
    n_bins : int
        Radial bins over ``[0, 1.25 R]``.
    """
    img = np.asarray(image, dtype=np.float64)
    if img.ndim == 3:
        img = img.sum(axis=2)
    n_y, n_x = img.shape
    p = float(pixel_pitch)
    xs = (np.arange(n_x) + 0.5) * p - n_x * p / 2
    ys = n_y * p / 2 - (np.arange(n_y) + 0.5) * p
    w = img / img.sum()
    cx = float((w.sum(axis=0) * xs).sum())
    cy = float((w.sum(axis=1) * ys).sum())
    dx2 = (xs - cx) ** 2
    dy2 = (ys - cy) ** 2
    r2 = dy2[:, None] + dx2[None, :]
    m2 = float((w * r2).sum())
    m4 = float((w * r2 * r2).sum())
    var = m2 - p * p / 6.0 - source_size**2 / 6.0
    r_rms = math.sqrt(max(var, 0.0))
    err_m2 = math.sqrt(max(m4 - m2 * m2, 0.0) / max(n_rays, 1))
    r_rms_err = err_m2 / (2.0 * r_rms) if r_rms > 0 else math.inf
    if centre is not None:
        r2 = (ys[:, None] - centre[1]) ** 2 + (xs[None, :] - centre[0]) ** 2
    r = np.sqrt(r2)
    inside = float(w[r < radius / 2].sum())
    inside_err = math.sqrt(inside * (1 - inside) / max(n_rays, 1))
    core = r < radius / 8
    disk = r < radius
    peak = float(w[core].sum() / max(core.sum(), 1))
    mean = float(w[disk].sum() / max(disk.sum(), 1))
    outside = float(w[r > 1.1 * radius].sum())
    edges = np.linspace(0.0, 1.25, n_bins + 1) * radius
    idx = np.digitize(r.ravel(), edges) - 1
    ok = (idx >= 0) & (idx < n_bins)
    e_bin = np.bincount(idx[ok], weights=w.ravel()[ok], minlength=n_bins)
    n_pix = np.bincount(idx[ok], minlength=n_bins)
    disk_mean = 1.0 / (math.pi * radius**2)  # energy fraction per m² of a flat disk
    prof = np.where(n_pix > 0, e_bin / np.maximum(n_pix, 1) / (p * p) / disk_mean, np.nan)
    centres = 0.5 * (edges[1:] + edges[:-1]) / radius
    return SpotStats(r_rms, r_rms_err, (cx, cy), inside, inside_err,
                     peak / mean if mean > 0 else math.nan, outside, centres, prof)


def pixelized_inside_fraction(law: str, radius: float, pixel_pitch: float,
                              n_pixels: int) -> float:
    """Model share of the blur's energy in the pixels whose centres lie within ``radius/2``.

    The blur is centred on a pixel corner (the axis of a sensor with an even pixel count).
    ``"aperture"``: a uniform disk of radius R, so each such pixel (wholly inside R) holds
    ``p²/(πR²)``. ``"reference"``: the density ``1/(2πR·r)``; its integral over a pixel is
    exact through the antiderivative ``x·asinh(y/x) + y·asinh(x/y)`` of ``1/r``.
    """
    if n_pixels % 2:
        raise ValueError(f"n_pixels must be even (blur centred on a pixel corner), got {n_pixels}")
    p = float(pixel_pitch)
    half_n = n_pixels // 2
    k = np.arange(half_n)                       # first quadrant: pixel [k p, (k+1) p]
    cx = (k + 0.5) * p
    sel = np.hypot(cx[:, None], cx[None, :]) < radius / 2
    if law == "aperture":
        return float(4 * sel.sum() * p * p / (math.pi * radius**2))
    if law != "reference":
        raise ValueError(f"law must be 'aperture' or 'reference', got {law!r}")

    def prim(x: NDArray, y: NDArray) -> NDArray:
        # x·asinh(y/x) → 0 as x → 0: the guarded division never divides by zero
        a = np.where(x > 0, x * np.arcsinh(y / np.where(x > 0, x, 1.0)), 0.0)
        b = np.where(y > 0, y * np.arcsinh(x / np.where(y > 0, y, 1.0)), 0.0)
        return a + b

    e = k * p
    x0, y0 = e[:, None], e[None, :]
    x1, y1 = x0 + p, y0 + p
    integral = prim(x1, y1) - prim(x0, y1) - prim(x1, y0) + prim(x0, y0)
    return float(4 * integral[sel].sum() / (2 * math.pi * radius))


def split_sharpness(images: list[NDArray], box: tuple[slice, slice]) -> tuple[float, float]:
    """Gradient energy of the signal in ``box`` from ``K >= 2`` independent renders.

    For each pair ``(i, j)`` of renders, ``⟨∇a_i·∇a_j⟩ / (⟨a_i⟩⟨a_j⟩)`` over the box
    (forward differences, channels summed): the Monte-Carlo noise of independent renders is
    uncorrelated, so it cancels in the cross product on average, leaving the squared
    gradient of the noise-free image normalised by its brightness (1/pixel²). A blurred
    image scores lower than a sharp one, a featureless one ≈ 0 (it can come out slightly
    negative). The estimate is the mean over pairs; its standard error is the jackknife
    over renders (leave one render out), so it measures the noise only.

    Returns
    -------
    (value, standard_error)
    """
    grey = []
    for im in images:
        g = np.asarray(im, dtype=np.float64)
        grey.append((g.sum(axis=2) if g.ndim == 3 else g)[box])
    k = len(grey)
    if k < 2:
        raise ValueError(f"images must hold at least two independent renders, got {k}")
    gx = [np.diff(g, axis=1)[:-1] for g in grey]
    gy = [np.diff(g, axis=0)[:, :-1] for g in grey]
    means = [g.mean() for g in grey]
    pair = np.full((k, k), np.nan)
    for i in range(k):
        for j in range(i + 1, k):
            norm = means[i] * means[j]
            val = float((gx[i] * gx[j] + gy[i] * gy[j]).mean() / norm) if norm > 0 else np.nan
            pair[i, j] = pair[j, i] = val
    iu = np.triu_indices(k, 1)
    est = float(np.mean(pair[iu]))
    if k < 3:
        return est, math.nan
    loo = []
    for i in range(k):
        keep = [j for j in range(k) if j != i]
        sub = pair[np.ix_(keep, keep)]
        loo.append(float(np.mean(sub[np.triu_indices(k - 1, 1)])))
    loo_a = np.asarray(loo)
    se = float(math.sqrt((k - 1) / k * np.sum((loo_a - loo_a.mean()) ** 2)))
    return est, se


def _box(extent: tuple[float, float, float, float], n: int,
         x0: float, x1: float, y0: float, y1: float) -> tuple[slice, slice]:
    """Pixel slices (rows, cols) of an upright image covering the sensor box [x0,x1]×[y0,y1]."""
    ex0, ex1, _, ey1 = extent
    p = (ex1 - ex0) / n
    j0 = int(np.clip(np.ceil((x0 - ex0) / p), 0, n))
    j1 = int(np.clip(np.floor((x1 - ex0) / p), 0, n))
    i0 = int(np.clip(np.ceil((ey1 - y1) / p), 0, n))
    i1 = int(np.clip(np.floor((ey1 - y0) / p), 0, n))
    return slice(i0, i1), slice(j0, j1)


# ------------------------------------------------------------------------------------------
# the runner
# ------------------------------------------------------------------------------------------
def _render(scene: Scene, n_rays: int, rng: np.random.Generator, *, law: str = "aperture",
            progress: bool = False) -> RenderResult:
    """:func:`paraxial.render.render` with this part's defaults."""
    return render(scene, n_rays, rng=rng, law=law, progress=progress)


def _effects_record(result: RenderResult, label: str) -> dict[str, Any]:
    """The effect plan a render honoured, labelled for the part's effect record."""
    return {"render": label, "law": result.law, "plan": result.effects.to_dict()}


def run(out_dir: Path, *, quick: bool, seed: int, progress: bool) -> PartResult:
    """Run Part 3 into ``out_dir`` (see the module notes); returns the :class:`PartResult`."""
    from paraxial.plotting.dof import (
        ImagePanel,
        ProfileCurve,
        plot_blur_profiles,
        plot_coc_vs_f_number,
        plot_image_panels,
    )

    t_start = time.perf_counter()
    out_dir = Path(out_dir)
    cfg = Settings.for_mode(quick)
    seeds = np.random.SeedSequence(seed).spawn(64)
    next_seed = iter(seeds)

    def rng() -> np.random.Generator:
        return np.random.default_rng(next(next_seed))

    res = PartResult(key=KEY, title=TITLE)
    checks = res.checks
    metrics = res.metrics
    answers = res.answers

    # --- 1. R(N): closed form and traced -------------------------------------------------
    stops = np.array(THIRD_STOPS)
    r_cf = np.asarray(coc_radius(F, stops, S, D_FAR), dtype=np.float64)
    r_tr = np.array([traced_coc_radius(F, float(n), S, D_FAR) for n in stops])
    rel = float(np.max(np.abs(r_tr - r_cf) / r_cf))
    checks.append(Check("traced_vs_closed_form",
                        "marginal rays traced by ABCD matrices vs R = a·z2·|1/s − 1/d| at d = 4 m,"
                        " every third stop f/1.4–f/22 (max relative difference)",
                        rel, "<= 1e-12 (relative)", rel <= 1e-12))
    k_const = r_cf * stops  # R·N, constant if R ∝ 1/N
    slope = float(np.polyfit(np.log(stops), np.log(r_tr), 1)[0])
    checks.append(Check("R_scales_as_1_over_N",
                        "log–log slope of the traced R against N", slope,
                        "-1 ± 1e-9", abs(slope + 1.0) <= 1e-9))
    r_focus = float(coc_radius(F, 2.8, S, TURKEY_DISTANCE))
    checks.append(Check("R_zero_at_focus", "closed-form R of the turkey (d = s = 2 m)",
                        r_focus, "== 0 exactly", r_focus == 0.0, "m"))
    z2 = dof_scene(2.0, n_pixels=16, texture_pixels=16).sensor_distance  # f, s fixed: any N
    k_expected = (F / 2.0) * z2 * abs(1 / S - 1 / D_FAR)
    metrics["R_times_N_m"] = float(k_const.mean())
    metrics["R_times_N_expected_m"] = k_expected
    metrics["sensor_distance_m"] = z2
    metrics["stops"] = stops.tolist()
    metrics["R_closed_form_m"] = r_cf.tolist()
    metrics["R_traced_m"] = r_tr.tolist()
    metrics["R_at_f22_m"] = float(coc_radius(F, 22.0, S, D_FAR))
    metrics["R_at_f1.4_m"] = float(coc_radius(F, 1.4, S, D_FAR))

    # --- 1b. R(N) measured: point source (rms) and knife edge (fit) -----------------------
    from compare.blur import fit_edge_radius

    meas_n, meas_r, meas_err, meas_z = [], [], [], []
    edge_n, edge_r, edge_err, edge_z = [], [], [], []
    for n in cfg.measure_stops:
        r_n = float(coc_radius(F, n, S, D_FAR))
        # point: the sensor window is 3R wide so the disk fills 2/3 of it
        sc = point_source(D_FAR, f_number=n, sensor_width=3.0 * r_n, n_pixels=cfg.psf_pixels)
        out = _render(sc, cfg.psf_rays, rng())
        size = sc.objects[0].width * sc.sensor_distance / D_FAR
        st = spot_stats(out.image, sc.sensor.pixel_pitch, r_n, out.n_on_sensor,
                        source_size=size)
        r_m = math.sqrt(2.0) * st.r_rms
        e_m = math.sqrt(2.0) * st.r_rms_err
        meas_n.append(n)
        meas_r.append(r_m)
        meas_err.append(e_m)
        meas_z.append((r_m - r_n) / e_m)
        # knife edge: a window 12 R wide (R = 4 px at 48 px, more at higher resolutions)
        ke = knife_edge(D_FAR, f_number=n, sensor_width=12.0 * r_n, n_pixels=cfg.edge_pixels)
        ko = _render(ke, cfg.edge_rays, rng())
        fit = fit_edge_radius(ko, law="uniform")
        edge_n.append(n)
        edge_r.append(fit.radius)
        edge_err.append(fit.uncertainty)
        edge_z.append((fit.radius - r_n) / fit.uncertainty if fit.uncertainty > 0 else math.inf)
    res.effects.append(_effects_record(out, "point source at 4 m (blur measurement)"))
    res.effects.append(_effects_record(ko, "knife edge at 4 m (blur measurement)"))
    zmax = float(np.max(np.abs(meas_z)))
    checks.append(Check("measured_point_R_vs_closed_form",
                        f"√2·rms radius of a rendered point source at 4 m ({cfg.psf_rays:,} rays,"
                        f" aperture law) vs closed-form R at f/"
                        + ", f/".join(f"{n:g}" for n in meas_n) + ": max |z| (MC σ)",
                        zmax, f"<= {Z_MAX:g}", zmax <= Z_MAX))
    ezmax = float(np.max(np.abs(edge_z)))
    checks.append(Check("measured_edge_R_vs_closed_form",
                        f"knife-edge fit (compare.blur, uniform disk) of a rendered edge at 4 m "
                        f"({cfg.edge_rays:,} rays) vs closed-form R: max |z| (fit σ)",
                        ezmax, f"<= {Z_MAX:g}", ezmax <= Z_MAX))
    rel_meas = float(np.max(np.abs(np.array(meas_r) / coc_radius(F, np.array(meas_n), S, D_FAR)
                                   - 1)))
    rel_edge = float(np.max(np.abs(np.array(edge_r) / coc_radius(F, np.array(edge_n), S, D_FAR)
                                   - 1)))
    metrics["measured_point"] = {"f_number": meas_n, "R_m": meas_r, "sigma_m": meas_err,
                                 "z": meas_z, "max_rel_error": rel_meas}
    metrics["measured_edge"] = {"f_number": edge_n, "R_m": edge_r, "sigma_m": edge_err,
                                "z": edge_z, "max_rel_error": rel_edge}

    # --- 2. c, the two f-numbers, DoF limits ---------------------------------------------
    n_px = cfg.scene_pixels
    pitch = DOF_SENSOR_WIDTH / n_px
    c = pitch
    all_stops = tuple(FULL_STOPS) + EXTRA_STOPS
    choice = f_number_for(F, S, [TURKEY_DISTANCE, D_FAR], c, stops=all_stops)
    in_range = f_number_for(F, S, [TURKEY_DISTANCE, D_FAR], c)
    n_small = float(min(THIRD_STOPS))
    n_large = float(choice.stop if choice.stop is not None else max(all_stops))
    lim_small = dof_limits(F, n_small, S, c)
    lim_large = dof_limits(F, n_large, S, c)
    k_n1 = float(coc_radius(F, 1.0, S, D_FAR))
    # diffraction: Airy radius 1.22·λ·N_w with the working f-number N_w = z2/(2a) = N·z2/f
    # (the sensor is z2, not f, behind the lens); it equals the geometric blur K/N at
    # N = √(K·f / (1.22·λ·z2))
    airy_per_n = 1.22 * WAVELENGTH * z2 / F
    n_diff = math.sqrt(k_n1 / airy_per_n)
    best_blur = k_n1 / n_diff
    metrics["c_m"] = c
    metrics["c_px"] = 1.0
    metrics["pixel_pitch_m"] = pitch
    metrics["f_number_small_dof"] = n_small
    metrics["f_number_large_dof"] = n_large
    metrics["f_number_exact_for_c"] = choice.exact
    metrics["stop_within_f22"] = in_range.stop
    metrics["dof_small"] = {"near_m": lim_small.near, "far_m": lim_small.far,
                            "hyperfocal_m": lim_small.hyperfocal}
    metrics["dof_large"] = {"near_m": lim_large.near, "far_m": lim_large.far,
                            "hyperfocal_m": lim_large.hyperfocal}
    metrics["airy_radius_at_large_m"] = airy_per_n * n_large
    metrics["f_number_diffraction_balance"] = n_diff
    r_globe_small = float(coc_radius(F, n_small, S, D_FAR))
    r_globe_large = float(coc_radius(F, n_large, S, D_FAR))
    checks.append(Check("large_dof_globe_within_c",
                        f"closed-form R of the snow globe at the chosen f/{n_large:g} over c "
                        f"(one pixel, {c * 1e6:.1f} µm)", r_globe_large / c, "<= 1",
                        r_globe_large <= c * (1 + 1e-12)))
    prev = [s for s in all_stops if s < n_large]
    if prev:
        r_prev = float(coc_radius(F, max(prev), S, D_FAR))
        checks.append(Check("large_dof_is_smallest_stop",
                            f"R of the globe at the next wider stop f/{max(prev):g} over c "
                            "(must exceed 1: no wider stop would do)", r_prev / c, "> 1",
                            r_prev > c))
    # the far DoF limit at the chosen stop reaches the globe
    checks.append(Check("large_dof_far_limit_beyond_globe",
                        f"far depth-of-field limit at f/{n_large:g} (c = 1 px) minus 4 m",
                        float(lim_large.far) - D_FAR, ">= 0", float(lim_large.far) >= D_FAR,
                        "m"))

    # --- 2b. the scene at both f-numbers (independent split renders each) ----------------
    # and at f/22, the end of the study's f-number range, which the large depth of field
    # lies beyond: the reader sees how far the study's own stops get
    n_end = float(max(THIRD_STOPS))
    shots = [("small", n_small, "small depth of field")]
    if n_small < n_end < n_large:
        shots.append(("study_end", n_end, "largest stop of the study"))
    shots.append(("large", n_large, "large depth of field"))
    panels, sharp = [], {}
    scene_results = {}
    for label, n, what in shots:
        sc = dof_scene(n, n_pixels=n_px, texture_pixels=cfg.texture_pixels)
        parts = [_render(sc, cfg.scene_rays // SPLITS, rng(), progress=progress)
                 for _ in range(SPLITS)]
        ups = [np.asarray(r.upright, dtype=np.float64) for r in parts]
        up = np.sum(ups, axis=0)
        up_ext = _upright_extent(parts[0].extent)
        scene_results[label] = (sc, parts[0], up, up_ext)
        res.effects.append(_effects_record(parts[0], f"dof scene f/{n:g}"))
        boxes = _scene_boxes(sc, up_ext, n_px, r_globe_small)
        sharp[label] = {name: split_sharpness(ups, bx) for name, bx in boxes.items()}
        r_t = float(coc_radius(F, n, S, TURKEY_DISTANCE))
        r_g = float(coc_radius(F, n, S, D_FAR))
        panels.append(ImagePanel(
            up, up_ext,
            f"f/{n:g} ({what})\nturkey R = {r_t / pitch:.2g} px, "
            f"globe R = {r_g / pitch:.3g} px"))
    has_end = "study_end" in sharp
    ratio_end = (_ratio(sharp["study_end"]["snow globe"], sharp["large"]["snow globe"])
                 if has_end else None)
    r_globe_end = float(coc_radius(F, n_end, S, D_FAR))
    fig_scene = "dof_scene_small_large.png"
    plot_image_panels(out_dir / fig_scene, panels,
                      suptitle=f"f = 200 mm focused at 2 m, 25 mm sensor, {n_px}² px, "
                               f"{cfg.scene_rays:,} rays each\n(upright; each image scaled to "
                               "its own 99.5th percentile for display)")
    res.figures.append(Figure(fig_scene, (
        f"The turkey (2 m, in focus) and the snow globe (4 m) at f/{n_small:g} (small depth of "
        f"field: globe blur R = {r_globe_small * 1e3:.2f} mm = {r_globe_small / pitch:.0f} px)"
        + (f"; at f/{n_end:g}, the largest stop of the study's range (R = "
           f"{r_globe_end * 1e6:.0f} µm = {r_globe_end / pitch:.1f} px > c: the globe keeps "
           f"{ratio_end[0]:.2f} ± {ratio_end[1]:.2f} of its sharp gradient energy)"
           if has_end else "")
        + f" and at f/{n_large:g} (large depth of field: R = {r_globe_large * 1e6:.0f} µm = "
        f"{r_globe_large / pitch:.2f} px ≤ c = 1 px). Upright view, axes in metres on the "
        f"sensor; the f/{n_large:g} image is {(n_large / n_small) ** 2:.0f}× darker "
        "physically (display-scaled here).")))
    ratio_turkey = _ratio(sharp["small"]["turkey"], sharp["large"]["turkey"])
    ratio_globe = _ratio(sharp["small"]["snow globe"], sharp["large"]["snow globe"])
    metrics["sharpness"] = {k: {n: {"value": x[0], "se": x[1]} for n, x in d.items()}
                            for k, d in sharp.items()}
    metrics["sharpness_ratio_small_over_large"] = {
        "turkey": {"value": ratio_turkey[0], "se": ratio_turkey[1]},
        "snow globe": {"value": ratio_globe[0], "se": ratio_globe[1]}}
    if has_end:
        metrics["globe_sharpness_ratio_study_end_over_large"] = {
            "f_number": n_end, "R_px": r_globe_end / pitch, "value": ratio_end[0],
            "se": ratio_end[1]}
        # at f/22 the globe is blurred by R = 2.6 px: sharper than wide open, not yet sharp
        lo, hi = ratio_globe[0] + Z_MAX * ratio_globe[1], 1.0 - Z_MAX * ratio_end[1]
        checks.append(Check("globe_partly_sharp_at_study_end",
                            f"snow-globe gradient energy at f/{n_end:g} (R = "
                            f"{r_globe_end / pitch:.2f} px) over f/{n_large:g}: between the "
                            f"f/{n_small:g} value and 1 (4σ)", ratio_end[0],
                            f"({lo:.3f}, {hi:.3f})", lo < ratio_end[0] < hi))
        end_verdict = ("sharper than wide open, not yet sharp" if lo < ratio_end[0] < hi else
                       "no sharper than wide open" if ratio_end[0] <= lo else
                       f"as sharp as at f/{n_large:g}")
    else:
        end_verdict = ""
    tol_t = Z_MAX * ratio_turkey[1] + 0.05
    checks.append(Check("turkey_equally_sharp",
                        f"turkey gradient energy (split renders) at f/{n_small:g} over "
                        f"f/{n_large:g}: in focus at both, so 1", ratio_turkey[0],
                        f"1 ± {tol_t:.3f} (4σ + 0.05)",
                        abs(ratio_turkey[0] - 1.0) <= tol_t))
    checks.append(Check("globe_blurred_wide_open",
                        f"snow-globe gradient energy at f/{n_small:g} over f/{n_large:g}",
                        ratio_globe[0], "< 0.2", ratio_globe[0] < 0.2))
    # orientation: upright, the globe must sit where its footprint says (upper left), not in
    # the left–right mirror of that box (upper right, where the picture is dark); the up–down
    # mirror holds the turkey, so the turkey's own box is compared with its 180° turn instead
    sc_l, _, up_l, ext_l = scene_results["large"]
    fg = footprint(sc_l, sc_l.objects[1])
    ft = footprint(sc_l, sc_l.objects[0])
    y_lo = max(fg.y_min, ft.y_max)
    own = up_l[_box(ext_l, n_px, fg.x_min, fg.x_max, y_lo, fg.y_max)].mean()
    mirror = up_l[_box(ext_l, n_px, -fg.x_max, -fg.x_min, y_lo, fg.y_max)].mean()
    share = float(own / (own + mirror)) if own + mirror > 0 else 0.0
    metrics["orientation_globe_share"] = share
    checks.append(Check("upright_orientation",
                        f"upright f/{n_large:g} image: brightness share of the globe's predicted "
                        "box (upper left) against it plus its left–right mirror box (upper "
                        "right, empty in the picture)", share, "> 0.95", share > 0.95))

    # --- 3. reference law vs aperture law -------------------------------------------------
    n_law = n_small
    sc_small, ap_a, up_ap, ext_small = scene_results["small"]
    ref_parts = [_render(sc_small, cfg.scene_rays // SPLITS, rng(), law="reference",
                         progress=progress) for _ in range(SPLITS)]
    ref_a = ref_parts[0]
    res.effects.append(_effects_record(ref_a, f"dof scene f/{n_law:g}, reference law"))
    ref_ups = [np.asarray(r.upright, dtype=np.float64) for r in ref_parts]
    up_ref = np.sum(ref_ups, axis=0)
    boxes = _scene_boxes(sc_small, ext_small, n_px, r_globe_small)
    sharp_ref = {name: split_sharpness(ref_ups, bx) for name, bx in boxes.items()}
    globe_rel = {"aperture": ratio_globe,
                 "reference": _ratio(sharp_ref["snow globe"], sharp["large"]["snow globe"])}
    # brightness (physical units) of each region under the two laws
    bright = {name: float(up_ref[bx].mean() / up_ap[bx].mean()) for name, bx in boxes.items()}
    metrics["reference_law_scene"] = {
        "globe_sharpness_rel_to_sharp": {k: {"value": x[0], "se": x[1]}
                                         for k, x in globe_rel.items()},
        "brightness_reference_over_aperture": bright,
        "rays_on_sensor_per_render": {"aperture": int(ap_a.n_on_sensor),
                                      "reference": int(ref_a.n_on_sensor)},
    }

    r_law = float(coc_radius(F, n_law, S, D_FAR))
    psf_sc = point_source(D_FAR, f_number=n_law, sensor_width=3.0 * r_law,
                          n_pixels=cfg.psf_pixels)
    size = psf_sc.objects[0].width * psf_sc.sensor_distance / D_FAR
    laws = {}
    psf_panels = []
    # the uniform cone law (a covering cone about +z filled by area) is measured too: it
    # should give the same uniform disk as the aperture law; only two laws are drawn
    for law in ("aperture", "uniform", "reference"):
        o = _render(psf_sc, cfg.psf_rays, rng(), law=law)
        st = spot_stats(o.image, psf_sc.sensor.pixel_pitch, r_law, o.n_on_sensor,
                        source_size=size, centre=(0.0, 0.0))
        laws[law] = st
        if law == "uniform":
            continue
        psf_panels.append(ImagePanel(np.asarray(o.upright), _upright_extent(o.extent),
                                     f"point at 4 m, f/{n_law:g}, {law} law", 99.9,
                                     scale=1e3, unit="mm"))
    # the same point moved to the snow globe's centre (off axis): the reference law's cone
    # is centred on +z, so the aperture sees a lopsided part of its 1/θ density
    globe = sc_small.objects[1]
    k_img = psf_sc.sensor_distance / D_FAR
    chief = (-k_img * globe.offset[0], -k_img * globe.offset[1])  # as it falls
    half_w = max(abs(chief[0]), abs(chief[1])) + 1.3 * r_law
    n_off = 2 * math.ceil(half_w / (r_law / 30.0))
    off_sc = point_source(D_FAR, f_number=n_law, sensor_width=2 * half_w, n_pixels=n_off,
                          offset=globe.offset)
    off = {}
    for law in ("aperture", "reference"):
        o = _render(off_sc, cfg.psf_rays, rng(), law=law)
        st = spot_stats(o.image, off_sc.sensor.pixel_pitch, r_law, o.n_on_sensor,
                        source_size=size, centre=chief)
        shift = math.hypot(st.centroid[0] - chief[0], st.centroid[1] - chief[1])
        off[law] = {"stats": st, "shift": shift, "on_sensor": o.n_on_sensor,
                    "n_rays": o.n_rays}
        if law == "reference":
            crop, crop_ext = _crop(np.asarray(o.upright), _upright_extent(o.extent),
                                   (-chief[0], -chief[1]), 1.25 * r_law)
            dist_cm = math.hypot(*globe.offset) * 100
            psf_panels.append(ImagePanel(
                crop, crop_ext, f"reference law, point off axis\n(globe centre, {dist_cm:.1f} "
                "cm from the axis)", 99.9, scale=1e3, unit="mm"))
    model_shift = _reference_centroid_shift(globe.offset, sc_small.lens.aperture_radius, r_law)
    off_ref = off["reference"]
    metrics["off_axis_point"] = {
        "offset_m": list(globe.offset), "chief_ray_point_m": list(chief),
        "centroid_shift_over_R": {"aperture": off["aperture"]["shift"] / r_law,
                                  "reference": off_ref["shift"] / r_law,
                                  "reference_model": model_shift / r_law},
        "transmitted_fraction_reference": off_ref["on_sensor"] / off_ref["n_rays"],
        "density_ratio_across_aperture_reference": (
            (math.hypot(*globe.offset) + sc_small.lens.aperture_radius)
            / (math.hypot(*globe.offset) - sc_small.lens.aperture_radius)),
    }
    checks.append(Check("aperture_law_off_axis_centred",
                        "off-axis point (globe centre), aperture law: blur centroid − chief-ray "
                        "point, over R", off["aperture"]["shift"] / r_law, "<= 0.01",
                        off["aperture"]["shift"] / r_law <= 0.01))
    rel_shift = off_ref["shift"] / model_shift - 1
    checks.append(Check("reference_law_off_axis_shift",
                        "off-axis point, reference law: centroid shift toward the axis vs the "
                        "1/θ model (relative)", rel_shift, "|…| <= 0.05", abs(rel_shift) <= 0.05))

    ua, uu, ur = laws["aperture"], laws["uniform"], laws["reference"]
    law_rows = {
        law: {"r_rms_over_R": st.r_rms / r_law, "r_rms_over_R_model": 1 / math.sqrt(2),
              "inside_half": st.inside_half, "inside_half_model": 0.25,
              "peak_to_mean": st.peak_to_mean, "peak_to_mean_model": 1.0,
              "outside_1.1R": st.outside}
        for law, st in (("aperture", ua), ("uniform", uu))}
    law_rows |= {
        "reference": {"r_rms_over_R": ur.r_rms / r_law, "r_rms_over_R_model": 1 / math.sqrt(3),
                      "inside_half": ur.inside_half, "inside_half_model": 0.5,
                      "peak_to_mean": ur.peak_to_mean, "peak_to_mean_model": 8.0,
                      "outside_1.1R": ur.outside},
    }
    metrics["blur_law_comparison"] = {"f_number": n_law, "R_m": r_law, **law_rows}
    half_pix = {law: pixelized_inside_fraction(law, r_law, psf_sc.sensor.pixel_pitch,
                                               psf_sc.sensor.n_pixels)
                for law in ("aperture", "reference")}
    metrics["blur_law_comparison"]["inside_half_pixelized_model"] = half_pix
    for law, st, rms_model, half_model in (
            ("aperture", ua, 1 / math.sqrt(2), half_pix["aperture"]),
            ("uniform", uu, 1 / math.sqrt(2), half_pix["aperture"]),
            ("reference", ur, 1 / math.sqrt(3), half_pix["reference"])):
        z = (st.r_rms - rms_model * r_law) / st.r_rms_err
        checks.append(Check(f"{law}_law_rms_radius",
                            f"point-spread rms radius, {law} law, vs "
                            f"{'R/√3 (1/r)' if law == 'reference' else 'R/√2 (uniform disk)'}:"
                            " z-score (MC σ)", float(z), f"|z| <= {Z_MAX:g}",
                            abs(z) <= Z_MAX))
        # the model counts exactly the pixels whose centres lie within R/2 (as the measurement
        # does), so only the binomial Monte-Carlo error remains
        tol = Z_MAX * st.inside_half_err
        checks.append(Check(f"{law}_law_energy_inside_half_R",
                            f"energy fraction in the pixels within R/2, {law} law, vs the same "
                            f"pixels' share of the model ({half_model:.4f}; continuum "
                            f"{'0.5' if law == 'reference' else '0.25'})",
                            st.inside_half, f"{half_model:.4f} ± {tol:.4f} (4σ)",
                            abs(st.inside_half - half_model) <= tol))
    outside = max(ua.outside, uu.outside, ur.outside)
    checks.append(Check("blur_confined_to_R",
                        "energy beyond 1.1 R in the point spread (all three laws, max)",
                        outside, "<= 1e-3", outside <= 1e-3))
    rr = np.linspace(0.02, 1.0, 200)
    # model curves drop to (near) zero at r = R; the axis floor hides the drop's foot
    curves = [ProfileCurve("aperture (uniform)", ua.profile_r, ua.profile,
                           np.r_[rr, 1.0, 1.25], np.r_[np.ones_like(rr), 1e-6, 1e-6]),
              ProfileCurve("reference asin law", ur.profile_r, ur.profile,
                           np.r_[rr, 1.0, 1.25], np.r_[1 / (2 * rr), 1e-6, 1e-6])]
    table = [["", "r_rms/R", "in R/2", "peak/mean"],
             ["aperture", f"{ua.r_rms / r_law:.4f}", f"{ua.inside_half:.4f}",
              f"{ua.peak_to_mean:.2f}"],
             ["  model", f"{1 / math.sqrt(2):.4f}", "0.2500", "1.00"],
             ["reference", f"{ur.r_rms / r_law:.4f}", f"{ur.inside_half:.4f}",
              f"{ur.peak_to_mean:.2f}"],
             ["  model", f"{1 / math.sqrt(3):.4f}", "0.5000", "8.00"]]
    fig_psf = "dof_blur_profiles.png"
    plot_blur_profiles(out_dir / fig_psf, psf_panels, curves, table=table,
                       suptitle=f"Blur of a point at 4 m, f/{n_law:g} (R = {r_law * 1e3:.3f} mm),"
                                f" {cfg.psf_rays:,} rays per law")
    res.figures.append(Figure(fig_psf, (
        "Point spread of each angle law with its radial profile (irradiance over the disk "
        "mean; log scale). The aperture law fills the disk uniformly; the course's reference "
        "law θ = asin(U·sin θmax) lands rays uniformly in radius, a 1/r profile peaked at the "
        "centre. Third panel: the reference law for the same point moved to the globe's centre "
        f"(off axis): its cone about +z meets the aperture lopsidedly, so the blur is brighter "
        f"toward the axis and its centroid shifts by "
        f"{metrics['off_axis_point']['centroid_shift_over_R']['reference']:.3f} R.")))
    fig_law = "dof_scene_reference_vs_aperture.png"
    plot_image_panels(out_dir / fig_law, [
        ImagePanel(up_ap, ext_small, f"f/{n_law:g}, aperture law (uniform disk)"),
        ImagePanel(up_ref, ext_small, f"f/{n_law:g}, reference angle law")],
        suptitle=f"Same scene, {cfg.scene_rays:,} rays each, two angle laws\n(upright; one "
                 "display scale for both, in the same physical units)", shared_scale=True)
    g_ap, g_ref = globe_rel["aperture"], globe_rel["reference"]
    sig = 2 * math.hypot(g_ref[1], g_ap[1])
    if max(g_ref[0], g_ap[0]) < 0.1:
        more = (f"hardly any of its fine detail under either law at R = "
                f"{r_globe_small / pitch:.0f} px")
    elif g_ref[0] > g_ap[0] + sig:
        more = "more fine detail under the reference law"
    elif g_ref[0] < g_ap[0] - sig:
        more = "less fine detail under the reference law"
    else:
        more = "about as much fine detail under either law"
    res.figures.append(Figure(fig_law, (
        f"The f/{n_law:g} scene with the aperture law (left) and the course's reference law "
        f"(right), each with its default cone (just covering the aperture from every point). "
        f"The defocused globe keeps {more} (gradient energy relative to the sharp "
        f"f/{n_large:g} globe, reference vs aperture law: {g_ref[0]:.3f} ± {g_ref[1]:.3f} vs "
        f"{g_ap[0]:.3f} ± {g_ap[1]:.3f}). Its cones are centred on +z, not on the aperture, so "
        f"off-axis points lose light: brightness reference/aperture {bright['turkey']:.2f} on "
        f"the turkey and {bright['snow globe']:.2f} on the globe (physical units).")))

    # --- 1c. the R(N) figure -----------------------------------------------------------
    n_curve = np.geomspace(1.4, 22.0, 200)
    n_extra = np.geomspace(22.0, max(n_large, 22.0), 50)
    fig_r = "dof_R_vs_f_number.png"
    plot_coc_vs_f_number(
        out_dir / fig_r, n_curve=n_curve, r_curve=coc_radius(F, n_curve, S, D_FAR),
        n_traced=stops, r_traced=r_tr, n_measured=meas_n, r_measured=meas_r,
        r_measured_err=meas_err, r_measured_ref=coc_radius(F, np.array(meas_n), S, D_FAR),
        measured_label=f"rendered point, √2·r_rms ({cfg.psf_rays:,} rays)",
        n_measured2=edge_n, r_measured2=edge_r, r_measured2_err=edge_err,
        r_measured2_ref=coc_radius(F, np.array(edge_n), S, D_FAR),
        measured2_label=f"rendered knife edge, fit ({cfg.edge_rays:,} rays)",
        c=c, c_label=f"c = 1 pixel ({c * 1e6:.1f} µm at {n_px} px)", distance=D_FAR,
        pixel_pitch=pitch, n_extra=n_extra, r_extra=coc_radius(F, n_extra, S, D_FAR),
        marks=[(n_large, r_globe_large, f"large DoF: f/{n_large:g}"),
               (n_small, r_globe_small, f"small DoF: f/{n_small:g}")])
    res.figures.append(Figure(fig_r, (
        "Blur radius of the snow globe (4 m) against f-number: closed form (line), ABCD-traced "
        f"marginal rays at every third stop (circles, max relative difference {rel:.1e}), and "
        "radii measured from rendered point sources and knife edges (error bars: 1σ; bottom: "
        "relative deviation from the closed form). Dashed: the curve continued to the stop "
        f"chosen for the large depth of field, f/{n_large:g}, where R first drops below c. "
        f"R·N = {k_const.mean() * 1e3:.4f} mm for every N.")))

    # --- 4. answers ------------------------------------------------------------------------
    answers.extend(_answers(
        k=float(k_const.mean()), z2=z2, r_cf=r_cf, stops=stops, rel=rel, slope=slope,
        meas=(meas_n, meas_r, meas_err), edge=(edge_n, edge_r, edge_err), c=c, n_px=n_px,
        choice=choice, in_range=in_range, n_small=n_small, n_large=n_large,
        lim_small=lim_small, lim_large=lim_large, n_diff=n_diff, best_blur=best_blur,
        airy_large=airy_per_n * n_large,
        sharp=sharp, ratio_turkey=ratio_turkey, ratio_globe=ratio_globe, ratio_end=ratio_end,
        n_end=n_end, end_verdict=end_verdict, laws=law_rows,
        diffraction=scene_results["large"][1].effects.effects["diffraction"],
        globe_rel=globe_rel, bright=bright, more=more, n_law=n_law, r_law=r_law,
        off_axis=metrics["off_axis_point"]))
    res.seconds = time.perf_counter() - t_start
    metrics["seconds"] = res.seconds
    metrics["quick"] = quick
    metrics["settings"] = cfg.__dict__
    return res


def _ratio(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    """``a/b`` of two (value, se) pairs, with the propagated standard error."""
    r = a[0] / b[0]
    return r, abs(r) * math.hypot(a[1] / a[0] if a[0] else math.inf, b[1] / b[0])


def _reference_centroid_shift(offset: tuple[float, float], a: float, radius: float,
                              n: int = 400) -> float:
    """Centroid shift (m on the sensor) of the reference law's blur for an off-axis point.

    Paraxially the law's ray density per unit solid angle is ∝ 1/θ about +z; a ray from the
    point ``p`` through the aperture point ``u`` makes ``θ ≈ |u − p|/d`` and lands at
    ``chief − (R/a)·u``, so the blur's centroid moves by ``(R/a)·|E_w[u]|`` with weights
    ``w = 1/|u − p|`` over the aperture disk (midpoint quadrature in polar coordinates).
    """
    r = (np.arange(n) + 0.5) / n * a
    t = (np.arange(n) + 0.5) / n * 2 * np.pi
    rr, tt = np.meshgrid(r, t, indexing="ij")
    ux, uy = rr * np.cos(tt), rr * np.sin(tt)
    w = rr / np.hypot(ux - offset[0], uy - offset[1])  # area element r·dr·dθ
    mx, my = float((w * ux).sum() / w.sum()), float((w * uy).sum() / w.sum())
    return radius / a * math.hypot(mx, my)


def _crop(img: NDArray, extent: tuple[float, float, float, float], centre: tuple[float, float],
          half: float) -> tuple[NDArray, tuple[float, float, float, float]]:
    """The part of an upright image within ``half`` (m) of ``centre``, and its extent."""
    n_y, n_x = img.shape[:2]
    x0, x1, y0, y1 = extent
    px, py = (x1 - x0) / n_x, (y1 - y0) / n_y
    j0 = max(int((centre[0] - half - x0) / px), 0)
    j1 = min(math.ceil((centre[0] + half - x0) / px), n_x)
    i0 = max(int((y1 - centre[1] - half) / py), 0)
    i1 = min(math.ceil((y1 - centre[1] + half) / py), n_y)
    return img[i0:i1, j0:j1], (x0 + j0 * px, x0 + j1 * px, y1 - i1 * py, y1 - i0 * py)


def _upright_extent(ext: tuple[float, float, float, float]
                    ) -> tuple[float, float, float, float]:
    """The sensor extent as it falls, turned by 180° (the upright view's extent)."""
    x0, x1, y0, y1 = (float(v) for v in ext)
    return (-x1, -x0, -y1, -y0)


def _scene_boxes(scene: Scene, up_ext: tuple[float, float, float, float], n_px: int,
                 blur: float) -> dict[str, tuple[slice, slice]]:
    """Regions of the upright DoF image that show only one object each.

    Turkey: its footprint below the globe's footprint grown by the largest globe blur
    ``blur`` (m) plus a pixel; globe: its footprint above the turkey's top (the turkey is in
    focus, so nothing of it spreads there).
    """
    turkey, globe = scene.objects
    ft, fg = footprint(scene, turkey), footprint(scene, globe)
    pad = blur + scene.sensor.pixel_pitch
    return {
        "turkey": _box(up_ext, n_px, ft.x_min, ft.x_max, ft.y_min, fg.y_min - pad),
        "snow globe": _box(up_ext, n_px, fg.x_min, fg.x_max, ft.y_max, fg.y_max),
    }


def _fmt_mm(x: float) -> str:
    return f"{x * 1e3:.4g} mm"


def _answers(**v: Any) -> list[tuple[str, str]]:
    k, z2, c, n_px = v["k"], v["z2"], v["c"], v["n_px"]
    pitch = DOF_SENSOR_WIDTH / n_px
    r_cf = v["r_cf"]
    meas_n, meas_r, _ = v["meas"]
    edge_n, edge_r, _ = v["edge"]
    worst_meas = max(abs(r / float(coc_radius(F, n, S, D_FAR)) - 1)
                     for n, r in zip(meas_n, meas_r, strict=True))
    worst_edge = max(abs(r / float(coc_radius(F, n, S, D_FAR)) - 1)
                     for n, r in zip(edge_n, edge_r, strict=True))
    choice, in_range = v["choice"], v["in_range"]
    n_small, n_large = v["n_small"], v["n_large"]
    ls, ll = v["lim_small"], v["lim_large"]
    laws = v["laws"]
    out: list[tuple[str, str]] = []
    out.append((
        "How does the blur radius R of the object at 4 m depend on the f-number, and why?",
        f"R = a·z2·|1/s − 1/d| with a = f/(2N): R·N = {_fmt_mm(k)} at every stop (f/1.4 gives "
        f"{_fmt_mm(r_cf[0])}, f/22 gives {_fmt_mm(r_cf[-1])}), a log–log slope of "
        f"{v['slope']:.12f}, i.e. R ∝ 1/N. The rays from the out-of-focus point converge to "
        f"their image at z2' = {F * D_FAR / (D_FAR - F) * 1e3:.2f} mm, in front of the sensor at "
        f"z2 = {z2 * 1e3:.2f} mm, and spread again by the cone the aperture admits; the cone's "
        "half-width is proportional to the aperture radius, so halving the diameter (doubling N)"
        f" halves the blur. Traced marginal rays agree with the closed form to {v['rel']:.1e} "
        f"(relative); rendered point sources reproduce it to {worst_meas * 100:.2f} % and "
        f"knife-edge fits to {worst_edge * 100:.2f} % at f/{meas_n[0]:g}–f/{meas_n[-1]:g}."))
    dof_small_text = (f"{ls.near:.4f} m to {ls.far:.4f} m" if math.isfinite(ls.far)
                      else f"{ls.near:.4f} m to infinity")
    dof_large_text = (f"{ll.near:.3f} m to {ll.far:.3f} m" if math.isfinite(ll.far)
                      else f"{ll.near:.3f} m to infinity")
    within = (f"f/{in_range.stop:g}" if in_range.stop is not None else
              f"none of the stops up to f/22 (f/22 leaves R = "
              f"{float(coc_radius(F, 22.0, S, D_FAR)) / c:.2f} px)")
    out.append((
        "What acceptable blur c is used, and why?",
        f"c = one sensor pixel, {c * 1e6:.1f} µm (25 mm / {n_px} px), as a radius (a disk two "
        f"pixels across). At R = c the blur's rms radius, R/√2 = {c / math.sqrt(2) / pitch:.2f}"
        f" px, is comparable to the {1 / math.sqrt(6):.2f} px rms spread the pixel grid itself "
        "gives a sharp point (a uniform pixel: p/√6), so an object within c looks about as "
        "sharp as the sensor can record it (the globe at the large depth of field shows it); "
        "a larger blur visibly spreads detail over neighbouring pixels. A tighter c is not "
        f"physical here: diffraction (Airy radius 1.22·λ·N_w, working f-number N_w = N·z2/f, "
        f"λ = 550 nm; not modelled by either engine) equals the "
        f"geometric blur of the globe at f/{v['n_diff']:.0f}, where both are "
        f"{v['best_blur'] * 1e6:.0f} µm = {v['best_blur'] / c:.2f} px, so no f-number gets the "
        f"globe much sharper than ~{v['best_blur'] / c:.1f} px."))
    out.append((
        "What does depth of field mean here, and which f-numbers give a small and a large one?",
        f"The depth of field is the range of distances imaged with R ≤ c. Wide open at "
        f"f/{n_small:g} it is {dof_small_text} (total {ls.far - ls.near:.4f} m) around the 2 m "
        f"focus: the turkey is sharp, the globe at 4 m is not (R = "
        f"{float(coc_radius(F, n_small, S, D_FAR)) / c:.1f} px). The smallest f-number keeping "
        f"the globe within c is N = {choice.exact:.2f} (exact), the stop f/{n_large:g}; its "
        f"depth of field is {dof_large_text}, which "
        f"{'contains' if ll.near <= TURKEY_DISTANCE and ll.far >= D_FAR else 'misses'} "
        f"the 2 m and 4 m objects. Within the "
        f"f/1.4–f/22 range that would be {within}. At f/{n_large:g} the Airy radius is "
        f"{v['airy_large'] * 1e6:.0f} µm = {v['airy_large'] / c:.2f} px, "
        f"{'below' if v['airy_large'] < c else 'above'} c (and "
        f"{'below' if not v['diffraction'].needed else 'above'} the effect plan's "
        f"{v['diffraction'].threshold:g} px threshold for modelling diffraction), and the image "
        f"is {(n_large / n_small) ** 2:.0f}× darker than at "
        f"f/{n_small:g} (irradiance ∝ 1/N²)."))
    sharp = v["sharp"]
    rt, rg = v["ratio_turkey"], v["ratio_globe"]

    def pm(x: tuple[float, float], digits: int = 3) -> str:
        return f"{x[0]:.{digits}f} ± {x[1]:.{digits}f}"

    out.append((
        "Which images are sharp at which f-number (measured)?",
        f"From the rendered images, with split-render gradient energy (a sharpness measure free of "
        f"Monte-Carlo noise bias; 1/px²): the turkey scores {pm(sharp['small']['turkey'], 4)} "
        f"at f/{n_small:g} and {pm(sharp['large']['turkey'], 4)} at f/{n_large:g}, ratio "
        f"{pm(rt, 2)} — equally sharp, as it is in focus (R = 0 at every N). The snow globe "
        f"scores {pm(sharp['small']['snow globe'], 4)} at f/{n_small:g} and "
        f"{pm(sharp['large']['snow globe'], 4)} at f/{n_large:g}, ratio {pm(rg, 3)}: its fine "
        f"detail is gone wide open (R = {float(coc_radius(F, n_small, S, D_FAR)) * 1e3:.2f} mm "
        f"= {float(coc_radius(F, n_small, S, D_FAR)) / c:.0f} px) and back at f/{n_large:g} "
        f"(R = {float(coc_radius(F, n_large, S, D_FAR)) * 1e6:.0f} µm = "
        f"{float(coc_radius(F, n_large, S, D_FAR)) / c:.2f} px). Between them the globe is "
        f"within c from f/{choice.exact:.1f} on; at f/{v['n_end']:g}, the end of the study's "
        f"range, its blur is still {float(coc_radius(F, v['n_end'], S, D_FAR)) / c:.1f} px"
        + (f" and it keeps {pm(v['ratio_end'], 2)} of its sharp gradient energy (the middle "
           f"panel): {v['end_verdict']}." if v["ratio_end"] is not None else ".")))
    a, u, r = laws["aperture"], laws["uniform"], laws["reference"]
    g_ap, g_ref, bright = v["globe_rel"]["aperture"], v["globe_rel"]["reference"], v["bright"]
    out.append((
        "How does the course's reference angle law change the blur?",
        f"For a point at 4 m on the axis at f/{v['n_law']:g} (R = {_fmt_mm(v['r_law'])}) both "
        f"laws confine the blur to the same radius R (energy beyond 1.1 R: "
        f"{a['outside_1.1R']:.1e} and {r['outside_1.1R']:.1e}), but the aperture law fills it "
        f"uniformly — r_rms/R = {a['r_rms_over_R']:.4f} (uniform disk 1/√2 = 0.7071), "
        f"{a['inside_half'] * 100:.1f} % of the energy inside R/2 (25 %), centre/mean "
        f"{a['peak_to_mean']:.2f} (1), and so does the uniform cone law (a cone about +z "
        f"filled by area, just covering the aperture): r_rms/R = {u['r_rms_over_R']:.4f}, "
        f"{u['inside_half'] * 100:.1f} % inside R/2 — while the reference law "
        f"θ = asin(U·sin θmax) lands rays "
        f"uniformly in radius: r_rms/R = {r['r_rms_over_R']:.4f} (1/√3 = 0.5774), "
        f"{r['inside_half'] * 100:.1f} % inside R/2 (50 %), centre/mean {r['peak_to_mean']:.2f} "
        f"(8 for a 1/r profile inside R/8). A blur radius fitted with the uniform-disk model "
        f"(or read off as √2·r_rms) would come out {(1 - math.sqrt(2 / 3)) * 100:.0f} % too "
        f"small on reference-law images. In the scene the law's cones are centred on +z rather "
        f"than on the aperture: for a point at the globe's centre "
        f"({math.hypot(*v['off_axis']['offset_m']) * 100:.1f} cm off axis) the law's density "
        f"varies {v['off_axis']['density_ratio_across_aperture_reference']:.1f}× across the "
        f"aperture, so its blur is lopsided, its centroid moved toward the axis by "
        f"{v['off_axis']['centroid_shift_over_R']['reference']:.3f} R (model "
        f"{v['off_axis']['centroid_shift_over_R']['reference_model']:.3f} R; aperture law "
        f"{v['off_axis']['centroid_shift_over_R']['aperture']:.4f} R), and the off-axis globe "
        f"is {bright['snow globe']:.2f}× and the "
        f"turkey {bright['turkey']:.2f}× as bright as with the aperture law; the defocused "
        f"globe keeps {v['more']} (gradient energy relative to its sharp image "
        f"{pm(g_ref)} vs {pm(g_ap)}). A real lens and Mitsuba's thin lens sample the aperture "
        "uniformly, like the aperture law."))
    return out
