"""Strict JSON, as every JSON file the project reads must be: no ``NaN`` or ``Infinity``, every
number within the float range, no key twice in an object, nesting at most
:data:`mprrt._yamlfile.MAX_DEPTH` deep."""

from __future__ import annotations

import json
import math

from ._yamlfile import MAX_DEPTH, check_depth, short_repr


def parse_json(text: str, source: str, error: type[Exception]) -> object:
    """``text`` parsed strictly; anything else raises ``error`` naming ``source``."""
    try:
        doc = json.loads(
            text,
            parse_constant=_refuse_constant,
            parse_float=_finite_float,
            parse_int=_int,
            object_pairs_hook=_unique_keys,
        )
    except json.JSONDecodeError as exc:
        raise error(f"{source}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except ValueError as exc:  # from the number hooks, or an integer of over 4300 digits
        raise error(f"{source}: not valid JSON ({exc})") from None
    except RecursionError:
        raise error(f"{source}: nested deeper than {MAX_DEPTH} levels") from None
    check_depth(doc, source, error)
    return doc


def _unique_keys(pairs: list[tuple[str, object]]) -> dict:
    doc = dict(pairs)
    if len(doc) < len(pairs):  # json.loads would keep the last of two equal keys without a word
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise ValueError(f"duplicate key {short_repr(key)}")
            seen.add(key)
    return doc


def _refuse_constant(name: str) -> float:
    raise ValueError(f"{name} is not a JSON number")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"number {text[:40]} is out of the float range")
    return value


def _int(text: str) -> int:
    value = int(text)
    if abs(value) >= 2**1024:  # every number in the formats is read as a float or a small index
        raise ValueError(f"integer {text[:40]}... is out of the float range")
    return value
