"""``python solve.py …`` from a source checkout: the same CLI as the installed ``optigrip`` command."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from optigrip.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
