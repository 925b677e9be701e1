"""The sweep's report: which override values matter (DIR/sweep.md and DIR/sweep.png).

For each grid point (one value of every swept key) and each module: the evaluations and the
wall time until the module's threshold, median [min – max] over the seeds (ontogeny.report's
notation: "> N" for a run that stopped at its budget short of its threshold), and a plot of the
evaluations per seed beside the median. Read from the finished run folders and sweep.json only,
so it can be written again at any time (`ontogeny sweep --resume --out DIR` on a finished sweep).
"""

from __future__ import annotations

import json
import os
import statistics
import tempfile
from pathlib import Path

from . import controller, report, sweep


def _results(out: Path, doc: dict) -> tuple[list, dict, list]:
    """(grid points in plan order, {point: [run.json modules, ...]}, module names in order)."""
    points, by_point, modules = [], {}, []
    for r in doc["runs"]:
        point = tuple(tuple(p) for p in r["point"])
        if point not in by_point:
            points.append(point)
            by_point[point] = []
        folder = out / r["name"]
        if not sweep.finished(folder):
            continue
        meta = json.loads((folder / "run.json").read_text())
        by_point[point].append(meta["modules"])
        for m in meta["modules"]:
            if m["name"] not in modules:
                modules.append(m["name"])
    return points, by_point, modules


def _label(point) -> str:
    return ", ".join(f"{k}={v}" for k, v in point) or "(no swept key)"


def table(out: Path, doc: dict) -> str:
    points, by_point, modules = _results(out, doc)
    seeds = len(doc["seeds"])
    head = ["grid point", "runs"] + [f"{m}: {what}" for m in modules for what in ("evaluations", "wall time")] + \
        ["total evaluations"]
    lines = ["| " + " | ".join(head) + " |", "| --- | " + " | ".join("---:" for _ in head[1:]) + " |"]
    for point in points:
        runs = by_point[point]
        cells = [_label(point), f"{len(runs)}/{seeds}"]
        for m in modules:
            rows = [next((x for x in mods if x["name"] == m), None) for mods in runs]
            rows = [x for x in rows if x is not None]
            reached = [x["reached"] for x in rows]
            cells.append(report._spread([x["evaluations"] for x in rows], report._num, reached))
            cells.append(report._spread([x["wall_s"] for x in rows], report._fmt_s, reached))
        totals = [sum(x["evaluations"] for x in mods) for mods in runs]
        cells.append(report._spread(totals, report._num, [all(x["reached"] for x in mods) for mods in runs]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(out: Path, doc: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points, by_point, modules = _results(out, doc)
    fig, axes = plt.subplots(1, max(1, len(modules)), figsize=(4.2 * max(1, len(modules)), 3.8), squeeze=False)
    for ax, m in zip(axes[0], modules):
        for i, point in enumerate(points):
            rows = [x for mods in by_point[point] for x in mods if x["name"] == m]
            for k, x in enumerate(rows):
                jitter = (k - (len(rows) - 1) / 2) * 0.06
                ax.scatter(i + jitter, x["evaluations"], s=28, color=report.COLOURS[0],
                           facecolors=report.COLOURS[0] if x["reached"] else "none", zorder=3)
            if rows:
                med = statistics.median(x["evaluations"] for x in rows)
                ax.hlines(med, i - 0.25, i + 0.25, color=report.COLOURS[1], linewidth=2, zorder=2)
        ax.set_xticks(range(len(points)), [_label(p).replace(", ", "\n") for p in points], fontsize=7)
        ax.set_title(f"{m}: evaluations to threshold", fontsize=9)
        ax.set_yscale("log")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0][0].set_ylabel("evaluations (hollow: threshold not reached)")
    fig.suptitle(f"sweep of {doc['spec_name']}: each seed (dots) and the median (bar)", fontsize=10)
    fig.tight_layout()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)


def write(out: Path) -> Path:
    """DIR/sweep.md (and DIR/sweep.png beside it) from DIR's sweep.json, status.json and runs."""
    out = Path(out)
    doc = sweep.read_sweep(out)
    try:
        status = json.loads((out / "status.json").read_text()).get("runs", {})
    except (OSError, ValueError, AttributeError):
        status = {}
    failed = [(n, s.get("error", "")) for n, s in status.items() if isinstance(s, dict) and s.get("state") == "failed"]
    plot(out, doc, out / "sweep.png")
    parts = [f"# Sweep of `{doc['spec_name']}`", "", f"`{sweep.describe(doc)}`", "",
             "Evaluations and wall time until each module's threshold, median [min – max] over the seeds; "
             "\"> N\": the run stopped at its budget short of the threshold. Wall times depend on what shared the "
             "cores; evaluations do not.", "", table(out, doc), "", "![evaluations to threshold](sweep.png)", ""]
    if failed:
        parts += ["Failed runs:", ""] + [f"- `{n}`: {e}" for n, e in failed] + [""]
    path = out / "sweep.md"
    controller.write_atomic(path, "\n".join(parts))
    return path
