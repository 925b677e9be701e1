"""Perturbations in training (hierarchies/train/perturb.py, runtime_c's ont_perturb): spec keys, draws,
determinism across threads, and the same episode in training and in the harness, to the bit."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run_killed

from ontogeny.core import controller, runtime
from ontogeny.harness import driver as harness
from ontogeny.train import perturb, spec as specmod
from ontogeny.core.paths import TRAINED_DIR

STANDING = TRAINED_DIR / "standing" / "controller.json"

SPEC = """
name = "pushed"
[defaults]
population = 4
[[module]]
name = "standing"
weights = { com = 1.0 }
threshold = 0.9
fail = ["com_low"]
duration_s = 1.0
episodes = 4
pushes = { force = [100.0, 300.0], ramp_generations = 4, start_s = [0.2, 0.4], duration_s = 0.1, count = 2, interval_s = 0.3 }
randomize = { mass_scale = [0.9, 1.1], friction_scale = [0.5, 1.5] }
"""


def load(tmp_path, text=SPEC):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return specmod.load(p)


def test_spec_keys_parse(tmp_path):
    m = load(tmp_path).modules[0]
    assert m.episodes == 4 and m.perturb.pushes.body == "thorax"
    assert m.perturb.pushes.directions == perturb.DEFAULT_DIRECTIONS
    assert m.perturb.mass_scale == (0.9, 1.1) and m.perturb.friction_scale == (0.5, 1.5)


@pytest.mark.parametrize("edit,key", [
    ("pushes = { force = [300.0, 100.0] }", "module[0].pushes.force"),
    ("pushes = { force = [100.0, 1e9] }", "module[0].pushes.force[1]"),
    ("pushes = { force = [1.0, 2.0], body = \"tail\" }", "module[0].pushes.body"),
    ("pushes = { force = [1.0, 2.0], colour = 1 }", "module[0].pushes.colour"),
    ("pushes = { duration_s = 0.1 }", "module[0].pushes.force"),
    ("pushes = { force = [1.0, 2.0], count = 9 }", "module[0].pushes.count"),
    ("pushes = { force = [1.0, 2.0], count = 2, interval_s = 0.01 }", "module[0].pushes.interval_s"),
    ("pushes = { force = [1.0, 2.0], directions = [0, 90], direction_range = [0, 1] }", "module[0].pushes"),
    ("pushes = { force = [1.0, 2.0], directions = [nan] }", "module[0].pushes.directions[0]"),
    ("randomize = { mass_scale = [0.0, 1.0] }", "module[0].randomize.mass_scale[0]"),
    ("randomize = { gravity = [1.0, 2.0] }", "module[0].randomize.gravity"),
    ("episodes = 0", "module[0].episodes"),
    # pushes drawn as a game pushes (issue 25) and the validation episodes
    ('pushes = { impulse = [10.0, 20.0], force = [1.0, 2.0] }', "module[0].pushes"),
    ('pushes = { force = [1.0, 2.0], body = "thorax", bodies = ["pelvis"] }', "module[0].pushes"),
    ('pushes = { force = [1.0, 2.0], bodies = ["tail"] }', "module[0].pushes.bodies[0]"),
    ('pushes = { force = [1.0, 2.0], bodies = [] }', "module[0].pushes.bodies"),
    ('pushes = { impulse = [10.0, 20.0], duration_range_s = [0.0, 0.1] }', "module[0].pushes.duration_range_s[0]"),
    ('pushes = { impulse = [10.0, 20.0], duration_range_s = [0.2, 0.1] }', "module[0].pushes.duration_range_s"),
    ('pushes = { impulse = [10.0, 20.0], duration_s = 0.1, duration_range_s = [0.1, 0.2] }', "module[0].pushes"),
    ('pushes = { impulse = [10.0, 1e5], duration_range_s = [1e-6, 0.1] }', "module[0].pushes.impulse"),
    ('pushes = { impulse = [10.0, 20.0], duration_range_s = [0.1, 0.2], count = 2, interval_s = 0.15 }',
     "module[0].pushes.interval_s"),
    ("pushes = { force = [1.0, 2.0], start_s = [0.5, 1.0] }", "module[0].pushes.start_s"),  # duration_s 1: never acts
    ("pushes = { force = [1.0, 2.0], start_s = [0.2, 0.4], count = 3, interval_s = 0.3 }", "module[0].pushes.start_s"),
    ("validation_episodes = -1", "module[0].validation_episodes"),
    ("validation_episodes = 1.5", "module[0].validation_episodes"),
])
def test_bad_keys_are_refused_naming_file_and_key(tmp_path, edit, key):
    text = SPEC.replace("episodes = 4\n", "").replace(
        SPEC[SPEC.index("pushes ="):SPEC.index("\nrandomize")], "").replace(
        "randomize = { mass_scale = [0.9, 1.1], friction_scale = [0.5, 1.5] }", "") + edit + "\n"
    with pytest.raises(specmod.SpecError) as e:
        load(tmp_path, text)
    msg = str(e.value)
    assert "s.toml" in msg and key in msg and "\n" not in msg


def test_defaults_table_is_checked(tmp_path):
    text = SPEC.replace("population = 4", "population = 4\npushes = { force = [5.0, 1.0] }")
    with pytest.raises(specmod.SpecError, match=r"defaults.pushes.force"):
        load(tmp_path, text)


def test_draws_depend_on_seed_module_and_generation_only(tmp_path):
    m = load(tmp_path).modules[0]
    ids = {"thorax": 2}.__getitem__
    one = [perturb.describe(s) for s in perturb.draw(m.perturb, 4, 7, 0, 3, ids)]
    assert one == [perturb.describe(s) for s in perturb.draw(m.perturb, 4, 7, 0, 3, ids)]
    assert one != [perturb.describe(s) for s in perturb.draw(m.perturb, 4, 8, 0, 3, ids)]
    assert one != [perturb.describe(s) for s in perturb.draw(m.perturb, 4, 7, 0, 4, ids)]
    # episode k's j-th push faces directions[(k + j) % 4]; two pushes 0.3 s apart
    for k, d in enumerate(one):
        a, b = d["pushes"]
        assert b["start"] - a["start"] == pytest.approx(0.3) and a["end"] - a["start"] == pytest.approx(0.1)
        want = perturb.direction(perturb.DEFAULT_DIRECTIONS[k % 4])
        f = np.hypot(*a["force"][:2])
        assert a["force"][:2] == [f * want[0], f * want[1]]
        assert 0.9 <= d["mass_scale"] <= 1.1 and 0.5 <= d["friction_scale"] <= 1.5
    # the curriculum: in generation 0 of 4, both ends of [100, 300] N scaled by 1/4
    for g, (lo, hi) in ((0, (25.0, 75.0)), (3, (100.0, 300.0)), (9, (100.0, 300.0))):
        forces = [np.hypot(*p["force"][:2]) for s in perturb.draw(m.perturb, 64, 1, 0, g, ids)
                  for p in perturb.describe(s)["pushes"]]
        assert lo <= min(forces) < lo + 0.1 * (hi - lo) and hi - 0.1 * (hi - lo) < max(forces) <= hi
    assert [perturb.settled(m.perturb, g) for g in range(5)] == [False, False, False, True, True]


def test_perturbed_batch_is_bit_identical_across_threads_and_order(tmp_path):
    m = load(tmp_path).modules[0]
    ctl = controller.load(STANDING)
    sim = runtime.Simulator()
    ts = m.task.to_struct(ctl.output_names, sim.rest, sim.timestep)
    draws = perturb.draw(m.perturb, 4, 1, 0, 3, sim.body_id)
    nets = [ctl.net] * 4
    one = sim.evaluate(ts, nets, threads=1, perturbs=draws)
    two = sim.evaluate(ts, nets[::-1], threads=2, perturbs=draws[::-1])
    assert np.array_equal(one.fitness, two.fitness[::-1]) and np.array_equal(one.error, two.error[::-1])
    plain = sim.evaluate(ts, nets[:1])
    assert len(set(one.fitness.tolist())) == 4 and plain.fitness[0] not in one.fitness  # the draws matter
    # perturb.evaluate: the mean over episodes, in order
    agg = perturb.evaluate(sim, ts, [ctl.net, ctl.net], None, m.perturb, 4, 1, 0, 3, threads=2)
    want = (((one.fitness[0] + one.fitness[1]) + one.fitness[2]) + one.fitness[3]) / 4
    assert agg.fitness.tolist() == [want, want]


def test_a_training_episode_with_pushes_and_scales_is_the_harness_run_to_the_bit():
    """The same push (thorax, 180 N to the left for 0.1 s at 2 s) and model scales in a training
    episode of the shipped standing controller and in `ontogeny harness --push --mass-scale
    --friction-scale`: the same final state and figures, bit for bit."""
    ctl = controller.load(STANDING)
    b = harness.build(STANDING)
    sim = runtime.Simulator(b.tasks.model, passive_springs=b.tasks.passive_springs)
    ts = b.tasks.task.to_struct(ctl.output_names, sim.rest, sim.timestep)
    p = runtime.PerturbStruct()
    p.npush, p.mass_scale, p.friction_scale = 1, 1.1, 0.7
    q = p.push[0]
    q.body, q.start, q.end = sim.body_id("thorax"), 2.0, 2.0 + 0.1
    q.force[0], q.force[1], q.force[2] = 0.0, 180.0, 0.0
    res, qpos, qvel = sim.episode_state(ts, ctl.net, perturb=p)
    rep = harness.run_json(b, ["--duration", b.tasks.task.duration_s, "--stop-on-failure",
                               "--push", "thorax:180:0,1,0:2:0.1", "--mass-scale", "1.1", "--friction-scale", "0.7"])
    np.testing.assert_array_equal(np.array(rep["final_state"]["qpos"]), qpos)
    np.testing.assert_array_equal(np.array(rep["final_state"]["qvel"]), qvel)
    assert rep["episode"]["fitness"] == res.fitness[0]
    nominal, _, _ = sim.episode_state(ts, ctl.net)
    assert nominal.fitness[0] != res.fitness[0]


def test_harness_refuses_bad_scales(tmp_path):
    ctl = controller.load(STANDING)
    t = harness.tasks(ctl, STANDING)
    for bad in ("0", "-1", "nan", "1e9"):
        with pytest.raises(harness.HarnessError, match="--mass-scale"):
            harness.check_options(["--mass-scale", bad], ctl, t)
    harness.check_options(["--mass-scale", "1.1", "--friction-scale", "0.5"], ctl, t)


TINY_PUSHED = """
name = "tiny-pushed"
[defaults]
population = 6
max_generations = 3
duration_s = 0.6
[[module]]
name = "standing"
weights = { com = 1.0, feet = 1.0 }
threshold = 0.01
fail = ["com_low", "foot_high"]
episodes = 2
pushes = { force = [200.0, 600.0], ramp_generations = 2, start_s = [0.1, 0.2], duration_s = 0.1 }
randomize = { mass_scale = [0.8, 1.2] }
topology = { connect = ["tilt_forward", "spin_left", "bias"], inputs = ["tilt_forward", "spin_left", "sole_r_height", "bias"] }
"""


def test_training_with_pushes_is_deterministic_resumable_and_keeps_a_settled_best(tmp_path, monkeypatch):
    """Same seed, 1 or 2 threads, killed and resumed: the same controller. The threshold is met
    at once, yet training goes on until the pushes stop ramping up (generation 1), and the best
    genome is from a generation with the full pushes."""
    import json

    from ontogeny.core import contract
    from ontogeny.train import trainer as train

    spec_file = tmp_path / "tiny.toml"
    spec_file.write_text(TINY_PUSHED)
    a = train.Trainer(spec_file, tmp_path / "a", seed=3, threads=1, progress=False).run()
    b = train.Trainer(spec_file, tmp_path / "b", seed=3, threads=2, progress=False).run()
    assert a.hash == b.hash and a.net.ninput == contract.NINPUT and len(a.inputs) == contract.NINPUT
    meta = json.loads((tmp_path / "a" / "run.json").read_text())["modules"][0]
    assert meta["generations"] == 2 and meta["evaluations"] == 2 * 6 * 2  # stopped once settled; episodes count
    lines = [json.loads(x) for x in (tmp_path / "a" / "metrics.jsonl").read_text().splitlines()]
    assert a.modules[0]["fitness"] == lines[1]["best_fitness"]  # generation 1's best, not generation 0's

    # the first validation call, generation 0, then killed in generation 1
    run_killed(monkeypatch, lambda: train.Trainer(spec_file, tmp_path / "c", seed=3, threads=2, progress=False), at_call=3,
               every_call=True)
    c = train.Trainer(None, tmp_path / "c", threads=2, progress=False).run(resume=True)
    assert c.hash == a.hash
    again = controller.load(tmp_path / "a" / "controller.json")
    assert again.hash == a.hash and [i["name"] for i in again.inputs] == list(contract.INPUT_NAMES)


def test_the_recovery_controller_reads_15_inputs_and_the_harness_reproduces_training():
    """The shipped recovery controller (15 inputs): the harness's run of its top module's task is
    runtime_c's training rollout to the bit, and so is a pushed run of its recovery module."""
    from ontogeny.core import contract

    path = TRAINED_DIR / "recovery" / "controller.json"
    ctl = controller.load(path)
    assert ctl.net.ninput == contract.NINPUT
    assert any(ctl.net.link_src[k] >= contract.NINPUT_THESIS for k in range(ctl.net.nlink))  # it reads them
    b = harness.build(path)
    sim = runtime.Simulator(b.tasks.model, passive_springs=b.tasks.passive_springs)
    ts = b.tasks.task.to_struct(ctl.output_names, sim.rest, sim.timestep)
    p = runtime.PerturbStruct()
    p.npush, p.mass_scale, p.friction_scale = 1, 1.0, 1.0
    q = p.push[0]
    q.body, q.start, q.end = sim.body_id("thorax"), 1.0, 1.1
    q.force[0], q.force[1], q.force[2] = -300.0, 0.0, 0.0
    for perturbation, args in ((None, []), (p, ["--push", "thorax:300:-1,0,0:1:0.1"])):
        res, qpos, qvel = sim.episode_state(ts, ctl.net, perturb=perturbation)
        rep = harness.run_json(b, ["--duration", b.tasks.task.duration_s, "--stop-on-failure", *args])
        np.testing.assert_array_equal(np.array(rep["final_state"]["qpos"]), qpos)
        np.testing.assert_array_equal(np.array(rep["final_state"]["qvel"]), qvel)
        assert rep["episode"]["fitness"] == res.fitness[0]


GAME_PUSHES = 'pushes = { bodies = ["thorax", "pelvis"], direction_range = [0, 360], impulse = [10.0, 60.0], ' \
              'duration_range_s = [0.05, 0.2], start_s = [0.2, 0.4] }'


def test_pushes_drawn_as_a_game_pushes(tmp_path, monkeypatch):
    """impulse, duration_range_s and bodies (issue 25): each push draws its duration and body,
    its force is the drawn impulse over that duration; a spec without them draws as before."""
    text = SPEC.replace(SPEC[SPEC.index("pushes ="):SPEC.index("\nrandomize")], GAME_PUSHES)
    m = load(tmp_path, text).modules[0]
    p = m.perturb.pushes
    assert p.impulse and p.force == (10.0, 60.0) and p.duration_range_s == (0.05, 0.2) and p.bodies == ("thorax", "pelvis")
    ids = {"thorax": 3, "pelvis": 1}
    draws = perturb.draw(m.perturb, 64, 7, 0, 0, ids.get)
    seen_bodies, durations = set(), []
    for s in draws:
        q = s.push[0]
        d = q.end - q.start
        durations.append(d)
        impulse = float(np.hypot(q.force[0], q.force[1])) * d
        assert 0.05 <= d <= 0.2 and 10.0 - 1e-9 <= impulse <= 60.0 + 1e-9 and q.force[2] == 0.0
        seen_bodies.add(q.body)
    assert seen_bodies == {1, 3} and max(durations) - min(durations) > 0.1
    assert [perturb.describe(s) for s in draws] == [perturb.describe(s) for s in perturb.draw(m.perturb, 64, 7, 0, 0, ids.get)]
    # the old keys draw what they drew before the new ones existed: one force draw per push, no more
    old = load(tmp_path).modules[0]
    g = np.random.default_rng(np.random.SeedSequence([perturb.SEED_TAG, 5, 0, 9]))
    s = perturb.draw(old.perturb, 1, 5, 0, 9, ids.get)[0]
    mass, fric, start = g.uniform(0.9, 1.1), g.uniform(0.5, 1.5), g.uniform(0.2, 0.4)
    f0, f1 = g.uniform(100.0, 300.0), g.uniform(100.0, 300.0)
    assert (s.mass_scale, s.friction_scale, s.push[0].start) == (mass, fric, start)
    assert (s.push[0].force[0], s.push[1].force[1]) == (f0, f1)  # directions 0 and 90 degrees


def test_validation_draws_are_their_own_and_fixed(tmp_path):
    m = load(tmp_path).modules[0]
    ids = {"thorax": 3}.get
    a = [perturb.describe(s) for s in perturb.draw_validation(m.perturb, 8, 5, 0, ids)]
    assert a == [perturb.describe(s) for s in perturb.draw_validation(m.perturb, 8, 5, 0, ids)]
    assert a != [perturb.describe(s) for s in perturb.draw_validation(m.perturb, 8, 6, 0, ids)]
    for gen in range(6):  # no generation trains on them
        assert a[:4] != [perturb.describe(s) for s in perturb.draw(m.perturb, 4, 5, 0, gen, ids)]
    # at the full range from the start: the curriculum's first generation pushes at most a quarter
    top = max(abs(p["force"][0]) + abs(p["force"][1]) for d in a for p in d["pushes"])
    assert top > 300.0 / 4


def test_the_threshold_is_judged_on_the_validation_episodes(tmp_path):
    """validation_episodes: a generation's best that reaches the threshold on its own draws ends
    the module only if it does on the held-out ones too; the run records the figure."""
    import json

    from ontogeny.train import trainer as train

    easy = TINY_PUSHED.replace("threshold = 0.01", "threshold = 0.01\nvalidation_episodes = 3")
    spec_file = tmp_path / "v.toml"
    spec_file.write_text(easy)
    a = train.Trainer(spec_file, tmp_path / "a", seed=3, threads=2, progress=False).run()
    meta = json.loads((tmp_path / "a" / "run.json").read_text())["modules"][0]
    assert meta["reached"] and meta["validation_fraction"] >= 0.01
    assert meta["evaluations"] == 2 * 6 * 2 + 3  # two generations, then generation 1's best on the 3 (0 still ramps)
    assert a.modules[0]["validation_fraction"] == meta["validation_fraction"]
    lines = [json.loads(x) for x in (tmp_path / "a" / "metrics.jsonl").read_text().splitlines()]
    assert lines[-1]["validation_fraction"] == meta["validation_fraction"]
    hard = TINY_PUSHED.replace("threshold = 0.01", "threshold = 0.999\nvalidation_episodes = 3")
    spec_file.write_text(hard)
    b = train.Trainer(spec_file, tmp_path / "b", seed=3, threads=2, progress=False).run()
    meta = json.loads((tmp_path / "b" / "run.json").read_text())["modules"][0]
    assert not meta["reached"] and meta["generations"] == 3  # the budget, not the threshold
    assert b.modules[0]["reached"] is False
