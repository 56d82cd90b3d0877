#!/usr/bin/python3
"""Turns geodesic workbench result files into figures like the paper's (PNG by default).

Usage: /usr/bin/python3 scripts/plot.py RESULT.json [RESULT.json ...] [--out DIR]
                                        [--format png|pdf|svg]
       /usr/bin/python3 scripts/plot.py --config CONFIG.json [--result FILE] [--out DIR] ...

--config runs the experiment config through the geodesic Python module (docs/python.md) and
plots its result as if it had been read from a file (--result also writes that result as JSON).
The module is imported from PYTHONPATH, else from build/python of this checkout.

Per result file (figures are named after the result's top-level "name"):
  robot model "differential_drive"   <name>_wheels.png         Figure 3: θr, θl and derivatives
                                      <name>_wheels_compare.png  the same, all runs overlaid
                                      <name>_platform_path.png   platform (X, Y) path, all runs
  any other robot model              <name>_joints.png          Figure 5: the joints and their
                                                                 derivatives (layout by n below)
                                      <name>_joints_compare.png  the same, all runs
                                      <name>_ee_path.png         Figure 4: end-effector path (3D)
  any run with "sweep_of"            <name>_frontier.png        reference_error vs runtime_s
The *_compare figures are written only when two or more runs carry a trajectory (at most 8 are
overlaid). The default run (the single-run figures, drawn solid in the overlays) is the first
converged run with a trajectory, preferring runs outside any sweep.

The joint figures by the number of joints n:
  n <= 3        the paper's layout: _joints has four panels (angle, velocity, acceleration,
                jerk) with one line per joint θ1..θn; _joints_compare has a row per derivative
                and a column per joint, one line per run.
  4 <= n <= 12  small multiples: one row per joint, one column per derivative (q, velocity,
                acceleration, jerk), a shared t axis and a y scale per panel; _joints shows the
                default run, _joints_compare overlays the runs in every panel.
  n > 12        heat maps: _joints has one panel per derivative, joint index (1 at the bottom)
                against t, colour = value (q on a sequential scale over its range, the
                derivatives on a diverging scale symmetric about 0, over their full range);
                _joints_compare plots, per derivative, the max over the joints of
                |run - default run| against t on a log scale (floored at 1e-16), one line per
                other run, with the default run's own max |value| in grey for scale.
Joint names (4 <= n <= 12) come from the result's "joint_names" (or config.robot.joint_names)
when it holds n names, else q1..qn. The joints of the built-in multibody models (puma560, panda,
ur5, paper_arm, chain) are all revolute, so their unit is rad; other models say "rad or m". The
figure titles cite the paper's figure numbers for the paper's own models only.

Several results at once:
  two or more results of robot model "chain" with two or more distinct config.robot.n
                                      chain_scaling.png          runtime_s (the median of the
      run's repeats) and rhs_evaluations of each run label against n on log-log axes; the
      legend gives each label's power law c·n^b, fitted by least squares in log-log to the
      converged runs at the largest n (the upper half of the distinct n, at least 3 of them),
      where the fixed per-solve overhead no longer dominates; runs that did not converge are
      open markers and not fitted. The results should differ only in n: differences in their
      metric, samples or run settings are reported on stderr.

--format pdf or svg writes the same figures as PDF or SVG (heat maps rasterized). The output
depends on the input only (no version or date in the metadata, SVG ids from a fixed salt).
PNGs are written at DPI (110) dots per inch, and all but the heat maps are reduced to a
256-colour palette (Pillow, which matplotlib needs anyway): line plots lose nothing and take a
third of the space.
Exit status: 0 on success, 2 when a file cannot be read or is not a result file, or when the
config of --config is invalid or the module cannot be imported.
Needs Debian's matplotlib (python3-matplotlib, which brings python3-numpy).
"""
import argparse
import io
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation, MaxNLocator, NullLocator  # noqa: E402,E501

DPI = 110
# Metadata without the matplotlib version string or a date, so output depends on the input only.
METADATA = {"png": {"Software": None},
            "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
            "svg": {"Creator": None, "Date": None}}
matplotlib.rcParams["svg.hashsalt"] = "geodesic-plot"  # SVG element ids without randomness
FORMAT = "png"  # set by --format
MAX_OVERLAY = 8  # runs drawn in one overlay figure
DERIVATIVES = [("q", "", ""), ("qd", "velocity", "/s"), ("qdd", "acceleration", "/s²"),
               ("qddd", "jerk", "/s³")]
SMALL_N = 3  # up to this many joints: the paper's layouts
GRID_N = 12  # up to this many: small multiples, one row per joint; beyond: heat maps
DIFF_FLOOR = 1e-16  # floor of the log-scale differences
# Built-in models whose joints are all revolute (the paper's closed-form models included).
REVOLUTE_MODELS = ("differential_drive", "paper_mobile_3r", "puma560", "panda", "ur5",
                   "paper_arm", "chain")
PAPER_MODELS = ("differential_drive", "paper_mobile_3r")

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
    return check_result(doc, path)


def plain(value):
    """A result of the geodesic module as the JSON a result file holds: NumPy arrays as lists,
    NaN as None."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def import_geodesic():
    """The geodesic module: from PYTHONPATH, else from this checkout's build/python."""
    try:
        import geodesic
    except ImportError:
        here = os.path.dirname(os.path.abspath(__file__))
        sys.path.append(os.path.join(here, "..", "build", "python"))
        try:
            import geodesic
        except ImportError as e:
            raise NotAResult(f"--config: cannot import the geodesic module ({e}); build it "
                             "(GEO_BUILD_PYTHON) and put its folder on PYTHONPATH")
    return geodesic


def run_config(path, result_path):
    """Runs the config at `path` through the module; its result document, checked."""
    geodesic = import_geodesic()
    try:
        doc = plain(geodesic.run(path))
    except (ValueError, OSError) as e:
        raise NotAResult(f"{path}: {e}")
    if result_path:
        tmp = f"{result_path}.tmp.{os.getpid()}"
        try:
            os.makedirs(os.path.dirname(result_path) or ".", exist_ok=True)
            with open(tmp, "w", encoding="utf-8") as f:
                json.dump(doc, f, indent=1)
                f.write("\n")
            os.replace(tmp, result_path)
        except OSError as e:
            raise NotAResult(f"--result: cannot write {result_path}: {e.strerror}")
    return check_result(doc, path)


def check_result(doc, path):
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
        for key in ("q", "qd", "qdd", "qddd", "task", "wheels"):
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


def save(fig, out_dir, stem, written, palette=True):
    """Writes <stem>.<FORMAT>; with `palette`, a PNG of 256 colours (no dithering, so that lines
    and text stay crisp), which line plots fit in; heat maps, with their continuous colour
    scales, pass palette=False and stay full colour."""
    path = os.path.join(out_dir, f"{stem}.{FORMAT}")
    if FORMAT == "png" and palette:
        buffer = io.BytesIO()
        fig.savefig(buffer, dpi=DPI, format="png", metadata=METADATA["png"])
        try:
            from PIL import Image
        except ImportError:
            with open(path, "wb") as f:
                f.write(buffer.getvalue())
        else:
            image = Image.open(buffer).convert("RGB")
            image.quantize(256, method=Image.Quantize.MEDIANCUT,
                           dither=Image.Dither.NONE).save(path, "PNG", optimize=True)
    else:
        fig.savefig(path, dpi=DPI, format=FORMAT, metadata=METADATA[FORMAT])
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


def joint_names(doc, model, n):
    """θ1..θn (θr, θl) up to SMALL_N joints, as in the paper; beyond, the result's joint names
    when it has n of them, else q1..qn."""
    if model == "differential_drive" and n == 2:
        return ["θr", "θl"]
    if n <= SMALL_N:
        return [f"θ{i + 1}" for i in range(n)]
    for names in (doc.get("joint_names"), doc["config"]["robot"].get("joint_names")):
        if (isinstance(names, list) and len(names) == n
                and all(isinstance(s, str) and s for s in names)):
            return names
    return [f"q{i + 1}" for i in range(n)]


def joint_unit(model):
    return "rad" if model in REVOLUTE_MODELS else "rad or m"


def panel_ylabel(symbol, deriv, unit, suffix):
    if unit == "rad or m":
        units = f"rad{suffix} or m{suffix}"
    else:
        units = f"{unit}{suffix}"
    return f"{symbol} {deriv} [{units}]" if deriv else f"{symbol} [{units}]"


def joints_single(doc, run, tr, names, unit, what, out_dir, stem, written):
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
    save(fig, out_dir, stem, written)


def joints_compare(doc, items, default, names, unit, what, out_dir, stem, written):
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
    save(fig, out_dir, stem, written)


def value_label(deriv, unit, suffix):
    """'angle [rad]', 'velocity [rad/s]', ... (the column titles of the overlays)."""
    if not deriv:
        return f"angle [{unit}]" if unit == "rad" else f"q [{unit}]"
    return panel_ylabel("", deriv, unit, suffix).strip()


def legend_row(fig, spec, handles, labels, ncol=4):
    """The runs' legend in a row of its own under the panels."""
    ax = fig.add_subplot(spec)
    ax.axis("off")
    ax.legend(handles, labels, loc="center", ncol=min(len(labels), ncol), fontsize=8,
              frameon=False)


def small_panel(ax):
    ax.grid(True, alpha=0.3)
    ax.yaxis.set_major_locator(MaxNLocator(nbins=3))
    ax.tick_params(labelsize=7)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useOffset=False)
    ax.yaxis.get_offset_text().set_fontsize(7)


def joints_grid(doc, items, default, names, unit, what, out_dir, stem, written):
    """4 <= n <= GRID_N: small multiples, a row per joint and a column per derivative, shared t
    axis; one line per run of items (the default run alone, or the overlay)."""
    n = len(names)
    compare = len(items) > 1
    legend_lines = -(-len(items) // 4) if compare else 0
    row_h = 1.05
    legend_h = 0.2 + 0.22 * legend_lines if compare else 0.0
    fig = plt.figure(figsize=(12, 1.2 + row_h * n + legend_h), constrained_layout=True)
    ratios = [row_h] * n + ([legend_h] if compare else [])
    gs = fig.add_gridspec(len(ratios), 4, height_ratios=ratios)
    first = None
    for c, (key, deriv, suffix) in enumerate(DERIVATIVES):
        for j, name in enumerate(names):
            ax = fig.add_subplot(gs[j, c], sharex=first)
            first = first or ax
            drawn = False
            for k, (run, tr) in enumerate(items):
                if key not in tr:
                    continue
                style = (line_style(k, run is default) if compare
                         else {"color": "C0", "lw": 1.5})
                ax.plot(tr["t"], tr[key][:, j], label=run_legend(run), **style)
                drawn = True
            if not drawn:
                ax.text(0.5, 0.5, f"'{key}' not recorded", transform=ax.transAxes,
                        ha="center", va="center", fontsize=7)
            small_panel(ax)
            if j == 0:
                ax.set_title(value_label(deriv, unit, suffix), fontsize=9)
            if c == 0:
                ax.set_ylabel(name, fontsize=9)
            if j < n - 1:
                ax.tick_params(labelbottom=False)
            else:
                ax.set_xlabel("t [s]", fontsize=8)
            if c == 0 and j == 0:
                handles, labels = ax.get_legend_handles_labels()
    if compare:
        legend_row(fig, gs[n, :], handles, labels)
        fig.suptitle(title(doc, what + ", all runs"), fontsize=10)
    else:
        fig.suptitle(f"{title(doc, what)}\nrun {run_legend(items[0][0])}", fontsize=10)
    save(fig, out_dir, stem, written)


def colormap(name):
    """A copy of the colormap with missing (NaN) cells in mid grey."""
    return matplotlib.colormaps[name].with_extremes(bad="0.55")


def joints_heatmap(doc, run, tr, names, unit, what, out_dir, stem, written):
    """n > GRID_N: one heat map per derivative, joint index against t, colour = value."""
    n = len(names)
    fig, axes = plt.subplots(4, 1, figsize=(9, 10.5), sharex=True, constrained_layout=True)
    joints = np.arange(1, n + 1)
    for ax, (key, deriv, suffix) in zip(axes, DERIVATIVES):
        ax.set_ylabel("joint")
        ax.set_ylim(0.5, n + 0.5)
        ax.yaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
        v = tr.get(key)
        finite = v[np.isfinite(v)] if v is not None else np.empty(0)
        if finite.size == 0:
            ax.text(0.5, 0.5, f"'{key}' not recorded", transform=ax.transAxes, ha="center",
                    va="center")
            continue
        if key == "q":  # sequential over the range
            lo, hi, cmap = float(finite.min()), float(finite.max()), "viridis"
            if lo == hi:
                lo, hi = lo - 1.0, hi + 1.0
        else:  # diverging, 0 in the middle
            hi = float(np.abs(finite).max()) or 1.0
            lo, cmap = -hi, "RdBu_r"
        mesh = ax.pcolormesh(tr["t"], joints, np.ma.masked_invalid(v.T), shading="nearest",
                             cmap=colormap(cmap), vmin=lo, vmax=hi, rasterized=True)
        bar = fig.colorbar(mesh, ax=ax, pad=0.01, aspect=15)
        bar.set_label(value_label(deriv, unit, suffix), fontsize=9)
        bar.formatter.set_powerlimits((-3, 4))
        bar.ax.tick_params(labelsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{title(doc, what)}\nrun {run_legend(run)}, {n} joints", fontsize=10)
    save(fig, out_dir, stem, written, palette=False)


def rowwise_max(a):
    """max over each row ignoring NaN; NaN where a row has no finite entry."""
    a = np.where(np.isfinite(a), a, -np.inf)
    m = a.max(axis=1)
    return np.where(np.isfinite(m), m, np.nan)


def common_samples(t0, t):
    """Indices (i0, i) of the samples where t0[i0] == t[i] (to 1e-9 of max |t0|): runs are
    compared where both were sampled, never through interpolation, which would add its own
    error to the difference."""
    if t.shape == t0.shape and np.array_equal(t, t0):
        idx = np.arange(t0.size)
        return idx, idx
    tol = 1e-9 * max(float(np.nanmax(np.abs(t0))) if t0.size else 1.0, 1.0)
    order = np.argsort(t, kind="stable")
    pos = np.clip(np.searchsorted(t[order], t0), 1, max(t.size - 1, 1))
    i0, i = [], []
    for k, p in enumerate(pos):
        for cand in (p - 1, p):
            if 0 <= cand < t.size and abs(t[order][cand] - t0[k]) <= tol:
                i0.append(k)
                i.append(order[cand])
                break
    return np.array(i0, dtype=int), np.array(i, dtype=int)


def joints_difference(doc, items, default, names, unit, what, out_dir, stem, written):
    """n > GRID_N: per derivative, max over the joints of |run - default run| against t."""
    n = len(names)
    ref = next(tr for run, tr in items if run is default)
    t0 = ref["t"]
    others = [(k, run, tr) for k, (run, tr) in enumerate(items) if run is not default]
    legend_lines = -(-(len(others) + 1) // 3)
    legend_h = 0.25 + 0.22 * legend_lines
    fig = plt.figure(figsize=(9, 10.5 + legend_h), constrained_layout=True)
    gs = fig.add_gridspec(5, 1, height_ratios=[2.4] * 4 + [legend_h])
    resampled = set()
    first = None
    for r, (key, deriv, suffix) in enumerate(DERIVATIVES):
        ax = fig.add_subplot(gs[r, 0], sharex=first)
        first = first or ax
        quantity, _, units = value_label(deriv, unit, suffix).partition(" [")
        if key in ref:
            ax.plot(t0, np.maximum(rowwise_max(np.abs(ref[key])), DIFF_FLOOR), color="0.6",
                    lw=1.2, label=f"default run {run_legend(default)}: max over joints "
                    "|value| (for scale)")
            for k, run, tr in others:
                if key not in tr:
                    continue
                i0, i = common_samples(t0, tr["t"])
                if i0.size < t0.size:
                    resampled.add(f"{run['label']} ({i0.size} of {t0.size} samples)")
                ax.plot(t0[i0], np.maximum(rowwise_max(np.abs(tr[key][i] - ref[key][i0])),
                                           DIFF_FLOOR), label=run_legend(run),
                        **line_style(k, False))
        else:
            ax.text(0.5, 0.5, f"'{key}' not recorded", transform=ax.transAxes, ha="center")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel(f"max over joints\n|Δ {quantity}| [{units}", fontsize=9)
        if r < 3:
            ax.tick_params(labelbottom=False)
        else:
            ax.set_xlabel("t [s]")
        if r == 0:
            handles, labels = ax.get_legend_handles_labels()
    legend_row(fig, gs[4, 0], handles, labels, ncol=3)
    if resampled:
        note(f"{stem}: runs sampled at other times than the default run, compared at the "
             f"samples they share: {', '.join(sorted(resampled))}")
    fig.suptitle(f"{title(doc, what + ', all runs')}\ndifference from the default run "
                 f"{run_legend(default)}, max over the {n} joints (floored at {DIFF_FLOOR:g})",
                 fontsize=10)
    save(fig, out_dir, stem, written)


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


def ee_path(doc, items, default, out_dir, stem, written, what):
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
    fig.suptitle(title(doc, what), fontsize=10)
    save(fig, out_dir, stem, written)


def platform_path(doc, items, default, out_dir, stem, written):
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
    save(fig, out_dir, stem, written)


def heading_offset(doc):
    """The drive direction of the platform frame: π/2 for the paper's platform (eq 14), else
    the mobile model's base.heading_offset (default 0)."""
    robot = doc["config"]["robot"]
    if robot.get("model") == "paper_mobile_manipulator":
        return np.pi / 2
    return float((robot.get("base") or {}).get("heading_offset", 0.0))


def base_top_view(doc, items, default, out_dir, stem, written):
    """Whole-body runs seen from above: the platform's (X, Y) path with heading marks (arrows
    along the drive direction), the end effector's (x, y) path, and each run's slip."""
    psi0 = heading_offset(doc)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 6), constrained_layout=True)
    for k, (run, tr) in enumerate(items):
        q = tr["q"]
        style = line_style(k, run is default)
        m = run.get("measures") or {}
        slip = m.get("slip")
        label = run_legend(run) + (f", slip {slip:.2g} m" if isinstance(slip, (int, float)) else "")
        line, = ax.plot(q[:, 0], q[:, 1], label=label, **style)
        idx = np.linspace(0, len(q) - 1, 11).astype(int)
        psi = q[idx, 2] + psi0
        ax.quiver(q[idx, 0], q[idx, 1], np.cos(psi), np.sin(psi), color=line.get_color(),
                  angles="xy", scale_units="xy", scale=12, width=0.003, alpha=0.8)
        if "task" in tr and tr["task"].shape[1] >= 2:
            ax2.plot(tr["task"][:, 0], tr["task"][:, 1], label=run_legend(run), **style)
    q0 = np.array(doc["q_start"], dtype=float)
    q1 = np.array(doc["q_goal"], dtype=float)
    for qe, marker, name in ((q0, "o", "start"), (q1, "s", "goal")):
        ax.plot(qe[0], qe[1], "k" + marker, ms=6, zorder=5)
        ax.annotate(f" {name}", (qe[0], qe[1]), fontsize=9)
        ax.quiver([qe[0]], [qe[1]], [np.cos(qe[2] + psi0)], [np.sin(qe[2] + psi0)], color="k",
                  angles="xy", scale_units="xy", scale=6, width=0.005, zorder=6)
    for a in (ax, ax2):
        a.autoscale()
        a.set_aspect("equal", adjustable="box")
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=7)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_title("platform path, arrows along the drive direction")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("y [m]")
    ax2.set_title("end-effector path, seen from above")
    fig.suptitle(title(doc, "whole-body plans, top view"), fontsize=10)
    save(fig, out_dir, stem, written)


def wheel_angles(doc, items, default, out_dir, stem, written):
    """The wheel angles θr, θl integrated from each whole-body plan."""
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    for k, (run, tr) in enumerate(items):
        style = line_style(k, run is default)
        w = tr["wheels"]
        line, = ax.plot(tr["t"], w[:, 0], label=run_legend(run) + " θr", **style)
        ax.plot(tr["t"], w[:, 1], color=line.get_color(), ls=":", lw=style.get("lw", 1.2),
                label=run_legend(run) + " θl")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("wheel angle [rad]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7, ncol=2)
    fig.suptitle(title(doc, "wheel angles from the plans"), fontsize=10)
    save(fig, out_dir, stem, written)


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


def frontier(doc, path, out_dir, stem, written):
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
    save(fig, out_dir, stem, written)


# ---------------------------------------------------------------- chain scaling


def positive(v):
    return (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            and v > 0)


def chain_n(doc):
    """config.robot.n, else the joint count of the first trajectory."""
    n = doc["config"]["robot"].get("n")
    if isinstance(n, int) and not isinstance(n, bool) and n > 0:
        return n
    for run in doc["runs"]:
        q = (run.get("trajectory") or {}).get("q") if isinstance(run.get("trajectory"),
                                                                  dict) else None
        if isinstance(q, list) and q and isinstance(q[0], list) and q[0]:
            return len(q[0])
    return None


def run_runtime(run):
    """runtime_s (the median over the repeats), else the median of runtime_samples_s."""
    if positive(run.get("runtime_s")):
        return float(run["runtime_s"])
    samples = run.get("runtime_samples_s")
    if isinstance(samples, list) and samples and all(positive(s) for s in samples):
        return float(np.median(samples))
    return None


def power_fit(points):
    """(c, b, n_lo, n_hi): y = c n^b by least squares in log-log over the converged points at the
    upper half of their distinct n (at least 3 n); None below 2 distinct n."""
    good = [(n, y) for n, y, ok in points if ok and y is not None]
    ns = sorted({n for n, _ in good})
    if len(ns) < 2:
        return None
    keep = ns[-max(3, -(-len(ns) // 2)):]
    sel = [(n, y) for n, y in good if n in keep]
    b, a = np.polyfit(np.log([n for n, _ in sel]), np.log([y for _, y in sel]), 1)
    return math.exp(a), float(b), keep[0], keep[-1]


def flatten(value, prefix, out):
    """{"a": {"b": 1}} -> {"a.b": "1"} (values as JSON text)."""
    if isinstance(value, dict) and value:
        for k, v in value.items():
            flatten(v, f"{prefix}.{k}" if prefix else str(k), out)
    else:
        out[prefix] = json.dumps(value, sort_keys=True)
    return out


def run_settings(doc):
    """What should be the same across a scaling series, flattened to dotted keys: the metric and
    the samples; and by run label, the run's settings but its repeat count."""
    cfg = doc["config"]
    shared = flatten({"metric": cfg.get("metric"), "samples": cfg.get("samples")}, "", {})
    runs = {}
    for r in cfg.get("runs") or []:
        if isinstance(r, dict):
            runs[str(r.get("label"))] = flatten(
                {k: v for k, v in r.items() if k not in ("label", "repeat")}, "", {})
    return shared, runs


def report_settings(series, stem):
    """Notes where a result's settings differ from the value most of the results share (run
    settings among the results that have that run label)."""
    docs = [run_settings(d) for _, d, _ in series]
    diffs = [[] for _ in docs]

    def compare(indices, values, name):
        common = max(values, key=lambda v: (values.count(v), -values.index(v)))
        for i, v in zip(indices, values):
            if v != common:
                diffs[i].append(f"{name} = {v or 'absent'} (others {common or 'absent'})")

    for key in sorted(set().union(*(shared for shared, _ in docs))):
        compare(range(len(docs)), [shared.get(key) for shared, _ in docs], key)
    labels = list(dict.fromkeys(label for _, runs in docs for label in runs))
    for label in labels:
        idx = [i for i, (_, runs) in enumerate(docs) if label in runs]
        for key in sorted(set().union(*(docs[i][1][label] for i in idx))):
            compare(idx, [docs[i][1][label].get(key) for i in idx], f"run '{label}' {key}")
    for (n, _, path), diff in zip(series, diffs):
        if diff:
            shown = "; ".join(diff[:4]) + (f"; ... ({len(diff)} in all)" if len(diff) > 4
                                           else "")
            note(f"{stem}: {path} (n = {n}) has other settings than the rest: {shown}")


def chain_scaling(docs, out_dir, stem, written):
    """runtime_s and rhs_evaluations per run label against the chain's n, log-log."""
    series = sorted(((chain_n(d), d, p) for d, p in docs), key=lambda s: (s[0] or 0, s[2]))
    for n, d, p in series:
        if n is None:
            note(f"{p}: chain result without config.robot.n or a trajectory; not in {stem}")
    series = [s for s in series if s[0] is not None]
    if len({n for n, _, _ in series}) < 2:
        note(f"the chain results cover fewer than two distinct n; no {stem} figure")
        return
    by_n = {}
    for n, _, p in series:
        by_n.setdefault(n, []).append(p)
    for n, paths in by_n.items():
        if len(paths) > 1:
            note(f"{stem}: n = {n} is given by several results ({', '.join(paths)}); all are "
                 "plotted and fitted")
    report_settings(series, stem)
    # label -> [(n, runtime, rhs, converged)] in order of first appearance at the smallest n
    data, timings = {}, set()
    for n, d, p in series:
        for run in d["runs"]:
            runtime = run_runtime(run)
            rhs = run.get("rhs_evaluations")
            rhs = float(rhs) if positive(rhs) else None
            if runtime is None and rhs is None:
                note(f"{p}: run '{run['label']}' has neither runtime_s nor rhs_evaluations; not "
                     f"in {stem}")
                continue
            data.setdefault(run["label"], []).append(
                (n, runtime, rhs, run.get("status") == "converged"))
            samples = run.get("runtime_samples_s")
            timings.add(len(samples) if isinstance(samples, list) else None)
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.8), constrained_layout=True)
    markers = "osD^v<>ph*"
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    open_markers = False
    for k, (label, pts) in enumerate(data.items()):
        color, marker = colors[k % len(colors)], markers[k % len(markers)]
        for ax, col, unit in ((axes[0], 1, "s"), (axes[1], 2, None)):
            pts_v = sorted((p[0], p[col], p[3]) for p in pts if p[col] is not None)
            if not pts_v:
                continue
            fit = power_fit(pts_v)
            if fit is None:
                text = f"{label}: no fit (fewer than 2 converged n)"
            else:
                c, b, lo, hi = fit
                coef = f"{c:.3g} {unit} · " if unit else "∝ "
                text = f"{label}: {coef}$n^{{{b:.2f}}}$  (fit n = {lo}–{hi})"
                xs = np.geomspace(lo, hi, 50)
                ax.plot(xs, c * xs ** b, color=color, ls=(0, (4, 2)), lw=1.2, zorder=2)
            line = {}  # through the converged points, the median where an n has several
            for p in pts_v:
                if p[2]:
                    line.setdefault(p[0], []).append(p[1])
            ax.plot(sorted(line), [float(np.median(line[m])) for m in sorted(line)],
                    color=color, lw=1.0, alpha=0.6, zorder=2)
            for conv in (True, False):
                sel = [p for p in pts_v if p[2] is conv]
                if sel:
                    ax.plot([p[0] for p in sel], [p[1] for p in sel], ls="none", marker=marker,
                            ms=7, color=color, mfc=color if conv else "white", mew=1.5,
                            zorder=3)
                    open_markers = open_markers or not conv
            ax.plot([], [], color=color, marker=marker, ms=7, lw=1.0, label=text)
    counts = sorted(t for t in timings if t is not None)
    if not counts:
        timing = ""
    elif counts[0] == counts[-1]:
        timing = f" (median of {counts[0]} timing{'s' if counts[0] > 1 else ''})"
    else:
        timing = f" (median of {counts[0]}–{counts[-1]} timings)"
    ns = sorted(by_n)
    for ax, ylabel, sub in ((axes[0], f"runtime [s]{timing}", "solve time"),
                            (axes[1], "right-hand side evaluations", "rhs_evaluations")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(ns)
        ax.set_xticklabels([str(n) for n in ns])
        ax.xaxis.set_minor_locator(NullLocator())
        # label some minor ticks too while the axis spans less than 2 decades
        ax.yaxis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False,
                                                             minor_thresholds=(2, 0.4)))
        ax.tick_params(axis="y", which="minor", labelsize=8)
        ax.set_xlabel("chain joints n")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(sub)
        handles, labels = ax.get_legend_handles_labels()
        handles.append(Line2D([], [], color="0.3", ls=(0, (4, 2)), lw=1.2))
        labels.append("fitted power law (dashed)")
        if open_markers:
            handles.append(Line2D([], [], color="0.3", marker="o", mfc="white", ls="none"))
            labels.append("open marker: not converged, not fitted")
        ax.legend(handles, labels, loc="best", fontsize=8)
    metrics = [json.dumps(d["config"].get("metric"), sort_keys=True) for _, d, _ in series]
    metric = json.loads(max(metrics, key=lambda m: (metrics.count(m), -metrics.index(m))))
    metric = metric if isinstance(metric, dict) else {}
    what = f"{metric.get('type', '?')} geodesic"
    if positive(metric.get("regularization")):
        what += f" (regularization {metric['regularization']:g})"
    versions = sorted({str(d.get("code_version", "?")) for _, d, _ in series})
    fig.suptitle(f"chain scaling: {what}, n = {ns[0]}…{ns[-1]}  (code {', '.join(versions)})",
                 fontsize=10)
    save(fig, out_dir, stem, written)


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
        names = joint_names(doc, model, n)
        unit = joint_unit(model)
        wheels = model == "differential_drive"
        paper = model in PAPER_MODELS
        what = ("Figure 3, wheel rotation angles and derivatives" if wheels
                else "Figure 5, joint trajectories and derivatives" if paper
                else "joint trajectories and derivatives")
        kind = "wheels" if wheels else "joints"
        single, compare = f"{base}_{kind}", f"{base}_{kind}_compare"
        if n <= SMALL_N:
            joints_single(doc, default_run, default_tr, names, unit, what, out_dir, single,
                          written)
            if len(overlay) > 1:
                joints_compare(doc, overlay, default_run, names, unit, what, out_dir, compare,
                               written)
        elif n <= GRID_N:
            joints_grid(doc, [(default_run, default_tr)], default_run, names, unit, what,
                        out_dir, single, written)
            if len(overlay) > 1:
                joints_grid(doc, overlay, default_run, names, unit, what, out_dir, compare,
                            written)
        else:
            joints_heatmap(doc, default_run, default_tr, names, unit, what, out_dir, single,
                           written)
            if len(overlay) > 1:
                joints_difference(doc, overlay, default_run, names, unit, what, out_dir,
                                  compare, written)
        with_task = [it for it in overlay if "task" in it[1]]
        dim = 2 if wheels else 3
        with_task = [it for it in with_task if it[1]["task"].shape[1] >= dim]
        if not with_task:
            note(f"{path}: no run has a task-space path of dimension >= {dim}; no path figure")
        elif wheels:
            platform_path(doc, with_task, default_run, out_dir, f"{base}_platform_path",
                          written)
        else:
            ee_path(doc, with_task, default_run, out_dir, f"{base}_ee_path", written,
                    "Figure 4, end-effector position trajectory" if paper
                    else "end-effector position trajectory")
        with_wheels = [it for it in overlay if "wheels" in it[1]]
        if with_wheels:
            base_top_view(doc, with_wheels, default_run, out_dir, f"{base}_top_view", written)
            wheel_angles(doc, with_wheels, default_run, out_dir, f"{base}_wheel_angles", written)
    else:
        note(f"{path}: no run has a trajectory; no trajectory figures")
    if any(run.get("sweep_of") is not None for run in doc["runs"]):
        frontier(doc, path, out_dir, f"{base}_frontier", written)


def main(argv):
    global FORMAT
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="*", metavar="RESULT.json")
    parser.add_argument("--config", action="append", default=[], metavar="CONFIG.json",
                        help="run this experiment config through the geodesic module and plot "
                             "its result (repeatable)")
    parser.add_argument("--result", metavar="FILE",
                        help="with one --config: also write its result JSON to FILE")
    parser.add_argument("--out", default="results/figures", help="output directory")
    parser.add_argument("--format", choices=sorted(METADATA), default="png",
                        help="figure file format (default png)")
    args = parser.parse_args(argv)
    if not args.results and not args.config:
        parser.error("give result files or --config")
    if args.result and len(args.config) != 1:
        parser.error("--result needs exactly one --config")
    FORMAT = args.format
    docs = []
    try:
        for path in args.results:
            docs.append((load_result(path), path))
        for path in args.config:
            docs.append((run_config(path, args.result), path))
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
    chains = [(doc, path) for doc, path in docs if doc["config"]["robot"]["model"] == "chain"]
    if len(chains) >= 2:
        chain_scaling(chains, args.out, "chain_scaling", written)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
