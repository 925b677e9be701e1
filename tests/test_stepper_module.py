"""A stepper module in a spec (issue 25, item 3): `ontogeny train hierarchies/specs/stepping.toml`
trains posing -> standing -> recovery, then searches the stepper's parameters by CMA-ES under the
spec's random pushes (optimizer = "stepper"), judged on held-out validation pushes, and writes one
controller with the networks and the step section. Small real budgets: every module runs its
real episodes, a generation or two each."""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import pytest

from ontogeny.core import controller, stepper
from ontogeny.core.paths import SPECS_DIR, TRAINED_DIR
from ontogeny.train import perturb, spec, step_search, trainer as train
from toml_writer import dumps

SPEC = SPECS_DIR / "stepping.toml"
SMALL = ["posing.max_generations=1", "standing.max_generations=1", "recovery.max_generations=1",
         "posing.population=8", "standing.population=8",
         "recovery.cma.population=4", "stepping.max_generations=2", "stepping.episodes=2",
         "stepping.validation_episodes=3", "stepping.stepper.popsize=4", "stepping.stepper.validate_every=1"]


def test_the_shipped_stepping_spec_is_recovery_cma_and_a_stepper_on_it():
    hier = spec.load(SPEC)
    assert [m.name for m in hier.modules] == ["posing", "standing", "recovery", "stepping"]
    m = hier.module("stepping")
    assert m.optimizer == "stepper" and m.builds_on == ["recovery"] and m.task.fail == ("com_low",)
    assert m.stepper == {"popsize": 12, "sigma0": 1.0, "validate_every": 5} and m.validation_episodes == 64
    assert m.perturb.pushes.impulse and m.perturb.pushes.direction_range == (0.0, 360.0)
    assert hier.ninput == 15  # the stepper's reads (tilt, feet, soles) are inputs of the network
    # posing, standing and recovery are recovery-cma.toml's, key for key: the same seed, the same networks
    mine, theirs = tomllib.loads(SPEC.read_text()), tomllib.loads((SPECS_DIR / "recovery-cma.toml").read_text())
    assert mine["defaults"] == theirs["defaults"] and mine["module"][:3] == theirs["module"]


def _mutated(tmp: Path, change) -> Path:
    doc = tomllib.loads(SPEC.read_text())
    change(doc, doc["module"][3])
    path = tmp / "stepping-mutated.toml"
    path.write_text(dumps(doc))
    return path


def _set(key, value):
    def change(doc, m):
        m[key] = value
    return change


def _del(key):
    def change(doc, m):
        del m[key]
    return change


def _builds_on_stepper(doc, m):
    doc["module"].append({"name": "reaching", "builds_on": ["stepping"], "threshold": 0.5, "weights": {"reach": 1.0}})


def _second_stepper(doc, m):
    doc["module"].append({**copy.deepcopy(m), "name": "stepping2"})


def _stepper_default(doc, m):
    doc["defaults"]["optimizer"] = "stepper"


def _stepper_on_neat(doc, m):
    doc["module"][1]["stepper"] = {"popsize": 4}


def _on_posing(doc, m):
    m["builds_on"] = ["posing"]  # posing does not balance (no com weight)


@pytest.mark.parametrize("change, key, words", [
    (_set("weights", {"com": 1.0}), "module[3].weights", "does not apply to a stepper module"),
    (_set("randomize", {"mass_scale": [0.9, 1.1]}), "module[3].randomize", "does not apply"),
    (_set("fail", ["feet_apart"]), "module[3].fail", "does not apply"),
    (_del("pushes"), "module[3].pushes", "is missing"),
    (_set("validation_episodes", 0), "module[3].validation_episodes", "at least 1"),
    (_del("builds_on"), "module[3].builds_on", "is missing"),
    (_set("stepper", {"popsize": 1}), "module[3].stepper.popsize", "2"),
    (_set("stepper", {"sigma0": 0.0}), "module[3].stepper.sigma0", ""),
    (_set("stepper", {"sigma": 1.0}), "module[3].stepper.sigma", "expected one of popsize, sigma0, validate_every"),
    (_set("stepper", [1]), "module[3].stepper", "a table"),
    (_set("threshold", 1.5), "module[3].threshold", ""),
    (_set("pushes", {"impulse": [10.0, 60.0], "start_s": [1.5, 13.0]}), "module[3].pushes.start_s", "before the episode ends"),
    (_builds_on_stepper, "module[4].builds_on[0]", "names stepper module 'stepping'"),
    (_second_stepper, "module[4].optimizer", "a second stepper module"),
    (_stepper_default, "defaults.optimizer", "is for one module"),
    (_stepper_on_neat, "module[1].stepper", "optimizer is not 'stepper'"),
    (_on_posing, "module[3].builds_on", "a module that balances"),
])
def test_a_stepper_module_is_checked_key_by_key(tmp_path, change, key, words):
    path = _mutated(tmp_path, change)
    with pytest.raises(spec.SpecError) as err:
        spec.load(path)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{path}: ") and f"'{key}'" in msg and words in msg, msg


class Killed(Exception):
    pass


def test_a_stepping_spec_trains_end_to_end_and_a_killed_run_resumes_to_the_same_bits(tmp_path):
    """Trained uninterrupted on 2 threads, and killed after the stepper's first generation then
    resumed on 1: the same controller.json to the byte (thread count and resume change nothing).
    The recorded validation figure is true: the written stepper, run again on the module's
    validation pushes, stands that many."""
    whole = tmp_path / "whole"
    ctl = train.Trainer(SPEC, whole, seed=5, threads=2, progress=False, sets=SMALL).run()
    assert ctl.module_names == ["posing", "standing", "recovery"] and ctl.step is not None
    for name, lo, hi, _d, _doc in stepper.PARAMS:
        assert lo <= ctl.step["params"][name] <= hi
    run = json.loads((whole / "run.json").read_text())
    entry = run["modules"][-1]
    assert entry["name"] == "stepping" and entry["optimizer"] == "stepper" and entry["validation_n"] == 3
    assert entry["generations"] == 2 and entry["evaluations"] == 3 + 2 * (4 * 2 + 3)  # prior, 2 x (candidates, validation)
    lines = [json.loads(x) for x in (whole / "metrics.jsonl").read_text().splitlines()]
    assert [x["generation"] for x in lines if x["module"] == "stepping"] == [0, 1]

    hier = spec.load(whole / "spec.toml")
    m = hier.module("stepping")
    rig = step_search.StepRig(whole)
    val = perturb.draw_validation(m.perturb, m.validation_episodes, 5, m.index, rig.sim.body_id)
    stood = sum(not rig.run(stepper.vector(ctl.step), d, duration_s=m.task.duration_s)[0] for d in val)
    assert stood == entry["validation_stood"]

    killed = tmp_path / "killed"

    def kill(line):
        if line["module"] == "stepping" and line["generation"] == 0:
            raise Killed

    with pytest.raises(Killed):
        train.Trainer(SPEC, killed, seed=5, threads=2, progress=False, sets=SMALL, on_generation=kill).run()
    assert not (killed / "controller.json").exists()
    state = train.load_checkpoint(killed / "checkpoint.pkl")
    assert state["current"]["module"] == "stepping" and state["current"]["generation"] == 1

    # a checkpoint whose search state is broken is refused, naming the key
    bad = copy.deepcopy(state)
    bad["current"]["step_search"]["told"][0][1] = float("nan")
    with pytest.raises(train.TrainError, match=r"current\.step_search\.told\[0\]\[1\]"):
        train.check_checkpoint(bad, killed / "checkpoint.pkl", hier, 10)

    train.Trainer(None, killed, threads=1, progress=False).run(resume=True)
    again = controller.load(killed / "controller.json")
    assert again.hash == ctl.hash and again.network_json() == ctl.network_json()  # the C's inputs, to the bit
    assert json.dumps(again.step, sort_keys=True) == json.dumps(ctl.step, sort_keys=True)


def test_bench_controller_measures_the_stepper_side_by_side(tmp_path):
    """`ontogeny bench controller`'s stepper rows: the shipped stepping controller's generated C
    with the stepper on and off in one run, on a pushed episode's inputs (a short run here; the
    bound is generous: the goal is 2x, a test on a shared machine only checks it is not absurd)."""
    from ontogeny.harness import bench_controller

    r = bench_controller.stepper_cost(seconds=0.2)
    assert r["steps_taken"] >= 1 and r["frames"] == 200 and r["on"] > 0 and r["off"] > 0
    assert 0.5 < r["cost_ratio"] < 10, r
    assert r["walk"] > 0 and 0.5 < r["walk_cost_ratio"] < 10, r  # and walking, commanded
    assert "costs" in bench_controller.format_stepper(r) and "walking" in bench_controller.format_stepper(r)
    with pytest.raises(ValueError, match="key 'step' is missing"):
        bench_controller.stepper_cost(TRAINED_DIR / "recovery-cma" / "controller.json")
