"""The regression of the bundled problems: one `optigrip check problems/ --json` call (the `check`
command's smoke test) must pass, and every result it prints must follow the published result schema."""
from __future__ import annotations

import json
import subprocess
import sys

from jsonschema import Draft202012Validator

from optigrip.models.result_schema import result_schema
from tests.conftest import PROBLEMS_DIR, ROOT


def test_check_bundled_problems_and_their_json_follows_the_schema():
    files = sorted(p.name for p in PROBLEMS_DIR.iterdir() if p.suffix in (".yaml", ".yml"))
    assert files, "no bundled problems"
    proc = subprocess.run([sys.executable, str(ROOT / "solve.py"), "check", str(PROBLEMS_DIR), "--json"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    results = json.loads(proc.stdout)
    assert sorted(r["file"].rsplit("/", 1)[-1] for r in results) == files
    validator = Draft202012Validator(result_schema())
    for r in results:
        assert not [e.message for e in validator.iter_errors(r)], r["name"]
        assert r["check"]["agrees"] and r["expect"]["met"], r["name"]
        assert r["status"] in ("optimal", "infeasible")
