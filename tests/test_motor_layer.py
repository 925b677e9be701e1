"""The evolved lower motor layer (hierarchies/core/motor_layer.py, runtime_c/ont_motor.c; README
"Muscles", "The evolved lower motor layer"):

- runtime_c's ont_motor_excitations and the Python reference agree to the bit on random weights
  and inputs, NaN and infinities included (NaN policy: both muscles of the DoF at excitation 0);
- the runtime refuses a layer with a non-finite weight, a group out of range, the wrong DoF count,
  or a model that is not a pair model, in one line;
- the fixed-pelvis tracking episode is deterministic, and the shipped layer tracks better than its
  PD-like start;
- the shipped hierarchy trained on top re-evaluates to its recorded fitness and reached both
  thresholds, and the harness drives it through the same layer as the trainer's episodes, to the
  last bit of qpos and qvel.
"""

from __future__ import annotations

import ctypes as ct
import math
import os
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import C99, sh

from ontogeny.core import controller, motor_layer as ml, muscles, runtime
from ontogeny.muscles import motor_train as mt
from ontogeny.harness import driver as harness
from ontogeny.muscles import muscle_model
from ontogeny.train import spec as specmod
from ontogeny.generator import codegen, templates_motor
from ontogeny.core.paths import DEFAULT_MODEL, PACKAGE_DIR, REPO_DIR

MUSCLE_MODEL = muscle_model.MUSCLE_MODEL
LAYER = PACKAGE_DIR / "trained" / "motor-layer" / "layer.json"
RUN = PACKAGE_DIR / "trained" / "muscle-standing-evolved" / "controller.json"
CC, CXX = os.environ.get("CC", "cc"), os.environ.get("CXX", "g++")


def _c_excitations(layer, pos, neg, target, theta, dtheta, lo, hi, act):
    L = runtime.lib()
    s = layer.struct()
    ctrl = np.zeros(len(act))
    dp = ct.POINTER(ct.c_double)
    arrs = [np.ascontiguousarray(a, dtype=float) for a in (target, theta, dtheta, lo, hi, act)]
    L.ont_motor_excitations(ct.byref(s), (ct.c_int * len(pos))(*pos), (ct.c_int * len(neg))(*neg),
                            *[a.ctypes.data_as(dp) for a in arrs], ctrl.ctypes.data_as(dp))
    return ctrl


def test_runtime_and_python_reference_agree_to_the_bit():
    import mujoco

    ms = muscles.from_model(mujoco.MjModel.from_xml_path(str(MUSCLE_MODEL)))
    rng = np.random.default_rng(7)
    n = len(ms.pos)
    lo, hi = -1.0 - rng.random(n), 1.0 + rng.random(n)
    specials = [math.nan, math.inf, -math.inf, 0.0, 1e300]
    saw_zero_pair = saw_nonzero = 0
    for trial in range(60):
        scale = [0.1, 1.0, 30.0][trial % 3]  # 30: saturating tanh and exp overflow
        layer = ml.MotorLayer.for_model(ms.dof_names, None)
        layer.params = [list(scale * rng.standard_normal(ml.NPARAM)) for _ in layer.group_names]
        target, theta, dtheta = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-20, 20, n)
        act = rng.random(len(ms.muscles))
        for arr in (target, theta, dtheta, act):
            k = rng.integers(0, len(arr))
            if trial % 2:
                arr[k] = specials[trial % len(specials)]
        c = _c_excitations(layer, ms.pos, ms.neg, target, theta, dtheta, lo, hi, act)
        py = ml.excitations(layer, ms.pos, ms.neg, target, theta, dtheta, lo, hi, act)
        assert c.tobytes() == py.tobytes(), trial
        assert np.all((c >= 0) & (c <= 1))
        saw_zero_pair += int(np.any((c[ms.pos] == 0) & (c[ms.neg] == 0)))
        saw_nonzero += int(np.any(c > 0))
    assert saw_zero_pair and saw_nonzero  # the NaN policy was exercised, and so was the network


def test_a_bad_layer_or_model_is_refused():
    sim = runtime.Simulator(MUSCLE_MODEL)
    layer = ml.MotorLayer.for_model(muscles.from_model(__import__("mujoco").MjModel.from_xml_path(str(MUSCLE_MODEL))).dof_names)
    sim.set_motor(layer)  # all zero weights: fine
    bad = ml.MotorLayer(layer.dof_names, layer.group_names, list(layer.groups), [list(p) for p in layer.params])
    bad.params[3][5] = math.nan
    with pytest.raises(ValueError, match="weight not finite"):
        sim.set_motor(bad)
    bad = ml.MotorLayer(layer.dof_names, layer.group_names, list(layer.groups), layer.params)
    bad.groups[0] = 99
    with pytest.raises(ValueError, match="group index out of range"):
        sim.set_motor(bad)
    bad = ml.MotorLayer(layer.dof_names[:-1], layer.group_names, layer.groups[:-1], layer.params)
    with pytest.raises(ValueError, match="DoF count"):
        sim.set_motor(bad)
    with pytest.raises(ValueError, match="one antagonist pair per hinge"):
        runtime.Simulator(DEFAULT_MODEL).set_motor(layer)
    sim.set_motor(None)


def _edit(doc, key, value):
    import copy

    d = copy.deepcopy(doc)
    if value is _DROP:
        del d[key]
    elif callable(value):
        d[key] = value(d[key])
    else:
        d[key] = value
    return d


_DROP = object()
BAD_LAYERS = [  # (what is done to the shipped layer, the key the refusal names)
    (("format", "something else"), "'format'"),
    (("format", _DROP), "'format'"),
    (("nin", 4.0), "'nin'"),
    (("group_names", lambda g: g[:2]), "'group_names'"),  # 2 of its 15 groups
    (("params", lambda p: p[:2]), "'params'"),
    (("params", lambda p: [p[0][:-1]] + p[1:]), r"'params\[0\]'"),
    (("params", lambda p: [[float("nan")] + p[0][1:]] + p[1:]), r"'params\[0\]\[0\]'"),
    (("groups", lambda g: [g[1]] + g[1:]), r"'groups\[0\]'"),
    (("dof_names", lambda n: [n[0]] + n[:-1]), r"'dof_names\[1\]'"),
    (("extra", 1), "'extra'"),
    (("meta", [1]), "'meta'"),
]


@pytest.mark.parametrize("edit,key", BAD_LAYERS, ids=[f"{e[0]}-{k}" for k, (e, _) in enumerate(BAD_LAYERS)])
def test_a_malformed_layer_file_is_refused_naming_file_and_key(tmp_path, edit, key):
    import json

    doc = json.loads(LAYER.read_text())
    p = tmp_path / "layer.json"
    p.write_text(json.dumps(_edit(doc, *edit), allow_nan=True))
    with pytest.raises(ml.MotorLayerError, match=f"{p}: .*{key}"):
        ml.MotorLayer.load(p)


@pytest.mark.parametrize("text,why", [('{"format": 1, "format": 2}', "given twice"), ("[1, 2]", "an object"),
                                      (b"\xe9\xff", "not valid JSON"), (None, "missing")])
def test_a_layer_file_that_is_not_one_is_refused_in_one_line(tmp_path, text, why):
    p = tmp_path / "layer.json"
    if isinstance(text, bytes):
        p.write_bytes(text)
    elif text is not None:
        p.write_text(text)
    with pytest.raises(ml.MotorLayerError, match=why) as e:
        ml.MotorLayer.load(p)
    assert "\n" not in str(e.value) and str(p) in str(e.value)


def test_tracking_is_deterministic_and_the_shipped_layer_beats_its_start():
    layer = ml.MotorLayer.load(LAYER)
    tr = mt.Tracker(MUSCLE_MODEL, seed=layer.meta["seed"])
    a, _ = tr.run(layer.params)
    b, _ = tr.run(layer.params)
    assert a.tobytes() == b.tobytes()
    start, _ = tr.run([mt._initial()] * len(layer.params))
    assert mt.fitness_fraction(a).mean() > mt.fitness_fraction(start).mean() + 0.005


def test_the_shipped_evolved_hierarchy_reevaluates_to_its_recorded_fitness():
    ctl = controller.load(RUN)
    hier = specmod.from_dict(tomllib.loads(ctl.spec["text"]), RUN.parent / "spec.toml", ctl.spec["text"])
    assert hier.motor_layer == RUN.parent / "motor-layer" / "layer.json"  # the folder's own copy
    assert hier.motor_layer.read_bytes() == LAYER.read_bytes()
    sim = runtime.Simulator(hier.model)
    sim.set_motor(ml.MotorLayer.load(hier.motor_layer))
    for m in ctl.modules:
        assert m["reached"], m["name"]
        task = hier.module(m["name"]).task.to_struct(ctl.output_names, sim.rest, sim.timestep)
        r = sim.evaluate(task, [ctl.net], masks=[ctl.mask_of([x.name for x in hier.closure(m["name"])])], threads=1)
        assert r.fitness[0] == m["fitness"], m["name"]
    sim.set_motor(None)  # the same network through PD + the hand-written layer scores differently
    task = hier.module("standing").task.to_struct(ctl.output_names, sim.rest, sim.timestep)
    assert sim.evaluate(task, [ctl.net], threads=1).fitness[0] != ctl.modules[-1]["fitness"]


def test_the_harness_drives_the_evolved_layer_as_the_runtime_does():
    b = harness.build(RUN)
    assert b.tasks.motor_layer == RUN.parent / "motor-layer" / "layer.json"  # the run folder's own copy
    sim = runtime.Simulator(MUSCLE_MODEL)
    sim.set_motor(ml.MotorLayer.load(LAYER))
    task = b.tasks.task
    task_short = type(task)(**{**task.__dict__, "duration_s": 2.0})
    ts = task_short.to_struct(b.controller.output_names, sim.rest, sim.timestep)
    res, qpos, qvel = sim.episode_state(ts, b.controller.net)
    rep = harness.run_json(b, ["--duration", 2.0, "--stop-on-failure"])
    np.testing.assert_array_equal(np.array(rep["final_state"]["qpos"]), qpos)
    np.testing.assert_array_equal(np.array(rep["final_state"]["qvel"]), qvel)
    assert rep["episode"]["fitness"] == res.fitness[0] and rep["episode"]["frames"] == res.frames[0] == 200
    assert rep["allocations"] == 0


def test_training_is_deterministic_per_seed(tmp_path):
    a = mt.train(MUSCLE_MODEL, 3, 1, 4, 0.5, tmp_path / "a.json", log=lambda *_: None)
    b = mt.train(MUSCLE_MODEL, 3, 1, 4, 0.5, tmp_path / "b.json", log=lambda *_: None)
    c = mt.train(MUSCLE_MODEL, 4, 1, 4, 0.5, tmp_path / "c.json", log=lambda *_: None)
    assert a.params == b.params and a.meta["rms_rad_per_dof"] == b.meta["rms_rad_per_dof"]
    assert a.params != c.params


def test_the_runtime_source_is_the_template_rendering_and_codegen_carries_the_layer(tmp_path):
    assert (REPO_DIR / "runtime_c" / "ont_motor.c").read_text() == templates_motor.runtime_source(), \
        "runtime_c/ont_motor.c is stale: python -m ontogeny.generator.templates_motor --write"
    codegen.generate(RUN, tmp_path / "g", prefix="g")
    src, hdr = (tmp_path / "g" / "g.c").read_text(), (tmp_path / "g" / "g.h").read_text()
    assert templates_motor.core("g_core", static=True) in src and "#define G_MOTOR_LAYER 1\n" in hdr
    sh([CC, *C99, "-c", tmp_path / "g" / "g.c", "-o", tmp_path / "g.o"])
    sh([CXX, "-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic", "-x", "c++", "-c", tmp_path / "g" / "g.c",
        "-o", tmp_path / "gxx.o"])
    codegen.generate(PACKAGE_DIR / "trained" / "muscle-standing" / "controller.json", tmp_path / "h", prefix="h")
    assert "#define H_MOTOR_LAYER 0\n" in (tmp_path / "h" / "h.h").read_text()
    assert "h_motor_excitations" not in (tmp_path / "h" / "h.c").read_text()


def test_generated_runtime_and_python_layer_agree_to_the_bit(tmp_path):
    import mujoco

    ms = muscles.from_model(mujoco.MjModel.from_xml_path(str(MUSCLE_MODEL)))
    layer = ml.MotorLayer.load(LAYER)
    ctl = controller.load(RUN)
    lo, hi = [o["lo"] for o in ctl.outputs], [o["hi"] for o in ctl.outputs]
    d = tmp_path / "g"
    codegen.generate(RUN, d, prefix="g")
    exe = tmp_path / "gen_motor"
    sh([CC, *C99, f"-I{d}", f"-I{REPO_DIR / 'runtime_c'}", REPO_DIR / "tests" / "c" / "gen_motor.c", d / "g.c",
        REPO_DIR / "runtime_c" / "ont_motor.c", "-lm", "-o", exe])
    table = [len(ms.muscles), len(layer.params), *layer.groups, *[v for p in layer.params for v in p], *ms.pos, *ms.neg,
             *lo, *hi]
    np.array(table, dtype=np.float64).tofile(tmp_path / "layer.bin")
    rng = np.random.default_rng(11)
    n, rows = len(ms.pos), []
    for k in range(400):
        tg, th, dth = rng.uniform(-2, 2.5, n), rng.uniform(-2, 2.5, n), rng.normal(0, 5, n)
        act = rng.random(len(ms.muscles))
        if k % 5 == 1:
            for arr in (tg, th, dth, act):
                arr[rng.integers(len(arr))] = [math.nan, math.inf, -math.inf][k % 3]
        if k % 5 == 2:
            dth[rng.integers(n)] = 1e300
        rows.append((tg, th, dth, act))
    np.concatenate([np.concatenate(r) for r in rows]).tofile(tmp_path / "cases.bin")
    sh([exe, tmp_path / "layer.bin", tmp_path / "cases.bin", tmp_path / "rt.bin", tmp_path / "gen.bin"])
    rt = np.fromfile(tmp_path / "rt.bin").reshape(len(rows), -1)
    gen = np.fromfile(tmp_path / "gen.bin").reshape(len(rows), -1)
    py = np.array([ml.excitations(layer, ms.pos, ms.neg, *r[:3], lo, hi, r[3]) for r in rows])
    assert rt.tobytes() == gen.tobytes(), "runtime_c and the generated layer differ"
    assert rt.tobytes() == py.tobytes(), "runtime_c and the Python reference differ"
    assert (rt[1::5] == 0).any() and 0 < np.mean((rt > 0) & (rt < 1))


def test_a_spec_naming_a_missing_layer_is_refused_in_one_line(tmp_path):
    text = (PACKAGE_DIR / "specs" / "muscle-standing-evolved.toml").read_text()
    path = tmp_path / "s.toml"
    path.write_text(text.replace('motor_layer = "motor-layer/layer.json"', 'motor_layer = "nowhere/layer.json"'))
    with pytest.raises(specmod.SpecError, match="key 'motor_layer': no file 'nowhere/layer.json'") as e:
        specmod.load(path)
    assert "\n" not in str(e.value)


def test_a_run_folder_carries_its_own_motor_layer_and_a_changed_one_is_refused_on_resume(tmp_path):
    """The spec's layer file is copied into the run folder (spec.toml finds it first), its SHA-256
    is in run.json, and a resume whose layer is not the one the run started with is refused."""
    import hashlib
    import json

    from ontogeny.train import trainer as train

    text = (PACKAGE_DIR / "specs" / "muscle-standing-evolved.toml").read_text()
    spec = tmp_path / "s.toml"
    (tmp_path / "motor-layer").mkdir()
    (tmp_path / "motor-layer" / "layer.json").write_bytes(LAYER.read_bytes())
    spec.write_text(text)
    out = tmp_path / "run"
    t = train.Trainer(spec, out, seed=1, threads=1, population=4, max_generations=1, progress=False, only=["posing"])
    t.run()
    copy = out / "motor-layer" / "layer.json"
    assert copy.read_bytes() == LAYER.read_bytes()
    assert specmod.load(out / "spec.toml").motor_layer == copy  # the folder's own copy, first
    run = json.loads((out / "run.json").read_text())
    assert run["motor_layer_sha256"] == hashlib.sha256(LAYER.read_bytes()).hexdigest()
    (out / "controller.json").unlink()  # as if killed: resume must look at the layer
    doc = json.loads(copy.read_text())
    doc["params"][0][0] += 1.0
    copy.write_text(json.dumps(doc))
    with pytest.raises(train.TrainError, match=r"run.json: key 'motor_layer_sha256' should be the SHA-256 of .*motor layer changed"):
        train.Trainer(None, out, threads=1, progress=False).run(resume=True)


def test_the_train_and_compare_commands_run_as_the_readme_shows(tmp_path):
    """`python -m ontogeny.muscles.motor_train train --out FILE ...` writes a layer that loads, and
    `compare FILE --seeds ...` reports both layers' tracking, as the README's command table says."""
    import sys

    out = tmp_path / "layer.json"
    r = subprocess.run([sys.executable, "-m", "ontogeny.muscles.motor_train", "train", "--out", str(out), "--seed", "3",
                        "--generations", "1", "--popsize", "4"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert ml.MotorLayer.load(out).params
    r = subprocess.run([sys.executable, "-m", "ontogeny.muscles.motor_train", "compare", str(out), "--seeds", "101"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.splitlines()
    assert any(line.strip().startswith("evolved: fitness") for line in lines), r.stdout
    assert any(line.strip().startswith("hand-written: fitness") for line in lines), r.stdout


def test_a_device_as_the_tracking_model_is_refused_and_leaves_no_log(tmp_path, monkeypatch):
    """MuJoCo writes MUJOCO_LOG.TXT for a model it cannot decode: refused before it is asked."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="/dev/null: not an MJCF file"):
        mt.welded_model(Path("/dev/null"))
    with pytest.raises(ValueError, match="/dev/null: not an MJCF file"):
        runtime.Simulator("/dev/null")
    assert not list(tmp_path.iterdir())
