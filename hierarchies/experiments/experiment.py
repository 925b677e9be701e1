"""`ontogeny experiment`: the thesis's comparison, hierarchies against baselines, over seeds.

For each seed: train each hierarchy (default HIERARCHIES: `reaching-thesis`, posing evolved
from scratch as in the thesis; `reaching`, posing started from its closed-form answer;
`reaching-cma`, posing by CMA-ES), run folders SPEC-sN; then each baseline (default BASELINES:
the standing baseline with NEAT and with CMA-ES, the reaching baseline) with a budget of
MULTIPLE times the evaluations the first hierarchy (the thesis's) spent on the modules the
baseline stands for; then write the report. Every run is an ordinary run folder: a finished one
is kept, a killed one resumes, so a killed experiment continues where it stopped.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ontogeny.core import checks
from ontogeny.train import optimizers, spec as specmod, trainer as train
from ontogeny.experiments import report


def _train(spec_name: str, out: Path, seed: int, threads: int, max_generations=None, progress=True):
    if (out / "controller.json").is_file():
        print(f"experiment: {out} is finished, kept")
        return json.loads((out / "run.json").read_text())
    argv = ["ontogeny", "train", spec_name, "--out", str(out), "--seed", str(seed), "--threads", str(threads)]
    if max_generations:
        argv += ["--max-generations", str(max_generations)]
    t = train.Trainer(spec_name if not (out / "checkpoint.pkl").is_file() else None, out, seed=seed, threads=threads,
                      max_generations=max_generations, progress=progress, argv=argv)
    t.run(resume=(out / "checkpoint.pkl").is_file())
    return json.loads((out / "run.json").read_text())


HIERARCHIES = ("reaching-thesis", "reaching", "reaching-cma")  # the first sets the baselines' budget
BASELINES = ("standing-baseline", "standing-baseline-cma", "reaching-baseline")
MULTIPLE_MAX = 1000.0  # a baseline's budget stays within the spec's generation range


def baseline_cap(baseline: str, hierarchy_run: dict, multiple: float) -> int:
    """Generations a baseline may run: MULTIPLE x the evaluations the hierarchy spent on the
    modules the baseline stands for (report.stands_for), divided by the evaluations of one of
    the baseline's generations (its population; CMA-ES's is its own)."""
    spec = specmod.load(baseline)
    module = spec.modules[0]
    evals = report.evaluations_stood_for(hierarchy_run["modules"], module.name)
    if evals is None:
        raise ValueError(f"experiment: {baseline}'s module {module.name!r} is not in the hierarchy")
    per_generation = optimizers.evaluations_per_generation(module, module.population, len(spec.dof_names))
    return min(specmod.INTEGERS["max_generations"][1], max(1, math.ceil(multiple * evals / per_generation)))


def _choose(names, known, what: str) -> tuple:
    names = known if names is None else tuple(names)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"experiment: unknown {what} {unknown[0]!r}; expected one of {', '.join(known)}")
    checks.unique(list(names), ValueError, None, f"--{what}s")
    return names


def run(seeds, out: Path, threads: int = 0, multiple: float = 3.0, progress: bool = True,
        report_dir: Path | None = None, baselines=None, write_report: bool = True, hierarchies=None,
        ray_address: str | None = None):
    """Train, per seed, each hierarchy (default: all of HIERARCHIES) and then each baseline
    (default: all of BASELINES) under its cap, set by the first hierarchy; returns the report
    folder (or the list of run folders when write_report is False)."""
    hierarchies = _choose(hierarchies, HIERARCHIES, "hierarchy")
    baselines = _choose(baselines, BASELINES, "baseline")
    if baselines and not hierarchies:
        raise ValueError("experiment: baselines need a hierarchy to set their budget; name at least one with --hierarchies")
    # every number checked before the first run trains (a bad second seed used to fail hours in)
    for k, seed in enumerate(seeds):
        checks.integer(seed, ValueError, None, f"--seeds[{k}]")
    checks.unique(list(seeds), ValueError, None, "--seeds")
    train.check_options(seeds[0] if seeds else 1, threads, None, None, None)
    checks.number(multiple, ValueError, None, "--multiple", lo=0.0, hi=MULTIPLE_MAX, lo_open=True)
    out = Path(out)
    if ray_address is not None:  # the same runs as Ray tasks, seeds at once (ontogeny.experiments.sweep)
        from ontogeny.experiments import sweep

        runs = sweep.experiment_runs(seeds, out, hierarchies, baselines, lambda b, h: baseline_cap(b, h, multiple),
                                     ray_address, threads or None, progress)
        return report.write(runs, report_dir or out / "report") if write_report else runs
    runs = []
    for seed in seeds:
        first = None
        for hierarchy in hierarchies:
            h_dir = out / f"{hierarchy}-s{seed}"
            h = _train(hierarchy, h_dir, seed, threads, progress=progress)
            first = first or h
            runs.append(h_dir)
        h = first
        for base in baselines:
            b_dir = out / f"{base}-s{seed}"
            _train(base, b_dir, seed, threads, max_generations=baseline_cap(base, h, multiple), progress=progress)
            runs.append(b_dir)
    if not write_report:
        return runs
    return report.write(runs, report_dir or out / "report")
