"""Motion primitives, primitive sets, their generators, the built-in library and file I/O."""

from .files import load_primitive_set, save_primitive_set
from .generators import car_set, turtle_set
from .library import BUILTIN_SETS, builtin_set
from .primitive import DEFAULT_SPACING, MotionPrimitive
from .primitive_set import PrimitiveSet

__all__ = [
    "BUILTIN_SETS",
    "DEFAULT_SPACING",
    "MotionPrimitive",
    "PrimitiveSet",
    "builtin_set",
    "car_set",
    "load_primitive_set",
    "resolve_primitive_set",
    "save_primitive_set",
    "turtle_set",
]


def resolve_primitive_set(spec: "str | PrimitiveSet") -> PrimitiveSet:
    """A built-in name or a file path (``.yaml``/``.yml``), or a set passed through."""
    import os

    if isinstance(spec, PrimitiveSet):
        return spec
    text = os.fspath(spec)
    if text.upper() in BUILTIN_SETS:
        return builtin_set(text)
    if text.lower().endswith((".yaml", ".yml")) or os.path.sep in text or os.path.exists(text):
        return load_primitive_set(text)
    return builtin_set(text)  # raises, listing the known names
