#!/usr/bin/env python3
"""Turns Google Benchmark's JSON (results/bench.json) into Markdown tables of medians.

Usage: bench_table.py BENCH_JSON OUT_MD

The BVP cases of bench/bench_geodesic.cc are named <scene>/<metric>/<discretisation>/<strategy>;
they are grouped by scene and metric. With repetitions the median aggregates are used; a run
without repetitions (a smoke pass) uses its single measurements.
"""
import json
import sys

SCENES = {
    "paper": "paper_mobile_3r, the paper case (d = h = 0, P1 → P2, elbow up)",
    "drive": "differential_drive (r = b = 1), wheel angles (1.0, 0.6) → (2.2, 1.1)",
    "long": "paper_mobile_3r, the long motion of long_motion_3r.json (8.5 times the paper's line)",
}
TO_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
TIME_TARGET_SHOOTING_US = 50.0
TIME_TARGET_COLLOCATION_US = 20e3
BOUNDARY_TOL = 1e-10


def sig3(x):
    """x to 3 significant digits, without an exponent for the magnitudes of a time."""
    text = f"{x:#.3g}"
    if "e" in text:
        return f"{x:.0f}"
    return text.rstrip(".")


def time_text(us):
    if us < 1.0:
        return f"{sig3(us * 1e3)} ns"
    if us < 1e3:
        return f"{sig3(us)} µs"
    if us < 1e6:
        return f"{sig3(us / 1e3)} ms"
    return f"{sig3(us / 1e6)} s"


def count_text(x):
    return "" if x is None else f"{x:.0f}"


def error_text(x):
    if x is None:
        return ""
    if x != x:  # NaN: no comparison was possible
        return "n/a"
    return "0" if x == 0 else f"{x:.1e}"


def select(doc):
    """The rows to tabulate: medians when there are repetitions, else the single runs."""
    benchmarks = doc["benchmarks"]
    medians = [b for b in benchmarks if b.get("aggregate_name") == "median"]
    if medians:
        rows = medians
    else:
        rows = [b for b in benchmarks if b.get("run_type", "iteration") == "iteration"]
    # Failed cases have no aggregates: keep their error rows so that the table shows them.
    named = {b["run_name"] for b in rows}
    for b in benchmarks:
        if b.get("error_occurred") and b["run_name"] not in named:
            rows.append(b)
            named.add(b["run_name"])
    for b in rows:
        b["cpu_us"] = b["cpu_time"] * TO_US[b.get("time_unit", "ns")]
    return rows


def split(name):
    """(scene, metric, discretisation, strategy), or None for a right-hand-side benchmark."""
    parts = name.split("/")
    return tuple(parts) if len(parts) == 4 and parts[0] in SCENES else None


def targets(rows):
    """The paragraph comparing the paper case with the time targets."""
    ok = [r for r in rows if not r.get("error_occurred")]
    paper_arc = [r for r in ok if split(r["run_name"]) and split(r["run_name"])[:2] ==
                 ("paper", "arc_length")]
    lines = []
    shots = [r for r in paper_arc if split(r["run_name"])[3].startswith("shooting") and
             r.get("boundary_error", float("inf")) <= BOUNDARY_TOL]
    if shots:
        best = min(shots, key=lambda r: r["cpu_us"])
        verdict = "meets" if best["cpu_us"] <= TIME_TARGET_SHOOTING_US else "misses"
        text = (f"**Shooting, {TIME_TARGET_SHOOTING_US:.0f} µs target** (paper case, arc length, "
                f"boundary error ≤ {BOUNDARY_TOL:g}): the fastest is `{best['run_name']}` at "
                f"{time_text(best['cpu_us'])}, which {verdict} the target; its trajectory is "
                f"{error_text(best.get('reference_error'))} from the closed form.")
        accurate = [r for r in shots if r.get("reference_error", float("inf")) <= BOUNDARY_TOL]
        if accurate:
            good = min(accurate, key=lambda r: r["cpu_us"])
            if good is not best:
                text += (f" The fastest whose closed-form error is also ≤ {BOUNDARY_TOL:g} is "
                         f"`{good['run_name']}` at {time_text(good['cpu_us'])} "
                         f"({good['cpu_us'] / TIME_TARGET_SHOOTING_US:.1f} times the target; "
                         f"error {error_text(good.get('reference_error'))}).")
        lines.append(text)
    colloc = [r for r in ok if split(r["run_name"]) and split(r["run_name"])[0] == "paper" and
              split(r["run_name"])[3] == "collocation" and "-50" in split(r["run_name"])[2]]
    if colloc:
        under = [r for r in colloc if r["cpu_us"] <= TIME_TARGET_COLLOCATION_US]
        cases = ", ".join(f"`{'/'.join(split(r['run_name'])[1:3])}` {time_text(r['cpu_us'])}"
                          for r in colloc)
        lines.append(f"**Collocation, 50 nodes, {TIME_TARGET_COLLOCATION_US / 1e3:.0f} ms "
                     f"target** (paper case): {len(under)} of {len(colloc)} cases within the "
                     f"target ({cases}).")
    return lines


def main(path_in, path_out):
    with open(path_in) as f:
        doc = json.load(f)
    ctx = doc["context"]
    rows = select(doc)
    repetitions = max((r.get("repetitions", 1) for r in rows), default=1)
    statistic = "median over %d repetitions" % repetitions if repetitions > 1 else \
        "single measurement (no repetitions: noisy)"
    build = ctx.get("library_build_type", "?")
    lines = [
        "# Benchmark medians",
        "",
        f"Written by `scripts/bench.sh` from `{path_in}`. Machine: {ctx.get('host_name', '?')}, "
        f"{ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz, load average "
        f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', [])) or '?'}; date "
        f"{ctx.get('date', '?')}. Workbench built in Release (the Google Benchmark library "
        f"itself reports a {build} build). CPU time per solve, {statistic}.",
        "",
        "Each BVP case is a config of `bench/bench_geodesic.cc` "
        "(`<scene>/<metric>/<discretisation>/<strategy>`), built before timing; the timed solve "
        "takes no samples. Counters are per solve: solver iterations (Newton, or Ipopt for "
        "collocation), RHS evaluations (geodesic right-hand sides; metric evaluations for "
        "collocation), integrator steps (summed over segments and shots), the boundary error "
        "max |q(1) − q_goal| reached (tol 1e-10). The accuracy column is measured once, on the "
        "same run with its tol tightened (shooting 1e-13, collocation 1e-12, so that what remains "
        "is the discretisation's own error) and sampled at 201 times: for metrics with straight-line geodesics the largest joint error "
        "against the closed form IK(p0 + t (p1 − p0)) (*closed form*), otherwise the largest "
        "joint difference from a tight reference of the same metric, RK4 shooting at 1600 "
        "steps and tol 1e-13 (*agreement*).",
        "",
    ]
    paragraph = targets(rows)
    if paragraph:
        lines += ["\n\n".join(paragraph), ""]

    micro = [r for r in rows if split(r["run_name"]) is None]
    if micro:
        lines += ["## Right-hand sides (paper case, arc length)", "",
                  "| benchmark | CPU time |", "|---|---|"]
        lines += [f"| `{r['run_name']}` | {time_text(r['cpu_us'])} |" for r in micro]
        lines.append("")

    groups = {}
    for r in rows:
        key = split(r["run_name"])
        if key:
            groups.setdefault(key[:2], []).append(r)
    for (scene, metric), group in groups.items():
        closed = any("reference_error" in r for r in group)
        kind = "error vs closed form" if closed else "agreement with tight reference"
        lines += [f"## {metric} on {SCENES[scene]}", "",
                  f"| case | CPU time | solver iterations | RHS evaluations | integrator steps "
                  f"| boundary error | {kind} |",
                  "|---|---|---|---|---|---|---|"]
        for r in group:
            case = "/".join(split(r["run_name"])[2:])
            if r.get("error_occurred"):
                lines.append(f"| `{case}` | failed: {r.get('error_message', '?')} | | | | | |")
                continue
            accuracy = r.get("reference_error", r.get("agreement"))
            lines.append(
                f"| `{case}` | {time_text(r['cpu_us'])} | {count_text(r.get('solver_iterations'))} "
                f"| {count_text(r.get('rhs_evaluations'))} "
                f"| {count_text(r.get('integrator_steps'))} "
                f"| {error_text(r.get('boundary_error'))} | {error_text(accuracy)} |")
        lines.append("")
    with open(path_out, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
