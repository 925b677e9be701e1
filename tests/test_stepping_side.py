"""The hand-made sideways stepping prior (hierarchies/recovery/stepping_side.py): its nodes do what the
module's docstring says on hand-set inputs, mirrored for left and right pushes, the rest of the
network is untouched bit for bit, and the command refuses what it cannot build (README "Push
recovery", "A sideways stepping prior")."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import assert_same_outputs

from ontogeny.core import contract, controller, network
from ontogeny.recovery import stepping, stepping_side
from ontogeny.core.paths import DEFAULT_MODEL, TRAINED_DIR

RECOVERY = TRAINED_DIR / "recovery" / "controller.json"
IN = {name: i for i, name in enumerate(contract.INPUT_NAMES)}
# a prior with every link far enough from 0 to be seen
P = dataclasses.replace(stepping_side.SIDE, swing_adduction_rad=-0.3, swing_flexion_rad=0.25, knee_rad=0.6,
                        stance_adduction_rad=0.15, bend_rad=0.2, lean_rad=-0.1, roll_gain=1.5)


@pytest.fixture(scope="module")
def recovery():
    return controller.load(RECOVERY)


def _net(ctl, prior, base=None):
    """prior's module on `base` (default: a network holding the rest pose by bias links alone)."""
    if base is None:
        lo, rest, hi = ([o[k] for o in ctl.outputs] for k in ("lo", "rest", "hi"))
        base = network.pose_net(lo, hi, rest, contract.NINPUT, IN["bias"])
    hidden, links = stepping_side.module(prior, ctl.inputs, ctl.outputs, stepping.omega(DEFAULT_MODEL))
    return network.append_module(base, 4, hidden, links, [i["name"] for i in ctl.inputs], ctl.output_names)


def _moved(ctl, net, **inputs):
    """{output: target angle minus its rest angle} for the scaled inputs given (bias 1, the rest 0
    but feet_left, which is the standing -stance_m unless given)."""
    x = np.zeros(contract.NINPUT)
    x[IN["bias"]] = 1.0
    x[IN["feet_left"]] = -P.stance_m / 0.1
    for name, value in inputs.items():
        x[IN[name]] = value
    out = network.evaluate(net, x)
    return {o["name"]: contract.output_to_angle(s, o["lo"], o["hi"]) - o["rest"] for o, s in zip(ctl.outputs, out)}


def test_the_module_leaves_the_rest_of_the_network_bit_for_bit(recovery):
    net = _net(recovery, P, recovery.net)
    assert (net.nhidden, net.nlink) == (recovery.net.nhidden + 4, recovery.net.nlink + 4 * 4 - 2 + 12)
    assert_same_outputs(net, recovery.net, (0b01111, 0b00111))


@pytest.mark.parametrize("swing", stepping_side.SWINGS)
def test_the_gates_open_toward_the_push_and_move_the_legs_and_trunk_they_name(recovery, swing):
    """Standing (and with the capture point inside the threshold either way) nothing moves; past it
    to the left (by position or by velocity alone), the left gate moves the swing hip, the stance
    hip, the trunk and the swing knee by the prior's radians; to the right, the mirror image."""
    prior = dataclasses.replace(P, swing=swing, step_m=0.32 if swing == "out" else 0.1)
    net = _net(recovery, prior)
    w = stepping.omega(DEFAULT_MODEL)
    assert all(abs(v) < 1e-4 for v in _moved(recovery, net).values())
    for inside in (0.5 * prior.threshold_m, -0.5 * prior.threshold_m):  # the gates are graded: under 5 %
        assert all(abs(v) < 0.05 * prior.knee_rad for v in _moved(recovery, net, com_left=inside / 0.1).values())
    past = (prior.threshold_m + 0.25) / 0.1
    for s, pushed, other in ((+1, "l", "r"), (-1, "r", "l")):
        swing_leg, stance_leg = (pushed, other) if swing == "out" else (other, pushed)
        for opened in (dict(com_left=s * past), dict(vel_left=s * past * 0.1 * w / 0.5)):
            m = _moved(recovery, net, **opened)
            assert m[f"hip_{swing_leg}_adduction"] == pytest.approx(prior.swing_adduction_rad, abs=1e-3), opened
            assert m[f"hip_{swing_leg}_flexion"] == pytest.approx(prior.swing_flexion_rad, abs=1e-3)
            assert m[f"hip_{stance_leg}_adduction"] == pytest.approx(prior.stance_adduction_rad, abs=1e-3)
            assert m["lumbar_bending"] == pytest.approx(-s * prior.bend_rad, abs=1e-3)  # + bends right
            assert m["lumbar_flexion"] == pytest.approx(prior.lean_rad, abs=1e-3)
            assert m[f"knee_{swing_leg}_flexion"] == pytest.approx(prior.knee_rad, abs=2e-2)
            for untouched in (f"hip_{stance_leg}_flexion", f"knee_{stance_leg}_flexion", "hip_r_rotation"):
                assert abs(m[untouched]) < 1e-3, untouched
        # pelvis roll toward the push side alone opens the gate as well (roll_gain > 0)
        rolled = _moved(recovery, net, com_left=s * prior.threshold_m / 0.1, spin_forward=s * 10.0)
        assert rolled[f"hip_{swing_leg}_adduction"] == pytest.approx(prior.swing_adduction_rad, abs=1e-3)


@pytest.mark.parametrize("swing, landed", [("out", -0.42), ("cross", 0.2)])
def test_the_lift_ends_once_the_swing_sole_has_stepped(recovery, swing, landed):
    """feet_left is the right sole minus the left: stepping out (left push, left leg) makes it more
    negative, a crossing step (the right leg across to the left) positive; past step_m the knee
    comes back, at step_m it is half way."""
    prior = dataclasses.replace(P, swing=swing, step_m=0.32 if swing == "out" else 0.1)
    net = _net(recovery, prior)
    leg = "l" if swing == "out" else "r"
    past = dict(com_left=(prior.threshold_m + 0.25) / 0.1)
    assert abs(_moved(recovery, net, **past, feet_left=landed / 0.1)[f"knee_{leg}_flexion"]) < 0.1 * prior.knee_rad
    half = _moved(recovery, net, **past, feet_left=(-prior.step_m if swing == "out" else prior.step_m) / 0.1)
    assert 0.2 * prior.knee_rad < half[f"knee_{leg}_flexion"] < 0.8 * prior.knee_rad


def test_add_side_step_goes_on_top_of_the_forward_prior_and_refuses_twice(recovery):
    fwd = stepping.add_step(recovery, DEFAULT_MODEL)
    out = stepping_side.add_side_step(fwd, DEFAULT_MODEL)
    assert [m["name"] for m in out.modules] == ["posing", "standing", "recovery", "reaching", "stepping", "side_stepping"]
    m = out.modules[-1]
    assert (m["index"], m["depends_on"], m["hidden"]) == (5, ["recovery"], 4)
    assert m["prior"] == dataclasses.asdict(stepping_side.SIDE)
    x = np.zeros(contract.NINPUT)
    x[IN["bias"]] = 1.0
    x[IN["com_forward"]] = 3.0  # the forward gate open: side_stepping's nodes change nothing of it
    full = (1 << 6) - 1
    assert network.evaluate(out.net, x, full & ~(1 << 5)) == network.evaluate(fwd.net, x, full & ~(1 << 5))
    with pytest.raises(ValueError, match="already has a module named 'side_stepping'"):
        stepping_side.add_side_step(out, DEFAULT_MODEL)
    with pytest.raises(ValueError, match="swing is 'out' or 'cross', not 'hop'"):
        stepping_side.add_side_step(recovery, DEFAULT_MODEL, dataclasses.replace(P, swing="hop"))


def test_the_command_writes_a_controller_and_refuses_what_it_cannot_build(tmp_path, capsys):
    assert stepping_side.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "out")]) == 0
    made = controller.load(tmp_path / "out" / "controller.json")
    assert made.hash == stepping_side.add_side_step(controller.load(RECOVERY), DEFAULT_MODEL).compute_hash()
    assert stepping_side.main([str(tmp_path / "out"), str(tmp_path / "again")]) == 2
    assert "already has a module named 'side_stepping'" in capsys.readouterr().err
    standing = TRAINED_DIR / "standing"
    assert stepping_side.main([str(standing), str(tmp_path / "x"), "--builds-on", "recovery"]) == 2
    assert "no module 'recovery' to build on" in capsys.readouterr().err
    assert stepping_side.main([str(standing), str(tmp_path / "x"), "--builds-on", "standing"]) == 2
    assert "the sideways stepping prior reads 'feet_left'" in capsys.readouterr().err
    assert stepping_side.main([str(tmp_path / "missing"), str(tmp_path / "x")]) == 2
    assert "missing" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_the_command_takes_a_prior_file_and_refuses_a_bad_swing(tmp_path, capsys):
    p = tmp_path / "p.json"
    p.write_text('{"swing": "out", "threshold_m": 0.05}')
    assert stepping_side.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "out"), "--prior", str(p)]) == 0
    want = stepping_side.add_side_step(controller.load(RECOVERY), DEFAULT_MODEL,
                                       stepping_side.SideStep(swing="out", threshold_m=0.05)).compute_hash()
    assert controller.load(tmp_path / "out" / "controller.json").hash == want
    p.write_text('{"swing": "sideways"}')
    assert stepping_side.main([str(TRAINED_DIR / "recovery"), str(tmp_path / "x"), "--prior", str(p)]) == 2
    assert "key 'swing': expected one of 'out', 'cross', got 'sideways'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_the_docs_priors_on_recovery_cma_are_rebuilt_from_the_shipped_controller(tmp_path):
    """docs/recovery-cma-priors/controller.json is the README's two commands applied to the
    shipped recovery-cma with the two committed prior files: the same network, bit for bit."""
    docs = TRAINED_DIR.parent.parent / "docs" / "recovery-cma-priors"
    if not docs.is_dir():
        pytest.skip("docs/recovery-cma-priors is not in an installed package (checkout only)")
    fwd = tmp_path / "fwd" / "controller.json"
    assert stepping.main([str(TRAINED_DIR / "recovery-cma"), str(fwd), "--prior", str(docs / "forward-s1.json")]) == 0
    assert stepping_side.main([str(fwd), str(tmp_path / "both"), "--prior", str(docs / "cross-s1.json")]) == 0
    made = controller.load(tmp_path / "both" / "controller.json")
    assert made.module_names == ["posing", "standing", "recovery", "stepping", "side_stepping"]
    assert made.hash == controller.load(docs / "controller.json").hash
