"""The sweep's report: which override values matter (DIR/sweep.md and DIR/sweep.png).

For each grid point (one value of every swept key) and each module: the evaluations and the
wall time until the module's threshold, median [min – max] over the seeds (ontogeny.experiments.report's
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

from ontogeny.core import controller
from ontogeny.experiments import report
from ontogeny.experiments.sweep_folder import describe, finished, read_sweep


def _results(out: Path, doc: dict) -> tuple[list, dict, list]:
    """(grid points in plan order, {point: [run.json modules, ...]}, module names in order)."""
    points, by_point, modules = [], {}, []
    for r in doc["runs"]:
        point = tuple(tuple(p) for p in r["point"])
        if point not in by_point:
            points.append(point)
            by_point[point] = []
        folder = out / r["name"]
        if not finished(folder):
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
    """Per module (columns), evaluations (top) and wall time (bottom) to threshold: each seed a dot
    (hollow: stopped short of the threshold), the median a bar, one x position per grid point."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, NullFormatter

    points, by_point, modules = _results(out, doc)
    axes_keys = [k for k, vals in doc.get("axes", []) if len(vals) > 1]
    ncol = max(1, len(modules))
    fig, axes = plt.subplots(2, ncol, figsize=(3.6 * ncol + 0.8, 6.2), squeeze=False)
    for col, m in enumerate(modules):
        for row, (key, what) in enumerate((("evaluations", "evaluations"), ("wall_s", "wall time (s)"))):
            ax = axes[row][col]
            values = []
            for i, point in enumerate(points):
                rows = [x for mods in by_point[point] for x in mods if x["name"] == m]
                for k, x in enumerate(rows):
                    jitter = (k - (len(rows) - 1) / 2) * 0.08
                    ax.scatter(i + jitter, x[key], s=30, edgecolors=report.COLOURS[0], zorder=3,
                               facecolors=report.COLOURS[0] if x["reached"] else "none")
                    values.append(x[key])
                if rows:
                    ax.hlines(statistics.median(x[key] for x in rows), i - 0.28, i + 0.28, color=report.COLOURS[1],
                              linewidth=2, zorder=2)
            if values and min(values) > 0 and max(values) / min(values) > 20:
                ax.set_yscale("log")
                ax.yaxis.set_minor_formatter(NullFormatter())
                ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}" if v >= 1 else f"{v:g}"))
            ax.set_xticks(range(len(points)), [" / ".join(str(v) for _, v in p) or "-" for p in points], fontsize=8)
            ax.set_xlim(-0.6, len(points) - 0.4)
            ax.grid(True, axis="y", alpha=0.3)
            ax.set_title(f"{m}: {what}", fontsize=9)
            if row == 1:
                ax.set_xlabel(" / ".join(axes_keys) or "grid point", fontsize=8)
    fig.suptitle(f"sweep of {doc['spec_name']}, seeds {', '.join(map(str, doc['seeds']))}: to each module's threshold\n"
                 "each seed a dot (hollow: threshold not reached), the median a bar", fontsize=9)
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
    doc = read_sweep(out)
    try:
        status = json.loads((out / "status.json").read_text()).get("runs", {})
    except (OSError, ValueError, AttributeError):
        status = {}
    failed = [(n, s.get("error", "")) for n, s in status.items() if isinstance(s, dict) and s.get("state") == "failed"]
    plot(out, doc, out / "sweep.png")
    parts = [f"# Sweep of `{doc['spec_name']}`", "", f"`{describe(doc)}`", "",
             "Evaluations and wall time until each module's threshold, median [min – max] over the seeds; "
             "\"> N\": the run stopped at its budget short of the threshold. Wall times depend on what shared the "
             "cores; evaluations do not.", "", table(out, doc), "", "![evaluations to threshold](sweep.png)", ""]
    if failed:
        parts += ["Failed runs:", ""] + [f"- `{n}`: {e}" for n, e in failed] + [""]
    path = out / "sweep.md"
    controller.write_atomic(path, "\n".join(parts))
    return path
