"""The forces family's solving module (the family contract): ``solve(problem, settings)`` and ``nlps(problem)``."""
from __future__ import annotations

import numpy as np

from optigrip.formulations.forces.spec import REQUIREMENT


def solve(problem, settings):
    """Solve a friction-requirement or contact-forces problem, cross-checked."""
    if problem.kind == REQUIREMENT:
        from optigrip.formulations.forces import requirement_solve as rs

        return rs.solve_fixed(problem, settings) if problem.spec.fixed else rs.solve_search(problem, settings)
    from optigrip.formulations.forces.forces_solve import solve_forces

    return solve_forces(problem, settings)


def nlps(problem):
    """The compiled structures of this problem and a representative instance of each."""
    from optigrip.formulations.backend import Instance

    if problem.kind == REQUIREMENT:
        from optigrip.formulations.forces.contacts import from_fingers, on_edges
        from optigrip.formulations.forces.fixed import req_instance, req_params
        from optigrip.formulations.forces.nlp import requirement_nlp

        spec = problem.spec
        k = spec.n_contacts
        if spec.fixed:
            c = from_fingers(problem.polygon, problem.center, spec.fingers)
        else:
            edges = [f.edge for f in spec.fingers] if spec.fingers else list(range(k))
            c = on_edges(problem.polygon, problem.center, [e % problem.polygon.n for e in edges], [0.5] * k)
        inst = req_instance(c, req_params(c), np.full(k, 1.0 / k), np.zeros(k), np.zeros(k), 1.0)
        return [(requirement_nlp(k), inst)]
    from optigrip.formulations.forces import forces_solve as fs
    from optigrip.formulations.forces.nlp import force_nlp, polar_nlp

    spec = problem.spec
    c = fs.contacts_of(problem)
    lam = 1.0 / c.scale()
    load = spec.load if spec.load is not None else spec.loads[0]
    out = [(force_nlp(c.k, spec.objective), fs.instance(c, lam, fs.load_wrench(load, c.center), spec.objective))]
    if spec.polar is not None:
        k = c.k
        out.append((polar_nlp(k), Instance(fs.params(c, lam, np.array([1.0, 0.0, 0.0])), np.zeros(2 * k + 1),
                                           np.r_[np.zeros(k), np.full(k, -np.inf), 0.0],
                                           np.r_[np.full(k, spec.polar.force_limit), np.full(k + 1, np.inf)])))
    return out
