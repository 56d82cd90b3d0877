#!/usr/bin/python3
"""Figures of a `geodesic batch` JSON Lines file (PNG by default).

Usage: /usr/bin/python3 scripts/plot_batch.py FILE.jsonl [--out-dir DIR] [--format png|pdf|svg]

The file: a header line {"batch": {"name", "problems", "runs", "closed_form_applies", ...}}, then
one line per problem × run (experiments/batch_report.h reads the same format). Figures, named
after the batch's name (characters other than letters, digits, '.', '-' and '_' become '_'):

  <name>_batch_success.<fmt>  the success rate (status converged) against the motion length, one
      curve per run label: the task-space distance |Δp| of the tip when every line has one
      (task_distance), else the joint distance max |Δq| (joint_distance); problems in equal-width
      bins (about √problems of them, at most 12), a point per non-empty bin at its centre. When
      the header's closed_form_applies is true, only the pairs with a closed form count, and a
      dashed black curve gives the fraction of problems (with a line) having a closed form in
      each bin; a problem has one when all its lines say so.
  <name>_batch_runtime.<fmt>  the empirical CDF of runtime_s (ms, log x) per run label, over all
      its runs whatever their status but the no_geodesic ones of runtime 0 (refused unsolved);
      other runtimes of 0 are drawn at the smallest positive one.

An interrupted batch's lines may be missing: the curves use the lines there are. An
unterminated last line that is not JSON (a batch killed while writing) is skipped with a note.
--format pdf or svg writes the same figures as PDF or SVG; the output depends on the input only
(no version or date in the metadata, SVG ids from a fixed salt).
Exit status: 0 on success, 2 when the file cannot be read or is not a batch file.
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
# Metadata without the matplotlib version string or a date, so output depends on the input only.
METADATA = {"png": {"Software": None},
            "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
            "svg": {"Creator": None, "Date": None}}
matplotlib.rcParams["svg.hashsalt"] = "geodesic-plot-batch"  # SVG element ids without randomness
MAX_BINS = 12


class NotABatch(Exception):
    pass


def note(msg):
    print(f"plot_batch.py: {msg}", file=sys.stderr)


def is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def load_batch(path):
    """The header's "batch" object and the problem × run lines (dicts), checked for the fields
    the figures use."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise NotABatch(f"{path}: cannot read: {e.strerror}")
    except UnicodeDecodeError as e:
        raise NotABatch(f"{path}: not UTF-8 text: {e}")
    raw = text.split("\n")
    terminated = text.endswith("\n")
    if terminated:
        raw.pop()
    batch, lines, seen = None, [], set()
    for number, line in enumerate(raw, start=1):
        if not line.strip():
            continue
        try:
            doc = json.loads(line)
        except json.JSONDecodeError as e:
            if number == len(raw) and not terminated and batch is not None:
                note(f"{path}:{number}: skipping the unterminated last line (not JSON)")
                break
            raise NotABatch(f"{path}:{number}: not JSON: {e}")
        if batch is None:
            if not isinstance(doc, dict) or not isinstance(doc.get("batch"), dict):
                raise NotABatch(f"{path}:{number}: missing header {{\"batch\": {{...}}}}")
            batch = doc["batch"]
            for key, ok in (("name", lambda v: isinstance(v, str)),
                            ("problems", lambda v: isinstance(v, int) and not isinstance(v, bool)),
                            ("runs", lambda v: isinstance(v, list)
                             and all(isinstance(x, str) for x in v)),
                            ("closed_form_applies", lambda v: isinstance(v, bool))):
                if key not in batch:
                    raise NotABatch(f"{path}:{number}: missing field \"batch.{key}\"")
                if not ok(batch[key]):
                    raise NotABatch(f"{path}:{number}: field \"batch.{key}\" has the wrong type")
            continue
        if not isinstance(doc, dict):
            raise NotABatch(f"{path}:{number}: wrong type: expected a JSON object")
        for key, ok in (("problem", lambda v: isinstance(v, int) and not isinstance(v, bool)),
                        ("label", lambda v: isinstance(v, str)),
                        ("status", lambda v: isinstance(v, str)),
                        ("runtime_s", is_number)):
            if key not in doc:
                raise NotABatch(f"{path}:{number}: missing field \"{key}\"")
            if not ok(doc[key]):
                raise NotABatch(f"{path}:{number}: field \"{key}\" has the wrong type")
        if doc["label"] not in batch["runs"]:
            raise NotABatch(f"{path}:{number}: unknown label {doc['label']!r}")
        if not 0 <= doc["problem"] < batch["problems"]:
            raise NotABatch(f"{path}:{number}: problem id {doc['problem']} out of range")
        pair = (doc["problem"], doc["label"])
        if pair in seen:
            raise NotABatch(f"{path}:{number}: duplicate problem {pair[0]} × label {pair[1]!r}")
        seen.add(pair)
        lines.append(doc)
    if batch is None:
        raise NotABatch(f"{path}:1: missing header (the file is empty)")
    return batch, lines


def save(fig, out_dir, stem, fmt, written):
    path = os.path.join(out_dir, f"{stem}.{fmt}")
    fig.savefig(path, dpi=DPI, format=fmt, metadata=METADATA[fmt])
    plt.close(fig)
    written.append(path)


def title(batch, what):
    return f"{batch['name']}: {what}  (code {batch.get('code_version', '?')})"


def motion_length(lines):
    """The per-problem motion length and its axis label: task_distance when every line has a
    finite one, else joint_distance."""
    use_task = bool(lines) and all(is_number(l.get("task_distance"))
                                   and math.isfinite(l["task_distance"]) for l in lines)
    key = "task_distance" if use_task else "joint_distance"
    axis = ("task-space distance |Δp| of the tip" if use_task
            else "joint distance max |Δq|")
    length = {}
    for l in lines:
        value = l.get(key)
        if is_number(value) and math.isfinite(value):
            length.setdefault(l["problem"], float(value))
    return length, axis


def success_figure(batch, lines, out_dir, stem, fmt, written):
    length, axis = motion_length(lines)
    if not length:
        note(f"{batch['name']}: no line has a task_distance or joint_distance; "
             "no success figure")
        return
    values = np.array(sorted(length.values()))
    bins = max(1, min(MAX_BINS, round(math.sqrt(len(values)))))
    lo, hi = float(values[0]), float(values[-1])
    if hi <= lo:
        hi = lo + 1.0 if lo == 0 else lo * (1 + 1e-9) + 1e-12
    edges = np.linspace(lo, hi, bins + 1)
    centres = 0.5 * (edges[:-1] + edges[1:])

    def bin_of(problem):
        return min(bins - 1, int(np.searchsorted(edges, length[problem], side="right")) - 1)

    applies = batch["closed_form_applies"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    markers = "os^vD<>ph*"
    for k, label in enumerate(batch["runs"]):
        total = np.zeros(bins)
        good = np.zeros(bins)
        for l in lines:
            if l["label"] != label or l["problem"] not in length:
                continue
            if applies and l.get("closed_form") is not True:
                continue
            b = bin_of(l["problem"])
            total[b] += 1
            good[b] += l["status"] == "converged"
        with np.errstate(invalid="ignore", divide="ignore"):
            rate = np.where(total > 0, good / np.maximum(total, 1), np.nan)
        n = int(total.sum())
        ax.plot(centres, rate, marker=markers[k % len(markers)], label=f"{label} ({n} pairs)")
    if applies:
        # A problem has a closed form when every line of it says so.
        has = {}
        for l in lines:
            if l["problem"] in length:
                has[l["problem"]] = has.get(l["problem"], True) and l.get("closed_form") is True
        total = np.zeros(bins)
        with_cf = np.zeros(bins)
        for problem, yes in has.items():
            total[bin_of(problem)] += 1
            with_cf[bin_of(problem)] += yes
        with np.errstate(invalid="ignore", divide="ignore"):
            fraction = np.where(total > 0, with_cf / np.maximum(total, 1), np.nan)
        ax.plot(centres, fraction, "k--", label="problems with a closed form (fraction)")
    ax.set_xlabel(axis)
    ax.set_ylabel("success rate (converged)" + (", pairs with a closed form" if applies else ""))
    ax.set_ylim(-0.03, 1.03)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(title(batch, "success against motion length"), fontsize="medium")
    fig.tight_layout()
    save(fig, out_dir, stem, fmt, written)


def runtime_figure(batch, lines, out_dir, stem, fmt, written):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    def unsolved(l):  # refused as no_geodesic without a solve, as batch_report.h leaves out
        return l["status"] == "no_geodesic" and l["runtime_s"] == 0

    positive = [l["runtime_s"] for l in lines if l["runtime_s"] > 0]
    floor = min(positive) * 1e3 if positive else 1e-3
    drawn = False
    for label in batch["runs"]:
        ms = np.sort([max(l["runtime_s"] * 1e3, floor) for l in lines
                      if l["label"] == label and not unsolved(l)])
        if ms.size == 0:
            continue
        cdf = np.arange(1, ms.size + 1) / ms.size
        ax.step(np.concatenate([[ms[0]], ms]), np.concatenate([[0.0], cdf]), where="post",
                label=f"{label} ({ms.size} runs)")
        drawn = True
    ax.set_xscale("log")
    ax.set_xlabel("runtime (ms)")
    ax.set_ylabel("fraction of runs within the runtime")
    ax.set_ylim(0, 1.02)
    ax.grid(True, which="both", alpha=0.3)
    if drawn:
        ax.legend(fontsize="small")
    ax.set_title(title(batch, "runtime CDF"), fontsize="medium")
    fig.tight_layout()
    save(fig, out_dir, stem, fmt, written)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("batch", metavar="FILE.jsonl")
    parser.add_argument("--out-dir", default="results/figures", help="output directory")
    parser.add_argument("--format", choices=sorted(METADATA), default="png",
                        help="figure file format (default png)")
    args = parser.parse_args(argv)
    try:
        batch, lines = load_batch(args.batch)
    except NotABatch as e:
        note(str(e))
        return 2
    expected = batch["problems"] * len(batch["runs"])
    if len(lines) < expected:
        note(f"{args.batch}: {len(lines)} of {expected} problem × run lines")
    base = re.sub(r"[^A-Za-z0-9._-]", "_", batch["name"]) or "batch"
    os.makedirs(args.out_dir, exist_ok=True)
    written = []
    success_figure(batch, lines, args.out_dir, f"{base}_batch_success", args.format, written)
    runtime_figure(batch, lines, args.out_dir, f"{base}_batch_runtime", args.format, written)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
