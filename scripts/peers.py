#!/usr/bin/env python3
"""Peers in one run (issue 9): the paper's 3R arc-length geodesic BVP, and a seeded batch of
random pairs with a closed form, solved by scipy (Debian's python3-scipy: DOP853 shooting with
scipy.optimize.root, and solve_bvp), by geomstats (its PullbackMetric's geodesic BVP solvers,
in .venv/) and by the workbench (build/geodesic), every solution measured against the closed
form (T6: IK along the straight task segment, computed here, independently of the workbench).

Run through scripts/peers.sh (which installs what is missing); by hand:
    /usr/bin/python3 scripts/peers.py [--batch 20] [--seed 9] [--quick]
Writes results/peers.json (raw numbers) and results/PEERS.md (the tables).
No peer's code enters the project: scipy and geomstats are called as installed.
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import peers_arm as arm  # noqa: E402
import peers_scipy  # noqa: E402

GEODESIC = os.path.join(ROOT, "build", "geodesic")
VENV_PY = os.path.join(ROOT, ".venv", "bin", "python")
SAMPLES = 201
ACCURATE = 1e-8          # "accurate": max |q − q_ref| over the samples at most this
P1 = np.array([1.1422, 0.0414, 1.4506])   # experiments/configs/paper_3r.json
P2 = np.array([0.9327, 0.1968, 1.5304])
# The sampling box of the batch (the paper gives no joint limits; elbow up, θ3 > 0).
BOX_LO = np.array([-2.5, -1.0, 0.3])
BOX_HI = np.array([2.5, 1.4, 2.8])
BASELINE = "workbench-shooting-arkode-verner"

WORKBENCH_RUNS = [
    ("workbench-shooting-rk4", {"bvp": {"type": "shooting"}}),   # the defaults: RK4, 400 steps
    ("workbench-shooting-arkode-verner",
     {"bvp": {"type": "shooting", "tol": 1e-12},
      "integrator": {"type": "arkode", "table": "verner_8_5_6", "rtol": 1e-10, "atol": 1e-12}}),
    ("workbench-shooting-cvode-adams",
     {"bvp": {"type": "shooting", "tol": 1e-12},
      "integrator": {"type": "cvode", "method": "adams", "rtol": 1e-10, "atol": 1e-12}}),
    ("workbench-collocation-hs-30", {"bvp": {"type": "collocation", "nodes": 30, "tol": 1e-12}}),
]
PEER_DESCRIPTIONS = {
    "scipy-dop853-shooting": "solve_ivp DOP853 (rtol 1e-10, atol 1e-12) with the variational "
                             "equations, root (hybr) on q̇(0) with the exact Jacobian",
    "scipy-solve_bvp": "solve_bvp (tol 1e-8, 11 initial nodes, mesh refined by scipy), exact "
                       "fun_jac and bc_jac",
    "geomstats-logode": "PullbackMetric + LogODESolver (solve_bvp, tol 1e-8, 11 initial nodes, "
                        "exact jacobian_christoffels)",
    "geomstats-shooting": "PullbackMetric + LogShootingSolver (BFGS, finite-difference "
                          "gradients) on ExpODESolver (DOP853, rtol 1e-10, atol 1e-12)",
    "workbench-shooting-rk4": "single shooting, RK4 400 steps, Newton tol 1e-10 (defaults)",
    "workbench-shooting-arkode-verner": "single shooting, ARKODE Verner 8(5,6) adaptive, rtol "
                                        "1e-10, atol 1e-12, Newton tol 1e-12",
    "workbench-shooting-cvode-adams": "single shooting, CVODES Adams, rtol 1e-10, atol 1e-12, "
                                      "Newton tol 1e-12",
    "workbench-collocation-hs-30": "Hermite-Simpson collocation, 30 nodes, Ipopt tol 1e-12",
}


# ---------------------------------------------------------------- problems and the closed form

def finite_or_none(x):
    """x with every infinite or NaN number replaced by None (JSON null): Python's json writes
    them as Infinity and NaN, which are not JSON (results/peers.json had them)."""
    if isinstance(x, float):
        return x if np.isfinite(x) else None
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_or_none(v) for v in x]
    return x


def admissible(q0, q1, t):
    """The closed form exists and is well conditioned: the straight task segment stays on q0's
    IK branch (elbow up), clear of the singular set (θ3 ∈ [0.2, π − 0.2], distance from the waist
    axis ≥ 0.2, σ_min(J) ≥ 0.05), inside the box, continuous, and ends at q1."""
    ref, miss = arm.closed_form(q0, q1, t)
    if miss > 1e-9 or np.max(np.abs(np.diff(ref, axis=0))) > 0.05:
        return None
    if np.any(ref < BOX_LO) or np.any(ref > BOX_HI):
        return None
    if ref[:, 2].min() < 0.2 or ref[:, 2].max() > np.pi - 0.2:
        return None
    p = arm.position(ref)
    if np.hypot(p[:, 0], p[:, 1]).min() < 0.2:
        return None
    if min(np.linalg.svd(arm.jacobian(q), compute_uv=False)[-1] for q in ref[::10]) < 0.05:
        return None
    return ref


def make_problems(batch, seed, t):
    q0 = arm.ik(P1, up=True)
    q1 = arm.ik(P2, up=True, theta1_near=q0[0])
    problems = [{"name": "paper_3r", "q_start": q0.tolist(), "q_goal": q1.tolist()}]
    rng = np.random.default_rng(seed)
    drawn = 0
    while len(problems) < batch + 1:
        drawn += 1
        a = rng.uniform(BOX_LO, BOX_HI)
        b = rng.uniform(BOX_LO, BOX_HI)
        span = np.max(np.abs(b - a))
        if span < 0.2 or span > 1.5:
            continue
        if admissible(a, b, t) is None:
            continue
        problems.append({"name": f"random_{len(problems):02d}", "q_start": a.tolist(),
                         "q_goal": b.tolist()})
    return problems, drawn


# ---------------------------------------------------------------- running the solvers

def run_scipy(problems, t, repeat):
    solvers = {"scipy-dop853-shooting": peers_scipy.shooting,
               "scipy-solve_bvp": peers_scipy.collocation}
    out = {}
    for name, solve in solvers.items():
        rows = []
        for prob in problems:
            q0, q1 = np.array(prob["q_start"]), np.array(prob["q_goal"])
            r = repeat if prob["name"] == "paper_3r" else max(1, repeat - 2)
            ok, q, info, times = arm.timed(solve, q0, q1, t, r)
            rows.append({"problem": prob["name"], "ok": ok, "runtime_s": float(np.median(times)),
                         "runtime_samples_s": times, "info": info,
                         "q": None if q is None else np.asarray(q).tolist()})
        out[name] = rows
    return out


def run_geomstats(problems, t, repeat, tmp):
    spec = os.path.join(tmp, "geomstats_problems.json")
    out = os.path.join(tmp, "geomstats_out.json")
    json.dump({"t": t.tolist(), "repeat": repeat, "problems": problems}, open(spec, "w"))
    proc = subprocess.run([VENV_PY, os.path.join(HERE, "peers_geomstats.py"), spec, out],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError("peers_geomstats.py failed:\n" + proc.stderr[-3000:])
    return json.load(open(out))


def wait_for_binary(limit_s=600):
    waited = 0
    while not os.access(GEODESIC, os.X_OK):
        if waited >= limit_s:
            raise RuntimeError(f"{GEODESIC} missing (build it: bash scripts/setup.sh)")
        print(f"peers: waiting for {GEODESIC} (being rebuilt?)", flush=True)
        time.sleep(10)
        waited += 10


def run_workbench(problems, t, repeat, tmp):
    out = {label: [] for label, _ in WORKBENCH_RUNS}
    meta = {}
    for prob in problems:
        config = {
            "name": "peers_" + prob["name"],
            "description": "scripts/peers.py: the workbench beside scipy and geomstats",
            "robot": {"model": "paper_mobile_3r", "d": 0.0, "h": 0.0},
            "metric": {"type": "arc_length"},
            "start": {"joints": prob["q_start"]},
            "goal": {"joints": prob["q_goal"]},
            "samples": SAMPLES,
            "runs": [dict(run, label=label, repeat=repeat) for label, run in WORKBENCH_RUNS],
        }
        cfg = os.path.join(tmp, f"wb_{prob['name']}.json")
        res = os.path.join(tmp, f"wb_{prob['name']}_result.json")
        json.dump(config, open(cfg, "w"), indent=1)
        for attempt in range(3):
            wait_for_binary()
            if os.path.exists(res):
                os.remove(res)
            proc = subprocess.run([GEODESIC, "run", cfg, "--out", res], capture_output=True,
                                  text=True)
            # A run that fails still writes the result (and the exit status is nonzero).
            if os.path.exists(res):
                break
            time.sleep(5)   # a binary replaced mid-run; try again
        else:
            raise RuntimeError(f"geodesic run {cfg} failed:\n{proc.stdout}\n{proc.stderr}")
        doc = json.load(open(res))
        meta = {"code_version": doc.get("code_version"), "machine": doc.get("machine")}
        for run in doc["runs"]:
            traj = run.get("trajectory") or {}
            wb_t = np.array(traj.get("t", []))
            q = traj.get("q")
            if q is not None and (len(wb_t) != len(t) or np.max(np.abs(wb_t - t)) > 1e-12):
                raise RuntimeError("the workbench's sample times differ from the peers'")
            out[run["label"]].append({
                "problem": prob["name"], "ok": run["status"] == "converged",
                "runtime_s": run["runtime_s"], "runtime_samples_s": run.get("runtime_samples_s"),
                "info": {"message": run.get("message"), "status": run["status"],
                         "iterations": run.get("iterations"),
                         "workbench_reference_error":
                             (run.get("measures") or {}).get("reference_error"),
                         "workbench_reference": doc.get("reference"),
                         "q_start": doc.get("q_start"), "q_goal": doc.get("q_goal")},
                "q": q})
    return out, meta


# ---------------------------------------------------------------- measures and tables

def measure(solvers, refs):
    for rows in solvers.values():
        for row in rows:
            q = row.pop("q")
            ref = refs[row["problem"]]
            q = None if q is None else np.array(q, dtype=float)
            fits = q is not None and q.shape == ref.shape and np.all(np.isfinite(q))
            row["error"] = float(np.max(np.abs(q - ref))) if fits else None
            row["ok"] = bool(row["ok"] and fits)
            row["accurate"] = bool(row["ok"] and row["error"] is not None
                                   and row["error"] <= ACCURATE)


def summary(rows, base_rows):
    base = {r["problem"]: r["runtime_s"] for r in base_rows}
    n = len(rows)
    ok = [r for r in rows if r["ok"]]
    errs = [r["error"] for r in ok if r["error"] is not None]
    # Times and ratios over the converged solves (a failure's time is the budget it spent);
    # a ratio where the baseline reports no time is left out.
    times = [r["runtime_s"] for r in ok]
    ratios = [r["runtime_s"] / base[r["problem"]] for r in ok if base[r["problem"]] > 0]
    some = lambda f, x: float(f(x)) if x else None  # noqa: E731
    return {"problems": n, "converged": len(ok), "accurate": sum(r["accurate"] for r in rows),
            "median_time_s": some(np.median, times),
            "median_error": some(np.median, errs), "max_error": some(np.max, errs),
            "median_time_ratio": some(np.median, ratios), "max_time_ratio": some(np.max, ratios),
            "min_time_ratio": some(np.min, ratios)}


def fmt_t(s):
    if s is None:
        return "—"
    return f"{s * 1e3:.3g} ms" if s < 1 else f"{s:.3g} s"


def fmt_r(x):
    return "—" if x is None else f"{x:.3g}"


def fmt_e(e):
    return "—" if e is None else f"{e:.1e}"


def git(*args):
    try:
        env = dict(os.environ, GIT_OPTIONAL_LOCKS="0")   # read only: no index refresh
        return subprocess.run(["git", "-C", ROOT, *args], capture_output=True, text=True,
                              check=True, env=env).stdout.strip()
    except Exception:
        return "unknown"


def deb_version(pkg):
    try:
        return subprocess.run(["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True,
                              text=True, check=True).stdout.strip()
    except Exception:
        return "unknown"


def machine():
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return f"{platform.system()} {platform.release()} {platform.machine()}; {cpu}; " \
           f"{os.cpu_count()} cores; load average at the start {load}"


def write_markdown(doc, path):
    order = list(doc["solvers"].keys())
    paper = {name: next(r for r in rows if r["problem"] == "paper_3r")
             for name, rows in doc["solvers"].items()}
    base_paper = paper[BASELINE]["runtime_s"]
    v = doc["versions"]
    L = []
    L.append("# Peers: scipy and geomstats beside the workbench")
    L.append("")
    L.append("Generated by `bash scripts/peers.sh` (scripts/peers.py) — do not edit by hand. "
             "The arc-length geodesic BVP of the paper's 3R arm (d = h = 0), solved by each "
             "solver from the same start and goal, and measured against the closed form (T6: "
             "IK along the straight task segment, computed in Python, independently of the "
             "workbench) at the same 201 sample times: *error* is max |q − q_ref| over the "
             "samples. *Time* is the wall time of one solve in its own process (median of up "
             "to 5 solves on the paper case, 3 on the batch, fewer for a Python solver once "
             "1.5 s is spent; the workbench's `runtime_s`, the median of `repeat` solves), "
             "from the start and goal to the sampled trajectory, the process start, imports "
             "and set-up excluded. *× arkode* is the time over that of the workbench's ARKODE "
             "Verner shooting on the same problem.")
    L.append("")
    L.append(f"- date: {doc['date']}")
    L.append(f"- machine: {doc['machine']}")
    L.append(f"- workbench: `{doc['workbench']['git']}` (git rev-parse HEAD; working tree "
             f"{doc['workbench']['tree']}), binary code_version `{doc['workbench']['code_version']}`")
    L.append(f"- scipy peers: Debian python3-scipy {v['scipy_debian_package']} (scipy "
             f"{v['scipy']}, numpy {v['numpy']}, Python {v['python']}, /usr/bin/python3)")
    g = v["geomstats"]
    L.append(f"- geomstats peers: geomstats {g['geomstats']} (backend {g['backend']}; scipy "
             f"{g['scipy']}, numpy {g['numpy']} from PyPI, .venv/, "
             "scripts/peers-requirements.txt)")
    L.append(f"- batch: {doc['batch']['size']} random pairs, seed {doc['batch']['seed']}, drawn "
             f"uniformly in the box θ1 ∈ [{BOX_LO[0]}, {BOX_HI[0]}], θ2 ∈ [{BOX_LO[1]}, "
             f"{BOX_HI[1]}], θ3 ∈ [{BOX_LO[2]}, {BOX_HI[2]}] (elbow up; the paper gives no "
             f"joint limits), kept when 0.2 ≤ max|q1 − q0| ≤ 1.5 and the closed form exists "
             f"and is well conditioned (the task segment stays in the box on one IK branch, "
             f"θ3 ∈ [0.2, π − 0.2], ≥ 0.2 from the waist axis, σ_min(J) ≥ 0.05): "
             f"{doc['batch']['size']} kept of {doc['batch']['drawn']} drawn")
    L.append(f"- rerun: `bash scripts/peers.sh` (about {doc['wall_s'] / 60:.1f} min here)")
    L.append("")
    L.append("## The paper case")
    L.append("")
    L.append("| solver | status | time | × arkode | error vs closed form |")
    L.append("|---|---|---|---|---|")
    for name in order:
        r = paper[name]
        status = "converged" if r["ok"] else "failed: " + str(r["info"].get("message"))[:60]
        L.append(f"| {name} | {status} | {fmt_t(r['runtime_s'])} | "
                 f"{r['runtime_s'] / base_paper:.3g} | {fmt_e(r['error'])} |")
    L.append("")
    L.append(f"## The batch ({doc['batch']['size']} random pairs)")
    L.append("")
    L.append("*converged*: the solver reports success; *accurate*: converged and within "
             f"{ACCURATE:g} of the closed form. Errors, times and time ratios are over the "
             "converged solves (a failure's time is the budget it spent); the time ratio is per "
             "problem, against the workbench's ARKODE shooting on the same problem (whether or "
             "not that converged), then its median (min–max). Single shooting from the joint "
             "line fails on the longer pairs for every shooting solver, peers and workbench "
             "alike; collocation converges on them.")
    L.append("")
    L.append("| solver | converged | accurate | median time | × arkode (median, min–max) | "
             "median error | max error |")
    L.append("|---|---|---|---|---|---|---|")
    for name in order:
        s = doc["summary_batch"][name]
        L.append(f"| {name} | {s['converged']}/{s['problems']} | {s['accurate']}/{s['problems']} "
                 f"| {fmt_t(s['median_time_s'])} | {fmt_r(s['median_time_ratio'])} "
                 f"({fmt_r(s['min_time_ratio'])}–{fmt_r(s['max_time_ratio'])}) | "
                 f"{fmt_e(s['median_error'])} | {fmt_e(s['max_error'])} |")
    L.append("")
    L.append("## The solvers")
    L.append("")
    for name in order:
        L.append(f"- **{name}**: {PEER_DESCRIPTIONS.get(name, '')}")
    L.append("")
    L.append("## Notes")
    L.append("")
    for note in doc["notes"]:
        L.append(f"- {note}")
    L.append("")
    open(path, "w").write("\n".join(L))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batch", type=int, default=20, help="random pairs (default 20)")
    ap.add_argument("--seed", type=int, default=9, help="their seed (default 9)")
    ap.add_argument("--repeat", type=int, default=5, help="timing repeats (default 5)")
    ap.add_argument("--out-dir", default=os.path.join(ROOT, "results"))
    ap.add_argument("--raw", help="keep (or, if it exists, reuse) the solvers' raw output here")
    args = ap.parse_args()
    start = time.perf_counter()
    mach = machine()      # the load average before this run adds its own
    t = np.linspace(0.0, 1.0, SAMPLES)
    problems, drawn = make_problems(args.batch, args.seed, t)
    refs = {p["name"]: arm.closed_form(np.array(p["q_start"]), np.array(p["q_goal"]), t)[0]
            for p in problems}
    print(f"peers: {len(problems)} problems (paper case + {args.batch} of {drawn} drawn)",
          flush=True)
    if args.raw and os.path.exists(args.raw):
        wb, wb_meta, sp, gm, mach, run_s = json.load(open(args.raw))
    else:
        with tempfile.TemporaryDirectory(prefix="peers_") as tmp:
            print("peers: workbench", flush=True)
            wb, wb_meta = run_workbench(problems, t, args.repeat, tmp)
            print("peers: scipy", flush=True)
            sp = run_scipy(problems, t, args.repeat)
            print("peers: geomstats", flush=True)
            gm = run_geomstats(problems, t, args.repeat, tmp)
        run_s = time.perf_counter() - start
        if args.raw:
            json.dump([wb, wb_meta, sp, gm, mach, run_s], open(args.raw, "w"))
    solvers = {**sp, **gm["solvers"], **wb}
    measure(solvers, refs)

    # The workbench's own reference against the one computed here, and its endpoints.
    wb_check = {"max_reference_error_difference": 0.0, "max_endpoint_difference": 0.0,
                "reference_counts": {}}
    for r in wb[BASELINE]:
        ref = r["info"]["workbench_reference"]
        wb_check["reference_counts"][ref] = wb_check["reference_counts"].get(ref, 0) + 1
    for rows in wb.values():
        for r in rows:
            prob = next(p for p in problems if p["name"] == r["problem"])
            d = max(np.max(np.abs(np.array(r["info"]["q_start"]) - prob["q_start"])),
                    np.max(np.abs(np.array(r["info"]["q_goal"]) - prob["q_goal"])))
            wb_check["max_endpoint_difference"] = max(wb_check["max_endpoint_difference"], float(d))
            own = r["info"]["workbench_reference_error"]
            if own is not None and r["error"] is not None:
                wb_check["max_reference_error_difference"] = max(
                    wb_check["max_reference_error_difference"], abs(own - r["error"]))
    batch_names = {p["name"] for p in problems if p["name"] != "paper_3r"}
    summary_batch = {name: summary([r for r in rows if r["problem"] in batch_names],
                                   [r for r in solvers[BASELINE] if r["problem"] in batch_names])
                     for name, rows in solvers.items()}
    notes = [
        "Every solver gets the exact metric derivatives: the scipy peers the exact spray "
        "a(q, v) = −G⁻¹Jᵀ H(v, v) and its exact tangent map (the variational equations of "
        "shooting, solve_bvp's fun_jac); geomstats the immersion's exact Jacobian and Hessian "
        "(it forms G, ∂G and the Christoffel symbols itself) and the exact Jacobian of the "
        "Christoffel symbols for LogODESolver (scripts/peers_arm.py, checked against finite "
        "differences). All start from the joint line (q̇(0) = q1 − q0, or the linear path).",
        "Tolerances of the Python peers were chosen on the paper case as the loosest reaching "
        "~1e-10 (DOP853 rtol 1e-10 / 1e-11 / 1e-12: 2e-11 / 2e-12 / 3e-13 at 69 / 82 / 94 ms; "
        "solve_bvp tol 1e-7 / 1e-8 / 1e-9: 1.1e-9 / 5.7e-11 / 1.4e-12 at 46 / 46 / 60 ms); the "
        "workbench's integrators run at the same rtol 1e-10, atol 1e-12.",
        "geomstats' numpy backend has no autodiff, so PullbackMetric gets no log solver by "
        "default (its default, LogShootingSolver with autodiff gradients through a 100-step "
        "Euler exp, needs the autograd or pytorch backend, not installed here). Its "
        "LogShootingSolver minimises the squared end-point miss with scipy.optimize.minimize "
        "on finite-difference gradients, which caps its accuracy near 1e-8: the default "
        "L-BFGS-B stops 'ABNORMAL' at 6e-9 after 200 evaluations (5 s); BFGS (used here, "
        "gtol 1e-14) reports success at 9e-9 in ~50 evaluations; BFGS with eps 1e-10 and "
        "DOP853 rtol 1e-12 reaches 6e-11 in 6 s but reports precision loss. Its exp costs "
        "~25 ms: geomstats' geodesic_equation inverts G and contracts the Christoffel "
        "symbols with einsum at every right-hand side.",
        "geomstats' LogODESolver is a thin wrapper of scipy.integrate.solve_bvp (PyPI scipy "
        f"{gm['versions']['scipy']} in .venv/) on geomstats' geodesic equation; given the same "
        "tolerance and mesh it reaches the same error as scipy-solve_bvp.",
        "The Python peers pay the interpreter: the spray costs ~22 µs and the spray with its "
        "tangent map ~65 µs per call in numpy here (the workbench's C++ about 100 times less); "
        "the ratios measure the tools as a user would run them, not the integration methods.",
        f"The workbench's own closed-form reference agrees with the one computed here: "
        "where it has one, the reference errors it reports differ from the ones measured here "
        f"by at most {wb_check['max_reference_error_difference']:.1e}; its endpoints (from "
        f"the joints given) by {wb_check['max_endpoint_difference']:.1e}. Its reference "
        "notes: " + "; ".join(f"{n}× `{ref}`" for ref, n in wb_check["reference_counts"].items())
        + ".",
    ]
    doc = {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "machine": mach,
        "workbench": {"git": git("rev-parse", "HEAD"),
                      "tree": "dirty" if git("status", "--porcelain", "--untracked-files=no")
                      else "clean", **wb_meta},
        "versions": {"scipy": scipy.__version__, "numpy": np.__version__,
                     "python": platform.python_version(),
                     "scipy_debian_package": deb_version("python3-scipy"),
                     "geomstats": gm["versions"]},
        "samples": SAMPLES, "accurate_threshold": ACCURATE, "baseline": BASELINE,
        "batch": {"size": args.batch, "seed": args.seed, "drawn": drawn,
                  "box_lo": BOX_LO.tolist(), "box_hi": BOX_HI.tolist()},
        "problems": problems,
        "solvers": solvers,
        "summary_batch": summary_batch,
        "workbench_check": wb_check,
        "notes": notes,
    }
    doc["wall_s"] = run_s + 2.0    # the solvers' runs, and about 2 s of set-up and tables
    os.makedirs(args.out_dir, exist_ok=True)
    json.dump(finite_or_none(doc), open(os.path.join(args.out_dir, "peers.json"), "w"), indent=1,
              allow_nan=False)
    write_markdown(doc, os.path.join(args.out_dir, "PEERS.md"))
    print(f"peers: wrote {args.out_dir}/peers.json and PEERS.md in {doc['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
