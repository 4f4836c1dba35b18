"""Reading a robot footprint as users write one: inline, or from a file.

Inline, the command line's ``--footprint "x1,y1;x2,y2;..."``. In a file (YAML or JSON), either
a list of ``[x, y]`` pairs, or a mapping whose ``footprint`` is such a list, or nav2's costmap
parameter style, where it is a string holding the list: ``footprint: "[[0.3, 0.3], ...]"``.
Coordinates are metres in the robot's frame, x forward, y left.
"""

from __future__ import annotations

import os

from ._yamlfile import input_path, parse_yaml, read_yaml, short_repr
from .errors import InvalidInputError
from .robot import Robot

__all__ = ["MAX_FOOTPRINT_FILE_BYTES", "footprint_robot", "parse_footprint", "read_footprint"]

#: Largest footprint file read, in bytes, checked before parsing: the 256 vertices a footprint
#: may have take about 10 KB, and parsing 22 MB of YAML would take minutes and gigabytes.
MAX_FOOTPRINT_FILE_BYTES = 256 * 2**10


def parse_footprint(text: str) -> Robot:
    """The polygon robot of ``"x1,y1;x2,y2;..."`` (at least three vertices).

    Raises
    ------
    InvalidInputError
        Naming the vertex that is not two numbers, or what makes the polygon unusable.

    Examples
    --------
    >>> parse_footprint("-0.3,-0.3; 0.9,-0.3; 0.9,0.3; -0.3,0.3").reach.__round__(4)
    0.9487
    """
    vertices = []
    for i, part in enumerate(p for p in str(text).split(";") if p.strip()):
        fields = [f.strip() for f in part.split(",")]
        try:
            if len(fields) != 2:
                raise ValueError
            vertices.append([float(fields[0]), float(fields[1])])
        except ValueError:
            raise InvalidInputError(
                f"footprint vertex {i} {part.strip()!r} must be two numbers x,y (vertices separated by ';')"
            ) from None
    return Robot.polygon(vertices)


def read_footprint(path: str | os.PathLike) -> Robot:
    """The polygon robot a footprint file describes (see the module's formats).

    Raises
    ------
    InvalidInputError
        If the file is missing, not a regular file, larger than :data:`MAX_FOOTPRINT_FILE_BYTES`,
        not YAML/JSON, or holds no usable footprint; the message names the file.
    """
    p = input_path(path, "footprint file", InvalidInputError)
    doc = read_yaml(
        p,
        "footprint file",
        InvalidInputError,
        limit=MAX_FOOTPRINT_FILE_BYTES,
        limit_name="MAX_FOOTPRINT_FILE_BYTES",
    )
    if isinstance(doc, dict):
        if "footprint" not in doc:
            raise InvalidInputError(f"{p}: expected a 'footprint' field or a list of [x, y] vertices")
        doc = doc["footprint"]
    if isinstance(doc, str):  # nav2's parameter style: the list written as a string
        doc = parse_yaml(doc, f"{p}: field 'footprint'", InvalidInputError)
    if not isinstance(doc, list):
        raise InvalidInputError(
            f"{p}: the footprint must be a list of [x, y] vertices, got {short_repr(doc)}"
        )
    try:
        return Robot.polygon(doc)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{p}: {exc}") from None


def footprint_robot(spec: str) -> Robot:
    """``spec`` as inline vertices when it has commas (and names no file), else as a file."""
    if "," in spec and not os.path.isfile(spec):
        return parse_footprint(spec)
    return read_footprint(spec)
