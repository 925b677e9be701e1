"""runtime_c: interpreter, PD, objectives, state machine, batch determinism and faults."""

import ctypes as ct
import math
import random

import neat
import numpy as np
import pytest

from conftest import merged, random_genome
from ontogeny.core import contract, network, runtime
from ontogeny.train import task

L = runtime.lib


def test_struct_layouts_match_c():
    for i, cls in enumerate(runtime.STRUCTS):
        assert ct.sizeof(cls) == L().ont_api_sizeof(i), cls.__name__


def test_input_names_match_c():
    assert L().ont_api_ninput() == contract.NINPUT
    assert tuple(L().ont_api_input_name(i).decode() for i in range(contract.NINPUT)) == contract.INPUT_NAMES


# --- the interpreter --------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(12))
def test_interpreter_equals_neat_python(growth_config, seed):
    genome = random_genome(growth_config, seed)
    ref = neat.nn.FeedForwardNetwork.create(genome, growth_config)
    net = merged(growth_config, [genome])
    assert net.nhidden > 0 or seed % 3  # most of these grow hidden nodes
    rng = np.random.default_rng(seed)
    for _ in range(20):
        x = rng.normal(0, 2, contract.NINPUT_THESIS)
        want = np.array(ref.activate(list(x)))
        got_c = runtime.net_eval(net, x)
        got_py = np.array(network.evaluate(net, x))
        np.testing.assert_allclose(got_c, want, rtol=0, atol=1e-12)
        assert np.array_equal(got_c, got_py)  # Python reference and C: the same bits


def test_some_random_genomes_have_hidden_nodes(growth_config):
    sizes = [merged(growth_config, [random_genome(growth_config, s)]).nhidden for s in range(12)]
    assert max(sizes) >= 3


def test_sigmoid_is_eq_2_1():
    for x in (-100.0, -1.0, -0.1, 0.0, 0.05, 1.0, 100.0):
        want = 1.0 / (1.0 + math.exp(-max(-60.0, min(60.0, 4.924273 * x))))
        assert L().ont_sigmoid(x) == contract.sigmoid(x) == want
    assert L().ont_sigmoid(0.0) == 0.5


def test_module_mask_equals_removing_links(growth_config):
    a, b, c = (random_genome(growth_config, s) for s in (101, 102, 103))
    full = merged(growth_config, [a, b, c])
    x = np.linspace(-1, 1, contract.NINPUT_THESIS)
    for mask in range(8):
        kept = [(i, g) for i, g in enumerate((a, b, c)) if mask >> i & 1]
        gc = growth_config.genome_config
        sub = network.merge(kept, gc.input_keys, gc.output_keys)
        np.testing.assert_allclose(runtime.net_eval(full, x, mask), runtime.net_eval(sub, x), rtol=0, atol=1e-15)


def test_outputs_sum_contributions_of_modules(growth_config):
    """With direct input->output links only, an output's pre-activation is the sum over modules."""
    cfg = growth_config
    gs = []
    for s in (7, 8):
        random_genome(cfg, s, mutations=0)  # sets up the innovation tracker
        random.seed(s)
        g = cfg.genome_type(s)
        g.configure_new(cfg.genome_config)  # partial_direct: input->output links only
        gs.append(g)
    net = merged(cfg, gs)
    x = np.linspace(-0.5, 0.5, contract.NINPUT_THESIS)
    logit = lambda p: np.log(p / (1 - p)) / contract.SIGMOID_SLOPE  # noqa: E731
    both = logit(runtime.net_eval(net, x, 0b11))
    parts = logit(runtime.net_eval(net, x, 0b01)) + logit(runtime.net_eval(net, x, 0b10))
    np.testing.assert_allclose(both, parts, atol=1e-9)


def test_hidden_keys_of_modules_do_not_collide(growth_config):
    g = random_genome(growth_config, 5)
    net = merged(growth_config, [g, g])  # the same genome twice: the same hidden keys
    one = merged(growth_config, [g])
    assert net.nhidden == 2 * one.nhidden


def _flat(first, src, w, mod, outs, ninput=2):
    return network.FlatNet(ninput, len(outs), np.array(first, np.int32), np.array(src, np.int32),
                           np.array(w, np.float64), np.array(mod, np.int32), np.array(outs, np.int32))


@pytest.mark.parametrize("net,code,fragment", [
    (_flat([0, 1, 2], [3, 0], [1.0, 1.0], [0, 0], [2, 3]), 3, "cycle"),  # node 2 reads node 3
    (_flat([0, 1, 2], [0, -1], [1.0, 1.0], [0, 0], [2, 3]), 3, "out of range"),
    (_flat([0, 1, 2], [0, 1], [1.0, math.nan], [0, 0], [2, 3]), 4, "not finite"),
    (_flat([0, 1, 2], [0, 1], [1.0, 1.0], [0, 40], [2, 3]), 5, "module"),
    (_flat([0, 1, 2], [0, 1], [1.0, 1.0], [0, 0], [2, 2]), 6, "repeated"),
    (_flat([0, 2, 1], [0, 1], [1.0, 1.0], [0, 0], [2, 3]), 2, "first_link"),
])
def test_malformed_networks_are_refused(net, code, fragment):
    got, message, _ = runtime.net_check(net)
    assert got == code, message
    with pytest.raises(network.NetworkError, match=fragment):
        net.check()


def test_merge_refuses_a_cycle(growth_config):
    g = random_genome(growth_config, 1, mutations=0)
    g.connections.clear()
    cg = growth_config.genome_config
    g.nodes.setdefault(100, g.create_node(cg, 100))
    for n, (a, b) in enumerate(((0, 100), (100, 1), (1, 0))):  # output 0 -> hidden -> output 1 -> 0
        conn = g.create_connection(cg, a, b, innovation=10_000 + n)
        conn.weight = 1.0
        g.connections[(a, b)] = conn
    with pytest.raises(network.NetworkError, match="cycle"):
        network.merge([(0, g)], cg.input_keys, cg.output_keys)


# --- PD and the output mapping ------------------------------------------------------------

def test_pd_matches_eq_3_2_and_clamps():
    rng = np.random.default_rng(0)
    for _ in range(200):
        kp, theta_d, theta, dtheta = rng.uniform(0, 1000), *rng.normal(0, 0.5, 3)
        kv = 2 * math.sqrt(kp)
        want = max(-200.0, min(200.0, kp * (theta_d - theta) - kv * dtheta))
        assert L().ont_api_pd(kp, kv, theta_d, theta, dtheta, 200.0) == want == contract.pd(kp, kv, theta_d, theta, dtheta)
    assert L().ont_api_pd(1000, 63, 1.0, -1.0, 0.0, 200.0) == 200.0
    assert L().ont_api_pd(1000, 63, -1.0, 1.0, 0.0, 200.0) == -200.0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_pd_non_finite_gives_zero_torque(bad):
    for args in ((500, 44, bad, 0.0, 0.0), (500, 44, 0.0, bad, 0.0), (500, 44, 0.0, 0.0, bad)):
        assert L().ont_api_pd(*args, 200.0) == 0.0 == contract.pd(*args)


def test_output_mapping_covers_the_range_linearly():
    lo, hi = -0.5, 2.0
    for s, want in ((0.0, lo), (0.5, 0.75), (1.0, hi), (0.25, 0.125)):
        got = L().ont_api_output_to_angle(s, lo, hi)
        assert got == pytest.approx(want, abs=1e-15) and got == contract.output_to_angle(s, lo, hi)


# --- objectives, termination and the reaching state machine on hand-made frames ----------

class Objectives:
    """Drive ont_objectives directly with hand-made frames."""

    def __init__(self, t: task.Task, ndof=4, rest_hand=(0.0, -0.2, -0.2)):
        self.ndof = ndof
        self.struct = t.to_struct([f"hip_r_d{k}" for k in range(ndof)], [0.0] * ndof)
        self.o = runtime.ObjectivesStruct()
        L().ont_objectives_reset(ct.byref(self.o), ct.byref(self.struct), (ct.c_double * 3)(*rest_hand))

    def frame(self, theta=None, com=(0.0, 0.0, 0.0), feet=(0.0, 0.0), apart=0.2, hand=(0.0, -0.2, -0.2), arm=0.0):
        f = runtime.FrameStruct()
        for j, v in enumerate(theta if theta is not None else [0.0] * self.ndof):
            f.theta[j] = v
        f.com_offset[0], f.com_offset[1], f.com_height_error = com
        f.foot_height[0], f.foot_height[1] = feet
        f.feet_apart, f.arm_penetration = apart, arm
        for k in range(3):
            f.hand[k] = hand[k]
        return L().ont_objectives_frame(ct.byref(self.o), ct.byref(f))

    def finish(self, reason=0):
        return L().ont_objectives_finish(ct.byref(self.o), reason).contents


def small_task(**kw):
    base = dict(duration_s=0.1, physics_hz=100.0, control_hz=100.0)  # 10 frames
    base.update(kw)
    return task.Task(**base)


def test_rest_pose_errors_are_normalised_means():
    ob = Objectives(small_task(weights={"rest": 3.0, "rest_end": 1.0}))
    for k in range(10):
        ob.frame(theta=[0.1 * (k % 2), 0.0, 0.0, 0.0])  # error 0.1 rad on one DoF every other frame
    r = ob.finish()
    # mean over frames of mean over 4 DoF of e^2 / 0.1^2: (5 frames * 1/4) / 10
    assert r.error[0] == pytest.approx(0.125)
    assert r.error[1] == pytest.approx(0.25)  # last frame (k = 9): 0.1 rad on one of 4 DoF
    assert r.fitness == pytest.approx(100 * (1 + 3 / 1.125) * (1 + 1 / 1.25))
    assert r.fitness_max == 800.0 and r.frames == r.frames_target == 10 and r.reason == 0


def test_end_state_com_and_feet():
    ob = Objectives(small_task(weights={"com": 1.0, "feet": 1.0}))
    for _ in range(9):
        ob.frame(com=(0.5, 0.5, 0.5), feet=(0.5, 0.5))  # only the last frame counts
    ob.frame(com=(0.03, -0.04, 0.0), feet=(0.02, 0.0))
    r = ob.finish()
    assert r.error[2] == pytest.approx(1.0)  # 0.05 m from target / 0.05 m
    assert r.error[3] == pytest.approx(1.0)  # 0.02 m sole / 0.02 m
    assert r.fitness == pytest.approx(100 * 1.5 * 1.5)


@pytest.mark.parametrize("rule,frame,reason", [
    ("com_low", dict(com=(0, 0, -0.21)), 2),
    ("foot_high", dict(feet=(0.0, 0.21)), 3),
    ("feet_apart", dict(apart=0.51), 4),
    ("arm", dict(arm=0.03), 5),
])
def test_termination_rules(rule, frame, reason):
    ob = Objectives(small_task(weights={"rest": 1.0}, fail=(rule,)))
    assert ob.frame() == 0 and ob.frame() == 0
    near = {k: tuple(0.95 * x for x in v) if isinstance(v, tuple) else 0.95 * v for k, v in frame.items()}
    if rule != "arm":
        assert ob.frame(**near) == 0  # just inside the limit goes on
    assert ob.frame(**frame) == reason
    r = ob.finish(reason)
    assert r.frames == (3 if rule != "arm" else 2) and r.reason == reason
    assert r.fitness == pytest.approx(100 * r.frames / 10 * (1 + 1 / (1 + r.error[0])))


def test_rule_off_does_not_terminate():
    ob = Objectives(small_task(weights={"rest": 1.0}, fail=()))
    assert ob.frame(com=(0, 0, -1.0), feet=(1.0, 1.0), apart=3.0, arm=1.0) == 0


def test_pose_limit_is_on_the_raw_sum():
    ob = Objectives(small_task(weights={"rest": 1.0}, fail=("pose",), pose_limit=1.0))
    assert ob.frame(theta=[0.5, 0.5, 0.0, 0.0]) == 0  # 0.5
    assert ob.frame(theta=[0.5, 0.5, 0.0, 0.0]) == 0  # 1.0, not over
    assert ob.frame(theta=[0.1, 0.0, 0.0, 0.0]) == 1  # 1.01 > 1


def test_reaching_state_machine_toggles_and_counts_bonus():
    t = small_task(duration_s=1.0, weights={"reach": 2.0}, reach=True, reach_hold_s=0.03,
                   reach_offset=(0.3, 0.0, 0.3), reach_tol=0.05, fail=())
    rest, goal = (0.0, -0.2, -0.2), (0.3, -0.2, 0.1)
    ob = Objectives(t, rest_hand=rest)
    seen = []
    for k in range(3):  # at rest for 3 frames: toggles to reaching, no bonus for the first rest
        ob.frame(hand=rest)
        seen.append(L().ont_objectives_reach_input(ct.byref(ob.o)))
    assert seen == [0.0, 0.0, 1.0]
    for _ in range(2):
        ob.frame(hand=goal)  # not held long enough yet
    assert ob.o.result.reaches == 0 and ob.o.state == 1
    ob.frame(hand=goal)
    assert ob.o.result.reaches == 1 and ob.o.state == 0
    for _ in range(3):
        ob.frame(hand=rest)
    assert ob.o.result.returns == 1 and ob.o.state == 1
    for _ in range(5):
        ob.frame(hand=(0.1, -0.2, 0.0))  # somewhere between: no toggle
    assert ob.o.state == 1 and ob.o.result.reaches == 1
    r = ob.finish()
    assert (r.reaches, r.returns) == (1, 1)
    frames = 100
    assert r.fitness_max == pytest.approx(100 * 3 + 100 * frames / 3)
    assert r.fitness == pytest.approx(100 * (14 / frames) * (1 + 2 / (1 + r.error[4])) + 200)


def test_right_arm_left_out_of_the_pose_while_reaching():
    t = small_task(weights={"rest": 1.0}, reach=True, reach_hold_s=0.01, reach_tol=10.0, fail=())
    ob = Objectives(t)  # DoF named hip_r_*: not the right arm
    ob2_struct = t.to_struct(["shoulder_r_flexion", "hip_r_flexion"], [0.0, 0.0])
    assert list(ob2_struct.reach_dof[:2]) == [1, 0]
    assert list(ob.struct.reach_dof[:4]) == [0, 0, 0, 0]


# --- episodes and batches -----------------------------------------------------------------

def test_task_validation(dof_names, sim):
    with pytest.raises(ValueError, match="divide"):
        task.Task(control_hz=300.0).to_struct(dof_names, sim.rest, sim.timestep)
    with pytest.raises(ValueError, match="timestep"):
        task.Task(physics_hz=1000.0, control_hz=100.0).to_struct(dof_names, sim.rest, sim.timestep)
    with pytest.raises(ValueError, match="unknown objective"):
        task.Task(weights={"balance": 1.0}).to_struct(dof_names, sim.rest)
    bad = task.Task().to_struct(dof_names[:-1], sim.rest[:-1])
    with pytest.raises(runtime.RuntimeError_, match="DoF"):
        sim.evaluate(bad, [])


def population(growth_config, n, seed=0):
    return [merged(growth_config, [random_genome(growth_config, seed + i, mutations=5)]) for i in range(n)]


@pytest.fixture(scope="module")
def io_config():
    from ontogeny.train import neat_config
    return neat_config.make_config({"DefaultGenome": {
        "initial_connection": "partial_direct 0.5", "node_add_prob": 0.3, "conn_add_prob": 0.5,
        "weight_init_stdev": 0.3}})


def test_batch_is_bit_identical_across_threads_and_order(sim, dof_names, io_config):
    t = task.standing()
    t.duration_s = 1.0
    ts = t.to_struct(dof_names, sim.rest, sim.timestep)
    nets = population(io_config, 8)
    one = sim.evaluate(ts, nets, threads=1)
    two = sim.evaluate(ts, nets, threads=2)
    perm = np.random.default_rng(3).permutation(len(nets))
    shuffled = sim.evaluate(ts, [nets[i] for i in perm], threads=2)
    assert np.array_equal(one.fitness, two.fitness) and np.array_equal(one.error, two.error)
    assert np.array_equal(one.fitness[perm], shuffled.fitness)
    assert len(set(one.fitness.tolist())) > 1  # the networks really differ


def test_bad_network_and_divergence_end_only_that_individual(sim, dof_names, io_config, tmp_path):
    t = task.posing()
    t.duration_s = 0.5
    good = population(io_config, 2, seed=40)
    bad = network.FlatNet(7, 27, np.zeros(28, np.int32), np.zeros(0, np.int32), np.zeros(0),
                          np.zeros(0, np.int32), np.arange(6, 33, dtype=np.int32))  # an output is an input
    ts = t.to_struct(dof_names, sim.rest, sim.timestep)
    alone = sim.evaluate(ts, good, threads=2)
    mixed = sim.evaluate(ts, [good[0], bad, good[1]], threads=2)
    assert mixed.reason_names()[1] == "bad_network" and mixed.fitness[1] == 0.0
    assert np.array_equal(mixed.fitness[[0, 2]], alone.fitness)

    # absurd gains with the motors unclamped make the explicit PD blow up
    from ontogeny.core.paths import DEFAULT_MODEL
    xml = DEFAULT_MODEL.read_text().replace('ctrlrange="-200 200" forcerange="-200 200"', 'ctrllimited="false"')
    unclamped = tmp_path / "unclamped.xml"
    unclamped.write_text(xml)
    wild_sim = runtime.Simulator(unclamped)
    wild = task.posing()
    wild.duration_s, wild.kp, wild.tau_max, wild.fail = 0.5, {k: 1e9 for k in contract.DEFAULT_KP}, 1e12, ()
    r = wild_sim.evaluate(wild.to_struct(dof_names, sim.rest, sim.timestep), good + [bad], threads=2)
    assert r.reason_names() == ["diverged", "diverged", "bad_network"] and np.all(r.fitness == 0.0)


def test_rest_pose_without_feedback_topples(sim, dof_names):
    """The experiment stays meaningful: PD alone holding the rest pose falls within seconds."""
    pose = network.pose_net(sim.lo, sim.hi, sim.rest, contract.NINPUT, contract.INPUT_NAMES.index("bias"))
    t = task.standing()
    t.duration_s = 10.0
    r = sim.evaluate(t.to_struct(dof_names, sim.rest, sim.timestep), [pose])
    assert r.reason_names() == ["com_low"]
    assert 2.0 < r.frames[0] / t.control_hz < 8.0
    posing = task.posing()  # while it stands, the pose is held to within a hundredth of the scale
    posing.duration_s = 2.0
    r = sim.evaluate(posing.to_struct(dof_names, sim.rest, sim.timestep), [pose])
    assert r.reason_names() == ["done"] and r.fraction[0] > 0.98


def test_new_networks_start_mid_sigmoid(sim, dof_names):
    """The saturation trap: with the initial weight spread of Table A.3 as retuned (0.05) and
    inputs scaled to order one, a new network's outputs sit near the middle of the sigmoid
    (mid-range targets); with a spread of 0.3 many saturate toward the joint limits."""
    from ontogeny.train import neat_thesis, spec as specmod, trainer as train

    module = specmod.load("standing").module("standing")
    config, _ = train.module_config(module, 32)
    rng = np.random.default_rng(0)
    standing_inputs = rng.normal(0, 1, (50, contract.NINPUT_THESIS))  # what a wobbling character feeds in
    standing_inputs[:, 5], standing_inputs[:, 6] = 0.0, 1.0

    def spread(sigma):
        nets = []
        for seed in range(16):
            g = random_genome(config, seed, mutations=0)  # empty genome; add the balance links
            g.connections.clear()
            for i in config.genome_config.input_keys[:5]:
                for o in config.genome_config.output_keys:
                    g.add_connection(config.genome_config, i, o, rng.normal(0, sigma), True, innovation=1000 + 100 * i + o)
            nets.append(merged(config, [g]))
        s = np.array([runtime.net_eval(n, x) for n in nets for x in standing_inputs])
        return np.mean(np.abs(s - 0.5) > 0.4)  # share of outputs within 10 % of a limit

    assert neat_thesis.THESIS_PARAMS["weight_init_stdev"] == 0.05
    assert spread(0.05) < 0.01
    assert spread(0.3) > 0.2


def test_episode_state_matches_batch(sim, dof_names, io_config):
    t = task.standing()
    t.duration_s = 0.5
    ts = t.to_struct(dof_names, sim.rest, sim.timestep)
    net = population(io_config, 1, seed=77)[0]
    r, qpos, qvel = sim.episode_state(ts, net)
    assert r.fitness[0] == sim.evaluate(ts, [net]).fitness[0]
    assert np.isfinite(qpos).all() and qpos.shape == (34,)
