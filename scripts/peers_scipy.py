"""The scipy peers (Debian's python3-scipy): the geodesic BVP of the paper's 3R arm under its
arc-length metric solved by
  - shooting: scipy.integrate.solve_ivp (DOP853) on the geodesic ODE with the variational
    equations for the exact Jacobian of q(1) in q̇(0), and scipy.optimize.root (MINPACK hybrj);
  - collocation: scipy.integrate.solve_bvp with the exact Jacobian of the right-hand side.
Both get the exact spray and its exact tangent map (scripts/peers_arm.py), as the workbench has.
"""

import numpy as np
import scipy.integrate
import scipy.optimize

import peers_arm as arm

# Tolerances chosen on the paper case as the loosest that reach ~1e-10 against the closed form
# (the sweep is in the notes of results/PEERS.md); the workbench's integrators use the same.
SHOOT_RTOL = 1e-10
SHOOT_ATOL = 1e-12
ROOT_XTOL = 1e-12
BVP_TOL = 1e-8
BVP_NODES = 11
BVP_MAX_NODES = 2000


def _rhs(_t, x):
    q, v = x[:3], x[3:]
    return np.concatenate([v, arm.spray(q, v)])


def _rhs_variational(_t, x):
    q, v = x[:3], x[3:6]
    S = x[6:].reshape(6, 3)          # ∂(q, v)(t) / ∂v(0)
    a, da_dq, da_dv = arm.spray_and_tangent(q, v)
    dS = np.vstack([S[3:], da_dq @ S[:3] + da_dv @ S[3:]])
    return np.concatenate([v, a, dS.ravel()])


def shooting(q_start, q_goal, t_samples, rtol=SHOOT_RTOL, atol=SHOOT_ATOL, xtol=ROOT_XTOL):
    """DOP853 shooting with scipy.optimize.root on q̇(0); returns (ok, q(t_samples), info)."""
    q_start = np.asarray(q_start, float)
    q_goal = np.asarray(q_goal, float)
    S0 = np.vstack([np.zeros((3, 3)), np.eye(3)]).ravel()
    counts = {"integrations": 0}
    event = arm.singular_event()

    def residual(v0):
        counts["integrations"] += 1
        x0 = np.concatenate([q_start, v0, S0])
        try:
            sol = scipy.integrate.solve_ivp(_rhs_variational, (0.0, 1.0), x0, method="DOP853",
                                            rtol=rtol, atol=atol, events=event)
        except arm.StepBudget:
            return np.full(3, 1e3), np.eye(3)
        if not sol.success or sol.status != 0:   # failed, or stopped by the event
            return np.full(3, 1e3), np.eye(3)
        x1 = sol.y[:, -1]
        return x1[:3] - q_goal, x1[6:].reshape(6, 3)[:3]

    v_guess = q_goal - q_start       # the joint line's velocity
    root = scipy.optimize.root(residual, v_guess, jac=True, method="hybr",
                               options={"xtol": xtol})
    # The trajectory at the sample times from the converged q̇(0) (the state alone).
    try:
        sol = scipy.integrate.solve_ivp(_rhs, (0.0, 1.0), np.concatenate([q_start, root.x]),
                                        method="DOP853", rtol=rtol, atol=atol,
                                        t_eval=t_samples, events=event)
    except arm.StepBudget as e:
        return False, None, {"message": f"{root.message}; {e}", "nfev": int(root.nfev)}
    q = sol.y[:3].T if sol.status == 0 and sol.y.shape[1] == len(t_samples) else None
    boundary = float(np.max(np.abs(q[-1] - q_goal))) if q is not None else float("inf")
    ok = bool(root.success and q is not None)   # scipy.optimize.root's own verdict
    info = {"message": str(root.message), "nfev": int(root.nfev),
            "integrations": counts["integrations"] + 1, "boundary_error": boundary}
    return ok, q, info


def _bvp_fun(_t, y):
    q, v = y[:3].T, y[3:].T                              # (m, 3)
    J = arm.jacobian(q)
    H = arm.hessian(q)
    acc = np.einsum("maij,mi,mj->ma", H, v, v)
    G = np.einsum("mai,maj->mij", J, J)
    a = -np.linalg.solve(G, np.einsum("mai,ma->mi", J, acc)[..., None])[..., 0]
    return np.vstack([y[3:], a.T])


def _bvp_jac(_t, y):
    m = y.shape[1]
    out = np.zeros((6, 6, m))
    out[0:3, 3:6, :] = np.eye(3)[:, :, None]
    for k in range(m):
        _a, da_dq, da_dv = arm.spray_and_tangent(y[:3, k], y[3:, k])
        out[3:, 0:3, k] = da_dq
        out[3:, 3:6, k] = da_dv
    return out


def collocation(q_start, q_goal, t_samples, tol=BVP_TOL, nodes=BVP_NODES,
                max_nodes=BVP_MAX_NODES):
    """scipy.integrate.solve_bvp from the joint line; returns (ok, q(t_samples), info)."""
    q_start = np.asarray(q_start, float)
    q_goal = np.asarray(q_goal, float)
    x = np.linspace(0.0, 1.0, nodes)
    y0 = np.vstack([q_start[:, None] + (q_goal - q_start)[:, None] * x[None, :],
                    np.repeat((q_goal - q_start)[:, None], nodes, axis=1)])

    def bc(ya, yb):
        return np.concatenate([ya[:3] - q_start, yb[:3] - q_goal])

    E = np.zeros((6, 6))
    E[0:3, 0:3] = np.eye(3)
    Eb = np.zeros((6, 6))
    Eb[3:6, 0:3] = np.eye(3)

    def bc_jac(_ya, _yb):
        return E.copy(), Eb.copy()

    sol = scipy.integrate.solve_bvp(_bvp_fun, bc, x, y0, fun_jac=_bvp_jac, bc_jac=bc_jac,
                                    tol=tol, max_nodes=max_nodes)
    q = sol.sol(t_samples)[:3].T if sol.status == 0 else None
    info = {"message": str(sol.message), "nodes": int(len(sol.x)), "niter": int(sol.niter)}
    return bool(sol.status == 0), q, info
