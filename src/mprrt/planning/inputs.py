"""A problem's inputs checked against its map: a lattice primitive set on an occupancy grid, and
one problem of a MovingAI scenario file."""

from __future__ import annotations

import os

from ..errors import InvalidInputError
from ..primitives import PrimitiveSet
from ..world import World

__all__ = ["fit_to_map", "pick_scenario"]


def fit_to_map(
    primitives: PrimitiveSet, world: World, *, rescale: bool = False, source: str | None = None
) -> PrimitiveSet:
    """A lattice primitive set made to meet ``world``'s grid, as the set's own planner would.

    A lattice set (nav2, SBPL, or generated) has a :attr:`~mprrt.PrimitiveSet.resolution`:
    its motions end on the cells of a grid of that size. On an occupancy grid of another cell
    size it is refused, or scaled to the map's with ``rescale``. A set without a resolution,
    or a map without a grid, is returned as it is.

    Parameters
    ----------
    primitives : PrimitiveSet
    world : World
    rescale : bool
        Scale a lattice set to the map's resolution (:func:`mprrt.primitives.rescaled`)
        instead of refusing it.
    source : str, optional
        What a refusal calls the set (its file); defaults to the set's name.

    Returns
    -------
    PrimitiveSet
        ``primitives`` itself, or the rescaled set.

    Raises
    ------
    mprrt.PrimitiveError
        For a lattice set whose resolution is not the grid's, without ``rescale``.

    Examples
    --------
    >>> import mprrt, numpy as np
    >>> world = mprrt.World([0, 4, 0, 4], grid=mprrt.OccupancyGrid(np.zeros((8, 8), bool), 0.5, [0.0, 0.0]))
    >>> lattice = mprrt.primitives.generate_lattice("ackermann", 1.0, 0.25, 8)
    >>> mprrt.fit_to_map(lattice, world, rescale=True).resolution
    0.5
    >>> mprrt.fit_to_map(mprrt.builtin_set("CAR1"), world).name  # not a lattice: as it is
    'CAR1'
    """
    from ..primitives import check_resolution, rescaled

    if primitives.resolution is None or world.grid is None:
        return primitives
    if rescale:
        return rescaled(primitives, world.grid.resolution)
    check_resolution(primitives, world.grid.resolution, source=source)
    return primitives


def pick_scenario(
    path: str | os.PathLike,
    index: int | None,
    world: World,
    *,
    names: tuple[str, str] = ("scenario", "index"),
):
    """Problem ``index`` of the MovingAI scenario file ``path``, checked against ``world``.

    Parameters
    ----------
    path : path-like
        A ``.scen`` file (:func:`mprrt.load_scenarios`).
    index : int or None
        Which problem, counting from 0; ``None`` is refused with the number of problems.
    world : World
        The grid map the scenario is for (a MovingAI ``.map``).
    names : (str, str)
        What the messages call the file and the index (the command line says ``--scenario``
        and ``--index``).

    Returns
    -------
    mprrt.Scenario
        Its :meth:`~mprrt.Scenario.start_point` and :meth:`~mprrt.Scenario.goal_point` on
        ``world`` are the problem's start position (the heading is left free) and goal.

    Raises
    ------
    mprrt.InvalidInputError
        For a file of no problems, no index, or an index out of range.
    mprrt.MapFormatError
        For a malformed file, or a world that is not the scenario's map.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     grid = pathlib.Path(tmp) / "room.map"
    ...     _ = grid.write_text("type octile\\nheight 4\\nwidth 4\\nmap\\n....\\n....\\n....\\n....\\n")
    ...     scen = pathlib.Path(tmp) / "room.map.scen"
    ...     _ = scen.write_text("version 1\\n0\\troom.map\\t4\\t4\\t0\\t0\\t3\\t3\\t4.24264069\\n")
    ...     world = mprrt.load_map(grid)
    ...     problem = mprrt.pick_scenario(scen, 0, world)
    >>> problem.start_point(world).tolist(), problem.goal_point(world).tolist()
    ([0.5, 3.5], [3.5, 0.5])
    """
    from ..world import load_scenarios

    file_name, index_name = names
    problems = load_scenarios(path)
    if not problems:
        raise InvalidInputError(f"{file_name} {path}: the file holds no problems")
    choices = f"{path} has {len(problems)} problems, 0 to {len(problems) - 1}"
    if index is None:
        raise InvalidInputError(f"{file_name} needs {index_name} N, the problem to plan: {choices}")
    if not 0 <= index < len(problems):
        raise InvalidInputError(f"{index_name} {index} is out of range: {choices}")
    scenario = problems[index]
    scenario.check(world)
    return scenario
