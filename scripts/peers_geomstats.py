"""The geomstats peer (run by .venv/bin/python, geomstats pinned in scripts/peers-requirements.txt).

The paper's 3R arm as a geomstats ImmersedSet (intrinsic coordinates q, immersion q ↦ p(q) into
Euclidean R³) equipped with geomstats' PullbackMetric: geomstats forms G = JᵀJ, its derivative
and the Christoffel symbols itself (Koszul formula) from the immersion's Jacobian and Hessian,
which are given exactly (scripts/peers_arm.py; the numpy backend has no autodiff), as is the
Jacobian of the Christoffel symbols that its collocation solver asks for. Its two geodesic BVP
solvers are run:
  - LogODESolver: scipy.integrate.solve_bvp on the geodesic equation (geomstats' ScipySolveBVP);
  - LogShootingSolver: minimises |exp_q0(v) − q1|² over v with scipy.optimize.minimize
    (geomstats' ScipyMinimize, gradients by finite differences: no autodiff on numpy), exp by
    ExpODESolver with scipy's DOP853 (geomstats' ScipySolveIVP).

Usage: peers_geomstats.py PROBLEMS.json OUT.json   (PROBLEMS: {"t": [...], "repeat": k,
"problems": [{"name", "q_start", "q_goal"}, ...]}, written by scripts/peers.py); OUT holds per
solver and problem the median time, the times, the trajectory at t and the status.
"""

import json
import logging
import os
import sys
import time

os.environ.setdefault("GEOMSTATS_BACKEND", "numpy")
logging.disable(logging.INFO)

import numpy as np  # noqa: E402

import geomstats  # noqa: E402
import geomstats.backend as gs  # noqa: E402
import scipy  # noqa: E402
from geomstats.geometry.base import ImmersedSet  # noqa: E402
from geomstats.geometry.euclidean import Euclidean  # noqa: E402
from geomstats.geometry.pullback_metric import PullbackMetric  # noqa: E402
from geomstats.numerics.bvp import ScipySolveBVP  # noqa: E402
from geomstats.numerics.geodesic import (  # noqa: E402
    ExpODESolver, LogODESolver, LogShootingSolver)
from geomstats.numerics.ivp import ScipySolveIVP  # noqa: E402
from geomstats.numerics.optimization import ScipyMinimize  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers_arm as arm  # noqa: E402

# Chosen on the paper case: the loosest that reach ~1e-10 (see the notes of results/PEERS.md).
BVP_TOL = 1e-8
BVP_NODES = 11
BVP_MAX_NODES = 2000
IVP_RTOL = 1e-10
IVP_ATOL = 1e-12
MIN_METHOD = "BFGS"                 # the default L-BFGS-B stops "ABNORMAL" near 6e-9
MIN_OPTIONS = {"gtol": 1e-14, "maxiter": 100}


class Arm3R(ImmersedSet):
    """The paper's 3R arm in intrinsic coordinates q = (θ1, θ2, θ3), immersed by p(q)."""

    def __init__(self, equip=True):
        super().__init__(dim=3, equip=equip)

    def _define_embedding_space(self):
        return Euclidean(dim=3)

    def immersion(self, point):
        return arm.position(point)

    def jacobian_immersion(self, base_point):
        return arm.jacobian(base_point)          # [..., a, i]

    def hessian_immersion(self, base_point):
        return arm.hessian(base_point)           # [..., a, i, j]


class ArmPullbackMetric(PullbackMetric):
    """geomstats' PullbackMetric with the exact Jacobian of the Christoffel symbols (the numpy
    backend cannot differentiate them; LogODESolver's use_jac needs it)."""

    def jacobian_christoffels(self, base_point):
        return arm.jacobian_christoffels(base_point)   # [..., k, i, j, l] = ∂_l Γ^k_ij


def make_space():
    space = Arm3R(equip=False)
    space.equip_with_metric(ArmPullbackMetric)
    return space


def solver_logode(space, tol=BVP_TOL, nodes=BVP_NODES):
    space.metric.log_solver = LogODESolver(
        space, n_nodes=nodes, integrator=ScipySolveBVP(tol=tol, max_nodes=BVP_MAX_NODES,
                                                       save_result=True), use_jac=True)

    def solve(q0, q1, t):
        path = space.metric.geodesic(initial_point=q0, end_point=q1)
        q = np.asarray(path(t))
        res = space.metric.log_solver.integrator.result_
        ok = bool(res.status == 0)
        return ok, q, {"message": str(res.message), "nodes": int(len(res.x))}
    return solve


SHOOT_BUDGET_S = 15.0   # wall time of one LogShootingSolver solve before it is stopped


def solver_shooting(space, rtol=IVP_RTOL, atol=IVP_ATOL, method=MIN_METHOD, options=None):
    deadline = [float("inf")]
    space.metric.exp_solver = ExpODESolver(
        space, integrator=ScipySolveIVP(method="DOP853", rtol=rtol, atol=atol,
                                        events=arm.singular_event(deadline=deadline)))
    space.metric.log_solver = LogShootingSolver(
        space, optimizer=ScipyMinimize(method=method, options=options or MIN_OPTIONS,
                                       save_result=True))

    def solve(q0, q1, t):
        deadline[0] = time.perf_counter() + SHOOT_BUDGET_S
        path = space.metric.geodesic(initial_point=q0, end_point=q1)
        deadline[0] = float("inf")
        q = np.asarray(path(t))
        if q.shape != (len(t), 3):           # the exp stopped short (the singular-set event)
            return False, None, {"message": f"exp stopped short: {q.shape[0]} samples"}
        res = space.metric.log_solver.optimizer.result_
        end = float(np.max(np.abs(q[-1] - q1)))
        ok = bool(res.success)       # scipy.optimize.minimize's own verdict
        return ok, q, {"message": str(res.message), "nfev": int(res.nfev),
                       "boundary_error": end}
    return solve


SOLVERS = {
    "geomstats-logode": solver_logode,
    "geomstats-shooting": solver_shooting,
}


def run(problems, t, repeat, solvers=None, budget_s=1.5):
    """As scripts/peers.py times the scipy peers: up to `repeat` solves on the paper case,
    repeat − 2 on the others, fewer once budget_s is spent (at least one)."""
    out = {}
    for name in solvers or SOLVERS:
        space = make_space()
        solve = SOLVERS[name](space)
        rows = []
        for prob in problems:
            q0, q1 = np.array(prob["q_start"]), np.array(prob["q_goal"])
            r = repeat if prob["name"] == "paper_3r" else max(1, repeat - 2)
            ok, q, info, times = arm.timed(solve, q0, q1, t, r, budget_s)
            rows.append({"problem": prob["name"], "ok": ok, "runtime_s": float(np.median(times)),
                         "runtime_samples_s": times, "info": info,
                         "q": None if q is None else np.asarray(q).tolist()})
        out[name] = rows
    return out


def main():
    problems_file, out_file = sys.argv[1], sys.argv[2]
    spec = json.load(open(problems_file))
    t = np.array(spec["t"])
    result = {"versions": {"geomstats": geomstats.__version__, "scipy": scipy.__version__,
                           "numpy": np.__version__, "python": sys.version.split()[0],
                           "backend": gs.__name__},
              "solvers": run(spec["problems"], t, spec["repeat"], spec.get("solvers"))}
    json.dump(result, open(out_file, "w"))


if __name__ == "__main__":
    main()
