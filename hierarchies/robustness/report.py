"""What `ontogeny robustness` writes and shows: the markdown tables, the polar plot,
OUT/robustness.{json,md,png}, the line it prints, and the section `ontogeny report` adds.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

from ontogeny.robustness.settings import DIRECTIONS

FORMAT = "ontogeny-robustness"
FORMAT_VERSION = 1
RESULT_FILE = "robustness.json"
SHORT = {"forward": "fwd", "forward-left": "fwd-L", "left": "left", "back-left": "back-L", "back": "back",
         "back-right": "back-R", "right": "right", "forward-right": "fwd-R"}


def _fmt_cell(row) -> str:
    if row["max_survived_N"] is None:
        return "falls unpushed"
    j, f = row["max_survived_Ns"], row["max_survived_N"]
    star = "*" if row["fell_below_N"] else ""
    return f"≥ {j:.1f} ({f:.0f})" if row["capped"] else f"{j:.1f} ({f:.0f}){star}"


def tables(result: dict) -> str:
    """The two markdown tables (deterministic: no timings)."""
    s = result["settings"]
    dirs = list(s["directions"])
    head = "| model | push |" + "".join(f" {SHORT[d]} |" for d in dirs)
    rule = "| --- | ---: |" + " ---: |" * len(dirs)
    imp, fall = [head, rule], [head, rule]
    for v in result["variants"]:
        for dur in s["durations"]:
            rows = {r["direction"]: r for r in v["cells"] if r["duration_s"] == dur}
            label = f"| {v['name']} | {dur:g} s |"
            imp.append(label + "".join(f" {_fmt_cell(rows[d])} |" for d in dirs))
            fall.append(label + "".join(
                f" {'-' if rows[d]['after_push_s'] is None else format(rows[d]['after_push_s'], '.2f')} |" for d in dirs))
    bound = result.get("capture_point", {}).get("bound_Ns")
    if bound:
        imp.append("| capture point | bound |" + "".join(f" {bound[d]:.1f} |" for d in dirs))
    starred = sum(bool(r["fell_below_N"]) for v in result["variants"] for r in v["cells"])
    note = (f"\n\n\\* {starred} of them not monotone: a push of 1/4, 1/2 or 3/4 of that force fell "
            f"(fell_below_N in the JSON)." if starred else "")
    return ("Largest survived impulse, N·s (force, N):\n\n" + "\n".join(imp) + note
            + "\n\nSeconds from the push's start to the fall, at the smallest force that fell:\n\n" + "\n".join(fall))


def overview(results: list) -> str:
    """Several controllers side by side: the nominal model's table, then each variant's mean and
    smallest survived impulse over the directions (deterministic: no timings)."""
    dirs = [d for d in DIRECTIONS if all(d in r["settings"]["directions"] for r in results)]
    lines = ["Nominal model, largest survived impulse, N·s:", "",
             "| controller | push |" + "".join(f" {SHORT[d]} |" for d in dirs), "| --- | ---: |" + " ---: |" * len(dirs)]
    for r in results:
        nominal = [v for v in r["variants"] if v["name"] == "nominal"]
        for v in nominal:
            for dur in r["settings"]["durations"]:
                rows = {c["direction"]: c for c in v["cells"] if c["duration_s"] == dur}
                lines.append(f"| {r['name']} | {dur:g} s |" + "".join(
                    f" {_fmt_cell(rows[d]).split(' (')[0]}{'*' if rows[d]['fell_below_N'] else ''} |" for d in dirs))
        bound = r.get("capture_point", {}).get("bound_Ns")
        if bound:
            lines.append(f"| {r['name']} | capture point |" + "".join(f" {bound[d]:.1f} |" for d in dirs))
    names = list(dict.fromkeys(v["name"] for r in results for v in r["variants"]))
    durations = sorted({d for r in results for d in r["settings"]["durations"]})
    lines += ["", "Every model variant: mean (smallest) largest survived impulse over the directions, N·s:", "",
              "| controller | push |" + "".join(f" {n} |" for n in names), "| --- | ---: |" + " ---: |" * len(names)]
    for r in results:
        by = {v["name"]: v for v in r["variants"]}
        for dur in durations:
            cells = []
            for n in names:
                js = [c["max_survived_Ns"] for c in by[n]["cells"] if c["duration_s"] == dur] if n in by else []
                if not js:
                    cells.append("-")
                elif any(j is None for j in js):
                    cells.append("falls unpushed")
                else:
                    cells.append(f"{sum(js) / len(js):.1f} ({min(js):.1f})")
            lines.append(f"| {r['name']} | {dur:g} s |" + "".join(f" {c} |" for c in cells))
    after = [c["after_push_s"] for r in results for v in r["variants"] for c in v["cells"] if c["after_push_s"] is not None]
    if after:
        lines += ["", f"Falls came {min(after):.2f}-{max(after):.2f} s after the push began (at the smallest force "
                  f"that fell, every controller, variant, duration and direction)."]
    return "\n".join(lines)


def markdown(result: dict, plot: str | None = None) -> str:
    s = result["settings"]
    lines = [f"## Robustness: pushes, `{result['name']}`", "",
             f"`{result['controller']}` (hash {result['controller_hash'][:12]}): {s['body']} pushed at "
             f"{s['push_at']:g} s for each duration, horizontal in the world frame, run to {s['push_at'] + s['window']:g} s; "
             f"fell = the harness's fall rules ({', '.join(result['fall_rules'])}); bisection on the force from "
             f"[0, {s['max_force']:g}] N to {s['tolerance']:g} N (≥: survived {s['max_force']:g} N). "
             f"fwd = +x, left = +y.", ""]
    for v in result["variants"]:
        if v["unpushed"]["fell"]:
            lines.append(f"{v['name']}: falls without a push at {v['unpushed']['fall_time_s']:.2f} s.")
    check = result["nominal_check"]
    lines += [tables(result), "",
              f"Nominal copy of the model (models/nominal.xml) against the controller's own: "
              f"{'the same behaviour' if check['equal'] else 'DIFFERENT behaviour'} (unpushed, and "
              f"{check['push_N']:g} N forward).",
              f"{result['runs']} harness runs, {result['wall_s']:.0f} s wall with {result['host']['threads']} "
              f"threads on {result['host']['cpu']} ({result['host']['cpus']} CPUs).", ""]
    if plot:
        lines += [f"![robustness]({plot})", ""]
    return "\n".join(lines)


def plot(results: list, path: Path) -> Path:
    """Polar plots of the largest survived impulse per direction: a row per controller, a column per duration."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    durations = sorted({d for r in results for d in r["settings"]["durations"]})
    fig, axes = plt.subplots(len(results), len(durations), subplot_kw={"projection": "polar"},
                             figsize=(4.6 * len(durations), 4.4 * len(results)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, r in enumerate(results):
        dirs = list(r["settings"]["directions"])
        top = max([c["max_survived_Ns"] or 0 for v in r["variants"] for c in v["cells"]] + [1.0])
        bound = r.get("capture_point", {}).get("bound_Ns") or {}
        for j, dur in enumerate(durations):
            ax = axes[i][j]
            ax.set_theta_zero_location("N")  # forward up, left on the left: the stance seen from above
            ax.set_theta_direction(1)
            for k, v in enumerate(r["variants"]):
                cells = {c["direction"]: c for c in v["cells"] if c["duration_s"] == dur}
                if v["unpushed"]["fell"] or not cells:
                    continue
                ds = [d for d in dirs if d in cells]
                th = [math.radians(DIRECTIONS[d]) for d in ds]
                js = [cells[d]["max_survived_Ns"] for d in ds]
                if len(ds) > 2 and len(ds) == len(DIRECTIONS):
                    th, js = th + th[:1], js + js[:1]
                ax.plot(th, js, "o-", color=colours[k % len(colours)], lw=2 if v["name"] == "nominal" else 1,
                        ms=3, label=v["name"])
            if bound:
                bd = [d for d in DIRECTIONS if d in bound]
                th = [math.radians(DIRECTIONS[d]) for d in bd]
                js = [bound[d] for d in bd]
                ax.plot(th + th[:1], js + js[:1], "k--", lw=1, label="capture-point bound")
                top = max(top, max(js))
            ax.set_ylim(0, top * 1.08)
            ax.set_xticks([math.radians(a) for a in DIRECTIONS.values()])
            ax.set_xticklabels([SHORT[d] for d in DIRECTIONS], fontsize=8)
            ax.tick_params(axis="y", labelsize=7)
            ax.set_title(f"{r['name']}, {dur:g} s push: survived N·s", fontsize=10)
            ax.set_rlabel_position(157.5)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(6, len(labels)), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.5 / (4.4 * len(results)), 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write(result: dict, out: Path) -> None:
    from ontogeny.core.controller import write_atomic

    png = plot([result], out / "robustness.png")
    write_atomic(out / RESULT_FILE, json.dumps(result, indent=1) + "\n")
    write_atomic(out / "robustness.md", markdown(result, png.name))


def combine(results: list, out: Path) -> None:
    """OUT/robustness.{md,png} for several (result, folder) pairs: the overview, then each one."""
    from ontogeny.core.controller import write_atomic

    png = plot([r for r, _ in results], out / "robustness.png")
    write_atomic(out / "robustness.md", "# Robustness: pushes\n\n" + overview([r for r, _ in results])
                 + f"\n\n![robustness, all]({png.name})\n\n"
                 + "\n".join(markdown(r, f"{w.name}/robustness.png") for r, w in results))


def summary(result: dict, where: Path) -> str:
    warn = "" if result["nominal_check"]["equal"] else (
        "\nWARNING: the unchanged copy of the model (models/nominal.xml) behaves differently from the "
        "controller's own model, so the variants' figures are not comparable (nominal_check in the JSON)")
    return (f"robustness {result['name']}: {result['runs']} harness runs in {result['wall_s']:.0f} s -> "
            f"{where / 'robustness.md'}{warn}\n{tables(result)}")


def report_section(run_path: Path, out: Path) -> list:
    """Lines for `ontogeny report` when RUN/robustness/robustness.json exists (else [])."""
    import shutil

    src = Path(run_path) / "robustness"
    if not (src / RESULT_FILE).is_file():
        return []
    result = json.loads((src / RESULT_FILE).read_text())
    if result.get("format") != FORMAT:
        return []
    lines = [markdown(result).replace("## Robustness", "### Robustness", 1)]
    if (src / "robustness.png").is_file():
        name = f"robustness-{result['name']}.png"
        shutil.copyfile(src / "robustness.png", out / name)
        lines += [f"![robustness]({name})", ""]
    return lines


@contextlib.contextmanager
def staged(out: Path):
    """A hidden folder beside OUT that a measurement writes into; on success its files replace
    OUT's of the same names (other files in OUT stay), on a refusal, a crash or Ctrl-C it is
    removed: OUT is all or nothing, as codegen's and train's outputs are. A kill leaves only the
    hidden folder, which the next measurement of OUT removes."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    for old in out.parent.glob(f".{out.name}.partial-*"):
        shutil.rmtree(old, ignore_errors=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    out.mkdir(exist_ok=True)
    for item in sorted(stage.iterdir()):
        target = out / item.name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        os.replace(item, target)
    stage.rmdir()
