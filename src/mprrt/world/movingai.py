"""MovingAI grid benchmarks (Sturtevant's set): ``.map`` grids and ``.scen`` scenario lists.

A ``.map`` file::

    type octile
    height 4
    width 6
    map
    @@@@@@
    @..T.@
    @.G..@
    @@@@@@

``@``, ``O`` (out of bounds), ``T`` (trees) and ``W`` (water, not passable from land) are
obstacles; ``.``, ``G`` and ``S`` (swamp, passable) are free. Row 0 is the top of the map and x
is the column. Each cell becomes a square of ``resolution`` metres, the lower-left corner of the
map at (0, 0), so the top row is the one with the highest y.

A ``.scen`` file lists problems on a map, one a line: ``version 1`` first, then nine
tab-separated fields (bucket, map, map width, map height, start x, start y, goal x, goal y,
optimal length). Older files (version 0: a ``version 0`` line, or no version line at all, as
HOG2's ``ScenarioLoader`` reads them) have seven: no width and height. Coordinates are cells
(x the column, y the row from the top); the optimal length is of the 8-connected grid path,
diagonals costing sqrt 2 and no corner cutting, in cells.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path as FilePath

import numpy as np

from .._yamlfile import input_path, read_text, short_repr
from ..errors import InvalidInputError, MapFormatError
from .grid_image import grid_world
from .occupancy import MAX_GRID_CELLS
from .world import World

__all__ = ["FREE_CHARS", "OBSTACLE_CHARS", "Scenario", "cell_centre", "load_movingai_map", "load_scenarios"]

#: Characters of obstacle cells.
OBSTACLE_CHARS = "@OTW"
#: Characters of free cells.
FREE_CHARS = ".GS"

# Byte -> 0 free, 1 obstacle, 2 not a map character.
_CLASS = np.full(256, 2, dtype=np.uint8)
_CLASS[[ord(c) for c in FREE_CHARS]] = 0
_CLASS[[ord(c) for c in OBSTACLE_CHARS]] = 1


def _header(lines: list[str], source: str) -> tuple[int, int]:
    """``(height, width)`` from the four header lines; errors name the line."""
    if len(lines) < 4:
        raise MapFormatError(
            f"{source}: line {len(lines) + 1}: the file ends in its header (type octile, height H, "
            "width W, map)"
        )
    values: dict[str, int] = {}
    for i, line in enumerate(lines[:3], start=1):
        words = line.split()
        if len(words) != 2 or words[0] not in ("type", "height", "width") or words[0] in values:
            raise MapFormatError(
                f"{source}: line {i}: expected 'type octile', 'height H' or 'width W', got {short_repr(line)}"
            )
        key, value = words
        if key == "type":
            if value != "octile":
                raise MapFormatError(f"{source}: line {i}: map type must be octile, got {short_repr(value)}")
            values[key] = 0
            continue
        if not _UNSIGNED.fullmatch(value) or int(value) < 1:  # (str.isdigit takes "²", int() does not)
            raise MapFormatError(
                f"{source}: line {i}: {key} must be a positive integer, got {short_repr(value)}"
            )
        values[key] = int(value)
    missing = [k for k in ("type", "height", "width") if k not in values]
    if missing:
        raise MapFormatError(f"{source}: header is missing {', '.join(missing)}")
    if lines[3].strip() != "map":
        raise MapFormatError(f"{source}: line 4: expected 'map', got {short_repr(lines[3])}")
    height, width = values["height"], values["width"]
    if height * width > MAX_GRID_CELLS:
        raise MapFormatError(
            f"{source}: a map of {width} x {height} cells is too large: a grid holds at most "
            f"{MAX_GRID_CELLS:,} cells"
        )
    return height, width


def load_movingai_map(path: str | os.PathLike, *, resolution: float = 1.0, name: str | None = None) -> World:
    """Load a MovingAI ``.map`` grid.

    Parameters
    ----------
    path : path-like
    resolution : float
        Side of a cell, metres.
    name : str, optional
        Defaults to the file's stem.

    Returns
    -------
    World
        Just the grid, lower-left corner at (0, 0): bounds ``[0, width * resolution, 0,
        height * resolution]``; no default start or goal.

    Raises
    ------
    MapFormatError
        Naming the file and line: a wrong or incomplete header, fewer rows than the height, a
        row of the wrong length, a character that is no cell (with its column), a map of more
        than ``MAX_GRID_CELLS`` cells, or a resolution that is not positive and finite or makes
        the map too large.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "tiny.map"
    >>> _ = f.write_text("type octile\\nheight 2\\nwidth 3\\nmap\\n@..\\n..T\\n")
    >>> w = load_movingai_map(f, resolution=0.5)
    >>> w.bounds.tolist(), w.grid.occupied.astype(int).tolist()  # grid row 0 is the bottom
    ([0.0, 1.5, 0.0, 1.0], [[0, 0, 1], [1, 0, 0]])
    """
    p = input_path(path, "MovingAI map", InvalidInputError)
    source = str(p)
    res = _resolution(resolution)
    lines = read_text(p, "map file", MapFormatError).splitlines()
    height, width = _header(lines, source)
    cells = bytearray(height * width)
    for row in range(height):
        lineno = 5 + row
        if lineno > len(lines):
            raise MapFormatError(f"{source}: line {lineno}: the file ends after {row} of its {height} rows")
        text = lines[lineno - 1]
        if len(text) != width:
            raise MapFormatError(
                f"{source}: line {lineno}: row {row} has {len(text)} characters, the width is {width}"
            )
        try:
            cells[row * width : (row + 1) * width] = text.encode("ascii")
        except UnicodeEncodeError as exc:
            raise MapFormatError(
                f"{source}: line {lineno}, column {exc.start + 1}: {text[exc.start]!r} is not a map "
                f"cell (obstacles {OBSTACLE_CHARS}, free {FREE_CHARS})"
            ) from None
    extra = next((i for i in range(4 + height, len(lines)) if lines[i].strip()), None)
    if extra is not None:
        raise MapFormatError(f"{source}: line {extra + 1}: more rows than the height ({height})")
    kinds = _CLASS[np.frombuffer(bytes(cells), dtype=np.uint8)]
    bad = np.flatnonzero(kinds == 2)
    if len(bad):
        row, col = divmod(int(bad[0]), width)
        char = chr(cells[bad[0]])
        raise MapFormatError(
            f"{source}: line {5 + row}, column {col + 1}: {char!r} is not a map cell "
            f"(obstacles {OBSTACLE_CHARS}, free {FREE_CHARS})"
        )
    occupied = (kinds == 1).reshape(height, width)[::-1]  # the file's top row is the grid's last
    # The cell size is the caller's (a .map has none), so the message names the option.
    return grid_world(
        occupied, res, (0.0, 0.0), name=name or p.stem, source=source, field="resolution (--resolution)"
    )


def _resolution(value: object) -> float:
    if isinstance(value, bool):
        raise InvalidInputError(f"resolution must be a number, got {value!r}")
    try:
        res = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"resolution must be a number, got {short_repr(value)}") from None
    if not (math.isfinite(res) and res > 0):
        raise InvalidInputError(f"resolution (--resolution) must be a finite number above 0, got {res:g}")
    return res


@dataclass(frozen=True)
class Scenario:
    """One problem of a MovingAI ``.scen`` file.

    Attributes
    ----------
    bucket : int
        The file's difficulty bucket.
    map_name : str
        The map the problem is for, as the file names it.
    width, height : int or None
        The map's size in cells (None in a version 0 file, which does not give it).
    start, goal : (int, int)
        Cells as ``(x, y)``: x the column, y the row from the top.
    optimal_length : float
        Length of the optimal 8-connected grid path, in cells (diagonals sqrt 2).
    source : str
        The file and line, for messages (``"maze.map.scen line 19"``).
    """

    bucket: int
    map_name: str
    width: int | None
    height: int | None
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    source: str = ""

    def check(self, world: World) -> None:
        """Raise a :class:`MapFormatError` unless ``world`` is a grid of this problem's size
        whose cells hold its start and goal."""
        grid = world.grid
        where = self.source or "scenario"
        if grid is None:
            raise MapFormatError(f"{where}: map {world.name!r} is not a grid map (load a .map file)")
        ny, nx = grid.shape
        if self.width is not None and (self.width, self.height) != (nx, ny):
            raise MapFormatError(
                f"{where}: the scenario is for a {self.width} x {self.height} map ({self.map_name}), "
                f"but map {world.name!r} is {nx} x {ny} cells"
            )
        for what, (x, y) in (("start", self.start), ("goal", self.goal)):
            if not (0 <= x < nx and 0 <= y < ny):
                raise MapFormatError(
                    f"{where}: {what} cell ({x}, {y}) is outside the {nx} x {ny} map {world.name!r}"
                )

    def start_point(self, world: World) -> np.ndarray:
        """The centre of the start cell on ``world``, metres, shape (2,)."""
        self.check(world)
        return cell_centre(world, *self.start)

    def goal_point(self, world: World) -> np.ndarray:
        """The centre of the goal cell on ``world``, metres, shape (2,)."""
        self.check(world)
        return cell_centre(world, *self.goal)

    def optimal_length_on(self, world: World) -> float:
        """The optimal grid path's length in metres on ``world``: cells times its resolution."""
        if world.grid is None:
            raise MapFormatError(f"map {world.name!r} is not a grid map")
        return self.optimal_length * world.grid.resolution


def cell_centre(world: World, x: int, y: int) -> np.ndarray:
    """The centre, in metres, of a MovingAI cell of ``world``'s grid.

    Parameters
    ----------
    world : World
        With a grid (a loaded ``.map``).
    x, y : int
        Column, and row from the top.

    Returns
    -------
    numpy.ndarray, shape (2,)
        ``origin + resolution * (x + 0.5, height - 1 - y + 0.5)``.

    Examples
    --------
    >>> from mprrt.world import OccupancyGrid
    >>> w = World(None, grid=OccupancyGrid(np.zeros((4, 6), bool), 0.25, [0, 0]))
    >>> cell_centre(w, 0, 0).tolist(), cell_centre(w, 5, 3).tolist()
    ([0.125, 0.875], [1.375, 0.125])
    """
    grid = world.grid
    if grid is None:
        raise MapFormatError(f"map {world.name!r} is not a grid map")
    ny = grid.shape[0]
    res = grid.resolution
    return np.array(
        [grid.origin[0] + (x + 0.5) * res, grid.origin[1] + (ny - 1 - y + 0.5) * res], dtype=np.float64
    )


#: What the format's numbers are: ASCII digits (at most 18, so any fits an int64 and int() of a
#: 5,000-digit string never runs), and for the optimal length a plain decimal number.
_UNSIGNED = re.compile(r"[0-9]{1,18}")
_SIGNED = re.compile(r"-?[0-9]{1,18}")
_DECIMAL = re.compile(r"[+-]?(?:[0-9]{1,30}(?:\.[0-9]{0,30})?|\.[0-9]{1,30})(?:[eE][+-]?[0-9]{1,3})?")


def _int_field(text: str, what: str, where: str, minimum: int = 0) -> int:
    if not _SIGNED.fullmatch(text) or int(text) < minimum:
        raise MapFormatError(
            f"{where}: {what} must be an integer of at least {minimum}, got {short_repr(text)}"
        )
    return int(text)


def load_scenarios(path: str | os.PathLike) -> list[Scenario]:
    """Read a MovingAI ``.scen`` file, version 1 or 0.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    list of Scenario
        In file order: problem ``i`` is the ``i``-th after the version line, from 0.

    Raises
    ------
    MapFormatError
        Naming the file and line: an unknown version, a line with the wrong number of fields,
        a field that is not a number of the right kind.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "tiny.map.scen"
    >>> _ = f.write_text("version 1\\n0\\ttiny.map\\t3\\t2\\t1\\t0\\t2\\t1\\t1.41421356\\n")
    >>> s = load_scenarios(f)[0]
    >>> s.start, s.goal, s.width, s.height, s.optimal_length
    ((1, 0), (2, 1), 3, 2, 1.41421356)
    """
    p = input_path(path, "scenario file", InvalidInputError)
    lines = read_text(p, "scenario file", MapFormatError).splitlines()
    version, body = _scenario_version(lines, p)
    fields = 9 if version == 1 else 7
    names = (
        ("bucket", "map", "width", "height", "start x", "start y", "goal x", "goal y", "optimal length")
        if version == 1
        else ("bucket", "map", "start x", "start y", "goal x", "goal y", "optimal length")
    )
    out = []
    for i in range(body, len(lines)):
        line = lines[i]
        if not line.strip():
            continue
        where = f"{p} line {i + 1}"
        # Tab-separated; HOG2 reads any whitespace, so a file with spaces is read too.
        parts = [w.strip() for w in line.split("\t")] if line.count("\t") == fields - 1 else line.split()
        if len(parts) != fields:
            raise MapFormatError(
                f"{where}: expected {fields} fields ({', '.join(names)}) in a version {version} "
                f"scenario file, got {len(parts)}"
            )
        out.append(_scenario(dict(zip(names, parts, strict=True)), where))
    return out


def _scenario_version(lines: list[str], p: FilePath) -> tuple[int, int]:
    """The file's version (0 without a version line) and the index of its first problem's line."""
    first = next((i for i, line in enumerate(lines) if line.strip()), None)
    if first is None or lines[first].split()[0] != "version":
        return 0, 0
    words = lines[first].split()
    try:
        number = float(words[1]) if len(words) == 2 else math.nan
    except ValueError:
        number = math.nan
    if number not in (0.0, 1.0):
        raise MapFormatError(
            f"{p}: line {first + 1}: unknown scenario version {short_repr(lines[first])}: "
            "versions 1 and 0 are read"
        )
    return int(number), first + 1


def _scenario(values: dict[str, str], where: str) -> Scenario:
    """One problem from its line's fields, by name."""
    ints = {
        k: _int_field(v, k, where, 1 if k in ("width", "height") else 0)
        for k, v in values.items()
        if k not in ("map", "optimal length")
    }
    text = values["optimal length"]
    optimal = float(text) if _DECIMAL.fullmatch(text) else math.nan
    if not (math.isfinite(optimal) and optimal >= 0):
        raise MapFormatError(
            f"{where}: optimal length must be a number of at least 0, got {short_repr(values['optimal length'])}"
        )
    return Scenario(
        bucket=ints["bucket"],
        map_name=values["map"],
        width=ints.get("width"),
        height=ints.get("height"),
        start=(ints["start x"], ints["start y"]),
        goal=(ints["goal x"], ints["goal y"]),
        optimal_length=optimal,
        source=where,
    )
