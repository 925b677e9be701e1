"""`ontogeny walk-train BASE OUT --seed S`: walking's parameters (the stepper's walk_ ones) searched
by CMA-ES on a controller that steps (issue 26), under commanded velocities drawn per episode and
changed within it; ontogeny.train.walk_search holds the episode, the objective and the search.

Each generation draws its own schedules (walk_search.commands); the figure reported is on a
fixed validation set of schedules (seed 104729 + S) that the search never sees; the best
candidate by that figure, checked every `validate_every` generations, is the one written:
OUT/controller.json (BASE with the walk_ parameters set) and OUT/walk_train.json (the record,
with the command that makes it again). `--start FILE` starts the search from a gait found before
(a walk_train.json record's best, or a controller with a walking gait) instead of the stepping's.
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
from ontogeny.recovery import step_train
from ontogeny.train import walk_search
from ontogeny.train.step_search import StepRig

VALIDATION_SEED = 104729


def search(rig: StepRig, seed: int, generations: int, per_generation: int, validation: list, popsize: int = 12,
           sigma0: float = 1.0, validate_every: int = 5, seconds: float = math.inf, log=print,
           start: dict | None = None, kind=walk_search) -> dict:
    """The search of kind (walk_search, or stop_search for stop-train: its make_search, draws,
    report and SEARCHED), generation by generation, validated every validate_every; the record."""
    s = kind.make_search(rig, seed, popsize, sigma0, start)
    t0 = time.time()
    run = 0
    with ThreadPoolExecutor(rig.threads) as pool:
        v0 = s.validate(np.zeros(len(kind.SEARCHED)), validation, 0, pool)
        log(f"prior: validation objective {v0:.3f}")
        for g in range(1, generations + 1):
            run = g
            fs = s.generation(kind.draws(per_generation, seed * 100_003 + g), pool)
            row = {"generation": g, "best_f": min(fs), "median_f": float(np.median(fs)),
                   "seconds": round(time.time() - t0, 1), "evaluations": rig.evaluations}
            last = g == generations or time.time() - t0 > seconds
            if g % validate_every == 0 or last:
                row["validation_objective"] = s.validate(s.mean(), validation, g, pool)
            s.history.append(row)
            log(json.dumps(row))
            if last:
                break
        best = dict(s.best)
        best["params"] = dict(zip(stepper.PARAM_NAMES, s.params(best["x"])))
        best["validation"] = kind.report(rig, s.params(best["x"]), validation, pool)
    return {"seed": seed, "best": best, "history": s.history, "validation_n": len(validation), "generations_run": run,
            "evaluations": rig.evaluations, "seconds": round(time.time() - t0, 1),
            "searched": list(kind.SEARCHED), "prior": s.prior, "popsize": popsize,
            "per_generation": per_generation}


def train(base, out, seed: int = 1, generations: int = 20, per_generation: int = 8, popsize: int = 12,
          validation: int = 16, threads: int = 2, seconds: float = math.inf, log=print, start=None) -> dict:
    """The search on BASE (a controller with a stepper); OUT/controller.json and OUT/walk_train.json."""
    rig = StepRig(harness.controller_path(base), threads=threads, roles=stepper.ROLES)  # the hips' yaws too: turning
    walk_search.prior_of(rig)  # refuses a controller without a stepper, before anything runs
    gait = walk_search.gait_of(start) if start is not None else None
    out = step_train.check_out(out, rig.path.parent)
    val = walk_search.commands(validation, VALIDATION_SEED + seed)
    result = search(rig, seed, generations, per_generation, val, popsize=popsize, seconds=seconds, log=log, start=gait)
    result["command"] = (f"ontogeny walk-train {base} {out}" + (f" --start {start}" if start is not None else "") +
                         f" --seed {seed} --generations {result['generations_run']} "
                         f"--per-generation {per_generation} --popsize {popsize} --validation {validation}")
    result["start"] = None if start is None else {"path": str(start), "gait": gait}
    out.mkdir(parents=True, exist_ok=True)  # the record, then the controller (its presence says done)
    controller.write_atomic(out / "walk_train.json", json.dumps(result, indent=1) + "\n")
    made = stepper.with_step(rig.ctl, stepper.section([result["best"]["params"][n] for n in stepper.PARAM_NAMES],
                                                      source=result["command"]))
    controller.write_atomic(out / "controller.json", json.dumps(made.to_json(), indent=1) + "\n")
    return result


def run_args(a) -> int:
    result = train(a.base, a.out, a.seed, a.generations, a.per_generation, a.popsize, a.validation, a.threads,
                   a.seconds, start=a.start)
    v = result["best"]["validation"]
    print(f"walk-train: wrote {Path(a.out) / 'controller.json'}: on {v['episodes']} held-out schedules, "
          f"{v['fell']} fell, forward error {v['forward_error_mean_mps']:.3f} m/s, sideways "
          f"{v['left_error_mean_mps']:.3f} m/s, turn {v['turn_error_mean_radps']:.3f} rad/s, slip "
          f"{100 * v['slip_per_step_mean_m']:.1f} cm per step "
          f"(generation {result['best']['generation']}, {result['evaluations']} episodes, {result['seconds']} s)")
    return 0
