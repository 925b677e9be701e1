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
- the adapter refuses a model that differs, saying what differs;
- a push through the adapter (<prefix>_mj_push_init, <prefix>_mj_apply_pushes) is `ontogeny
  harness --push`'s, to the last bit.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import C99, CC, sh

from ontogeny.core import contract, controller, mujoco_build, runtime
from ontogeny.harness import driver as harness
from ontogeny.generator import codegen, model_contract, templates_sensing
from ontogeny.core.paths import DEFAULT_MODEL

REPO = Path(__file__).resolve().parents[1]
TESTS_C = REPO / "tests" / "c"
SHIPPED = {"standing": harness.SHIPPED["standing"], "reaching": harness.SHIPPED["reaching"],
           "recovery": harness.SHIPPED["recovery"],  # recovery: a network of all 15 inputs
           "reflex": harness.SHIPPED["recovery"].parents[1] / "recovery-cma-reflex" / "controller.json"}  # a step reflex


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

    scale = (ctypes.c_double * contract.NINPUT).in_dll(runtime.lib(), "ont_sense_scale")  # what training divided by
    assert k.scales == tuple(scale)


SANITIZE = ["-O1", "-g", "-fsanitize=address,undefined,float-divide-by-zero", "-fno-sanitize-recover=all"]


@pytest.mark.parametrize("name,flags", [("standing", []), ("reaching", []), ("reaching", SANITIZE), ("recovery", []),
                                        ("recovery", SANITIZE)])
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


@pytest.mark.parametrize("name,prefix", [("standing", "stand"), ("reaching", "reach"), ("recovery", "recov")])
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
    if name in ("reaching", "recovery"):
        assert ours["reaches"] >= 1 and ours["returns"] >= 1


def test_the_adapter_says_what_differs(tmp_path):
    """Each model variant that makes the character fall (or changes what it was trained on) is
    refused at start-up with a message naming it; what prepare_model fixes runs, with a note."""
    exe = _example(tmp_path, "standing", "stand")
    xml = DEFAULT_MODEL.read_text()
    thorax = 'size="0.13" mass="21.65898"'
    cases = {
        "armature 0": (xml.replace('armature="0.05" damping="0"', 'armature="0" damping="0"', 1),
                       "joint 'lumbar_flexion' has armature 0 kg m^2, trained with 0.05"),
        "mass moved": (xml.replace(thorax, 'size="0.13" mass="16.65898"', 1)
                       .replace('size="0.06" mass="9.32917"', 'size="0.06" mass="11.82917"'),
                       "body 'thorax' has mass 21.859 kg, trained with 26.859 kg"),
        "axis flipped": (xml.replace('name="knee_r_flexion" axis="0 1 0"', 'name="knee_r_flexion" axis="0 -1 0"', 1),
                         "joint 'knee_r_flexion' has axis (0 -1 0), trained with (0 1 0)"),
        "integrator": (xml.replace('integrator="Euler"', 'integrator="RK4"', 1), "the integrator is RK4, trained with Euler"),
        "gravity": (xml.replace('integrator="Euler"', 'integrator="Euler" gravity="0 0 -9.7"', 1),
                    "gravity is (0 0 -9.7) m/s^2, trained with (0 0 -9.81)"),
        "contacts off": (xml.replace('integrator="Euler"/>', 'integrator="Euler"><flag contact="disable"/></option>', 1),
                         "the option flag mjDSBL_CONTACT is on, trained off"),
        "negative damping": (xml.replace('armature="0.05" damping="0"', 'armature="0.05" damping="-1"', 1),
                             "joint 'lumbar_flexion' has damping -1 Nm s/rad: negative"),
        "COM higher": (xml.replace('fromto="0 0 0.03 0 0 0.40" ' + thorax, 'fromto="0 0 0.13 0 0 0.50" ' + thorax, 1),
                       "the standing COM height is"),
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
    fixed = {  # what prepare_model sets, saying so; the run then stands
        "springs": (xml.replace('armature="0.05" damping="0"', 'armature="0.05" damping="0" stiffness="30"', 1),
                    "set the joints' stiffness to the trained values"),
        "timestep": (xml.replace('timestep="0.002"', 'timestep="0.001"', 1), "set the timestep from 0.001 s to the trained 0.002 s"),
        "no rest key": (xml.replace('<key name="rest"', '<key name="start"', 1), "no 'rest' keyframe: started from qpos0"),
        "damping": (xml.replace('armature="0.05" damping="0"', 'armature="0.05" damping="5"', 1), None),
    }
    for key, (text, message) in fixed.items():
        assert text != xml, key
        model = tmp_path / f"{key}.xml"
        model.write_text(text)
        r = subprocess.run([str(exe), str(model), "1"], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and (message in r.stderr if message else r.stderr == ""), (key, r.stderr)
        out = json.loads(r.stdout)
        assert not out["fell"] and out["faults"] == 0 and out["engine_resets"] == 0, (key, out)
    r = subprocess.run([str(exe), str(DEFAULT_MODEL), "0.1"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stderr == "", r.stderr  # the trained model: nothing to say


def test_the_adapter_reports_misuse_at_run_time(tmp_path):
    """A timestep changed after init is refused every tick; MuJoCo's silent auto-reset (a NaN
    qvel) and a data reset without the controller's are reported once; control before any
    kinematics, or after mj_step, computes what it reads; a NaN body is fallen."""
    d = generate(shipped("reaching"), tmp_path / "g", "g")
    exe = tmp_path / "gen_adapter_misuse"
    lib = mujoco_build.library_path()
    sh([CC, *C99, f"-I{d}", "-isystem", mujoco_build.include_dir(), TESTS_C / "gen_adapter_misuse.c", d / "g.c", lib,
        f"-Wl,-rpath,{lib.parent}", "-lm", "-o", exe])
    rows = {}
    for line in sh([exe, d / "humanoid27.xml"]).splitlines():
        words = line.split()
        if words and words[0].islower() and len(words) > 2:
            rows[words[0]] = dict(zip(words[1::2], words[2::2]))
    p = rows["prepare"]
    assert (p["as_loaded"], p["spring"], p["timestep"], p["stiffness"], p["restored"]) == ("0", "2", "1", "0", "1"), p
    r = rows["dt_after"]
    assert (r["before"], r["refused"], r["status"], r["time_kept"]) == ("0", "10", "0x100000", "1"), r
    r = rows["nan_qvel"]
    assert (r["reported"], r["other"], r["engine_resets"]) == ("1", "0", "1"), r
    assert rows["user_reset"] == {"reported": "1", "engine_resets": "1"}, rows
    assert rows["user_reset_right"] == {"reported": "0", "engine_resets": "0"}, rows
    r = rows["no_kinematics"]
    assert float(r["com_z0"]) > 0.9 and (r["fell0"], r["fell"], r["faults"]) == ("0", "0", "0") and int(r["reaches"]) >= 1, r
    r = rows["mjstep_only"]
    assert (r["fell"], r["faults"]) == ("0", "0") and int(r["reaches"]) >= 1, r
    assert rows["fallen_nan"] == {"standing": "0", "nan": "0x8", "not_finite": "0x8"}, rows


def test_generated_build_files(tmp_path):
    """CMake: a parent project's set(MUJOCO_DIR ...) before add_subdirectory finds MuJoCo on the
    first configure and a C++ target links <prefix>_mujoco; without MuJoCo that target stops at
    the header's #error saying so. Make: a second `make examples` relinks nothing."""
    import shutil

    d = generate(shipped("standing"), tmp_path / "stand", "stand")
    lib = mujoco_build.library_path()
    if shutil.which("make"):
        sh(["make", "-C", d, "examples", f"MUJOCO_DIR={lib.parent}", "CFLAGS=-O0", "CXXFLAGS=-O0"])
        before = (d / "example_mujoco").stat().st_mtime_ns
        out = sh(["make", "-C", d, "examples", f"MUJOCO_DIR={lib.parent}", "CFLAGS=-O0", "CXXFLAGS=-O0"])
        assert (d / "example_mujoco").stat().st_mtime_ns == before and "example_mujoco.c" not in out, out
    if not shutil.which("cmake"):
        pytest.skip("no cmake")
    parent = tmp_path / "game"
    parent.mkdir()
    (parent / "game.cpp").write_text('#include "stand_mujoco.h"\nint main() { stand_mj c; (void)c; return 0; }\n')
    (parent / "CMakeLists.txt").write_text(f"""cmake_minimum_required(VERSION 3.16)
project(game LANGUAGES C CXX)
set(MUJOCO_DIR "${{MJ}}")
add_subdirectory("{d}" stand)
add_executable(game game.cpp)
target_link_libraries(game PRIVATE stand_mujoco)
""")
    sh(["cmake", "-S", parent, "-B", tmp_path / "b", f"-DMJ={lib.parent}", "-DCMAKE_BUILD_TYPE=Debug"])
    sh(["cmake", "--build", tmp_path / "b", "--target", "game"])
    sh(["cmake", "-S", parent, "-B", tmp_path / "nomj", f"-DMJ={tmp_path / 'nowhere'}"])
    r = subprocess.run(["cmake", "--build", str(tmp_path / "nomj"), "--target", "game"], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode != 0 and "MuJoCo was not found" in r.stdout + r.stderr, r.stdout[-2000:]
    config = tmp_path / "mujoco-config"  # an installed MuJoCo's package config: the imported target mujoco::mujoco
    config.mkdir()
    (config / "mujocoConfig.cmake").write_text(f"""add_library(mujoco::mujoco SHARED IMPORTED)
set_target_properties(mujoco::mujoco PROPERTIES IMPORTED_LOCATION "{lib}"
                      INTERFACE_INCLUDE_DIRECTORIES "{mujoco_build.include_dir()}")
""")
    (parent / "CMakeLists.txt").write_text((parent / "CMakeLists.txt").read_text().replace('set(MUJOCO_DIR "${MJ}")\n', ""))
    sh(["cmake", "-S", parent, "-B", tmp_path / "pkg", f"-Dmujoco_DIR={config}"], env=dict(os.environ, MUJOCO_DIR=""))
    sh(["cmake", "--build", tmp_path / "pkg", "--target", "game"])
    sh([tmp_path / "pkg" / "game"])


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


SETTINGS_DRIVER = r"""
#include <stdio.h>
#include "hero.h"
static void row(const char* name, const double* v, int n) {
  int i;
  printf("%s", name);
  for (i = 0; i < n; i++) printf(" %a", v[i]);
  printf("\n");
}
int main(void) {
  row("armature", hero_joint_armature, HERO_NJOINT);
  row("stiffness", hero_joint_stiffness, HERO_NJOINT);
  row("gravity", hero_model_gravity, 3);
  row("rest_root", hero_rest_root, 7);
  row("rest_angle", hero_rest_angle, HERO_NJOINT);
  printf("timestep %a\nintegrator %s\nnbody %d\n", HERO_MODEL_TIMESTEP, HERO_MODEL_INTEGRATOR, HERO_NBODY);
  return 0;
}
"""


@pytest.mark.parametrize("name", ["reaching", "reflex"])
def test_header_alone_gives_the_reset_the_engine_settings_and_one_body_count(tmp_path, name):
    """What the adapter checks and what a reset is, readable by an engine without MuJoCo: hero.h's
    tables and constants (compiled with hero.c alone) are the trained model's values to the bit;
    the body count is one count (the character's, without MuJoCo's world body); the reset, the
    push timing and what follows a fall are written down."""
    import mujoco

    d = generate(shipped(name), tmp_path / "g", "hero")
    (d / "settings.c").write_text(SETTINGS_DRIVER)
    sh([CC, *C99, "settings.c", "hero.c", "-lm", "-o", "settings"], cwd=d)
    got = {}
    for line in sh([d / "settings"]).splitlines():
        key, *values = line.split()
        got[key] = values
    m = mujoco.MjModel.from_xml_path(str(d / "humanoid27.xml"))
    ctl = controller.load(shipped(name))
    joints = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, o["name"]) for o in ctl.outputs]
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "rest")
    hexes = lambda values: [float(v).hex() for v in values]  # noqa: E731
    assert [float.fromhex(v).hex() for v in got["armature"]] == hexes(m.dof_armature[m.jnt_dofadr[joints]])
    assert [float.fromhex(v).hex() for v in got["stiffness"]] == hexes(m.jnt_stiffness[joints])
    assert [float.fromhex(v).hex() for v in got["gravity"]] == hexes(m.opt.gravity)
    assert [float.fromhex(v).hex() for v in got["rest_root"]] == hexes(m.key_qpos[key][:7])
    assert [float.fromhex(v).hex() for v in got["rest_angle"]] == hexes(m.key_qpos[key][m.jnt_qposadr[joints]])
    assert not m.key_qvel[key].any() and m.key_time[key] == 0.0  # the reset: zero velocity, time 0
    assert float.fromhex(got["timestep"][0]) == m.opt.timestep and got["integrator"] == ["Euler"]
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    pelvis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    character = sum(m.body_rootid[b] == m.body_rootid[pelvis] for b in range(m.nbody))
    assert int(got["nbody"][0]) == character == m.nbody - 1  # the world body is not the character's
    h = (d / "hero.h").read_text()
    assert f"{character} bodies (HERO_NBODY" in h and f"{m.nbody} bodies" not in h
    flat = " ".join(re.sub(r"\n \*(?!/)", " ", h).split())  # the comments, line breaks and margins aside
    for text in ("Reset (", "'rest' keyframe as written", "every velocity 0", "No settling",
                 "START <= k * timestep < START + DURATION", "centre of mass", "steps 1000 to 1049",
                 "After a fall the controller changes nothing", "keep driving", "HERO_MODEL_TIMESTEP 0.002",
                 'HERO_MODEL_INTEGRATOR "Euler"', "hero_mj_apply_pushes"):
        assert text in flat, text
    if ctl.reflex is not None:
        assert "int reflex_fired;" in h


@pytest.mark.parametrize("name,pushes", [
    ("reflex", ["thorax:400:-1,0,0:2:0.1"]),  # steps back and stands: the reflex fires
    ("reflex", ["thorax:900:1,0,0:2:0.1"]),  # too hard: it falls
    ("reaching", ["pelvis:173.5:0.3,-1,0.2:1.0031:0.0777", "thorax:90:1,0,0:1.5:0.3"]),  # off the step grid, oblique
])
def test_a_push_through_the_adapter_is_the_harness_push_to_the_bit(tmp_path, name, pushes):
    """<prefix>_mj_push_init and <prefix>_mj_apply_pushes (example_mujoco's push arguments) give
    `ontogeny harness --push`'s trajectory, to the last bit: the same force on the same body's
    centre of mass on the same physics steps (START <= k * timestep < START + DURATION)."""
    exe = _example(tmp_path, name, "hero")
    model = exe.parent / "humanoid27.xml"
    ours = json.loads(sh([exe, model, 5, *pushes]))
    args = ["--duration", 5]
    for p in pushes:
        args += ["--push", p]
    rep = harness.run_json(harness.build(shipped(name)), args)
    fs, beh = rep["final_state"], rep["behaviour"]
    assert ours["pushes"] == len(pushes) and ours["steps"] == rep["run"]["steps"] == 2500
    np.testing.assert_array_equal(np.array(ours["qpos"]), np.array(fs["qpos"]), err_msg="final qpos differs")
    np.testing.assert_array_equal(np.array(ours["qvel"]), np.array(fs["qvel"]), err_msg="final qvel differs")
    assert (ours["fell"], ours["fell_time_s"]) == (beh["fell"], beh["fall_time_s"])
    assert (ours["reaches"], ours["returns"], ours["reflex_fired"]) == (beh["reaches"], beh["returns"], beh["reflex_fired"])
    unpushed = json.loads(sh([exe, model, 5]))
    assert unpushed["qpos"] != ours["qpos"] and not unpushed["fell"]  # the push did something
    if name == "reflex":
        assert ours["reflex_fired"] >= 1 and ours["fell"] == ("900" in pushes[0])


def test_the_adapter_refuses_a_push_the_harness_refuses(tmp_path):
    exe = _example(tmp_path, "standing", "stand")
    model = exe.parent / "humanoid27.xml"
    for push, message in (("tail:100:1,0,0:1:0.1", "no body named 'tail'"), ("thorax:100:0,0,0:1:0.1", "non-zero direction"),
                          ("thorax:-5:1,0,0:1:0.1", "force >= 0"), ("thorax:100:1,0,0:1:0", "duration > 0"),
                          ("thorax:100:1,0:1:0.1", "expected BODY:FORCE")):
        r = subprocess.run([str(exe), str(model), "1", push], capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and message in r.stderr, (push, r.stderr)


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
    c.spec["sha256"] = hashlib.sha256(c.spec["text"].encode("utf-8")).hexdigest()  # as the trainer records it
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


def test_two_controller_types_in_one_attach_scene(tmp_path):
    """The adapter header's recipe for a prefixed scene (MJCF <attach>) and for mixing types:
    a standing and a reaching humanoid, each type's control_all between one mj_step1 and
    mj_step2, compiled together as C++17 with -Werror (-Wuseless-cast included); both stand."""
    st = generate(shipped("standing"), tmp_path / "st", "st")
    g = generate(shipped("reaching"), tmp_path / "g", "g")
    assert "<attach model=" in (g / "g_mujoco.h").read_text()
    scene = tmp_path / "scene.xml"
    scene.write_text(f"""<mujoco>
  <asset> <model name="hero" file="{g / 'humanoid27.xml'}"/> </asset>
  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.1" friction="0.5 0.005 0.0001"/>
    <attach model="hero" body="pelvis" prefix="a_"/>
    <attach model="hero" body="pelvis" prefix="b_"/>
  </worldbody>
</mujoco>
""")
    exe = tmp_path / "gen_two_types"
    lib = mujoco_build.library_path()
    objs = []
    for d, p in ((st, "st"), (g, "g")):
        sh([CC, *C99, "-c", d / f"{p}.c", "-o", tmp_path / f"{p}.o"])
        objs.append(tmp_path / f"{p}.o")
    cxx = os.environ.get("CXX", "c++")
    sh([cxx, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wuseless-cast", "-O1", f"-I{st}", f"-I{g}",
        "-isystem", mujoco_build.include_dir(), TESTS_C / "gen_two_types.cpp", *objs, lib, f"-Wl,-rpath,{lib.parent}",
        "-lm", "-o", exe])
    rows = {r.split()[0]: dict(zip(r.split()[1::2], map(int, r.split()[2::2]))) for r in sh([exe, scene, 3]).splitlines()}
    assert rows["a"] == {"fell": 0, "faults": 0, "resets": 0}, rows
    assert rows["b"]["fell"] == 0 and rows["b"]["faults"] == 0 and rows["b"]["reaches"] >= 1, rows
