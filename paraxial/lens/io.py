"""Plain-text and JSON files for :class:`~paraxial.lens.prescription.Prescription`.

Text format (``.lens`` or any suffix but ``.json``): ``#`` starts a comment; header lines
``key: value`` for ``name``, ``citation``, ``object_index``, ``object_abbe`` and ``units``
(``m`` default, or ``mm``); then one surface per line,

    radius  thickness  index  abbe  semi_aperture  [stop]

with ``inf`` for a flat surface or no clear-aperture limit and ``-`` for no Abbe number.
JSON: an object with the same header keys and ``"surfaces"``, a list of objects with keys
``radius``, ``thickness``, ``index``, ``abbe`` (or null), ``semi_aperture`` and ``stop``;
``"inf"`` (or null for ``radius`` / ``semi_aperture``) stands for infinity.

Errors name the file, the line or surface and the field, e.g. ``"lens.txt line 7: index
must be > 0, got -1.5"``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from ..atomic import write_text
from .prescription import Prescription, Surface

_UNITS = {"m": 1.0, "mm": 1e-3}
_FIELDS = ("radius", "thickness", "index", "abbe", "semi_aperture")
_LENGTHS = ("radius", "thickness", "semi_aperture")


def _number(where: str, field: str, text: object, *, none_ok: bool = False,
            inf_ok: bool = False) -> float | None:
    """``text`` as a float; ``None``/``"-"`` is ``None`` when ``none_ok``, null is ``inf``
    when ``inf_ok`` (JSON); ``"inf"`` needs ``inf_ok``."""
    if text is None or text == "-":
        if none_ok:
            return None
        if inf_ok and text is None:
            return math.inf
        raise ValueError(f"{where}: {field} is missing")
    if isinstance(text, bool) or not isinstance(text, int | float | str):
        raise ValueError(f"{where}: {field} must be a number, got {text!r}")
    if isinstance(text, int | float):
        value = float(text)
    else:
        try:
            value = float(text.strip())
        except ValueError:
            raise ValueError(f"{where}: {field} must be a number, got {text!r}") from None
    if math.isnan(value) or (math.isinf(value) and not inf_ok):
        raise ValueError(f"{where}: {field} must be finite, got {text!r}")
    return value


def _surface(where: str, values: dict[str, Any], scale: float) -> Surface:
    radius = _number(where, "radius", values.get("radius"), inf_ok=True)
    kw: dict[str, Any] = {
        "radius": radius,
        "thickness": _number(where, "thickness", values.get("thickness")),
        "index": _number(where, "index", values.get("index")),
        "abbe": _number(where, "abbe", values.get("abbe"), none_ok=True),
        "semi_aperture": _number(where, "semi_aperture", values.get("semi_aperture"),
                                 inf_ok=True),
        "stop": values.get("stop", False),
    }
    for key in _LENGTHS:
        kw[key] = kw[key] * scale
    try:
        return Surface(**kw)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from None


def _header(where: str, meta: dict[str, Any]) -> tuple[dict[str, Any], float]:
    unknown = set(meta) - {"name", "citation", "object_index", "object_abbe", "units",
                           "surfaces"}
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {sorted(unknown)}")
    units = str(meta.get("units", "m")).strip()
    if units not in _UNITS:
        raise ValueError(f"{where}: units must be one of {sorted(_UNITS)}, got {units!r}")
    out: dict[str, Any] = {"name": str(meta.get("name", "")),
                           "citation": str(meta.get("citation", ""))}
    if "object_index" in meta:
        out["object_index"] = _number(where, "object_index", meta["object_index"])
    if "object_abbe" in meta:
        out["object_abbe"] = _number(where, "object_abbe", meta["object_abbe"], none_ok=True)
    return out, _UNITS[units]


def _build(where: str, header: dict[str, Any], surfaces: list[Surface]) -> Prescription:
    try:
        return Prescription(tuple(surfaces), **header)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from None


def parse_text(text: str, source: str = "<text>") -> Prescription:
    """Parse the text format (see the module notes); ``source`` names it in errors."""
    meta: dict[str, Any] = {}
    rows: list[tuple[int, list[str]]] = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        key, sep, value = line.partition(":")
        if sep and not rows and key.strip().isidentifier():
            meta[key.strip()] = value.strip()
            continue
        rows.append((lineno, line.split()))
    header, scale = _header(source, meta)
    surfaces = []
    for lineno, cols in rows:
        where = f"{source} line {lineno}"
        stop = len(cols) == 6 and cols[5].lower() == "stop"
        if len(cols) not in (5, 6) or (len(cols) == 6 and not stop):
            raise ValueError(f"{where}: expected 'radius thickness index abbe semi_aperture "
                             f"[stop]', got {' '.join(cols)!r}")
        values: dict[str, Any] = dict(zip(_FIELDS, cols, strict=False))
        values["stop"] = stop
        surfaces.append(_surface(where, values, scale))
    return _build(source, header, surfaces)


def parse_json(text: str, source: str = "<json>") -> Prescription:
    """Parse the JSON format (see the module notes); ``source`` names it in errors."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{source}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{source}: expected a JSON object, got {type(data).__name__}")
    header, scale = _header(source, data)
    rows = data.get("surfaces")
    if not isinstance(rows, list):
        raise ValueError(f"{source}: 'surfaces' must be a list of surface objects")
    surfaces = []
    for i, row in enumerate(rows):
        where = f"{source} surface {i}"
        if not isinstance(row, dict):
            raise ValueError(f"{where}: expected an object, got {type(row).__name__}")
        unknown = set(row) - {*_FIELDS, "stop"}
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {sorted(unknown)}")
        surfaces.append(_surface(where, row, scale))
    return _build(source, header, surfaces)


def _fmt(x: float | None) -> str:
    if x is None:
        return "-"
    return "inf" if math.isinf(x) else repr(float(x))


def to_text(p: Prescription) -> str:
    """The prescription in the text format (metres, full precision; round-trips exactly)."""
    lines = [f"name: {p.name}", f"citation: {p.citation}", f"object_index: {p.object_index!r}"]
    if p.object_abbe is not None:
        lines.append(f"object_abbe: {p.object_abbe!r}")
    lines += ["units: m", "# radius thickness index abbe semi_aperture [stop]"]
    for s in p.surfaces:
        cols = [_fmt(s.radius), _fmt(s.thickness), _fmt(s.index), _fmt(s.abbe),
                _fmt(s.semi_aperture)] + (["stop"] if s.stop else [])
        lines.append(" ".join(cols))
    return "\n".join(lines) + "\n"


def to_json(p: Prescription) -> str:
    """The prescription as JSON (metres; ``"inf"`` for infinities)."""
    def num(x: float | None) -> float | str | None:
        return None if x is None else ("inf" if math.isinf(x) else float(x))

    data = {"name": p.name, "citation": p.citation, "object_index": p.object_index,
            "object_abbe": p.object_abbe, "units": "m",
            "surfaces": [{"radius": num(s.radius), "thickness": s.thickness, "index": s.index,
                          "abbe": num(s.abbe), "semi_aperture": num(s.semi_aperture),
                          "stop": s.stop} for s in p.surfaces]}
    return json.dumps(data, indent=2) + "\n"


def load(path: str | os.PathLike[str]) -> Prescription:
    """Read a prescription file: JSON for a ``.json`` suffix, the text format otherwise."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    return parse_json(text, str(path)) if path.suffix.lower() == ".json" else \
        parse_text(text, str(path))


def save(p: Prescription, path: str | os.PathLike[str]) -> Path:
    """Write ``p`` atomically: JSON for a ``.json`` suffix, the text format otherwise."""
    if not isinstance(p, Prescription):
        raise TypeError(f"p must be a Prescription, got {type(p).__name__}")
    path = Path(path)
    return write_text(path, to_json(p) if path.suffix.lower() == ".json" else to_text(p))
