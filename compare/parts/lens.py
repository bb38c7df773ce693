"""Parts 1–2 — single-lens imaging with ray-transfer matrices.

What it does:

1. Ray diagrams for f = 100 mm with the object at z1 = 250 mm (beyond f) and 45 mm (inside
   f): the parallel, chief and focal rays traced with the ABCD matrices
   (:func:`paraxial.special_rays.special_rays`), checked to meet at the image point given
   by Eq. 13 / Eq. 15.
2. ``z2`` and ``m`` against ``z1`` over 1 mm – 1 m from the *matrix solve*
   (:func:`paraxial.imaging.solve_conjugates`: the B element of M_z2·M_f·M_z1 vanishes)
   against the closed forms (:func:`paraxial.imaging.image_distance`, Eq. 13, and
   :func:`paraxial.imaging.magnification`, Eq. 15), with their relative difference and the
   rounding bound it should respect; the pole at z1 = f solved exactly.
3. Answers to the part's questions, composed from these numbers.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from compare.parts import Check, Figure, PartResult
from compare.registry import part
from paraxial.atomic import write_text
from paraxial.imaging import image_distance, imaging_system, magnification, solve_conjugates
from paraxial.plotting import save_figure
from paraxial.plotting.lens import ConjugateCurve, conjugate_figure, ray_diagram
from paraxial.special_rays import SpecialRays, special_rays

KEY = "lens"
TITLE = part(KEY).title

F = 0.100  # focal length (m)
CASES = {"z1_250mm": 0.250, "z1_45mm": 0.045}  # object distances of the two ray diagrams (m)
Y1 = 0.020  # object height for the diagrams (m)
Z1_RANGE = (1e-3, 1.0)  # 1 mm – 1 m
EPS = float(np.finfo(np.float64).eps)
TOL_REL = 1e-12  # agreement required between matrix solve and closed forms ...
MAX_COND = 1e3  # ... where the conditioning 1 + |z1/(z1 − f)| is at most this (4·eps·1e3 < 1e-12);
# nearer the pole (|z1 − f| below about f/1000) the rounding_bound check judges the agreement


def _rays_meet(d: SpecialRays, z2: float, y2: float) -> float:
    """Largest |y_ray(z2) − y2| / |y2| over the three rays (their outgoing lines at z2)."""
    worst = 0.0
    for r in d.rays:
        s = r.segments[1]  # the outgoing real segment, from the lens
        y_at = s.y0 + (s.y1 - s.y0) * (z2 - s.z0) / (s.z1 - s.z0)
        worst = max(worst, abs(y_at - y2) / abs(y2))
    return worst


def _case_record(name: str, z1: float, d: SpecialRays) -> dict[str, Any]:
    z2_th, m_th = image_distance(z1, F), magnification(z1, F)
    return {
        "name": name, "z1_m": z1, "z2_matrix_m": d.z2, "z2_eq13_m": z2_th,
        "m_matrix": d.m, "m_eq15": m_th, "y1_m": d.y1, "y2_m": d.y2,
        "real": d.real, "upright": d.upright, "kind": d.kind,
        "magnified": bool(abs(d.m) > 1),
        "rel_diff_z2": abs(d.z2 / z2_th - 1.0), "rel_diff_m": abs(d.m / m_th - 1.0),
        "special_rays_meet_rel": _rays_meet(d, z2_th, m_th * d.y1),
    }


def run(out_dir: Path, *, quick: bool = True, seed: int = 0, progress: bool = False) -> PartResult:
    """Run Parts 1–2 into ``out_dir``; deterministic (``seed`` unused), about a second."""
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    n_grid = 4001 if quick else 40001

    # --- 1. ray diagrams ------------------------------------------------------------------
    figures: list[Figure] = []
    cases = {}
    for name, z1 in CASES.items():
        # outgoing rays drawn to 1.3·z2 (real) or just past F' (virtual)
        d = special_rays(z1, Y1, F, z_end=None if z1 > F else 1.3 * F)
        cases[name] = _case_record(name, z1, d)
        fname = f"ray_diagram_{name}.png"
        save_figure(ray_diagram(d, title=f"Ray diagram: f = {F * 1e3:g} mm, object at "
                                         f"z1 = {z1 * 1e3:g} mm → {d.kind} image"),
                    out_dir / fname)
        figures.append(Figure(fname, (
            f"Object at z1 = {z1 * 1e3:g} mm in front of an f = {F * 1e3:g} mm lens: the "
            f"parallel, chief and focal rays traced with the ABCD matrices meet at P2, "
            f"z2 = {d.z2 * 1e3:.2f} mm, m = {d.m:.3f} ({d.kind})"
            + ("; the dashed back-extensions meet at the virtual image." if not d.real else ".")
        )))

    # --- 2. conjugates over 1 mm – 1 m: matrix solve vs Eq. 13 / 15 ------------------------
    z1 = np.geomspace(*Z1_RANGE, n_grid)
    z1 = z1[z1 != F]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any RuntimeWarning is a bug here
        sim = solve_conjugates(z1, F)
        z2_th = np.asarray(image_distance(z1, F))
        m_th = np.asarray(magnification(z1, F))
        pole = imaging_system(F, F)
        pole_eq = (image_distance(F, F), magnification(F, F))
    rel_z2 = np.abs(sim.z2 / z2_th - 1.0)
    rel_m = np.abs(sim.m / m_th - 1.0)
    cond = 1.0 + np.abs(z1 / (z1 - F))
    bound = 4 * EPS * cond
    i_z2, i_m = int(np.argmax(rel_z2)), int(np.argmax(rel_m))
    over_bound = float(max((rel_z2 / (EPS * cond)).max(), (rel_m / (EPS * cond)).max()))
    well = cond <= MAX_COND
    n_well = int(np.count_nonzero(well))
    well_z2, well_m = float(rel_z2[well].max()), float(rel_m[well].max())
    class_mismatch = int(np.count_nonzero((sim.real != (z2_th > 0))
                                          | (sim.upright != (m_th > 0))))
    real_inverted = int(np.count_nonzero(sim.real & ~sim.upright))
    virtual_upright = int(np.count_nonzero(~sim.real & sim.upright))
    n_real = int(np.count_nonzero(sim.real))
    magnified = np.abs(sim.m) > 1
    mag_z1 = z1[magnified]

    # theory curves: two branches that stop just short of the pole, never joined across it
    lo = np.geomspace(Z1_RANGE[0], F * (1 - 1e-7), 1500)
    hi = np.geomspace(F * (1 + 1e-7), Z1_RANGE[1], 1500)
    branches_z2 = [(b, np.asarray(image_distance(b, F))) for b in (lo, hi)]
    branches_m = [(b, np.asarray(magnification(b, F))) for b in (lo, hi)]
    pts = np.unique(np.concatenate([np.geomspace(*Z1_RANGE, 45), [0.045, 0.25]]))
    pts = pts[pts != F]
    sim_pts = solve_conjugates(pts, F)
    regions_z2 = [(Z1_RANGE[0], F, "virtual image (z2 < 0)", "b"),
                  (F, Z1_RANGE[1], "real image (z2 > 0)", "a")]
    regions_m = [(Z1_RANGE[0], F, "upright (m > 0)", "b"),
                 (F, Z1_RANGE[1], "inverted (m < 0)", "a")]
    # layout: z2 leaves the lower right (z1 > f, z2 < 0) empty, m the upper right
    for key, quantity, branches, sim_v, rel, regions, th_label, loc in (
        ("z2_vs_z1", "z2", branches_z2, sim_pts.z2, rel_z2, regions_z2,
         "Eq. 13", "lower right"),
        ("m_vs_z1", "m", branches_m, sim_pts.m, rel_m, regions_m, "Eq. 15",
         "upper right"),
    ):
        curve = ConjugateCurve(
            quantity=quantity, theory_branches=branches, sim_z1=pts, sim_value=sim_v,
            rel_diff_z1=z1, rel_diff=rel, bound=bound, pole=F, regions=regions,
            theory_label=th_label, sim_label="matrix solve, B = 0",
            legend_loc=loc, note_side="left")
        what = "image distance z2" if quantity == "z2" else "magnification m"
        save_figure(conjugate_figure(curve, title=f"{what} against object distance, "
                                                  f"f = {F * 1e3:g} mm"),
                    out_dir / f"{key}.png")
        figures.append(Figure(f"{key}.png", (
            f"{what} against z1 from 1 mm to 1 m: the closed form (line, two branches either "
            f"side of the pole at z1 = f = {F * 1e3:g} mm, never joined through ±∞) and the "
            f"matrix solve (circles); symmetric-log vertical axis. Lower panel: relative "
            f"difference on {z1.size} object distances, max {rel.max():.2g}, below the "
            f"rounding bound.")))

    # --- 3. checks ------------------------------------------------------------------------
    meet = max(c["special_rays_meet_rel"] for c in cases.values())
    pole_ok = (pole.z2 == np.inf and pole.m == -np.inf and pole_eq == (np.inf, -np.inf)
               and pole.real and not pole.upright)
    checks = [
        Check("eq13_vs_matrix", "max relative difference of z2, matrix solve vs Eq. 13, "
              f"{n_well} of {z1.size} object distances 1 mm – 1 m where the conditioning "
              f"1 + |z1/(z1 − f)| ≤ {MAX_COND:g} (nearer the pole: rounding_bound)",
              well_z2, f"<= {TOL_REL:g}", bool(well_z2 <= TOL_REL)),
        Check("eq15_vs_matrix", "max relative difference of m, matrix solve vs Eq. 15, on the "
              "same distances", well_m, f"<= {TOL_REL:g}", bool(well_m <= TOL_REL)),
        Check("rounding_bound", "largest difference in units of eps·(1 + |z1/(z1 − f)|) "
              "(the conditioning of 1/f)", over_bound, "<= 4", bool(over_bound <= 4)),
        Check("classification", "object distances where real/virtual or upright/inverted "
              "differ between matrix solve and closed forms", float(class_mismatch), "== 0",
              class_mismatch == 0),
        Check("special_rays_meet", "largest relative miss of the three traced rays at the "
              "Eq. 13/15 image point (both diagrams)", float(meet), "<= 1e-12",
              bool(meet <= 1e-12)),
        Check("pole", "z1 = f exactly: image at +inf, m = -inf from both routes, no "
              "RuntimeWarning", float(pole_ok), "== 1", bool(pole_ok)),
    ]

    # --- 4. answers from the numbers -------------------------------------------------------
    agree = all(c.passed for c in checks if c.name in
                ("eq13_vs_matrix", "eq15_vs_matrix", "rounding_bound"))
    answers = [
        ("Does the matrix simulation agree with the thin-lens theory (Eq. 13, Eq. 15)?",
         f"{'Yes' if agree else 'No'}: over {z1.size} object distances from 1 mm to 1 m the "
         f"largest relative difference is {rel_z2.max():.2g} for z2 (at z1 = "
         f"{z1[i_z2] * 1e3:.4g} mm) and {rel_m.max():.2g} for m (at z1 = "
         f"{z1[i_m] * 1e3:.4g} mm), i.e. at most {over_bound:.2g} × eps times the "
         f"conditioning 1 + |z1/(z1 − f)|: the differences are float64 rounding of 1/f, "
         f"largest next to the pole at z1 = f where the problem itself is ill-conditioned; "
         f"on the {n_well} distances where that conditioning is at most {MAX_COND:g} the "
         f"largest is {max(well_z2, well_m):.2g} (tolerance {TOL_REL:g}). "
         f"At z1 = f exactly both give z2 = {pole.z2}, m = {pole.m}."),
    ]
    for c in cases.values():
        answers.append((
            f"What image does the object at z1 = {c['z1_m'] * 1e3:g} mm form?",
            f"z2 = {c['z2_matrix_m'] * 1e3:.3f} mm ({'behind' if c['real'] else 'in front of'}"
            f" the lens), m = {c['m_matrix']:.4f}: {c['kind']}, "
            f"{'magnified' if c['magnified'] else 'reduced'} ×{abs(c['m_matrix']):.3f}. The "
            f"three special rays {'cross' if c['real'] else 'diverge; their back-extensions meet'}"
            f" at P2 to {c['special_rays_meet_rel']:.1g} (relative)."))
    answers.append((
        "How are real/virtual and upright/inverted related?",
        f"Of {z1.size} object distances, {n_real} give a real image and "
        f"{'all ' if real_inverted == n_real else ''}{real_inverted} of these are inverted "
        f"(m < 0); the other {z1.size - n_real} are virtual and {virtual_upright} of them "
        f"upright: "
        + ("real ⇔ inverted, virtual ⇔ upright, as m = −z2/z1 with z1 > 0 requires"
           if real_inverted == n_real and virtual_upright == z1.size - n_real else
           "the rule real ⇔ inverted, virtual ⇔ upright (m = −z2/z1, z1 > 0) FAILS here")
        + f". The switch is at z1 = f = {F * 1e3:g} mm, where z2 and m "
        f"jump through ±∞. The image is magnified (|m| > 1) for z1 from "
        f"{mag_z1.min() * 1e3:.3g} mm to {mag_z1.max() * 1e3:.4g} mm on this grid (theory: "
        f"0 < z1 < 2f = {2 * F * 1e3:g} mm), reduced beyond."))

    metrics = {
        "f_m": F, "object_height_m": Y1, "n_grid": int(z1.size),
        "z1_range_m": list(Z1_RANGE),
        "n_well_conditioned": n_well, "max_cond_judged": MAX_COND,
        "max_rel_diff_well_conditioned": max(well_z2, well_m),
        "z2_max_rel_diff": float(rel_z2.max()), "z2_max_rel_diff_at_z1_m": float(z1[i_z2]),
        "m_max_rel_diff": float(rel_m.max()), "m_max_rel_diff_at_z1_m": float(z1[i_m]),
        "max_diff_over_eps_cond": over_bound,
        "z2_median_rel_diff": float(np.median(rel_z2)),
        "n_real": n_real, "n_real_inverted": real_inverted,
        "n_virtual_upright": virtual_upright, "classification_mismatches": class_mismatch,
        "magnified_z1_range_m": [float(mag_z1.min()), float(mag_z1.max())],
        "pole": {"z2_matrix": pole.z2, "m_matrix": pole.m, "z2_eq13": pole_eq[0],
                 "m_eq15": pole_eq[1]},
        "cases": cases,
    }
    text = "\n\n".join(f"**{q}**\n\n{a}" for q, a in answers)
    write_text(out_dir / "answers.md", f"# {TITLE}\n\n{text}\n")
    effects = [{
        "label": "thin lens f = 100 mm, matrix solve + special rays",
        "engine": "paraxial (ABCD, float64)",
        "effects": {
            "paraxial_imaging": {"needed": True, "ran": True, "reason":
                                 "ideal thin lens: exact within the paraxial model"},
            "defocus": {"needed": False, "ran": False, "reason":
                        "no sensor: conjugate planes only"},
            "diffraction": {"needed": False, "ran": False, "reason": "geometric optics only"},
        },
    }]
    return PartResult(key=KEY, title=TITLE, metrics=metrics, checks=checks, figures=figures,
                      answers=answers, effects=effects, seconds=time.perf_counter() - t0)
