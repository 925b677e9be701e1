"""The harness's Bullet backend (sim_harness/harness_bullet.cpp, `ontogeny harness RUN --engine bullet`).

Bullet's btMultiBody is built from the mjModel the harness loads; these tests hold it to
MuJoCo's conventions on that one model: the same joint angles give the same bodies (1e-9 m), the
same joint torque from rest in zero gravity accelerates the same way (to the rotors' 1/N
coupling, README "A second engine: Bullet"), joint order, signs and zero angles match; and the
harness runs the generated controller in Bullet with the same report, its engine named. On the
fixed-tendon muscle model Bullet's muscles come from the generated curves
(sim_harness/harness_muscle_sim.c), held to MuJoCo's actuator forces; spatial muscles are refused.

Bullet comes from Debian's libbullet-dev (double precision, pkg-config bullet-float64; `make
setup` installs it where it can): without it every test here skips, saying so, but the one that
checks the refusal where Bullet is missing.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from ontogeny import cli
from ontogeny.core.paths import MODELS_DIR
from ontogeny.harness import driver as harness
from ontogeny.robustness import measure as robustness_measure, settings as robustness_settings

from test_harness import FIXTURE, REACHING, REPORT_KEYS, STANDING, need, start_xvfb

needs_bullet = pytest.mark.skipif(harness.bullet_flags() is None,
                                  reason="Bullet is not installed (Debian: libbullet-dev; `make setup` installs it where it can)")

POSITION_TOL_M = 1e-9
TORQUE_RESPONSE_TOL = 0.05  # the rotors' coupling is 1/N of the armature's (N = 30: 2.9 %)


@pytest.fixture(scope="module")
def fixture_bullet():
    return harness.build(FIXTURE, engine="bullet")


@pytest.fixture(scope="module")
def standing_bullet():
    return harness.build(need(STANDING, "standing"), engine="bullet")


@pytest.fixture(scope="module")
def conventions(fixture_bullet, tmp_path_factory):
    out = tmp_path_factory.mktemp("conventions") / "conventions.json"
    r = subprocess.run([str(fixture_bullet.exe), "--engine", "bullet", "--conventions", str(out)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text())


@needs_bullet
def test_same_angles_same_bodies(conventions):
    """Zero angles and 19 random poses (angles within the ranges, a random root): every body's COM
    and orientation in Bullet equal MuJoCo's xipos and ximat; Bullet's state mirrors back to qpos."""
    assert conventions["zero_angles_body_pos_err_m"] < POSITION_TOL_M
    assert conventions["body_pos_err_m"] < POSITION_TOL_M
    assert conventions["body_rot_err"] < 1e-9
    assert conventions["mirror_qpos_err"] < 1e-12
    # what the sensing reads (COM, pelvis origin and x axis, sites foot_r, foot_l, hand_r; the
    # COM's velocity, random joint and root velocities), off Bullet's links as the run reads them,
    # against MuJoCo's kinematics on the mirrored state
    assert conventions["sensed_points_err_m"] < POSITION_TOL_M
    assert conventions["sensed_com_vel_err_m_s"] < POSITION_TOL_M


@needs_bullet
def test_same_torque_same_acceleration(conventions):
    """A unit torque at each joint in turn, from rest in zero gravity, 3 m above the floor: the
    velocities after one step (acceleration x dt), every dof, the free root included."""
    rows = conventions["torque_response"]
    assert len(rows) == 27
    for row in rows:
        assert row["mujoco"] > 0 and row["bullet"] > 0, row  # the same sign: the same joint direction
        assert row["rel_err_all"] < TORQUE_RESPONSE_TOL, row
    assert conventions["torque_response_rel_err_all"] < TORQUE_RESPONSE_TOL


@needs_bullet
def test_joint_order_is_the_controllers(conventions, fixture_bullet):
    names = [j["joint"] for j in conventions["joints"]]
    assert names == fixture_bullet.controller.output_names
    links = [j["link"] for j in conventions["joints"]] + [j["rotor"] for j in conventions["joints"]]
    assert len(set(links)) == len(links) == conventions["links"]


@needs_bullet
def test_standing_stands_in_bullet_with_the_same_report(standing_bullet, tmp_path):
    rep = harness.run_json(standing_bullet, ["--engine", "bullet", "--duration", 10])
    assert REPORT_KEYS <= set(rep) and rep["engine"] == "bullet"
    mj = harness.run_json(standing_bullet, ["--duration", 0.1])
    assert mj["engine"] == "mujoco" and set(mj) == set(rep)
    for key in ("run", "behaviour", "timing", "episode"):
        assert set(mj[key]) == set(rep[key]), key
    b = rep["behaviour"]
    assert not b["fell"] and not b["diverged"], b
    assert rep["final_state"]["time"] == pytest.approx(10.0)
    # the inputs come from Bullet's links through the generated sensing, MuJoCo's from its own
    assert rep["sensing"] == {"points": "bullet", "inputs": "ctl_sense"}
    assert mj["sensing"] == {"points": "mujoco", "inputs": "ont_sense_inputs"}


@needs_bullet
def test_push_acts_in_bullet(standing_bullet):
    """A hard push on the thorax: the character falls in Bullet too, and the run goes on."""
    rep = harness.run_json(standing_bullet, ["--engine", "bullet", "--duration", 3, "--push", "thorax:1500:1,0,0:1.0:0.3"])
    b = rep["behaviour"]
    assert b["fell"] and 1.0 < b["fall_time_s"] < 3.0 and rep["run"]["steps"] == 1500


@needs_bullet
def test_reaching_reaches_in_bullet():
    b = harness.build(need(REACHING, "reaching"), engine="bullet")
    rep = harness.run_json(b, ["--engine", "bullet", "--duration", 10])
    assert not rep["behaviour"]["fell"]
    assert rep["behaviour"]["reach_cycles"] >= 3


@needs_bullet
def test_bench_engines_side_by_side():
    """The engines benchmark: a pair of runs, MuJoCo then Bullet, the physics p50 of each and the ratio."""
    r = harness.bench_engines(FIXTURE, duration=0.1, repeats=1)
    (pair,) = r["runs"]
    assert pair["mujoco"]["steps"] == pair["bullet"]["steps"] == 50
    assert r["ratio_median_paired"] == pair["bullet"]["physics_ns_p50"] / pair["mujoco"]["physics_ns_p50"] > 0
    assert "Bullet / MuJoCo" in harness.format_bench_engines(r)


@needs_bullet
def test_robustness_in_bullet_with_long_pushes_and_variants(tmp_path):
    """`ontogeny robustness --engine bullet` with a 0.2 s push on the nominal model and a heavier
    copy (a coarse bisection, short runs): the variant model reaches Bullet, the nominal copy
    behaves as the controller's own model, and the bisection brackets a fall."""
    s = robustness_settings.settings_from(directions="forward", durations="0.2", variants="nominal,mass-1.1",
                                          push_at="1", window="1", tolerance="80", max_force="640", threads="2",
                                          engine="bullet")
    r = robustness_measure.measure(need(STANDING, "standing"), tmp_path, s, progress=False)
    assert r["settings"]["engine"] == "bullet" and "-bullet" in r["harness"]
    assert r["nominal_check"]["equal"], r["nominal_check"]
    assert [v["name"] for v in r["variants"]] == ["nominal", "mass-1.1"]
    for v in r["variants"]:
        assert not v["unpushed"]["fell"], v
        (c,) = v["cells"]
        assert c["duration_s"] == 0.2 and not c["capped"] and c["min_fell_N"] - c["max_survived_N"] <= s.tolerance
        assert c["max_survived_Ns"] == pytest.approx(c["max_survived_N"] * 0.2)


MUSCLE_STANDING = harness.TRAINED_DIR / "muscle-standing"
SPATIAL_MODEL = MODELS_DIR / "humanoid27_muscles_spatial.xml"


@pytest.fixture(scope="module")
def muscle_bullet():
    return harness.build(need(MUSCLE_STANDING / "controller.json", "muscle-standing"), engine="bullet")


@needs_bullet
def test_bullet_muscles_are_mujocos(muscle_bullet, tmp_path):
    """Bullet's muscles (sim_harness/harness_muscle_sim.c: the generated ctl_muscle_gain, _bias and
    _dynamics on the fixed tendons' coefficients read from the mjModel) against MuJoCo's own on 200
    random states (angles 20 % past the ranges, velocities, activations 0, 1 and between,
    excitations past [0, 1]): actuator length, velocity, force, qfrc_actuator and the next act."""
    out = tmp_path / "conventions.json"
    r = subprocess.run([str(muscle_bullet.exe), "--engine", "bullet", "--conventions", str(out)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    conv = json.loads(out.read_text())
    mus = conv["muscles"]
    assert mus["n"] == 54 and mus["states"] == 200
    assert mus["force_max_n"] > 1000 and mus["torque_max_nm"] > 100  # the states load the muscles
    assert mus["length_err_m"] < 1e-12 and mus["velocity_err_m_s"] < 1e-12
    assert mus["force_err_n"] < 1e-9 and mus["torque_err_nm"] < 1e-9 and mus["act_next_err"] < 1e-12
    assert len(conv["joints"]) == 27 and conv["torque_response"] is None  # the skeleton: the torque model's
    assert conv["body_pos_err_m"] < POSITION_TOL_M


@needs_bullet
def test_muscle_standing_stands_in_bullet(muscle_bullet):
    """muscle-standing on its 54 fixed-tendon muscles, simulated by Bullet's backend from the
    generated curves: stands 10 s, its fitness within 2 % of MuJoCo's muscles'."""
    rep = harness.run_json(muscle_bullet, ["--engine", "bullet", "--duration", 10])
    mj = harness.run_json(muscle_bullet, ["--duration", 10])
    assert rep["engine"] == "bullet" and rep["model"]["file"].endswith("/humanoid27_muscles.xml"), rep["model"]
    b = rep["behaviour"]
    assert not b["fell"] and not b["diverged"], b
    assert rep["episode"]["fraction"] == pytest.approx(mj["episode"]["fraction"], rel=0.02)
    assert rep["final_state"]["time"] == pytest.approx(10.0)


@needs_bullet
def test_a_stepping_controller_steps_in_bullet(tmp_path):
    """The stepper reads only the sensed inputs, so the generated controller steps in Bullet
    unchanged: a sideways push at the thorax, steps taken in both engines, nothing diverges."""
    from ontogeny.core import controller, stepper
    from ontogeny.core.paths import TRAINED_DIR

    base = controller.load(TRAINED_DIR / "recovery-cma" / "controller.json")
    p = dict(stepper.DEFAULTS, com_height_m=0.966402357637041)
    path = tmp_path / "controller.json"
    controller.save(stepper.with_step(base, stepper.section([p[n] for n in stepper.PARAM_NAMES])), path)
    b = harness.build(path, engine="bullet")
    push = ["--duration", 4, "--push", "thorax:400:0,1,0:1.5:0.1"]
    runs = {e: harness.run_json(b, ["--engine", e, *push]) for e in ("mujoco", "bullet")}
    for engine, rep in runs.items():
        assert rep["engine"] == engine and not rep["behaviour"]["diverged"], engine
        assert rep["behaviour"]["steps_taken"] >= 1, (engine, rep["behaviour"])


@needs_bullet
def test_spatial_muscles_refused_in_bullet(muscle_bullet):
    r = harness.run(muscle_bullet, ["--engine", "bullet", "--duration", 0.1, "--model", SPATIAL_MODEL], capture=True,
                    timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "spatial tendons" in r.stderr and "fixed tendons only" in r.stderr and SPATIAL_MODEL.name in r.stderr


def test_a_build_without_bullet_says_so(tmp_path):
    b = harness.build(FIXTURE)  # the plain build: MuJoCo only
    r = harness.run(b, ["--engine", "bullet", "--duration", 0.1], capture=True, timeout=60)
    assert r.returncode == 2 and "built without Bullet" in r.stderr and "libbullet-dev" in r.stderr


@needs_bullet
def test_bench_and_bad_engine_refused(tmp_path, capsys):
    assert cli.main(["harness", str(FIXTURE), "--engine", "bullet", "--bench"]) == 2
    assert "--bench" in capsys.readouterr().err
    assert cli.main(["harness", str(FIXTURE), "--engine", "ode"]) == 2
    assert "--engine" in capsys.readouterr().err


@needs_bullet
def test_cli_engine_bullet(tmp_path):
    out = tmp_path / "r.json"
    assert cli.main(["harness", str(FIXTURE), "--engine", "bullet", "--duration", "0.2", "--quiet", "--json", str(out)]) == 0
    rep = json.loads(out.read_text())
    assert rep["engine"] == "bullet" and rep["run"]["steps"] == 100


@needs_bullet
def test_viewer_draws_bullets_state(fixture_bullet, tmp_path):
    if fixture_bullet.view_exe is None:
        pytest.skip("no GLFW 3 at build time (Debian: libglfw3-dev; `make setup` installs it where it can)")
    proc, display = start_xvfb()
    try:
        shot = tmp_path / "frame.png"
        env = dict(os.environ, DISPLAY=display)
        env.pop("WAYLAND_DISPLAY", None)
        out = tmp_path / "view.json"
        cmd = [fixture_bullet.view_exe, "--engine", "bullet", "--view", "--frames", 6, "--screenshot", shot, "--size",
               "320x240", "--json", out, "--quiet"]
        r = subprocess.run([str(c) for c in cmd], env=env, capture_output=True, text=True, timeout=120)
        if r.returncode != 0 and ("OpenGL" in r.stderr or "GLX" in r.stderr):
            pytest.skip(f"no OpenGL under Xvfb (Debian: libgl1-mesa-dri, libglx-mesa0): {r.stderr.strip()}")
        assert r.returncode == 0, r.stderr
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    rep = json.loads(out.read_text())
    assert rep["engine"] == "bullet" and rep["run"]["mode"] == "view" and rep["run"]["view_frames"] == 6
    assert Path(shot).stat().st_size > 1000


def test_without_bullet_one_line_says_what_to_install(monkeypatch, capsys):
    """Where Bullet is missing, --engine bullet is refused before anything is built."""
    monkeypatch.setattr(harness, "bullet_flags", lambda: None)
    assert cli.main(["harness", str(FIXTURE), "--engine", "bullet", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "libbullet-dev" in err
