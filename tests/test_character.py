"""The shipped character (hierarchies/trained/character): one controller that stands, recovers by
stepping, walks and turns when told, and reaches; made by `ontogeny train
hierarchies/specs/character.toml`, and that run's results to the bit."""

from __future__ import annotations

import json

import numpy as np

from ontogeny.core import controller, stepper
from ontogeny.core.paths import SPECS_DIR, TRAINED_DIR
from ontogeny.train import perturb, spec as specmod, trainer as train, walk_search
from ontogeny.train.step_search import StepRig

CHARACTER = TRAINED_DIR / "character"


def test_the_character_is_its_spec_run_to_the_bit():
    """Its spec is character.toml as it is now; its step section is the checkpoint's stepping and
    walking (the recovery parameters the stepping module's, the walk_ ones the walker's best);
    the walker's held-out validation objective comes out again; the README gives the command."""
    made = controller.load(CHARACTER / "controller.json")
    meta = json.loads((CHARACTER / "run.json").read_text())
    assert meta["state"] == "done" and meta["command"].startswith("ontogeny train hierarchies/specs/character.toml ")
    assert f"--seed {meta['seed']}" in meta["command"] and meta["command"] in made.step["source"]
    assert (CHARACTER / "spec.toml").read_text() == (SPECS_DIR / "character.toml").read_text() == made.spec["text"]
    assert (CHARACTER / "README.md").read_text().count(meta["command"]) == 1
    assert made.module_names == ["posing", "standing", "recovery", "reaching"]
    state = train.load_checkpoint(CHARACTER / "checkpoint.pkl")
    stepping, walking = state["completed"]["stepping"]["params"], state["completed"]["walking"]["params"]
    for n, got in zip(stepper.PARAM_NAMES, stepper.vector(made.step)):  # stop_ ones absent: their defaults
        want = walking[n] if n in walk_search.SEARCHED else stepping.get(n, stepper.DEFAULTS[n])
        assert got == want, n
    # the walker started from the gait its spec names (read when the run began, kept in the checkpoint)
    hier = specmod.load(CHARACTER / "spec.toml")
    m = hier.module("walking")
    start = SPECS_DIR / m.stepper["start"]
    assert state["starts"]["walking"] == walk_search.gait_of(start) == meta["walker_starts"]["walking"]["gait"]
    seed = train._module_seed(meta["seed"], m.index, perturb.VALIDATION_TAG, 1)
    val = walk_search.commands(m.validation_episodes, seed)
    # the walker's episodes ran on the controller below it (no reaching yet): the trainer's
    # controller of those modules, and this one with reaching masked off, to the bit
    t = train.Trainer(CHARACTER / "spec.toml", CHARACTER, progress=False)
    t.spec, t.state, t.starts = hier, state, dict(state["starts"])
    t.validate()
    below = t._controller([x for x in hier.closure("walking") if x.name != "walking"])
    p = stepper.vector(made.step)
    for rig in (StepRig(CHARACTER / "controller.json", ctl=below), StepRig(CHARACTER, without=("reaching",))):
        got = float(np.mean([walk_search.objective(rig, p, s) for s in val]))
        assert got == state["completed"]["walking"]["validation_objective"]


def test_the_character_steps_as_the_shipped_stepping_with_reaching_off():
    """Its posing, standing, recovery and stepper are the shipped stepping's (the same spec keys
    and seed): with reaching masked off, a pushed episode in the harness ends in the very same
    state as stepping's (the generated C, to the bit)."""
    from ontogeny.harness import driver as harness

    made, ship = (controller.load(TRAINED_DIR / n / "controller.json") for n in ("character", "stepping"))
    assert {n: made.step["params"][n] for n in ship.step["params"] if not n.startswith("walk_")} == \
        {n: v for n, v in ship.step["params"].items() if not n.startswith("walk_")}
    push = ["--push", "thorax:400:-1,0,0:2:0.1", "--duration", "6"]
    a = harness.run_json(harness.build(CHARACTER), push + ["--without", "reaching"])
    b = harness.run_json(harness.build(TRAINED_DIR / "stepping"), push)
    assert a["final_state"] == b["final_state"] and a["behaviour"]["steps_taken"] == b["behaviour"]["steps_taken"] > 0


def test_the_character_walks_to_a_goal_with_its_reaching_masked_off_on_the_way():
    """--goal on the character: reaching (never trained to walk) masked off until arrival, on
    from then: it arrives at a goal 3 m away at 64 degrees to its left and stands; with reaching
    on all the way it did not turn and never arrived."""
    from ontogeny.harness import driver as harness

    beh = harness.run_json(harness.build(CHARACTER), ["--goal", "1.3,2.71,1.2", "--duration", "20"])["behaviour"]
    assert beh["goal"]["arrived_s"] is not None and beh["goal"]["arrived_s"] < 20.0 and not beh["fell"]


def test_with_its_stepper_off_the_character_reaches():
    """--stepper-off (the generated state's step_on 0): the network alone, whose reaching module
    learnt to reach on a standing body: 60 s, every module on, it reaches again and again and
    takes no step (the stepper on, each reach sets off steps: the README's figures). A
    controller without a stepper refuses the option in one line."""
    from ontogeny.harness import driver as harness

    rep = harness.run_json(harness.build(CHARACTER), ["--stepper-off", "--duration", "60"])
    beh = rep["behaviour"]
    assert rep["run"]["stepper_off"] is True and not beh["fell"] and beh["steps_taken"] == 0
    assert beh["reaches"] >= 20 and beh["hand_error_mean_m"] < 0.15, beh
    reaching = TRAINED_DIR / "reaching" / "controller.json"
    ctl = controller.load(reaching)
    try:
        harness.check_options(["--stepper-off"], ctl, harness.tasks(ctl, reaching))
    except harness.HarnessError as err:
        assert "--stepper-off" in str(err) and "\n" not in str(err)
    else:
        raise AssertionError("--stepper-off on a controller without a stepper was not refused")


def test_a_masked_network_evaluates_as_the_mask_does():
    """network.masked (for runtime_c's step episodes, which take no mask): the character's
    network with reaching's links out gives, with every module on, what the interpreter gives
    under the mask without reaching, on random inputs, to the bit."""
    from ontogeny.core import network

    ctl = controller.load(CHARACTER / "controller.json")
    mask = ctl.mask_of(["posing", "standing", "recovery"])
    cut = network.masked(ctl.net, mask)
    assert cut.nlink < ctl.net.nlink and cut.nnode == ctl.net.nnode
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = rng.uniform(-2.0, 2.0, ctl.net.ninput).tolist()
        assert [v.hex() for v in network.evaluate(cut, x)] == [v.hex() for v in network.evaluate(ctl.net, x, mask)]


def test_walk_report_masks_modules_and_refuses_one_the_controller_lacks(tmp_path, capsys):
    """walk-report --without LIST, as docs/walking.md runs it on the character (one row here):
    with reaching masked off it walks 0.6 m/s as told and its cost of transport is reported;
    an unknown module is refused in one line (exit 2), nothing written."""
    from ontogeny import cli
    from ontogeny.robustness import walking

    r = walking.report(CHARACTER, tmp_path / "ok", forward=(0.6,), side=(), turn=(), without=("reaching",))
    row = r["tracking"][0]
    assert not row["fell"] and abs(row["measured_forward_mps"] - 0.6) < 0.1 and row["cost_of_transport"] > 0.0
    assert "cost of transport" in (tmp_path / "ok" / "walk_report.md").read_text()

    assert cli.main(["walk-report", str(CHARACTER), "--without", "reachin", "--out", str(tmp_path / "w")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "reachin" in err and "posing, standing, recovery, reaching" in err
    assert not (tmp_path / "w").exists()
