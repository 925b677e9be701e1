"""`ontogeny report RUN... --out DIR`: the thesis's results, reproduced on this project's runs.

Writes a self-contained folder: report.md with
  - Table 5.1: evaluations, generations and wall time to threshold per module, hierarchical
    (one group per hierarchy spec when there are several) and baseline, median and range over
    seeds, beside the thesis's figures; each baseline beside each hierarchy at equal budget;
  - Figure 5.1: best fitness (fraction of the maximum) against evaluations (fitness.png);
  - the species count and compatibility threshold per generation, one seed (species.png);
  - Figure 5.2: the merged network, each module's nodes and links in its colour, disabled
    links dashed, weights on the links (network.dot, and network.svg/png where Graphviz's
    `dot` is installed; the report says so when it is not);
  - Table 5.2: inputs, hidden nodes, outputs, links and generated-C activations per second;
  - frames of the character, where `ontogeny render` can draw (frames/).
A run folder is what `ontogeny train` wrote; a baseline is a run of a spec with one module.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import statistics
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from ontogeny.core import checks
from ontogeny.core import controller as ctlmod
from ontogeny.robustness import report as robustness_report

THESIS_TABLE_5_1 = {  # module: (generations, processing time)
    "posing": ("42", "8 min 25 s"),
    "standing": ("36", "11 min 55 s"),
    "reaching": ("122", "35 min 16 s"),
    "combined": ("200", "55 min 36 s"),
    "standing (baseline)": ("803", "240 min 1 s"),
    "reaching (baseline)": ("> 1600", "> 270 min"),
}
THESIS_TABLE_5_2 = {"standing": (6, 0, 27, 135, 913.9), "standing (baseline)": (6, 9, 27, 171, 473.0)}
COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"]


class ReportError(ValueError):
    pass


@dataclass
class Run:
    path: Path
    meta: dict
    metrics: list
    controller: ctlmod.Controller

    @property
    def spec(self) -> str:
        return self.meta["spec"]

    @property
    def baseline(self) -> bool:
        return len(self.controller.modules) == 1 and "baseline" in self.spec.split("-")  # standing-baseline(-cma)

    def label(self, module: str, named: bool = False) -> str:
        """The row a module of this run belongs to: "standing (baseline)" for a NEAT baseline,
        "standing (baseline, CMA-ES)" for one trained by CMA-ES, the module's name for a
        hierarchy, "posing (SPEC)" when NAMED (the report holds several hierarchies)."""
        if self.baseline:
            cma = any(d.get("optimizer") == "cma" for d in self.metrics if d["module"] == module)
            return f"{module} (baseline, CMA-ES)" if cma else f"{module} (baseline)"
        return f"{module} ({self.spec})" if named else module


def _hierarchy_specs(runs) -> list:
    """The hierarchy specs among RUNS, in the order they first appear."""
    return list(dict.fromkeys(r.spec for r in runs if not r.baseline))


# What the report reads of each file, checked before anything is written.
_RESULT_KEYS = {"generations": "int", "evaluations": "int", "wall_s": "number", "fraction": "number", "reached": "bool"}
_METRIC_KEYS = {"generation": "int", "evaluations": "int", "best_fraction": "number"}


def _check_value(value, kind, path, key):
    if kind == "int":
        checks.integer(value, ReportError, path, key, lo=0)
    elif kind == "number":
        checks.number(value, ReportError, path, key)
    elif not isinstance(value, bool):
        checks.refuse(ReportError, path, key, "true or false", value)


def load_run(path) -> Run:
    """A finished run folder, checked for everything the report reads (one-line refusals naming file and key)."""
    from ontogeny.train import trainer as train

    path = Path(path)
    if (path / "controller.json").is_file() is False:
        raise ReportError(f"{path}: not a finished run folder (no controller.json); train it first")
    c = ctlmod.load(path / "controller.json")
    for k, m in enumerate(c.modules):
        for key, kind in _RESULT_KEYS.items():
            if key not in m:
                checks.refuse(ReportError, path / "controller.json", f"modules[{k}].{key}", "a trained module's result",
                              got="it is missing (not written by ontogeny train)")
            _check_value(m[key], kind, path / "controller.json", f"modules[{k}].{key}")
    meta = train.read_run_json(path / "run.json")
    checks.printable(meta.get("spec"), ReportError, path / "run.json", "spec")
    checks.integer(meta.get("seed"), ReportError, path / "run.json", "seed")
    file = path / "metrics.jsonl"
    lines = [line for line in checks.read_text(file, ReportError).splitlines() if line.strip()]
    names, metrics = set(c.module_names), []
    for k, line in enumerate(lines):
        try:
            doc = json.loads(line)
        except (json.JSONDecodeError, RecursionError):
            doc = None
        if doc is None and k == len(lines) - 1:
            break  # the last line of a killed run may be cut short
        where = f"line {k + 1}"
        if not isinstance(doc, dict):
            checks.refuse(ReportError, file, where, "a JSON object (one generation's metrics)", got="got something else")
        if doc.get("module") not in names:
            checks.refuse(ReportError, file, f"{where}.module", f"a module of the controller ({', '.join(sorted(names))})",
                          doc.get("module"))
        for key, kind in _METRIC_KEYS.items():
            _check_value(doc.get(key), kind, file, f"{where}.{key}")
        metrics.append(doc)
    return Run(path, meta, metrics, c)


def _fmt_s(s: float) -> str:
    m, sec = divmod(int(round(s)), 60)
    return f"{m} min {sec} s" if m else f"{sec} s"


def _num(v) -> str:
    return f"{v:,.0f}" if float(v).is_integer() else f"{v:,.1f}"


def _spread(values, fmt, reached=None) -> str:
    """Median [min – max] over seeds. A run that stopped at its budget without reaching its
    threshold only bounds its figure from below: it shows as "> N" (as the thesis's "> 1600"),
    and a median over a row holding such runs as ">= N"."""
    if not values:
        return "-"
    reached = list(reached) if reached is not None else [True] * len(values)

    def one(v, ok):
        return fmt(v) if ok else f"> {fmt(v)}"

    if min(values) == max(values) and len(set(reached)) == 1:
        return one(values[0], reached[0])
    lo = min(range(len(values)), key=lambda i: (values[i], reached[i]))
    hi = max(range(len(values)), key=lambda i: (values[i], not reached[i]))
    med = fmt(statistics.median(values))
    med = med if all(reached) else f"≥ {med}"
    return f"{med} [{one(values[lo], reached[lo])} – {one(values[hi], reached[hi])}]"


def table_5_1(runs) -> str:
    named = len(_hierarchy_specs(runs)) > 1
    rows: dict = {}
    for run in runs:
        mods = run.controller.modules
        for m in mods:
            rows.setdefault(run.label(m["name"], named), []).append(m)
        if not run.baseline and len(mods) > 1:
            rows.setdefault(run.label("combined", named), []).append({
                "generations": sum(m["generations"] for m in mods), "wall_s": sum(m["wall_s"] for m in mods),
                "evaluations": sum(m.get("evaluations", 0) for m in mods), "reached": all(m["reached"] for m in mods)})
    groups = [[f"{m} ({h})" if named else m for m in ("posing", "standing", "reaching", "combined")]
              for h in (_hierarchy_specs(runs) if named else [None])]
    order = [k for g in groups for k in g] + ["standing (baseline)", "standing (baseline, CMA-ES)", "reaching (baseline)"]
    keys = [k for k in order if k in rows] + sorted(k for k in rows if k not in order)
    lines = ["| module | seeds | evaluations | reached threshold | generations | wall time | thesis generations | thesis time |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for k in keys:
        ms = rows[k]
        reached = sum(1 for m in ms if m["reached"])
        tg, tt = THESIS_TABLE_5_1.get(k, THESIS_TABLE_5_1.get(k.split(" (")[0], ("", "")) if "baseline" not in k else ("", ""))
        ok = [m["reached"] for m in ms]
        lines.append(f"| {k} | {len(ms)} | {_spread([m.get('evaluations', 0) for m in ms], _num, ok)} | "
                     f"{reached}/{len(ms)} | {_spread([m['generations'] for m in ms], _num, ok)} | "
                     f"{_spread([m['wall_s'] for m in ms], _fmt_s, ok)} | {tg} | {tt} |")
    return "\n".join(lines)


def stands_for(hierarchy_modules, name: str) -> list:
    """The hierarchy's modules a single-module baseline named NAME stands for: that module and
    everything it builds on (standing: posing and standing; reaching: all three)."""
    by_name = {m["name"]: m for m in hierarchy_modules}
    if name not in by_name:
        return []
    out, todo = [], [name]
    while todo:
        n = todo.pop()
        if n not in out:
            out.append(n)
            todo.extend(by_name[n].get("depends_on", []))
    return [m["name"] for m in hierarchy_modules if m["name"] in out]


def evaluations_stood_for(hierarchy_modules, name: str) -> int | None:
    """The evaluations the hierarchy spent on what a baseline named NAME stands for (None when
    the hierarchy has no such module): the baseline's budget is a multiple of this."""
    names = stands_for(hierarchy_modules, name)
    if not names:
        return None
    by_name = {m["name"]: m for m in hierarchy_modules}
    return sum(by_name[n]["evaluations"] for n in names)


def equal_budget(runs) -> str:
    """Each baseline beside each hierarchy of the same seed, once the baseline has spent the
    evaluations that hierarchy spent on the modules it stands for: how far it had got by then."""
    hierarchies = [r for r in runs if not r.baseline]
    lines = ["| baseline | seed | hierarchy | hierarchy's evaluations | hierarchy's best | baseline's best then | "
             "baseline's best at its budget | baseline reached its threshold |",
             "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: |"]
    rows = []
    for b in (r for r in runs if r.baseline):
        m = b.controller.modules[0]
        for h in (h for h in hierarchies if h.meta["seed"] == b.meta["seed"]):
            evals = evaluations_stood_for(h.controller.modules, m["name"])
            if evals is None:
                continue
            mods = {x["name"]: x for x in h.controller.modules}
            best_then = max((d["best_fraction"] for d in b.metrics if d["evaluations"] <= evals), default=0.0)
            then = f"{best_then:.3f}"
            if not m["reached"] and m["evaluations"] < evals:  # capped below this hierarchy's budget
                then = f"{best_then:.3f} at {m['evaluations']:,} (its cap)"
            after = f"after {m['evaluations']:,}" if m["reached"] else f"not within {m['evaluations']:,}"
            mark = "" if mods[m["name"]]["reached"] else " (short of its threshold)"
            rows.append((mods[m["name"]]["index"], b.label(m["name"]), b.meta["seed"], h.spec,
                         f"| {b.label(m['name'])} | {b.meta['seed']} | {h.spec} | {evals:,} | "
                         f"{mods[m['name']]['fraction']:.3f}{mark} | {then} | {m['fraction']:.3f} | {after} |"))
    return "\n".join(lines + [r[-1] for r in sorted(rows, key=lambda r: r[:3])]) if rows else ""


def _seeds(runs) -> str:
    seeds = [str(r.meta["seed"]) for r in runs]
    return f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {', '.join(seeds)}"


def _curve(run: Run, module: str, offset: int = 0) -> list:
    """(evaluations, best fraction) of MODULE's generations in RUN, evaluations counted from OFFSET."""
    return [(d["evaluations"] + offset, d["best_fraction"]) for d in run.metrics if d["module"] == module]


def figure_5_1(runs, out: Path) -> Path:
    """Best fitness against evaluations (the unit every optimizer shares: a CMA-ES generation is
    13-19 genomes, a NEAT one 64-128): the hierarchy on one axis, then each module beside its baseline."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    specs = _hierarchy_specs(runs)
    hier = [r for r in runs if not r.baseline]
    base = [r for r in runs if r.baseline]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axes[0]
    styles = ["-", "--", ":", "-."]
    for r in hier:  # the hierarchy on one axis of cumulative evaluations, as the thesis's first graph
        offset, style = 0, styles[specs.index(r.spec) % len(styles)]
        mine = [x for x in hier if x.spec == r.spec]
        for k, m in enumerate(r.controller.module_names):
            pts = _curve(r, m, offset)
            if pts:
                first = r is mine[0]
                ax.plot(*zip(*pts), color=COLOURS[k % len(COLOURS)], linestyle=style,
                        marker="o" if len(pts) == 1 else None,  # a module done in one generation
                        label=f"{m}, {r.spec} ({_seeds(mine)})" if first else None)
                offset = pts[-1][0]
    ax.set_title("developmental hierarchies")
    ax.set_xscale("symlog", linthresh=1000)
    for k, module in enumerate(("standing", "reaching"), start=1):
        ax = axes[k]
        for j, spec in enumerate(specs):
            mine = [r for r in hier if r.spec == spec and any(d["module"] == module for d in r.metrics)]
            for r in mine:
                pts = _curve(r, module)
                ax.plot(*zip(*pts), color=COLOURS[j % len(COLOURS)], marker="o" if len(pts) == 1 else None,
                        label=f"{spec} ({_seeds(mine)})" if r is mine[0] else None)
        labels = list(dict.fromkeys(r.label(module) for r in base if any(d["module"] == module for d in r.metrics)))
        for j, label in enumerate(labels):
            mine = [r for r in base if r.label(module) == label and any(d["module"] == module for d in r.metrics)]
            for r in mine:
                ax.plot(*zip(*_curve(r, module)), color=COLOURS[(len(specs) + j) % len(COLOURS)], linestyle="--",
                        label=f"{label} ({_seeds(mine)})" if r is mine[0] else None)
        ax.set_title(f"{module}: hierarchical vs baseline")
    for ax in axes:
        ax.set_ylabel("best fitness / maximum")
        ax.set_ylim(0, 1)
    return _save(fig, axes, "evaluations", out / "fitness.png")


def _save(fig, axes, xlabel: str, path: Path) -> Path:
    """The figures' common finish: x label, grid, legends where there are labels, saved as PNG."""
    import matplotlib.pyplot as plt

    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_species(run: Run, out: Path, baseline: Run | None = None) -> Path:
    """Species count and compatibility threshold per generation of RUN's NEAT modules (and of a
    baseline of the same seed): speciation at work, or frozen (README, "NEAT as the thesis ran it")."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_n, ax_t) = plt.subplots(1, 2, figsize=(12, 3.8))
    curves = [(run, m) for m in run.controller.module_names] + ([(baseline, baseline.controller.module_names[0])] if baseline else [])
    for k, (r, m) in enumerate(curves):
        gens = [d for d in r.metrics if d["module"] == m and d.get("optimizer", "neat") == "neat"]
        if not gens:
            continue
        label = f"{r.label(m)}, {r.spec}" if r is run else r.label(m)
        ax_n.plot([d["generation"] for d in gens], [d["species"] for d in gens], color=COLOURS[k % len(COLOURS)], label=label)
        t = [(d["generation"], d["compat_threshold"]) for d in gens if isinstance(d.get("compat_threshold"), (int, float))]
        if t:
            ax_t.plot(*zip(*t), color=COLOURS[k % len(COLOURS)], label=label)
    ax_n.set_title(f"species per generation (seed {run.meta['seed']})")
    ax_n.set_ylabel("species")
    ax_t.set_title("compatibility threshold")
    ax_t.set_yscale("log")
    return _save(fig, (ax_n, ax_t), "generation", out / "species.png")


def network_dot(run: Run) -> str:
    """Graphviz DOT of the run's modules (from the checkpoint's genomes, so disabled links show)."""
    c = run.controller
    names_in = [i["name"] for i in c.inputs]
    names_out = c.output_names
    genomes = {}
    ck = run.path / "checkpoint.pkl"
    if ck.is_file():
        genomes = _checkpoint_genomes(ck)
    lines = ["digraph controller {", '  rankdir=LR; node [fontname="Helvetica", fontsize=9]; edge [fontsize=7];',
             '  subgraph cluster_in { label="inputs"; style=dashed;']
    for k, n in enumerate(names_in):
        lines.append(f'    in{k} [label="{n}", shape=doublecircle];')
    lines.append("  }")
    lines.append('  subgraph cluster_out { label="outputs (target angles)"; style=dashed;')
    for k, n in enumerate(names_out):
        lines.append(f'    out{k} [label="{n}", shape=doublecircle];')
    lines.append("  }")

    def node(key, module):
        if key < 0:
            return f"in{-key - 1}"
        if key < len(names_out):
            return f"out{key}"
        return f"h{module}_{key}"

    for m in sorted(c.modules, key=lambda m: m["index"]):
        colour = COLOURS[m["index"] % len(COLOURS)]
        g = genomes.get(m["name"])
        if g is None:
            continue
        for key in g.nodes:
            if key >= len(names_out):
                lines.append(f'  {node(key, m["index"])} [label="{m["name"]}", shape=circle, style=filled, fillcolor="{colour}40", color="{colour}"];')
        for (a, b), cg in g.connections.items():
            style = "solid" if cg.enabled else "dashed"
            lines.append(f'  {node(a, m["index"])} -> {node(b, m["index"])} [color="{colour}", style={style}, label="{cg.weight:.2f}"];')
    legend = " | ".join(f'<font color="{COLOURS[m["index"] % len(COLOURS)]}">{m["name"]}</font>' for m in c.modules)
    lines.append(f'  labelloc=t; label=<{legend}>;')
    lines.append("}")
    return "\n".join(lines) + "\n"


def _checkpoint_genomes(path: Path) -> dict:
    """The finished modules' genomes from a checkpoint, through the trainer's restricted unpickler
    (a run folder from elsewhere must not run code); {} where it holds none the drawing can use."""
    from ontogeny.train import trainer as train

    try:
        with open(path, "rb") as f:
            state = train._CheckpointUnpickler(f).load()
    except Exception:  # noqa: BLE001 - corrupt or foreign: draw without disabled links
        return {}
    completed = state.get("completed") if isinstance(state, dict) else None
    if not isinstance(completed, dict):
        return {}
    genomes = {name: v.get("genome") for name, v in completed.items() if isinstance(v, dict)}
    return {name: g for name, g in genomes.items()
            if isinstance(getattr(g, "nodes", None), dict) and isinstance(getattr(g, "connections", None), dict)}


def figure_5_2(run: Run, out: Path) -> tuple[Path, str]:
    dot_path = out / "network.dot"
    dot_path.write_text(network_dot(run))
    dot = shutil.which("dot")
    if not dot:
        return dot_path, "Graphviz `dot` is not installed here, so only network.dot is written (render it with `dot -Tsvg network.dot`)."
    for fmt in ("svg", "png"):
        subprocess.run([dot, f"-T{fmt}", str(dot_path), "-o", str(out / f"network.{fmt}")], check=True, capture_output=True)
    return out / "network.svg", "![the merged network](network.png)"


def table_5_2(runs) -> str:
    from ontogeny.harness import bench_controller as gbench

    cases, seen = [], set()
    for r in runs:
        key = (r.spec, r.meta["seed"])
        if key not in seen:
            seen.add(key)
            cases.append((f"{r.spec} (seed {r.meta['seed']})", r.controller))
    rates = gbench.activation_rates(cases)
    lines = ["| controller | modules | inputs | hidden | outputs | links | generated C, act/s (double) | float | interpreter |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for (label, c), rate in zip(cases, rates):
        n = c.net
        lines.append(f"| {label} | {len(c.modules)} | {n.ninput} | {n.nhidden} | {n.noutput} | {n.nlink} | "
                     f"{rate['double']:,.0f} | {rate['float']:,.0f} | {rate['interpreter']:,.0f} |")
    for k, (i, h, o, links, act) in THESIS_TABLE_5_2.items():
        lines.append(f"| thesis: {k} | 1 | {i} | {h} | {o} | {links} | {act} | | |")
    return "\n".join(lines)


def frames(run: Run, out: Path, seconds: float = 6.0, fps: int = 1) -> str:
    """Frames of the character through the harness and `ontogeny render`, where this machine
    can draw (EGL or OSMesa); otherwise a line saying why."""
    import contextlib
    import io

    from ontogeny.harness import driver as harness

    names = run.controller.module_names
    plans = [("all modules", names)]
    if len(names) > 1:
        plans.append((f"{names[-1]} switched off", names[:-1]))
    shots = []
    try:
        b = harness.build(run.path)
    except Exception as exc:
        return f"Frames not drawn: the harness did not build here ({exc})."
    for title, mods in plans:
        folder = out / "frames" / title.replace(" ", "_")
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                rc = harness.record_frames(b, folder, ["--duration", str(seconds), "--modules", ",".join(mods), "--quiet"],
                                           size="320x320", fps=fps)
        except Exception as exc:  # no EGL/OSMesa here: say so, keep the report
            return f"Frames not drawn here: {exc}"
        if rc != 0:
            return f"Frames not drawn: the harness exited {rc}."
        (folder / "trajectory.npy").unlink(missing_ok=True)
        pngs = sorted(folder.glob("*.png"))
        shots.append(f"**{title}** (one frame a second)\n\n" + " ".join(f"![]({p.relative_to(out)})" for p in pngs))
    return "\n\n".join(shots)


def write(run_paths, out: Path, with_frames: bool = True, with_rates: bool = True) -> Path:
    runs = [load_run(p) for p in run_paths]
    if not runs:
        raise ReportError("no run folders given")
    out = Path(out)
    with staged_folder(out) as stage:
        _write(runs, stage, with_frames, with_rates)
    return out / "report.md"


@contextlib.contextmanager
def staged_folder(out: Path):
    """Write a folder all or nothing: into a staging folder beside OUT, then moved into place (a new
    OUT in one rename, with the umask's mode; an existing OUT gets the new files, others kept)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ReportError(f"{out}: is a file (expected a folder for the report)")
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        yield stage
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(stage, 0o777 & ~mask)
        if not out.exists():
            os.rename(stage, out)
            return
        for item in sorted(stage.iterdir()):
            target = out / item.name
            if target.is_dir() and not item.is_dir():
                raise ReportError(f"{target}: is a folder (expected a file the report writes)")
            if target.is_dir():
                shutil.rmtree(target)
            os.replace(item, target)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _write(runs, out: Path, with_frames: bool, with_rates: bool) -> None:
    parts = ["# Ontogeny report", "",
             "Runs: " + ", ".join(f"`{r.path}` ({r.spec}, seed {r.meta['seed']})" for r in runs), "",
             "## Table 5.1: evaluations, generations and time to threshold", "",
             "Median [range] over seeds; evaluations are the unit every optimizer and machine shares, wall "
             "time is this machine's. The thesis: 512 genomes per "
             "generation on a 4-core i7 920; here the population of each spec, on this project's machine. "
             "A run that stopped at its generation budget short of its threshold counts as \"> N\" "
             "(its true figure is larger), and a median over a row holding one as \"≥ N\"; "
             "\"combined\" has reached its thresholds only when every module has.", "",
             table_5_1(runs), ""]
    budget = equal_budget(runs)
    if budget:
        parts += ["### Baselines at the hierarchy's budget", "",
                  "Best fraction of the maximum (each run against its own module's maximum), the baseline "
                  "against each hierarchy of the same seed, once the baseline has spent the evaluations that "
                  "hierarchy spent on the modules it stands for (posing and standing for the standing "
                  "baseline; all three for the reaching baseline).", "",
                  budget, ""]
    parts += ["## Figure 5.1: best fitness against evaluations", "", f"![fitness]({figure_5_1(runs, out).name})", ""]
    hier = [r for r in runs if not r.baseline] or runs
    first = hier[0]  # the first hierarchy given (the experiment's: the thesis's, posing from scratch)
    twin = next((r for r in runs if r.baseline and r.meta["seed"] == first.meta["seed"]
                 and any(d.get("optimizer", "neat") == "neat" for d in r.metrics)), None)
    parts += ["## Speciation", "", f"`{first.path}`" + (f" and `{twin.path}`" if twin else "") +
              ": the species count and the compatibility threshold per generation of each NEAT module "
              "(the threshold is steered toward a target species count).", "",
              f"![species]({figure_species(first, out, twin).name})", ""]
    _, note = figure_5_2(hier[0], out)
    parts += ["## Figure 5.2: the merged network", "",
              f"`{hier[0].path}`: each module's hidden nodes and links in its colour, disabled links dashed.", "", note, ""]
    if with_rates:
        parts += ["## Table 5.2: network sizes and activations per second", "", table_5_2(runs), ""]
    if with_frames:
        parts += ["## The character", "", frames(hier[0], out), ""]
    pushes = [line for r in runs for line in robustness_report.report_section(r.path, out)]  # RUN/robustness/, if measured
    if pushes:
        parts += ["## Robustness: pushes", "", "From `ontogeny robustness RUN` (RUN/robustness/robustness.json).", "",
                  *pushes]
    ctlmod.write_atomic(out / "report.md", "\n".join(parts))
