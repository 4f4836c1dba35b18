"""``python -m mprrt``: the command line (:func:`mprrt.cli.main`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
