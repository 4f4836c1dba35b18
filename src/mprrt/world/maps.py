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
from collections.abc import Iterable
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from .._atomic import atomic_write_text
from .._checks import no_bools
from .._yamlfile import input_path, parse_yaml, read_text, read_yaml, short_repr
from ..errors import InvalidInputError, MapFormatError
from .world import Wall, World

__all__ = ["BUILTIN_MAPS", "load_map", "load_vertex_file", "map_from_dict", "save_map", "save_vertex_file"]

#: Built-in maps shipped as package data: name -> description.
BUILTIN_MAPS = {
    "maze_small": "the paper's small maze, 20 x 20, walls 0.2 thick",
    "maze_large": "the paper's large maze, 30 x 30, walls 0.02 thick",
}

_FIELDS = {"name", "bounds", "walls", "polygons", "start", "goal"}


def _field_error(source: str, field: str, exc: Exception) -> MapFormatError:
    msg = str(exc)
    return MapFormatError(f"{source}: field '{field}': {msg}")


def _names(keys: Iterable[object]) -> list[str]:
    """Sorted key names for a message (keys of mixed types do not sort)."""
    return sorted(k if isinstance(k, str) else repr(k) for k in keys)


def map_from_dict(doc: object, source: str, default_name: str = "map") -> World:
    """Build a :class:`World` from a parsed map document; errors name ``source`` and the field."""
    if not isinstance(doc, dict):
        raise MapFormatError(f"{source}: expected a mapping with at least 'bounds'")
    unknown = _names(set(doc) - _FIELDS)
    if unknown:
        raise MapFormatError(f"{source}: unknown field(s) {unknown}; known fields are {sorted(_FIELDS)}")
    if "bounds" not in doc:
        raise MapFormatError(f"{source}: missing field 'bounds' ([xmin, xmax, ymin, ymax])")
    for key in ("bounds", "start", "goal", "polygons"):
        no_bools(doc.get(key), f"{source}: field '{key}'", error=MapFormatError)
    walls = []
    raw_walls = doc.get("walls")
    raw_walls = [] if raw_walls is None else raw_walls
    if not isinstance(raw_walls, list):
        raise MapFormatError(f"{source}: field 'walls' must be a list of {{points, half_width}}")
    for i, w in enumerate(raw_walls):
        where = f"walls[{i}]"
        if not isinstance(w, dict) or "points" not in w or "half_width" not in w:
            raise MapFormatError(
                f"{source}: field '{where}' must be a mapping with 'points' and 'half_width'"
            )
        extra = _names(set(w) - {"points", "half_width"})
        if extra:
            raise MapFormatError(f"{source}: field '{where}' has unknown key(s) {extra}")
        no_bools(w["points"], f"{source}: field '{where}.points'", error=MapFormatError)
        no_bools(w["half_width"], f"{source}: field '{where}.half_width'", error=MapFormatError)
        try:
            walls.append(Wall(w["points"], w["half_width"]))
        except MapFormatError as exc:
            raise _field_error(source, where, exc) from None
    polygons = doc.get("polygons")
    polygons = [] if polygons is None else polygons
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
    p = input_path(path, "vertex file", InvalidInputError)
    lines = read_text(p, "map file", MapFormatError).splitlines()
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


def save_vertex_file(world: World, path: str | os.PathLike) -> Path:
    """Write ``world``'s wall in the paper's raw vertex format, atomically.

    The format holds one closed polyline and nothing else: one ``x y`` vertex a line, the first
    joined to the last. So the file keeps the wall's vertices exactly (floats written to round
    trip) and drops the rest; a ``#`` comment line at the top records the half-width, bounds,
    start and goal for the reader, and :func:`load_vertex_file` ignores it.

    Parameters
    ----------
    world : World
        Exactly one wall, a closed polyline (last vertex equal to the first), and no polygons.
    path : path-like
        Output file; its folder is created if needed.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    InvalidInputError
        If the world has no wall, several walls, polygons, or an open wall: the format cannot
        hold them, and writing only part of the map would silently change it. The message names
        the map and says why; nothing is written.

    Examples
    --------
    >>> import tempfile
    >>> world = load_map("maze_small")
    >>> with tempfile.TemporaryDirectory() as d:
    ...     back = load_vertex_file(save_vertex_file(world, f"{d}/maze.txt"), world.walls[0].half_width)
    >>> np.array_equal(back.walls[0].points, world.walls[0].points)
    True
    """
    pts = world.walls[0].points if len(world.walls) == 1 else None
    why = None
    if world.polygons:
        why = f"it has {len(world.polygons)} polygon(s), and the format holds one wall only"
    elif pts is None:
        why = f"it has {len(world.walls)} walls, and the format holds exactly one"
    elif len(pts) < 3 or not np.array_equal(pts[0], pts[-1]):
        why = "its wall is not a closed polyline (first vertex repeated last), and the format reads one"
    if why is not None:
        raise InvalidInputError(
            f"map {world.name!r} cannot be written as a .txt vertex file: {why}; write YAML instead"
        )
    wall = world.walls[0]
    # load_vertex_file closes the polyline by repeating the first vertex, so leave the last out.
    rows = "".join(f"{x!r} {y!r}\n" for x, y in pts[:-1].tolist())
    notes = [f"half_width {wall.half_width!r}", f"bounds {world.bounds.tolist()}"]
    notes += [f"{k} {v.tolist()}" for k, v in (("start", world.start), ("goal", world.goal)) if v is not None]
    target = Path(path)
    atomic_write_text(target, f"# {world.name}: {', '.join(notes)}\n{rows}")
    return target


def load_map(spec: str | os.PathLike, *, half_width: float | None = None) -> World:
    """Load a map by built-in name or from a file.

    Parameters
    ----------
    spec : str or path-like
        A built-in name (``maze_small``, ``maze_large``), a ``.yaml``/``.yml`` map file, or a
        ``.txt`` vertex file in the paper's format.
    half_width : float, optional
        Wall half-width for vertex files: required for them, refused for any other map (it
        would be silently ignored).

    Returns
    -------
    World

    Raises
    ------
    MapFormatError
        If the file is missing or malformed; the message names the file and the field.
    InvalidInputError
        If ``spec`` is not a str or path-like, is neither a file nor a built-in name (the
        message lists the names), or ``half_width`` is given for a map that is not a ``.txt``
        vertex file.

    Examples
    --------
    >>> load_map("maze_small")
    World('maze_small', bounds=[-10.0, 10.0, -10.0, 10.0], walls=1, polygons=0)
    """
    if not isinstance(spec, (str, os.PathLike)):
        raise InvalidInputError(
            f"map must be a built-in name ({', '.join(BUILTIN_MAPS)}) or a file path (str or "
            f"os.PathLike), got {short_repr(spec)}"
        )
    p = input_path(spec, "map", InvalidInputError)
    text = os.fspath(spec)
    vertex_file = text not in BUILTIN_MAPS and p.suffix.lower() == ".txt"
    if half_width is not None and not vertex_file:
        raise InvalidInputError(
            f"map {text!r}: a wall half-width (--wall-half-width) applies only to .txt vertex maps; "
            "this map's walls have their own"
        )
    if text in BUILTIN_MAPS:
        data = resources.files("mprrt").joinpath("data", "maps", f"{text}.yaml").read_text("utf-8")
        source = f"built-in map {text}"
        return map_from_dict(parse_yaml(data, source, MapFormatError), source, default_name=text)
    if vertex_file:
        if half_width is None:
            raise InvalidInputError(f"{p}: a vertex file needs a wall half-width (--wall-half-width)")
        return load_vertex_file(p, half_width)
    if p.suffix.lower() in (".yaml", ".yml") or _is_file(p):
        doc = read_yaml(p, "map file", MapFormatError)
        return map_from_dict(doc, str(p), default_name=p.stem)
    raise InvalidInputError(
        f"unknown map {text!r}: not a file, and the built-in maps are {', '.join(BUILTIN_MAPS)}"
    )


def _is_file(p: Path) -> bool:
    try:
        return p.exists()
    except (OSError, ValueError):  # a name too long for the system, say: then it is not a file
        return False


def save_map(world: World, path: str | os.PathLike) -> None:
    """Write ``world`` as a YAML map file, atomically."""
    atomic_write_text(path, yaml.safe_dump(world.to_dict(), sort_keys=False, default_flow_style=None))
