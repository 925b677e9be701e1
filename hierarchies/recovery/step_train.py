"""`ontogeny step-train BASE OUT --seed S`: the stepper's parameters (ontogeny.core.stepper) searched
by CMA-ES under random pushes on a trained controller, in runtime_c's episode (issue 25). The CLI
is its only way in (it checks the options). The rig, the draws and the search are
ontogeny.train.step_search's, which a spec's stepper module runs too.

Each generation draws its own pushes from the law of `ontogeny robustness --random` (impulse
stratified over the bins up to max_impulse, direction anywhere on the circle, 0.05-0.2 s, thorax
or pelvis, onset 1.5-4 s). The figure reported is on a fixed validation set of draws (seed
7919 + S) that the search never sees; the best candidate by that figure, checked every
`validate_every` generations, is the one written.
"""

from __future__ import annotations

import json
import math
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ontogeny.core import controller, stepper
from ontogeny.harness import driver as harness
from ontogeny.train.step_search import IMPULSE_BINS, SEARCHED, WINDOW_S, StepRig, StepSearch, draws


def search(rig: StepRig, seed: int, generations: int, per_generation: int, validation: list, popsize: int = 10,
           sigma0: float = 1.0, window_s: float = WINDOW_S, max_impulse: float = 60.0, validate_every: int = 5,
           seconds: float = math.inf, log=print, min_impulse: float = 0.0) -> dict:
    """CMA-ES over SEARCHED; each generation its own per_generation draws; the best by the
    validation set's survival (checked every validate_every generations) is returned."""
    s = StepSearch(rig, seed, popsize, sigma0)
    t0 = time.time()
    with ThreadPoolExecutor(rig.threads) as pool:
        v0 = s.validate(np.zeros(len(SEARCHED)), validation, 0, pool, window_s)
        log(f"prior: validation {v0}/{len(validation)}")
        run = 0
        for g in range(1, generations + 1):
            run = g
            fs = s.generation(draws(per_generation, seed * 100_003 + g, max_impulse, min_impulse), pool, window_s)
            row = {"generation": g, "best_f": min(fs), "median_f": float(np.median(fs)),
                   "seconds": round(time.time() - t0, 1), "evaluations": rig.evaluations}
            # the budget spent: this generation is the last, validated as the last of --generations is,
            # so that `--generations <generations_run>` (the command recorded) makes the same controller
            last = g == generations or time.time() - t0 > seconds
            if g % validate_every == 0 or last:
                row["validation_stood"] = s.validate(s.mean(), validation, g, pool, window_s)
            s.history.append(row)
            log(json.dumps(row))
            if last:
                break
    best = dict(s.best)
    best["params"] = dict(zip(stepper.PARAM_NAMES, s.params(best["x"])))
    return {"seed": seed, "best": best, "history": s.history, "validation_n": len(validation), "generations_run": run,
            "evaluations": rig.evaluations, "seconds": round(time.time() - t0, 1), "searched": list(SEARCHED),
            "prior": s.prior, "window_s": window_s, "max_impulse_Ns": max_impulse, "min_impulse_Ns": min_impulse,
            "popsize": popsize,
            "per_generation": per_generation}


def write(base, out: Path, params, source: str) -> Path:
    """OUT/controller.json: BASE with this step section (every role driven)."""
    ctl = controller.load(harness.controller_path(base))
    made = stepper.with_step(ctl, stepper.section([params[n] for n in stepper.PARAM_NAMES], source=source))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "controller.json"
    controller.write_atomic(path, json.dumps(made.to_json(), indent=1) + "\n")
    return path


def check_out(out, base_folder: Path) -> Path:
    """OUT as a search writes it: a new folder (or one without a controller.json) outside BASE's."""
    out = Path(out)
    if out.resolve() == base_folder.resolve() or base_folder.resolve() in out.resolve().parents:
        raise ValueError(f"OUT {out}: is or is inside BASE's folder {base_folder}; expected a folder outside it")
    if out.exists() and not out.is_dir():
        raise ValueError(f"OUT {out}: is a file; expected a folder (made if missing)")
    if (out / "controller.json").exists():
        raise ValueError(f"OUT {out}: holds a controller.json already; expected a new folder (delete it to redo)")
    return out


def train(base, out, seed: int = 1, generations: int = 20, per_generation: int = 12, popsize: int = 8,
          validation: int = 32, window_s: float = WINDOW_S, max_impulse: float = 60.0, threads: int = 2,
          seconds: float = math.inf, log=print, min_impulse: float = 0.0) -> dict:
    """The search on BASE; OUT/controller.json (BASE with the best step section) and
    OUT/step_train.json (the search's record). The validation draws: seed 7919 + seed."""
    if not (0.0 <= min_impulse < max_impulse <= IMPULSE_BINS[-1][1]) or min_impulse != 10.0 * int(min_impulse / 10.0):
        raise ValueError(f"--min-impulse {min_impulse:g}, --max-impulse {max_impulse:g}: expected a bin edge 0, 10, ..., 70 "
                         f"below the largest impulse, itself at most {IMPULSE_BINS[-1][1]:g} N·s")
    rig = StepRig(harness.controller_path(base), threads=threads)
    if rig.ctl.step is not None:
        raise ValueError(f"{rig.path}: key 'step': BASE has a stepper already; expected the controller it was made "
                         "on (a search starts from the network alone)")
    out = check_out(out, rig.path.parent)
    val = draws(validation, 7919 + seed, max_impulse, min_impulse)
    result = search(rig, seed, generations, per_generation, val, popsize=popsize, window_s=window_s,
                    max_impulse=max_impulse, seconds=seconds, log=log, min_impulse=min_impulse)
    result["command"] = (f"ontogeny step-train {base} {out} --seed {seed} --generations {result['generations_run']} "
                         f"--per-generation {per_generation} --popsize {popsize} --validation {validation} "
                         f"--window {window_s:g} --max-impulse {max_impulse:g} --min-impulse {min_impulse:g}")
    # nothing is written before the search is over: the record, then the controller (its presence says done)
    out.mkdir(parents=True, exist_ok=True)
    controller.write_atomic(out / "step_train.json", json.dumps(result, indent=1) + "\n")
    write(base, out, result["best"]["params"], source=result["command"])
    return result


def run_args(a) -> int:
    result = train(a.base, a.out, a.seed, a.generations, a.per_generation, a.popsize, a.validation, a.window,
                   a.max_impulse, a.threads, a.seconds, min_impulse=a.min_impulse)
    print(f"step-train: wrote {Path(a.out) / 'controller.json'}: validation {result['best']['validation_stood']}/"
          f"{result['validation_n']} stood (generation {result['best']['generation']}, {result['evaluations']} episodes, "
          f"{result['seconds']} s)")
    return 0
