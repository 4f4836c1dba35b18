"""What a benchmark config expands to: its runs (:class:`RunSpec`), made one at a time as they
are asked for (:class:`RunGrid`), and the checked config itself (:class:`BenchConfig`)."""

from __future__ import annotations

import bisect
import hashlib
import json
import operator
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["BenchConfig", "RunGrid", "RunSpec", "spec_key"]


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: everything that decides its result, as plain JSON data.

    Attributes
    ----------
    data : dict
        ``experiment`` and ``problem`` (labels), ``map``, ``scenario``, ``start``, ``goal``,
        ``primitives``, ``robot``, ``costs``, ``planner`` (``label``, ``name``, ``options``,
        ``keep_going``), ``budget`` (``time_limit``, ``max_iterations``) and ``seed``.
        File entries carry ``path`` (absolute, where a worker reads the file) and ``sha256``
        (of its bytes); the key counts the hash, not the path, so moving the folder keeps it.
    timeout : float
        Wall seconds after which the run is stopped and recorded as a timeout. Not part of
        the key: it does not change a result that finishes in time.
    """

    data: Mapping[str, Any]
    timeout: float

    @property
    def key(self) -> str:
        return spec_key(self.data)


def spec_key(data: Mapping[str, Any]) -> str:
    """A run's key: 16 hex digits of the SHA-256 of its spec, without the files' paths.

    Examples
    --------
    >>> a = {"seed": 1, "map": {"label": "m", "path": "/a/m.map", "sha256": "ab"}}
    >>> b = {"map": {"sha256": "ab", "label": "m", "path": "/elsewhere/m.map"}, "seed": 1}
    >>> spec_key(a) == spec_key(b), len(spec_key(a))
    (True, 16)
    """
    text = json.dumps(_without_paths(data), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _without_paths(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _without_paths(v) for k, v in value.items() if k != "path"}
    if isinstance(value, (list, tuple)):
        return [_without_paths(v) for v in value]
    return value


class RunGrid(Sequence):
    """The runs of a config, every problem by every set by every planner and its seeds, in that
    order, each :class:`RunSpec` made when it is asked for.

    A sequence: ``len``, indexing (``grid[k]`` is computed, not looked up), slices (lists) and
    iteration; equal to a sequence of the same runs. It holds only the parts (problems, sets,
    planners, seeds as a ``range`` when counted), so a million runs take no more memory than
    ten; every run shares them (a run's ``data`` is read, never changed).

    Parameters
    ----------
    problems : list of dict
        ``{label, map, scenario, start, goal}`` each.
    sets : list of dict
        Primitive set descriptions.
    planners : list of dict
        ``{label, name, options, keep_going, budget, seeds, timeout}`` each; ``seeds`` a sequence
        of int, ``timeout`` the runs' timeout in seconds.
    robot, costs : dict
        As every run's spec holds them.

    Examples
    --------
    >>> doc = {"seeds": 100_000, "maps": ["maze_small"], "primitives": ["CAR1", "CAR2"], "planners": ["rrt"]}
    >>> from mprrt.bench.config import config_from_dict
    >>> runs = config_from_dict(doc).runs
    >>> len(runs), runs[-1].data["seed"], runs[-1].data["primitives"]["label"]
    (200000, 99999, 'CAR2')
    """

    def __init__(self, problems: Sequence[dict], sets: Sequence[dict], planners: Sequence[dict],
                 robot: dict, costs: dict) -> None:  # fmt: skip
        self._problems = list(problems)
        self._sets = list(sets)
        self._robot, self._costs = robot, costs
        # What each planner's runs share: made once, not once a run.
        self._planners = [
            ({k: p[k] for k in ("label", "name", "options", "keep_going")}, p["budget"], p["seeds"], p["timeout"])
            for p in planners
        ]  # fmt: skip
        self._offsets = [0]  # of each planner's first seed in a (problem, set) block of runs
        for _, _, seeds, _ in self._planners:
            self._offsets.append(self._offsets[-1] + len(seeds))
        self._block = self._offsets[-1]
        self._len = len(self._problems) * len(self._sets) * self._block

    def __len__(self) -> int:
        return self._len

    def _spec(self, problem: dict, pset: dict, experiment: str, k: int, seed: int) -> RunSpec:
        planner, budget, _, timeout = self._planners[k]
        data = {
            "experiment": experiment,
            "problem": problem["label"],
            "map": problem["map"],
            "scenario": problem["scenario"],
            "start": problem["start"],
            "goal": problem["goal"],
            "primitives": pset,
            "robot": self._robot,
            "costs": self._costs,
            "planner": planner,
            "budget": budget,
            "seed": seed,
        }
        return RunSpec(data, timeout)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self._len))]
        i = operator.index(index)
        if i < 0:
            i += self._len
        if not 0 <= i < self._len:
            raise IndexError(f"run {index} of {self._len}")
        p, rest = divmod(i, len(self._sets) * self._block)
        s, rest = divmod(rest, self._block)
        k = bisect.bisect_right(self._offsets, rest) - 1
        problem, pset = self._problems[p], self._sets[s]
        seeds = self._planners[k][2]
        return self._spec(
            problem, pset, f"{problem['map']['label']}/{pset['label']}", k, seeds[rest - self._offsets[k]]
        )

    def __iter__(self) -> Iterator[RunSpec]:
        for problem in self._problems:
            for pset in self._sets:
                experiment = f"{problem['map']['label']}/{pset['label']}"
                for k, (_, _, seeds, _) in enumerate(self._planners):
                    for seed in seeds:
                        yield self._spec(problem, pset, experiment, k, seed)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, (str, bytes)):
            return NotImplemented
        return len(other) == self._len and all(a == b for a, b in zip(self, other, strict=True))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"RunGrid({self._len} runs)"

    def planner_names(self) -> list[str]:
        """The planner names the runs use, in first-use order."""
        return list(dict.fromkeys(planner["name"] for planner, _, _, _ in self._planners))


@dataclass
class BenchConfig:
    """A checked config (see the module's docstring); :meth:`specs` makes its runs.

    ``runs`` is a :class:`RunGrid` for a config that :func:`load_config` or
    :func:`config_from_dict` read; any sequence of :class:`RunSpec` will do.
    """

    name: str
    source: str
    runs: Sequence[RunSpec] = field(default_factory=list)
    report_times: list[float] | None = None
    write_paths: bool = False
    write_figures: bool = False

    def specs(self) -> Iterator[RunSpec]:
        """The runs, one at a time, in order: an iterator, made as it is read."""
        return iter(self.runs)

    @property
    def planners(self) -> list[str]:
        """The planner names the runs use, in first-use order."""
        names = getattr(self.runs, "planner_names", None)
        if names is not None:
            return names()
        seen: dict[str, None] = {}
        for run in self.runs:
            seen.setdefault(run.data["planner"]["name"], None)
        return list(seen)
