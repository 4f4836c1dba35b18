"""Writing a command's outputs safely: whole files or none, and never over an input.

The command line (:mod:`mprrt.cli`) and anyone building a command of their own on the API use
these; a Python caller writing a single file needs none of them, since every writer of mprrt
writes atomically already.

- :class:`OutputSet`: files checked before the work starts and put in place together at the
  end, so that an interrupted or failed command leaves none of them half written.
- :func:`check_writable`: fail at once, before the work, for an output that cannot be written.
- :func:`command_outputs`: run a command with the outputs its user named; the files it reads
  meanwhile are its inputs, and no writer replaces one (nor an unnamed file) without ``force``.
- :func:`name_output`: name one more output inside the running command.
"""

from ._atomic import OutputSet, check_writable
from ._guard import OutputRefused, command_outputs, name_output

__all__ = ["OutputRefused", "OutputSet", "check_writable", "command_outputs", "name_output"]
