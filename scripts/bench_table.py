#!/usr/bin/env python3
"""Turns Google Benchmark's JSON (results/bench.json) into Markdown tables of medians.

Usage: bench_table.py BENCH_JSON OUT_MD

The BVP cases of bench/bench_geodesic.cc are named <scene>/<metric>/<discretisation>/<strategy>;
they are grouped by scene and metric. The benchmarks of bench/bench_multibody.cc have sections of
their own: mb_rhs/<robot>/<metric>/<kernel> (right-hand sides of the multibody metrics),
chain_scaling/<kernel>/<n> (with the exponent p of time ∝ n^p fitted by least squares on log-log
over n = 10..100), mb_setup/... and mb_bvp/<robot>/<metric>/<discretisation>/<strategy> (the
Panda's kinetic-energy BVP against its 1 ms target, and the paper case on paper_arm against the
closed form). With repetitions the median aggregates are used; a run without repetitions (a smoke
pass) uses its single measurements.

Google Benchmark writes NaN (not JSON) for the coefficient of variation of a counter that is zero
in every repetition, and the benchmarks report NaN for a comparison that could not be made: when
BENCH_JSON holds such values it is rewritten in place with null instead, so that it stays valid
JSON.
"""
import json
import math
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
# bench/bench_multibody.cc's targets (the multibody issue).
SPRAY_TARGET_US = 1.0  # kinetic-energy spray on the Panda (n = 7)
TANGENT_TARGET_US = 10.0  # its tangent map
PANDA_BVP_TARGET_US = 1e3  # the Panda's kinetic-energy BVP by shooting, boundary error 1e-10
# Fitted exponents of time ∝ n^p on the chain, over FIT_RANGE, against their targets.
FIT_RANGE = (10, 100)
EXPONENT_TARGETS = {"spray": (1.2, "O(n)"), "partials": (2.2, "O(n²)"),
                    "tangent-n": (2.2, "O(n²)"), "tangent-2n": (2.2, "O(n²)")}
KERNELS = ["spray", "tensor", "partials", "tangent-n", "tangent-2n"]
KERNEL_TEXT = {
    "spray": "spray a(q, v) (ABA, τ = 0)",
    "tensor": "G(q) (CRBA)",
    "partials": "[∂a/∂q ∂a/∂v] alone (ABA derivatives, no direction)",
    "tangent-n": "tangent map along n directions (dq = 0, dv = I: single shooting)",
    "tangent-2n": "tangent map along 2n directions (dq = [I 0], dv = [0 I]: variational "
                  "equations)",
}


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


def sanitize(x):
    """x with every non-finite float replaced by None (JSON null)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: sanitize(v) for k, v in x.items()}
    if isinstance(x, list):
        return [sanitize(v) for v in x]
    return x


def has_non_finite(x):
    if isinstance(x, float):
        return not math.isfinite(x)
    if isinstance(x, dict):
        return any(has_non_finite(v) for v in x.values())
    if isinstance(x, list):
        return any(has_non_finite(v) for v in x)
    return False


def fit_exponent(points):
    """Least-squares slope p of log t = p log n + c over points [(n, t)], or None."""
    pts = [(math.log(n), math.log(t)) for n, t in points if n > 0 and t and t > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0:
        return None
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def chain_series(rows):
    """{kernel: [(n, cpu_us)]} of the chain_scaling benchmarks that ran without error."""
    series = {}
    for r in rows:
        parts = r["run_name"].split("/")
        if len(parts) == 3 and parts[0] == "chain_scaling" and not r.get("error_occurred"):
            series.setdefault(parts[1], []).append((int(parts[2]), r["cpu_us"]))
    for points in series.values():
        points.sort()
    return series


def fitted_exponents(series):
    """{kernel: p} over FIT_RANGE."""
    lo, hi = FIT_RANGE
    return {k: fit_exponent([(n, t) for n, t in pts if lo <= n <= hi])
            for k, pts in series.items()}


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
    # Registration order (scripts/bench.sh interleaves the repetitions at random, and the JSON
    # lists them in the order they ran).
    rows.sort(key=lambda b: (b.get("family_index", 0), b.get("per_family_instance_index", 0)))
    return rows


def split(name):
    """(scene, metric, discretisation, strategy) of a bench_geodesic.cc BVP case, else None."""
    parts = name.split("/")
    return tuple(parts) if len(parts) == 4 and parts[0] in SCENES else None


def by_name(rows):
    return {r["run_name"]: r for r in rows}


def drift_text(x):
    return "" if x is None else ("0" if x == 0 else f"{x:.2e}")


def percent(x):
    return "" if x is None else f"{100 * x:.0f} %"


def mb_rhs_section(rows):
    """The multibody right-hand sides: one row per robot and metric, one column per kernel."""
    named = by_name(rows)
    keys = []
    for r in rows:
        parts = r["run_name"].split("/")
        if len(parts) == 4 and parts[0] == "mb_rhs" and tuple(parts[1:3]) not in keys:
            keys.append(tuple(parts[1:3]))
    if not keys:
        return []

    def cell(robot, metric, kernel):
        r = named.get(f"mb_rhs/{robot}/{metric}/{kernel}")
        if r is None:
            return ""
        if r.get("error_occurred"):
            return "failed"
        return time_text(r["cpu_us"])

    measured = [r for r in rows if r["run_name"].startswith(("mb_rhs/", "chain_scaling/"))
                and not r.get("error_occurred") and r.get("heap_allocations") is not None]
    allocating = [r for r in measured if r["heap_allocations"] >= 0.5]
    lines = ["## Multibody right-hand sides (Pinocchio)", "",
             "CPU time of one evaluation through the metrics' data-taking methods "
             "(`bench/bench_multibody.cc`, `mb_rhs/<robot>/<metric>/<kernel>`) at q = start, "
             "q̇ = goal − start of each robot's scene (the Panda's that of the BVP below). Arc "
             "length and pose on the 7-joint Panda carry regularization 1e-3. Columns: "
             + "; ".join(f"*{k}*: {KERNEL_TEXT[k]}" for k in KERNELS) + ".", ""]
    if measured:
        text = ("Heap allocations per evaluation (malloc and its kin counted over the timed loops "
                "of the right-hand sides and of the chain scaling): ")
        if not allocating:
            text += f"none, in all {len(measured)} benchmarks."
        else:
            text += (f"none in {len(measured) - len(allocating)} of {len(measured)} benchmarks; "
                     + ", ".join(f"`{r['run_name']}` {r['heap_allocations']:.0f}"
                                 for r in allocating)
                     + " (inside Pinocchio's computeABADerivatives: at large n Eigen's "
                       "products −M⁻¹ ∂τ/∂q and −M⁻¹ ∂τ/∂v take their GEMM blocking workspace "
                       "from the heap).")
        lines += [text, ""]
    lines += ["| robot | metric | n | " + " | ".join(KERNELS) + " |",
              "|---|---|---|" + "---|" * len(KERNELS)]
    for robot, metric in keys:
        n = next((named[f"mb_rhs/{robot}/{metric}/{k}"].get("n") for k in KERNELS
                  if f"mb_rhs/{robot}/{metric}/{k}" in named), None)
        lines.append(f"| {robot} | {metric} | {count_text(n)} | "
                     + " | ".join(cell(robot, metric, k) for k in KERNELS) + " |")
    lines.append("")

    spray = named.get("mb_rhs/panda/kinetic_energy/spray")
    targets = []
    if spray and not spray.get("error_occurred"):
        t = spray["cpu_us"]
        targets.append(f"kinetic-energy spray on the Panda {time_text(t)} against ≤ "
                       f"{time_text(SPRAY_TARGET_US)}: "
                       f"{'meets' if t <= SPRAY_TARGET_US else 'misses'} "
                       f"({t / SPRAY_TARGET_US:.2f} times the target)")
    for kernel in ("partials", "tangent-n", "tangent-2n"):
        r = named.get(f"mb_rhs/panda/kinetic_energy/{kernel}")
        if r and not r.get("error_occurred"):
            t = r["cpu_us"]
            targets.append(f"its tangent map, {kernel}, {time_text(t)} against ≤ "
                           f"{time_text(TANGENT_TARGET_US)}: "
                           f"{'meets' if t <= TANGENT_TARGET_US else 'misses'}")
    if targets:
        lines += ["**Targets** (Panda, n = 7): " + "; ".join(targets) + ".", ""]
    setup = named.get("mb_setup/panda/kinetic_energy/shooting-system")
    if setup and not setup.get("error_occurred"):
        lines += [f"Per-solve set-up of shooting on the Panda (`ShootingSystem`: three metric "
                  f"workspaces with their `pinocchio::Data`, G(q_start), the Newton workspace): "
                  f"{time_text(setup['cpu_us'])}, "
                  f"{count_text(setup.get('heap_allocations'))} heap allocations.", ""]
    return lines


def chain_section(rows):
    series = chain_series(rows)
    if not series:
        return []
    exps = fitted_exponents(series)
    ns = sorted({n for pts in series.values() for n, _ in pts})
    kernels = [k for k in KERNELS if k in series]
    lo, hi = FIT_RANGE
    lines = ["## Scaling on the generated chain (kinetic energy)", "",
             f"`chain_scaling/<kernel>/<n>`: the kernels of the table above on `chain` (n unit-"
             f"length, unit-mass spatial links with alternating axes) at q_i = 0.5 sin(0.9 i + "
             f"0.4), q̇_i = 0.6 cos(1.7 i + 0.2). Exponent p of time ∝ n^p fitted by least "
             f"squares on log-log over n = {lo}..{hi}; the local slope between the two largest n "
             f"shows where the asymptotic order takes over. Figure: "
             f"`results/figures/bench/chain_scaling_rhs.png` (`scripts/bench_scaling.py`).", "",
             "| n | " + " | ".join(kernels) + " |", "|---|" + "---|" * len(kernels)]
    table = {k: dict(pts) for k, pts in series.items()}
    for n in ns:
        lines.append(f"| {n} | " + " | ".join(
            time_text(table[k][n]) if n in table[k] else "" for k in kernels) + " |")
    lines += ["", f"| kernel | fitted p, n = {lo}..{hi} | local slope, largest n | target | "
              f"verdict |", "|---|---|---|---|---|"]
    for k in kernels:
        p = exps.get(k)
        pts = series[k]
        tail = None
        if len(pts) >= 2 and pts[-1][0] > hi:
            (n0, t0), (n1, t1) = pts[-2], pts[-1]
            tail = f"{math.log(t1 / t0) / math.log(n1 / n0):.2f} (n = {n0}..{n1})"
        target = EXPONENT_TARGETS.get(k)
        verdict = ""
        if target and p is not None:
            verdict = "meets" if p <= target[0] else "misses"
        lines.append(f"| {k} | {'' if p is None else f'{p:.2f}'} | {tail or ''} | "
                     f"{f'{target[1]}: p ≤ {target[0]}' if target else ''} | {verdict} |")
    lines.append("")
    steep = [k for k in ("partials", "tangent-n", "tangent-2n") if k in series
             and len(series[k]) >= 2 and series[k][-1][0] > hi
             and math.log(series[k][-1][1] / series[k][-2][1])
             / math.log(series[k][-1][0] / series[k][-2][0]) > 2.5]
    if steep:
        lines += ["Beyond n = 100 the local slope of " + ", ".join(f"`{k}`" for k in steep)
                  + " approaches 3: the O(n²) recursions of Pinocchio's computeABADerivatives "
                  "end with two dense n × n products, ∂a/∂q = −M⁻¹ ∂τ/∂q and ∂a/∂v = −M⁻¹ "
                  "∂τ/∂v (2n³ flops each), and the tangent along m directions adds 4n²m (m = n "
                  "or 2n), so the O(n²) fit over n ≤ 100 describes the recursions, not the "
                  "asymptote.", ""]
    return lines


def mb_bvp_rows(rows, robot):
    out = []
    for r in rows:
        parts = r["run_name"].split("/")
        if len(parts) == 5 and parts[0] == "mb_bvp" and parts[1] == robot:
            out.append(r)
    return out


def accounting(r, named):
    """Seconds of the solve spent in metric calls (counts × the mb_rhs medians) and set-up, as
    fractions of its CPU time: (tangents, sprays, set-up), or None."""
    parts = r["run_name"].split("/")
    base = f"mb_rhs/{parts[1]}/{parts[2]}/"
    costs = {k: named.get(base + k) for k in ("spray", "tangent-n", "tangent-2n", "tensor")}
    if any(v is None or v.get("error_occurred") for v in costs.values()) or not r["cpu_us"]:
        return None
    tangents = ((r.get("tangent_n_calls") or 0) * costs["tangent-n"]["cpu_us"]
                + (r.get("tangent_2n_calls") or 0) * costs["tangent-2n"]["cpu_us"])
    sprays = ((r.get("spray_calls") or 0) * costs["spray"]["cpu_us"]
              + (r.get("tensor_calls") or 0) * costs["tensor"]["cpu_us"])
    setup = named.get(f"mb_setup/{parts[1]}/{parts[2]}/shooting-system")
    setup_us = setup["cpu_us"] if setup and not setup.get("error_occurred") else 0.0
    return tangents / r["cpu_us"], sprays / r["cpu_us"], setup_us / r["cpu_us"]


def panda_bvp_section(rows):
    cases = mb_bvp_rows(rows, "panda")
    if not cases:
        return []
    named = by_name(rows)
    lines = ["## Panda, kinetic energy: shooting BVP (target 1 ms)", "",
             "`mb_bvp/panda/kinetic_energy/<discretisation>/shooting`: single shooting with the "
             "variational Jacobian, tol 1e-10 on the boundary error, from q = (0, −0.5, 0, −2, 0, "
             "1.6, 0.8) to (0.8, 0.2, −0.3, −1.5, 0.4, 2.0, 0.2) (within the Panda's limits); "
             "CVODE is Adams with atol = rtol/100. *Status* is the solver's: `inaccurate` when "
             "Newton converged but the speed q̇ᵀGq̇ drifts between t = 0 and t = 1 by more than "
             "speed_tol = 1e-6 (the integrator does not resolve the geodesic). *Agreement*: "
             "largest joint difference over 201 samples of the benchmarked run itself (tol "
             "1e-10) from the tight reference (RK4 1600 steps, tol 1e-13). *Drift*: the relative "
             "speed change at t = 1 (what the status tests) and its largest over the samples "
             "(between RK4 nodes the samples are dense output). *Calls*: metric evaluations of "
             "one solve, counted on an untimed replay: sprays / tangents along n directions "
             "(RK4 stages and CVODE's sensitivity right-hand sides) / along 2n (CVODE's "
             "Jacobians). *In tangents*: those counts times the tangent medians of the table "
             "above, as a share of the solve's CPU time.", "",
             "| case | status | CPU time | Newton iterations | RHS evaluations | calls: spray / "
             "tangent-n / tangent-2n | boundary error | agreement | drift at t = 1 | drift max "
             "| heap allocations | in tangents | in sprays |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in cases:
        case = "/".join(r["run_name"].split("/")[3:])
        if r.get("error_occurred"):
            lines.append(f"| `{case}` | failed: {r.get('error_message', '?')} |" + " |" * 11)
            continue
        acc = accounting(r, named)
        calls = " / ".join(count_text(r.get(k)) for k in
                           ("spray_calls", "tangent_n_calls", "tangent_2n_calls"))
        lines.append(
            f"| `{case}` | {r.get('label', '?')} | {time_text(r['cpu_us'])} "
            f"| {count_text(r.get('solver_iterations'))} | {count_text(r.get('rhs_evaluations'))} "
            f"| {calls} | {error_text(r.get('boundary_error'))} "
            f"| {error_text(r.get('agreement'))} | {drift_text(r.get('speed_drift'))} "
            f"| {drift_text(r.get('speed_drift_max'))} "
            f"| {count_text(r.get('heap_allocations'))} "
            f"| {percent(acc[0]) if acc else ''} | {percent(acc[1]) if acc else ''} |")
    lines.append("")
    good = [r for r in cases if not r.get("error_occurred") and r.get("label") == "converged"
            and r.get("boundary_error") is not None and r["boundary_error"] <= BOUNDARY_TOL]
    if good:
        best = min(good, key=lambda r: r["cpu_us"])
        t = best["cpu_us"]
        text = (f"**Target: Panda kinetic-energy BVP ≤ {time_text(PANDA_BVP_TARGET_US)}** "
                f"(shooting, status converged, boundary error ≤ {BOUNDARY_TOL:g}): the fastest is "
                f"`{'/'.join(best['run_name'].split('/')[3:])}` at {time_text(t)}, which "
                f"{'meets' if t <= PANDA_BVP_TARGET_US else 'misses'} the target "
                f"({t / PANDA_BVP_TARGET_US:.1f} times it; agreement with the tight reference "
                f"{error_text(best.get('agreement'))}).")
        acc = accounting(best, named)
        if acc:
            text += (f" Where its time goes, as calls × their medians above: "
                     f"{count_text(best.get('tangent_n_calls'))} tangent evaluations along n "
                     f"directions, {percent(acc[0])} of the solve; "
                     f"{count_text(best.get('spray_calls'))} sprays (and "
                     f"{count_text(best.get('tensor_calls'))} G), {percent(acc[1])}; the "
                     f"per-solve set-up, {percent(acc[2])}; together {percent(sum(acc))} of the "
                     f"measured time")
            rest = 1.0 - sum(acc)
            others = (f"RK4's vector updates, Newton's LU and the solve's "
                      f"{count_text(best.get('heap_allocations'))} heap allocations")
            if rest > 0.05:
                text += f"; the remaining {percent(rest)} is {others}."
            else:
                text += f", so that {others} are within this accounting's error."
            tangent = named.get("mb_rhs/panda/kinetic_energy/tangent-n")
            if tangent and best.get("tangent_n_calls"):
                # Everything but the tangents along n directions.
                others = t - best["tangent_n_calls"] * tangent["cpu_us"]
                need = (PANDA_BVP_TARGET_US - others) / best["tangent_n_calls"]
                if need > 0 and t > PANDA_BVP_TARGET_US:
                    text += (f" With the rest unchanged, 1 ms would need a tangent evaluation of "
                             f"{time_text(need)} (it takes {time_text(tangent['cpu_us'])}), or "
                             f"fewer of them.")
        lines += [text, ""]
    else:
        lines += [f"**Target: Panda kinetic-energy BVP ≤ {time_text(PANDA_BVP_TARGET_US)}**: no "
                  f"case converged to a boundary error ≤ {BOUNDARY_TOL:g}.", ""]
    return lines


def paper_arm_section(rows):
    closed = {"/".join(r["run_name"].split("/")[3:]): r for r in mb_bvp_rows(rows, "paper_mobile_3r")}
    generic = {"/".join(r["run_name"].split("/")[3:]): r for r in mb_bvp_rows(rows, "paper_arm")}
    cases = [c for c in closed if c in generic]
    if not cases:
        return []
    lines = ["## The paper case on Pinocchio: paper_arm against paper_mobile_3r", "",
             "`mb_bvp/{paper_mobile_3r,paper_arm}/arc_length/<discretisation>/shooting`: the "
             "paper case (P1 → P2, elbow up, d = h = 0; the joints of the closed-form scene as "
             "endpoints of both) by single shooting, tol 1e-10. paper_mobile_3r evaluates the "
             "arc-length spray with its hand-derived fixed-size 3 × 3 kernels, paper_arm with "
             "the generic multibody path (ABA and its derivatives on the metric model, a unit "
             "point mass at the tip); both follow the same iterates. Error: largest joint "
             "difference over 201 samples from the closed form IK(p0 + t (p1 − p0)).", "",
             "| case | closed form | Pinocchio | ratio | iterations | RHS evaluations | error, "
             "closed form | error, Pinocchio | heap allocations per solve (closed / Pinocchio) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        a, b = closed[c], generic[c]
        if a.get("error_occurred") or b.get("error_occurred"):
            lines.append(f"| `{c}` | {'failed' if a.get('error_occurred') else time_text(a['cpu_us'])} "
                         f"| {'failed' if b.get('error_occurred') else time_text(b['cpu_us'])} |"
                         + " |" * 7)
            continue
        lines.append(
            f"| `{c}` | {time_text(a['cpu_us'])} | {time_text(b['cpu_us'])} "
            f"| {b['cpu_us'] / a['cpu_us']:.1f} | {count_text(b.get('solver_iterations'))} "
            f"| {count_text(b.get('rhs_evaluations'))} | {error_text(a.get('reference_error'))} "
            f"| {error_text(b.get('reference_error'))} "
            f"| {count_text(a.get('heap_allocations'))} / {count_text(b.get('heap_allocations'))} |")
    lines.append("")
    return lines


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


MOBILE_SHOOTING_TARGET_US = 5000.0
MOBILE_COLLOCATION_TARGET_US = 50000.0


def mobile_section(rows):
    """The whole body of mobile_3r_whole_body.json (bench/bench_multibody.cc, issue 8)."""
    named = by_name(rows)
    flows = [r for r in rows if r["run_name"].startswith("mb_flow/")]
    cases = mb_bvp_rows(rows, "paper_mobile_manipulator")
    if not flows and not cases:
        return []
    lines = ["## The whole body: paper_mobile_manipulator, kinetic energy, no slip", "",
             "`mb_flow/.../<flow>/<load>`: one right-hand side of the shooting flow at the "
             "shipped case's start — `no_slip` the normal extremals in (q, u, μ) "
             "(solvers/no_slip_flow.h: two ABA passes and, with sensitivities or the Jacobian, "
             "one pass of ABA's derivatives), `geodesic` the sliding base's geodesic; `rhs` "
             "alone, `rhs-n` with the n sensitivities of single shooting, `jacobian` the exact "
             "2n × 2n Jacobian.", "",
             "| flow | CPU time | heap allocations |", "|---|---|---|"]
    for r in flows:
        lines.append(f"| `{'/'.join(r['run_name'].split('/')[3:])}` | {time_text(r['cpu_us'])} "
                     f"| {count_text(r.get('heap_allocations'))} |")
    lines += ["", "`mb_bvp/paper_mobile_manipulator/kinetic_energy/<constraint>-<discretisation>/"
              "<strategy>`: the shipped case (experiments/configs/mobile_3r_whole_body.json), "
              "tol 1e-10; *agreement* with RK4-1600 shooting under the same constraint; "
              "*calls*: forced accelerations / forced tangents / G⁻¹ solves / energy gradients "
              "per solve (the metric calls of the no-slip flow and of its collocation).", "",
              "| case | status | CPU time | iterations | calls | boundary error | agreement "
              "| drift at t = 1 | heap allocations |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in cases:
        case = "/".join(r["run_name"].split("/")[3:])
        if r.get("error_occurred"):
            lines.append(f"| `{case}` | failed: {r.get('error_message', '?')} |" + " |" * 7)
            continue
        calls = " / ".join(count_text(r.get(k)) for k in
                           ("forced_calls", "forced_tangent_calls", "solve_calls",
                            "energy_gradient_calls"))
        lines.append(f"| `{case}` | {r.get('label', '?')} | {time_text(r['cpu_us'])} "
                     f"| {count_text(r.get('solver_iterations'))} | {calls} "
                     f"| {error_text(r.get('boundary_error'))} | {error_text(r.get('agreement'))} "
                     f"| {drift_text(r.get('speed_drift'))} "
                     f"| {count_text(r.get('heap_allocations'))} |")
    lines.append("")
    for strategy, target in (("shooting", MOBILE_SHOOTING_TARGET_US),
                             ("collocation", MOBILE_COLLOCATION_TARGET_US)):
        good = [r for r in cases if not r.get("error_occurred") and r.get("label") == "converged"
                and r["run_name"].endswith("/" + strategy) and "/no_slip-" in r["run_name"]]
        if strategy == "collocation":
            good = [r for r in good if "hs-100" in r["run_name"]]
        if not good:
            continue
        best = min(good, key=lambda r: r["cpu_us"])
        t = best["cpu_us"]
        lines += [f"**Target: the no-slip geodesic by {strategy} ≤ {time_text(target)}**"
                  f"{' (100 nodes)' if strategy == 'collocation' else ''}: the fastest converged "
                  f"is `{'/'.join(best['run_name'].split('/')[3:])}` at {time_text(t)}, which "
                  f"{'meets' if t <= target else 'misses'} it ({t / target:.1f} times the "
                  f"target; agreement {error_text(best.get('agreement'))}).", ""]
    return lines


def main(path_in, path_out):
    with open(path_in) as f:
        doc = json.load(f)  # Python's reader accepts NaN and Infinity
    if has_non_finite(doc):
        doc = sanitize(doc)
        with open(path_in, "w") as f:
            json.dump(doc, f, indent=2, allow_nan=False)
            f.write("\n")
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

    micro = [r for r in rows if r["run_name"].startswith("BM_")]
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

    lines += mb_rhs_section(rows)
    lines += chain_section(rows)
    lines += panda_bvp_section(rows)
    lines += paper_arm_section(rows)
    lines += mobile_section(rows)
    with open(path_out, "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
