"""The planner flags of ``mprrt plan``, built from the registry's planner classes."""

from __future__ import annotations

import argparse
import dataclasses


def _shown(value: object) -> str:
    """A default as a help text shows it."""
    if isinstance(value, bool):
        return "on" if value else "off"
    return repr(value) if isinstance(value, float) else str(value)


def _field_default(f: dataclasses.Field) -> object:
    return f.default_factory() if f.default is dataclasses.MISSING else f.default  # type: ignore[misc]


def _option_help(uses: list[tuple[str, dataclasses.Field]]) -> str:
    """One option's help: its text from the field's metadata and what it must be (its declared
    constraint, but for a bool), then the planners that take it with their defaults, e.g.
    ``...; a finite number in [0, 1) (rrt 0.1; sst, ao-rrt 0.05)`` or ``... (sst; default 1.0)``."""
    from ..planning.options import Boolean, constraint_of, describe

    by_text: dict[str, dict[str, list[str]]] = {}
    for planner, f in uses:
        words = "" if isinstance(constraint_of(f), Boolean) else describe([f])  # a flag needs none
        text = by_text.setdefault(f.metadata["help"] + (f"; {words}" if words else ""), {})
        text.setdefault(_shown(_field_default(f)), []).append(planner)
    parts = []
    for text, by_default in by_text.items():
        if len(by_default) == 1:
            ((default, planners),) = by_default.items()
            where = f"{', '.join(planners)}; default {default}"
        else:
            where = "; ".join(f"{', '.join(planners)} {default}" for default, planners in by_default.items())
        parts.append(f"{text} ({where})")
    return "; ".join(parts).replace("%", "%%")  # argparse formats help with %


def _planner_options(parser: argparse.ArgumentParser) -> tuple[str, ...]:
    """Add a flag for every planner option, from the registry's planner classes: one flag per
    dataclass field (``goal_bias`` -> ``--goal-bias``, or the field's ``metadata["flag"]``), typed
    as the field, ``--X/--no-X`` for a bool. No flag has a default of its own: an option is
    passed only when given, so the planner's default applies. Returns the option names."""
    import functools
    import typing

    from ..planning.options import parse_text
    from ..planning.registry import REGISTRY

    uses: dict[str, list[tuple[str, dataclasses.Field]]] = {}
    kinds: dict[str, set[type]] = {}
    for entry in REGISTRY.values():
        hints = typing.get_type_hints(entry.cls)
        for f in entry.fields():
            uses.setdefault(f.name, []).append((entry.name, f))
            kinds.setdefault(f.name, set()).add(hints[f.name])
    group = parser.add_argument_group(
        "planner options", "each for the planners named; without the flag, the planner's default applies"
    )
    for name, taken in uses.items():
        flags = {f.metadata.get("flag", "--" + name.replace("_", "-")) for _, f in taken}
        if len(flags) != 1 or len(kinds[name]) != 1:
            raise TypeError(f"planner option {name!r} is declared differently by {[p for p, _ in taken]}")
        flag, kind = flags.pop(), kinds[name].pop()
        if kind is bool:
            action = argparse.BooleanOptionalAction
            group.add_argument(flag, dest=name, action=action, default=None, help=_option_help(taken))
        elif kind in (int, float):
            # Read by the field's constraint, which refuses nothing: the planner then says what
            # is wrong with the value, in the words the API and a bench config use.
            parse = functools.partial(parse_text, taken[0][1])
            group.add_argument(flag, dest=name, type=parse, help=_option_help(taken))
        else:
            raise TypeError(f"planner option {name!r}: the command line takes int, float or bool, not {kind}")
    return tuple(uses)
