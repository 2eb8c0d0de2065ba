"""What the compiler produced for a problem: variables, parameters, constraints, sparsity — and, on
request, the compiled NLP saved as serialized CasADi Functions or generated C source.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import numpy as np
from rich.console import Console
from rich.table import Table

from optigrip.formulations.backend import Instance
from optigrip.formulations.epigraph import SymbolicNLP

#: Patterns larger than this are summarised instead of drawn.
MAX_SPY = 60


def derivative_functions(nlp: SymbolicNLP, name: str) -> list[ca.Function]:
    """The NLP's functions as a solver sees them: f and g, ∇f, the constraint Jacobian, the Lagrangian Hessian."""
    x, p = nlp.x, nlp.p
    lam_f = ca.SX.sym("lam_f")
    lam_g = ca.SX.sym("lam_g", nlp.ng)
    lag = lam_f * nlp.f + ca.dot(lam_g, nlp.g)
    hess = ca.triu(ca.hessian(lag, x)[0])
    return [ca.Function(f"{name}_fg", [x, p], [nlp.f, nlp.g], ["x", "p"], ["f", "g"]),
            ca.Function(f"{name}_grad_f", [x, p], [ca.gradient(nlp.f, x)], ["x", "p"], ["grad_f"]),
            ca.Function(f"{name}_jac_g", [x, p], [ca.jacobian(nlp.g, x)], ["x", "p"], ["jac_g"]),
            ca.Function(f"{name}_hess_lag", [x, p, lam_f, lam_g], [hess], ["x", "p", "lam_f", "lam_g"],
                        ["hess_lag"])]


def sparsity(nlp: SymbolicNLP) -> tuple[ca.Sparsity, ca.Sparsity]:
    """Patterns of the constraint Jacobian (ng x nx) and the (full, symmetric) Lagrangian Hessian."""
    lam_g = ca.SX.sym("lam_g", nlp.ng)
    jac = ca.jacobian(nlp.g, nlp.x).sparsity()
    hess = ca.hessian(nlp.f + ca.dot(lam_g, nlp.g), nlp.x)[0].sparsity()
    return jac, hess


def spy(sp: ca.Sparsity) -> list[str]:
    """Text picture of a pattern: ``*`` structural nonzero, ``.`` zero."""
    rows, cols = sp.size1(), sp.size2()
    grid = np.full((rows, cols), ".")
    r, c = sp.get_triplet()
    grid[np.asarray(r, dtype=int), np.asarray(c, dtype=int)] = "*"
    return ["".join(line) for line in grid]


def _vec(a, n: int) -> np.ndarray:
    a = np.asarray(a, dtype=float).ravel()
    return a if a.size == n else np.full(n, np.nan)


def print_structure(console: Console, nlp: SymbolicNLP, inst: Instance, index: int = 0) -> None:
    """Variables (names, bounds, x0), parameters (names, values), constraints and both sparsity patterns."""
    jac, hess = sparsity(nlp)
    console.print(f"[bold]structure {index}: key[/bold] {nlp.key!r}  —  {nlp.nx} variables, {nlp.np} parameters, "
                  f"{nlp.ng} constraints; jac_g {jac.size1()}x{jac.size2()} nnz {jac.nnz()}, "
                  f"hess_lag {hess.size1()}x{hess.size2()} nnz {hess.nnz()}")
    lbx, ubx, x0 = _vec(inst.lbx, nlp.nx), _vec(inst.ubx, nlp.nx), _vec(inst.x0, nlp.nx)
    t = Table(title="variables x", title_justify="left")
    for col in ("#", "name", "lbx", "x0", "ubx"):
        t.add_column(col, justify="right")
    for i, name in enumerate(nlp.x_names or [str(v) for v in ca.vertsplit(nlp.x)]):
        t.add_row(str(i), name, f"{lbx[i]:.6g}", f"{x0[i]:.6g}", f"{ubx[i]:.6g}")
    console.print(t)
    p = np.asarray(inst.p, dtype=float).ravel()
    t = Table(title="parameters p (this instance)", title_justify="left")
    for col in ("#", "name", "value"):
        t.add_column(col, justify="right")
    for i, name in enumerate(nlp.p_names or [f"p[{i}]" for i in range(nlp.np)]):
        t.add_row(str(i), name, f"{p[i]:.6g}" if i < p.size else "—")
    console.print(t)
    t = Table(title="constraints lbg <= g(x, p) <= ubg", title_justify="left")
    for col in ("#", "name", "lbg", "ubg", "depends on"):
        t.add_column(col, justify="right" if col in ("#", "lbg", "ubg") else "left")
    names = list(nlp.g_names) + [f"g[{i}]" for i in range(len(nlp.g_names), nlp.ng)]
    for i in range(nlp.ng):
        cols = [c for r, c in zip(*jac.get_triplet()) if r == i]
        dep = ", ".join((nlp.x_names[c] if c < len(nlp.x_names) else f"x[{c}]") for c in cols)
        t.add_row(str(i), names[i], f"{nlp.lbg[i]:.6g}", f"{nlp.ubg[i]:.6g}", dep)
    console.print(t)
    for title, sp in (("constraint Jacobian sparsity (rows g, cols x)", jac),
                      ("Lagrangian Hessian sparsity (rows/cols x)", hess)):
        console.print(f"[bold]{title}[/bold]")
        if max(sp.size1(), sp.size2()) <= MAX_SPY:
            console.print("\n".join("  " + line for line in spy(sp)), highlight=False, markup=False)
        else:
            console.print(f"  {sp.size1()}x{sp.size2()}, nnz {sp.nnz()} (too large to draw)")
    console.print()


def emit(nlps: Sequence[tuple[SymbolicNLP, Instance]], kind: str, out: str | Path, solver: str = "ipopt"
         ) -> list[Path]:
    """Save each structure: ``casadi`` = the nlpsol and the NLP functions via ``Function.save``;
    ``c`` = generated C source (and header) of the NLP functions via ``CodeGenerator``."""
    from optigrip.formulations.backend import build_solver
    from optigrip.formulations.plugins import function_name

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for i, (nlp, _) in enumerate(nlps):
        name = function_name(nlp.key, "").rstrip("_") or f"nlp_{i}"
        funcs = derivative_functions(nlp, name)
        if kind == "casadi":
            if solver != "slsqp":
                sol = build_solver(nlp, solver)
                path = out / f"{name}_{solver}.casadi"
                sol.save(str(path))
                written.append(path)
            for fn in funcs:
                path = out / f"{fn.name()}.casadi"
                fn.save(str(path))
                written.append(path)
        elif kind == "c":
            gen = ca.CodeGenerator(f"{name}.c", {"with_header": True})
            for fn in funcs:
                gen.add(fn)
            gen.generate(str(out) + "/")
            written += [out / f"{name}.c", out / f"{name}.h"]
        else:
            raise ValueError(f"unknown emit kind {kind!r}")
    return written
