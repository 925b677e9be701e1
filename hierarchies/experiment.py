"""`ontogeny experiment`: the thesis's comparison, hierarchy against baselines, over seeds.

For each seed: train the `reaching` hierarchy (posing -> standing -> reaching); then the
`standing-baseline` with a budget of MULTIPLE times the evaluations the hierarchy spent on
posing and standing, and the `reaching-baseline` with MULTIPLE times the hierarchy's total;
then write the report. Every run is an ordinary run folder: a finished one is kept, a killed
one resumes, so a killed experiment continues where it stopped.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from . import report, spec as specmod, train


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


def run(seeds, out: Path, threads: int = 0, multiple: float = 3.0, progress: bool = True,
        report_dir: Path | None = None) -> Path:
    out = Path(out)
    runs = []
    for seed in seeds:
        h_dir = out / f"reaching-s{seed}"
        h = _train("reaching", h_dir, seed, threads, progress=progress)
        mods = {m["name"]: m for m in h["modules"]}
        for base, hier_modules in (("standing-baseline", ("posing", "standing")),
                                   ("reaching-baseline", ("posing", "standing", "reaching"))):
            evals = sum(mods[m]["evaluations"] for m in hier_modules)
            pop = specmod.load(base).modules[0].population
            cap = max(1, math.ceil(multiple * evals / pop))
            b_dir = out / f"{base}-s{seed}"
            _train(base, b_dir, seed, threads, max_generations=cap, progress=progress)
            runs.append(b_dir)
        runs.insert(len(runs) - 2, h_dir)
    return report.write(runs, report_dir or out / "report")
