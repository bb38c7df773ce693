"""What accuracy costs in time: error against seconds for both engines and the light-field finder.

The study measures, for each engine and knob (paraxial rays, Mitsuba samples per pixel,
Mitsuba resolution, light-field search settings), the error of a result against an
*independent* reference and the wall-clock seconds it took:

- image error of the DOF scene against a converged reference: relative RMSE and SSIM;
- blur-radius error on the knife edge against the closed-form circle of confusion;
- the seconds each engine needs to reach SSIM 0.95 / 0.98 / 0.99 (interpolated on the
  curve, or "not reached");
- the light-field finder's depth error and seconds across its settings and ray subsets.

Reference and its bias
----------------------
A converged reference is itself a Monte-Carlo estimate. It is rendered as two independent
halves ``a`` and ``b`` (seeds distinct from every judged render, many more samples), used as
``ref = (a + b) / 2``. A judged image ``x`` then has
``E[mse(x, ref)] = σ²_x + σ²_ref + bias²``, so a noisy reference puts a floor under the error
curve and flattens it. The halves estimate that floor without a third render:
``σ²_ref = mean((a − b)²) / 4``. The study reports the raw RMSE and the *corrected* RMSE
``sqrt(max(mse − σ²_ref, 0))`` and fits convergence slopes on points where the judged
image's own noise dominates (``mse ≥ 2 σ²_ref``). SSIM has no such simple correction; its
ceiling from the reference's noise is reported (the SSIM between the two halves, which is
lower than the ceiling of the full reference).

Convergence slope
-----------------
For plain Monte-Carlo sampling the error falls as ``n^(−1/2)``: :func:`fit_slope` fits
``log error`` against ``log samples`` by least squares and returns the slope with its
standard error. Stratified sampling may do better than −½; model bias shows as a floor.

Nothing here draws figures (see :mod:`compare.plotting_cost`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: SSIM targets of the head-to-head comparison.
SSIM_TARGETS: tuple[float, ...] = (0.95, 0.98, 0.99)
#: Relative RMSE tolerance marked on the image-error plot.
RMSE_TOLERANCE = 0.05
#: Largest paraxial render in a reference (rays); bigger references average several.
REF_CHUNK_RAYS = 4_000_000
#: Repeated timing of a setting stops once its renders add up to this many seconds.
TIME_BUDGET_S = 1.0
#: Relative blur-radius tolerance (the cross-check's 1 % target).
BLUR_TOLERANCE = 0.01


# --------------------------------------------------------------------------- records


@dataclass(frozen=True)
class ConvergenceFit:
    """Least-squares fit ``log10 error = slope · log10 samples + intercept``.

    Attributes
    ----------
    slope : float
        Convergence exponent (−½ for plain Monte-Carlo).
    intercept : float
    stderr : float
        Standard error of the slope (``inf`` with fewer than three points).
    n_points : int
        Points used.
    """

    slope: float
    intercept: float
    stderr: float
    n_points: int

    def predict(self, samples: float) -> float:
        """The fitted error at ``samples``."""
        return 10.0 ** (self.intercept + self.slope * math.log10(samples))


@dataclass
class Curve:
    """One error-versus-cost curve: an engine, a scene, a knob, and its points.

    Attributes
    ----------
    engine : str
        ``"paraxial"``, ``"mitsuba"`` or ``"lightfield"``.
    scene : str
        Scene label.
    knob : str
        What was varied: ``"rays"``, ``"spp"``, ``"n_pixels"`` or a finder setting.
    metric : str
        The error column the curve is judged on (``"rmse_corrected"``, ``"blur_error"``, …).
    points : list of dict
        One per setting: ``knob`` value, ``samples`` (rays traced), ``seconds`` and errors.
    reference : dict
        How the reference was made (samples, seeds, noise estimate).
    fit : ConvergenceFit or None
    """

    engine: str
    scene: str
    knob: str
    metric: str
    points: list[dict[str, Any]] = field(default_factory=list)
    reference: dict[str, Any] = field(default_factory=dict)
    fit: ConvergenceFit | None = None

    @property
    def label(self) -> str:
        """``"engine (knob)"``."""
        return f"{self.engine} ({self.knob})"

    def column(self, name: str) -> NDArray[np.float64]:
        """The values of ``name`` over the points (NaN where absent)."""
        return np.array([float(p.get(name, math.nan)) if p.get(name) is not None else math.nan
                         for p in self.points], dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {"engine": self.engine, "scene": self.scene, "knob": self.knob,
                "metric": self.metric, "points": self.points, "reference": self.reference,
                "fit": asdict(self.fit) if self.fit is not None else None}


# --------------------------------------------------------------------------- numerics


def seed_ints(seed: int | np.random.SeedSequence, n: int) -> list[int]:
    """``n`` independent 31-bit integer seeds derived from ``seed`` (reproducible)."""
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    return [int(s) for s in ss.generate_state(n, dtype=np.uint32) >> np.uint32(1)]


def reference_from_halves(a: NDArray[np.floating], b: NDArray[np.floating]
                          ) -> tuple[NDArray[np.float64], float]:
    """Combine two independent equal-effort renders into a reference and its noise.

    Parameters
    ----------
    a, b : ndarray, same shape
        Independent renders (different seeds) with the same number of samples.

    Returns
    -------
    reference : ndarray float64
        ``(a + b) / 2``.
    noise_mse : float
        Estimated per-value noise variance of the reference, ``mean((a − b)²) / 4``.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"reference halves must have the same shape, got {a.shape} and "
                         f"{b.shape}")
    return 0.5 * (a + b), float(np.mean((a - b) ** 2) / 4.0)


def image_errors(image: NDArray[np.floating], reference: NDArray[np.floating],
                 reference_noise_mse: float = 0.0) -> dict[str, float]:
    """Relative RMSE (raw and corrected for the reference's noise) of ``image``.

    Parameters
    ----------
    image, reference : ndarray, same shape
        Same units and orientation.
    reference_noise_mse : float
        Noise variance of the reference (from :func:`reference_from_halves`).

    Returns
    -------
    dict
        ``mse``, ``rmse`` and ``rmse_corrected`` relative to the reference's mean value,
        and ``noise_dominated`` (``mse ≥ 2·reference_noise_mse``) as 1.0/0.0.
    """
    x = np.asarray(image, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    if x.shape != r.shape:
        raise ValueError(f"image shape {x.shape} differs from reference shape {r.shape}")
    scale = float(np.mean(np.abs(r)))
    if not scale > 0:
        raise ValueError("reference is all zero; a relative error is undefined")
    mse = float(np.mean((x - r) ** 2))
    corrected = max(mse - reference_noise_mse, 0.0)
    return {"mse": mse, "rmse": math.sqrt(mse) / scale,
            "rmse_corrected": math.sqrt(corrected) / scale,
            "noise_dominated": float(mse >= 2.0 * reference_noise_mse)}


def fit_slope(samples: Iterable[float], errors: Iterable[float],
              mask: Iterable[bool] | None = None) -> ConvergenceFit | None:
    """Fit ``log10 error`` against ``log10 samples``; ``None`` with fewer than two points.

    Non-finite or non-positive values are left out, as are points where ``mask`` is False.
    """
    s = np.asarray(list(samples), dtype=np.float64)
    e = np.asarray(list(errors), dtype=np.float64)
    ok = np.isfinite(s) & np.isfinite(e) & (s > 0) & (e > 0)
    if mask is not None:
        ok &= np.asarray(list(mask), dtype=bool)
    if int(ok.sum()) < 2:
        return None
    x, y = np.log10(s[ok]), np.log10(e[ok])
    A = np.vstack([x, np.ones_like(x)]).T
    (slope, intercept), *_ = np.linalg.lstsq(A, y, rcond=None)
    n = int(ok.sum())
    if n > 2:
        resid = y - (slope * x + intercept)
        sxx = float(np.sum((x - x.mean()) ** 2))
        stderr = math.sqrt(float(np.sum(resid ** 2)) / (n - 2) / sxx) if sxx > 0 else math.inf
    else:
        stderr = math.inf
    return ConvergenceFit(float(slope), float(intercept), float(stderr), n)


def seconds_to_reach(seconds: Sequence[float], quality: Sequence[float], target: float
                     ) -> float | None:
    """Seconds at which ``quality`` (e.g. SSIM, rising with cost) first reaches ``target``.

    Points are taken in order of increasing seconds; between the last point below and the
    first point at or above ``target`` the crossing is interpolated linearly in
    ``log(seconds)``. Returns ``None`` when no point reaches ``target`` ("not reached").
    """
    pts = sorted((float(t), float(q)) for t, q in zip(seconds, quality, strict=True)
                 if math.isfinite(float(t)) and math.isfinite(float(q)) and float(t) > 0)
    prev: tuple[float, float] | None = None
    for t, q in pts:
        if q >= target:
            if prev is None or prev[1] >= q:
                return t
            t0, q0 = prev
            w = (target - q0) / (q - q0)
            return float(10.0 ** (math.log10(t0) + w * (math.log10(t) - math.log10(t0))))
        prev = (t, q)
    return None


def cheapest_meeting(curve: Curve, metric: str, tolerance: float, *, higher_is_better: bool
                     = False) -> dict[str, Any] | None:
    """The point of ``curve`` with the fewest seconds whose ``metric`` meets ``tolerance``."""
    best = None
    for p in curve.points:
        v = p.get(metric)
        if v is None or not math.isfinite(float(v)):
            continue
        ok = float(v) >= tolerance if higher_is_better else float(v) <= tolerance
        if ok and (best is None or p["seconds"] < best["seconds"]):
            best = p
    return best


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True)
class CostSettings:
    """Sizes of the study; :meth:`quick`, :meth:`full` and :meth:`tiny` are the presets.

    Attributes
    ----------
    f_number : float
        f-number of the DOF scene in the head-to-head comparison.
    n_pixels : int
        Sensor pixels per side for the DOF-scene image sweeps.
    ray_counts : tuple of int
        Paraxial rays per render (image sweep).
    ref_rays : int
        Rays of the paraxial reference (split into two halves).
    spps : tuple of int
        Mitsuba samples per pixel (image sweep).
    ref_spp : int
        Mitsuba reference spp (split into two halves).
    edge_distance : float
        Knife-edge object distance (m); the lens focuses at the scene default.
    edge_f_number : float
    edge_pixels : int
    edge_ray_counts, edge_spps : tuple of int
        Sweeps for the blur-radius error.
    edge_repeats : int
        Independent renders per setting (the error is their RMS).
    time_repeats : int
        Timed renders per image-sweep setting (median seconds).
    resolutions : tuple of int
        Mitsuba sensor sizes (px per side) at ``resolution_spp``.
    resolution_spp, resolution_ref_spp : int
    lightfield_rays : int
        Rays of the synthetic light field searched by the finder.
    lightfield_fractions : tuple of float
        Ray subsets tried (fractions of ``lightfield_rays``).
    lightfield_settings : tuple of (label, ((keyword, value), ...))
        Finder settings tried (keyword arguments of ``search``); the first is the default
        and its run on all rays is the part's check. The default runs on every fraction in
        ``lightfield_fractions``, the others on ``lightfield_other_fractions``.
    run_mitsuba, run_lightfield : bool
        Switch sub-studies off (tests).
    """

    f_number: float = 2.8
    n_pixels: int = 128
    ray_counts: tuple[int, ...] = (10_000, 30_000, 100_000, 300_000, 1_000_000, 3_000_000,
                                   10_000_000, 20_000_000)
    ref_rays: int = 120_000_000
    spps: tuple[int, ...] = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
    ref_spp: int = 3072
    edge_distance: float = 4.0
    edge_f_number: float = 4.0
    edge_pixels: int = 64
    edge_ray_counts: tuple[int, ...] = (10_000, 30_000, 100_000, 300_000, 1_000_000,
                                        3_000_000)
    edge_spps: tuple[int, ...] = (1, 4, 16, 64, 256)
    edge_repeats: int = 4
    time_repeats: int = 3
    resolutions: tuple[int, ...] = (32, 64, 128)
    resolution_spp: int = 16
    resolution_ref_spp: int = 256
    lightfield_rays: int = 7_500_000
    lightfield_fractions: tuple[float, ...] = (0.13, 0.4, 1.0)
    lightfield_other_fractions: tuple[float, ...] = (1.0,)
    lightfield_settings: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = (
        ("default (laplacian)", ()),
        ("gradient measure", (("measure", "gradient"),)),
        ("variance measure", (("measure", "variance"),)),
        ("finest level 64 px", (("n_pixels", 64),)),
    )
    run_mitsuba: bool = True
    run_lightfield: bool = True

    @classmethod
    def quick(cls) -> CostSettings:
        """Up to 2e7 rays and 512 spp on 128² px (enough to reach SSIM 0.99), references of
        1.2e8 rays / 3072 spp: under a minute on 2 idle cores."""
        return cls()

    @classmethod
    def full(cls) -> CostSettings:
        """Study grade: 1e4 … 3e7 rays and 1 … 2048 spp on the same 128² px scene, references
        of 2.56e8 rays / 16384 spp, resolutions up to 512² px, the 7.5 M-ray light field."""
        rays = (10_000, 30_000, 100_000, 300_000, 1_000_000, 3_000_000, 10_000_000,
                30_000_000)
        return cls(ray_counts=rays, ref_rays=256_000_000,
                   spps=(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048), ref_spp=16384,
                   edge_pixels=128, edge_ray_counts=rays[:-1],
                   edge_spps=(1, 4, 16, 64, 256, 1024), edge_repeats=6,
                   resolutions=(32, 64, 128, 256, 512), resolution_spp=64,
                   resolution_ref_spp=1024, lightfield_rays=7_500_000,
                   lightfield_fractions=(0.03, 0.1, 0.3, 1.0),
                   lightfield_other_fractions=(0.3, 1.0))

    @classmethod
    def tiny(cls, **changes: Any) -> CostSettings:
        """A seconds-long run for tests (paraxial only unless switched on)."""
        base = cls(n_pixels=32, ray_counts=(2_000, 8_000, 32_000, 128_000), ref_rays=2_000_000,
                   spps=(1, 4, 16), ref_spp=128, edge_pixels=32,
                   edge_ray_counts=(4_000, 16_000, 64_000), edge_spps=(1, 4, 16),
                   edge_repeats=2, time_repeats=1, resolutions=(16, 32), resolution_spp=4,
                   resolution_ref_spp=64, lightfield_rays=300_000,
                   lightfield_fractions=(0.3, 1.0), lightfield_other_fractions=(1.0,),
                   lightfield_settings=cls.lightfield_settings[:2],
                   run_mitsuba=False, run_lightfield=False)
        return replace(base, **changes)


# --------------------------------------------------------------------------- engines


def _plan_dict(effects: Any) -> Any:
    """An EffectPlan (or whatever a result recorded) as JSON-ready data."""
    if effects is None:
        return None
    to_dict = getattr(effects, "to_dict", None)
    return to_dict() if callable(to_dict) else str(effects)


def _effects_of(result: Any) -> Any:
    """What a render result ran: a Mitsuba result's own record (camera, masks, ``ran``),
    else the plan the (paraxial) result honoured."""
    record = getattr(result, "effects_record", None)
    if callable(record):
        return record()
    return _plan_dict(getattr(result, "effects", None))


@dataclass
class _Timed:
    image: NDArray[np.float64]
    seconds: float
    samples: float
    result: Any


def _paraxial_render(scene: Any, n_rays: int, seed: int) -> _Timed:
    from paraxial.render import render

    t0 = time.perf_counter()
    res = render(scene, n_rays, rng=np.random.default_rng(seed))
    seconds = time.perf_counter() - t0
    return _Timed(np.asarray(res.upright, dtype=np.float64), seconds, float(n_rays), res)


class _MitsubaEngine:
    """One loaded Mitsuba scene; renders are timed without the one-off load/JIT cost."""

    def __init__(self, scene: Any) -> None:
        from mitsuba_scenes.render import MitsubaRenderer

        t0 = time.perf_counter()
        self.renderer = MitsubaRenderer(scene)
        self.renderer.render(spp=1, seed=0)  # compile the kernels before timing
        self.startup_seconds = time.perf_counter() - t0
        self.n_pixels = scene.sensor.n_pixels

    def render(self, spp: int, seed: int) -> _Timed:
        t0 = time.perf_counter()
        res = self.renderer.render(spp=spp, seed=seed)
        seconds = time.perf_counter() - t0
        return _Timed(np.asarray(res.image, dtype=np.float64), seconds,
                      float(spp * self.n_pixels ** 2), res)


def _ssim(image: NDArray[np.floating], reference: NDArray[np.floating], *,
          fit_gain: bool = False) -> float:
    """SSIM of ``image`` to ``reference`` with the reference's own dynamic range.

    The range is fixed by the reference (not by the judged image, whose noise spikes would
    widen it and flatter a noisy image). ``fit_gain`` matches exposure by least squares
    (for images from the other engine, whose units differ); within one engine the units
    agree and no gain is fitted, so the gain cannot absorb error.
    """
    from compare.metrics import ssim

    ref = np.asarray(reference, dtype=np.float64)
    rng = float(ref.max() - ref.min())
    return float(ssim(np.asarray(image, dtype=np.float64), ref,
                      gain="fit" if fit_gain else None,
                      data_range=rng if rng > 0 else None).ssim)


# --------------------------------------------------------------------------- sweeps


Renderer = Callable[[int, int], _Timed]


@dataclass
class SweepOutput:
    """What :func:`image_sweep` measured: the curve, the reference and the judged images."""

    curve: Curve
    reference: NDArray[np.float64]
    images: list[NDArray[np.float64]]
    last: Any = None


def image_sweep(render: Renderer, settings: Sequence[int], *, ref_setting: int, seed: int,
                engine: str, scene: str, knob: str, progress: bool = False,
                with_ssim: bool = True, ref_chunk: int | None = None,
                time_repeats: int = 1) -> SweepOutput:
    """Error and seconds of ``render(setting, seed)`` against a two-half reference.

    Parameters
    ----------
    render : callable ``(setting, seed) -> _Timed``
        Renders with ``setting`` samples (rays or spp).
    settings : sequence of int
        Settings judged.
    ref_setting : int
        Total samples of the reference (two halves of ``ref_setting // 2``).
    ref_chunk : int or None
        Largest setting per reference render; a half is the mean of as many renders of at
        most ``ref_chunk`` as it needs (images are normalised per sample, so the mean of k
        renders of n equals one render of k·n, without k·n rays in memory at once).
    time_repeats : int
        Renders per judged setting (same seed), while they add up to less than
        :data:`TIME_BUDGET_S`; ``seconds`` is their median, which steadies timings on a
        shared machine. The errors come from the first.
    seed : int
        Master seed; the reference halves and every judged render get distinct seeds.

    Returns
    -------
    SweepOutput
        ``curve`` (``metric = "rmse_corrected"``, slope fitted on noise-dominated points),
        the reference image, the judged images in order and the last render's result.
    """
    from tqdm.auto import tqdm

    half = max(ref_setting // 2, 1)
    n_chunks = 1 if ref_chunk is None else max(1, -(-half // int(ref_chunk)))
    per = max(half // n_chunks, 1)
    seeds = seed_ints(seed, len(settings) + 2 * n_chunks)
    ref_seeds = seeds[len(settings):]
    halves, ref_seconds, ref_samples = [], 0.0, 0.0
    first = None
    for h in range(2):
        acc = None
        for k in range(n_chunks):
            t = render(per, ref_seeds[h * n_chunks + k])
            first = t if first is None else first
            acc = t.image.copy() if acc is None else acc + t.image
            ref_seconds += t.seconds
            ref_samples += t.samples
        halves.append(acc / n_chunks)
    ref, noise = reference_from_halves(halves[0], halves[1])
    ref_info = {"samples": ref_samples, "setting": 2 * n_chunks * per, "seeds": ref_seeds,
                "chunks_per_half": n_chunks,
                "noise_rmse": math.sqrt(noise) / float(np.mean(np.abs(ref))),
                "seconds": ref_seconds}
    if with_ssim:
        ref_info["ssim_between_halves"] = _ssim(halves[0], halves[1])
    curve = Curve(engine=engine, scene=scene, knob=knob, metric="rmse_corrected",
                  reference=ref_info)
    out = SweepOutput(curve, ref, [], first.result if first is not None else None)
    for s, sd in tqdm(list(zip(settings, seeds, strict=False)), desc=f"cost {engine} {knob}",
                      disable=not progress, leave=False):
        t = render(int(s), sd)
        times = [t.seconds]
        while len(times) < time_repeats and sum(times) < TIME_BUDGET_S:
            times.append(render(int(s), sd).seconds)
        point = {knob: int(s), "samples": t.samples, "seconds": float(np.median(times)),
                 "seed": sd, **image_errors(t.image, ref, noise)}
        if with_ssim:
            point["ssim"] = _ssim(t.image, ref)
        curve.points.append(point)
        out.images.append(t.image)
        out.last = t.result
    curve.fit = fit_slope(curve.column("samples"), curve.column("rmse_corrected"),
                          mask=curve.column("noise_dominated") > 0.5)
    return out


def edge_sweep(render: Callable[[int, int], _Timed], settings: Sequence[int], *,
               predicted_radius: float, pixel_pitch: float, repeats: int, seed: int,
               engine: str, scene: str, knob: str, progress: bool = False,
               effects_sink: list[dict[str, Any]] | None = None) -> Curve:
    """Blur-radius error of knife-edge renders against the closed-form CoC radius.

    Each setting is rendered ``repeats`` times with independent seeds; the point's
    ``blur_error`` is the RMS relative error ``|R_fit − R| / R`` over the repeats, its
    ``seconds`` the median time of one render. The effect plan of the first render is
    appended to ``effects_sink`` (as ``{"scene", "engine", "effects"}``) when given.
    """
    from tqdm.auto import tqdm

    from compare.blur import fit_edge_radius

    seeds = seed_ints(seed, len(settings) * repeats)
    curve = Curve(engine=engine, scene=scene, knob=knob, metric="blur_error",
                  reference={"predicted_radius_m": predicted_radius,
                             "source": "closed-form coc_radius (exact, noise-free)",
                             "repeats": repeats})
    k = 0
    for s in tqdm(settings, desc=f"cost {engine} edge", disable=not progress, leave=False):
        radii, secs = [], []
        for _ in range(repeats):
            t = render(int(s), seeds[k])
            if k == 0 and effects_sink is not None:
                effects_sink.append({"scene": scene, "engine": engine,
                                     "effects": _effects_of(t.result)})
            k += 1
            fit = fit_edge_radius(t.result, pixel_pitch=pixel_pitch)
            radii.append(float(fit.radius))
            secs.append(t.seconds)
            samples = t.samples
        rel = (np.asarray(radii) - predicted_radius) / predicted_radius
        curve.points.append({knob: int(s), "samples": samples, "seconds": float(np.median(secs)),
                             "blur_error": float(np.sqrt(np.mean(rel ** 2))),
                             "blur_bias": float(np.mean(rel)),
                             "radius_mean_m": float(np.mean(radii))})
    curve.fit = fit_slope(curve.column("samples"), curve.column("blur_error"))
    return curve


def cross_ssim(curve: Curve, images: Sequence[NDArray[np.floating]],
               other_reference: NDArray[np.floating]) -> None:
    """Add ``ssim_other`` (SSIM to the other engine's converged image) to each point."""
    for p, img in zip(curve.points, images, strict=True):
        p["ssim_other"] = _ssim(img, other_reference, fit_gain=True)


def head_to_head(curves: Sequence[Curve], targets: Sequence[float] = SSIM_TARGETS,
                 column: str = "ssim") -> list[dict[str, Any]]:
    """Seconds each curve needs to reach each SSIM target, and which engine gets there first.

    Returns one row per target: ``target``, ``<label>_seconds`` (``None`` = not reached) for
    each curve, and ``first`` (the label of the fastest, or ``"neither"``).
    """
    rows = []
    for target in targets:
        row: dict[str, Any] = {"ssim_target": target}
        best, best_t = "neither", math.inf
        for c in curves:
            t = seconds_to_reach(c.column("seconds"), c.column(column), target)
            row[f"{c.engine}_seconds"] = t
            if t is not None and t < best_t:
                best, best_t = c.engine, t
        row["first"] = best
        if best != "neither":
            others = [row[f"{c.engine}_seconds"] for c in curves if c.engine != best]
            reached = [o for o in others if o is not None]
            row["speedup"] = (min(reached) / best_t) if reached else None
        rows.append(row)
    return rows


# --------------------------------------------------------------------------- light field


def match_depths(found: Sequence[float], truth: Sequence[float], radius: float
                 ) -> list[tuple[int, int, float]]:
    """Pair found and true depths one-to-one within ``radius`` (m), least total error.

    An optimal assignment (:func:`scipy.optimize.linear_sum_assignment` on ``|f − t|``);
    pairs farther apart than ``radius`` are dropped. Returns ``(found index, truth index,
    found − true)`` for each pair, in truth order.
    """
    from scipy.optimize import linear_sum_assignment

    f = np.asarray(found, dtype=np.float64)
    t = np.asarray(truth, dtype=np.float64)
    if f.size == 0 or t.size == 0:
        return []
    cost = np.abs(f[:, None] - t[None, :])
    big = 1e6 * (float(cost.max()) + radius + 1.0)
    rows, cols = linear_sum_assignment(np.where(cost <= radius, cost, big))
    pairs = [(int(i), int(j), float(f[i] - t[j])) for i, j in zip(rows, cols, strict=True)
             if cost[i, j] <= radius]
    return sorted(pairs, key=lambda p: p[1])


def _copied(rays: Any) -> Any:
    """A bundle with its own arrays: each run sees the pristine rays, whatever a search does
    to its input (a slice is a view into the shared light field)."""
    from paraxial.bundle import RayBundle

    col = None if rays.color is None else np.array(rays.color)
    return RayBundle(np.array(rays.x), np.array(rays.y), np.array(rays.theta_x),
                     np.array(rays.theta_y), col)


def _lightfield_row_text(r: dict[str, Any]) -> str:
    text = f"{r['setting']} @ {r['n_rays']} rays: {r['n_matched']}/{r['n_true']} found"
    if r["extra"]:
        text += f", {r['extra']} extra"
    if r["depth_error"] is not None:
        text += f", max error {r['depth_error'] * 1e3:.3g} mm"
    return text + f", {r['seconds']:.2f} s"


def lightfield_sweep(settings: CostSettings, *, seed: int, progress: bool = False
                     ) -> dict[str, Any]:
    """Depth error and seconds of the hidden-image finder across settings and ray subsets.

    Synthesises the embedded-style light field (:func:`paraxial.lightfield.default_lightfield`,
    four pictures a few millimetres apart at known depths) with ``lightfield_rays`` rays and
    runs :func:`paraxial.lightfield.search.search` (without the colour renders) on the first
    fraction of its shuffled rays, for each finder setting in ``lightfield_settings`` (its
    focus measure and the finest level's resolution; the levels below follow from it).

    Found and true depths are paired one-to-one within half the smallest true spacing. A
    run's ``depth_error`` is the largest ``|d_found − d_true|`` over the pairs; it meets the
    tolerance when every picture is found, nothing extra is reported, and ``depth_error`` is
    within it. The tolerance is "well below the depth of field": half the depth of field of
    the finest search level the finder plans for all rays (pixel / θ_rms), and at most a
    quarter of the smallest true spacing.
    """
    from tqdm.auto import tqdm

    from paraxial.lightfield import default_lightfield
    from paraxial.lightfield.search import plan_search, search

    t0 = time.perf_counter()
    lf, truth = default_lightfield(settings.lightfield_rays, seed=seed)
    gen_seconds = time.perf_counter() - t0
    true_d = sorted(float(t.distance) for t in truth)
    spacing = float(np.min(np.diff(true_d))) if len(true_d) > 1 else math.inf
    finest_dof = float(plan_search(lf).levels[-1].depth_of_field)
    tolerance = min(0.5 * finest_dof, 0.25 * spacing)
    radius = 0.5 * spacing
    rows: list[dict[str, Any]] = []
    runs = [(label, dict(kw), frac)
            for i, (label, kw) in enumerate(settings.lightfield_settings)
            for frac in (settings.lightfield_fractions if i == 0
                         else settings.lightfield_other_fractions)]
    for label, kw, frac in tqdm(runs, desc="cost light-field finder", disable=not progress,
                                leave=False):
        n = max(1000, round(frac * len(lf)))
        sub = _copied(lf.rays[:n])
        t1 = time.perf_counter()
        res = search(sub, render=False, **kw)
        seconds = time.perf_counter() - t1
        found = [float(f.distance) for f in res.found]
        pairs = match_depths(found, true_d, radius)
        errs = [abs(d) for *_, d in pairs]
        all_found = len(pairs) == len(true_d) and len(found) == len(true_d)
        depth_error = max(errs) if errs else None
        rows.append({"setting": label, "fraction": float(frac), "n_rays": n,
                     "seconds": seconds, "n_found": len(found), "n_true": len(true_d),
                     "n_matched": len(pairs), "missed": len(true_d) - len(pairs),
                     "extra": len(found) - len(pairs), "depth_error": depth_error,
                     "mean_abs_error": float(np.mean(errs)) if errs else None,
                     "finest_pixels": res.plan.levels[-1].n_pixels,
                     "finest_depth_of_field": res.plan.levels[-1].depth_of_field,
                     "n_refocus": res.n_refocus, "all_found": all_found,
                     "meets_tolerance": bool(all_found and depth_error is not None
                                             and depth_error <= tolerance),
                     "found": found})
    ok = [r for r in rows if r["meets_tolerance"]]
    cheapest = min(ok, key=lambda r: r["seconds"]) if ok else None
    ref_row = next((r for r in rows if r["setting"] == settings.lightfield_settings[0][0]
                    and r["fraction"] == max(settings.lightfield_fractions)), None)
    if cheapest is not None:
        summary = (f"The cheapest run that finds all {len(true_d)} pictures with every depth "
                   f"within {tolerance * 1e3:.3g} mm is '{cheapest['setting']}' on "
                   f"{cheapest['n_rays']} rays: {cheapest['seconds']:.3g} s, largest error "
                   f"{cheapest['depth_error'] * 1e3:.3g} mm.")
    else:
        summary = (f"No setting tried found all {len(true_d)} pictures within "
                   f"{tolerance * 1e3:.3g} mm.")
    summary += " " + "; ".join(_lightfield_row_text(r) for r in rows) + "."
    out: dict[str, Any] = {"truth": true_d, "spacing": spacing, "tolerance": tolerance,
                           "finest_depth_of_field": finest_dof,
                           "match_radius": radius, "n_pictures": len(true_d),
                           "generation_seconds": gen_seconds, "rows": rows,
                           "cheapest": cheapest, "summary": summary}
    if ref_row is not None:
        err = ref_row["depth_error"] if ref_row["all_found"] else math.inf
        out["check"] = {"name": "lightfield_finder_all_rays",
                        "description": f"finder ({ref_row['setting']}, all {ref_row['n_rays']} "
                                       f"rays) finds exactly the {len(true_d)} true pictures; "
                                       f"largest depth error",
                        "value": float(err if err is not None else math.inf),
                        "tolerance": f"<= {tolerance:.3g} m (half the finest depth of field, "
                                     f"at most a quarter of the smallest spacing)",
                        "passed": bool(ref_row["meets_tolerance"]), "unit": "m"}
    return out


# --------------------------------------------------------------------------- study


@dataclass
class CostStudy:
    """Everything the cost study measured (see :func:`run_cost_study`)."""

    settings: CostSettings
    seed: int
    image: list[Curve] = field(default_factory=list)
    edge: list[Curve] = field(default_factory=list)
    resolution: Curve | None = None
    head_to_head: list[dict[str, Any]] = field(default_factory=list)
    lightfield: dict[str, Any] | None = None
    effects: list[dict[str, Any]] = field(default_factory=list)
    startup_seconds: dict[str, float] = field(default_factory=dict)
    phase_seconds: dict[str, float] = field(default_factory=dict)
    seconds: float = 0.0

    def curve(self, group: str, engine: str) -> Curve | None:
        """The curve of ``group`` ("image" or "edge") for ``engine``, if measured."""
        for c in getattr(self, group):
            if c.engine == engine:
                return c
        return None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of every number."""
        return {"settings": asdict(self.settings), "seed": self.seed,
                "image": [c.to_dict() for c in self.image],
                "edge": [c.to_dict() for c in self.edge],
                "resolution": self.resolution.to_dict() if self.resolution else None,
                "head_to_head": self.head_to_head, "lightfield": self.lightfield,
                "startup_seconds": self.startup_seconds, "phase_seconds": self.phase_seconds,
                "seconds": self.seconds}


def run_cost_study(settings: CostSettings, *, seed: int, progress: bool = False) -> CostStudy:
    """Run the whole study with ``settings``; the same seed gives the same errors.

    Timings are wall-clock seconds of each render on this machine (they vary run to run);
    Mitsuba's one-off scene load and kernel compilation are excluded from the curves and
    reported in ``startup_seconds``.
    """
    from paraxial.scenes import dof_scene, knife_edge

    t_start = time.perf_counter()
    ss = np.random.SeedSequence(seed)
    s_img_p, s_img_m, s_edge_p, s_edge_m, s_res, s_lf = (int(x) for x in seed_ints(ss, 6))
    study = CostStudy(settings=settings, seed=seed)

    phase_t = [time.perf_counter()]

    def phase(name: str) -> None:
        now = time.perf_counter()
        study.phase_seconds[name] = now - phase_t[0]
        phase_t[0] = now

    scene = dof_scene(settings.f_number, n_pixels=settings.n_pixels)
    scene_label = f"DOF scene ({scene.name}, {settings.n_pixels}² px)"
    _paraxial_render(scene, min(settings.ray_counts), 1)  # warm caches before timing
    sp = image_sweep(lambda n, sd: _paraxial_render(scene, n, sd), settings.ray_counts,
                     ref_setting=settings.ref_rays, seed=s_img_p, engine="paraxial",
                     scene=scene_label, knob="rays", progress=progress,
                     ref_chunk=REF_CHUNK_RAYS, time_repeats=settings.time_repeats)
    cp = sp.curve
    study.image.append(cp)
    study.effects.append({"scene": scene_label, "engine": "paraxial",
                          "effects": _effects_of(sp.last)})
    phase("paraxial_image")

    edge_scene = knife_edge(settings.edge_distance, f_number=settings.edge_f_number,
                            n_pixels=settings.edge_pixels)
    from paraxial.dof import coc_radius

    r_pred = float(coc_radius(edge_scene.lens.f, edge_scene.lens.f_number,
                              edge_scene.focus_distance, settings.edge_distance))
    pitch = edge_scene.sensor.pixel_pitch
    edge_label = f"knife edge at {settings.edge_distance:g} m, f/{settings.edge_f_number:g}"
    study.edge.append(edge_sweep(lambda n, sd: _paraxial_render(edge_scene, n, sd),
                                 settings.edge_ray_counts, predicted_radius=r_pred,
                                 pixel_pitch=pitch, repeats=settings.edge_repeats,
                                 seed=s_edge_p, engine="paraxial", scene=edge_label,
                                 knob="rays", progress=progress, effects_sink=study.effects))
    phase("paraxial_edge")

    if settings.run_mitsuba:
        eng = _MitsubaEngine(scene)
        study.startup_seconds["mitsuba_dof"] = eng.startup_seconds
        sm = image_sweep(eng.render, settings.spps, ref_setting=settings.ref_spp,
                         seed=s_img_m, engine="mitsuba", scene=scene_label, knob="spp",
                         progress=progress, time_repeats=settings.time_repeats)
        study.effects.append({"scene": scene_label, "engine": "mitsuba",
                              "camera": eng.renderer.camera,
                              "variant": eng.renderer.variant,
                              "effects": _effects_of(sm.last)})
        cm = sm.curve
        study.image.append(cm)
        cross_ssim(cp, sp.images, sm.reference)
        cross_ssim(cm, sm.images, sp.reference)
        study.head_to_head = head_to_head([cp, cm])
        for row, other in zip(study.head_to_head,
                              head_to_head([cp, cm], column="ssim_other"), strict=True):
            row["first_vs_other_reference"] = other["first"]
        phase("mitsuba_image")

        eng_e = _MitsubaEngine(edge_scene)
        study.startup_seconds["mitsuba_edge"] = eng_e.startup_seconds
        study.edge.append(edge_sweep(eng_e.render, settings.edge_spps, predicted_radius=r_pred,
                                     pixel_pitch=pitch, repeats=settings.edge_repeats,
                                     seed=s_edge_m, engine="mitsuba", scene=edge_label,
                                     knob="spp", progress=progress,
                                     effects_sink=study.effects))
        phase("mitsuba_edge")
        study.resolution = resolution_sweep(settings, seed=s_res, progress=progress)
        phase("mitsuba_resolution")
    else:
        study.head_to_head = head_to_head([cp])

    if settings.run_lightfield:
        study.lightfield = lightfield_sweep(settings, seed=s_lf, progress=progress)
        phase("lightfield")
    study.seconds = time.perf_counter() - t_start
    return study


def resolution_sweep(settings: CostSettings, *, seed: int, progress: bool = False) -> Curve:
    """Mitsuba seconds and error at fixed spp as the sensor resolution grows.

    At each resolution the DOF scene is rendered at ``resolution_spp`` and judged against a
    two-half reference of ``resolution_ref_spp`` at the same resolution; the relative RMSE
    per pixel stays about constant (it depends on spp) while the seconds grow with the
    pixel count.
    """
    from tqdm.auto import tqdm

    from paraxial.scenes import dof_scene

    curve = Curve(engine="mitsuba", scene=f"dof f/{settings.f_number:g}", knob="n_pixels",
                  metric="rmse_corrected",
                  reference={"spp": settings.resolution_ref_spp, "judged_spp":
                             settings.resolution_spp})
    seeds = seed_ints(seed, 3 * len(settings.resolutions))
    for i, n in enumerate(tqdm(settings.resolutions, desc="cost mitsuba resolution",
                               disable=not progress, leave=False)):
        eng = _MitsubaEngine(dof_scene(settings.f_number, n_pixels=int(n)))
        half = max(settings.resolution_ref_spp // 2, 1)
        a = eng.render(half, seeds[3 * i])
        b = eng.render(half, seeds[3 * i + 1])
        ref, noise = reference_from_halves(a.image, b.image)
        t = eng.render(settings.resolution_spp, seeds[3 * i + 2])
        curve.points.append({"n_pixels": int(n), "samples": t.samples, "seconds": t.seconds,
                             "startup_seconds": eng.startup_seconds,
                             "ssim": _ssim(t.image, ref), **image_errors(t.image, ref, noise)})
    return curve
