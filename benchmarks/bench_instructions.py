"""Machine instructions inside Ipopt per force-closure instance (valgrind callgrind): one Ipopt call each
against stacked batches of K blocks: as the last stop ran them (``tol`` 1e-8, derivatives on CasADi's
virtual machine), with this stop's ``tol`` 5e-8, and with the compiled block derivatives as well (now).

Wall and CPU times on this shared machine move by ±20 % from one minute to the next; an instruction count
does not, so this table is the noise-free side of the stacked-vs-single comparison in ``figures.py``
(same 600 instances).  Only what runs inside ``IpoptInterface::solve`` is counted (Ipopt, MUMPS and the
CasADi function evaluations it calls), not the Python around it.  Needs ``valgrind``; each row takes about
a minute (callgrind runs some 50× slower than the machine).

    python benchmarks/bench_instructions.py [--instances 600] [--jobs 2]
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for _path in (ROOT, HERE):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

#: (label, K or 0 for one call each, Ipopt tol of the stacked batch, compiled derivatives)
ROWS = [("one Ipopt call each", 0, None, False)] + [
    (f"stacked K = {k}, {label}", k, tol, nat) for k in (25, 50, 100) for label, tol, nat in (
        ("tol 1e-8, virtual machine (last stop)", 1e-8, False), ("tol 5e-8, virtual machine", 5e-8, False),
        ("tol 5e-8, compiled derivatives (now)", 5e-8, True))]


def _child(n: int, k: int, tol: float | None, nat: bool) -> None:
    """Solve the instances the way the row says and print the iteration count (run under callgrind)."""
    import bench_semiclosure

    import optigrip

    be = optigrip.backends
    problem = optigrip.from_polygon(bench_semiclosure.random_round(16, 7), "force-closure")
    nlp, insts, _ = be.instances(problem, n)
    if k == 0:
        fn = be.compile(nlp, "ipopt")
        iters = sum(be.run(fn, nlp, i, "ipopt").iterations for i in insts)
    else:
        if nat and not be.native_derivatives(nlp):
            raise SystemExit("no C compiler: the compiled rows cannot run")
        sols = be.solve_stacked(nlp, insts, k, {"ipopt": {"tol": tol}}, native=nat)
        iters = sum(s.iterations for s in sols[::k])  # one batch count per batch
        bad = sum(s.extra["route"] != "stacked" for s in sols)
        if bad:
            print(f"re-solved alone: {bad}", file=sys.stderr)
    print(json.dumps({"iterations": int(iters), "instances": len(insts)}))


def _measure(label: str, k: int, tol: float | None, nat: bool, n: int, tmp: Path) -> dict:
    out = tmp / f"cg-{k}-{tol}-{nat}.out"
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--collect-atstart=no",
           "--toggle-collect=*IpoptInterface::solve*", sys.executable, str(Path(__file__).resolve()),
           "--child", str(n), str(k), str(tol), str(int(nat))]
    run = subprocess.run(cmd, capture_output=True, text=True, check=False)
    counted = re.search(r"^(?:summary|totals):\s*(\d+)", out.read_text(), re.M) if out.exists() else None
    info = json.loads(run.stdout.strip().splitlines()[-1]) if run.returncode == 0 and run.stdout.strip() else {}
    instructions = int(counted.group(1)) if counted else None
    per = instructions / info["instances"] if instructions and info else None
    return {"path": label, "instances": info.get("instances"), "ipopt_iterations": info.get("iterations"),
            "instructions_per_instance": per}


def rows(n: int = 600, jobs: int = 2) -> list[dict]:
    """One row per path; ``vs_one_call_each``: the single path's count over the row's."""
    if shutil.which("valgrind") is None:
        return []
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max(1, jobs)) as pool:
        out = list(pool.map(lambda r: _measure(*r, n, Path(tmp)), ROWS))
    base = out[0]["instructions_per_instance"]
    for r in out:
        per = r["instructions_per_instance"]
        r["vs_one_call_each"] = base / per if base and per else None
    return out


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        n, k, tol, nat = int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5] == "1"
        _child(n, k, None if tol == "None" else float(tol), nat)
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=600)
    ap.add_argument("--jobs", type=int, default=2, help="callgrind runs side by side (they do not share counts)")
    args = ap.parse_args()
    table = rows(args.instances, args.jobs)
    if not table:
        print("valgrind is not installed: nothing to count (apt install valgrind)")
        return
    print("| path | instances | Ipopt iterations | instructions per instance | one call each / this |")
    print("|---|---|---|---|---|")
    for r in table:
        per, ratio = r["instructions_per_instance"], r["vs_one_call_each"]
        print(f"| {r['path']} | {r['instances']} | {r['ipopt_iterations']} | "
              f"{'—' if per is None else f'{per / 1e6:.3f} M'} | {'—' if ratio is None else f'{ratio:.2f}×'} |")


if __name__ == "__main__":
    main()
