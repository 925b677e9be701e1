"""The stepper (ontogeny.core.stepper; issue 25): one definition in three places, agreeing to the
last bit on inputs recorded from pushed runtime episodes: the Python reference, runtime_c's
ont_step (which training episodes run) and the generated controller's; the rendered runtime_c
files are current; bad `step` sections are refused with one line naming file and key; the
generated C with a step section is strict-clean C99 and C++."""

from __future__ import annotations

import copy
import ctypes as ct
import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import C99, CC, sh
from ontogeny.core import controller, runtime, stepper
from ontogeny.core.paths import TRAINED_DIR
from ontogeny.generator import codegen, templates_step

BASE = TRAINED_DIR / "recovery-cma"
CXX = os.environ.get("CXX", "g++")
NOFF = stepper.NOFF


@pytest.fixture(scope="module")
def base():
    return controller.load(BASE / "controller.json")


@pytest.fixture(scope="module")
def made(base):
    # lateral pushes: crossings; the feedback terms on (their defaults are off) so that they are checked too
    # and two steps at most, from a wider box, so that every episode returns within its 1.4 s
    p = dict(stepper.DEFAULTS, com_height_m=0.966402357637041, side_near=-1.0, ankle_fb_per_m=0.5, hip_fb_per_m=-0.3,
             side_fb_per_m=0.4, torso_kp=1.5, stance_knee_rad=0.1, max_steps=2.0, support_front_m=0.1,
             support_back_m=0.06, support_side_m=0.06)
    return stepper.with_step(base, stepper.section([p[n] for n in stepper.PARAM_NAMES]))


@pytest.fixture(scope="module")
def recorded(made):
    """Inputs of runtime episodes with the stepper (its offsets and phases beside them): pushes to
    the left and backward (thorax, 0.1 s), then a NaN frame (the stepper resets) and a forward
    push; then an unpushed episode walking under a schedule of commands (forward, then to the
    left, then stand)."""
    from ontogeny.train.step_search import StepRig

    rig = StepRig(BASE)
    p = stepper.vector(made.step)
    rows = []
    for ang, force in ((90.0, 300.0), (180.0, 250.0), (0.0, 350.0)):
        d = {"angle_deg": ang, "force_N": force, "duration_s": 0.1, "body": "thorax", "onset_s": 1.2}
        fell, _, taken, tr = rig.run(p, d, duration_s=2.6, trace=True, stop_on_fall=False)
        rows.append(tr)
    fell, _, taken, tr = rig.run(p, None, duration_s=2.6, trace=True, stop_on_fall=False,
                                 commands=[(0.4, 0.6, 0.0), (0.9, 0.0, 0.3), (1.2, 0.0, 0.0, 0.8), (1.9, 0.0, 0.0)])
    assert taken >= 3, "walking: a step after every step"
    rows.append(tr)
    fell, _, taken, tr = rig.run(p, None, duration_s=3.4, trace=True, stop_on_fall=False,
                                 commands=[(0.4, -0.4, 0.0), (1.6, 0.0, 0.0)])  # back, then stop: walking's march
    rows.append(tr)
    return rows


@pytest.fixture(scope="module")
def made_stop():
    """The shipped walking with the stop gait on (stop_mode 1, the stop search's prior: each stop_
    copy at its walking value), so the stop's steps, its RETURN, its closing step (a tolerance of
    0.2 m) and the quiet stance it leaves (stopped) are checked too."""
    from ontogeny.train import stop_search
    from ontogeny.train.step_search import StepRig

    rig = StepRig(TRAINED_DIR / "walking")
    prior = dict(stop_search.prior_of(rig), stop_close_tol_m=0.2)
    return stepper.with_step(rig.ctl, stepper.section([prior[n] for n in stepper.PARAM_NAMES]))


@pytest.fixture(scope="module")
def recorded_stop(made_stop):
    """Runtime episodes of made_stop: forward 0.8 m/s then 0, 0, 0; back 0.3 m/s then 0, 0, 0
    then pushed from behind (the recovery's step from the stopped stance); to the left then a turn
    then 0, 0, 0."""
    from ontogeny.train.step_search import StepRig

    rig = StepRig(TRAINED_DIR / "walking", ctl=made_stop)
    p = stepper.vector(made_stop.step)
    rows = []
    for cmds, push in (([(0.4, 0.8, 0.0), (2.4, 0.0, 0.0)], None),
                       ([(0.4, -0.3, 0.0), (2.0, 0.0, 0.0)],
                        {"angle_deg": 0.0, "force_N": 300.0, "duration_s": 0.1, "body": "thorax", "onset_s": 5.5}),
                       ([(0.4, 0.0, 0.3), (1.6, 0.0, 0.0, 0.5), (2.6, 0.0, 0.0)], None)):
        fell, _, taken, tr = rig.run(p, push, duration_s=7.0, trace=True, stop_on_fall=False, commands=cmds)
        rows.append(tr)
    return rows


CASES = {"recovery": ("made", "recorded"), "stop gait": ("made_stop", "recorded_stop")}
CMD = slice(15 + 2 * NOFF + 4, 15 + 2 * NOFF + 7)  # a step trace's command columns (forward, left, turn)


def test_a_stop_after_a_backward_walk_marches_on_and_stands():
    """Stopped after a walk, the stepper keeps walking's march (a step at every touchdown, no
    closing step: closing in walking's gait, 0.49 m across, fell 1.6 s after a stop from -0.3 m/s
    and 3.5 s after one from -0.5). The shipped walking, runtime_c's episode: back 5 s, then
    0, 0, 0 for 9.5 s: it stands, and steps all the while."""
    from ontogeny.train.step_search import StepRig

    rig = StepRig(TRAINED_DIR / "walking")
    p = stepper.vector(rig.ctl.step)
    for back in (-0.3, -0.5):
        fell, t_fall, taken, tr = rig.run(p, None, duration_s=15.0, trace=True, commands=[(0.5, back, 0.0), (5.5, 0.0, 0.0)])
        assert not fell, (back, t_fall)
        steps = tr[:, 15 + NOFF + 3]
        assert steps[-1] - steps[int(5.5 * rig.control_hz)] >= 20, back


def test_max_steps_bounds_a_recovery_not_the_march_after_a_walk(made):
    """made's section allows 2 steps in a row: a recovery stops there, but the march after a
    walk goes on (the 1000th step of the shipped walking's march, some 260 s into a stop, ended
    it and the body fell: docs/walking.md)."""
    from ontogeny.train.step_search import StepRig

    assert made.step["params"]["max_steps"] == 2.0
    rig = StepRig(BASE, ctl=made)
    p = stepper.vector(made.step)
    fell, _, taken, tr = rig.run(p, None, duration_s=4.0, trace=True, stop_on_fall=False,
                                 commands=[(0.4, 0.4, 0.0), (1.6, 0.0, 0.0)])
    steps = tr[:, 15 + NOFF + 3]
    k = int(2.0 * rig.control_hz)  # walk_v is 0 again by 1.6 s + 0.4 / walk_accel
    assert steps[-1] - steps[k] > 2, (steps[k], steps[-1])


def test_rendered_runtime_files_are_current():
    for path, text in templates_step.runtime_files().items():
        assert path.read_text() == text, f"{path} is stale: python -m ontogeny.generator.templates_step --write"
    assert templates_step.main(["--check"]) == 0


@pytest.mark.parametrize("case", CASES)
def test_runtime_ont_step_matches_the_python_reference_to_the_bit(request, case):
    """ont_step_frame through ctypes against Stepper.frame, every state field, every frame: the
    recovery and walking (made, recorded), the stop gait (made_stop, recorded_stop)."""
    made, recorded = (request.getfixturevalue(n) for n in CASES[case])
    lib = runtime.lib()
    p = (ct.c_double * stepper.NPARAM)(*stepper.vector(made.step))
    st = runtime.StepStateStruct()
    ref = stepper.Stepper(stepper.vector(made.step), made.control_hz)
    x = (ct.c_double * stepper.NREAD)()
    net = (ct.c_double * NOFF)()
    off = (ct.c_double * NOFF)()
    phases, taken, crossed, commanded, stopped = set(), 0, False, set(), set()
    for tr in recorded:  # each episode from a reset, as it ran
        lib.ont_step_reset(ct.byref(st))
        ref.reset()
        for k, row in enumerate(tr):
            sensed = stepper.sensed(made, row[:15])
            for i, v in enumerate(sensed):
                x[i] = v
            nets = [float(v) for v in row[15 + NOFF + 4:15 + NOFF + 4 + NOFF]]  # the network's targets, as it ran
            for i, v in enumerate(nets):
                net[i] = v
            cmd = [float(v) for v in row[CMD]]
            lib.ont_step_frame(ct.byref(st), p, made.control_hz, x, (ct.c_double * 3)(*cmd), net, off)
            want = ref.frame(sensed, nets, cmd)
            assert [v.hex() for v in off] == [v.hex() for v in want], f"frame {k}"
            assert [v.hex() for v in row[15:15 + NOFF]] == [v.hex() for v in want], f"frame {k}: the episode's"
            s = ref.state()
            got = {f: getattr(st, f) for f in ("phase", "swing", "cross", "close", "lifted", "walked", "stopped", "frames",
                                             "since", "fade", "steps", "taken")}
            assert got == {f: s[f] for f in got}, f"frame {k}"
            for f in ("prev_h", "init", "target", "hold", "off", "out", "walk_v", "yaw_hold"):
                assert [float(v).hex() for v in getattr(st, f)] == [v.hex() for v in s[f]], f"frame {k}: {f}"
            assert st.yaw.hex() == s["yaw"].hex(), f"frame {k}: yaw"
            phases.add(s["phase"])
            crossed |= s["cross"] == 1
            commanded.add(tuple(cmd))
            stopped.add((s["stopped"], s["close"], s["walked"]))
        taken += ref.taken
    assert phases == {stepper.QUIET, stepper.SWING, stepper.RETURN} and taken >= 6
    if case == "recovery":
        assert crossed and {st for st, _c, _w in stopped} == {0}
        assert commanded == {(0.0, 0.0, 0.0), (0.6, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, 0.0, 0.8), (-0.4, 0.0, 0.0)}
    else:  # the stop's closing step (close in a walked tick), and its quiet stance, kept (stopped)
        assert (0, 1, 1) in stopped and (1, 0, 0) in stopped, stopped


def test_a_turning_swing_that_never_lands_fades_its_yaw_in_both_to_the_bit(made):
    """The one way a turn now ends in RETURN (after a walk the march goes on): a swing that never
    lands (the swing sole held 5 cm up) ends at swing_max_s and its hips' yaws fade with the held
    targets. Synthetic frames, a standing body, the turn commanded then taken back; ont_step_frame
    against Stepper.frame, every frame, to the bit."""
    lib = runtime.lib()
    p = stepper.vector(made.step)
    pc = (ct.c_double * stepper.NPARAM)(*p)
    st = runtime.StepStateStruct()
    lib.ont_step_reset(ct.byref(st))
    ref = stepper.Stepper(p, made.control_hz)
    off = (ct.c_double * NOFF)()
    net = [0.1 * k for k in range(NOFF)]
    held, phases = False, []
    for k in range(600):
        up = ref.phase == stepper.SWING and ref.frames > 2  # the swing sole off the floor, and never back
        h = [0.05 if up and ref.swing == leg else 0.0 for leg in (0, 1)]
        x = [0.0, 0.0, 0.0, 0.0, 0.0, -0.18, h[0], h[1], 0.0, 0.0, 0.0, 0.0]
        cmd = [0.0, 0.0, 0.8] if 150 <= k < 160 else [0.0, 0.0, 0.0]
        lib.ont_step_frame(ct.byref(st), pc, made.control_hz, (ct.c_double * stepper.NREAD)(*x), (ct.c_double * 3)(*cmd),
                           (ct.c_double * NOFF)(*net), off)
        want = ref.frame(x, net, cmd)
        assert [v.hex() for v in off] == [v.hex() for v in want], f"frame {k}"
        assert [float(v).hex() for v in st.yaw_hold] == [v.hex() for v in ref.yaw_hold], f"frame {k}"
        held |= ref.phase == stepper.RETURN and any(v != 0.0 for v in ref.yaw_hold) and want[stepper.TURN] != 0.0
        phases.append(ref.phase)
    assert held and phases[-1] == stepper.QUIET, "the yaw held at the missed touchdown, faded, then quiet"


DRIVER = r"""
#include <stdio.h>
#include "sp.h"
#include "cases.inc"
static void pr(const double* v, int n) {
  int i;
  for (i = 0; i < n; i++) printf(" %a", v[i]);
}
int main(void) {
  sp_state s, off; /* off: the same controller with step_on = 0 */
  sp_real net[SP_NJOINT];
  int k, j, off_differs = 0;
  sp_init(&s);
  sp_init(&off);
  off.step_on = 0;
  for (k = 0; k < NFRAME; k++) {
    int st = sp_network(inputs[k], s.mask, net);
    if (sp_set_command(&s, commands[k][0], commands[k][1], commands[k][2]) != 0) return 1;
    sp_control_step(&s, inputs[k]);
    sp_control_step(&off, inputs[k]);
    printf("%d %d %d %d %d %d %d %d %d %d %d %d %d", st, s.step.phase, s.step.swing, s.step.cross, s.step.close,
           s.step.lifted, s.step.walked, s.step.stopped, s.step.frames,
           s.step.since, s.step.fade, s.step.steps, s.step.taken);
    pr(s.step.prev_h, 2), pr(s.step.init, 2), pr(s.step.target, 2);
    pr(s.step.hold, SP_NSTEP_OFF), pr(s.step.off, SP_NSTEP_OFF), pr(s.step.out, SP_NSTEP_OFF);
    pr(s.step.walk_v, 2), pr(s.step.yaw_hold, 2), pr(&s.step.yaw, 1);
    pr(net, SP_NJOINT), pr(s.target, SP_NJOINT);
    for (j = 0; j < SP_NJOINT; j++)
      if (off.target[j] != net[j] || off.step.phase != 0) off_differs = 1;
    printf("\n");
  }
  printf("off %d\n", off_differs);
  /* the command's edges: clamped to +-SP_COMMAND_MAX; NaN or infinite: 0, 0, 0 and -1 */
  k = sp_set_command(&s, 5.0, -5.0, 3.0); /* (a call before the printf: argument order is unspecified) */
  printf("clamp %d %a %a %a\n", k, s.command[0], s.command[1], s.command[2]);
  k = sp_set_command(&s, NAN, 0.5, 0.5);
  printf("nan %d %a %a %a\n", k, s.command[0], s.command[1], s.command[2]);
  (void)sp_set_command(&s, 0.5, 0.5, 0.5);
  k = sp_set_command(&s, 0.5, 0.5, -HUGE_VAL);
  printf("inf %d %a %a %a\n", k, s.command[0], s.command[1], s.command[2]);
  return 0;
}
"""


@pytest.mark.parametrize("case", CASES)
def test_generated_stepper_matches_the_reference_and_the_runtime_to_the_bit(tmp_path, request, case):
    made, recorded = (request.getfixturevalue(n) for n in CASES[case])
    codegen.write_files(codegen.render(made, prefix="sp"), tmp_path)
    x = np.concatenate(recorded)[:, :15].copy()
    cmds = np.concatenate(recorded)[:, CMD]
    n0 = len(recorded[0]) + len(recorded[1])
    n_first = len(recorded[0])  # the generated controller runs the episodes back to back: the first from init
    x[n0 + 10, 0] = math.nan  # a fault: the stepper resets, armed again arm_s later
    rows = ",\n".join("{" + ", ".join(repr(float(v)) if math.isfinite(v) else "NAN" for v in r) + "}" for r in x)
    crows = ",\n".join("{" + ", ".join(repr(float(v)) for v in r) + "}" for r in cmds)
    (tmp_path / "cases.inc").write_text(f"#include <math.h>\n#define NFRAME {len(x)}\n"
                                        f"static const double inputs[NFRAME][SP_NINPUT] = {{\n{rows}\n}};\n"
                                        f"static const double commands[NFRAME][3] = {{\n{crows}\n}};\n")
    (tmp_path / "driver.c").write_text(DRIVER)
    sh([CC, *C99, "driver.c", "sp.c", "-o", "driver", "-lm"], cwd=tmp_path)
    out = subprocess.run([str(tmp_path / "driver")], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out.pop().split() == ["inf", "-1", "0x0p+0", "0x0p+0", "0x0p+0"]
    assert out.pop().split() == ["nan", "-1", "0x0p+0", "0x0p+0", "0x0p+0"]
    assert out.pop().split() == ["clamp", "0", "0x1p+1", "-0x1p+1", "0x1p+1"]
    assert out.pop() == "off 0"  # step_on = 0: the network's targets, every frame

    ref = stepper.Stepper(stepper.vector(made.step), made.control_hz, stepper.joints(made.step, made.output_names))
    lo, hi = [o["lo"] for o in made.outputs], [o["hi"] for o in made.outputs]
    nj = len(made.outputs)
    runtime_rows = np.concatenate(recorded)
    ints = ("phase", "swing", "cross", "close", "lifted", "walked", "stopped", "frames", "since", "fade", "steps", "taken")
    for k, line in enumerate(out):
        w = line.split()
        status = int(w[0])
        got_int = dict(zip(ints, map(int, w[1:13])))
        v = [float.fromhex(t) for t in w[13:]]
        n = 6 + 3 * NOFF  # prev_h, init, target, then hold, off, out
        got = {"prev_h": v[0:2], "init": v[2:4], "target": v[4:6], "hold": v[6:6 + NOFF], "off": v[6 + NOFF:6 + 2 * NOFF],
               "out": v[6 + 2 * NOFF:n], "walk_v": v[n:n + 2], "yaw_hold": v[n + 2:n + 4], "yaw": v[n + 4:n + 5]}
        net, targets = v[n + 5:n + 5 + nj], v[n + 5 + nj:n + 5 + 2 * nj]
        want = list(net)
        if status != 0:
            ref.reset()
        else:
            ref.apply(want, lo, hi, stepper.sensed(made, x[k]), cmds[k])
        s = ref.state()
        assert got_int == {f: s[f] for f in ints}, f"frame {k}"
        for f, vals in got.items():
            assert [a.hex() for a in vals] == [b.hex() for b in (s[f] if f != "yaw" else [s[f]])], f"frame {k}: {f}"
        assert [a.hex() for a in targets] == [b.hex() for b in want], f"frame {k}: targets"
        if k < n_first:  # the first episode: the runtime's own stepper, the same bits
            assert [a.hex() for a in got["out"]] == [float(b).hex() for b in runtime_rows[k, 15:15 + NOFF]], f"frame {k}"
            assert got_int["phase"] == runtime_rows[k, 15 + NOFF] and got_int["taken"] == runtime_rows[k, 18 + NOFF]
    # a step really moved the targets
    n = 13 + 6 + 3 * NOFF + 5
    assert any(line.split()[n:n + nj] != line.split()[n + nj:] for line in out)


def test_generated_step_section_is_strict_clean_c99_and_cxx(tmp_path, made):
    for real in ("double", "float"):
        d = tmp_path / real
        codegen.write_files(codegen.render(made, prefix="ctl", real=real), d)
        h = (d / "ctl.h").read_text()
        assert "The stepper" in h and "ctl_step_state step;" in h and "CTL_STEP_PLACE_D" in h
        sh([CC, *C99, "-Wshadow", "-c", "ctl.c", "-o", "c.o"], cwd=d)
        sh([CXX, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic", "-x", "c++", "-O1", "-c", "ctl.c", "-o",
            "cxx.o"], cwd=d)


def test_a_controller_without_a_step_section_generates_the_same_files(base):
    files = codegen.render(base, prefix="ctl")
    assert base.step is None and "step" not in base.to_json()
    assert "ctl_step_" not in files["ctl.c"] + files["ctl.h"] and "step_on" not in files["ctl.h"]


def test_step_is_in_the_hash_and_absent_step_keeps_old_hashes(base, made):
    assert json.loads((BASE / "controller.json").read_text())["hash"] == base.compute_hash()
    assert made.compute_hash() != base.compute_hash()
    edited = copy.deepcopy(made)
    edited.step["params"]["place_v_side"] += 0.01
    assert edited.compute_hash() != made.compute_hash()
    doc = made.to_json()
    again = controller.from_json(json.loads(json.dumps(doc)), "x.json")
    assert again.step == made.step and again.hash == made.hash


def _doc(made):
    return json.loads(json.dumps(made.to_json()))


@pytest.mark.parametrize("edit, key", [
    (lambda s: s.__setitem__("gait", 1), "step.gait"),
    (lambda s: s.pop("params"), "step.params"),
    (lambda s: s["params"].pop("place_v_side"), "step.params.place_v_side"),
    (lambda s: s["params"].__setitem__("speed", 1.0), "step.params.speed"),
    (lambda s: s["params"].__setitem__("place_d", float("nan")), "step.params.place_d"),
    (lambda s: s["params"].__setitem__("swing_s", 0.0), "step.params.swing_s"),
    (lambda s: s["params"].__setitem__("max_steps", 2.5), "step.params.max_steps"),
    (lambda s: s["params"].__setitem__("stop_mode", 0.5), "step.params.stop_mode"),
    (lambda s: s["params"].__setitem__("stop_support_m", -0.1), "step.params.stop_support_m"),
    (lambda s: s["params"].__setitem__("com_height_m", "tall"), "step.params.com_height_m"),
    (lambda s: s["params"].__setitem__("swing_max_s", 0.01), "step.params.swing_max_s"),
    (lambda s: s.__setitem__("outputs", []), "step.outputs"),
    (lambda s: s["outputs"].__setitem__(0, "lumbar_flexion"), "step.outputs[0]"),
    (lambda s: s["outputs"].__setitem__(1, s["outputs"][0]), "step.outputs"),
    (lambda s: s.__setitem__("source", 3), "step.source"),
])
def test_bad_step_is_refused_with_file_and_key(tmp_path, made, edit, key):
    doc = _doc(made)
    edit(doc["step"])
    path = tmp_path / "controller.json"
    with pytest.raises(controller.ControllerError) as e:
        controller.from_json(doc, path, verify_hash=False)
    msg = str(e.value)
    assert str(path) in msg and f"'{key}" in msg and "\n" not in msg


def test_step_on_a_controller_without_the_inputs_it_reads_is_refused(tmp_path, made):
    doc = _doc(made)
    with pytest.raises(controller.ControllerError) as e:
        stepper.parse(doc["step"], made.outputs, made.inputs[:7], tmp_path / "c.json", controller.ControllerError)
    assert "'step'" in str(e.value) and "feet_forward" in str(e.value)


def test_step_train_rig_writes_a_controller_the_harness_runs_with_the_same_verdicts(tmp_path, made):
    """The search's episode (runtime_c) and the harness (the generated C) judge a push alike; a
    quiet stand takes no step; `write` makes a controller that loads with the section given."""
    from ontogeny.harness import driver as harness
    from ontogeny.recovery import step_train
    from ontogeny.train import step_search

    rig = step_search.StepRig(BASE)
    p = stepper.vector(made.step)
    fell, _, taken, _ = rig.run(p, None, duration_s=3.0)
    assert not fell and taken == 0
    path = step_train.write(BASE, tmp_path, made.step["params"], source="test")
    again = controller.load(path)
    assert again.step["params"] == made.step["params"] and again.step["source"] == "test"
    b = harness.build(path)
    floor = rig.standing_com_height - rig.fall.com_drop
    pushes = [{"angle_deg": 315.0, "force_N": 450.0, "duration_s": 0.1, "body": "pelvis", "onset_s": 1.5},
              {"angle_deg": 90.0, "force_N": 200.0, "duration_s": 0.1, "body": "thorax", "onset_s": 1.5}]
    verdicts, steps = [], []
    for d in pushes:
        a = math.radians(d["angle_deg"])
        opt = f"{d['body']}:{d['force_N']!r}:{math.cos(a)!r},{math.sin(a)!r},0:{d['onset_s']!r}:{d['duration_s']!r}"
        beh = harness.run_json(b, ["--duration", repr(d["onset_s"] + 3.0), "--push", opt])["behaviour"]
        fell_rig = rig.run(p, d, window_s=3.0)[0]
        assert (beh["min_com_height_m"] < floor) == fell_rig, d
        verdicts.append(fell_rig)
        # the harness counts the generated stepper's steps as the episode counts runtime_c's
        assert beh["steps_taken"] == rig.run(p, d, window_s=3.0, stop_on_fall=False)[2], d
        steps.append(beh["steps_taken"])
    assert verdicts == [False, True]  # one stood, one fell: the verdicts are not both trivial
    assert max(steps) >= 1  # and the count is not trivially 0
    # walking: the harness's --command schedule is the episode's (ctl_set_command every tick), so
    # the steps and the COM's travel agree with runtime_c's; the harness measures after 2 s
    # (then a turn in place: the heading turns, as runtime_c's trace of the pelvis's yaw says)
    commands = [(0.5, 0.6, 0.0, 0.0), (1.5, 0.0, 0.0, 0.0), (4.0, 0.0, 0.0, 0.8)]
    beh = harness.run_json(b, ["--duration", "6.5", *[a for c in commands for a in ("--command", ":".join(map(repr, c)))]])
    beh = beh["behaviour"]
    fell, _, taken, _, com = rig.run(p, None, duration_s=6.5, commands=commands, stop_on_fall=False, offset_trace=True)
    assert beh["steps_taken"] == taken >= 2
    seg = beh["commands"]
    assert [(c["from_s"], c["forward_mps"], c["left_mps"], c["turn_radps"]) for c in seg] == commands
    assert seg[0]["measured_s"] is None  # 1 s long: shorter than the settling time
    k0, k1 = round(seg[1]["measured_from_s"] * 100), round((seg[1]["measured_from_s"] + seg[1]["measured_s"]) * 100)
    assert seg[1]["measured_from_s"] == pytest.approx(3.5) and k1 == 399
    assert seg[1]["measured_x_mps"] == pytest.approx((com[k1, 11] - com[k0, 11]) / (com[k1, 0] - com[k0, 0]), abs=1e-9)
    yaw = np.unwrap(com[:, 16])
    k0, k1 = round(seg[2]["measured_from_s"] * 100), round((seg[2]["measured_from_s"] + seg[2]["measured_s"]) * 100)
    turned = (yaw[k1] - yaw[k0]) / (com[k1, 0] - com[k0, 0])
    assert seg[2]["measured_turn_radps"] == pytest.approx(turned, abs=1e-9) and turned > 0.05  # to the left


def test_step_train_draws_follow_the_random_pushes_law():
    from ontogeny.train import step_search

    ds = step_search.draws(40, 3, max_impulse=60.0)
    assert ds == step_search.draws(40, 3, max_impulse=60.0)
    assert all(0.0 <= d["impulse_Ns"] < 60.0 and 0.05 <= d["duration_s"] <= 0.2 and 1.5 <= d["onset_s"] <= 4.0
               and d["body"] in ("thorax", "pelvis") for d in ds)
    assert [int(d["impulse_Ns"] // 10) for d in ds[:6]] == [0, 1, 2, 3, 4, 5]  # stratified


def test_step_train_command_writes_a_controller_and_its_record(tmp_path):
    """`ontogeny step-train` on a tiny budget: OUT/controller.json with a step section that loads,
    OUT/step_train.json with the command, the validation figure and the evaluations."""
    from ontogeny import cli

    out = tmp_path / "stepping"
    assert cli.main(["step-train", str(BASE), str(out), "--seed", "3", "--generations", "1", "--per-generation", "2",
                     "--popsize", "2", "--validation", "2", "--window", "1"]) == 0
    made = controller.load(out / "controller.json")
    record = json.loads((out / "step_train.json").read_text())
    assert made.step is not None and made.step["source"] == record["command"]
    assert record["validation_n"] == 2 and 0 <= record["best"]["validation_stood"] <= 2
    assert record["evaluations"] == 2 + 2 * 2 + 2  # validation of the prior, one generation, validation at its end
    assert made.network_json() == controller.load(BASE / "controller.json").network_json()


@pytest.mark.parametrize("args,words", [
    (["--min-impulse", "15"], "--min-impulse 15, --max-impulse 60: expected a bin edge"),
    (["--min-impulse", "60", "--max-impulse", "60"], "expected a bin edge"),
    (["--min-impulse", "nan"], "expected a bin edge"),
    (["--generations", "0"], "--generations"),
    (["--generations", "1000000"], "--generations 1000000: expected a whole number from 1 to 100000"),
    (["--popsize", "1"], "--popsize 1: expected a whole number from 2 to 1000"),
    (["--window", "100"], "--window 100: expected at most 60 s"),
    (["--seed", "99999999999999999999"], "argument --seed: expected a whole number from 0 to 4294967295"),
    (["OUT-TAKEN"], "holds a controller.json already"),
    (["BASE-STEPS"], "key 'step': BASE has a stepper already"),
    ([], "is or is inside BASE's folder"),  # OUT inside BASE (below)
])
def test_step_train_refusals_write_nothing(tmp_path, capsys, args, words):
    from ontogeny import cli

    base = tmp_path / "base"
    shutil.copytree(BASE, base)
    out = base / "stepping" if not args else tmp_path / "stepping"
    if args == ["BASE-STEPS"]:  # a base that has a stepper already
        shutil.copy(SHIPPED / "controller.json", base / "controller.json")
        args = ["--generations", "1"]
    if args == ["OUT-TAKEN"]:  # an OUT that holds a controller already
        out.mkdir()
        shutil.copy(BASE / "controller.json", out / "controller.json")
        args = []
    try:
        rc = cli.main(["step-train", str(base), str(out), *args])
    except SystemExit as exc:  # argparse's own refusals
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and words in err, err
    assert (sorted(p.name for p in out.iterdir()) == ["controller.json"] if "holds a controller" in words else not out.exists())
    assert sorted(p.name for p in base.iterdir()) == sorted(p.name for p in BASE.iterdir())


def test_fuzzed_step_sections_are_accepted_or_refused_in_one_line(tmp_path, made):
    """Any value in any key of a step section: the controller loads, or one line naming file and a
    step key refuses it (never another exception)."""
    from hypothesis import given, settings, strategies as hs

    values = hs.one_of(hs.none(), hs.booleans(), hs.integers(-10**20, 10**20), hs.floats(allow_nan=True),
                       hs.text(max_size=5), hs.lists(hs.integers(0, 3), max_size=3), hs.dictionaries(hs.text(max_size=3),
                                                                                                   hs.integers(), max_size=2))
    keys = list(stepper.PARAM_NAMES) + ["outputs", "source", "extra"]
    path = tmp_path / "controller.json"
    base_doc = _doc(made)

    @settings(max_examples=150, deadline=None, database=None)
    @given(hs.sampled_from(keys), values)
    def check(key, value):
        doc = copy.deepcopy(base_doc)
        if key in stepper.PARAM_NAMES:
            doc["step"]["params"][key] = value
        else:
            doc["step"][key] = value
        try:
            c = controller.from_json(doc, path, verify_hash=False)
        except controller.ControllerError as e:
            msg = str(e)
            assert str(path) in msg and "'step" in msg and "\n" not in msg
        else:
            assert c.step is not None and len(stepper.vector(c.step)) == stepper.NPARAM

    check()


SHIPPED = TRAINED_DIR / "stepping"


def test_the_shipped_stepper_is_its_spec_run_to_the_bit():
    """hierarchies/trained/stepping: the run folder of `ontogeny train hierarchies/specs/stepping.toml
    --seed 1` (its run.json's command, its README's): the shipped spec; the step section is the
    checkpoint's stepping result; and it stands the recorded number of the module's held-out
    validation pushes again (runtime_c's episode, deterministic)."""
    from ontogeny.core.paths import SPECS_DIR
    from ontogeny.train import perturb, spec as specmod, step_search, trainer as train

    made = controller.load(SHIPPED / "controller.json")
    meta = json.loads((SHIPPED / "run.json").read_text())
    assert meta["state"] == "done" and meta["command"].startswith("ontogeny train hierarchies/specs/stepping.toml ")
    assert f"--seed {meta['seed']}" in meta["command"] and meta["command"] in made.step["source"]
    assert (SHIPPED / "spec.toml").read_text() == (SPECS_DIR / "stepping.toml").read_text() == made.spec["text"]
    assert made.module_names == ["posing", "standing", "recovery"]
    done = train.load_checkpoint(SHIPPED / "checkpoint.pkl")["completed"]["stepping"]
    assert stepper.vector(made.step) == stepper.vector(stepper.section([done["params"].get(n, stepper.DEFAULTS[n])
                                                                         for n in stepper.PARAM_NAMES]))
    m = specmod.load(SHIPPED / "spec.toml").module("stepping")
    rig = step_search.StepRig(SHIPPED)
    val = perturb.draw_validation(m.perturb, m.validation_episodes, meta["seed"], m.index, rig.sim.body_id)
    p = stepper.vector(made.step)
    stood = sum(not rig.run(p, d, duration_s=m.task.duration_s)[0] for d in val)
    assert stood == done["validation_stood"] == meta["modules"][-1]["validation_stood"]
    assert (SHIPPED / "README.md").read_text().count(meta["command"]) == 1


GOAL_DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "sp.h"
static int law(double px, double py, double yaw, double gx, double gy, double cmd[3]) {
  sp_body b;
  double goal[3];
  memset(&b, 0, sizeof(b));
  b.pelvis_pos[0] = px, b.pelvis_pos[1] = py, b.pelvis_pos[2] = 1.0;
  b.pelvis_x[0] = cos(yaw), b.pelvis_x[1] = sin(yaw);
  goal[0] = gx, goal[1] = gy, goal[2] = 1.0;
  return sp_goal_command(&b, goal, cmd);
}
int main(void) {
  const double rx = SP_REST_HAND_FORWARD + SP_REACH_OFFSET_FORWARD, ry = SP_REST_HAND_LEFT + SP_REACH_OFFSET_LEFT;
  double c[3];
  int r;
  r = law(0, 0, 0, rx + 0.02, ry - 0.02, c); /* at the reach point: arrived, stand */
  printf("at %d %a %a %a\n", r, c[0], c[1], c[2]);
  r = law(0, 0, 0, 4.0, ry, c); /* far, on the reach point's line ahead: walk at the top speed, no turn */
  printf("ahead %d %a %a\n", r, c[0], fabs(c[2]));
  r = law(1, 2, 1.0, 1 - 3 * cos(1.0), 2 - 3 * sin(1.0), c); /* behind, facing away: turn, no walk */
  printf("behind %d %a %a\n", r, c[0], fabs(c[2]));
  r = law(0, 0, 0, rx - 0.3, ry, c); /* just past it: back up, slowly */
  printf("past %d %a\n", r, c[0]);
  r = law(0, 0, 0, NAN, 0, c);
  printf("nan %d %a %a %a\n", r, c[0], c[1], c[2]);
  return 0;
}
"""


HEADING_DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "sp.h"
static int law(double yaw, double heading, double f, double l, double t, double cmd[3]) {
  sp_body b;
  const double want[3] = {f, l, t};
  memset(&b, 0, sizeof(b));
  b.pelvis_pos[2] = 1.0, b.pelvis_x[0] = cos(yaw), b.pelvis_x[1] = sin(yaw);
  return sp_heading_command(&b, heading, want, cmd);
}
int main(void) {
  double c[3];
  int r;
  r = law(0.5, 0.5, 0.6, 0.1, 0.2, c); /* on its heading: the command as it is */
  printf("on %d %a %a %a\n", r, c[0], c[1], c[2]);
  r = law(0.5, 0.7, 0.6, 0.0, 0.0, c); /* 0.2 rad to the left of it: turn left */
  printf("left %d %a\n", r, c[2]);
  r = law(3.0, -3.0 + 4.0 * 3.14159265358979323846, 0.6, 0.0, 0.0, c); /* 0.28 rad to the left, across +-pi, wound */
  printf("wrap %d %a\n", r, c[2]);
  r = law(0.0, -3.0, 0.6, 0.0, 0.5, c); /* far to the right: the extra clamped */
  printf("far %d %a\n", r, c[2]);
  r = law(0.0, 1.0, 0.0, 0.0, 0.0, c); /* a stand stays one */
  printf("stand %d %a %a %a\n", r, c[0], c[1], c[2]);
  r = law(0.0, NAN, 0.6, 0.0, 0.0, c);
  printf("nan %d %a %a %a\n", r, c[0], c[1], c[2]);
  return 0;
}
"""


def _steering_driver(tmp_path, made, name: str, source: str) -> tuple:
    """A C driver of the generated steering laws, built against made's C as prefix sp and run:
    its lines by first word ({word: the rest}), and sp.h's text."""
    codegen.write_files(codegen.render(made, prefix="sp"), tmp_path)
    (tmp_path / f"{name}.c").write_text(source)
    sh([CC, *C99, f"{name}.c", "sp.c", "-o", name, "-lm"], cwd=tmp_path)
    out = dict((w[0], w[1:]) for w in (line.split() for line in subprocess.run(
        [str(tmp_path / name)], capture_output=True, text=True, check=True).stdout.splitlines()))
    return out, (tmp_path / "sp.h").read_text()


def test_heading_command_closes_the_loop_on_the_heading(tmp_path, made):
    """<prefix>_heading_command: on its heading the command as given; off it, the turn rate plus
    the gain times the heading still to turn (across +-pi the short way), the sum clamped; a
    stand stays 0, 0, 0; a NaN heading -1 and 0, 0, 0."""
    import math

    out, h = _steering_driver(tmp_path, made, "heading", HEADING_DRIVER)
    gain, most = (float(h.split(f"#define SP_HEADING_{n} ")[1].split()[0]) for n in ("GAIN_PER_S", "TURN_RADPS"))
    num = lambda v: float.fromhex(v)  # noqa: E731
    assert out["on"][0] == "0" and [num(v) for v in out["on"][1:]] == pytest.approx([0.6, 0.1, 0.2], abs=1e-12)
    assert num(out["left"][1]) == pytest.approx(gain * 0.2, abs=1e-9) and out["left"][0] == "0"
    assert num(out["wrap"][1]) == pytest.approx(min(most, gain * (2 * math.pi - 6.0)), abs=1e-9)
    assert num(out["far"][1]) == -most  # the turn all told at most the law's (or the one told, if faster)
    assert out["stand"] == ["0", "0x0p+0", "0x0p+0", "0x0p+0"]
    assert out["nan"] == ["-1", "0x0p+0", "0x0p+0", "0x0p+0"]


def test_goal_command_turns_walks_and_stops_at_the_reach_point(tmp_path, made):
    """<prefix>_goal_command: arrived (1, 0, 0, 0) at the reach point; far ahead on its line, the
    top speed and no turn; behind, a turn at the top rate and no walk; just past, back at the near
    speed; a NaN goal -1 and 0, 0, 0."""
    out, h = _steering_driver(tmp_path, made, "goal", GOAL_DRIVER)
    const = {n: float(h.split(f"#define SP_GOAL_{n} ")[1].split()[0])
             for n in ("SPEED_MPS", "NEAR_MPS", "TURN_RADPS", "GAIN_PER_S")}
    assert out["at"] == ["1", "0x0p+0", "0x0p+0", "0x0p+0"]
    assert out["ahead"][0] == "0" and float.fromhex(out["ahead"][1]) == const["SPEED_MPS"]
    assert float.fromhex(out["ahead"][2]) < 1e-12
    assert out["behind"][0] == "0" and float.fromhex(out["behind"][1]) == 0.0
    assert float.fromhex(out["behind"][2]) == const["TURN_RADPS"]
    assert out["past"][0] == "0" and float.fromhex(out["past"][1]) == max(-const["NEAR_MPS"], -0.3 * const["GAIN_PER_S"])
    assert out["nan"] == ["-1", "0x0p+0", "0x0p+0", "0x0p+0"]
