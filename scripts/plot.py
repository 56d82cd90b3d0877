#!/usr/bin/python3
"""Turns geodesic workbench result files into PNG figures like the paper's.

Usage: /usr/bin/python3 scripts/plot.py RESULT.json [RESULT.json ...] [--out DIR]

Per result file (figures are named after the result's top-level "name"):
  robot model "differential_drive"   <name>_wheels.png         Figure 3: θr, θl and derivatives
                                      <name>_wheels_compare.png  the same, all runs overlaid
                                      <name>_platform_path.png   platform (X, Y) path, all runs
  any other robot model              <name>_joints.png          Figure 5: θ1..θn and derivatives
                                      <name>_joints_compare.png  the same, all runs overlaid
                                      <name>_ee_path.png         Figure 4: end-effector path (3D)
  any run with "sweep_of"            <name>_frontier.png        reference_error vs runtime_s
The *_compare figures are written only when two or more runs carry a trajectory (at most 8 are
overlaid). The default run (the single-run figures, drawn solid in the overlays) is the first
converged run with a trajectory, preferring runs outside any sweep.

Exit status: 0 on success, 2 when a file cannot be read or is not a result file.
Needs Debian's matplotlib (python3-matplotlib, which brings python3-numpy).
"""
import argparse
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 150
# PNG metadata without the matplotlib version string, so output depends on the input only.
PNG_METADATA = {"Software": None}
MAX_OVERLAY = 8  # runs drawn in one overlay figure
DERIVATIVES = [("q", "", ""), ("qd", "velocity", "/s"), ("qdd", "acceleration", "/s²"),
               ("qddd", "jerk", "/s³")]


class NotAResult(Exception):
    pass


def note(msg):
    print(f"plot.py: {msg}", file=sys.stderr)


# ---------------------------------------------------------------- reading


def load_result(path):
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        raise NotAResult(f"{path}: cannot read: {e.strerror}")
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise NotAResult(f"{path}: not JSON: {e}")
    if not isinstance(doc, dict):
        raise NotAResult(f"{path}: not a result file (top level is not an object)")
    for key, kind in (("name", str), ("runs", list), ("config", dict)):
        if not isinstance(doc.get(key), kind):
            raise NotAResult(f"{path}: not a result file (missing or bad field '{key}')")
    robot = doc["config"].get("robot")
    if not isinstance(robot, dict) or not isinstance(robot.get("model"), str):
        raise NotAResult(f"{path}: not a result file (missing 'config.robot.model')")
    for i, run in enumerate(doc["runs"]):
        if not isinstance(run, dict) or not isinstance(run.get("label"), str):
            raise NotAResult(f"{path}: not a result file (runs[{i}] has no 'label')")
    return doc


def as_array(rows, columns=None):
    """Rows of samples as a float array (n, k); null entries become NaN."""
    a = np.array([[np.nan if x is None else x for x in (r if isinstance(r, list) else [r])]
                  for r in rows], dtype=float)
    if a.ndim != 2 or (columns is not None and a.shape[1] != columns):
        raise ValueError("ragged or mis-sized rows")
    return a


def trajectory(run, path):
    """The run's trajectory as arrays {t: (n,), q, qd, qdd, qddd, task: (n, k)}, or None."""
    tr = run.get("trajectory")
    if tr is None:
        return None
    try:
        t = as_array(tr["t"], 1)[:, 0]
        out = {"t": t}
        for key in ("q", "qd", "qdd", "qddd", "task"):
            if tr.get(key) is None:
                continue
            a = as_array(tr[key])
            if a.shape[0] != t.size:
                raise ValueError(f"'{key}' has {a.shape[0]} rows, 't' has {t.size}")
            out[key] = a
        if "q" not in out:
            raise ValueError("no 'q'")
    except (KeyError, TypeError, ValueError) as e:
        note(f"{path}: run '{run['label']}' has a malformed trajectory ({e}); skipped")
        return None
    return out


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def run_legend(run):
    status = run.get("status", "?")
    return run["label"] if status == "converged" else f"{run['label']} ({status})"


def select_overlay(items):
    """At most MAX_OVERLAY (run, trajectory) pairs: the runs outside any sweep first, then per
    sweep group the run with the smallest reference_error."""
    if len(items) <= MAX_OVERLAY:
        return items
    plain = [it for it in items if it[0].get("sweep_of") is None]
    best = {}
    for it in items:
        group = it[0].get("sweep_of")
        if group is None:
            continue
        err = ((it[0].get("measures") or {}).get("reference_error"))
        err = math.inf if err is None else err
        if group not in best or err < best[group][0]:
            best[group] = (err, it)
    chosen = (plain + [v[1] for v in best.values()])[:MAX_OVERLAY]
    note(f"{len(items)} runs with trajectories; the overlays show {len(chosen)} of them")
    return chosen


def title(doc, what):
    return f"{doc['name']}: {what}  (code {doc.get('code_version', '?')})"


def save(fig, out_dir, filename, written):
    path = os.path.join(out_dir, filename)
    fig.savefig(path, dpi=DPI, metadata=PNG_METADATA)
    plt.close(fig)
    written.append(path)


def line_style(k, main):
    """The default run: solid and wide, under the others; the others: dashed styles on top, so
    that runs that coincide with it stay visible."""
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if main:
        return {"color": colors[k % len(colors)], "lw": 2.6, "alpha": 0.9, "zorder": 2}
    dashes = ["--", "-.", ":", (0, (5, 1, 1, 1, 1, 1))]
    return {"color": colors[k % len(colors)], "lw": 1.4, "ls": dashes[k % len(dashes)],
            "zorder": 3}


# ---------------------------------------------------------------- joint-space figures


def joint_names(model, n):
    if model == "differential_drive" and n == 2:
        return ["θr", "θl"]
    return [f"θ{i + 1}" for i in range(n)]


def joint_unit(model):
    return "rad" if model in ("differential_drive", "paper_mobile_3r") else "rad or m"


def panel_ylabel(symbol, deriv, unit, suffix):
    if unit == "rad or m":
        units = f"rad{suffix} or m{suffix}"
    else:
        units = f"{unit}{suffix}"
    return f"{symbol} {deriv} [{units}]" if deriv else f"{symbol} [{units}]"


def joints_single(doc, run, tr, names, unit, what, out_dir, filename, written):
    """Paper style: four panels (angle, velocity, acceleration, jerk), one line per joint."""
    fig, axes = plt.subplots(4, 1, figsize=(7, 9), sharex=True, constrained_layout=True)
    symbol = "angle" if unit == "rad" else "q"
    for ax, (key, deriv, suffix) in zip(axes, DERIVATIVES):
        if key in tr:
            for j, name in enumerate(names):
                ax.plot(tr["t"], tr[key][:, j], label=name, lw=1.6)
        else:
            ax.text(0.5, 0.5, f"'{key}' not recorded", transform=ax.transAxes, ha="center")
        ax.set_ylabel(panel_ylabel(symbol, deriv, unit, suffix))
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useOffset=False)
    axes[0].legend(loc="best", ncol=len(names))
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{title(doc, what)}\nrun {run_legend(run)}", fontsize=10)
    save(fig, out_dir, filename, written)


def joints_compare(doc, items, default, names, unit, what, out_dir, filename, written):
    """Rows: angle, velocity, acceleration, jerk; columns: joints; one line per run."""
    n = len(names)
    fig, axes = plt.subplots(4, n, figsize=(3.6 * n + 1.0, 9.5), sharex=True, squeeze=False)
    for r, (key, deriv, suffix) in enumerate(DERIVATIVES):
        for j, name in enumerate(names):
            ax = axes[r][j]
            for k, (run, tr) in enumerate(items):
                if key not in tr:
                    continue
                ax.plot(tr["t"], tr[key][:, j], label=run_legend(run), **line_style(k, run
                                                                                     is default))
            ax.grid(True, alpha=0.3)
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useOffset=False)
            if r == 0:
                ax.set_title(name)
            if j == 0:
                ax.set_ylabel(panel_ylabel("", deriv, unit, suffix).strip() if deriv else
                              f"angle [{unit}]" if unit == "rad" else f"q [{unit}]")
            if r == 3:
                ax.set_xlabel("t [s]")
    handles, labels = axes[0][0].get_legend_handles_labels()
    ncol = min(len(labels), 4)
    rows = -(-len(labels) // ncol)
    fig.suptitle(title(doc, what + ", all runs"), fontsize=10)
    fig.tight_layout(rect=(0, 0.01 + 0.022 * rows, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=8, frameon=False)
    save(fig, out_dir, filename, written)


# ---------------------------------------------------------------- task-space figures


def segment_distance(points, a, b):
    """Distance of each point to the segment a-b."""
    d = b - a
    dd = float(d @ d)
    s = np.zeros(len(points)) if dd == 0 else np.clip((points - a) @ d / dd, 0.0, 1.0)
    return np.linalg.norm(points - (a + s[:, None] * d), axis=1)


def reference_segment(doc, items, dim):
    """P1, P2: the config's start/goal positions when given (the paper's points), else the ends
    of the default run's path."""
    cfg = doc["config"]
    try:
        a = np.array(cfg["start"]["position"], dtype=float)
        b = np.array(cfg["goal"]["position"], dtype=float)
        if a.shape == (dim,) and b.shape == (dim,):
            return a, b
    except (KeyError, TypeError, ValueError):
        pass
    task = items[0][1]["task"][:, :dim]
    return task[0], task[-1]


def ee_path(doc, items, default, out_dir, filename, written):
    """Figure 4: the end-effector path in 3D with P1->P2 dashed, and its distance from it."""
    a, b = reference_segment(doc, items, 3)
    fig = plt.figure(figsize=(12, 5.6), constrained_layout=True)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.computed_zorder = False  # draw in call order: the dashed segment stays on top
    ax2 = fig.add_subplot(1, 2, 2)
    allpts = [a[None, :], b[None, :]]
    floor = 1e-16
    for k, (run, tr) in enumerate(items):
        p = tr["task"][:, :3]
        allpts.append(p)
        style = line_style(k, run is default)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], label=run_legend(run), **style)
        ax2.plot(tr["t"], np.maximum(segment_distance(p, a, b), floor), label=run_legend(run),
                 **style)
    ax.plot(*zip(a, b), color="k", ls=(0, (3, 3)), lw=1.0, label="straight segment P1→P2")
    ax.scatter(*a, color="k", s=25, depthshade=False)
    ax.scatter(*b, color="k", s=25, marker="s", depthshade=False)
    ax.text(*a, "  P1", fontsize=9)
    ax.text(*b, "  P2", fontsize=9)
    # Equal scale on the three axes, so a straight path looks straight.
    pts = np.vstack(allpts)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) == 0:
        pts = np.zeros((1, 3))
    mid = (pts.max(axis=0) + pts.min(axis=0)) / 2
    half = max(float((pts.max(axis=0) - pts.min(axis=0)).max()) / 2, 1e-6) * 1.1
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("end-effector path")
    ax2.set_xlabel("t [s]")
    ax2.set_yscale("log")
    ax2.set_ylabel(f"distance from segment P1→P2 [m] (floored at {floor:g})")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.set_title("deviation from the straight line")
    ax2.legend(loc="best", fontsize=8)
    fig.suptitle(title(doc, "Figure 4, end-effector position trajectory"), fontsize=10)
    save(fig, out_dir, filename, written)


def platform_path(doc, items, default, out_dir, filename, written):
    """The platform's (X, Y) path per run, with the straight segment between its ends dashed."""
    fig, ax = plt.subplots(figsize=(7, 6.5), constrained_layout=True)
    segments = []
    for run, tr in items:
        p = tr["task"][:, :2]
        ends = (p[0], p[-1])
        if all(np.isfinite(ends[0])) and all(np.isfinite(ends[1])) and not any(
                np.allclose(ends[0], s[0], atol=1e-9) and np.allclose(ends[1], s[1], atol=1e-9)
                for s in segments):
            segments.append(ends)
    for k, (run, tr) in enumerate(items):
        p = tr["task"][:, :2]
        ax.plot(p[:, 0], p[:, 1], label=run_legend(run), **line_style(k, run is default))
    for i, (a, b) in enumerate(segments):
        ax.plot(*zip(a, b), color="k", ls=(0, (3, 3)), lw=1.0, zorder=4,
                label="straight segment between the ends" if i == 0 else None)
        ax.plot(*a, "ko", ms=5, zorder=5)
        ax.plot(*b, "ks", ms=5, zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.suptitle(title(doc, "platform path in the (X, Y) plane"), fontsize=10)
    save(fig, out_dir, filename, written)


# ---------------------------------------------------------------- sweep frontier


def sweep_value(run):
    """The swept value of a run: the first entry of its `sweep` object ({"steps": 25})."""
    swept = run.get("sweep")
    if isinstance(swept, dict) and swept:
        return next(iter(swept.items()))
    return None, None


def sweep_text(run):
    swept = run.get("sweep")
    if not isinstance(swept, dict) or not swept:
        return run["label"]
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                     for k, v in swept.items())


def frontier(doc, path, out_dir, filename, written):
    groups = {}
    for run in doc["runs"]:
        m = run.get("measures") or {}
        err, cost = m.get("reference_error"), run.get("runtime_s")
        group = run.get("sweep_of")
        if group is None and err is None:
            continue
        bad = [k for k, v in (("measures.reference_error", err), ("runtime_s", cost))
               if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0]
        if bad:
            note(f"{path}: run '{run['label']}' not on the frontier: {', '.join(bad)} "
                 "missing, null or not positive")
            continue
        key = group if group is not None else run["label"]
        groups.setdefault(key, []).append((float(cost), float(err), run))
    if not groups:
        note(f"{path}: no run has both reference_error and runtime_s; no frontier figure")
        return
    fig, ax = plt.subplots(figsize=(8, 6), constrained_layout=True)
    markers = "osD^v<>ph*"
    for k, (group, pts) in enumerate(groups.items()):
        vals = [sweep_value(p[2])[1] for p in pts]
        if all(isinstance(v, (int, float)) for v in vals):
            pts = [p for _, p in sorted(zip(vals, pts), key=lambda z: z[0])]
        else:
            pts.sort(key=lambda p: p[0])
        x = [p[0] for p in pts]
        y = [p[1] for p in pts]
        ax.plot(x, y, marker=markers[k % len(markers)], ms=6, lw=1.4, label=str(group))
        for cx, cy, run in pts:
            ax.annotate(sweep_text(run), (cx, cy), textcoords="offset points", xytext=(5, 4),
                        fontsize=7, alpha=0.85)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("runtime [s]")
    ax.set_ylabel("reference error (max norm) [rad]"
                  if doc["config"]["robot"]["model"] in ("paper_mobile_3r", "differential_drive")
                  else "reference error (max norm)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best")
    fig.suptitle(title(doc, "accuracy / cost frontier"), fontsize=10)
    save(fig, out_dir, filename, written)


# ---------------------------------------------------------------- driver


def plot_result(doc, path, out_dir, written):
    model = doc["config"]["robot"]["model"]
    base = safe_name(doc["name"])
    items = [(run, tr) for run in doc["runs"] for tr in [trajectory(run, path)] if tr is not None]
    bare = [f"{r['label']} ({r.get('status', '?')})" for r in doc["runs"]
            if r.get("trajectory") is None]
    if bare:
        shown = ", ".join(bare[:6]) + (f", ... ({len(bare)} in all)" if len(bare) > 6 else "")
        note(f"{path}: runs without a trajectory, skipped in the trajectory figures: {shown}")
    if items:
        converged = [it for it in items if it[0].get("status") == "converged"]
        plain = [it for it in converged if it[0].get("sweep_of") is None]
        default_run, default_tr = (plain or converged or items)[0]
        overlay = select_overlay(items)
        if all(it[0] is not default_run for it in overlay):
            overlay = [(default_run, default_tr)] + overlay[:MAX_OVERLAY - 1]
        n = default_tr["q"].shape[1]
        if any(tr["q"].shape[1] != n for _, tr in overlay):
            note(f"{path}: runs differ in joint count; overlays use the runs with {n} joints")
            overlay = [it for it in overlay if it[1]["q"].shape[1] == n]
        names = joint_names(model, n)
        unit = joint_unit(model)
        wheels = model == "differential_drive"
        what = ("Figure 3, wheel rotation angles and derivatives" if wheels
                else "Figure 5, joint trajectories and derivatives")
        kind = "wheels" if wheels else "joints"
        joints_single(doc, default_run, default_tr, names, unit, what, out_dir,
                      f"{base}_{kind}.png", written)
        if len(overlay) > 1:
            joints_compare(doc, overlay, default_run, names, unit, what, out_dir,
                           f"{base}_{kind}_compare.png", written)
        with_task = [it for it in overlay if "task" in it[1]]
        dim = 2 if wheels else 3
        with_task = [it for it in with_task if it[1]["task"].shape[1] >= dim]
        if not with_task:
            note(f"{path}: no run has a task-space path of dimension >= {dim}; no path figure")
        elif wheels:
            platform_path(doc, with_task, default_run, out_dir, f"{base}_platform_path.png",
                          written)
        else:
            ee_path(doc, with_task, default_run, out_dir, f"{base}_ee_path.png", written)
    else:
        note(f"{path}: no run has a trajectory; no trajectory figures")
    if any(run.get("sweep_of") is not None for run in doc["runs"]):
        frontier(doc, path, out_dir, f"{base}_frontier.png", written)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", metavar="RESULT.json")
    parser.add_argument("--out", default="results/figures", help="output directory")
    args = parser.parse_args(argv)
    docs = []
    try:
        for path in args.results:
            docs.append((load_result(path), path))
    except NotAResult as e:
        note(str(e))
        return 2
    names = [d["name"] for d, _ in docs]
    for name in sorted({n for n in names if names.count(n) > 1}):
        note(f"several files are named '{name}'; their figures overwrite each other")
    os.makedirs(args.out, exist_ok=True)
    written = []
    for doc, path in docs:
        plot_result(doc, path, args.out, written)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
