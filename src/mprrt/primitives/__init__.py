"""Motion primitives, primitive sets, their generators, the built-in library and file I/O."""

import os

from ..errors import PrimitiveError
from .files import load_primitive_set, save_primitive_set
from .generators import car_set, turtle_set
from .lattice_checks import check_resolution, rescaled
from .lattice_generator import generate_lattice, lattice_directions, turning_radii
from .library import BUILTIN_SETS, builtin_set
from .nav2 import load_nav2_lattice, save_nav2_lattice
from .primitive import DEFAULT_SPACING, MotionPrimitive
from .primitive_set import PrimitiveSet
from .sbpl import load_sbpl_mprim, save_sbpl_mprim

__all__ = [
    "BUILTIN_SETS",
    "DEFAULT_SPACING",
    "MotionPrimitive",
    "PrimitiveSet",
    "builtin_set",
    "car_set",
    "check_resolution",
    "generate_lattice",
    "lattice_directions",
    "load_nav2_lattice",
    "load_primitive_set",
    "load_sbpl_mprim",
    "rescaled",
    "resolve_primitive_set",
    "save_nav2_lattice",
    "save_primitive_set",
    "save_sbpl_mprim",
    "turning_radii",
    "turtle_set",
]


def resolve_primitive_set(spec: "str | os.PathLike[str] | PrimitiveSet") -> PrimitiveSet:
    """A built-in name or a file path (``.yaml``/``.yml``, nav2 ``.json``, SBPL ``.mprim``), or a
    set passed through.

    Raises
    ------
    mprrt.errors.PrimitiveError
        If ``spec`` is none of these (the message lists the built-in names), or the file is
        missing or malformed.
    """
    if isinstance(spec, PrimitiveSet):
        return spec
    if not isinstance(spec, (str, os.PathLike)) or not isinstance(os.fspath(spec), str):
        raise PrimitiveError(
            "primitives must be a built-in set name, a .yaml, .json or .mprim file path (str or "
            f"os.PathLike) or a PrimitiveSet, got {type(spec).__name__}"
        )
    text = os.fspath(spec)
    if text.upper() in BUILTIN_SETS:
        return builtin_set(text)
    if (
        text.lower().endswith((".yaml", ".yml", ".json", ".mprim"))
        or os.path.sep in text
        or os.path.exists(text)
    ):
        return load_primitive_set(text)
    return builtin_set(text)  # raises, listing the known names
