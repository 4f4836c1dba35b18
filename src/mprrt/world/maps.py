"""Map files: the project's YAML format, the paper's raw vertex lists, and the built-in mazes.

The YAML format::

    name: maze_small            # optional
    bounds: [-10, 10, -10, 10]  # xmin, xmax, ymin, ymax
    walls:                      # optional: each polyline thickened by half_width on each side
      - points: [[-10, -10], [-10, 10], [0, 10]]
        half_width: 0.1
    polygons:                   # optional: solid obstacles, vertices in order
      - [[1, 1], [2, 1], [2, 2]]
    start: [-8, -8, 0]          # optional default start: x, y, heading (radians)
    goal: [8, -8]               # optional default goal: x, y, or x, y, heading
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from .._atomic import atomic_write_text
from .._yamlfile import read_yaml
from ..errors import InvalidInputError, MapFormatError
from .world import Wall, World

__all__ = ["BUILTIN_MAPS", "load_map", "load_vertex_file", "map_from_dict", "save_map"]

#: Built-in maps shipped as package data: name -> description.
BUILTIN_MAPS = {
    "maze_small": "the paper's small maze, 20 x 20, walls 0.2 thick",
    "maze_large": "the paper's large maze, 30 x 30, walls 0.02 thick",
}

_FIELDS = {"name", "bounds", "walls", "polygons", "start", "goal"}


def _field_error(source: str, field: str, exc: Exception) -> MapFormatError:
    msg = str(exc)
    return MapFormatError(f"{source}: field '{field}': {msg}")


def map_from_dict(doc: object, source: str, default_name: str = "map") -> World:
    """Build a :class:`World` from a parsed map document; errors name ``source`` and the field."""
    if not isinstance(doc, dict):
        raise MapFormatError(f"{source}: expected a mapping with at least 'bounds'")
    unknown = sorted(set(doc) - _FIELDS)
    if unknown:
        raise MapFormatError(f"{source}: unknown field(s) {unknown}; known fields are {sorted(_FIELDS)}")
    if "bounds" not in doc:
        raise MapFormatError(f"{source}: missing field 'bounds' ([xmin, xmax, ymin, ymax])")
    walls = []
    raw_walls = doc.get("walls") or []
    if not isinstance(raw_walls, list):
        raise MapFormatError(f"{source}: field 'walls' must be a list of {{points, half_width}}")
    for i, w in enumerate(raw_walls):
        where = f"walls[{i}]"
        if not isinstance(w, dict) or "points" not in w or "half_width" not in w:
            raise MapFormatError(
                f"{source}: field '{where}' must be a mapping with 'points' and 'half_width'"
            )
        extra = sorted(set(w) - {"points", "half_width"})
        if extra:
            raise MapFormatError(f"{source}: field '{where}' has unknown key(s) {extra}")
        try:
            walls.append(Wall(w["points"], w["half_width"]))
        except MapFormatError as exc:
            raise _field_error(source, where, exc) from None
    polygons = doc.get("polygons") or []
    if not isinstance(polygons, list):
        raise MapFormatError(f"{source}: field 'polygons' must be a list of vertex lists")
    try:
        return World(
            doc["bounds"],
            walls,
            polygons,
            name=str(doc.get("name", default_name)),
            start=doc.get("start"),
            goal=doc.get("goal"),
        )
    except MapFormatError as exc:
        raise MapFormatError(f"{source}: {exc}") from None


def load_vertex_file(path: str | os.PathLike, half_width: float, *, name: str | None = None) -> World:
    """Load the paper's raw maze format: one ``x y`` vertex per line, read as a closed polyline.

    Parameters
    ----------
    path : path-like
    half_width : float
        Wall half-width (the paper uses 0.1 for the small maze and 0.01 for the large one).
    name : str, optional
        Defaults to the file's stem.

    Returns
    -------
    World
        Bounds are the vertices' bounding box; no default start or goal.
    """
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise MapFormatError(f"{p}: cannot read map file ({exc.strerror})") from None
    rows = []
    for lineno, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        parts = text.replace(",", " ").split()
        try:
            xy = [float(v) for v in parts]
        except ValueError:
            xy = []
        if len(xy) != 2 or not np.all(np.isfinite(xy)):
            raise MapFormatError(f"{p}: line {lineno}: expected two finite numbers 'x y', got {line!r}")
        rows.append(xy)
    if len(rows) < 2:
        raise MapFormatError(f"{p}: needs at least 2 vertices, found {len(rows)}")
    pts = np.array([*rows, rows[0]])
    bounds = [pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max()]
    try:
        return World(bounds, [Wall(pts, half_width)], name=name or p.stem)
    except MapFormatError as exc:
        raise MapFormatError(f"{p}: {exc}") from None


def load_map(spec: str | os.PathLike, *, half_width: float | None = None) -> World:
    """Load a map by built-in name or from a file.

    Parameters
    ----------
    spec : str or path-like
        A built-in name (``maze_small``, ``maze_large``), a ``.yaml``/``.yml`` map file, or a
        ``.txt`` vertex file in the paper's format.
    half_width : float, optional
        Wall half-width for vertex files (required for them, ignored otherwise).

    Returns
    -------
    World

    Raises
    ------
    MapFormatError
        If the file is missing or malformed; the message names the file and the field.
    InvalidInputError
        If ``spec`` is neither a file nor a built-in name; the message lists the names.

    Examples
    --------
    >>> load_map("maze_small")
    World('maze_small', bounds=[-10.0, 10.0, -10.0, 10.0], walls=1, polygons=0)
    """
    text = os.fspath(spec)
    if text in BUILTIN_MAPS:
        data = resources.files("mprrt").joinpath("data", "maps", f"{text}.yaml").read_text("utf-8")
        return map_from_dict(yaml.safe_load(data), f"built-in map {text}", default_name=text)
    p = Path(text)
    if p.suffix.lower() == ".txt":
        if half_width is None:
            raise InvalidInputError(f"{p}: a vertex file needs a wall half-width (--wall-half-width)")
        return load_vertex_file(p, half_width)
    if p.suffix.lower() in (".yaml", ".yml") or p.exists():
        doc = read_yaml(p, "map file", MapFormatError)
        return map_from_dict(doc, str(p), default_name=p.stem)
    raise InvalidInputError(
        f"unknown map {text!r}: not a file, and the built-in maps are {', '.join(BUILTIN_MAPS)}"
    )


def save_map(world: World, path: str | os.PathLike) -> None:
    """Write ``world`` as a YAML map file, atomically."""
    atomic_write_text(path, yaml.safe_dump(world.to_dict(), sort_keys=False, default_flow_style=None))
