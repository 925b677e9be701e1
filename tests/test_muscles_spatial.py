"""The spatial muscle humanoid and the general torque -> activation layer (issue 17, second goal).

- models/humanoid27_muscles_spatial.xml is muscle_paths.py's rendering: humanoid27.xml's skeleton,
  the leg muscles on spatial tendons (the two-joint hamstrings, rectus femoris, gastrocnemius),
  a muscle pulling every DoF each way, moment arms that change with the angle;
- the general layer (ont_muscle_solve) of runtime_c, of the generated controller and the Python
  reference agree to the last bit, NaN, infinities and saturation included, and meets the
  torque MuJoCo applies where no muscle saturates;
- the shipped torque-trained standing controller stands on it, and the harness reproduces
  runtime_c's episode bit for bit.
"""

from __future__ import annotations

import os
import subprocess
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import C99, CC, sh

from ontogeny import cli
from ontogeny.core import controller, model, muscles, runtime
from ontogeny.harness import driver as harness
from ontogeny.muscles import muscle_paths
from ontogeny.train import spec as specmod
from ontogeny.generator import codegen, templates_muscle
from ontogeny.core.paths import DEFAULT_MODEL, PACKAGE_DIR

REPO = Path(__file__).resolve().parents[1]
SPATIAL = muscle_paths.SPATIAL_MODEL
STANDING = PACKAGE_DIR / "trained" / "standing" / "controller.json"
TWO_JOINT = {"hamstrings": {"hip_flexion": -1, "knee_flexion": +1},  # hip extension + knee flexion
             "rectus_femoris": {"hip_flexion": +1, "knee_flexion": -1},
             "gastrocnemius": {"knee_flexion": +1, "ankle_dorsiflexion": -1}}


@pytest.fixture(scope="module")
def sm():
    return mujoco.MjModel.from_xml_path(str(SPATIAL))


def _arm(m, muscle: str, joint: str, angles: dict | None = None) -> float:
    """Moment arm of a muscle about a hinge (+: pulls the angle up), at rest or at the angles given."""
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("rest").id)
    for name, q in (angles or {}).items():
        d.qpos[m.jnt_qposadr[m.joint(name).id]] = q
    mujoco.mj_forward(m, d)
    dense = np.zeros((m.nu, m.nv))
    mujoco.mju_sparse2dense(dense, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind)
    return float(-dense[m.actuator(muscle).id, m.jnt_dofadr[m.joint(joint).id]])


def test_the_spatial_model_is_the_rendering_with_the_torque_models_skeleton(sm):
    assert SPATIAL.read_text() == muscle_paths.render(), "stale: python -m ontogeny.muscles --write"
    tm = mujoco.MjModel.from_xml_path(str(DEFAULT_MODEL))
    for field in ("body_mass", "body_inertia", "body_pos", "body_quat", "body_ipos", "body_iquat", "jnt_range",
                  "jnt_axis", "jnt_type", "jnt_pos", "dof_armature", "dof_damping", "key_qpos"):
        np.testing.assert_array_equal(getattr(sm, field), getattr(tm, field), err_msg=field)
    assert [sm.joint(j).name for j in range(sm.njnt)] == [tm.joint(j).name for j in range(tm.njnt)]
    for g in range(tm.ngeom):  # the same contact geometry; the wrapping cylinders touch nothing
        s = sm.geom(tm.geom(g).name)
        for field in ("size", "pos", "quat", "friction", "contype", "conaffinity", "type", "bodyid"):
            np.testing.assert_array_equal(getattr(s, field), getattr(tm.geom(g), field), err_msg=field)
    wraps = [g for g in range(sm.ngeom) if sm.geom(g).name.endswith("_wrap")]
    assert len(wraps) == sm.ngeom - tm.ngeom == 6
    assert all(sm.geom_contype[g] == 0 and sm.geom_conaffinity[g] == 0 for g in wraps)
    assert sm.nu == sm.na == 60
    spatial = [a for a in range(sm.nu) if sm.tendon_num[sm.actuator_trnid[a, 0]] > 1]
    assert len(spatial) == 22 and all(sm.wrap_type[sm.tendon_adr[sm.actuator_trnid[a, 0]]] == mujoco.mjtWrap.mjWRAP_SITE
                                      for a in spatial)
    assert not sm.actuator_forcelimited.any() and (sm.actuator_gainprm[:, 2] > 200).all()
    assert (sm.actuator_actearly == 1).all() and (sm.actuator_dynprm[:, 2] == 0).all()
    assert [d.name for d in model.describe(sm).dofs] == [d.name for d in model.describe(tm).dofs]


def test_the_two_joint_muscles_span_both_joints_and_their_arms_change_with_the_angle(sm):
    for side in "rl":
        for muscle, joints in TWO_JOINT.items():
            for kind, sign in joints.items():
                joint = kind.replace("_", f"_{side}_", 1)
                arm = _arm(sm, f"{muscle}_{side}", joint)
                assert sign * arm > 0.02, (muscle, joint, arm)  # 2-7 cm, pulling the way anatomy says
    # a spatial path's moment arm depends on the angle; a fixed tendon's does not
    assert abs(_arm(sm, "hamstrings_r", "knee_r_flexion", {"knee_r_flexion": 1.2}) -
               _arm(sm, "hamstrings_r", "knee_r_flexion")) > 0.02
    assert abs(_arm(sm, "gluteus_maximus_r", "hip_r_flexion", {"hip_r_flexion": 1.5}) -
               _arm(sm, "gluteus_maximus_r", "hip_r_flexion")) > 0.02
    assert _arm(sm, "elbow_r_flexion_pos", "elbow_r_flexion", {"elbow_r_flexion": 1.5}) == \
        pytest.approx(_arm(sm, "elbow_r_flexion_pos", "elbow_r_flexion"), abs=1e-9)
    arms = muscles.moment_arms_at_rest(sm)  # every DoF has a muscle pulling it each way at rest
    assert ((arms > 1e-3).any(axis=0) & (arms < -1e-3).any(axis=0)).all()


def test_model_info_lists_every_dof_a_spatial_muscle_spans(capsys):
    assert cli.main(["model-info", "--model", str(SPATIAL), "--muscles"]) == 0
    out = capsys.readouterr().out
    assert "60 muscles, 60 tendons" in out
    line = next(ln for ln in out.splitlines() if ln.startswith("hamstrings_r "))
    assert "2594" in line and "hip_r_flexion -0.06" in line and "knee_r_flexion +0.04" in line
    line = next(ln for ln in out.splitlines() if ln.startswith("gastrocnemius_l "))
    assert "knee_l_flexion +0.0" in line and "ankle_l_dorsiflexion -0.0" in line
    text = SPATIAL.read_text()
    assert "semimem 1288, semiten 410, bifemlh 896" in text and "gait2392" in text and "Holzbaur" in text


def test_the_runtime_and_python_read_the_same_general_muscles(sm):
    sim = runtime.Simulator(SPATIAL)
    c = runtime.lib().ont_sim_character(sim._ptr).contents
    ms = muscles.from_model(sm)
    assert ms.general and c.muscle_general == 1 and c.nmuscle == 60 and c.ndof == 27
    for a, mu in enumerate(ms.muscles):
        got = c.muscle[a]
        assert (got.dof, tuple(got.lengthrange), tuple(got.prm), tuple(got.dynprm), got.acc0) == \
            (-1, mu.lengthrange, mu.prm, mu.dynprm, mu.acc0)
    assert runtime.lib().ont_api_sizeof(4) == runtime.ct.sizeof(runtime.CharacterStruct)


def _states(m, rng, n):
    """MuJoCo's lengths, velocities and moment arms at random poses, with random torques and
    activations, and the edges: zero and huge torques, saturated activations, NaN and infinities."""
    d = mujoco.MjData(m)
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    rows, pattern = [], None
    for k in range(n):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        for j in hinges:
            d.qpos[m.jnt_qposadr[j]] = rng.uniform(*m.jnt_range[j])
            d.qvel[m.jnt_dofadr[j]] = rng.normal(0, 3)
        mujoco.mj_forward(m, d)
        rownnz, rowadr, colind, moment = muscles.moments(m, d)
        pattern = pattern or (rownnz, rowadr, colind)
        assert (rownnz, rowadr, colind) == pattern  # the sparsity is the model's
        length, vel, moment = d.actuator_length.copy(), d.actuator_velocity.copy(), np.array(moment)
        tau, act = rng.normal(0, 60, len(hinges)), rng.uniform(0, 1, m.nu)
        if k % 7 == 1:
            tau[rng.integers(len(tau))] = 0.0
            act[rng.integers(m.nu, size=5)] = 0.0
            act[rng.integers(m.nu, size=5)] = 1.0
        if k % 7 == 2:
            tau[rng.integers(len(tau), size=3)] = [1e6, -1e6, 1e300]
            vel[rng.integers(m.nu)] = -1e3
        if k % 7 == 3:
            tau[rng.integers(len(tau))] = [np.nan, np.inf, -np.inf][k % 3]
            act[rng.integers(m.nu)] = np.nan
            length[rng.integers(m.nu)] = np.inf
            vel[rng.integers(m.nu)] = np.nan
            moment[rng.integers(len(moment))] = -np.inf
        rows.append((length, vel, moment, tau, act))
    return pattern, rows


def test_python_runtime_and_generated_solver_agree_to_the_bit(tmp_path, sm):
    ms = muscles.from_model(sm)
    d = tmp_path / "g"
    codegen.generate(STANDING, d, prefix="g")
    assert templates_muscle.core("g_core", static=True, muscle_type="g_muscle") in (d / "g.c").read_text()
    exe = tmp_path / "gen_muscle_solve"
    sh([CC, *C99, f"-I{d}", f"-I{REPO / 'runtime_c'}", REPO / "tests" / "c" / "gen_muscle_solve.c", d / "g.c",
        REPO / "runtime_c" / "ont_muscle.c", "-lm", "-o", exe])
    dt = float(sm.opt.timestep)
    (rownnz, rowadr, colind), rows = _states(sm, np.random.default_rng(23), 350)
    table = [len(ms.muscles), 27, len(colind)]
    for mu in ms.muscles:
        table += [*mu.lengthrange, *mu.prm, *mu.dynprm, mu.acc0]
    table += [*rownnz, *rowadr, *colind, dt]
    np.array(table, dtype=np.float64).tofile(tmp_path / "table.bin")
    np.concatenate([np.concatenate(r) for r in rows]).astype(np.float64).tofile(tmp_path / "cases.bin")
    sh([exe, tmp_path / "table.bin", tmp_path / "cases.bin", tmp_path / "rt.bin", tmp_path / "gen.bin"])
    rt = np.fromfile(tmp_path / "rt.bin").reshape(len(rows), -1)
    gen = np.fromfile(tmp_path / "gen.bin").reshape(len(rows), -1)
    py = np.array([muscles.solve(ms.muscles, ln, v, rownnz, rowadr, colind, mo, t, a, dt) for ln, v, mo, t, a in rows])
    assert rt.tobytes() == gen.tobytes(), "runtime_c and the generated layer differ"
    assert rt.tobytes() == py.tobytes(), "runtime_c and the Python reference differ"
    assert np.isfinite(rt).all() and (rt >= 0).all() and (rt <= 1).all()
    nan_rows = rt[3::7]
    assert (nan_rows == 0).sum() >= 3 * len(nan_rows)  # the muscles a NaN touches are off
    assert (rt[2::7] == 1).any()  # huge torques saturate
    assert 0.1 < np.mean((rt > 0) & (rt < 1)) < 1


def test_an_unsaturated_torque_is_met_in_the_same_step(sm):
    """MuJoCo's joint torques from the solver's excitations are the PD torques where the muscles
    can make them within the step: the relative regularisation leaves about SOLVE_LAMBDA (0.1 %)
    of the muscle torques on each DoF, antagonists' included, on the wrists as on the ankles."""
    ms = muscles.from_model(sm)
    d = mujoco.MjData(sm)
    rng = np.random.default_rng(5)
    strong = np.array([sm.joint(j).name.split("_")[0] in ("hip", "knee", "ankle") for j in range(1, sm.njnt)])
    worst = 0.0
    for _ in range(20):
        mujoco.mj_resetDataKeyframe(sm, d, 0)
        d.act[:] = rng.uniform(0.05, 0.3, sm.na)
        d.qpos[7:] = rng.uniform(-0.2, 0.2, 27)
        d.qvel[6:] = rng.normal(0, 0.3, 27)
        mujoco.mj_forward(sm, d)
        d.ctrl[:] = d.act  # the torques of the activations kept as they are, plus a change within reach
        mujoco.mj_forward(sm, d)
        dense = np.zeros((sm.nu, sm.nv))
        mujoco.mju_sparse2dense(dense, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind)
        active = np.abs(dense[:, 6:] * d.actuator_force[:, None]).sum(axis=0)  # each DoF's muscle torques, summed
        tau = d.qfrc_actuator[6:] + rng.normal(0, 2, 27) * np.where(strong, 1.0, 0.1)
        rownnz, rowadr, colind, moment = muscles.moments(sm, d)
        ctrl = muscles.solve(ms.muscles, d.actuator_length, d.actuator_velocity, rownnz, rowadr, colind, moment,
                             tau, d.act, sm.opt.timestep)
        d.ctrl[:] = ctrl
        mujoco.mj_forward(sm, d)
        worst = max(worst, float(np.max(np.abs(d.qfrc_actuator[6:] - tau) / active)))
    assert worst < 3 * templates_muscle.SOLVE_LAMBDA, worst


def _task(name: str, sim):
    ctl = controller.load(PACKAGE_DIR / "trained" / name / "controller.json")
    hier = specmod.from_dict(tomllib.loads(ctl.spec["text"]), Path("spec.toml"), ctl.spec["text"])
    return ctl, hier.module(ctl.modules[-1]["name"]).task.to_struct(ctl.output_names, sim.rest, sim.timestep)


def test_the_torque_trained_standing_controller_stands_on_spatial_muscles():
    torque, muscle = runtime.Simulator(), runtime.Simulator(SPATIAL)
    ctl, task = _task("standing", torque)
    rt, rm = torque.evaluate(task, [ctl.net], threads=1), muscle.evaluate(task, [ctl.net], threads=1)
    assert rm.reason_names()[0] == "done" and rm.frames[0] == rm.frames_target[0]
    assert rm.fitness[0] >= 0.99 * rt.fitness[0], (rm.fitness[0], rt.fitness[0])
    assert rm.fitness[0] != rt.fitness[0]


def test_the_harness_drives_the_spatial_muscles_as_the_runtime_does():
    b = harness.build(STANDING)
    sim = runtime.Simulator(SPATIAL)
    task = b.tasks.task
    task_short = type(task)(**{**task.__dict__, "duration_s": 2.0})
    ts = task_short.to_struct(b.controller.output_names, sim.rest, sim.timestep)
    res, qpos, qvel = sim.episode_state(ts, b.controller.net)
    rep = harness.run_json(b, ["--duration", 2.0, "--stop-on-failure", "--model", SPATIAL])
    np.testing.assert_array_equal(np.array(rep["final_state"]["qpos"]), qpos)
    np.testing.assert_array_equal(np.array(rep["final_state"]["qvel"]), qvel)
    assert rep["episode"]["fitness"] == res.fitness[0] and rep["episode"]["frames"] == res.frames[0] == 200
    assert rep["allocations"] == 0


def test_a_spatial_model_the_layer_cannot_drive_is_refused(tmp_path):
    text = SPATIAL.read_text()
    # no knee extensor left: the vasti and rectus femoris pull the hamstrings' tendons
    no_extensor = (text.replace('<general name="vasti_r" tendon="vasti_r"', '<general name="vasti_r" tendon="hamstrings_r"')
                   .replace('<general name="rectus_femoris_r" tendon="rectus_femoris_r"',
                            '<general name="rectus_femoris_r" tendon="biceps_femoris_sh_r"'))
    path = tmp_path / "no_extensor.xml"
    path.write_text(no_extensor)
    with pytest.raises(ValueError, match=r"no_extensor.xml: hinge 'knee_r_flexion' has no muscle pulling it down at rest$"):
        runtime.Simulator(path)
    with pytest.raises(model.ModelError, match=r"^hinge 'knee_r_flexion' has no muscle pulling it down at rest$"):
        model.describe(model.load(path))
    motor = text.replace('<general name="soleus_l" tendon="soleus_l"',  # a torque motor among the muscles
                         '<general name="soleus_l" tendon="soleus_l" dyntype="none" gaintype="fixed" biastype="none"')
    path = tmp_path / "motor.xml"
    path.write_text(motor)
    a = mujoco.MjModel.from_xml_path(str(path)).actuator("soleus_l").id
    with pytest.raises(ValueError, match=rf"motor.xml: actuator {a}: in a muscle model every actuator must be a <muscle>$"):
        runtime.Simulator(path)
    with pytest.raises(model.ModelError, match=rf"^actuator {a} \(soleus_l\): in a muscle model every actuator must be"):
        model.describe(model.load(path))


def test_the_viewer_draws_the_spatial_tendons(tmp_path):
    """The viewer draws MuJoCo's tendons: the same run with the tendons red and with them
    transparent differs only where they are, in a thin band of red pixels."""
    from matplotlib import image
    from test_harness import start_xvfb

    b = harness.build(STANDING, view=False)
    if b.view_exe is None:
        pytest.skip("no GLFW 3 at build time (Debian: libglfw3-dev; `make setup` installs it where it can)")
    text = SPATIAL.read_text().replace('<spatial name=', '<spatial rgba="RGBA" name=')
    shots = {}
    proc, display = start_xvfb()
    try:
        env = dict(os.environ, DISPLAY=display)
        env.pop("WAYLAND_DISPLAY", None)
        for name, rgba in (("red", "1 0 0 1"), ("hidden", "1 0 0 0")):
            path = tmp_path / f"{name}.xml"  # the model names no files of its own
            path.write_text(text.replace("RGBA", rgba))
            shots[name] = tmp_path / f"{name}.png"
            cmd = [b.view_exe, "--view", "--frames", 6, "--screenshot", shots[name], "--size", "480x360",
                   "--model", path, "--quiet"]
            r = subprocess.run([str(c) for c in cmd], env=env, capture_output=True, text=True, timeout=120)
            if r.returncode != 0 and ("OpenGL" in r.stderr or "GLX" in r.stderr):
                pytest.skip(f"no OpenGL under Xvfb (Debian: libgl1-mesa-dri, libglx-mesa0): {r.stderr.strip()}")
            assert r.returncode == 0, r.stderr
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    # below the text overlay (its timings differ from run to run) and left of the help box
    red, hidden = (image.imread(shots[k])[170:, :400, :3] for k in ("red", "hidden"))
    changed = np.abs(red - hidden).max(axis=2) > 0.05
    reddish = (red[..., 0] > 0.5) & (red[..., 1] < 0.35) & (red[..., 2] < 0.35)
    assert 50 < changed.sum() < 0.05 * changed.size, changed.sum()  # the tendons, not the whole picture
    assert (changed & reddish).sum() > 0.5 * changed.sum(), ((changed & reddish).sum(), changed.sum())
