"""Level C's tails: where it sweeps beyond the candidates' spans, and how far.

A fainter picture can hide on the flank of a brighter one, where detection still stood above
zero but found no peak of its own. Level C sweeps those flanks (the *tails*), up to
:data:`TAIL_REACH_DOF` from a candidate's span, and on past that while its curve still
rises there. The grid every level-C sweep shares is here too (:func:`grid`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .detect import merge_spans
from .records import Candidate, Level
from .sweep import SplitCurve

#: How far (detection depths of field) beyond a candidate's span level C sweeps the flanks
#: where detection still stood above zero (the tails of :func:`~.refine.resolve`). A round bound:
#: under narrow cones a bright picture's detection curve still stood at half or more of its
#: peak significance 1-1.5 depths of field away (tuning seed 1008), enough to hide a fainter
#: picture, while unbounded tails would sweep the whole range of such fields at 200² px.
TAIL_REACH_DOF = 2.0
#: How far (detection depths of field) a tail is extended at a time, again while its end
#: still rises and stands above the detection threshold (:func:`extend_rising`): a maximum
#: lies beyond :data:`TAIL_REACH_DOF`. Half of one, as detection extends a stretch by half a
#: survey depth of field (:func:`~.detect.sweep_regions`). Fresh check seed 2679 showed the
#: case: a 32 %-share picture 2.2 detection DoF past its candidate's span, merged at level B
#: into a shoulder of a brighter complex, whose tail ended at 30σ still rising and was not
#: found (the naive sweep found it).
TAIL_EXTEND_DOF = 0.5


def sweep_tails(active: list[tuple[float, float]], spans: list[tuple[float, float]],
                curves: list[SplitCurve], sweep: Callable[[NDArray], SplitCurve], lb: Level,
                lc: Level, k: float) -> list[tuple[Candidate, SplitCurve]]:
    """Level-C curves of the tails: the parts (m) of detection's ``active`` stretches outside
    every candidate's span in ``spans`` and within :data:`TAIL_REACH_DOF` detection depths
    of field of one, each swept on where it still rises above ``k`` σ
    (:func:`extend_rising`, :data:`TAIL_EXTEND_DOF` at a time, within its active stretch and
    short of the samples of ``curves``, the level-C curves already made). Each comes back
    as a candidate of zero prominence (region ``-2``) with its curve."""
    reach = TAIL_REACH_DOF * lb.depth_of_field
    near = merge_spans([(max(lo, a - reach), min(hi, b + reach)) for lo, hi in active
                        for a, b in spans if a - reach < hi and b + reach > lo], 0.0,
                       (-np.inf, np.inf))
    taken = {int(i) for curve in curves for i in np.round(curve.d / lc.step)}
    n_ext = int(np.ceil(TAIL_EXTEND_DOF * lb.depth_of_field / lc.step))
    out = []
    for lo, hi in tails(near, spans, lc.step):
        t = Candidate((lo + hi) / 2, 0.0, 1.0, lo - lc.step, hi + lc.step, -2)
        curve = extend_rising(sweep(grid(lo, hi, lc.step)), sweep, lc.step, k, taken,
                              _enclosing(active, lo, hi), n_ext)
        taken.update(int(i) for i in np.round(curve.d / lc.step))
        out.append((t, curve))
    return out


def tails(active: list[tuple[float, float]], covered: list[tuple[float, float]],
          step: float) -> list[tuple[float, float]]:
    """The parts (m) of the ``active`` stretches outside every ``covered`` one, at least one
    ``step`` long."""
    out = []
    for lo, hi in active:
        cuts = sorted((max(lo, a), min(hi, b)) for a, b in covered if a < hi and b > lo)
        start = lo
        for a, b in cuts:
            if a - start >= step:
                out.append((start, a))
            start = max(start, b)
        if hi - start >= step:
            out.append((start, hi))
    return out


def grid(lo: float, hi: float, step: float) -> NDArray:
    """Multiples of ``step`` (m) covering ``[lo, hi]``: every sweep of a level shares them."""
    return np.arange(np.floor(lo / step), np.ceil(hi / step) + 1) * step


def extend_rising(curve: SplitCurve, sweep: Callable[[NDArray], SplitCurve], step: float,
                  k: float, taken: set[int], limits: tuple[float, float],
                  n_ext: int) -> SplitCurve:
    """``curve`` (on multiples of ``step``, m) with ``n_ext`` more samples swept past each end
    that stands above ``k`` σ and above the sample inside it, again while that holds: the
    curve is still rising there, so a maximum lies beyond. Never into a sample of ``taken``
    (swept by another curve, which covers what lies there) nor past ``limits`` (m)."""
    if n_ext < 1:
        return curve
    while curve.d.size >= 2:
        s, sig = curve.score, curve.noise()
        new: list[int] = []
        for edge, inner, side in ((0, 1, -1), (-1, -2, 1)):
            if not (s[edge] > k * sig[edge] and s[edge] > s[inner]):
                continue
            first = round(float(curve.d[edge]) / step)
            for j in range(1, n_ext + 1):
                i = first + side * j
                if i in taken or not limits[0] <= i * step <= limits[1]:
                    break
                new.append(i)
        if not new:
            break
        curve = curve.join(sweep(np.array(new, dtype=np.float64) * step))
    return curve


def _enclosing(spans: list[tuple[float, float]], lo: float, hi: float) -> tuple[float, float]:
    """The union (m) of the ``spans`` that overlap ``[lo, hi]``, and that stretch itself."""
    over = [(a, b) for a, b in spans if a <= hi and b >= lo]
    return min([lo, *(a for a, _ in over)]), max([hi, *(b for _, b in over)])
