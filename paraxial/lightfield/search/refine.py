"""Refinement: each candidate's depth on a finer level, a second look at wide or lopsided
peaks, and the verdict (significant at detection or refinement, Bonferroni-safe)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .detect import significant
from .records import Candidate, Level
from .sweep import SplitSweeper

Scorer = Callable[[float], tuple[float, float]]

#: Uphill steps a parabola refinement may walk before it stops: a detection estimate is
#: within one detection step (<= 2 refinement steps) of its peak, 6 leaves a margin.
MAX_WALK = 6
#: With ``second_look``: a detection peak wider at half prominence than this many detection
#: depths of field, or lopsided beyond :data:`LOPSIDED`, is re-examined at level Z. A first
#: guess (a single picture's peak is about one depth of field wide), not yet measured on the
#: family; the option is off by default.
WIDE_DOF = 1.6
#: Larger over smaller half-width at half prominence beyond which a peak counts as lopsided.
LOPSIDED = 2.0
#: Half-length of a re-examination sweep, in detection depths of field around the peak.
REEXAMINE_HALF_DOF = 1.5


def parabola_refine(f: Scorer, d0: float, h: float) -> tuple[float, float, float]:
    """Three-point parabola around ``d0`` in steps of ``h``, walking uphill if needed.

    Returns the vertex distance, the vertex score and the noise of the central evaluation.
    """
    centre = d0
    for _ in range(MAX_WALK):
        (ym, _), (y0, s0), (yp, _) = f(centre - h), f(centre), f(centre + h)
        if y0 >= ym and y0 >= yp:
            den = ym - 2 * y0 + yp
            shift = 0.5 * (ym - yp) / den if den < 0 else 0.0
            d_hat = centre + float(np.clip(shift, -0.5, 0.5)) * h
            s_hat = y0 - 0.125 * (ym - yp) ** 2 / den if den < 0 else y0
            return d_hat, float(s_hat), s0
        centre = centre + h if yp > ym else centre - h
    y0, s0 = f(centre)
    return centre, y0, s0


def refine(c: Candidate, at_c: Scorer, at_b: Scorer, lc: Level, lb: Level, k_screen: float,
           has_model: bool) -> None:
    """Refine ``c`` at level C; where C does not see it above ``k_screen`` σ or its uphill walk
    leaves the peak's own basin, refine at level B instead (keeping B's grid estimate if even
    that walks out)."""
    d_b = c.distance
    c.distance, c.score, c.sd = parabola_refine(at_c, d_b, lc.step)
    c.depth_of_field, c.level = lc.depth_of_field, "C"
    if has_model and not (c.score > k_screen * c.sd and c.owns(c.distance)):
        d_r, s_r, sd_r = parabola_refine(at_b, d_b, lb.step / 2)
        if not c.owns(d_r):
            d_r, (s_r, sd_r) = d_b, at_b(d_b)
        c.distance, c.score, c.sd = d_r, s_r, sd_r
        c.depth_of_field, c.level, c.c_blind = lb.depth_of_field, "B", True


def needs_second_look(c: Candidate, lb: Level) -> bool:
    """Wider than :data:`WIDE_DOF` detection depths of field, or lopsided."""
    return c.width > WIDE_DOF * lb.depth_of_field or c.asymmetry > LOPSIDED


def reexamine(c: Candidate, sweeper: SplitSweeper, lz: Level, lb: Level,
              k: float) -> list[Candidate]:
    """Sweep a wide or lopsided peak at level Z (finer pixels, more rays) and return what Z
    shows there: two or more significant peaks replace it (split), one confirms it at Z's
    depth, none keeps it as it was."""
    half = REEXAMINE_HALF_DOF * lb.depth_of_field
    lo, hi = max(c.dip_left, c.distance - half), min(c.dip_right, c.distance + half)
    grid = np.arange(np.floor(lo / lz.step), np.ceil(hi / lz.step) + 1) * lz.step
    if grid.size < 5:
        return [c]
    curve = sweeper(grid)
    sig = curve.noise()
    peaks = [p for p in significant(curve.d, curve.score, sig, k) if c.owns(p.distance)]
    if not peaks:
        return [c]
    out = []
    for p in peaks:
        n = Candidate(p.distance, c.prominence, c.noise, c.dip_left, c.dip_right, c.region,
                      p.width, p.asymmetry, float(curve.score[p.index]), float(sig[p.index]),
                      lz.depth_of_field, "Z")
        n.prominence_final, n.noise_final = p.prominence, p.noise
        out.append(n)
    return out


def verify(cands: list[Candidate], k: float, at_c: Scorer) -> list[Candidate]:
    """Keep the candidates significant at detection, at refinement, or at re-examination.

    A candidate is kept when either level puts it more than ``k`` σ above its base; its
    level-C prominence is its height above the higher dip, measured only when detection alone
    does not decide. The weakest failing candidate is dropped first; its two dips merge into
    the lower one, which becomes the shared dip of its neighbours, and the test repeats.
    """
    alive = sorted(cands, key=lambda c: c.distance)
    while alive:
        z = []
        for c in alive:
            if c.level == "Z":
                z.append(max(c.z_final, c.z_detect))
                continue
            if c.z_detect > k or c.c_blind:      # C blind: only B can judge it
                z.append(c.z_detect)
                continue
            left, right = at_c(c.left), at_c(c.right)
            base = left if left[0] >= right[0] else right
            c.prominence_final = c.score - base[0]
            c.noise_final = float(np.hypot(c.sd, base[1]))
            z.append(max(c.z_final, c.z_detect))
        worst = int(np.argmin(z))
        if z[worst] > k:
            break
        gone = alive.pop(worst)
        lower = min(gone.left, gone.right, key=lambda d: at_c(d)[0])
        if 1 <= worst < len(alive):                # it had a neighbour on each side
            left_n, right_n = alive[worst - 1], alive[worst]
            if left_n.region == gone.region == right_n.region:
                left_n.right = right_n.left = lower
    return alive
