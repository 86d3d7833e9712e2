"""Validated parameter files (TOML).

A stage declares a schema: for every key its unit, its admissible range in SI
units and a one-line description with the source of the value. Loading checks,
before any work is done, that no key is missing or unknown, that every value is
a number (or the declared type) inside its range, and names the offending
parameter in a one-line :class:`~pipeline.core.errors.ParameterError`. A length ten
to a thousand times above its range is reported as "looks like millimetres".

Tables in the TOML file become dotted keys (``[rim]`` ``width_m`` ->
``rim.width_m``).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.core.errors import ParameterError


@dataclass(frozen=True)
class Spec:
    """Declaration of one parameter.

    Attributes
    ----------
    unit
        SI unit as text (``"m"``, ``"Pa"``, ``"-"``).
    lo, hi
        Admissible closed range; ``None`` for unbounded.
    doc
        What it is and where the value comes from.
    kind
        ``float`` (default), ``int``, ``str`` or ``bool``.
    required
        If false, ``default`` is used when the key is absent.
    """

    unit: str
    lo: float | None = None
    hi: float | None = None
    doc: str = ""
    kind: type = float
    required: bool = True
    default: Any = None


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested tables to dotted keys."""
    out: dict[str, Any] = {}
    for k, v in tree.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; syntax errors become ``ParameterError``."""
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"{path}: parameter file not found")
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from exc


def validate(
    values: Mapping[str, Any], schema: Mapping[str, Spec], source: str = "parameters"
) -> dict[str, Any]:
    """Check flat ``values`` against ``schema``; return the validated values.

    Raises
    ------
    ParameterError
        naming the first missing, unknown, mistyped or out-of-range key.
    """
    unknown = sorted(set(values) - set(schema))
    if unknown:
        raise ParameterError(
            f"{source}: unknown parameter {unknown[0]!r} (known: {', '.join(sorted(schema))})"
        )
    out: dict[str, Any] = {}
    for key, spec in schema.items():
        if key not in values:
            if spec.required:
                raise ParameterError(
                    f"{source}: missing parameter {key!r} [{spec.unit}]: {spec.doc}"
                )
            out[key] = spec.default
            continue
        v = values[key]
        if spec.kind in (float, int):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParameterError(f"{source}: {key} = {v!r} is not a number [{spec.unit}]")
            if spec.kind is int and not float(v).is_integer():
                raise ParameterError(f"{source}: {key} = {v!r} must be an integer")
            v = spec.kind(v)
            if not math.isfinite(v):
                raise ParameterError(f"{source}: {key} = {v!r} is not finite")
            if spec.lo is not None and v < spec.lo or spec.hi is not None and v > spec.hi:
                hint = ""
                if (
                    spec.unit == "m"
                    and spec.hi is not None
                    and 10 * spec.hi <= v <= 1000 * max(spec.hi, 1e-12) * 1.01
                ):
                    hint = " (looks like millimetres; lengths are in metres)"
                raise ParameterError(
                    f"{source}: {key} = {v} {spec.unit} is outside "
                    f"[{spec.lo}, {spec.hi}] {spec.unit}{hint}"
                )
        elif not isinstance(v, spec.kind):
            raise ParameterError(f"{source}: {key} = {v!r} must be of type {spec.kind.__name__}")
        out[key] = v
    return out


def load(path: str | Path, schema: Mapping[str, Spec]) -> dict[str, Any]:
    """Read, flatten and validate a parameter file against ``schema``."""
    return validate(flatten(read_toml(path)), schema, source=str(path))
