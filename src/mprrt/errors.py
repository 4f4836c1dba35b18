"""Exceptions raised at the public boundary for malformed input.

Failing to find a path is never an exception: it is a :class:`mprrt.Status`.
"""

from __future__ import annotations


class MprrtError(Exception):
    """Base class of every error mprrt raises on purpose."""


class InvalidInputError(MprrtError, ValueError):
    """A parameter or value is impossible (NaN, negative radius, unknown name, ...)."""


class MapFormatError(InvalidInputError):
    """A map file is missing or malformed; the message names the file and field."""


class PrimitiveError(InvalidInputError):
    """A primitive or primitive set is malformed, empty or does not move."""
