"""Walking (issue 26): the command law, the walk search's episode and objective (tracking, slip,
falls), `ontogeny walk-train` (a small real budget: the recovery's parameters kept, the walk_
ones written, the same seed the same controller) and `ontogeny walk-report` (its files and
table), with their refusals in one line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ontogeny import cli
from ontogeny.core import controller, stepper
from ontogeny.core.paths import TRAINED_DIR
from ontogeny.train import walk_search
from ontogeny.train.step_search import StepRig

STEPPING = TRAINED_DIR / "stepping"


@pytest.fixture(scope="module")
def rig():
    return StepRig(STEPPING)


def test_command_law_is_seeded_and_in_range():
    a, b = walk_search.commands(200, 5), walk_search.commands(200, 5)
    assert a == b and a != walk_search.commands(200, 6)
    cmds = [c for sched in a for c in sched]
    assert all(walk_search.FORWARD_MPS[0] <= f <= walk_search.FORWARD_MPS[1] for _t, f, _l, _w in cmds)
    assert all(walk_search.LEFT_MPS[0] <= left <= walk_search.LEFT_MPS[1] for _t, _f, left, _w in cmds)
    assert all(walk_search.TURN_RADPS[0] <= w <= walk_search.TURN_RADPS[1] for _t, _f, _l, w in cmds)
    side = sum(left != 0.0 for _t, _f, left, _w in cmds) / len(cmds)
    turning = sum(w != 0.0 for _t, _f, _l, w in cmds) / len(cmds)
    assert 0.2 < side < 0.4 and 0.3 < turning < 0.5  # SIDE_SHARE, TURN_SHARE of them
    assert [c[0] for c in a[0]] == [walk_search.COMMAND_AT_S, walk_search.COMMAND_AT_S + walk_search.SEGMENT_S]


def test_standing_still_the_soles_do_not_slide(rig):
    """The command 0, 0 for 20 s unpushed: no step, and the soles end less than 1 cm from where
    they were at 1 s, settled (the stepping issue's unpushed goal, measured), and less than 1 cm
    of path in contact."""
    p = stepper.vector(rig.ctl.step)
    m = walk_search.measure(rig, p, [(0.0, 0.0, 0.0)], 20.0)
    assert not m["fell"] and m["steps"] == 0
    assert m["soles_moved_m"] < 0.01 and m["slip_m"] < 0.01, m
    assert abs(m["segments"][0][3]) < 0.01 and abs(m["segments"][0][5]) < 0.01  # the COM and the heading stay


def test_walk_objective_scores_tracking_and_falls(rig):
    prior = walk_search.prior_of(rig)
    p = [prior[n] for n in stepper.PARAM_NAMES]
    sched = [(0.5, 0.6, 0.0, 0.0), (6.5, 0.0, 0.0, 0.5)]
    m = walk_search.measure(rig, p, sched)
    f = walk_search.objective(rig, p, sched)
    if m["fell"]:
        assert f >= walk_search.FALL
    else:
        err = np.mean([abs(vf - c) + abs(vl - lf) + walk_search.TURN_WEIGHT * abs(w - tn)
                       for c, lf, tn, vf, vl, w in m["segments"]])
        assert f == pytest.approx(err + walk_search.SLIP_WEIGHT * m["slip_per_step_m"])
        assert m["steps"] >= 10  # walking: a step after every step for 6 s
    # the prior keeps the recovery: every parameter but the walk_ ones is the controller's
    assert all(prior[n] == rig.ctl.step["params"][n] for n in rig.ctl.step["params"] if not n.startswith("walk_"))


def test_walk_train_writes_a_controller_that_keeps_the_recovery(tmp_path, capsys):
    args = ["walk-train", str(STEPPING), "", "--generations", "1", "--per-generation", "2", "--popsize", "4",
            "--validation", "2", "--seed", "3"]
    outs = []
    for k in (0, 1):
        args[2] = str(tmp_path / f"w{k}")
        assert cli.main(args) == 0
        outs.append(controller.load(tmp_path / f"w{k}" / "controller.json"))
    assert "walk-train: wrote" in capsys.readouterr().out
    a, b = outs
    assert a.step["params"] == b.step["params"]  # the same seed, the same controller (OUT aside, in the source)
    base = controller.load(STEPPING / "controller.json")
    for n, v in base.step["params"].items():
        if not n.startswith("walk_"):
            assert a.step["params"][n] == v, n
    rec = json.loads((tmp_path / "w0" / "walk_train.json").read_text())
    assert rec["command"] == a.step["source"] and rec["command"].startswith("ontogeny walk-train ")
    assert set(rec["searched"]) == {n for n in stepper.PARAM_NAMES if n.startswith("walk_")}
    assert rec["best"]["validation"]["episodes"] == 2


def test_walk_train_refusals_write_nothing(tmp_path, capsys):
    base = TRAINED_DIR / "recovery-cma"
    assert cli.main(["walk-train", str(base), str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "key 'step'" in err and "no stepper" in err
    assert not (tmp_path / "o").exists()
    assert cli.main(["walk-train", str(STEPPING), str(tmp_path / "o"), "--popsize", "1"]) == 2
    assert "--popsize" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_walk_report_writes_its_table_json_and_plot(tmp_path, capsys):
    assert cli.main(["walk-report", str(STEPPING), "--out", str(tmp_path)]) == 0
    r = json.loads((tmp_path / "walk_report.json").read_text())
    assert len(r["tracking"]) == 12 and (tmp_path / "walk_report.png").stat().st_size > 1000
    md = (tmp_path / "walk_report.md").read_text()
    assert md.count("\n| ") == 14 and md == capsys.readouterr().out  # header, rule, 12 rows
    for t in r["tracking"]:
        assert t["fell"] or t["measured_forward_mps"] is not None
    assert r["stop"]["from_mps"] == 1.0 and r["footsteps"]


def test_the_cost_of_transport_is_the_joints_work_over_weight_times_path():
    """runtime_c's offset trace carries the joints' work so far (|torque x joint speed| x dt,
    from 0, never falling); walk-report's cost of transport is that work over a row's measured
    part, over the weight times the COM's path, and none for a turn in place."""
    from ontogeny.core import runtime
    from ontogeny.robustness import walking

    rig = StepRig(WALKING)
    p = stepper.vector(rig.ctl.step)
    _f, _t, _n, _tr, ot = rig.run(p, None, duration_s=6.0, commands=[(0.0, 0.6, 0.0)], offset_trace=True)
    assert ot.shape[1] == runtime.OFFSET_TRACE and ot[0, 17] >= 0.0 and np.all(np.diff(ot[:, 17]) >= 0.0)
    assert ot[-1, 17] > 100.0  # some hundreds of J in 6 s of walking
    row = walking.track(rig, p, 0.6, 0.0)
    m = walk_search.measure(rig, p, [(0.0, 0.6, 0.0, 0.0)], walking.DURATION_S)
    work, path, chord = m["segment_work"][0]
    assert path >= chord >= walking.COT_MIN_M and row["cost_of_transport"] == work / (rig.mass_kg * walking.G * path)
    assert 0.5 < row["cost_of_transport"] < 10.0 and 70.0 < rig.mass_kg < 80.0
    assert walking.track(rig, p, 0.0, 0.0, 0.5)["cost_of_transport"] is None


def test_the_viewer_builds_with_the_steering_keys_for_a_stepper():
    """The viewer's arrow keys set the stepper's command (ctl_set_command): its code for a
    controller with a stepper compiles (-Werror) where GLFW is there."""
    from ontogeny.harness import driver as harness

    b = harness.build(STEPPING, view=True)
    if b.view_exe is None:
        pytest.skip("no GLFW 3 at build time (Debian: libglfw3-dev; `make setup` installs it where it can)")
    assert b.view_exe.is_file()


@pytest.mark.parametrize("args,words", [
    (["--walk", "0.5"], "--walk: expected with --random N"),
    (["--random", "4", "--walk", "5"], "--walk '5': expected a forward speed from -2 to 2 m/s"),
    (["--random", "4", "--walk", "fast"], "--walk 'fast': expected a forward speed"),
])
def test_robustness_walk_refusals(tmp_path, capsys, args, words):
    assert cli.main(["robustness", str(STEPPING), "--out", str(tmp_path / "o"), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err, err
    assert not (tmp_path / "o").exists()


def test_robustness_walk_needs_a_stepper(tmp_path, capsys):
    base = TRAINED_DIR / "recovery-cma"
    assert cli.main(["robustness", str(base), "--random", "4", "--walk", "0.5", "--out", str(tmp_path / "o")]) == 2
    assert "has no stepper" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_robustness_random_pushes_while_walking(tmp_path):
    """--walk: every draw's harness run walks (--command 0:F:0:0): the record says so and the
    verdicts differ from the same draws standing."""
    for name, extra in (("walk", ["--walk", "0.4"]), ("stand", [])):
        assert cli.main(["robustness", str(STEPPING), "--random", "4", "--seed", "5", "--window", "3", "--quiet",
                         "--out", str(tmp_path / name), *extra]) == 0
    walk = json.loads((tmp_path / "walk" / "random.json").read_text())
    stand = json.loads((tmp_path / "stand" / "random.json").read_text())
    assert walk["walk_mps"] == 0.4 and stand["walk_mps"] is None
    assert "Walking: 0.4 m/s forward" in (tmp_path / "walk" / "random.md").read_text()
    lows = [[d["min_com_height_m"] for d in r["variants"][0]["draws"]] for r in (walk, stand)]
    assert lows[0] != lows[1]  # walking changed the runs


WALKING = TRAINED_DIR / "walking"


def test_the_shipped_walking_is_its_walk_train_run_to_the_bit():
    """hierarchies/trained/walking: `ontogeny walk-train` on the shipped stepping (its record's
    command, its README's): the recovery's parameters are stepping's, the walk_ ones the record's
    best, and the best's held-out validation objective comes out again to the bit."""
    from ontogeny.recovery import walk_train

    made = controller.load(WALKING / "controller.json")
    rec = json.loads((WALKING / "walk_train.json").read_text())
    assert rec["command"].startswith("ontogeny walk-train hierarchies/trained/stepping ")
    assert made.step["source"] == rec["command"]
    assert (WALKING / "README.md").read_text().count(rec["command"]) == 1
    if rec["start"] is not None:  # its search's start, kept beside it, is the gait the record names
        start = TRAINED_DIR.parents[1] / rec["start"]["path"]  # the command's paths are the repository's
        assert walk_search.gait_of(start) == rec["start"]["gait"] and start.resolve().is_relative_to(WALKING.resolve())
    base = controller.load(STEPPING / "controller.json")
    assert made.network_json() == base.network_json()
    for n, v in base.step["params"].items():
        assert made.step["params"][n] == v, n
    assert {n: made.step["params"][n] for n in walk_search.SEARCHED} == \
        {n: rec["best"]["params"][n] for n in walk_search.SEARCHED}
    rig = StepRig(WALKING)
    p = stepper.vector(made.step)
    val = walk_search.commands(rec["validation_n"], walk_train.VALIDATION_SEED + rec["seed"])
    got = float(np.mean([walk_search.objective(rig, p, s) for s in val]))
    assert got == rec["best"]["validation_objective"]


WALK_SPEC = TRAINED_DIR.parent / "specs" / "walking.toml"
WALK_SMALL = ["posing.max_generations=1", "standing.max_generations=1", "recovery.max_generations=1",
              "posing.population=8", "standing.population=8", "recovery.cma.population=4",
              "stepping.max_generations=1", "stepping.episodes=2", "stepping.validation_episodes=2",
              "stepping.stepper.popsize=4", "walking.max_generations=2", "walking.episodes=2",
              "walking.validation_episodes=2", "walking.stepper.popsize=4", "walking.stepper.validate_every=1"]


def test_the_walking_spec_is_stepping_and_a_walker_on_it():
    import tomllib

    from ontogeny.train import spec

    hier = spec.load(WALK_SPEC)
    assert [(m.name, m.optimizer) for m in hier.modules] == [
        ("posing", "neat"), ("standing", "neat"), ("recovery", "cma"), ("stepping", "stepper"), ("walking", "walker")]
    mine, theirs = tomllib.loads(WALK_SPEC.read_text()), tomllib.loads((TRAINED_DIR.parent / "specs" / "stepping.toml").read_text())
    assert mine["module"][:4] == theirs["module"] and mine["defaults"] == theirs["defaults"]


@pytest.mark.parametrize("edit,key,words", [
    (lambda m: m.update(builds_on=["recovery"]), "module[4].builds_on", "the stepper module whose walking gait"),
    (lambda m: m.update(stepper={"popsize": 1}), "module[4].stepper.popsize", "2"),
    (lambda m: m.update(weights={"com": 1.0}), "module[4].weights", "does not apply to a walker module"),
    (lambda m: m.update(stepper={"start": 3}), "module[4].stepper.start", "a path (relative to the spec file's folder)"),
    (lambda m: m.update(stepper={"start": ""}), "module[4].stepper.start", "a walk_train.json record"),
])
def test_a_walker_module_is_checked_key_by_key(tmp_path, edit, key, words):
    import tomllib

    from toml_writer import dumps

    from ontogeny.train import spec

    doc = tomllib.loads(WALK_SPEC.read_text())
    edit(doc["module"][4])
    path = tmp_path / "walking-mutated.toml"
    path.write_text(dumps(doc))
    with pytest.raises(spec.SpecError) as err:
        spec.load(path)
    msg = str(err.value)
    assert "\n" not in msg and f"'{key}'" in msg and words in msg, msg


class Killed(Exception):
    pass


def kill_at(module: str, generation: int):
    """A trainer's on_generation that kills the run after that module's generation."""
    def kill(line):
        if line["module"] == module and line["generation"] == generation:
            raise Killed
    return kill


def test_a_walker_module_starts_from_the_gait_its_spec_names_and_resumes_without_the_file(tmp_path, monkeypatch):
    """stepper.start: the walker's search starts from that gait (walk_search.gait_of: the shipped
    walking's record here), read once when the run begins: the checkpoint and run.json keep it,
    so a killed run resumes with the file gone; a start that is no gait is refused before
    anything is written, naming the spec key; a stepper module has no such key."""
    from ontogeny.train import spec, trainer as train

    record = tmp_path / "gait.json"
    record.write_text((WALKING / "walk_train.json").read_text())
    gait = walk_search.gait_of(record)
    seen = []
    made = walk_search.WalkSearch.__init__

    def spy(self, *a, start=None, **k):
        seen.append(start)
        made(self, *a, start=start, **k)

    monkeypatch.setattr(walk_search.WalkSearch, "__init__", spy)
    sets = WALK_SMALL + [f'walking.stepper.start="{record}"']
    killed = tmp_path / "killed"
    with pytest.raises(Killed):
        train.Trainer(WALK_SPEC, killed, seed=5, threads=2, progress=False, sets=sets,
                      on_generation=kill_at("walking", 0)).run()
    assert seen == [gait] and train.load_checkpoint(killed / "checkpoint.pkl")["starts"] == {"walking": gait}
    assert json.loads((killed / "run.json").read_text())["walker_starts"]["walking"] == {"path": str(record), "gait": gait}
    record.unlink()
    train.Trainer(None, killed, threads=1, progress=False).run(resume=True)
    assert seen == [gait, gait] and controller.load(killed / "controller.json").step is not None

    for bad, words in [(STEPPING / "controller.json", "no walking gait"), (tmp_path / "none.json", "no such file")]:
        with pytest.raises(spec.SpecError) as err:
            train.Trainer(WALK_SPEC, tmp_path / "x", progress=False, sets=WALK_SMALL + [f'walking.stepper.start="{bad}"']).run()
        msg = str(err.value)
        assert "module[4].stepper.start" in msg and words in msg and "\n" not in msg, msg
        assert not (tmp_path / "x").exists()
    from ontogeny.train.overrides import OverrideError

    with pytest.raises(OverrideError, match=r"unknown key 'module\[3\]\.stepper\.start'"):
        train.Trainer(WALK_SPEC, tmp_path / "x", progress=False, sets=[f'stepping.stepper.start="{record}"']).run()


def test_a_walking_spec_trains_end_to_end_and_a_killed_run_resumes_to_the_same_bits(tmp_path):
    """`ontogeny train hierarchies/specs/walking.toml` at a small budget: the controller's step
    section is the stepper's, its walk_ parameters searched (the recovery ones the stepping
    module's); killed after the walker's first generation and resumed on 1 thread, the same
    controller to the bit; the recorded validation objective comes out again."""
    from ontogeny.train import spec, trainer as train

    whole = tmp_path / "whole"
    ctl = train.Trainer(WALK_SPEC, whole, seed=5, threads=2, progress=False, sets=WALK_SMALL).run()
    assert ctl.module_names == ["posing", "standing", "recovery"] and ctl.step is not None
    state = train.load_checkpoint(whole / "checkpoint.pkl")
    stepping, walking = state["completed"]["stepping"]["params"], state["completed"]["walking"]["params"]
    assert all(walking[n] == stepping[n] for n in stepping if not n.startswith("walk_"))
    assert any(walking[n] != v for n, v in walk_search.prior_of(StepRig(whole)).items() if n.startswith("walk_")) or \
        state["completed"]["walking"]["best_generation"] == 0
    run = json.loads((whole / "run.json").read_text())
    entry = run["modules"][-1]
    assert entry["name"] == "walking" and entry["optimizer"] == "walker" and entry["validation_n"] == 2
    assert entry["evaluations"] == 2 + 2 * (4 * 2 + 2)  # the prior, 2 x (candidates x schedules, validation)
    hier = spec.load(whole / "spec.toml")
    m = hier.module("walking")
    seed = int(np.random.SeedSequence([25, 1, 5, m.index]).generate_state(1)[0])
    val = walk_search.commands(m.validation_episodes, seed)
    rig = StepRig(whole)
    assert float(np.mean([walk_search.objective(rig, stepper.vector(ctl.step), s) for s in val])) == \
        entry["validation_objective"]

    killed = tmp_path / "killed"
    with pytest.raises(Killed):
        train.Trainer(WALK_SPEC, killed, seed=5, threads=2, progress=False, sets=WALK_SMALL,
                      on_generation=kill_at("walking", 0)).run()
    state = train.load_checkpoint(killed / "checkpoint.pkl")
    assert state["current"]["module"] == "walking" and state["current"]["generation"] == 1
    bad = json.loads(json.dumps(state["current"]["walk_search"]))
    bad["told"][0][1] = float("nan")
    broken = dict(state, current=dict(state["current"], walk_search=bad))
    with pytest.raises(train.TrainError, match=r"current\.walk_search\.told\[0\]\[1\]"):
        train.check_checkpoint(broken, killed / "checkpoint.pkl", hier, 10 ** 6)
    train.Trainer(None, killed, threads=1, progress=False).run(resume=True)
    again = controller.load(killed / "controller.json")
    assert json.dumps(again.step, sort_keys=True) == json.dumps(ctl.step, sort_keys=True)


def test_the_character_spec_is_walking_and_reaching_beside_it():
    """hierarchies/specs/character.toml: walking.toml's five modules key for key (the same seed,
    the same networks and stepper), the walker started from the shipped walking's record, and
    reaching.toml's reaching module on the standing from the analytic reach start (a branch)."""
    import tomllib

    from ontogeny.train import spec

    path = TRAINED_DIR.parent / "specs" / "character.toml"
    hier = spec.load(path)
    assert [(m.name, m.optimizer, m.builds_on) for m in hier.modules][-1] == ("reaching", "neat", ["standing"])
    mine = tomllib.loads(path.read_text())
    walking = tomllib.loads(WALK_SPEC.read_text())
    reaching = tomllib.loads((TRAINED_DIR.parent / "specs" / "reaching.toml").read_text())
    start = mine["module"][4]["stepper"].pop("start")
    assert mine["module"][:5] == walking["module"] and mine["defaults"] == walking["defaults"]
    assert (path.parent / start).resolve() == (WALKING / "walk_train.json").resolve()
    assert mine["module"][5] == dict(reaching["module"][2], start="reach_pose")


def test_the_harness_walks_to_a_goal_and_says_when_it_arrived():
    """--goal X,Y,Z: the generated <prefix>_goal_command on the body of every control tick turns
    the character toward the goal and walks it there (the shipped walking turns): it arrives,
    the reach point (the rest hand plus the reach offset) within the law's tolerance, and stands."""
    from ontogeny.harness import driver as harness

    b = harness.build(WALKING)
    beh = harness.run_json(b, ["--goal", "1.5,1.5,1.0", "--duration", "20"])["behaviour"]
    g = beh["goal"]
    assert g["goal_m"] == [1.5, 1.5, 1.0] and g["arrived_s"] is not None and g["arrived_s"] < 20.0
    assert not beh["fell"] and g["hand_min_m"] < 1.0


def test_the_harness_holds_the_heading_it_is_told_to():
    """--hold-heading: the schedule's turn rates integrated into a heading that the generated
    <prefix>_heading_command holds. Walking 1 m/s straight for 20 s, the heading turns less than
    0.05 rad/s (open loop the shipped gait turns about -0.3 rad/s: docs/walking.md); told to
    turn 0.5 rad/s in place it turns within 20 % of that; the report says it held."""
    from ontogeny.harness import driver as harness

    b = harness.build(WALKING)
    for command, turn, tol in (("0.5:1.0:0:0", 0.0, 0.05), ("0.5:0:0:0.5", 0.5, 0.1)):
        rep = harness.run_json(b, ["--command", command, "--hold-heading", "--duration", "20"])
        seg = rep["behaviour"]["commands"][0]
        assert rep["run"]["hold_heading"] is True and not rep["behaviour"]["fell"]
        assert abs(seg["measured_turn_radps"] - turn) < tol, seg


@pytest.mark.parametrize("args,words", [
    (["--hold-heading"], "option --hold-heading should be with --command or --view"),
    (["--goal", "1,2"], "option --goal should be X,Y,Z (m, world)"),
    (["--goal", "1,nan,1"], "option --goal (Y, m) should be a finite number"),
    (["--goal", "1,1,1", "--command", "1:0.5:0:0"], "option --goal should be without --command"),
])
def test_goal_refusals_name_the_option(args, words):
    from ontogeny.harness import driver as harness

    ctl = controller.load(WALKING / "controller.json")
    with pytest.raises(harness.HarnessError) as err:
        harness.check_options(args, ctl, harness.tasks(ctl, WALKING / "controller.json"))
    assert words in str(err.value) and "\n" not in str(err.value)


def test_walk_train_can_start_from_a_gait_found_before(tmp_path, capsys):
    """--start RECORD: the search's prior is the record's walk_ parameters (the shipped walking's
    start); the command recorded names it; a start without a gait is refused in one line."""
    start = WALKING / "start" / "walk_train.json"
    out = tmp_path / "w"
    assert cli.main(["walk-train", str(STEPPING), str(out), "--start", str(start), "--generations", "1",
                     "--per-generation", "1", "--popsize", "2", "--validation", "1"]) == 0
    rec = json.loads((out / "walk_train.json").read_text())
    gait = json.loads(start.read_text())["best"]["params"]
    assert rec["start"]["gait"] == {n: gait[n] for n in walk_search.SEARCHED if n in gait}
    assert all(rec["prior"][n] == v for n, v in rec["start"]["gait"].items())
    assert f"--start {start}" in rec["command"]
    capsys.readouterr()
    assert cli.main(["walk-train", str(STEPPING), str(tmp_path / "x"), "--start", str(STEPPING)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--start" in err and "no walking gait" in err and not (tmp_path / "x").exists()
