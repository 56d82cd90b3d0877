#!/usr/bin/env python3
"""Writes the shipped chain_scaling configs, experiments/configs/chain_scaling_n<N>.json.

The generated spatial n-link chain (robot model "chain": unit length and mass, alternating joint
axes) between two smooth bends of it, q0_i = 0.3 sin(pi (i + 1/2) / n) and
q1_i = q0_i + 0.2 cos(pi (i + 1/2) / n), for n = 3 ... 100: the kinetic-energy geodesic by RK4 shooting,
CVODE shooting and collocation, with a rotor inertia of 0.01 kg m^2 on every joint (the
metric's regularization; the bare chain's light distal links make its free motions violently
unstable beyond n = 20), so that the cost of a solve can be read against n (results/
REPORT.md; the right-hand sides alone are in results/BENCHMARKS.md). Run it again after changing
it; the configs are committed.
"""
import json
import math
import os

SIZES = [3, 5, 10, 20, 50, 100]


def config(n):
    q0 = [round(0.3 * math.sin(math.pi * (i + 0.5) / n), 6) for i in range(n)]
    q1 = [round(q0[i] + 0.2 * math.cos(math.pi * (i + 0.5) / n), 6) for i in range(n)]
    return {
        "name": f"chain_scaling_n{n:03d}",
        "description": (f"The generated spatial {n}-link chain (unit length and mass, alternating "
                        "joint axes) between two smooth bends: its kinetic-energy geodesic, with "
                        "a rotor inertia of 0.01 kg m^2 on every joint (regularization: without "
                        "it the light distal links whip and shooting diverges beyond n = 20), by "
                        "RK4 "
                        "shooting, CVODE shooting and Hermite-Simpson collocation (L-BFGS Hessian, "
                        "which keeps the cost of an iteration low at large n). Written by "
                        "scripts/make_chain_configs.py; one of chain_scaling_n003 ... n100."),
        "robot": {"model": "chain", "n": n},
        "metric": {"type": "kinetic_energy", "regularization": 0.01},
        "start": {"joints": q0},
        "goal": {"joints": q1},
        "samples": 51,
        "runs": [
            {"label": "rk4-shooting", "bvp": {"type": "shooting", "tol": 1e-10},
             "integrator": {"type": "rk4", "steps": 100}},
            {"label": "cvode-shooting", "bvp": {"type": "shooting", "tol": 1e-10},
             "integrator": {"type": "cvode", "rtol": 1e-8, "atol": 1e-10, "max_steps": 20000}},
            {"label": "collocation-hs-20",
             "bvp": {"type": "collocation", "nodes": 20, "tol": 1e-10,
                     "hessian": "limited-memory"}},
        ],
    }


def main():
    folder = os.path.join(os.path.dirname(__file__), "..", "experiments", "configs")
    for n in SIZES:
        doc = config(n)
        with open(os.path.join(folder, doc["name"] + ".json"), "w") as out:
            out.write(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
