"""The cost model: what a chain of primitives costs, in one place.

A path's cost is the sum of its segments' costs. A segment costs its primitive's cost (its
length, unless the set says otherwise), times ``reverse_penalty`` when the primitive drives in
reverse, plus ``gear_change_penalty`` when it drives in another direction than the segment
before it. Every planner minimises or reports that sum, and every part of mprrt that needs it
asks :class:`CostModel`: the problem, the path, the seeds the anytime planners graft, the path
file and, as the struct :class:`~mprrt._core.structs.CostTable`, the compiled kernels. Only the
independent validator (:mod:`mprrt.validate`) reckons costs its own way, on purpose.

A segment's cost is asked with the poses it starts from (:meth:`CostModel.segment_costs` takes
the chain's nodes), so that a term that depends on where the robot drives, such as a costmap's,
joins the model without changing its callers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError

__all__ = ["MAX_GEAR_CHANGE_PENALTY", "MAX_REVERSE_PENALTY", "CostModel"]

#: The largest ``reverse_penalty``: a reverse primitive may cost a million times its length.
MAX_REVERSE_PENALTY = 1e6
#: The largest ``gear_change_penalty``, so that a chain's cost stays finite (and far from
#: overflowing) with millions of changes.
MAX_GEAR_CHANGE_PENALTY = 1e12

_DEFAULTS = {"reverse_penalty": 1.0, "gear_change_penalty": 0.0}


def _penalty(value: object, what: str, limit: float, *, positive: bool) -> float:
    if isinstance(value, (bool, np.bool_, str, bytes)):  # float() would take "1" and True
        raise InvalidInputError(f"{what} must be a number, got {value!r}")
    number = finite_float(value, what)
    if (number <= 0.0 if positive else number < 0.0) or number > limit:
        low = "greater than 0" if positive else "at least 0"
        raise InvalidInputError(f"{what} must be {low} and at most {limit:g}, got {value!r}")
    return number


@dataclass(frozen=True)
class CostModel:
    """How a chain of primitives is priced.

    Parameters
    ----------
    reverse_penalty : float
        Multiplies the cost of every primitive that drives in reverse (direction -1); > 0, at
        most :data:`MAX_REVERSE_PENALTY`. 1 by default: reversing costs what its length does.
    gear_change_penalty : float
        Added each time two consecutive primitives drive in different directions (the first
        primitive never pays it); >= 0, at most :data:`MAX_GEAR_CHANGE_PENALTY`. A segment's
        cost then depends on the direction of the one before it, and the searches key their
        states by that direction too (:meth:`keys_direction`).

    Raises
    ------
    InvalidInputError
        Naming the penalty, for a value that is not a finite number in its range.

    Examples
    --------
    >>> from mprrt.primitives import builtin_set
    >>> car = builtin_set("CAR1")
    >>> model = CostModel(gear_change_penalty=2.0)
    >>> round(model.chain_cost(car, [0, 1, 1]), 6) == round(float(car.costs[[0, 1, 1]].sum()), 6)
    True
    >>> model.document()
    {'reverse_penalty': 1.0, 'gear_change_penalty': 2.0}
    """

    reverse_penalty: float = 1.0
    gear_change_penalty: float = 0.0

    def __post_init__(self) -> None:
        # Frozen: the checked numbers replace the given ones through object.__setattr__.
        reverse = _penalty(self.reverse_penalty, "reverse_penalty", MAX_REVERSE_PENALTY, positive=True)
        gear = _penalty(
            self.gear_change_penalty, "gear_change_penalty", MAX_GEAR_CHANGE_PENALTY, positive=False
        )
        object.__setattr__(self, "reverse_penalty", reverse)
        object.__setattr__(self, "gear_change_penalty", gear)

    @classmethod
    def from_document(cls, model: object, source: object) -> CostModel:
        """The cost model a path file recorded in its ``cost_model`` field.

        Parameters
        ----------
        model : object
            The field's value: a mapping of ``reverse_penalty`` and ``gear_change_penalty``,
            each optional (1.0 and 0.0 when absent, as in files written before the field
            existed), or None for no field at all.
        source : object
            What to name in an error: the file.

        Raises
        ------
        InvalidInputError
            Naming ``source`` and the field, for anything else.
        """
        if model is None:
            return cls()
        if not isinstance(model, Mapping) or not set(model) <= set(_DEFAULTS):
            raise InvalidInputError(
                f"{source}: field 'cost_model' must be a mapping of reverse_penalty and gear_change_penalty"
            )
        values = {}
        for name, default in _DEFAULTS.items():
            value = model.get(name, default)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or value < 0
            ):
                raise InvalidInputError(
                    f"{source}: field 'cost_model.{name}' must be a number >= 0, got {value!r}"
                )
            values[name] = float(value)
        if values["reverse_penalty"] <= 0:
            raise InvalidInputError(f"{source}: field 'cost_model.reverse_penalty' must be greater than 0")
        try:
            return cls(**values)
        except InvalidInputError as exc:  # in range for a file, out of range for a problem
            raise InvalidInputError(f"{source}: field 'cost_model': {exc}") from None

    def document(self) -> dict[str, float]:
        """The model as a path file's ``cost_model`` field records it."""
        return {"reverse_penalty": self.reverse_penalty, "gear_change_penalty": self.gear_change_penalty}

    def keys_direction(self, primitive_set) -> bool:
        """Whether a search must tell states apart by the direction they were reached in: when
        changing gear costs something and the set can change gear at all."""
        return self.gear_change_penalty > 0 and bool((primitive_set.directions < 0).any())

    def primitive_costs(self, primitive_set) -> np.ndarray:
        """Each primitive's own cost under this model, read-only, shape (P,): the set's cost,
        times ``reverse_penalty`` for those that reverse (no gear change: that depends on the
        segment before)."""
        costs = np.where(
            primitive_set.directions < 0, primitive_set.costs * self.reverse_penalty, primitive_set.costs
        )
        costs.setflags(write=False)
        return costs

    def segment_costs(self, primitive_set, indices, nodes=None) -> np.ndarray:
        """Each segment's cost in a chain, shape (K,), as the planners add them up.

        Parameters
        ----------
        primitive_set : PrimitiveSet
        indices : array_like of int, shape (K,)
            The chain's primitives, in order.
        nodes : numpy.ndarray, shape (K + 1, 3), optional
            The poses the segments start and end at. The model's terms do not depend on them
            yet; a costmap term will.
        """
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        steps = self.primitive_costs(primitive_set)[idx].astype(np.float64)
        if len(idx) > 1 and self.gear_change_penalty > 0:
            directions = primitive_set.directions[idx]
            steps[1:] += np.where(directions[1:] != directions[:-1], self.gear_change_penalty, 0.0)
        return steps

    def cumulative_costs(self, primitive_set, indices, nodes=None) -> np.ndarray:
        """The cost from the chain's start to each of its nodes, shape (K + 1,): 0, then the
        running sum of :meth:`segment_costs`, the way the kernels accumulate a tree's costs."""
        return np.concatenate([[0.0], np.cumsum(self.segment_costs(primitive_set, indices, nodes))])

    def chain_cost(self, primitive_set, indices, nodes=None) -> float:
        """A chain's total cost: its primitives' costs (:meth:`primitive_costs`), plus the gear
        changes' penalties."""
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        total = float(self.primitive_costs(primitive_set)[idx].sum())
        changes = int(np.count_nonzero(np.diff(primitive_set.directions[idx]))) if len(idx) > 1 else 0
        return total + self.gear_change_penalty * changes if changes else total

    def table(self, primitive_set):
        """The model as the kernels take it: a :class:`mprrt._core.structs.CostTable` of the
        set's :meth:`primitive_costs`, its directions and the gear-change penalty (read-only
        arrays, as the set's are, so that every table has the same numba types)."""
        from .._core.structs import CostTable

        directions = np.ascontiguousarray(primitive_set.directions, dtype=np.int64)
        return CostTable(self.primitive_costs(primitive_set), directions, float(self.gear_change_penalty))

    def cost_per_length(self, primitive_set) -> float:
        """The least cost per metre any primitive that moves has, 0.0 when none moves: the
        slope of an admissible cost-to-go bound from the distance to the goal."""
        moving = primitive_set.lengths > 0
        if not moving.any():
            return 0.0
        return float(np.min(self.primitive_costs(primitive_set)[moving] / primitive_set.lengths[moving]))
