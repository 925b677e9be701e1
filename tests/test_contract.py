"""The generated folder carries the whole contract (issue 12): sensing, the reach state machine,
the model and its check, and a MuJoCo adapter whose example reproduces the harness.

- runtime_c/ont_sense.c is generator/templates_sensing.py's rendering, and every generated
  <prefix>.c carries the same text: one definition of the sensing;
- the constants the generator computes from the model (standing COM height, rest hand) equal
  runtime_c's ont_character_init's to the bit;
- the generated sensing and reach state machine equal runtime_c's ont_sense to the bit on
  random and adversarial bodies (tests/c/gen_contract.c); NaN bodies give zero torque;
- example_mujoco.c, compiled with only the generated folder and MuJoCo, reproduces
  `ontogeny harness RUN --duration 10` to the last bit for the shipped standing and reaching
  controllers (final qpos and qvel, reaches, returns, fell);
- the adapter refuses a model that differs, saying what differs.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ontogeny import controller, harness, mujoco_build, runtime
from ontogeny.generator import codegen, model_contract, templates_sensing
from ontogeny.paths import DEFAULT_MODEL

REPO = Path(__file__).resolve().parents[1]
TESTS_C = REPO / "tests" / "c"
CC = os.environ.get("CC", "cc")
C99 = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-ffp-contract=off", "-O2"]
SHIPPED = {"standing": harness.SHIPPED["standing"], "reaching": harness.SHIPPED["reaching"]}


def sh(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600, **kw)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, cmd))} -> {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r.stdout


def shipped(name: str) -> Path:
    path = SHIPPED[name]
    if not path.is_file():
        pytest.fail(f"{path}: the shipped {name} controller is missing")
    return path


def generate(path: Path, out: Path, prefix: str) -> Path:
    codegen.generate(path, out, prefix=prefix)
    return out


def test_runtime_sense_is_the_template_rendering(tmp_path):
    assert (REPO / "runtime_c" / "ont_sense.c").read_text() == templates_sensing.runtime_source(), \
        "runtime_c/ont_sense.c is stale: python -m ontogeny.generator.templates_sensing --write"
    d = generate(shipped("reaching"), tmp_path / "g", "g")
    assert templates_sensing.core("g", static=True) in (d / "g.c").read_text()


@pytest.mark.parametrize("name", ["standing", "reaching"])
def test_model_constants_equal_the_runtime_to_the_bit(name):
    path = shipped(name)
    k = model_contract.for_controller(controller.load(path), path)
    t = harness.tasks(controller.load(path), path)
    sim = runtime.Simulator(t.model, passive_springs=t.passive_springs)
    assert k.standing_com_height == sim.standing_com_height
    assert k.rest_hand == tuple(sim.rest_hand.tolist())
    assert k.reach == (name == "reaching")
    import ctypes

    scale = (ctypes.c_double * 5).in_dll(runtime.lib(), "ont_sense_scale")  # what training divided by
    assert k.scales == tuple(scale)


SANITIZE = ["-O1", "-g", "-fsanitize=address,undefined,float-divide-by-zero", "-fno-sanitize-recover=all"]


@pytest.mark.parametrize("name,flags", [("standing", []), ("reaching", []), ("reaching", SANITIZE)])
def test_generated_sensing_and_reach_equal_runtime_c_to_the_bit(tmp_path, name, flags):
    d = generate(shipped(name), tmp_path / "g", "g")
    exe = tmp_path / "gen_contract"
    sh([CC, *C99, *flags, f"-I{d}", f"-I{REPO / 'runtime_c'}", TESTS_C / "gen_contract.c", d / "g.c",
        REPO / "runtime_c" / "ont_sense.c", "-lm", "-o", exe])
    sim = runtime.Simulator()
    out = sh([exe, 20000, repr(sim.standing_com_height)])
    assert "failures 0" in out, out


def _example(tmp_path: Path, name: str, prefix: str) -> Path:
    """example_mujoco built from the generated folder and MuJoCo alone."""
    d = generate(shipped(name), tmp_path / prefix, prefix)
    exe = d / "example_mujoco"
    lib = mujoco_build.library_path()
    sh([CC, *C99, f"-I{d}", "-isystem", mujoco_build.include_dir(), d / "example_mujoco.c", d / f"{prefix}.c",
        lib, f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    return exe


@pytest.mark.parametrize("name,prefix", [("standing", "stand"), ("reaching", "reach")])
def test_example_mujoco_reproduces_the_harness_bit_for_bit(tmp_path, name, prefix):
    exe = _example(tmp_path, name, prefix)
    model = exe.parent / "humanoid27.xml"  # the generated folder's copy of the trained model
    assert model.read_bytes() == DEFAULT_MODEL.read_bytes()
    ours = json.loads(sh([exe, model, 10]))
    b = harness.build(shipped(name))
    rep = harness.run_json(b, ["--duration", 10])
    fs, beh = rep["final_state"], rep["behaviour"]
    assert ours["steps"] == rep["run"]["steps"] == 5000
    np.testing.assert_array_equal(np.array(ours["qpos"]), np.array(fs["qpos"]), err_msg="final qpos differs")
    np.testing.assert_array_equal(np.array(ours["qvel"]), np.array(fs["qvel"]), err_msg="final qvel differs")
    assert (ours["reaches"], ours["returns"], ours["fell"]) == (beh["reaches"], beh["returns"], beh["fell"])
    assert ours["faults"] == 0 and not ours["fell"]
    if name == "reaching":
        assert ours["reaches"] >= 1 and ours["returns"] >= 1


def test_the_adapter_says_what_differs(tmp_path):
    exe = _example(tmp_path, "standing", "stand")
    xml = DEFAULT_MODEL.read_text()
    cases = {
        "range": (xml.replace('name="lumbar_flexion" axis="0 1 0" range="-0.5 0.9"',
                              'name="lumbar_flexion" axis="0 1 0" range="-0.5 1.1"', 1), "joint 'lumbar_flexion' has range"),
        "mass": (xml.replace('size="0.08" mass="11.7367"', 'size="0.08" mass="15"', 1), "the total mass differs"),
        "joint": (xml.replace('"lumbar_flexion"', '"lumbar_flex"'), "no joint named 'lumbar_flexion'"),
        "extra joint": (xml.replace('<joint name="lumbar_flexion"', '<joint name="extra" axis="1 0 0" range="-0.1 0.1"/>\n'
                                    '        <joint name="lumbar_flexion"', 1), "has 28 hinge joints, trained with 27"),
    }
    for key, (text, message) in cases.items():
        assert text != xml, key
        model = tmp_path / f"{key}.xml"  # the model names no other file
        model.write_text(text)
        r = subprocess.run([str(exe), str(model), "0.1"], capture_output=True, text=True, timeout=60)
        assert r.returncode == 1 and message in r.stderr, (key, r.stderr)


def test_header_states_the_contract(tmp_path):
    d = generate(shipped("reaching"), tmp_path / "g", "hero")
    h = (d / "hero.h").read_text()
    k = model_contract.for_controller(controller.load(shipped("reaching")), shipped("reaching"))
    assert f"#define HERO_STANDING_COM_HEIGHT {k.standing_com_height!r}" in h
    for text in ('#define HERO_MODEL_FILE "humanoid27.xml"', f'#define HERO_MODEL_SHA256 "{k.model_sha256}"',
                 "#define HERO_PASSIVE_SPRINGS 0", "#define HERO_REACH 1", "#define HERO_REACH_OFFSET_FORWARD 0.45",
                 "#define HERO_REACH_OFFSET_UP 0.19", "#define HERO_REACH_TOLERANCE 0.1", "#define HERO_REACH_HOLD_FRAMES 100",
                 "foot_r", "subtree_com", "mj_step1", "hero_check_model", "right-hand rule"):
        assert text in h, text
    assert re.search(r"hero_control_step_body\(hero_state\* s, const hero_body\* b\);", h)


def test_several_humanoids_in_one_scene(tmp_path):
    """Three reaching humanoids in one mjData (names prefixed by MjSpec.attach): each found by
    its prefix, put in its rest pose, all stepped with one g_mj_control_all; all stand and reach,
    and the adapter's ticks allocate nothing."""
    import mujoco

    parent = mujoco.MjSpec.from_file(str(DEFAULT_MODEL))
    for key in list(parent.keys):
        parent.delete(key)
    for prefix in ("b_", "c_"):
        child = mujoco.MjSpec.from_file(str(DEFAULT_MODEL))
        for key in list(child.keys):
            child.delete(key)
        parent.worldbody.add_frame().attach_body(child.body("pelvis"), prefix, "")
    scene = tmp_path / "three.xml"
    scene.write_text(parent.to_xml())
    d = generate(shipped("reaching"), tmp_path / "g", "g")
    exe = tmp_path / "gen_scene"
    lib = mujoco_build.library_path()
    sh([CC, *C99, f"-I{d}", "-isystem", mujoco_build.include_dir(), TESTS_C / "gen_scene.c", d / "g.c", lib,
        f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    so = tmp_path / "gen_malloc_count.so"
    sh([CC, "-O2", "-shared", "-fPIC", TESTS_C / "gen_malloc_count.c", "-o", so])
    lines = sh([exe, scene, 8, 1.5, "-", "b_", "c_"], env=dict(os.environ, LD_PRELOAD=str(so))).split("\n")
    assert "allocations 0" in lines, lines  # 4000 ticks of three characters, nothing allocated
    rows = [line.split() for line in lines if line and not line.startswith("allocations")]
    assert [r[0] for r in rows] == ["-", "b_", "c_"], lines
    for r in rows:
        fields = dict(zip(r[1::2], map(int, r[2::2])))
        assert fields["fell"] == 0 and fields["faults"] == 0 and fields["reaches"] >= 1, lines


def test_passive_springs_travel_with_the_controller(tmp_path):
    """A spec with passive_springs: the header says so, the adapter applies the springs, and
    example_mujoco still reproduces the harness (which applies them too) to the last bit."""
    c = controller.load(shipped("standing"))
    text = c.spec["text"]
    c.spec = {**c.spec, "text": text.replace("\n[defaults]", "\npassive_springs = true\n\n[defaults]", 1)}
    assert c.spec["text"] != text
    path = tmp_path / "springs" / "controller.json"
    path.parent.mkdir()
    controller.save(c, path)
    d = generate(path, tmp_path / "sp", "sp")
    assert "#define SP_PASSIVE_SPRINGS 1" in (d / "sp.h").read_text()
    exe = d / "example_mujoco"
    lib = mujoco_build.library_path()
    sh([CC, *C99, f"-I{d}", "-isystem", mujoco_build.include_dir(), d / "example_mujoco.c", d / "sp.c",
        lib, f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    ours = json.loads(sh([exe, DEFAULT_MODEL, 2]))
    rep = harness.run_json(harness.build(path), ["--duration", 2])
    assert rep["model"]["passive_springs"] is True
    np.testing.assert_array_equal(np.array(ours["qpos"]), np.array(rep["final_state"]["qpos"]))
    unsprung = json.loads(sh([_example(tmp_path, "standing", "stand"), DEFAULT_MODEL, 2]))
    assert unsprung["qpos"] != ours["qpos"]  # the springs made a difference


def test_float_build_through_the_adapter(tmp_path):
    """--real float: the adapter and example compile warning-free with float checks, and stand."""
    d = tmp_path / "fl"
    codegen.generate(shipped("reaching"), d, prefix="fl", real="float")
    lib = mujoco_build.library_path()
    exe = d / "example_mujoco"
    sh([CC, *C99, "-Wdouble-promotion", "-Wfloat-conversion", f"-I{d}", "-isystem", mujoco_build.include_dir(),
        d / "example_mujoco.c", d / "fl.c", lib, f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    out = json.loads(sh([exe, DEFAULT_MODEL, 3]))
    assert not out["fell"] and out["faults"] == 0
