"""``python -m optigrip``: the same command line as the installed ``optigrip`` (see :mod:`optigrip.cli`)."""
import sys

from optigrip.cli import main

if __name__ == "__main__":
    sys.exit(main())
