"""The generated MuJoCo adapter (<prefix>_mujoco.h) drives every model the harness drives (issue 17):

- example_mujoco.c, built from the generated folder and MuJoCo alone, reproduces `ontogeny
  harness RUN --duration 10` to the last bit (final qpos and qvel) for a controller trained on the
  fixed-tendon muscles (pair layer), a torque-trained one on the spatial muscles (general layer,
  moment arms from mjData each tick) and on the fixed-tendon ones, and one trained through the
  evolved lower motor layer;
- <prefix>_mj_init refuses, in one line naming the actuator, hinge or muscle, a model the
  controller cannot drive (a motor layer without its pairs, a missing antagonist, an actuator that
  is not a muscle, motors mixed with muscles, a renamed pair under the motor layer);
- several muscle humanoids in one scene (prefixed names) stand, and the ticks allocate nothing;
  the C++17 many-character example builds with -Werror -Wpedantic and runs; the float build too.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import C99, CC, sh

from ontogeny.harness import driver as harness
from ontogeny.core import mujoco_build
from ontogeny.generator import codegen

REPO = Path(__file__).resolve().parents[1]
TESTS_C = REPO / "tests" / "c"
MODELS = REPO / "hierarchies" / "models"
TRAINED = REPO / "hierarchies" / "trained"
FIXED, SPATIAL = MODELS / "humanoid27_muscles.xml", MODELS / "humanoid27_muscles_spatial.xml"


def run_dir(name: str) -> Path:
    path = TRAINED / name / "controller.json"
    if not path.is_file():
        pytest.fail(f"{path}: the shipped {name} controller is missing")
    return path.parent


def example(tmp_path: Path, name: str, real: str = "double", extra=()) -> Path:
    d = tmp_path / name
    codegen.generate(run_dir(name) / "controller.json", d, prefix="g", real=real)
    lib = mujoco_build.library_path()
    exe = d / "example_mujoco"
    sh([CC, *C99, *extra, f"-I{d}", "-isystem", mujoco_build.include_dir(), d / "example_mujoco.c", d / "g.c", lib,
        f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    return exe


# (shipped run, model the example and the harness run, actuation the adapter finds, harness --model given)
CASES = {
    "fixed-tendon muscles, trained on them": ("muscle-standing", FIXED, "muscle_pairs", False),
    "spatial muscles, torque-trained": ("standing", SPATIAL, "muscles", True),
    "fixed-tendon muscles, torque-trained": ("standing", FIXED, "muscle_pairs", True),
    "evolved lower motor layer": ("muscle-standing-evolved", FIXED, "muscle_pairs", False),
}


@pytest.mark.parametrize("case", list(CASES))
def test_example_mujoco_drives_muscles_as_the_harness_does_bit_for_bit(tmp_path, case):
    name, model, actuation, with_model = CASES[case]
    exe = example(tmp_path, name)
    ours = json.loads(sh([exe, model, 10]))
    rep = harness.run_json(harness.build(run_dir(name)), [*(["--model", model] if with_model else []), "--duration", 10])
    fs = rep["final_state"]
    assert (ours["actuation"], ours["muscles"]) == (actuation, 60 if model == SPATIAL else 54), ours
    assert ours["steps"] == rep["run"]["steps"] == 5000
    np.testing.assert_array_equal(np.array(ours["qpos"]), np.array(fs["qpos"]), err_msg="final qpos differs")
    np.testing.assert_array_equal(np.array(ours["qvel"]), np.array(fs["qvel"]), err_msg="final qvel differs")
    assert ours["fell"] == rep["behaviour"]["fell"] is False
    assert ours["faults"] == 0 and ours["engine_resets"] == 0


def test_the_torque_model_still_runs_as_motors(tmp_path):
    ours = json.loads(sh([example(tmp_path, "standing"), MODELS / "humanoid27.xml", 0.2]))
    assert (ours["actuation"], ours["muscles"], ours["faults"]) == ("motors", 0, 0)


def _refused(exe: Path, model: Path, message: str):
    r = subprocess.run([str(exe), str(model), "0.1"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and message in r.stderr and r.stdout == "", (model.name, r.stderr)


def test_the_adapter_refuses_muscle_models_it_cannot_drive(tmp_path):
    pd = example(tmp_path, "muscle-standing")
    layer = example(tmp_path, "muscle-standing-evolved")
    fixed, spatial = FIXED.read_text(), SPATIAL.read_text()
    neg = '    <general name="knee_r_flexion_neg" tendon="knee_r_flexion_neg"'
    assert neg in fixed
    lines = fixed.splitlines(keepends=True)
    cases = {  # (controller, model text, message)
        "no antagonist": (pd, "".join(x for x in lines if not x.startswith(neg)),
                          "hinge 'knee_r_flexion' has no muscle pulling it down"),
        "not a muscle": (pd, fixed.replace(neg, neg + ' gaintype="fixed" biastype="none" dyntype="none"', 1),
                         "('knee_r_flexion_neg'): in a muscle model every actuator must be a <muscle>"),
        "soft switching": (pd, fixed.replace(neg, neg + ' dynprm="0.01 0.04 0.1"', 1), "needs tausmooth 0"),
        "a motor too": (pd, fixed.replace("  </actuator>", '    <motor joint="knee_r_flexion" gear="1"/>\n  </actuator>', 1),
                        "joint 'knee_r_flexion' is driven by a motor (actuator 54)"),
        "spatial, no dorsiflexor": (pd, "".join(x for x in spatial.splitlines(keepends=True)
                                                if not x.startswith('    <general name="dorsiflexors_r"')),
                                    "hinge 'ankle_r_dorsiflexion' has no muscle pulling it up at rest"),
        "layer on motors": (layer, (MODELS / "humanoid27.xml").read_text(),
                            "evolved lower motor layer (trained on humanoid27_muscles.xml), which needs one antagonist "
                            "pair of muscles per hinge on fixed tendons; the character under pelvis has torque motors"),
        "layer on spatial": (layer, spatial, "has muscles on tendons spanning several joints"),
        "layer, pair renamed": (layer, fixed.replace('<general name="knee_r_flexion_pos"', '<general name="knee_r_ext"', 1),
                                "joint 'knee_r_flexion' is pulled up by muscle 'knee_r_ext', but the motor layer was "
                                "evolved with 'knee_r_flexion_pos'"),
    }
    for key, (exe, text, message) in cases.items():
        model = tmp_path / f"{key.replace(' ', '_').replace(',', '')}.xml"
        model.write_text(text)
        _refused(exe, model, message)
    for exe in (pd, layer):  # the trained model itself: nothing to say
        r = subprocess.run([str(exe), str(FIXED), "0.1"], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and r.stderr == "", r.stderr


@pytest.mark.parametrize("name,model", [("muscle-standing", FIXED), ("standing", SPATIAL)])
def test_muscle_humanoids_in_one_scene_allocate_nothing(tmp_path, name, model):
    """Two muscle humanoids in one mjData (names prefixed by MjSpec.attach, tendons and muscles
    too): each finds its own muscles, both stand, 1000 ticks allocate nothing."""
    import mujoco

    parent = mujoco.MjSpec.from_file(str(model))
    for key in list(parent.keys):
        parent.delete(key)
    child = mujoco.MjSpec.from_file(str(model))
    for key in list(child.keys):
        child.delete(key)
    parent.worldbody.add_frame().attach_body(child.body("pelvis"), "b_", "")
    scene = tmp_path / "two.xml"
    scene.write_text(parent.to_xml())
    d = tmp_path / "g"
    codegen.generate(run_dir(name) / "controller.json", d, prefix="g")
    exe = tmp_path / "gen_scene"
    lib = mujoco_build.library_path()
    sh([CC, *C99, f"-I{d}", "-isystem", mujoco_build.include_dir(), TESTS_C / "gen_scene.c", d / "g.c", lib,
        f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    so = tmp_path / "gen_malloc_count.so"
    sh([CC, "-O2", "-shared", "-fPIC", TESTS_C / "gen_malloc_count.c", "-o", so])
    lines = sh([exe, scene, 2, 1.5, "-", "b_"], env=dict(os.environ, LD_PRELOAD=str(so))).split("\n")
    assert "allocations 0" in lines, lines
    rows = [line.split() for line in lines if line and not line.startswith("allocations")]
    assert [r[0] for r in rows] == ["-", "b_"], lines
    for r in rows:
        fields = dict(zip(r[1::2], map(int, r[2::2])))
        assert fields["fell"] == 0 and fields["faults"] == 0, lines


@pytest.mark.parametrize("name", ["muscle-standing", "muscle-standing-evolved"])
def test_cxx_and_float_builds_of_a_muscle_adapter(tmp_path, name):
    """example_mujoco_many.cpp as C++17 under -Wall -Wextra -Werror -Wpedantic -Wuseless-cast runs
    four muscle characters; the float build compiles with the float warnings and stands."""
    d = tmp_path / "g"
    codegen.generate(run_dir(name) / "controller.json", d, prefix="g")
    lib = mujoco_build.library_path()
    obj = tmp_path / "g.o"
    sh([CC, *C99, "-c", d / "g.c", "-o", obj])
    cxx = os.environ.get("CXX", "c++")
    exe = tmp_path / "many"
    sh([cxx, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wuseless-cast", "-O1", f"-I{d}", "-isystem",
        mujoco_build.include_dir(), d / "example_mujoco_many.cpp", obj, lib, f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    assert sh([exe, FIXED, 4, 1]).rstrip().endswith("ok")
    fl = example(tmp_path, name, real="float", extra=["-Wdouble-promotion", "-Wfloat-conversion"])
    out = json.loads(sh([fl, FIXED, 2]))
    assert out["actuation"] == "muscle_pairs" and not out["fell"] and out["faults"] == 0, out
