"""The planner's records: one :class:`Effect` verdict per name, gathered in an :class:`EffectPlan`.

What each effect measures is described in :mod:`paraxial.planning`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

EFFECT_NAMES: tuple[str, ...] = ("defocus", "occlusion", "vignetting", "diffraction", "color",
                                 "paraxial_error", "aberration")


@dataclass(frozen=True)
class Effect:
    """One effect's verdict.

    Attributes
    ----------
    name : str
    needed : bool
        Whether an engine must simulate it for this scene (magnitude above threshold).
    magnitude : float
        Its size in ``unit``.
    unit : str
    reason : str
        One sentence with the numbers behind the verdict.
    modelled : bool
        Whether the engines can simulate it at all.
    threshold : float or None
        The threshold ``magnitude`` was compared with.
    switched_off : bool
        True when :meth:`EffectPlan.without` forced it off (for A/B tests).
    """

    name: str
    needed: bool
    magnitude: float
    unit: str
    reason: str
    modelled: bool
    threshold: float | None = None
    switched_off: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class EffectPlan:
    """The effects a scene calls for (see the module notes).

    Attributes
    ----------
    effects : dict of str to Effect
        One entry per name in :data:`EFFECT_NAMES`.
    law : str
        The angle law the plan was made for.
    settings : dict
        Thresholds and wavelength used.
    """

    effects: dict[str, Effect]
    law: str = "aperture"
    settings: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [n for n in EFFECT_NAMES if n not in self.effects]
        if missing:
            raise ValueError(f"effects is missing {missing}")

    def needed(self, name: str) -> bool:
        """Whether effect ``name`` is needed (and not switched off)."""
        if name not in self.effects:
            raise ValueError(f"name must be one of {EFFECT_NAMES}, got {name!r}")
        return self.effects[name].needed

    def without(self, *names: str) -> EffectPlan:
        """A copy with the named effects switched off (``needed=False``), for A/B tests."""
        eff = dict(self.effects)
        for n in names:
            if n not in eff:
                raise ValueError(f"names must be among {EFFECT_NAMES}, got {n!r}")
            e = eff[n]
            eff[n] = dataclasses.replace(e, needed=False, switched_off=True,
                                         reason=e.reason + " [switched off]")
        return dataclasses.replace(self, effects=eff)

    @property
    def ran(self) -> list[str]:
        """Effects an engine honouring this plan simulates: needed and modelled."""
        return [n for n, e in self.effects.items() if e.needed and e.modelled]

    @property
    def warnings(self) -> list[str]:
        """Needed effects that no engine models, with their size."""
        return [f"{e.name} not modelled: {e.magnitude:.3g} {e.unit} "
                f"(threshold {e.threshold:.3g}) — {e.reason}"
                for e in self.effects.values() if e.needed and not e.modelled]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary: effects, law, settings, ran and warnings."""
        return {"law": self.law, "settings": dict(self.settings),
                "effects": {n: e.to_dict() for n, e in self.effects.items()},
                "ran": self.ran, "warnings": self.warnings}


__all__ = ["EFFECT_NAMES", "Effect", "EffectPlan"]
