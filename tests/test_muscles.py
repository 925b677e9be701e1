"""The muscle humanoid and the torque -> excitation layer (issue 17).

- models/humanoid27_muscles.xml is muscle_model.py's rendering, with humanoid27.xml's skeleton,
  an antagonist pair of uncapped muscles per DoF, and `model-info --muscles` lists them;
- runtime_c/ont_muscle.c is templates_muscle.py's rendering; its curves are MuJoCo's;
- the Python reference, runtime_c and the generated controller's layer agree to the last bit;
- the shipped torque-trained standing controller stands on the muscles, and the harness (the
  generated layer) reproduces runtime_c's muscle episode bit for bit.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import C99, CC, sh

from ontogeny import cli
from ontogeny.core import controller, model, muscles, runtime
from ontogeny.harness import driver as harness
from ontogeny.muscles import muscle_model
from ontogeny.train import spec as specmod
from ontogeny.generator import codegen, templates_muscle
from ontogeny.core.paths import DEFAULT_MODEL, PACKAGE_DIR

REPO = Path(__file__).resolve().parents[1]
MUSCLE_MODEL = muscle_model.MUSCLE_MODEL
STANDING = PACKAGE_DIR / "trained" / "standing" / "controller.json"


@pytest.fixture(scope="module")
def mm():
    return mujoco.MjModel.from_xml_path(str(MUSCLE_MODEL))


def test_the_model_is_the_rendering_with_the_torque_models_skeleton(mm):
    assert MUSCLE_MODEL.read_text() == muscle_model.render(), "stale: python -m ontogeny.muscles --write"
    tm = mujoco.MjModel.from_xml_path(str(DEFAULT_MODEL))
    for field in ("body_mass", "body_inertia", "body_pos", "jnt_range", "jnt_axis", "jnt_type", "dof_armature",
                  "geom_size", "geom_friction", "key_qpos"):
        np.testing.assert_array_equal(getattr(mm, field), getattr(tm, field), err_msg=field)
    assert [mm.joint(j).name for j in range(mm.njnt)] == [tm.joint(j).name for j in range(tm.njnt)]
    assert mm.nu == 54 and mm.na == 54
    # the trap: humanoid27.xml's <motor forcerange> default would cap every muscle at 200 N
    assert not mm.actuator_forcelimited.any() and (mm.actuator_gainprm[:, 2] > 200).all()
    assert (mm.actuator_actearly == 1).all() and (mm.actuator_dynprm[:, 2] == 0).all()
    info = model.describe(mm)
    assert [d.name for d in info.dofs] == [d.name for d in model.describe(tm).dofs]  # the controller's outputs


def test_model_info_lists_the_muscles_with_their_moment_arms(mm, capsys):
    assert cli.main(["model-info", "--model", str(MUSCLE_MODEL), "--muscles"]) == 0
    out = capsys.readouterr().out
    assert "54 muscles, 54 tendons" in out
    assert "knee_r_flexion_neg" in out and "knee_r_flexion -0.0400" in out and "ankle_r_dorsiflexion_neg" in out
    arms = muscles.moment_arms_at_rest(mm)
    ms = muscles.from_model(mm)
    for a, mu in enumerate(ms.muscles):  # a fixed tendon's moment arm is -coef, about its own hinge only
        assert np.count_nonzero(np.abs(arms[a]) > 1e-9) == 1
        assert arms[a, mu.dof] == pytest.approx(-mu.coef, rel=1e-6)


def test_the_runtime_and_the_python_reference_read_the_same_muscles(mm):
    sim = runtime.Simulator(MUSCLE_MODEL)
    c = runtime.lib().ont_sim_character(sim._ptr).contents
    ms = muscles.from_model(mm)
    assert c.nmuscle == 54 and c.ndof == 27 and list(c.muscle_pos[:27]) == ms.pos and list(c.muscle_neg[:27]) == ms.neg
    for a, mu in enumerate(ms.muscles):
        got = c.muscle[a]
        assert (got.dof, got.coef, tuple(got.lengthrange), tuple(got.prm), tuple(got.dynprm), got.acc0) == \
            (mu.dof, mu.coef, mu.lengthrange, mu.prm, mu.dynprm, mu.acc0)
    assert runtime.lib().ont_api_sizeof(6) == runtime.ct.sizeof(runtime.MuscleStruct)


def test_the_copied_curves_are_mujocos(mm):
    rng = np.random.default_rng(3)
    ms = muscles.from_model(mm)
    for mu in ms.muscles[:12]:
        lr = np.array(mu.lengthrange)
        prm, dyn = np.array(mu.prm), np.array(mu.dynprm)
        for _ in range(200):
            ln = rng.uniform(lr[0] - 0.5 * (lr[1] - lr[0]), lr[1] + 0.5 * (lr[1] - lr[0]))
            v = rng.uniform(-3, 3) * (lr[1] - lr[0])
            assert muscles.gain(mu, ln, v) == pytest.approx(mujoco.mju_muscleGain(ln, v, lr, mu.acc0, prm), rel=1e-13, abs=1e-9)
            assert muscles.bias(mu, ln) == pytest.approx(mujoco.mju_muscleBias(ln, lr, mu.acc0, prm), rel=1e-13, abs=1e-9)
            u, act = rng.uniform(-0.2, 1.2, 2)
            assert muscles.dynamics(mu, u, act) == pytest.approx(mujoco.mju_muscleDynamics(u, act, dyn), rel=1e-13)


def test_the_runtime_source_is_the_template_rendering(tmp_path):
    assert (REPO / "runtime_c" / "ont_muscle.c").read_text() == templates_muscle.runtime_source(), \
        "runtime_c/ont_muscle.c is stale: python -m ontogeny.generator.templates_muscle --write"
    codegen.generate(STANDING, tmp_path / "g", prefix="g")
    assert templates_muscle.core("g_core", static=True, muscle_type="g_muscle") in (tmp_path / "g" / "g.c").read_text()
    # the co-contraction constant: the template's, in runtime_c's header and the generated one
    header = (REPO / "runtime_c" / "ont_muscle.h").read_text()
    assert f"#define ONT_MUSCLE_COCONTRACTION {templates_muscle.COCONTRACTION!r} " in header
    assert f"#define G_MUSCLE_COCONTRACTION {templates_muscle.COCONTRACTION!r}\n" in (tmp_path / "g" / "g.h").read_text()


def _cases(ms, rng, n):
    """Random operating points, with the edges: zero and huge torques, angles past the range, NaN."""
    ndof, nm = len(ms.pos), len(ms.muscles)
    rows = []
    for k in range(n):
        tau = rng.normal(0, 60, ndof)
        theta = rng.uniform(-1.5, 2.5, ndof)
        dtheta = rng.normal(0, 3, ndof)
        act = rng.uniform(0, 1, nm)
        if k % 7 == 1:
            tau[rng.integers(ndof)] = 0.0
            act[rng.integers(nm)] = 0.0
        if k % 7 == 2:
            tau[rng.integers(ndof)] = 1e6
            dtheta[rng.integers(ndof)] = -1e3
        if k % 7 == 3:
            for arr in (tau, theta, dtheta):
                arr[rng.integers(ndof)] = [np.nan, np.inf, -np.inf][k % 3]
            act[rng.integers(nm)] = np.nan
        rows.append((tau, theta, dtheta, act))
    return rows


def test_python_runtime_and_generated_layer_agree_to_the_bit(tmp_path, mm):
    ms = muscles.from_model(mm)
    d = tmp_path / "g"
    codegen.generate(STANDING, d, prefix="g")
    exe = tmp_path / "gen_muscle"
    sh([CC, *C99, f"-I{d}", f"-I{REPO / 'runtime_c'}", REPO / "tests" / "c" / "gen_muscle.c", d / "g.c",
        REPO / "runtime_c" / "ont_muscle.c", "-lm", "-o", exe])
    dt = float(mm.opt.timestep)
    table = [len(ms.muscles), len(ms.pos)]
    for mu in ms.muscles:
        table += [mu.dof, mu.coef, *mu.lengthrange, *mu.prm, *mu.dynprm, mu.acc0]
    table += [*ms.pos, *ms.neg, dt]
    np.array(table, dtype=np.float64).tofile(tmp_path / "table.bin")
    rows = _cases(ms, np.random.default_rng(17), 700)
    np.concatenate([np.concatenate(r) for r in rows]).astype(np.float64).tofile(tmp_path / "cases.bin")
    sh([exe, tmp_path / "table.bin", tmp_path / "cases.bin", tmp_path / "rt.bin", tmp_path / "gen.bin"])
    rt = np.fromfile(tmp_path / "rt.bin").reshape(len(rows), -1)
    gen = np.fromfile(tmp_path / "gen.bin").reshape(len(rows), -1)
    py = np.array([muscles.activations(ms.muscles, ms.pos, ms.neg, *r, dt) for r in rows])
    assert rt.tobytes() == gen.tobytes(), "runtime_c and the generated layer differ"
    assert rt.tobytes() == py.tobytes(), "runtime_c and the Python reference differ"
    assert np.isfinite(rt).all() and (rt >= 0).all() and (rt <= 1).all()
    nan_rows = rt[3::7]
    assert (nan_rows == 0).any()  # NaN operands give excitation 0, never a full contraction
    assert 0 < np.mean((rt > 0) & (rt < 1)) < 1  # neither all saturated nor all off


def test_an_unsaturated_torque_is_met_in_the_same_step(mm):
    """With actearly, MuJoCo's joint torque from the layer's excitations is the PD torque
    wherever no muscle saturates (the inversion is exact to rounding)."""
    ms = muscles.from_model(mm)
    d = mujoco.MjData(mm)
    mujoco.mj_resetDataKeyframe(mm, d, 0)
    rng = np.random.default_rng(5)
    d.act[:] = muscles.COCONTRACTION - rng.uniform(0, 0.01, mm.na)  # rising: within one step of every target
    d.qpos[7:] = rng.uniform(-0.2, 0.2, 27)
    d.qvel[6:] = rng.normal(0, 0.3, 27)
    mujoco.mj_forward(mm, d)
    tau = rng.normal(0, 2, 27)
    ctrl = muscles.activations(ms.muscles, ms.pos, ms.neg, tau, d.qpos[7:], d.qvel[6:], d.act, mm.opt.timestep)
    assert ((ctrl > 0) & (ctrl < 1)).all()
    d.ctrl[:] = ctrl
    mujoco.mj_forward(mm, d)
    np.testing.assert_allclose(d.qfrc_actuator[6:], tau, atol=1e-9)


def _task(name: str, sim):
    ctl = controller.load(PACKAGE_DIR / "trained" / name / "controller.json")
    hier = specmod.from_dict(tomllib.loads(ctl.spec["text"]), Path("spec.toml"), ctl.spec["text"])
    return ctl, hier.module(ctl.modules[-1]["name"]).task.to_struct(ctl.output_names, sim.rest, sim.timestep)


def test_the_torque_trained_standing_controller_stands_on_muscles():
    torque, muscle = runtime.Simulator(), runtime.Simulator(MUSCLE_MODEL)
    ctl, task = _task("standing", torque)
    rt, rm = torque.evaluate(task, [ctl.net], threads=1), muscle.evaluate(task, [ctl.net], threads=1)
    assert rm.reason_names()[0] == "done" and rm.frames[0] == rm.frames_target[0]
    assert rm.fitness[0] >= 0.95 * rt.fitness[0], (rm.fitness[0], rt.fitness[0])
    assert rm.fitness[0] != rt.fitness[0]  # the muscles, not the motors, did it


def test_the_harness_drives_the_muscles_as_the_runtime_does():
    b = harness.build(STANDING)
    sim = runtime.Simulator(MUSCLE_MODEL)
    task = b.tasks.task
    task_short = type(task)(**{**task.__dict__, "duration_s": 2.0})
    ts = task_short.to_struct(b.controller.output_names, sim.rest, sim.timestep)
    res, qpos, qvel = sim.episode_state(ts, b.controller.net)
    rep = harness.run_json(b, ["--duration", 2.0, "--stop-on-failure", "--model", MUSCLE_MODEL])
    np.testing.assert_array_equal(np.array(rep["final_state"]["qpos"]), qpos)
    np.testing.assert_array_equal(np.array(rep["final_state"]["qvel"]), qvel)
    assert rep["episode"]["fitness"] == res.fitness[0] and rep["episode"]["frames"] == res.frames[0] == 200
    assert rep["allocations"] == 0  # the muscle layer allocates nothing either


def test_a_model_the_layer_cannot_drive_is_refused(tmp_path):
    text = MUSCLE_MODEL.read_text()
    one_sided = text.replace('<general name="knee_r_flexion_neg" tendon="knee_r_flexion_neg"',
                             '<general name="knee_r_flexion_neg" tendon="knee_r_flexion_pos"')
    path = tmp_path / "bad.xml"
    path.write_text(one_sided)
    with pytest.raises(ValueError, match="each hinge needs exactly one muscle pulling it up and one down"):
        runtime.Simulator(path)
    with pytest.raises(model.ModelError, match="each hinge needs exactly one muscle"):
        model.describe(model.load(path))


def test_the_shipped_muscle_standing_reevaluates_to_its_recorded_fitness():
    path = PACKAGE_DIR / "trained" / "muscle-standing" / "controller.json"
    ctl = controller.load(path)
    hier = specmod.from_dict(tomllib.loads(ctl.spec["text"]), path.parent / "spec.toml", ctl.spec["text"])
    assert hier.model.name == "humanoid27_muscles.xml" and ctl.model["file"] == "humanoid27_muscles.xml"
    sim = runtime.Simulator(hier.model)
    for m in ctl.modules:
        assert m["reached"], m["name"]
        task = hier.module(m["name"]).task.to_struct(ctl.output_names, sim.rest, sim.timestep)
        r = sim.evaluate(task, [ctl.net], masks=[ctl.mask_of([x.name for x in hier.closure(m["name"])])])
        assert r.fitness[0] == m["fitness"], m["name"]


def test_robustness_takes_the_muscle_model(tmp_path):
    from ontogeny.robustness import settings as robustness_settings

    s = robustness_settings.settings_from(model=str(MUSCLE_MODEL))
    assert s.model == str(MUSCLE_MODEL.resolve())
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco/>")
    with pytest.raises(robustness_settings.RobustnessError, match=r"^--model .*bad.xml: expected an MJCF file of a humanoid"):
        robustness_settings.settings_from(model=str(bad))
