"""Optimizers per module (NEAT, CMA-ES) and analytic start genomes: the spec keys refuse bad
values, the rest-pose genome poses, a CMA-ES module trains under a NEAT one, merges into
controller.json and resumes bit for bit."""

import json
import math

import numpy as np
import pytest
from conftest import run_killed

from ontogeny.core import contract, controller, model, runtime
from ontogeny.train import seeds, trainer as train
from ontogeny.train import spec as specmod

BASE = '''
name = "t"
[[module]]
name = "posing"
weights = { rest = 3.0 }
threshold = 0.95
'''


@pytest.mark.parametrize("extra,fragment", [
    ("optimizer = 'pso'\n", r"key 'module\[0\].optimizer' should be one of neat, cma, stepper, walker, stopper, got 'pso'"),
    ("optimizer = 3\n", r"key 'module\[0\].optimizer' should be a string"),
    ("optimizer = 'cma'\ncma = { sigma0 = -0.1 }\n", r"key 'module\[0\].cma.sigma0' should be a finite number > 0"),
    ("optimizer = 'cma'\ncma = { sigma0 = nan }\n", r"key 'module\[0\].cma.sigma0' should be a finite number"),
    ("optimizer = 'cma'\ncma = { sigma0 = true }\n", r"key 'module\[0\].cma.sigma0' should be a finite number"),
    ("optimizer = 'cma'\ncma = { population = 1 }\n", r"key 'module\[0\].cma.population' should be an integer in 2..100000"),
    ("optimizer = 'cma'\ncma = { population = 19.0 }\n", r"key 'module\[0\].cma.population' should be an integer"),
    ("optimizer = 'cma'\ncma = { popsize = 19 }\n", r"unknown key 'module\[0\].cma.popsize'"),
    ("cma = { sigma0 = 0.1 }\n", r"key 'module\[0\].cma' is set but the module's optimizer is not 'cma'"),
    ("optimizer = 'cma'\ntopology = { connect = 'none' }\n", r"key 'module\[0\].optimizer' 'cma' evolves"),
    ("start = 'rest'\n", r"key 'module\[0\].start' should be one of random, rest_pose, reach_pose, step_prior, got 'rest'"),
    ("start = 'rest_pose'\ntopology = { connect = 'balance' }\n", r"key 'module\[0\].start' 'rest_pose' sets bias links"),
])
def test_bad_optimizer_and_start_keys_name_file_and_key(tmp_path, extra, fragment):
    p = tmp_path / "spec.toml"
    p.write_text(BASE + extra)
    with pytest.raises(specmod.SpecError, match=fragment) as err:
        specmod.load(p)
    assert str(err.value).startswith(f"{p}: ") and "\n" not in str(err.value)


def test_rest_pose_on_a_module_that_builds_on_another_is_refused(tmp_path):
    p = tmp_path / "spec.toml"
    p.write_text(BASE + "topology = { connect = ['bias'] }\n[[module]]\nname = 'standing'\nbuilds_on = ['posing']\n"
                 "weights = { com = 1.0 }\nthreshold = 0.9\nstart = 'rest_pose'\ntopology = { connect = ['bias'] }\n")
    with pytest.raises(specmod.SpecError, match=r"module\[1\].start' 'rest_pose' is for a module that builds on nothing"):
        specmod.load(p)


@pytest.mark.parametrize("extra, fragment", [
    ("reach = true\ntopology = { connect = ['bias'] }\n", r"'reach_pose' sets the links from the reach input"),
    ("topology = { connect = ['reach'] }\n", r"'reach_pose' is for a reaching module \(reach = true\)"),
])
def test_bad_reach_pose_starts_are_refused(tmp_path, extra, fragment):
    p = tmp_path / "spec.toml"
    p.write_text(BASE + "topology = { connect = ['bias'] }\n[[module]]\nname = 'reaching'\nbuilds_on = ['posing']\n"
                 "weights = { com = 1.0 }\nthreshold = 0.5\nstart = 'reach_pose'\n" + extra)
    with pytest.raises(specmod.SpecError, match=r"module\[1\].start' " + fragment):
        specmod.load(p)


def test_reach_pose_on_a_module_that_builds_on_nothing_is_refused(tmp_path):
    p = tmp_path / "spec.toml"
    p.write_text(BASE.replace("name = 'posing'", "name = 'reaching'") + "reach = true\nstart = 'reach_pose'\n"
                 "topology = { connect = ['reach', 'bias'] }\n")
    with pytest.raises(specmod.SpecError, match=r"'reach_pose' moves the arm from the rest pose"):
        specmod.load(p)


def test_reach_pose_puts_the_hand_on_the_reach_goal_and_holds_it_against_gravity():
    """The arm pose is MuJoCo's: the hand site within 5 mm of rest + offset (heading frame = world
    at the rest keyframe); each target adds qfrc_bias / kp there; only the named DoF move."""
    import mujoco

    m = model.load()
    dofs = model.describe(m).dofs
    names = [d.name for d in dofs]
    arm = [names.index(n) for n in ("shoulder_r_flexion", "shoulder_r_adduction", "shoulder_r_rotation", "elbow_r_flexion")]
    kp = [contract.default_kp(n) for n in names]
    offset = (0.45, 0.0, 0.19)
    pose = seeds.reach_pose_angles(m, dofs, arm, offset, kp, hold_under_gravity=False)
    held = seeds.reach_pose_angles(m, dofs, arm, offset, kp)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    rest_hand = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "hand_r")].copy()
    rest = [float(d.qpos[x.qpos]) for x in dofs]
    for o, x in enumerate(dofs):
        d.qpos[x.qpos] = pose[o]
    mujoco.mj_forward(m, d)
    hand = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "hand_r")]
    assert np.linalg.norm(hand - (rest_hand + np.array(offset))) < 0.005
    assert [o for o in range(len(dofs)) if pose[o] != rest[o]] and all(o in arm for o in range(len(dofs)) if pose[o] != rest[o])
    for o in arm:
        assert held[o] - pose[o] == pytest.approx(d.qfrc_bias[dofs[o].dof] / kp[o], abs=1e-12)
    assert held[arm[0]] - pose[arm[0]] > 0.005  # the arm out front sags: its shoulder target is raised
    weights = seeds.start_weights("reach_pose", [(-7, o) for o in arm] + [(-1, o) for o in arm],
                                  {"bias": -1, "reach": -7}, [x.lo for x in dofs], rest, [x.hi for x in dofs], held)
    for o in arm:  # the reach input at 1 moves the output from rest to the held target
        s = contract.sigmoid(seeds.rest_pose_weight(dofs[o].lo, rest[o], dofs[o].hi) + weights[(-7, o)])
        assert contract.output_to_angle(s, dofs[o].lo, dofs[o].hi) == pytest.approx(held[o], abs=1e-9)
        assert weights[(-1, o)] == 0.0


def test_optimizer_keys_parse():
    p = specmod.from_dict({"name": "t", "module": [{"name": "posing", "weights": {"rest": 1.0}, "threshold": 0.9,
                                                    "optimizer": "cma", "cma": {"sigma0": 1, "population": 9},
                                                    "start": "rest_pose", "topology": {"connect": ["bias"]}}]}, "x.toml")
    (m,) = p.modules
    assert (m.optimizer, m.cma, m.start) == ("cma", {"sigma0": 1.0, "population": 9}, "rest_pose")
    (d,) = specmod.load("reaching-thesis").modules[:1]
    assert (d.optimizer, d.start) == ("neat", "random")
    (seeded,) = specmod.load("standing").modules[:1]
    assert (seeded.optimizer, seeded.start) == ("neat", "rest_pose")


def test_rest_pose_weights_put_every_target_at_its_rest_angle():
    m = model.load()
    dofs = model.describe(m).dofs
    rest = runtime.Simulator().rest
    for o, d in enumerate(dofs):
        w = seeds.rest_pose_weight(d.lo, rest[o], d.hi)
        angle = contract.output_to_angle(contract.sigmoid(w), d.lo, d.hi)
        frac = (rest[o] - d.lo) / (d.hi - d.lo)
        if seeds.REST_CLIP < frac < 1 - seeds.REST_CLIP:
            assert math.isclose(angle, rest[o], abs_tol=1e-9), d.name
        else:  # a rest angle at a range end: clipped to within 0.1 % of the range
            assert abs(angle - rest[o]) <= seeds.REST_CLIP * (d.hi - d.lo) + 1e-12, d.name
    assert abs(seeds.rest_pose_weight(0.0, 0.0, 1.0)) < 1.41  # clipped, finite


SEEDED = '''
name = "seeded"
[defaults]
population = 6
max_generations = 3
scales = { rest = 0.2, rest_end = 0.2 }
[[module]]
name = "posing"
start = "rest_pose"
topology = { connect = ["bias"] }
weights = { rest = 3.0, rest_end = 1.0 }
threshold = 0.95
fail = ["pose"]
duration_s = 2.0
'''


@pytest.mark.parametrize("optimizer", ["neat", "cma"])
def test_rest_pose_start_reaches_posing_threshold_in_its_first_generation(tmp_path, optimizer):
    """Posing's own task (Table 4.1 weights, 2 s) from the analytic genome: NEAT's first genome is
    it exactly, CMA-ES samples around it; either way generation 0 reaches the threshold."""
    text = SEEDED + ("optimizer = 'cma'\ncma = { sigma0 = 0.001, population = 6 }\n" if optimizer == "cma" else "")
    p = tmp_path / "s.toml"
    p.write_text(text)
    ctl = train.Trainer(p, tmp_path / "run", seed=2, threads=2, progress=False).run()
    (posing,) = ctl.modules
    assert posing["reached"] and posing["generations"] == 1 and posing["evaluations"] == 6
    assert posing["optimizer"] == optimizer
    if optimizer == "neat":
        assert posing["fraction"] > 0.999


TINY_MIXED = '''
name = "mixed"
[defaults]
population = 8
max_generations = 4
duration_s = 0.3
scales = { rest = 0.2, rest_end = 0.2 }
[[module]]
name = "posing"
optimizer = "cma"
cma = { population = 6 }
topology = { connect = ["bias"] }
weights = { rest = 3.0, rest_end = 1.0 }
threshold = 0.999
fail = ["pose"]
[[module]]
name = "standing"
builds_on = ["posing"]
weights = { rest = 1.0, com = 1.0, feet = 1.0 }
threshold = 0.999
fail = ["com_low", "foot_high", "feet_apart"]
'''


def lines(run):
    return [(d["module"], d["generation"], d["best_fitness"], d["mean_fitness"], d["species"], d["sigma"])
            for d in map(json.loads, (run / "metrics.jsonl").read_text().splitlines())]


def test_cma_posing_under_neat_standing_merges_and_resumes_bit_identically(tmp_path, monkeypatch):
    p = tmp_path / "mixed.toml"
    p.write_text(TINY_MIXED)
    a = train.Trainer(p, tmp_path / "a", seed=4, threads=2, progress=False).run()
    assert [m["optimizer"] for m in a.modules] == ["cma", "neat"]
    assert [m["population"] for m in a.modules] == [6, 8] and a.modules[0]["evaluations"] == 24
    (posing, standing) = a.modules
    assert posing["links"] == 27 and posing["hidden"] == 0  # the initial topology, fixed
    rows = lines(tmp_path / "a")
    assert all(r[4] == 1 and r[5] > 0 for r in rows[:4]) and all(r[5] is None for r in rows[4:])
    loaded = controller.load(tmp_path / "a" / "controller.json")
    assert loaded.hash == a.hash and loaded.module_names == ["posing", "standing"]
    # the recorded fitness of the CMA-ES module re-evaluates from the controller file alone
    sim = runtime.Simulator()
    hier = specmod.load(p)
    task = hier.module("posing").task.to_struct(loaded.output_names, sim.rest, sim.timestep)
    r = sim.evaluate(task, [loaded.net], masks=[loaded.mask_of(["posing"])])
    assert r.fitness[0] == posing["fitness"]

    b = train.Trainer(p, tmp_path / "b", seed=4, threads=1, progress=False).run()
    assert b.hash == a.hash
    assert train.Trainer(p, tmp_path / "c", seed=5, threads=2, progress=False).run().hash != a.hash

    # killed inside the CMA-ES module
    run_killed(monkeypatch, lambda: train.Trainer(p, tmp_path / "d", seed=4, threads=2, progress=False), at_call=3)
    np.random.seed(12345)  # another process's NumPy state: the checkpoint's must win
    d = train.Trainer(None, tmp_path / "d", threads=2, progress=False).run(resume=True)
    assert d.hash == a.hash and lines(tmp_path / "d") == lines(tmp_path / "a")


def test_default_reaching_starts_posing_from_rest_pose_and_the_thesis_spec_from_scratch():
    seeded, thesis = specmod.load("reaching"), specmod.load("reaching-thesis")
    assert [m.start for m in seeded.modules] == ["rest_pose", "random", "random"]
    assert [m.start for m in thesis.modules] == ["random"] * 3
    for a, b in zip(seeded.modules, thesis.modules):  # otherwise the same hierarchy
        assert (a.name, a.task, a.threshold, a.population, a.neat) == (b.name, b.task, b.threshold, b.population, b.neat)
