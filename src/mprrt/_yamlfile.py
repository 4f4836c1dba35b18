"""Reading input files (YAML, and the text under every format) with one-line errors naming the file.

Input files are treated as hostile: any byte string must give the caller's error type, quickly
and in little memory. So the text must be UTF-8, and YAML goes through :data:`LimitedLoader`,
which refuses what :func:`yaml.safe_load` would happily do: recurse 100,000 levels deep (and
overflow the stack), expand a few hundred bytes of nested aliases into billions of nodes (the
"billion laughs"), or keep the last of two equal keys without a word.
"""

from __future__ import annotations

import os
import re
from pathlib import Path as FilePath

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, ScalarNode, SequenceNode
from yaml.parser import Parser
from yaml.reader import Reader, ReaderError
from yaml.resolver import Resolver
from yaml.scanner import Scanner

from ._inputs import MAX_FILE_BYTES
from ._inputs import read_bytes as _read_bytes

__all__ = [
    "MAX_ALIASES",
    "MAX_ALIAS_NODES",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "LimitError",
    "LimitedLoader",
    "check_depth",
    "input_path",
    "limited_loader",
    "parse_yaml",
    "read_text",
    "read_yaml",
    "short_repr",
]

#: Deepest nesting of lists and mappings accepted in an input file; the formats need about 6.
MAX_DEPTH = 100
#: Most alias uses (``*name``) in one YAML document.
MAX_ALIASES = 100
#: Most nodes the aliases of one YAML document may stand for, counted as if each were expanded.
MAX_ALIAS_NODES = 10_000

_MERGE_TAG = "tag:yaml.org,2002:merge"


class LimitError(yaml.MarkedYAMLError):
    """A YAML document is well formed but refused: too deep, too many aliases, a repeated key."""


class _PyParser(Reader, Scanner, Parser):
    """PyYAML's pure-Python reader, scanner and parser (what :class:`yaml.SafeLoader` uses)."""

    def __init__(self, stream: str) -> None:
        Reader.__init__(self, stream)
        Scanner.__init__(self)
        Parser.__init__(self)


class _LimitedComposer(Composer, SafeConstructor, Resolver):
    """PyYAML's composer and safe constructor with limits on nesting and aliases, and no repeated keys.

    The composer is the step that recurses and that resolves aliases, so it is where the
    limits are counted. An alias is charged the size of the subtree it stands for (itself
    counting the aliases inside it), so nested aliases cannot multiply past
    :data:`MAX_ALIAS_NODES`; an alias to a node that is still open (a recursive structure) is
    refused too.
    """

    def _reset_limits(self) -> None:
        self._depth = self._aliases = self._alias_nodes = 0
        self._sizes: dict[int, int] = {}  # id(node) -> nodes it stands for, once the node is closed

    def compose_document(self):  # type: ignore[no-untyped-def]
        self._reset_limits()
        return super().compose_document()

    def compose_node(self, parent, index):  # type: ignore[no-untyped-def]
        if self.check_event(AliasEvent):
            event = self.peek_event()
            target = self.anchors.get(event.anchor)
            if target is not None:  # an undefined alias is the composer's own error
                size = self._sizes.get(id(target))
                if size is None:
                    raise LimitError(
                        None,
                        None,
                        f"alias *{event.anchor} refers to a node that contains it",
                        event.start_mark,
                    )
                self._aliases += 1
                self._alias_nodes += size
                if self._aliases > MAX_ALIASES:
                    raise LimitError(None, None, f"more than {MAX_ALIASES} aliases", event.start_mark)
                if self._alias_nodes > MAX_ALIAS_NODES:
                    raise LimitError(
                        None, None, f"aliases expand to more than {MAX_ALIAS_NODES} nodes", event.start_mark
                    )
            return super().compose_node(parent, index)
        if self._depth >= MAX_DEPTH:
            mark = self.peek_event().start_mark
            raise LimitError(None, None, f"nested deeper than {MAX_DEPTH} levels", mark)
        self._depth += 1
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        size = 1
        if isinstance(node, SequenceNode):
            size += sum(self._sizes[id(child)] for child in node.value)
        elif isinstance(node, MappingNode):
            size += sum(self._sizes[id(k)] + self._sizes[id(v)] for k, v in node.value)
            self._check_keys(node)
        self._sizes[id(node)] = size
        return node

    def _check_keys(self, node: MappingNode) -> None:
        """Refuse a mapping that repeats a key (YAML forbids it; a dict would keep the last)."""
        first: dict[object, int] = {}
        for key_node, _ in node.value:
            if not isinstance(key_node, ScalarNode) or key_node.tag == _MERGE_TAG:
                continue  # merge keys override on purpose; other non-scalar keys fail later
            # Compare constructed keys: "1" and "0x1", or "yes" and "true", are the same key.
            key = self.construct_object(key_node)
            try:
                line = first.get(key)
            except TypeError:  # unhashable: the constructor reports it
                continue
            if line is not None:
                raise LimitError(
                    None,
                    None,
                    f"duplicate key {short_repr(key)} (first at line {line + 1})",
                    key_node.start_mark,
                )
            first[key] = key_node.start_mark.line

    def construct_yaml_int(self, node):  # type: ignore[no-untyped-def]
        value = super().construct_yaml_int(node)
        # Every number in the formats becomes a float: refuse one that cannot, here, with its line.
        if abs(value) >= 2**1024:
            raise LimitError(None, None, "integer too large for a float", node.start_mark)
        return value


_LimitedComposer.add_constructor("tag:yaml.org,2002:int", _LimitedComposer.construct_yaml_int)
# YAML 1.1, which PyYAML follows, reads 1e5, 1e+12 and 2E-3 as text (its floats need a dot and a
# signed exponent); YAML 1.2 and every user read them as numbers, so the loader does too.
_LimitedComposer.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def limited_loader(parser: type) -> type:
    """The loader class: ``parser`` (libyaml's or PyYAML's) under :class:`_LimitedComposer`.

    The composer comes first in the method order, so its Python methods replace libyaml's
    compiled composer; libyaml only scans and parses (about five times faster than Python).
    """

    def __init__(self, stream: str) -> None:  # type: ignore[no-untyped-def]
        parser.__init__(self, stream)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self._reset_limits()

    return type(f"Limited{parser.__name__}Loader", (_LimitedComposer, parser), {"__init__": __init__})


try:
    from yaml._yaml import CParser
except ImportError:  # pragma: no cover - PyYAML built without libyaml
    CParser = None

#: The loader every YAML input goes through (libyaml's parser when PyYAML has it).
LimitedLoader = limited_loader(CParser if CParser is not None else _PyParser)


def input_path(value: object, what: str, error: type[Exception]) -> FilePath:
    """``value`` as a :class:`~pathlib.Path`, or ``error`` saying a path was expected."""
    text = os.fspath(value) if isinstance(value, (str, os.PathLike)) else None
    if not isinstance(text, str):
        raise error(f"{what} must be a file path (str or os.PathLike), got {short_repr(value)}")
    if "\x00" in text:  # the system refuses such names with a ValueError, not an OSError
        raise error(f"{what} {text!r} contains a NUL character")
    if not text.strip():  # FilePath("") is ".", the current folder: never what was meant
        raise error(f"{what} is empty: give a file path")
    return FilePath(text)


def short_repr(value: object, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters, for messages about values from a file."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def read_bytes(path: FilePath, kind: str, error: type[Exception], **limit) -> bytes:
    """The bytes of the regular file ``path``, at most ``MAX_FILE_BYTES`` (or ``limit=``, with
    ``limit_name=`` for the message); ``error`` names the file if it cannot be read, is not a
    regular file (a FIFO, a device) or is larger."""
    return _read_bytes(path, kind, error, **limit)


def read_text(path: FilePath, kind: str, error: type[Exception], **limit) -> str:
    """The UTF-8 text of ``path``; ``error`` names the file if it cannot be read or decoded.
    ``limit=`` and ``limit_name=`` as :func:`read_bytes`."""
    data = read_bytes(path, kind, error, **limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        byte = data[exc.start]
        raise error(f"{path}: {kind} is not UTF-8 text (byte 0x{byte:02x} at offset {exc.start})") from None


def check_depth(doc: object, where: str, error: type[Exception]) -> None:
    """Raise ``error`` if lists and dicts in ``doc`` nest deeper than :data:`MAX_DEPTH`.

    Iterative, so a document too deep for recursion is measured too.
    """
    stack = [(doc, 0)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, (list, dict)):
            if depth >= MAX_DEPTH:
                raise error(f"{where}: nested deeper than {MAX_DEPTH} levels")
            children = value.values() if isinstance(value, dict) else value
            stack.extend((child, depth + 1) for child in children)


def read_yaml(path: FilePath, kind: str, error: type[Exception], **limit) -> object:
    """Parse the YAML file at ``path``; raise ``error`` naming it (``kind`` says what it is).
    ``limit=`` and ``limit_name=`` as :func:`read_bytes`."""
    return parse_yaml(read_text(path, kind, error, **limit), str(path), error)


def parse_yaml(text: str, source: str, error: type[Exception]) -> object:
    """Parse YAML ``text`` with :data:`LimitedLoader`; ``error`` names ``source``."""
    try:
        return yaml.load(text, Loader=LimitedLoader)  # safe: the constructor is SafeConstructor
    except LimitError as exc:
        raise error(f"{source}: {exc.problem}{_where(exc.problem_mark)}") from None
    except ReaderError as exc:
        raise error(f"{source}: not valid YAML ({exc.reason} at character {exc.position})") from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or type(exc).__name__
        if problem == "exceeded maximum nesting depth":  # libyaml's own limit (1000), met first
            raise error(
                f"{source}: nested deeper than {MAX_DEPTH} levels{_where(exc.problem_mark)}"
            ) from None
        context = getattr(exc, "context", None)
        problem = f"{context}: {problem}" if context else problem
        raise error(
            f"{source}: not valid YAML ({problem}{_where(getattr(exc, 'problem_mark', None))})"
        ) from None
    except RecursionError:  # the limits keep the composer shallow; this is the last line of defence
        raise error(f"{source}: nested too deeply") from None
    except (ValueError, OverflowError) as exc:  # a scalar the constructor cannot convert (a date 2001-13-45)
        raise error(f"{source}: not valid YAML ({exc})") from None


def _where(mark: object) -> str:
    line, column = getattr(mark, "line", None), getattr(mark, "column", None)
    return f" at line {line + 1}, column {column + 1}" if line is not None and column is not None else ""
