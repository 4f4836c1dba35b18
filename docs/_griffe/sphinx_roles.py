"""A griffe extension: the docstrings' Sphinx roles render as code in the API reference.

mprrt's numpydoc docstrings cross-reference with Sphinx roles (``:func:`mprrt.plan```,
``:class:`~mprrt.world.World```), which mkdocstrings would show as they are written. Each
becomes inline code of the name it points at (the last part only, after a ``~``). They are not
turned into links: many point at private modules the reference does not render, and a link to
nothing would fail the strict build.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|attr|data|obj|exc):`(~?)([^`]+)`")


def _code(match: re.Match) -> str:
    short, target = match.group(1), match.group(2)
    return f"`{target.rsplit('.', 1)[-1] if short else target}`"


class SphinxRoles(griffe.Extension):
    """Rewrite every docstring's Sphinx roles as inline code, once, as griffe loads it."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = _ROLE.sub(_code, obj.docstring.value)
