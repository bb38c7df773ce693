"""What a real capture holds beside its pictures, for :func:`paraxial.lightfield.synthesize`:
a picture's rays tilted by an exit pupil and clipped by vignetting, stray light, positions
on a lenslet grid (paraxial/lightfield/family.py says why each).
"""

from __future__ import annotations

import numpy as np

from ..bundle import RayBundle
from ..limits import Limits

#: Most redraws of a vignetted picture's clipped rays before
#: :func:`paraxial.lightfield.synthesize` gives up.
VIGNETTE_ROUNDS = 60


def vignetted(rgba: np.ndarray, w: float, m: int, a: float, law: str,
              offset: tuple[float, float], gen: np.random.Generator, inv_pupil: float,
              acceptance: float | None, label: str, limits: Limits | None) -> RayBundle:
    """``m`` rays of one picture whose slopes are tilted by ``−position·inv_pupil`` and kept
    only where ``|θ| ≤ acceptance`` (the clipped ones redrawn: each kept ray is a draw of the
    clipped law)."""
    from ..rays import img2rays

    parts: list[RayBundle] = []
    kept = drawn = 0
    for _ in range(VIGNETTE_ROUNDS):
        want = m - kept
        if want <= 0:
            break
        rate = kept / drawn if drawn else 1.0          # the clip's pass rate so far
        draw = int(min(want / max(rate, 1e-3) * 1.1 + 64, 4 * m + 64))
        b = img2rays(rgba, w, draw, a, rng=gen, law=law, offset=offset, limits=limits)
        tx = b.theta_x - b.x * b.x.dtype.type(inv_pupil)
        ty = b.theta_y - b.y * b.y.dtype.type(inv_pupil)
        ok = (np.ones(draw, dtype=bool) if acceptance is None
              else tx.astype(np.float64) ** 2 + ty.astype(np.float64) ** 2 <= acceptance ** 2)
        idx = np.flatnonzero(ok)[:want]
        col = b.color if b.color is not None else np.full((3, draw), 1.0 / 3.0, np.float32)
        parts.append(RayBundle._unchecked(b.x[idx], b.y[idx], tx[idx], ty[idx], col[:, idx]))
        kept += idx.size
        drawn += draw
    if kept < m:
        raise ValueError(f"acceptance={acceptance!r} keeps too few rays of {label} "
                         f"(slope tilt {-inv_pupil!r} rad/m): {kept} of {m} after "
                         f"{VIGNETTE_ROUNDS} redraws")
    return parts[0] if len(parts) == 1 else RayBundle.concatenate(parts)


def stray(n: int, gen: np.random.Generator, spread: float, slope: float) -> RayBundle:
    """``n`` stray rays: Gaussian positions (``spread`` m per axis), slopes uniform over the
    disk of radius ``slope``, grey."""
    x = gen.standard_normal(n) * spread
    y = gen.standard_normal(n) * spread
    r = slope * np.sqrt(gen.random(n))
    phi = gen.uniform(0.0, 2 * np.pi, n)
    f32 = np.float32
    return RayBundle._unchecked(x.astype(f32), y.astype(f32), (r * np.cos(phi)).astype(f32),
                                (r * np.sin(phi)).astype(f32),
                                np.full((3, n), 1.0 / 3.0, dtype=f32))


def snap(v: np.ndarray, pitch: float) -> np.ndarray:
    """Positions ``v`` (m) moved to the centre of their cell of a grid of ``pitch`` (m)."""
    return ((np.floor(v.astype(np.float64) / pitch) + 0.5) * pitch).astype(np.float32)
