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
    grid:                       # optional occupancy grid (then bounds may be left out: its extent)
      image: depot.png          # 8-bit grey PNG beside the YAML: black occupied, white free,
                                # image row 0 the top of the map
      resolution: 0.05          # metres a cell
      origin: [0, 0]            # lower-left corner of the bottom-left cell
      size: [604, 307]          # optional: the image's width and height, checked when read

:func:`load_map` also reads the formats users bring: ROS map_server YAML + image
(:mod:`mprrt.world.ros_map`) and MovingAI ``.map`` grids (:mod:`mprrt.world.movingai`).
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from importlib import resources
from pathlib import Path as FilePath

import numpy as np
import yaml

from .._atomic import OutputSet, atomic_write_text
from .._checks import no_bools
from .._inputs import open_input
from .._yamlfile import input_path, parse_yaml, read_text, read_yaml, short_repr
from ..errors import InvalidInputError, MapFormatError
from .grid_image import read_grid_png, write_grid_png
from .movingai import load_movingai_map
from .occupancy import OccupancyGrid
from .ros_map import ROS_KEYS, check_unknown, is_ros_map, load_ros_map
from .world import Wall, World

__all__ = [
    "BUILTIN_MAPS",
    "load_map",
    "load_vertex_file",
    "map_from_dict",
    "own_grid_image",
    "save_map",
    "save_vertex_file",
]

#: Built-in maps shipped as package data: name -> description.
BUILTIN_MAPS = {
    "maze_small": "the paper's small maze, 20 x 20, walls 0.2 thick",
    "maze_large": "the paper's large maze, 30 x 30, walls 0.02 thick",
}

_FIELDS = {"name", "bounds", "walls", "polygons", "start", "goal", "grid"}
_GRID_FIELDS = {"image", "resolution", "origin", "size"}
# Suffixes of image files, which are read through a map YAML, never alone.
_IMAGE_SUFFIXES = {".pgm", ".png", ".bmp", ".jpg", ".jpeg", ".gif", ".tif", ".tiff", ".ppm", ".pbm"}


def _field_error(source: str, field: str, exc: Exception) -> MapFormatError:
    msg = str(exc)
    return MapFormatError(f"{source}: field '{field}': {msg}")


def _names(keys: Iterable[object]) -> list[str]:
    """Sorted key names for a message (keys of mixed types do not sort)."""
    return sorted(k if isinstance(k, str) else repr(k) for k in keys)


def _grid_from_block(block: object, source: str, base_dir: FilePath | None) -> OccupancyGrid:
    """The ``grid:`` block of a map document; errors name ``source`` and the field."""
    if not isinstance(block, dict) or not {"image", "resolution", "origin"} <= set(block):
        raise MapFormatError(
            f"{source}: field 'grid' must be a mapping with 'image', 'resolution' and 'origin' "
            f"(and optionally 'size'), got {short_repr(block)}"
        )
    extra = _names(set(block) - _GRID_FIELDS)
    if extra:
        raise MapFormatError(
            f"{source}: field 'grid' has unknown key(s) {extra}; known are {sorted(_GRID_FIELDS)}"
        )
    image = block["image"]
    if not isinstance(image, str) or not image.strip():
        raise MapFormatError(f"{source}: field 'grid.image' must be a file name, got {short_repr(image)}")
    if "\x00" in image:  # the system refuses such names with a ValueError, not an OSError
        raise MapFormatError(f"{source}: field 'grid.image' {short_repr(image)} contains a NUL character")
    for key in ("resolution", "origin", "size"):
        no_bools(block.get(key), f"{source}: field 'grid.{key}'", error=MapFormatError)
    size = block.get("size")
    if size is not None and (
        not isinstance(size, list) or len(size) != 2 or not all(isinstance(v, int) and v > 0 for v in size)
    ):
        raise MapFormatError(
            f"{source}: field 'grid.size' must be [width, height] in cells, got {short_repr(size)}"
        )
    path = FilePath(image)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    occupied = read_grid_png(path)
    if size is not None and [occupied.shape[1], occupied.shape[0]] != size:
        raise MapFormatError(
            f"{path}: grid image is {occupied.shape[1]} x {occupied.shape[0]} pixels, but {source} "
            f"field 'grid.size' says {size[0]} x {size[1]}"
        )
    try:
        return OccupancyGrid(occupied, block["resolution"], block["origin"])
    except MapFormatError as exc:
        raise MapFormatError(f"{source}: field 'grid': {exc}") from None


def map_from_dict(
    doc: object, source: str, default_name: str = "map", *, base_dir: str | os.PathLike | None = None
) -> World:
    """Build a :class:`World` from a parsed map document; errors name ``source`` and the field.

    Parameters
    ----------
    doc : object
        The parsed YAML (see the module docstring for its fields).
    source : str
        The file or name it came from, for messages.
    default_name : str
        The world's name when the document has none.
    base_dir : path-like, optional
        The folder a relative ``grid.image`` is in: the YAML's (:func:`load_map` passes it);
        the working directory if None.
    """
    if not isinstance(doc, dict):
        raise MapFormatError(f"{source}: expected a mapping with at least 'bounds' or 'grid'")
    unknown = _names(set(doc) - _FIELDS)
    if unknown:
        raise MapFormatError(f"{source}: unknown field(s) {unknown}; known fields are {sorted(_FIELDS)}")
    if "bounds" not in doc and "grid" not in doc:
        raise MapFormatError(f"{source}: missing field 'bounds' ([xmin, xmax, ymin, ymax])")
    grid = None
    if doc.get("grid") is not None:
        grid = _grid_from_block(doc["grid"], source, None if base_dir is None else FilePath(base_dir))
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
            doc.get("bounds"),
            walls,
            polygons,
            name=str(doc.get("name", default_name)),
            start=doc.get("start"),
            goal=doc.get("goal"),
            grid=grid,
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


def save_vertex_file(world: World, path: str | os.PathLike) -> FilePath:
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
    target = FilePath(path)
    atomic_write_text(target, f"# {world.name}: {', '.join(notes)}\n{rows}")
    return target


def load_map(
    spec: str | os.PathLike,
    *,
    half_width: float | None = None,
    resolution: float | None = None,
    unknown: str | None = None,
) -> World:
    """Load a map by built-in name or from a file.

    Parameters
    ----------
    spec : str or path-like
        A built-in name (``maze_small``, ``maze_large``); a ``.yaml``/``.yml`` file, either a
        map in the project's format (it has ``bounds`` or ``grid``) or a ROS map_server map (it
        has ``image`` and ``resolution``); a MovingAI ``.map`` grid; or a ``.txt`` vertex file
        in the paper's format.
    half_width : float, optional
        Wall half-width for vertex files: required for them, refused for any other map (it
        would be silently ignored).
    resolution : float, optional
        Metres a cell of a MovingAI ``.map`` (default 1); refused for any other map, whose
        files give their own.
    unknown : {"occupied", "free"}, optional
        What the unknown cells of a ROS map become (default ``"occupied"``: obstacles, the safe
        choice); refused for any other map, which has no unknown cells.

    Returns
    -------
    World

    Raises
    ------
    MapFormatError
        If the file (or an image it names) is missing or malformed; the message names the file
        and the field or line.
    InvalidInputError
        If ``spec`` is not a str or path-like, is neither a file nor a built-in name (the
        message lists the names), or ``half_width``, ``resolution`` or ``unknown`` is given for
        a map it does not apply to.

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
    builtin = text in BUILTIN_MAPS
    suffix = "" if builtin else p.suffix.lower()
    # A .map file is a MovingAI grid, unless it is a YAML map under that name (maps export
    # writes whatever name it is given).
    movingai = suffix == ".map" and not _starts_like_yaml(p)
    _check_options(text, suffix, movingai, half_width, resolution, unknown)
    if builtin:
        _refuse_unknown(unknown, text)
        data = resources.files("mprrt").joinpath("data", "maps", f"{text}.yaml").read_text("utf-8")
        source = f"built-in map {text}"
        return map_from_dict(parse_yaml(data, source, MapFormatError), source, default_name=text)
    if suffix == ".txt":
        _refuse_unknown(unknown, text)
        if half_width is None:
            raise InvalidInputError(f"{p}: a vertex file needs a wall half-width (--wall-half-width)")
        return load_vertex_file(p, half_width)
    if movingai:
        _refuse_unknown(unknown, text)
        return load_movingai_map(p, resolution=1.0 if resolution is None else resolution)
    if suffix in _IMAGE_SUFFIXES:
        raise InvalidInputError(
            f"map {text!r} is an image: load the map YAML that names it (a ROS map_server map has "
            "'image', 'resolution', 'origin', ...)"
        )
    if suffix in (".yaml", ".yml", ".map") or _is_file(p):
        return _load_yaml_map(p, text, unknown)
    raise InvalidInputError(
        f"unknown map {text!r}: not a file, and the built-in maps are {', '.join(BUILTIN_MAPS)}"
    )


def _check_options(text: str, suffix: str, movingai: bool, half_width: float | None,
                   resolution: float | None, unknown: str | None) -> None:  # fmt: skip
    """Refuse an option given for a kind of map it does not apply to, or an unknown ``unknown``."""
    if half_width is not None and suffix != ".txt":
        raise InvalidInputError(
            f"map {text!r}: a wall half-width (--wall-half-width) applies only to .txt vertex maps; "
            "this map's walls have their own"
        )
    if resolution is not None and not movingai:
        raise InvalidInputError(
            f"map {text!r}: a cell size (--resolution) applies only to MovingAI .map grids; "
            "this map gives its own"
        )
    if unknown is not None:
        check_unknown(unknown)


def _load_yaml_map(p: FilePath, text: str, unknown: str | None) -> World:
    """A YAML map file: the project's own format, or a ROS map_server map."""
    doc = read_yaml(p, "map file", MapFormatError)
    keys = set(doc) if isinstance(doc, dict) else set()
    own = bool(keys & {"bounds", "grid"})
    ros = not own and (is_ros_map(doc) or bool(keys & set(ROS_KEYS) and not keys & _FIELDS))
    if ros:  # (a ROS map missing a field is told which)
        return load_ros_map(p, unknown=unknown or "occupied", doc=doc)
    if not keys & _FIELDS:
        raise MapFormatError(
            f"{p}: not a map: an mprrt map has 'bounds' or 'grid' (fields {sorted(_FIELDS)}); a ROS "
            f"map_server map has 'image' and 'resolution' (fields {list(ROS_KEYS)}, 'mode'); "
            f"this file has {_names(keys) if keys else 'neither'}"
        )
    _refuse_unknown(unknown, text)
    return map_from_dict(doc, str(p), default_name=p.stem, base_dir=p.parent)


def _starts_like_yaml(p: FilePath) -> bool:
    """Whether a file's first line is YAML's (a ``key:``, ``---`` or a comment), which a MovingAI
    header line (``type octile``) never is. False when it cannot be read: the loader says why."""
    try:
        with open_input(p, "map file", MapFormatError) as stream:
            head = stream.read(4096).decode("utf-8", errors="replace")
    except (OSError, ValueError, MapFormatError):
        return False
    first = next((line.strip() for line in head.splitlines() if line.strip()), "")
    return first.startswith(("#", "---", "%")) or ":" in first


def _refuse_unknown(unknown: str | None, text: str) -> None:
    if unknown is not None:
        raise InvalidInputError(
            f"map {text!r}: what unknown cells become (--unknown) applies only to ROS map_server maps; "
            "this map has no unknown cells"
        )


def _is_file(p: FilePath) -> bool:
    try:
        return p.exists()
    except (OSError, ValueError):  # a name too long for the system, say: then it is not a file
        return False


def own_grid_image(path: str | os.PathLike) -> FilePath | None:
    """The image file that the mprrt map YAML at ``path`` names in its ``grid`` block, or None
    (no such file, not readable, not an mprrt map, no grid).

    What :func:`save_map` would replace along with ``path``: ``mprrt maps convert`` replaces an
    existing image beside its output only when it is this one. The file is read as an old output,
    not as an input of the running command.
    """
    from .._guard import not_inputs

    p = FilePath(path)
    try:
        with not_inputs():
            doc = read_yaml(p, "map file", MapFormatError)
    except (MapFormatError, InvalidInputError, OSError, ValueError):
        return None
    grid = doc.get("grid") if isinstance(doc, dict) and "bounds" in doc else None
    image = grid.get("image") if isinstance(grid, dict) else None
    if not isinstance(image, str) or not image.strip() or "\x00" in image:
        return None
    return FilePath(image) if FilePath(image).is_absolute() else p.parent / image


def save_map(world: World, path: str | os.PathLike) -> FilePath:
    """Write ``world`` as a YAML map file, atomically; a grid goes to a PNG beside it.

    Parameters
    ----------
    world : World
    path : path-like
        The YAML file. With a grid, the image is written beside it with the same stem and the
        suffix ``.png`` (``out.yaml`` and ``out.png``), 8-bit grey: black occupied, white free,
        image row 0 the top of the map; the YAML's ``grid:`` block names it.

    Returns
    -------
    pathlib.Path
        The YAML file written.

    Raises
    ------
    InvalidInputError
        For a grid map whose YAML path ends in ``.png`` (the image would take its place), or an
        output that cannot be written; nothing is written then.

    Notes
    -----
    Both files are written to temporary names and renamed into place, the image first, so that
    the YAML never names an image that is not there; nothing is left half written. Should the
    YAML's rename fail after the image's, the new image is removed again.

    Examples
    --------
    >>> import tempfile
    >>> from mprrt.world import OccupancyGrid
    >>> grid = OccupancyGrid(np.eye(3, dtype=bool), 0.5, [1.0, 2.0])
    >>> d = tempfile.mkdtemp()
    >>> back = load_map(save_map(World(None, grid=grid, name="eye"), f"{d}/eye.yaml"))
    >>> np.array_equal(back.grid.occupied, grid.occupied), back.bounds.tolist()
    (True, [1.0, 2.5, 2.0, 3.5])
    """
    target = FilePath(path)
    doc = world.to_dict()
    grid = world.grid
    if grid is None:
        atomic_write_text(target, yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
        return target
    image = target.with_suffix(".png")
    if image == target:
        raise InvalidInputError(
            f"cannot write map {world.name!r} to {str(target)!r}: its grid goes to a .png beside the "
            "YAML, so the YAML file must not end in .png"
        )
    ny, nx = grid.shape
    doc["grid"] = {
        "image": image.name,
        "resolution": float(grid.resolution),
        "origin": [float(v) for v in grid.origin],
        "size": [nx, ny],
    }
    text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
    outputs = OutputSet([image, target])  # the image first: the YAML describes it
    try:
        with outputs:
            with outputs.stage(image) as tmp:
                write_grid_png(grid.occupied, tmp)
            with outputs.stage(target) as tmp:
                tmp.write_text(text, encoding="utf-8")
    except BaseException:
        if image in outputs.written and target not in outputs.written:
            image.unlink(missing_ok=True)  # a YAML that failed to arrive: take its image back out
        raise
    return target
