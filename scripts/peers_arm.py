"""The paper's 3R arm and its arc-length metric, written out in numpy for the peer solvers.

Independent of the workbench's C++ (written again here from docs/theory.md §2 and eq (17)):
the task map p(q) = (c1 r, s1 r, z), r = l2 c2 + l3 c23, z = l2 s2 + l3 s23 (arm base at the
origin, d = h = 0), its exact first, second and third partial derivatives, the pullback metric
G = JᵀJ, its spray a(q, v) = −G⁻¹Jᵀ H(v, v) and the spray's exact tangent map, the Christoffel
symbols and their exact derivatives, the closed-form IK and the closed-form geodesic (T6): IK
along the straight task segment. Used by scripts/peers.py (Debian's numpy) and
scripts/peers_geomstats.py (the .venv's numpy), so it needs numpy only.
"""

import math
import time
import warnings

import numpy as np

L2 = 1.0
L3 = 1.0
HALF_PI = 0.5 * np.pi


def partial(q, a1, a2, a3):
    """∂^a1_θ1 ∂^a2_θ2 ∂^a3_θ3 p(q) for q of shape (..., 3): shape (..., 3).

    d^k cos x = cos(x + kπ/2) and d^k sin x = sin(x + kπ/2)."""
    q = np.asarray(q, dtype=float)
    q1, q2, q23 = q[..., 0], q[..., 1], q[..., 1] + q[..., 2]
    k23 = a2 + a3
    r = L3 * np.cos(q23 + k23 * HALF_PI)
    z = L3 * np.sin(q23 + k23 * HALF_PI)
    if a3 == 0:
        r = r + L2 * np.cos(q2 + a2 * HALF_PI)
        z = z + L2 * np.sin(q2 + a2 * HALF_PI)
    c1 = np.cos(q1 + a1 * HALF_PI)
    s1 = np.sin(q1 + a1 * HALF_PI)
    pz = z if a1 == 0 else np.zeros_like(z)
    return np.stack([c1 * r, s1 * r, pz], axis=-1)


def _multi(i, *more):
    a = [0, 0, 0]
    for k in (i,) + more:
        a[k] += 1
    return a


def position(q):
    return partial(q, 0, 0, 0)


def jacobian(q):
    """J[..., a, i] = ∂_i p_a."""
    return np.stack([partial(q, *_multi(i)) for i in range(3)], axis=-1)


def hessian(q):
    """H[..., a, i, j] = ∂_i ∂_j p_a."""
    q = np.asarray(q, dtype=float)
    H = np.empty(q.shape[:-1] + (3, 3, 3))
    for i in range(3):
        for j in range(i, 3):
            H[..., :, i, j] = H[..., :, j, i] = partial(q, *_multi(i, j))
    return H


def third(q):
    """T[..., a, i, j, k] = ∂_i ∂_j ∂_k p_a."""
    q = np.asarray(q, dtype=float)
    T = np.empty(q.shape[:-1] + (3, 3, 3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                T[..., :, i, j, k] = partial(q, *_multi(i, j, k))
    return T


def metric(q):
    J = jacobian(q)
    return np.einsum("...ai,...aj->...ij", J, J)


def _jet_tables():
    """Index tables for jet(): the entries of J (3), H (9) and T (27), flattened, as
    d = B[I1] * (B[I2] + B[I3]) with B = (C1, l2 C2, l3 C23, 0, 1), C = (c, −s, −c, s) the
    derivative cycle of cos (d^k cos = C[k & 3], d^k sin = C[(k + 3) & 3])."""
    e = np.eye(3, dtype=int)
    rows = [e[i] for i in range(3)]
    rows += [e[i] + e[j] for i in range(3) for j in range(3)]
    rows += [e[i] + e[j] + e[k] for i in range(3) for j in range(3) for k in range(3)]
    a = np.array(rows)
    a1, a2, a3 = a[:, 0], a[:, 1], a[:, 2]
    zero, one = 12, 13
    elbow = a3 == 0                                       # l2's term has no θ3
    I1 = np.stack([a1 & 3, (a1 + 3) & 3, np.where(a1 == 0, one, zero)])
    I2 = np.stack([8 + ((a2 + a3) & 3), 8 + ((a2 + a3) & 3), 8 + ((a2 + a3 + 3) & 3)])
    I3 = np.stack([np.where(elbow, 4 + (a2 & 3), zero), np.where(elbow, 4 + (a2 & 3), zero),
                   np.where(elbow, 4 + ((a2 + 3) & 3), zero)])
    return I1, I2, I3


_I1, _I2, _I3 = _jet_tables()
_J1, _J2, _J3 = _I1[:, :12].copy(), _I2[:, :12].copy(), _I3[:, :12].copy()


def jet(q, order=3):
    """J[a, i], H[a, i, j] (and T[a, i, j, k] when order is 3) at one q of shape (3,), from
    one evaluation of six trigonometric values."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = L2 * math.cos(q[1]), L2 * math.sin(q[1])
    c23, s23 = L3 * math.cos(q[1] + q[2]), L3 * math.sin(q[1] + q[2])
    B = np.array((c1, -s1, -c1, s1, c2, -s2, -c2, s2, c23, -s23, -c23, s23, 0.0, 1.0))
    if order < 3:
        d = B[_J1] * (B[_J2] + B[_J3])
        return d[:, 0:3], d[:, 3:12].reshape(3, 3, 3)
    d = B[_I1] * (B[_I2] + B[_I3])
    return d[:, 0:3], d[:, 3:12].reshape(3, 3, 3), d[:, 12:39].reshape(3, 3, 3, 3)


def spray(q, v):
    """a(q, v) = −G⁻¹ Jᵀ H(v, v) (docs/theory.md T5), q and v of shape (3,)."""
    J, H = jet(q, 2)
    acc = (H @ v) @ v
    return -np.linalg.solve(J.T @ J, J.T @ acc)


def spray_and_tangent(q, v):
    """The spray a(q, v) and its exact partials ∂a/∂q, ∂a/∂v (3 × 3 each)."""
    J, H, T = jet(q, 3)
    G = J.T @ J
    Hv = H @ v                                  # H(·, v): Hv[a, i] (H symmetric in i, j)
    acc = Hv @ v                                # H(v, v)
    w = np.linalg.solve(G, J.T @ acc)           # a = −w
    # ∂_l: G ∂_l w = H_lᵀ acc + Jᵀ ∂_l H(v, v) − (H_lᵀ J + Jᵀ H_l) w, H_l = ∂_l J = H[:, :, l].
    dacc = (T @ v) @ v                          # dacc[a, l] = ∂_l H(v, v)_a
    # Σ_a H[a, i, l] (acc − J w)[a]: H_lᵀ acc − H_lᵀ J w (zero when J is square and regular)
    Hl_res = ((acc - J @ w) @ H.reshape(3, 9)).reshape(3, 3)
    JHlw = J.T @ (H @ w)                        # [i, l] = Σ_a J[a, i] Σ_j H[a, l, j] w[j]
    rhs = np.concatenate([Hl_res + J.T @ dacc - JHlw, 2.0 * (J.T @ Hv), (J.T @ acc)[:, None]],
                         axis=1)
    sol = np.linalg.solve(G, rhs)
    return -sol[:, 6], -sol[:, 0:3], -sol[:, 3:6]


def det_jacobian(q):
    """det J = −l2 l3 sin θ3 (l2 cos θ2 + l3 cos(θ2 + θ3)): zero on the singular set (elbow
    straight or folded, end effector on the waist axis), where G = JᵀJ is singular."""
    return -L2 * L3 * np.sin(q[2]) * (L2 * np.cos(q[1]) + L3 * np.cos(q[1] + q[2]))


class StepBudget(RuntimeError):
    """An integration of a peer exceeded its step budget."""


def singular_event(min_det=1e-3, max_steps=1000, deadline=None):
    """A terminal solve_ivp event on a state whose first three entries are q: it fires when
    |det J| falls below min_det (the ODE has no solution through the singular set; every
    problem's closed form keeps σ_min(J) ≥ 0.05, so |det J| ≳ 0.05 · 0.3 on the solution). As
    a budget for the peers (solve_ivp has no step limit; the workbench's integrators stop after
    max_steps 100000, but a Python step costs ~100 times more) it raises StepBudget after
    max_steps calls of the event (about one per step) in one integration, or once
    time.perf_counter() passes deadline[0] (when given: a wall-time budget of a whole solve)."""
    count = [0]

    def event(t, y):
        if t == 0.0:
            count[0] = 0
        count[0] += 1
        if count[0] > max_steps:
            raise StepBudget(f"more than {max_steps} steps in one integration")
        if deadline is not None and time.perf_counter() > deadline[0]:
            raise StepBudget("wall-time budget of the solve spent")
        return abs(det_jacobian(y)) - min_det

    event.terminal = True
    event.direction = -1
    return event


def christoffels(q):
    """Γ[..., k, i, j] = (G⁻¹ Jᵀ ∂_i∂_j p)_k, contravariant index first (geomstats' layout)."""
    J = jacobian(q)
    H = hessian(q)
    G = np.einsum("...ai,...aj->...ij", J, J)
    first = np.einsum("...am,...aij->...mij", J, H)          # Γ_m,ij
    return np.einsum("...km,...mij->...kij", np.linalg.inv(G), first)


def jacobian_christoffels(q):
    """dΓ[..., k, i, j, l] = ∂_l Γ^k_ij, exact (geomstats' layout: derivation index last)."""
    J = jacobian(q)
    H = hessian(q)
    T = third(q)
    G = np.einsum("...ai,...aj->...ij", J, J)
    Ginv = np.linalg.inv(G)
    first = np.einsum("...am,...aij->...mij", J, H)
    gamma = np.einsum("...km,...mij->...kij", Ginv, first)
    # ∂_l Γ_m,ij = Σ_a H[a, m, l] H[a, i, j] + J[a, m] T[a, i, j, l]
    dfirst = np.einsum("...aml,...aij->...mijl", H, H) + np.einsum("...am,...aijl->...mijl", J, T)
    # ∂_l G_mn = Σ_a H[a, m, l] J[a, n] + J[a, m] H[a, n, l]
    dG = np.einsum("...aml,...an->...mnl", H, J) + np.einsum("...am,...anl->...mnl", J, H)
    return np.einsum("...km,...mijl->...kijl", Ginv, dfirst) - np.einsum(
        "...km,...mnl,...nij->...kijl", Ginv, dG, gamma)


def ik(p, up=True, theta1_near=None):
    """Closed-form IK of the end-effector position p (elbow up: θ3 > 0), θ1 the 2π shift nearest
    theta1_near when given."""
    x, y, z = p
    rho = np.hypot(x, y)
    dist = np.sqrt(x * x + y * y + z * z)
    c3 = np.clip((dist * dist - L2 * L2 - L3 * L3) / (2.0 * L2 * L3), -1.0, 1.0)
    q3 = (1.0 if up else -1.0) * np.arccos(c3)
    q2 = np.arctan2(z, rho) - np.arctan2(L3 * np.sin(q3), L2 + L3 * np.cos(q3))
    q1 = np.arctan2(y, x)
    if theta1_near is not None:
        q1 -= 2.0 * np.pi * np.round((q1 - theta1_near) / (2.0 * np.pi))
    return np.array([q1, q2, q3])


def closed_form(q_start, q_goal, t):
    """The exact geodesic (T6): IK(p0 + t (p1 − p0)) on q_start's branch, θ1 kept continuous.

    Returns (q of shape (len(t), 3), miss): miss = the larger of max |q(0) − q_start| and
    max |q(1) − q_goal|, ~0 when the line starts at q_start (this IK has the shoulder facing
    the target only: a q_start reaching over its shoulder is on no branch of it) and reaches
    q_goal on that branch."""
    p0, p1 = position(q_start), position(q_goal)
    up = q_start[2] > 0.0
    out = np.empty((len(t), 3))
    prev = q_start[0]
    for i, ti in enumerate(t):
        out[i] = ik(p0 + ti * (p1 - p0), up, prev)
        prev = out[i, 0]
    start_miss = float(np.max(np.abs(out[0] - np.asarray(q_start))))
    return out, max(start_miss, float(np.max(np.abs(out[-1] - np.asarray(q_goal)))))


def timed(solve, q0, q1, t, repeat, budget_s=1.5):
    """Median wall time of up to `repeat` solves (fewer once `budget_s` is spent; at least 1);
    the last solve's result."""
    times = []
    ok, q, info = False, None, {}
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ok, q, info = solve(q0, q1, t)
        except Exception as e:  # a peer's failure is recorded, not fatal
            ok, q, info = False, None, {"message": f"{type(e).__name__}: {e}"}
        times.append(time.perf_counter() - t0)
        if q is None or sum(times) > budget_s:
            break
    return ok, q, info, times
