#!/usr/bin/env python3
"""The penalty metric G + w aᵀa of experiments/configs/mobile_3r_whole_body.json, continued in w.

Shooting from the joint line converges for w <= 10 only (README, Known limits); each step here
starts from the converged initial velocity of the previous weight, w <- 1.15 w, from w = 1 to
w_max. Every solve is a `geodesic run` of a generated config (recorded in the output, with the
initial velocity it started from), so every number is reproducible with the CLI alone.

Writes results/mobile_penalty_continuation.json (one row per weight: status, Newton iterations,
slip, base travel, kinetic energy, the penalty metric's energy) and, when matplotlib is there,
results/figures/mobile_penalty_continuation.png (slip per travel and kinetic energy against w,
with the sliding base's and the no-slip plan's values from results/mobile_3r_whole_body.json).

usage: scripts/penalty_continuation.py [--geodesic build/geodesic] [--w-max 1000] [--steps 400]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--geodesic", default=os.path.join(ROOT, "build", "geodesic"))
    ap.add_argument("--w-max", type=float, default=1000.0)
    ap.add_argument("--factor", type=float, default=1.15)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "mobile_penalty_continuation.json"))
    args = ap.parse_args(argv)
    base = json.load(open(os.path.join(ROOT, "experiments", "configs", "mobile_3r_whole_body.json")))
    rows, v, w = [], None, 1.0
    with tempfile.TemporaryDirectory() as tmp:
        while w <= args.w_max * (1 + 1e-12):
            bvp = {"type": "shooting", "tol": 1e-11, "max_iterations": 100}
            if v is not None:
                bvp["initial_velocity"] = v
            config = dict(base, name="penalty_continuation", samples=201,
                          runs=[{"label": f"penalty-{w:.6g}", "constraint": "none",
                                 "metric": {"type": "penalty", "penalty": w}, "bvp": bvp,
                                 "integrator": {"type": "rk4", "steps": args.steps}}])
            cpath, rpath = os.path.join(tmp, "c.json"), os.path.join(tmp, "r.json")
            json.dump(config, open(cpath, "w"))
            p = subprocess.run([args.geodesic, "run", cpath, "--out", rpath, "--quiet"],
                               capture_output=True, text=True)
            if p.returncode not in (0, 3):
                sys.exit(f"penalty_continuation: geodesic run failed at w = {w}: {p.stderr}")
            doc = json.load(open(rpath))
            run = doc["runs"][0]
            m = run.get("measures") or {}
            rows.append({"penalty": w, "status": run["status"], "iterations": run["iterations"],
                         "started_from": v, "initial_velocity": run["initial_velocity"],
                         "slip": m.get("slip"), "base_travel": m.get("base_travel"),
                         "kinetic_energy": m.get("kinetic_energy.energy"),
                         "penalty_energy": m.get("energy"), "code_version": doc["code_version"]})
            print(f"w = {w:9.4g}: {run['status']:12s} {run['iterations']:3d} iterations, slip "
                  f"{m.get('slip', float('nan')):.4g} m of {m.get('base_travel', float('nan')):.4g} m",
                  file=sys.stderr)
            if run["status"] != "converged":
                break
            v, w = run["initial_velocity"], w * args.factor
        out = {"name": "mobile_penalty_continuation", "config": base,
               "machine": doc["machine"], "steps": args.steps, "factor": args.factor, "rows": rows}
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    json.dump(out, open(args.out, "w"), indent=1)
    print(f"wrote {args.out}", file=sys.stderr)
    plot(out, os.path.join(os.path.dirname(args.out), "figures", "mobile_penalty_continuation.png"))


def plot(out, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("penalty_continuation: no matplotlib: no figure", file=sys.stderr)
        return
    rows = [r for r in out["rows"] if r["status"] == "converged"]
    w = [r["penalty"] for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    a1.loglog(w, [r["slip"] / r["base_travel"] for r in rows], "o-", ms=3)
    a1.axhline(0.01, color="k", ls=":", lw=1, label="1% of the travel")
    a1.set_xlabel("penalty weight w")
    a1.set_ylabel("slip / base travel")
    a1.grid(True, which="both", alpha=0.3)
    a1.legend()
    a2.semilogx(w, [r["kinetic_energy"] for r in rows], "o-", ms=3, label="penalty geodesic")
    try:
        shipped = json.load(open(os.path.join(ROOT, "results", "mobile_3r_whole_body.json")))
        for run in shipped["runs"]:
            if run["label"] in ("sliding-base", "no-slip-shooting"):
                a2.axhline(run["measures"]["kinetic_energy.energy"], ls="--", lw=1,
                           color="C1" if run["label"] == "sliding-base" else "C2",
                           label=run["label"])
    except (OSError, KeyError, ValueError):
        pass
    a2.set_xlabel("penalty weight w")
    a2.set_ylabel("kinetic energy ∫ q̇ᵀGq̇ dt")
    a2.grid(True, which="both", alpha=0.3)
    a2.legend()
    fig.suptitle("mobile_3r_whole_body: penalty metric G + w aᵀa, continued in w", fontsize=10)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=150, metadata={"Software": None})
    print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
