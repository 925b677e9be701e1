"""The stop (issue 26): the stepper's stop gait (stop_mode 1) and its search
(ontogeny.train.stop_search, a spec's stopper module). With stop_mode 0 the stop_ parameters do
nothing, to the bit; the stop search's draws follow their law; a stopper module is checked key by
key, trains end to end, and a killed run resumes to the same bits."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ontogeny.core import controller, stepper
from ontogeny.core.paths import TRAINED_DIR
from ontogeny.train import stop_search
from ontogeny.train.step_search import StepRig

WALKING = TRAINED_DIR / "walking"
SPECS = TRAINED_DIR.parent / "specs"
STOPPER = """
[[module]]
name = "stopping"
builds_on = ["walking"]
optimizer = "stopper"
threshold = 0.01
max_generations = 2
episodes = 2
validation_episodes = 2
stepper = { popsize = 4, sigma0 = 1.0, validate_every = 1 }
"""
SMALL = ["posing.max_generations=1", "standing.max_generations=1", "recovery.max_generations=1",
         "posing.population=8", "standing.population=8", "recovery.cma.population=4",
         "stepping.max_generations=1", "stepping.episodes=2", "stepping.validation_episodes=2",
         "stepping.stepper.popsize=4", "walking.max_generations=1", "walking.episodes=2",
         "walking.validation_episodes=2", "walking.stepper.popsize=4", "walking.stepper.validate_every=1"]


def test_stop_mode_0_leaves_the_march_as_it_was_to_the_bit():
    """The shipped walking, stopped after 1 m/s: its section as shipped (no stop_ keys) and with
    every stop_ parameter far from its default but stop_mode 0 step alike, every frame."""
    rig = StepRig(WALKING)
    p = stepper.vector(rig.ctl.step)
    odd = list(p)
    for n in stepper.PARAM_NAMES:
        if n.startswith("stop_") and n != "stop_mode":
            lo, hi = next((lo, hi) for m, lo, hi, _d, _doc in stepper.PARAMS if m == n)
            odd[stepper.IDX[n]] = lo + 0.9 * (hi - lo)
    sched = [(0.5, 1.0, 0.0), (4.5, 0.0, 0.0)]
    a = rig.run(p, None, duration_s=8.0, trace=True, commands=sched)
    b = rig.run(odd, None, duration_s=8.0, trace=True, commands=sched)
    assert a[:3] == b[:3] and a[3].tobytes() == b[3].tobytes()
    assert a[2] > 20, "it marches on after the stop"


def test_the_stop_draws_follow_their_law():
    ds = stop_search.stops(400, 7)
    assert ds == stop_search.stops(400, 7) and ds != stop_search.stops(400, 8)
    fwd, left, turn, walk_s = (np.array(c) for c in zip(*ds))
    assert fwd.min() >= -0.4 and fwd.max() <= 1.2 and walk_s.min() >= 3.0 and walk_s.max() <= 5.0
    assert 0.1 < np.mean(left != 0.0) < 0.3 and 0.2 < np.mean(turn != 0.0) < 0.4
    assert np.abs(left).max() <= 0.2 and np.abs(turn).max() <= 0.6


def test_the_stop_search_is_refused_on_a_controller_that_does_not_walk():
    with pytest.raises(ValueError, match=r"does not walk"):
        stop_search.prior_of(StepRig(TRAINED_DIR / "stepping"))


def test_a_stop_is_measured_and_scored_as_documented():
    """The prior on the shipped walking, one stop from 0.6 m/s: its fields, and the score the
    module's docstring gives for them."""
    rig = StepRig(WALKING)
    prior = stop_search.prior_of(rig)
    m = stop_search.measure(rig, [prior[n] for n in stepper.PARAM_NAMES], (0.6, 0.0, 0.0, 3.0))
    assert m["stop_s"] == 3.5 and m["walk"] == (0.6, 0.0, 0.0)
    s = stop_search.score(m)
    if m["fell"]:
        assert m["steps_after"] is None and 12.0 <= s <= 24.0
    else:
        assert 0 <= m["steps_late"] <= m["steps_after"]
        want = 0.4 * min(max(0, m["steps_after"] - 2), 10) + 0.3 * min(m["steps_late"], 10) + \
            min(m["end_speed_mps"], 1.0) + (min(0.2 * m["quiet_s"], 3.0) if m["quiet"] else 3.0)
        assert s == pytest.approx(want, rel=1e-12) and s < 12.0


def _spec(tmp_path, extra: str = STOPPER):
    path = tmp_path / "stopping.toml"
    path.write_text((SPECS / "walking.toml").read_text() + extra)
    return path


@pytest.mark.parametrize("extra,key,words", [
    (STOPPER.replace('builds_on = ["walking"]', 'builds_on = ["stepping"]'), "module[5].builds_on",
     "the walker module whose walks it stops"),
    (STOPPER + STOPPER.replace('"stopping"', '"stopping2"'), "module[6].optimizer", "a second stopper module"),
    (STOPPER.replace("threshold = 0.01", "weights = { com = 1.0 }"), "module[5].weights", "does not apply to a stopper"),
    (STOPPER.replace("popsize = 4", "popsize = 1"), "module[5].stepper.popsize", "2"),
    (STOPPER + 'pushes = { body = "thorax", force = [10.0, 20.0] }\n', "module[5].pushes", "does not apply to a stopper"),
    (STOPPER + '\n[[module]]\nname = "after"\nbuilds_on = ["stopping"]\nthreshold = 0.9\nweights = { com = 1.0 }\n', "module[6].builds_on[0]",
     "names stopper module 'stopping'; a stopper adds no network"),
])
def test_a_stopper_module_is_checked_key_by_key(tmp_path, extra, key, words):
    from ontogeny.train import spec

    with pytest.raises(spec.SpecError) as err:
        spec.load(_spec(tmp_path, extra))
    msg = str(err.value)
    assert "\n" not in msg and f"'{key}" in msg and words in msg, msg


def test_a_stopper_module_trains_end_to_end_and_a_killed_run_resumes_to_the_same_bits(tmp_path):
    """walking.toml and a stopper module at a small budget: the step section is the walker's with
    the stop_ parameters searched (stop_mode 1, the rest as the walker left them); the recorded
    validation objective comes out again; killed after the stopper's first generation and
    resumed on 1 thread, the same controller to the bit."""
    from ontogeny.train import spec, trainer as train
    from ontogeny.train import perturb

    path = _spec(tmp_path)
    whole = tmp_path / "whole"
    ctl = train.Trainer(path, whole, seed=5, threads=2, progress=False, sets=SMALL).run()
    state = train.load_checkpoint(whole / "checkpoint.pkl")
    walking, stopping = state["completed"]["walking"]["params"], state["completed"]["stopping"]["params"]
    assert all(stopping[n] == walking[n] for n in walking if not n.startswith("stop_"))
    assert ctl.step["params"] == {n: stopping[n] for n in stepper.PARAM_NAMES} and ctl.step["params"]["stop_mode"] == 1.0
    run = json.loads((whole / "run.json").read_text())
    entry = run["modules"][-1]
    assert entry["name"] == "stopping" and entry["optimizer"] == "stopper" and entry["validation_n"] == 2
    assert entry["evaluations"] == 2 + 2 * (4 * 2 + 2)  # the prior, 2 x (candidates x stops, validation)
    hier = spec.load(whole / "spec.toml")
    m = hier.module("stopping")
    val = stop_search.stops(m.validation_episodes, train._module_seed(5, m.index, perturb.VALIDATION_TAG, 1))
    rig = StepRig(whole)
    assert float(np.mean([stop_search.objective(rig, stepper.vector(ctl.step), d) for d in val])) == \
        entry["validation_objective"]
    assert "stops after walks" in ctl.step["source"]

    class Killed(Exception):
        pass

    def kill(line):
        if line["module"] == "stopping" and line["generation"] == 0:
            raise Killed

    killed = tmp_path / "killed"
    with pytest.raises(Killed):
        train.Trainer(path, killed, seed=5, threads=2, progress=False, sets=SMALL, on_generation=kill).run()
    state = train.load_checkpoint(killed / "checkpoint.pkl")
    assert state["current"]["module"] == "stopping" and state["current"]["generation"] == 1
    bad = json.loads(json.dumps(state["current"]["stop_search"]))
    bad["best"]["x"] = bad["best"]["x"][:-1]
    broken = dict(state, current=dict(state["current"], stop_search=bad))
    with pytest.raises(train.TrainError, match=r"current\.stop_search\.best\.x"):
        train.check_checkpoint(broken, killed / "checkpoint.pkl", hier, 10 ** 6)
    train.Trainer(None, killed, threads=1, progress=False).run(resume=True)
    again = controller.load(killed / "controller.json")
    assert json.dumps(again.step, sort_keys=True) == json.dumps(ctl.step, sort_keys=True)


def test_stop_train_writes_a_controller_that_keeps_the_walk(tmp_path, capsys):
    """`ontogeny stop-train`: the same seed, the same stop gait; every parameter but the stop_
    ones as BASE had it, stop_mode 1; the record names the command, which is the section's source;
    --without masks a module in the episodes only."""
    from ontogeny import cli

    args = ["stop-train", str(WALKING), "", "--generations", "1", "--per-generation", "2", "--popsize", "4",
            "--validation", "2", "--seed", "3"]
    outs = []
    for k in (0, 1):
        args[2] = str(tmp_path / f"s{k}")
        assert cli.main(args) == 0
        outs.append(controller.load(tmp_path / f"s{k}" / "controller.json"))
    assert "stop-train: wrote" in capsys.readouterr().out
    a, b = outs
    assert a.step["params"] == b.step["params"] and a.step["params"]["stop_mode"] == 1.0
    base = controller.load(WALKING / "controller.json")
    assert all(a.step["params"][n] == v for n, v in base.step["params"].items() if not n.startswith("stop_"))
    assert a.step["outputs"] == base.step["outputs"] and a.module_names == base.module_names
    rec = json.loads((tmp_path / "s0" / "stop_train.json").read_text())
    assert rec["command"] == a.step["source"] and rec["command"].startswith("ontogeny stop-train ")
    assert rec["searched"] == list(stop_search.SEARCHED) and rec["best"]["validation"]["episodes"] == 2
    character = TRAINED_DIR / "character"
    out = tmp_path / "c"
    assert cli.main(["stop-train", str(character), str(out), "--without", "reaching", "--generations", "1",
                     "--per-generation", "1", "--popsize", "2", "--validation", "1"]) == 0
    made = controller.load(out / "controller.json")
    assert made.module_names == controller.load(character / "controller.json").module_names
    assert "--without reaching" in made.step["source"]


def test_stop_train_refusals_write_nothing(tmp_path, capsys):
    from ontogeny import cli

    assert cli.main(["stop-train", str(TRAINED_DIR / "stepping"), str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "does not walk" in err and not (tmp_path / "o").exists()
    assert cli.main(["stop-train", str(WALKING), str(tmp_path / "o"), "--popsize", "1"]) == 2
    assert "--popsize" in capsys.readouterr().err and not (tmp_path / "o").exists()
    assert cli.main(["stop-train", str(TRAINED_DIR / "character"), str(tmp_path / "o"), "--without", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope" in err and not (tmp_path / "o").exists()


def test_the_generated_header_says_how_the_controller_stops():
    """stop_mode 0: the march, as before; stop_mode 1: the stop gait, its numbers, experimental."""
    from ontogeny.generator import codegen

    base = controller.load(WALKING / "controller.json")
    flat = lambda text: " ".join(text.replace("\n *", " ").split())  # noqa: E731 (the comment's prose, unwrapped)
    march = flat(codegen.render(base, prefix="w")["w.h"])
    assert "marches in place" in march and "after a walk (stop_mode 1)" not in march
    prior = stop_search.prior_of(StepRig(WALKING))
    made = stepper.with_step(base, stepper.section([prior[n] for n in stepper.PARAM_NAMES], outputs=base.step["outputs"]))
    h = flat(codegen.render(made, prefix="w")["w.h"])
    assert "after a walk (stop_mode 1)" in h and "W_STEP_STOP_*" in h and "Experimental" in h and "marches in place" not in h
    assert f"{prior['stop_accel_mps2']:.3g} m/s^2" in h
