"""The step reflex (ontogeny.core.reflex; issue 15): the generated C against the Python reference to
the last bit, its validation, and what it does to a pushed character in the harness."""

from __future__ import annotations

import copy
import json
import math
import subprocess

import numpy as np
import pytest

from conftest import C99, CC, sh
from ontogeny.core import controller, reflex
from ontogeny.recovery import reflex_build
from ontogeny.harness import driver as harness
from ontogeny.generator import codegen
from ontogeny.core.paths import REPO_DIR, TRAINED_DIR

SCHEDULES = REPO_DIR / "docs" / "push-feasibility" / "schedules"
SHIPPED = TRAINED_DIR / "recovery-cma-reflex"
BASE = TRAINED_DIR / "recovery-cma"


@pytest.fixture(scope="module")
def shipped():
    return controller.load(SHIPPED / "controller.json")


def _sequence(ctl, n=720, seed=3):
    """Inputs, frame by frame: standing noise, a forward push (velocity jumps of 0.05 m/s a frame
    for 10 frames), a left one just after its schedule ends, a NaN frame (the reflex resets), a backward push before it is armed again and
    one after, then a left push while that one plays."""
    names = [i["name"] for i in ctl.inputs]
    scale = [float(i.get("scale", 1.0)) for i in ctl.inputs]
    rng = np.random.default_rng(seed)
    x = rng.normal(0.0, 1e-3, (n, len(names)))
    x[:, names.index("bias")] = 1.0
    vf, vl = np.cumsum(rng.normal(0, 1e-5, n)), np.cumsum(rng.normal(0, 1e-5, n))
    vf[150:160] += 0.05 * np.arange(1, 11)
    vf[160:] += 0.5
    vl[288:298] += 0.05 * np.arange(1, 11)  # just after the forward one ended: not armed again yet
    vl[298:] += 0.5
    vf[360:370] -= 0.06 * np.arange(1, 11)  # 60 frames after the NaN at 300: not armed yet
    vf[370:] -= 0.6
    vf[520:530] -= 0.05 * np.arange(1, 11)  # armed: fires
    vf[530:] -= 0.5
    vl[560:570] += 0.05 * np.arange(1, 11)  # while the backward one plays: ignored
    vl[570:] += 0.5
    x[:, names.index("vel_forward")] = vf / scale[names.index("vel_forward")]
    x[:, names.index("vel_left")] = vl / scale[names.index("vel_left")]
    x[300, 0] = math.nan
    return x


DRIVER = r"""
#include <stdio.h>
#include "rx.h"
#include "cases.inc"
int main(void) {
  rx_state s, off; /* off: the same controller with s->reflex_on = 0 */
  rx_real net[RX_NJOINT];
  int k, j, off_differs = 0;
  rx_init(&s);
  rx_init(&off);
  off.reflex_on = 0;
  for (k = 0; k < NFRAME; k++) {
    int st = rx_network(inputs[k], s.mask, net);
    rx_control_step(&s, inputs[k]);
    rx_control_step(&off, inputs[k]);
    printf("%d %d %d %d", k, st, s.reflex_active, s.reflex_fired);
    for (j = 0; j < RX_NJOINT; j++) {
      printf(" %a %a", net[j], s.target[j]);
      if (off.target[j] != net[j] || off.reflex_active != -1 || off.reflex_fired != 0) off_differs = 1;
    }
    printf("\n");
  }
  printf("off %d\n", off_differs);
  return 0;
}
"""


def test_generated_reflex_matches_the_python_reference_to_the_bit(tmp_path, shipped):
    codegen.write_files(codegen.render(shipped, prefix="rx"), tmp_path)
    x = _sequence(shipped)
    rows = ",\n".join("{" + ", ".join(repr(float(v)) if math.isfinite(v) else "NAN" for v in r) + "}" for r in x)
    (tmp_path / "cases.inc").write_text(f"#include <math.h>\n#define NFRAME {len(x)}\n"
                                        f"static const double inputs[NFRAME][RX_NINPUT] = {{\n{rows}\n}};\n")
    (tmp_path / "driver.c").write_text(DRIVER)
    sh([CC, *C99, "driver.c", "rx.c", "-o", "driver", "-lm"], cwd=tmp_path)
    out = subprocess.run([str(tmp_path / "driver")], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out.pop() == "off 0"  # reflex_on = 0: the network's targets, every frame, nothing playing or fired

    player = reflex.Player(shipped.reflex, shipped.output_names, shipped.control_hz)
    lo, hi = [o["lo"] for o in shipped.outputs], [o["hi"] for o in shipped.outputs]
    names = [i["name"] for i in shipped.inputs]
    fi, li = names.index("vel_forward"), names.index("vel_left")
    sf, sl = (float(shipped.inputs[i]["scale"]) for i in (fi, li))
    played = []
    for k, line in enumerate(out):
        words = line.split()
        status, active, fired = int(words[1]), int(words[2]), int(words[3])
        net = [float.fromhex(w) for w in words[4::2]]
        got = [float.fromhex(w) for w in words[5::2]]
        if status != 0:
            player.reset()
            want, ref_active = net, -1
        else:
            want = list(net)
            ref_active = player.frame(x[k, fi] * sf, x[k, li] * sl, want, lo, hi)
        assert active == ref_active, f"frame {k}"
        assert fired == player.fired, f"frame {k}: the firing counter"
        assert [v.hex() for v in got] == [v.hex() for v in want], f"frame {k}"
        played.append(active)
    played = np.array(played)
    direction = [s["direction"] for s in shipped.reflex["schedules"]]
    # the forward push fires a forward schedule on its first frame and plays it for its duration
    assert played[149] == -1 and direction[played[150]] == "forward"
    n_fwd = int(round(shipped.reflex["schedules"][played[150]]["end_s"] * shipped.control_hz))
    assert (played[150:150 + n_fwd - 1] == played[150]).all() and played[150 + n_fwd] == -1
    assert (played[150 + n_fwd:300] == -1).all()  # a jump right after a schedule ends fires nothing
    assert (played[300:520] == -1).all()  # NaN reset; the jump at 360 came before it was armed again
    assert direction[played[520]] == "backward" and (played[520:650] == played[520]).all()
    assert played.max() < len(direction) and (played[:150] == -1).all()
    # an offset was really added: targets differ from the network's while a schedule plays
    words = out[200].split()
    assert words[4::2] != words[5::2]
    # the counter: the forward and the backward firings, kept through the NaN frame's reset
    assert player.fired == 2 and int(out[-1].split()[3]) == 2 and int(out[299].split()[3]) == int(out[301].split()[3]) == 1


def _doc():
    return json.loads((SHIPPED / "controller.json").read_text())


@pytest.mark.parametrize("edit, key", [
    (lambda r: r["schedules"][0].__setitem__("direction", "up"), "reflex.schedules[0].direction"),
    (lambda r: r["schedules"][0].__setitem__("threshold", -1.0), "reflex.schedules[0].threshold"),
    (lambda r: r["schedules"][0]["outputs"].__setitem__(0, "tail"), "reflex.schedules[0].outputs[0]"),
    (lambda r: r["schedules"][0]["offsets_rad"].pop(), "reflex.schedules[0].offsets_rad"),
    (lambda r: r["schedules"][0]["offsets_rad"][2].__setitem__(1, float("nan")), "reflex.schedules[0].offsets_rad[2][1]"),
    (lambda r: r["schedules"][0]["knots_s"].__setitem__(1, 0.01), "reflex.schedules[0].knots_s[1]"),
    (lambda r: r["schedules"][0].__setitem__("end_s", 0.5), "reflex.schedules[0].end_s"),
    (lambda r: r.__setitem__("speed", 1), "reflex.speed"),
    (lambda r: r.__setitem__("schedules", []), "reflex.schedules"),
    (lambda r: r["schedules"].append(dict(r["schedules"][0])), "reflex.schedules["),  # a copy that never fires
])
def test_bad_reflex_is_refused_with_file_and_key(tmp_path, edit, key):
    doc = _doc()
    edit(doc["reflex"])
    path = tmp_path / "controller.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(controller.ControllerError) as e:
        controller.from_json(doc, path, verify_hash=False)
    assert str(path) in str(e.value) and f"'{key}" in str(e.value)


def test_reflex_is_in_the_hash_and_absent_reflex_keeps_old_hashes(shipped):
    base = controller.load(BASE / "controller.json")
    assert json.loads((BASE / "controller.json").read_text())["hash"] == base.compute_hash()
    assert shipped.compute_hash() != base.compute_hash()
    edited = copy.deepcopy(shipped)
    edited.reflex["schedules"][0]["threshold"] *= 1.01
    assert edited.compute_hash() != shipped.compute_hash()
    # the network, inputs and outputs are recovery-cma's: only the reflex was added
    assert shipped.network_json() == base.network_json() and shipped.outputs == base.outputs


def test_cli_builds_the_shipped_reflex_from_its_bands(tmp_path, shipped):
    """`python -m ontogeny.recovery.reflex_build` with the trained bands' files and thresholds makes the reflex
    `ontogeny reflex-train` wrote: one definition of a schedule, whichever command appends it."""
    args = []
    for sched in shipped.reflex["schedules"]:
        args += ["--schedule", f"{sched['direction']}={SHIPPED / sched['source']}@{sched['threshold']!r}"]
    assert reflex_build.main([str(BASE), str(tmp_path), *args]) == 0
    made = controller.load(tmp_path / "controller.json")
    strip = [{k: v for k, v in s.items() if k != "source"} for s in made.reflex["schedules"]]
    assert strip == [{k: v for k, v in s.items() if k != "source"} for s in shipped.reflex["schedules"]]
    assert made.reflex["arm_s"] == shipped.reflex["arm_s"] and made.reflex["quiet"] == shipped.reflex["quiet"]


def test_cli_default_threshold_is_the_smallest_searched_force_per_mass_and_rate(tmp_path):
    """Without @THRESHOLD: the first-frame velocity jump of the schedule's smallest force, F / M / rate."""
    from ontogeny.core.model import describe, load

    file = SCHEDULES / "robust-backward-small.json"  # a probe.py search's file
    assert reflex_build.main([str(BASE), str(tmp_path), "--schedule", f"backward={file}", "--arm-s", "0.5",
                        "--quiet", "0.02"]) == 0
    made = controller.load(tmp_path / "controller.json")
    forces = json.loads(file.read_text())["forces_N"]
    mass = describe(load()).total_mass
    (sched,) = made.reflex["schedules"]
    assert sched["threshold"] == min(forces) / mass / made.control_hz and sched["direction"] == "backward"
    assert made.reflex["arm_s"] == 0.5 and made.reflex["quiet"] == 0.02
    assert reflex.Player(made.reflex, made.output_names, made.control_hz).arm_frames == 50
    assert "forces_N" not in sched  # the probe's record is not a reflex key


def test_cli_refuses_a_bad_schedule_argument(tmp_path, capsys):
    assert reflex_build.main([str(BASE), str(tmp_path), "--schedule", "up=x.json"]) == 2
    assert "--schedule" in capsys.readouterr().err
    assert reflex_build.main([str(BASE), str(tmp_path), "--schedule", f"forward={SCHEDULES / 'robust-forward.json'}@x"]) == 2
    assert "@THRESHOLD" in capsys.readouterr().err
    assert not (tmp_path / "controller.json").exists()


def test_harness_with_the_reflex_stands_40_Ns_forward_where_recovery_cma_falls():
    """Real physics, the generated C in the harness: a 0.1 s, 400 N thorax push forward."""
    push = ["--duration", "8", "--push", "thorax:400:1,0,0:2:0.1"]
    with_reflex = harness.run_json(harness.build(SHIPPED), push)["behaviour"]
    without = harness.run_json(harness.build(BASE), push)["behaviour"]
    assert without["fell"] and not with_reflex["fell"]
    assert with_reflex["reflex_fired"] >= 1 and without["reflex_fired"] == 0  # the controller's counter
    quiet = harness.run_json(harness.build(SHIPPED), ["--duration", "20"])["behaviour"]
    assert not quiet["fell"] and quiet["reflex_fired"] == 0
