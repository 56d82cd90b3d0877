#!/usr/bin/env python3
"""Turns Google Benchmark's JSON (results/bench.json) into a Markdown table of medians."""
import json
import sys


def main(path_in, path_out):
    with open(path_in) as f:
        doc = json.load(f)
    ctx = doc["context"]
    lines = [
        "# Benchmark medians",
        "",
        f"Written by `scripts/bench.sh` on {ctx.get('date', '?')}: {ctx.get('num_cpus', '?')} CPUs "
        f"at {ctx.get('mhz_per_cpu', '?')} MHz, workbench built in Release. Median CPU time "
        "over the repetitions; the counters are per solve. The last column is the largest joint "
        "error against the closed-form straight line over 201 samples, from a separate solve "
        "at tol 1e-13 with the same steps: the integrator's error, not the tolerance's.",
        "",
        "| benchmark | median CPU time | Newton iterations | RHS evaluations | RK4 error vs closed form |",
        "|---|---|---|---|---|",
    ]
    for b in doc["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        newton = b.get("newton_iterations")
        rhs = b.get("rhs_evaluations")
        error = b.get("closed_form_error")
        lines.append(
            f"| `{b['run_name']}` | {b['cpu_time']:.4g} {b.get('time_unit', 'ns')} | "
            f"{'' if newton is None else f'{newton:.0f}'} | {'' if rhs is None else f'{rhs:.0f}'} | "
            f"{'' if error is None else f'{error:.2e}'} |")
    with open(path_out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
