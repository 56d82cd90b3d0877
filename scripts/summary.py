#!/usr/bin/env python3
"""Prints a Markdown table of the runs of one or more geodesic result files."""
import json
import sys

COLUMNS = ["boundary_error", "straightness", "length", "energy", "speed_variation", "max_jerk"]


def fmt(x):
    return "—" if x is None else f"{x:.6g}"


def main(paths):
    print("# Results summary\n")
    print("Written by `scripts/reproduce.sh` from the result files named below; every number is")
    print("read from them. Runtime is the solve's wall time on the machine the file records.\n")
    print("| experiment | run | status | iterations | RHS evaluations | runtime (ms) | "
          + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * (6 + len(COLUMNS)))
    machines = set()
    for path in paths:
        with open(path) as f:
            doc = json.load(f)
        machines.add(f"{doc['machine']} (code {doc['code_version']})")
        for run in doc["runs"]:
            m = run.get("measures") or {}
            cells = [doc["name"], run["label"], run["status"], str(run["iterations"]),
                     str(run["rhs_evaluations"]), f"{run['runtime_s'] * 1e3:.3g}"]
            cells += [fmt(m.get(c)) for c in COLUMNS]
            print("| " + " | ".join(cells) + " |")
    print()
    for machine in sorted(machines):
        print(f"Machine: {machine}.")


if __name__ == "__main__":
    main(sys.argv[1:])
