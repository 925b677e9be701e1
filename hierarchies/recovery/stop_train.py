"""`ontogeny stop-train BASE OUT --seed S`: the stop gait (the stepper's stop_ parameters,
stop_mode 1) searched by CMA-ES on a controller that walks (issue 26), under walks drawn per
episode that each end in 0, 0, 0; ontogeny.train.stop_search holds the episode, the objective
and the search.

Each generation draws its own walks (stop_search.stops); the figure reported is on a fixed
validation set of stops (seed 15485863 + S) that the search never sees; the best candidate by
that figure, checked every `validate_every` generations, is the one written: OUT/controller.json
(BASE with the stop_ parameters set, stop_mode 1) and OUT/stop_train.json (the record, with the
command that makes it again). BASE's modules named in --without are masked off in the episodes
(a reaching module that never walked), not in the controller written.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ontogeny.core import controller, stepper
from ontogeny.harness import driver as harness
from ontogeny.recovery import step_train, walk_train
from ontogeny.train import stop_search
from ontogeny.train.step_search import StepRig

VALIDATION_SEED = 15485863


def train(base, out, seed: int = 1, generations: int = 40, per_generation: int = 16, popsize: int = 12,
          validation: int = 16, threads: int = 2, seconds: float = math.inf, log=print, without=()) -> dict:
    """The search on BASE (a controller that walks); OUT/controller.json and OUT/stop_train.json."""
    path = harness.controller_path(base)
    rig = StepRig(path, threads=threads, roles=stepper.ROLES, without=tuple(without))
    stop_search.prior_of(rig)  # refuses a controller that does not walk, before anything runs
    out = step_train.check_out(out, rig.path.parent)
    val = stop_search.stops(validation, VALIDATION_SEED + seed)
    result = walk_train.search(rig, seed, generations, per_generation, val, popsize=popsize, seconds=seconds, log=log,
                               kind=stop_search)
    result["command"] = (f"ontogeny stop-train {base} {out}" + (f" --without {','.join(without)}" if without else "") +
                         f" --seed {seed} --generations {result['generations_run']} "
                         f"--per-generation {per_generation} --popsize {popsize} --validation {validation}")
    out.mkdir(parents=True, exist_ok=True)  # the record, then the controller (its presence says done)
    controller.write_atomic(out / "stop_train.json", json.dumps(result, indent=1) + "\n")
    made = stepper.with_step(controller.load(path), stepper.section(
        [result["best"]["params"][n] for n in stepper.PARAM_NAMES],
        outputs=controller.load(path).step["outputs"], source=result["command"]))
    controller.write_atomic(out / "controller.json", json.dumps(made.to_json(), indent=1) + "\n")
    return result


def run_args(a) -> int:
    without = list(a.without)
    result = train(a.base, a.out, a.seed, a.generations, a.per_generation, a.popsize, a.validation, a.threads,
                   a.seconds, without=without)
    v = result["best"]["validation"]
    print(f"stop-train: wrote {Path(a.out) / 'controller.json'}: on {v['episodes']} held-out stops, {v['fell']} fell, "
          f"{v['quiet']} quiet at the end ({v['within_2_steps']} within 2 steps; median {v['steps_after_median']:g} "
          f"steps, {v['quiet_s_median']:.1f} s to quiet) (generation {result['best']['generation']}, "
          f"{result['evaluations']} episodes, {result['seconds']} s)")
    return 0
