"""`ontogeny experiment`: the thesis's comparison, hierarchy against baselines, over seeds.

For each seed: train the `reaching-thesis` hierarchy (posing -> standing -> reaching, posing
evolved from scratch as in the thesis; run folders reaching-sN); then the
`standing-baseline` with a budget of MULTIPLE times the evaluations the hierarchy spent on
posing and standing, and the `reaching-baseline` with MULTIPLE times the hierarchy's total;
then write the report. Every run is an ordinary run folder: a finished one is kept, a killed
one resumes, so a killed experiment continues where it stopped.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from . import checks, report, spec as specmod, train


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


HIERARCHY = "reaching-thesis"  # not the default `reaching`, whose posing starts from its closed-form answer
BASELINES = ("standing-baseline", "reaching-baseline")
MULTIPLE_MAX = 1000.0  # a baseline's budget stays within the spec's generation range


def baseline_cap(baseline: str, hierarchy_run: dict, multiple: float) -> int:
    """Generations a baseline may run: MULTIPLE x the evaluations the hierarchy spent on the
    modules the baseline stands for (report.stands_for), divided by the baseline's population."""
    module = specmod.load(baseline).modules[0]
    evals = report.evaluations_stood_for(hierarchy_run["modules"], module.name)
    if evals is None:
        raise ValueError(f"experiment: {baseline}'s module {module.name!r} is not in the hierarchy")
    return min(specmod.INTEGERS["max_generations"][1], max(1, math.ceil(multiple * evals / module.population)))


def run(seeds, out: Path, threads: int = 0, multiple: float = 3.0, progress: bool = True,
        report_dir: Path | None = None, baselines=None, write_report: bool = True):
    """Train, per seed, the hierarchy and then each baseline (default: all of BASELINES) under
    its cap; returns the report folder (or the list of run folders when write_report is False)."""
    baselines = BASELINES if baselines is None else baselines
    unknown = [b for b in baselines if b not in BASELINES]
    if unknown:
        raise ValueError(f"experiment: unknown baseline {unknown[0]!r}; expected one of {', '.join(BASELINES)}")
    # every number checked before the first run trains (a bad second seed used to fail hours in)
    for k, seed in enumerate(seeds):
        checks.integer(seed, ValueError, None, f"--seeds[{k}]")
    checks.unique(list(seeds), ValueError, None, "--seeds")
    train.check_options(seeds[0] if seeds else 1, threads, None, None, None)
    checks.number(multiple, ValueError, None, "--multiple", lo=0.0, hi=MULTIPLE_MAX, lo_open=True)
    out = Path(out)
    runs = []
    for seed in seeds:
        h_dir = out / f"reaching-s{seed}"
        h = _train(HIERARCHY, h_dir, seed, threads, progress=progress)
        runs.append(h_dir)
        for base in baselines:
            b_dir = out / f"{base}-s{seed}"
            _train(base, b_dir, seed, threads, max_generations=baseline_cap(base, h, multiple), progress=progress)
            runs.append(b_dir)
    if not write_report:
        return runs
    return report.write(runs, report_dir or out / "report")
