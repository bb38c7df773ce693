"""The verdict: which level-C features and which detection candidates are pictures.

Level C's curves (:func:`.refine.resolve`) are joined where their stretches meet
(:func:`stretches`); their significant features (:func:`.refine.features`) are pictures, and a
detection candidate that none of them is the picture of is kept at detection's depth where
it is significant there on its own.
"""

from __future__ import annotations

from collections.abc import Callable

from .records import Candidate, Level
from .refine import MERGE_DOF, features
from .sweep import SplitCurve
from .texture import TextureDifference

#: A level-C feature within this many detection depths of field of a detection candidate's
#: vertex is that candidate's picture (:func:`verdict`); a candidate with none (nor one at
#: its dips) is kept at detection's depth when it is significant there. Set a priori: its
#: own picture lies within the depth-error target (0.25) of the vertex, a pair that
#: detection blends within half their spacing (at most ~0.5), and 0.75 leaves a quarter of
#: slack. Any feature of the candidate's stretch counted before: check seeds 1365 and 1598
#: lost 55σ and 43σ detections to a neighbour's feature 0.9 and 1.2 depths of field away.
SHOWN_DOF = 0.75


def stretches(curves: list[SplitCurve], step: float) -> list[SplitCurve]:
    """Level-C curves that overlap or lie within one ``step`` (m) of each other joined into
    one, each sample once: a picture at the end of one candidate's stretch and the start of
    the next is a maximum of neither alone."""
    out: list[SplitCurve] = []
    for c in sorted(curves, key=lambda q: float(q.d[0])):
        if out and c.d[0] <= out[-1].d[-1] + step * (1 + 1e-6):
            both = out[-1].join(c)
            keep = both.distinct(step / 8)
            out[-1] = SplitCurve(both.d[keep], both.score[keep], both.delta[keep],
                                 both.model_sd[keep])
        else:
            out.append(c)
    return out


def verdict(looked: list[tuple[Candidate, SplitCurve | None]], k: float, lc: Level,
            lb: Level, difference: Callable[[float, float], TextureDifference] | None = None
            ) -> list[Candidate]:
    """The pictures: the level-C features significant at ``k`` of every stretch level C swept
    (:func:`stretches`), each with the candidate whose stretch holds it; a candidate no
    feature is the picture of (none within :data:`SHOWN_DOF` of its vertex or at its dips,
    :func:`_accounts_for`: a neighbour's feature in its stretch is not its own), or that
    level C did not look at, is kept at level B, at its detection vertex, when its
    detection prominence alone exceeds ``k``, and dropped otherwise. ``difference`` is the
    texture test :func:`features` tells notches from pairs by."""
    out: list[Candidate] = []
    swept = [(c, curve) for c, curve in looked if curve is not None]
    shown: set[int] = set()                     # id() of the candidates a feature is of
    for run in stretches([curve for _, curve in swept], lc.step):
        for f in features(run, run.noise(), k, lc.depth_of_field, difference):
            # a picture that shows as a dip at detection too sits right at a candidate's dip,
            # so the first stretch holding it names it
            c = next(c for c, curve in swept
                     if curve.d[0] - lc.step <= f.distance <= curve.d[-1] + lc.step)
            shown.update(id(q) for q, _ in swept if _accounts_for(f.distance, q, lb))
            n = Candidate(f.distance, c.prominence, c.noise, c.dip_left, c.dip_right, c.region,
                          f.score, f.noise, lc.depth_of_field, "C",
                          half_widths=c.half_widths, support=c.support)
            n.prominence_final, n.noise_final, n.kind = f.prominence, f.noise, f.kind
            out.append(n)
    for c, curve in looked:
        if id(c) in shown or not c.z_detect > k:
            continue
        c.depth_of_field, c.level, c.c_blind = lb.depth_of_field, "B", curve is not None
        out.append(c)
    return _distinct(out, MERGE_DOF * lc.depth_of_field)


def _accounts_for(x: float, c: Candidate, lb: Level) -> bool:
    """Whether a level-C feature at ``x`` (m) is detection candidate ``c``'s own picture:
    within :data:`SHOWN_DOF` detection depths of field of its vertex, or within one
    detection step of one of its dips (a picture that shows as a dip at detection too, the
    candidate one of its flanks)."""
    return (abs(x - c.distance) <= SHOWN_DOF * lb.depth_of_field
            or min(abs(x - c.dip_left), abs(x - c.dip_right)) <= lb.step)


def _distinct(cands: list[Candidate], gap: float) -> list[Candidate]:
    """``cands`` sorted by distance, of any two level-C ones closer than ``gap`` (m) only the
    more significant (neighbouring stretches share their end samples)."""
    out: list[Candidate] = []
    for c in sorted(cands, key=lambda q: q.distance):
        last = out[-1] if out else None
        if last is not None and last.level == c.level == "C" and c.distance - last.distance < gap:
            if c.z_final > last.z_final:
                out[-1] = c
            continue
        out.append(c)
    return out
