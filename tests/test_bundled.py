"""The regression of the bundled problems: one `python solve.py check problems/` call must pass."""
from __future__ import annotations

import subprocess
import sys

from tests.conftest import PROBLEMS_DIR, ROOT


def test_check_bundled_problems():
    files = sorted(p.name for p in PROBLEMS_DIR.iterdir() if p.suffix in (".yaml", ".yml", ".json"))
    assert files, "no bundled problems"
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "check", str(PROBLEMS_DIR)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"{len(files)} passed, 0 failed, 0 input error(s)" in proc.stdout
    for name in files:
        assert name in proc.stdout
