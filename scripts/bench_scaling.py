#!/usr/bin/python3
"""Log-log plot of the multibody right-hand sides on the generated chain against n.

Usage: /usr/bin/python3 scripts/bench_scaling.py BENCH_JSON OUT_PNG

Reads the chain_scaling/<kernel>/<n> benchmarks of bench/bench_multibody.cc (medians when the
run has repetitions) and draws CPU time against n for each kernel, with the least-squares power
law fitted over n = 10..100 (scripts/bench_table.py's fit, whose exponents BENCHMARKS.md lists)
and the O(n), O(n²) and O(n³) guides. Needs Debian's matplotlib (python3-matplotlib).
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_table  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path_in, path_out):
    with open(path_in) as f:
        doc = json.load(f)
    rows = bench_table.select(doc)
    series = bench_table.chain_series(rows)
    if not series:
        sys.exit(f"{path_in}: no chain_scaling benchmarks")
    exps = bench_table.fitted_exponents(series)
    lo, hi = bench_table.FIT_RANGE
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    for kernel in bench_table.KERNELS:
        if kernel not in series:
            continue
        ns = [n for n, _ in series[kernel]]
        ts = [t for _, t in series[kernel]]
        p = exps.get(kernel)
        label = f"{kernel} (p = {p:.2f})" if p is not None else kernel
        (line,) = ax.loglog(ns, ts, "o-", label=label)
        fit_pts = [(n, t) for n, t in series[kernel] if lo <= n <= hi]
        if p is not None and fit_pts:
            # The fitted line through the geometric mean of the fitted points.
            mx = sum(math.log(n) for n, _ in fit_pts) / len(fit_pts)
            my = sum(math.log(t) for _, t in fit_pts) / len(fit_pts)
            xs = [lo, hi]
            ax.loglog(xs, [math.exp(my + p * (math.log(x) - mx)) for x in xs], "--",
                      color=line.get_color(), linewidth=1, alpha=0.7)
    # Guides: O(n) through the spray's first point, O(n²) and O(n³) through the partials'.
    for kernel, order, text in (("spray", 1, "O(n)"), ("partials", 2, "O(n²)"),
                                ("partials", 3, "O(n³)")):
        if kernel in series:
            n0, t0 = series[kernel][0]
            n1 = series[kernel][-1][0]
            ys = [t0 * 0.5, t0 * 0.5 * (n1 / n0) ** order]
            ax.loglog([n0, n1], ys, ":", color="gray", linewidth=1)
            ax.annotate(text, (n1 * 1.05, ys[1]), color="gray", fontsize=9, ha="left",
                        va="center")
    all_n = [n for pts in series.values() for n, _ in pts]
    ax.set_xlim(min(all_n) / 1.2, max(all_n) * 1.6)
    ax.set_xlabel("n (joints of the generated chain)")
    ax.set_ylabel("CPU time per evaluation (µs)")
    ax.set_title("Kinetic-energy right-hand sides on chain(n); dashed: fit over "
                 f"n = {lo}..{hi}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path_out)), exist_ok=True)
    fig.savefig(path_out, dpi=120)
    print(f"wrote {path_out}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
