"""The hand-made stepping prior (hierarchies/recovery/stepping.py) and network.append_module: the weights
do what the module's docstring says, the rest of the network is untouched, and on the shipped
recovery controller it steps through forward pushes that fell recovery alone (README "Push
recovery", "A stepping prior")."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_same_outputs

from ontogeny.core import contract, controller, network, runtime
from ontogeny.harness import driver as harness
from ontogeny.recovery import stepping
from ontogeny.core.paths import DEFAULT_MODEL, REPO_DIR, TRAINED_DIR

RECOVERY = TRAINED_DIR / "recovery" / "controller.json"
DOCS = REPO_DIR / "docs" / "stepping-prior" / "controller.json"
IN = {name: i for i, name in enumerate(contract.INPUT_NAMES)}


@pytest.fixture(scope="module")
def recovery():
    return controller.load(RECOVERY)


def _rest_net(ctl):
    """The recovery controller's joints held at their rest angles by bias links alone (module 0)."""
    lo, rest, hi = ([o[k] for o in ctl.outputs] for k in ("lo", "rest", "hi"))
    return network.pose_net(lo, hi, rest, contract.NINPUT, IN["bias"])


def _angles(ctl, net, **inputs):
    x = np.zeros(contract.NINPUT)
    x[IN["bias"]] = 1.0
    for name, value in inputs.items():
        x[IN[name]] = value
    out = network.evaluate(net, x)
    return {o["name"]: contract.output_to_angle(s, o["lo"], o["hi"]) for o, s in zip(ctl.outputs, out)}


def test_append_module_leaves_the_network_bit_for_bit_with_the_module_off(recovery):
    hidden, links = stepping.module(stepping.STEP, recovery.inputs, recovery.outputs, stepping.omega(DEFAULT_MODEL))
    names = [i["name"] for i in recovery.inputs]
    net = network.append_module(recovery.net, 4, hidden, links, names, recovery.output_names)
    assert (net.nhidden, net.nlink) == (recovery.net.nhidden + 2, recovery.net.nlink + 8)
    assert list(net.node_module[contract.NINPUT:contract.NINPUT + 2]) == [4, 4]
    assert_same_outputs(net, recovery.net, (0b01111, 0b00111))


@pytest.mark.parametrize("hidden, links, fragment", [
    ([{"nowhere": 1.0}], [], r"module 4: no input named 'nowhere'"),
    ([{0: 1.0}], [], r"hidden source 0 is not an earlier hidden node \(0..-1\)"),
    ([{"bias": 1.0}], [(1, "knee_r_flexion", 1.0)], r"hidden source 1 is not an earlier hidden node \(0..0\)"),
    ([{"bias": 1.0}], [(0, "tail", 1.0)], r"module 4: no output named 'tail'"),
])
def test_append_module_refuses_bad_sources_and_outputs(recovery, hidden, links, fragment):
    names = [i["name"] for i in recovery.inputs]
    with pytest.raises(network.NetworkError, match=fragment):
        network.append_module(recovery.net, 4, hidden, links, names, recovery.output_names)


def test_append_module_refuses_a_module_index_in_use(recovery):
    names = [i["name"] for i in recovery.inputs]
    with pytest.raises(network.NetworkError, match=r"module index 2 is already in the network"):
        network.append_module(recovery.net, 2, [], [], names, recovery.output_names)


def test_the_gate_opens_on_the_capture_point_and_the_lift_ends_a_step_ahead(recovery):
    """On a network that holds the rest pose: the swing hip and knee stay at rest while the capture
    point (COM + velocity / omega, over the soles' midpoint) is inside the threshold, move by
    hip_rad and knee_rad once it is past, by position or by velocity alone, and the knee comes
    back once the right sole is past step_m ahead."""
    p, w = stepping.STEP, stepping.omega(DEFAULT_MODEL)
    assert 3.0 < w < 3.3  # sqrt(9.81 / 0.966)
    hidden, links = stepping.module(p, recovery.inputs, recovery.outputs, w)
    ctl = recovery
    base = _rest_net(ctl)
    net = network.append_module(base, 4, hidden, links, [i["name"] for i in ctl.inputs], ctl.output_names)
    rest = {o["name"]: o["rest"] for o in ctl.outputs}
    cm, vm = (ctl.inputs[IN[n]]["scale"] for n in ("com_forward", "vel_forward"))

    def moved(**inputs):
        a = _angles(ctl, net, **inputs)
        return a["hip_r_flexion"] - rest["hip_r_flexion"], a["knee_r_flexion"] - rest["knee_r_flexion"]

    standing = moved()
    assert abs(standing[0]) < 1e-4 and abs(standing[1]) < 1e-4
    for closed in (dict(com_forward=(p.threshold_m - 0.2) / cm), dict(com_forward=-1.0, vel_forward=-2.0)):
        hip, knee = moved(**closed)
        assert abs(hip) < 1e-4 and abs(knee) < 1e-4, closed
    ahead = (p.threshold_m + 0.2) / cm
    for opened in (dict(com_forward=ahead), dict(vel_forward=ahead * cm * w / vm)):  # the same capture point
        hip, knee = moved(**opened)
        assert hip == pytest.approx(p.hip_rad, abs=1e-6), opened
        assert knee == pytest.approx(p.knee_rad, abs=1e-3), opened
    _, landing = moved(com_forward=ahead, feet_forward=(p.step_m + 0.1) / 0.1)
    assert 0.0 < landing < 0.02  # lift off a step ahead: the knee straightens
    _, half = moved(com_forward=ahead, feet_forward=p.step_m / 0.1)
    assert 0.2 * p.knee_rad < half < 0.8 * p.knee_rad  # the lift at its midpoint there


def _fall_episodes(path, forces, masks):
    """8 s runtime episodes with the harness's fall rules, a forward thorax push of each force at
    2 s for 0.1 s: {(force, modules on): (survived?, the soles' largest distance apart, m)}."""
    ctl = controller.load(path)
    tasks = harness.tasks(ctl, path)
    sim = runtime.Simulator(tasks.model)
    fall = tasks.fall
    fall.duration_s = 8.0
    ts = fall.to_struct(ctl.output_names, sim.rest, sim.timestep)
    runs, perturbs, nets, ms = [], [], [], []
    for f in forces:
        for m in masks:
            p = runtime.PerturbStruct()
            p.mass_scale = p.friction_scale = 1.0
            if f:
                p.npush = 1
                q = p.push[0]
                q.body, q.start, q.end = sim.body_id("thorax"), 2.0, 2.1
                q.force[0], q.force[1], q.force[2] = float(f), 0.0, 0.0
            runs.append((f, m))
            perturbs.append(p)
            nets.append(ctl.net)
            ms.append(ctl.mask_of(m))
    r = sim.evaluate(ts, nets, masks=ms, threads=1, perturbs=perturbs)
    return {k: (reason == "done", apart) for k, reason, apart in zip(runs, r.reason_names(), r.max_feet_apart)}


def test_on_the_shipped_recovery_it_steps_through_forward_pushes_that_fell_it(recovery):
    """docs/stepping-prior/controller.json is this module on the shipped recovery controller; with
    reaching off (its reach state machine needs the harness), 8 s episodes under the harness's fall
    rules: unpushed both stand; at 240 and 280 N forward (24 and 28 N*s in 0.1 s) recovery alone
    falls and with the stepping module it stands, after a step (the soles, 0.18 m apart standing,
    came more than 0.3 m apart, and it did not fall)."""
    built = stepping.add_step(recovery, DEFAULT_MODEL)
    assert built.compute_hash() == controller.load(DOCS).hash
    alone, stepped = ("posing", "standing", "recovery"), ("posing", "standing", "recovery", "stepping")
    r = _fall_episodes(DOCS, (0, 240, 280), (alone, stepped))
    assert r[(0, alone)][0] and r[(0, stepped)][0]
    for f in (240, 280):
        assert not r[(f, alone)][0], f
        survived, apart = r[(f, stepped)]
        assert survived and apart > 0.3, (f, apart)


def test_the_command_writes_the_docs_controller_and_refuses_what_it_cannot_build(tmp_path, capsys):
    assert stepping.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "out")]) == 0
    assert controller.load(tmp_path / "out" / "controller.json").hash == controller.load(DOCS).hash
    m = controller.load(tmp_path / "out" / "controller.json").modules[-1]
    assert (m["name"], m["depends_on"], m["hidden"], m["links"]) == ("stepping", ["recovery"], 2, 8)
    assert stepping.main([str(tmp_path / "out"), str(tmp_path / "again")]) == 2
    assert "already has a module named 'stepping'" in capsys.readouterr().err
    standing = TRAINED_DIR / "standing"
    assert stepping.main([str(standing), str(tmp_path / "x"), "--builds-on", "recovery"]) == 2
    assert "no module 'recovery' to build on" in capsys.readouterr().err
    assert stepping.main([str(standing), str(tmp_path / "x"), "--builds-on", "standing"]) == 2
    assert "the stepping prior reads 'feet_forward'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def _back_net(ctl, p):
    """The rest-pose network with the backward reflex appended (module 4)."""
    hidden, links = stepping.back_module(p, ctl.inputs, ctl.outputs, stepping.omega(DEFAULT_MODEL))
    return network.append_module(_rest_net(ctl), 4, hidden, links, [i["name"] for i in ctl.inputs], ctl.output_names)


def test_the_back_gate_opens_behind_steps_the_right_leg_then_the_left_and_flexes_the_trunk(recovery):
    """stepping.BACK on a rest-pose network: shut standing and for a capture point ahead (every
    written output at rest); a capture point past threshold_m behind (by position or by velocity
    alone) flexes the trunk by trunk_rad and lifts the right leg (hip extended by hip_rad, knee
    flexed by knee_rad) while the right sole is less than step_m behind the left; past that the
    right knee comes back and the left lifts (left hip and knee by their numbers), until the
    right sole is less than left_after_m behind it."""
    p, w = stepping.BACK, stepping.omega(DEFAULT_MODEL)
    net = _back_net(recovery, p)
    rest = {o["name"]: o["rest"] for o in recovery.outputs}
    cm, vm, fm = (recovery.inputs[IN[n]]["scale"] for n in ("com_forward", "vel_forward", "feet_forward"))

    def moved(**inputs):
        a = _angles(recovery, net, **inputs)
        return {n: a[n] - rest[n] for n in stepping.BACK_WRITES}

    full = {"lumbar_flexion": p.trunk_rad, "hip_r_flexion": p.hip_rad, "knee_r_flexion": p.knee_rad,
            "hip_l_flexion": p.left_hip_rad, "knee_l_flexion": p.left_knee_rad}
    # shut: standing, the standing transient (COM 4 cm behind), a capture point ahead, after a step either way
    for shut in (dict(), dict(com_forward=-0.04 / cm), dict(com_forward=(0.2 - p.threshold_m) / cm),
                 dict(com_forward=1.0, vel_forward=2.0), dict(feet_forward=-0.3 / fm), dict(feet_forward=0.3 / fm)):
        m = moved(**shut)
        assert all(abs(m[n]) < 0.02 * abs(full[n]) + 1e-9 for n in full), (shut, m)
    behind = -(p.threshold_m + 0.2) / cm
    for opened in (dict(com_forward=behind), dict(vel_forward=behind * cm * w / vm)):  # the same capture point
        m = moved(**opened)
        assert m["lumbar_flexion"] == pytest.approx(p.trunk_rad, abs=1e-6), opened
        assert m["hip_r_flexion"] == pytest.approx(-p.hip_rad, abs=1e-3), opened
        assert m["knee_r_flexion"] == pytest.approx(p.knee_rad, abs=1e-3), opened
        assert abs(m["hip_l_flexion"]) < 0.02 * abs(p.left_hip_rad) + 1e-9, opened  # the left: still down
        assert abs(m["knee_l_flexion"]) < 0.02 * p.left_knee_rad + 1e-9, opened
    m = moved(com_forward=behind, feet_forward=-(max(p.step_m, p.left_after_m) + 0.2) / fm)  # the left's turn
    assert abs(m["knee_r_flexion"]) < 0.02 * p.knee_rad and abs(m["hip_r_flexion"]) < 0.02 * p.hip_rad
    assert m["knee_l_flexion"] == pytest.approx(p.left_knee_rad, abs=1e-3)
    lo = next(o["lo"] for o in recovery.outputs if o["name"] == "hip_l_flexion") - rest["hip_l_flexion"]
    assert m["hip_l_flexion"] == pytest.approx(max(lo, -p.left_hip_rad), abs=5e-3)  # at most to the joint's range
    m = moved(com_forward=behind, feet_forward=-(p.left_after_m - 0.1) / fm)  # the left caught up: it lands
    assert abs(m["knee_l_flexion"]) < 0.02 * p.left_knee_rad


def test_the_back_module_leaves_the_forward_controller_bit_for_bit_with_its_bit_off(recovery):
    """add_step(back=BACK) = add_step() plus module stepping_back: with that module's mask bit off
    the network gives the forward-prior controller's outputs to the bit (Python reference and C)."""
    fwd = stepping.add_step(recovery, DEFAULT_MODEL)
    both = stepping.add_step(recovery, DEFAULT_MODEL, back=stepping.BACK)
    m = both.modules[-1]
    assert (m["name"], m["depends_on"], m["hidden"]) == ("stepping_back", ["recovery"], 3)
    assert (both.net.nhidden, both.net.nlink) == (fwd.net.nhidden + 3, fwd.net.nlink + m["links"])
    off = both.mask_of(tuple(n for n in both.module_names if n != "stepping_back"))
    assert_same_outputs(both.net, fwd.net, (off,), seed=16, ref_masks=(0xFFFFFFFF,))


def test_the_command_with_back_writes_the_docs_back_controller(tmp_path):
    """`python -m ontogeny.recovery.stepping RECOVERY OUT --back` is docs/stepping-back/controller.json."""
    assert stepping.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "out"), "--back"]) == 0
    built = controller.load(tmp_path / "out" / "controller.json")
    assert built.hash == controller.load(REPO_DIR / "docs" / "stepping-back" / "controller.json").hash
    assert [m["name"] for m in built.modules[-2:]] == ["stepping", "stepping_back"]
    assert built.modules[-1]["prior"]["spin_gain"] == stepping.BACK.spin_gain


def test_the_command_takes_a_prior_file_and_refuses_a_bad_one(tmp_path, capsys):
    good = tmp_path / "p.json"
    good.write_text('{"prior": {"threshold_m": 0.09, "hip_rad": 0.5}}')
    assert stepping.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "out"), "--prior", str(good)]) == 0
    want = stepping.add_step(controller.load(RECOVERY), DEFAULT_MODEL,
                             stepping.StepPrior(threshold_m=0.09, hip_rad=0.5)).compute_hash()
    assert controller.load(tmp_path / "out" / "controller.json").hash == want != controller.load(DOCS).hash
    for text, message in (('{"hip": 0.5}', "key 'hip': not one of StepPrior's numbers"),
                          ('{"hip_rad": "0.5"}', "key 'hip_rad': expected a finite number, got '0.5'"),
                          ('{"hip_rad": true}', "key 'hip_rad': expected a finite number"),
                          ('[1, 2]', "expected an object of StepPrior's numbers"), ('{', "cannot read a prior")):
        good.write_text(text)
        assert stepping.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "x"), "--prior", str(good)]) == 2
        err = capsys.readouterr().err
        assert str(good) in err and message in err, err
    assert not (tmp_path / "x").exists()
