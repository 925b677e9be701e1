"""The harness (sim_harness/, `ontogeny harness`): the generated controller against MuJoCo's C API.

Timing (fast and real-time runs), allocations, behaviour of the shipped standing and reaching
controllers, bit-identity with runtime_c's training rollout, module masks and pushes, the
viewer under Xvfb, headless rendering, and refusal of bad arguments.

The shipped controllers are hierarchies/trained/{standing,reaching}/controller.json; a test
that needs one fails, naming the file, when it is missing. ONTOGENY_TEST_STANDING and
ONTOGENY_TEST_REACHING point the tests at other controllers (a fresh `ontogeny train`).
Tests that need system libraries (GLFW, Xvfb, EGL or OSMesa) skip, saying what is missing.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from ontogeny import cli
from ontogeny.harness import driver as harness
from ontogeny.core import runtime
from ontogeny.core.paths import DEFAULT_MODEL

# tests/c's controller (an early standing run that falls): for what needs no trained behaviour
FIXTURE = Path(__file__).resolve().parent / "c" / "gen_trained_controller.json"
STANDING = Path(os.environ.get("ONTOGENY_TEST_STANDING", harness.SHIPPED["standing"]))
REACHING = Path(os.environ.get("ONTOGENY_TEST_REACHING", harness.SHIPPED["reaching"]))
CONTROLLER_P99_NS = 50_000  # generous: the controller takes well under 1 us per tick here
REALTIME_MISS_FRACTION = 0.05  # of the deadlines: what a busy 2-core CI machine keeps

# The report's keys (README "Harness"): scripts depend on them, so they only ever grow.
REPORT_KEYS = {"format", "format_version", "controller", "model", "run", "realtime", "timing", "allocations",
               "behaviour", "episode", "final_state", "benchmark", "notes"}
RUN_KEYS = {"mode", "physics_hz", "control_hz", "control_every", "duration_s", "steps", "steps_planned",
            "sim_time_s", "wall_time_s", "real_time_factor", "steps_per_s", "steal_ms", "stop_on_failure", "end",
            "pushes"}
TIMING_KEYS = {"controller_ns", "network_ns", "sensors_ns", "physics_ns", "tick_ns", "wake_latency_ns"}
STATS_KEYS = {"p50", "p99", "p99_9", "max", "mean", "count"}
BEHAVIOUR_KEYS = {"fell", "fall_time_s", "fall_rule", "failure", "failure_time_s", "diverged", "min_com_height_m",
                  "max_foot_height_m", "max_feet_apart_m", "final_foot_height_m", "final_feet_apart_m", "reaches",
                  "returns", "reach_cycles", "hand_error_m", "hand_error_mean_m", "hand_travel_max_m"}
EPISODE_KEYS = {"fitness", "fitness_max", "fraction", "frames", "frames_target", "reason", "reaches", "returns",
                "min_com_height", "max_foot_height", "max_feet_apart", "hand_error", "error"}


def need(path: Path, name: str) -> Path:
    if not path.is_file():
        pytest.fail(f"{path}: the shipped {name} controller is missing; train it (`ontogeny train {name} --out "
                    f"RUN`), copy RUN/controller.json there and commit it, or point ONTOGENY_TEST_{name.upper()} "
                    "at a controller.json")
    return path


@pytest.fixture(scope="session")
def fixture():
    return harness.build(FIXTURE)


@pytest.fixture(scope="session")
def standing():
    return harness.build(need(STANDING, "standing"))


@pytest.fixture(scope="session")
def reaching():
    return harness.build(need(REACHING, "reaching"))


def training_rollout(b: harness.Build, mask: int = 0xFFFFFFFF):
    """runtime_c's episode of the controller's top module, as training ran it."""
    t = b.tasks
    sim = runtime.Simulator(t.model, passive_springs=t.passive_springs)
    ts = t.task.to_struct(b.controller.output_names, sim.rest, sim.timestep)
    return sim.episode_state(ts, b.controller.net, mask)


def assert_same_as_training(b: harness.Build):
    res, qpos, qvel = training_rollout(b)
    rep = harness.run_json(b, ["--duration", b.tasks.task.duration_s, "--stop-on-failure"])
    ep, fs = rep["episode"], rep["final_state"]
    assert ep["reason"] == res.reason_names()[0]
    np.testing.assert_array_equal(np.array(fs["qpos"]), qpos, err_msg="final qpos differs from the training rollout")
    np.testing.assert_array_equal(np.array(fs["qvel"]), qvel, err_msg="final qvel differs from the training rollout")
    for key in ("fitness", "fitness_max", "frames", "frames_target", "reaches", "returns", "min_com_height",
                "max_foot_height", "max_feet_apart", "hand_error"):
        assert ep[key] == getattr(res, key)[0], key
    assert [ep["error"][k] for k in runtime.OBJECTIVES] == res.error[0].tolist()
    return rep, res


# --- standing -----------------------------------------------------------------------------

def test_standing_fast_10s(standing):
    """10 s simulated as fast as possible: stands, no allocation, controller p99 well under 50 us."""
    assert "LD_PRELOAD" not in os.environ  # the binary preloads its own counter
    rep = harness.run_json(standing, ["--duration", 10])
    assert REPORT_KEYS <= set(rep) and rep["format"] == "ontogeny-harness-report" and rep["format_version"] == 1
    assert RUN_KEYS <= set(rep["run"]) and TIMING_KEYS <= set(rep["timing"])
    assert BEHAVIOUR_KEYS <= set(rep["behaviour"]) and EPISODE_KEYS <= set(rep["episode"])
    for key in TIMING_KEYS - {"wake_latency_ns"}:
        assert STATS_KEYS <= set(rep["timing"][key]), key
    assert rep["timing"]["wake_latency_ns"] is None  # fast mode does not sleep
    run = rep["run"]
    assert run["mode"] == "fast" and run["steps"] == 5000 and run["end"] == "done"
    assert rep["allocations"] == 0
    b = rep["behaviour"]
    assert not b["fell"], f"the standing controller fell: {b}"
    assert b["fall_time_s"] is None and b["min_com_height_m"] > 0.5
    assert rep["timing"]["controller_ns"]["p99"] < CONTROLLER_P99_NS
    assert rep["timing"]["controller_ns"]["count"] == 5000 and rep["timing"]["network_ns"]["count"] == 1000
    assert run["real_time_factor"] > 1.0


def test_realtime_500hz(fixture):
    """A few seconds paced at 500 Hz: deadline misses are counted and stay under the bound."""
    rep = harness.run_json(fixture, ["--realtime", "--duration", 3, "--physics-hz", 500], timeout=60)
    rt, run = rep["realtime"], rep["run"]
    assert run["mode"] == "realtime" and rt["paced"] is True and run["physics_hz"] == 500
    assert isinstance(rt["deadline_misses"], int) and isinstance(rt["overruns"], int)
    # beyond the bound only as far as the hypervisor took the CPUs away (steal time: a virtual
    # machine's ticks that no scheduling policy inside it can win back)
    stolen_periods = (run["steal_ms"] or 0.0) / 2.0
    assert rt["deadline_misses"] <= REALTIME_MISS_FRACTION * run["steps_planned"] + stolen_periods, (rt, run)
    assert run["steps"] == 1500
    # a missed deadline is skipped, not caught up: wall time is the ticks plus what was skipped
    assert run["wall_time_s"] == pytest.approx((1500 + rt["deadline_misses"]) / 500, rel=0.05, abs=0.05)
    assert run["real_time_factor"] < 1.02
    assert STATS_KEYS <= set(rep["timing"]["wake_latency_ns"])
    assert rep["allocations"] == 0
    if not rt["sched_fifo"]:  # not permitted: the report says so
        assert any("SCHED_FIFO" in n for n in rep["notes"])


def test_standing_reproduces_training_bit_for_bit(standing):
    rep, res = assert_same_as_training(standing)
    assert res.reason_names()[0] == "done"


def test_early_end_reproduces_training_bit_for_bit(fixture):
    """A controller whose training episode ends early (the pose limit): --stop-on-failure stops
    exactly where training stopped; without it the run goes on past the failure."""
    rep, res = assert_same_as_training(fixture)
    assert res.reason_names()[0] != "done" and rep["run"]["end"] == "failure"
    assert rep["run"]["steps"] < rep["run"]["steps_planned"]
    on = harness.run_json(fixture, ["--duration", fixture.tasks.task.duration_s])
    assert on["run"]["steps"] == on["run"]["steps_planned"] and on["behaviour"]["failure"] == rep["episode"]["reason"]


def test_push_falls_and_the_run_goes_on(standing):
    """A hard push: the character falls, the harness keeps running and says when it fell."""
    rep = harness.run_json(standing, ["--duration", 4, "--push", "thorax:1500:1,0,0:1.0:0.3"])
    b, run = rep["behaviour"], rep["run"]
    assert run["steps"] == run["steps_planned"] == 2000  # not cut short by the fall
    assert run["pushes"][0]["body"] == "thorax" and run["pushes"][0]["force"][0] == 1500
    assert b["fell"] and b["fall_time_s"] >= 1.0 and b["fall_rule"] in ("com_low", "foot_high", "feet_apart")
    quiet = harness.run_json(standing, ["--duration", 4])
    assert not quiet["behaviour"]["fell"]


def test_rates_and_modules(fixture):
    """Physics and control rates other than the trained ones; the module mask by name."""
    names = fixture.controller.module_names
    rep = harness.run_json(fixture, ["--duration", 1, "--physics-hz", 1000, "--control-hz", 50,
                                      "--modules", names[0]])
    run = rep["run"]
    assert run["control_every"] == 20 and run["steps"] == 1000 and rep["model"]["timestep"] == 0.001
    assert rep["timing"]["network_ns"]["count"] == 50
    assert rep["controller"]["modules_on"] == [names[0]] and rep["controller"]["modules"] == names
    off = harness.run_json(fixture, ["--duration", 0.2, "--without", names[-1]])
    assert off["controller"]["modules_on"] == names[:-1]


def test_links_the_generated_controller_not_the_interpreter(fixture):
    symbols = subprocess.run(["nm", fixture.exe], capture_output=True, text=True, check=True).stdout
    defined = {line.split()[-1] for line in symbols.splitlines() if len(line.split()) == 3}
    assert {"ctl_control_step", "ctl_physics_step", "ont_character_measure", "ont_objectives_frame"} <= defined
    assert not {"ont_net_eval", "ont_net_check", "ont_episode_run"} & defined


# --- reaching -----------------------------------------------------------------------------

def test_reaching_reproduces_training_and_cycles(reaching):
    """Bit for bit its training episode; at least the reach-and-return cycles training saw."""
    rep, res = assert_same_as_training(reaching)
    expected = int(min(res.reaches[0], res.returns[0]))
    assert expected >= 1, f"the reaching controller completed no reach-and-return cycle in training: {res}"
    assert rep["behaviour"]["reach_cycles"] == expected
    longer = harness.run_json(reaching, ["--duration", 2 * reaching.tasks.task.duration_s])
    assert longer["behaviour"]["reach_cycles"] >= expected and not longer["behaviour"]["fell"]
    assert longer["allocations"] == 0


def test_reaching_masked_off_stands_still(reaching):
    names = reaching.controller.module_names
    assert "reaching" in names
    rep = harness.run_json(reaching, ["--duration", reaching.tasks.task.duration_s, "--without", "reaching"])
    b = rep["behaviour"]
    assert "reaching" not in rep["controller"]["modules_on"]
    assert b["reaches"] == 0 and b["returns"] == 0 and not b["fell"], b
    # the arm does not reach out: the hand stays well short of the reach goal (offset from its rest place)
    offset = float(np.linalg.norm(reaching.tasks.task.reach_offset))
    assert b["hand_travel_max_m"] < 0.5 * offset, b
    on = harness.run_json(reaching, ["--duration", reaching.tasks.task.duration_s])["behaviour"]
    assert on["hand_travel_max_m"] > offset - reaching.tasks.task.reach_tol


# --- the viewer and rendering --------------------------------------------------------------

def start_xvfb():
    xvfb = shutil.which("Xvfb")
    if not xvfb:
        pytest.skip("Xvfb is not installed (Debian: xvfb; `make setup` installs it where it can)")
    r, w = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(w), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    deadline, text = time.time() + 20, b""
    while time.time() < deadline and not text.endswith(b"\n"):
        chunk = os.read(r, 16)
        if not chunk:
            break
        text += chunk
    os.close(r)
    if not text.strip():
        proc.kill()
        pytest.skip("Xvfb did not start")
    return proc, f":{text.decode().strip()}"


def test_viewer_under_xvfb_draws(fixture, tmp_path):
    if fixture.view_exe is None:
        pytest.skip("no GLFW 3 at build time (Debian: libglfw3-dev; `make setup` installs it where it can)")
    proc, display = start_xvfb()
    try:
        shot = tmp_path / "frame.png"
        env = dict(os.environ, DISPLAY=display)
        env.pop("WAYLAND_DISPLAY", None)
        out = tmp_path / "view.json"
        cmd = [fixture.view_exe, "--view", "--frames", 12, "--screenshot", shot, "--size", "480x360", "--json", out,
               "--quiet"]
        r = subprocess.run([str(c) for c in cmd], env=env, capture_output=True, text=True, timeout=120)
        if r.returncode != 0 and ("OpenGL" in r.stderr or "GLX" in r.stderr):
            pytest.skip(f"no OpenGL under Xvfb (Debian: libgl1-mesa-dri, libglx-mesa0): {r.stderr.strip()}")
        assert r.returncode == 0, r.stderr
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    from matplotlib import image

    pixels = image.imread(shot)
    assert pixels.shape[:2] == (360, 480)
    colours = np.unique((pixels[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert pixels[..., :3].std() > 0.05 and len(colours) > 100, "the viewer drew a blank frame"
    rep = json.loads(out.read_text())
    assert rep["run"]["mode"] == "view" and rep["run"]["view_frames"] == 12 and rep["run"]["steps"] > 0


def test_render_headless(fixture, tmp_path, capsys):
    out = tmp_path / "frames"
    rc = cli.main(["render", str(FIXTURE), "--out", str(out), "--fps", "4", "--size", "160x120",
                   "--duration", "1", "--quiet"])
    err = capsys.readouterr().err
    if rc == 2 and "rendering needs EGL or OSMesa" in err:
        pytest.skip(err.strip())
    assert rc == 0, err
    frames = sorted(out.glob("frame_*.png"))
    assert len(frames) == 5  # 0, 0.25, ... 1.0 s
    from matplotlib import image

    assert image.imread(frames[-1])[..., :3].std() > 0.05
    nq = harness.run_json(fixture, ["--duration", 0.01])["model"]["nq"]
    assert np.load(out / "trajectory.npy").shape == (5, 6 + nq)


# --- refusals -----------------------------------------------------------------------------

def bad(b: harness.Build, args) -> str:
    r = harness.run(b, args, capture=True, timeout=60)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    return r.stderr


def test_bad_arguments(fixture, tmp_path, capsys):
    b = fixture
    assert "unknown option '--bogus'" in bad(b, ["--bogus"])
    assert "does not divide" in bad(b, ["--control-hz", "70"])
    assert "needs a value" in bad(b, ["--duration"])
    assert "expected a number of seconds" in bad(b, ["--duration", "-1"])
    assert "no module named 'flying'" in bad(b, ["--modules", "flying"])
    assert "no body named 'tail'" in bad(b, ["--push", "tail:100:1,0,0:1:0.1"])
    assert "BODY:FORCE:DX,DY,DZ:START:DURATION" in bad(b, ["--push", "thorax:100"])
    # a model whose joints do not match the controller's
    text = DEFAULT_MODEL.read_text().replace('"knee_r_flexion"', '"knee_r_bend"')
    assert text != DEFAULT_MODEL.read_text()
    model = tmp_path / "renamed.xml"
    model.write_text(text)
    err = bad(b, ["--model", model])
    assert "knee_r_bend" in err and "does not match the controller" in err
    assert "--model" in bad(b, ["--model", tmp_path / "missing.xml"])
    # a missing controller, through the command line
    assert cli.main(["harness", str(tmp_path / "nothing")]) == 2
    assert "controller file not found" in capsys.readouterr().err
    # a device is not "not found"
    assert cli.main(["harness", "/dev/zero"]) == 2
    assert "/dev/zero: should be a run folder or a controller.json file, got a device" in capsys.readouterr().err


def test_cli_harness_runs(tmp_path):
    out = tmp_path / "r.json"
    assert cli.main(["harness", str(FIXTURE), "--duration", "0.5", "--quiet", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["run"]["steps"] == 250


# --- the options, checked in Python before anything is built -------------------------------

BAD_OPTIONS = [
    (["--duration", "inf"], "option --duration should be a finite number > 0"),
    (["--duration", "nan"], "option --duration should be a finite number > 0"),
    (["--duration", "0"], "option --duration should be a finite number > 0"),
    (["--duration=1e9"], "option --duration should be a finite number > 0 and <= 86400"),
    (["--physics-hz", "1000", "--duration", "80000"], "option --duration should be at most 50000000 physics steps"),
    (["--duration", "1_0"], "option --duration should be a finite number"),
    (["--physics-hz", "inf"], "option --physics-hz should be a finite number > 0"),
    (["--physics-hz", "-500"], "option --physics-hz should be a finite number > 0"),
    (["--control-hz", "70"], "option --control-hz should be a whole divisor of the physics rate 500 Hz"),
    (["--physics-hz", "1000", "--control-hz", "300"], "option --control-hz should be a whole divisor of the physics rate 1000 Hz"),
    (["--modules", "posing,flying"], "option --modules should be 'all' or comma-separated modules of the controller"),
    (["--modules", "posing,,standing"], "option --modules should be 'all' or comma-separated modules"),
    (["--modules", "posing,posing"], "option --modules[1] should be unique"),
    (["--without", "tail"], "option --without should be 'all' or comma-separated modules"),
    (["--push", "tail:100:1,0,0:1:0.1"], "option --push should be a body of the model (pelvis, thorax"),
    (["--push", "thorax:100"], "option --push should be BODY:FORCE:DX,DY,DZ:START:DURATION"),
    (["--push", "thorax:inf:1,0,0:1:0.1"], "option --push (FORCE, N) should be a finite number >= 0"),
    (["--push", "thorax:100:nan,0,0:1:0.1"], "option --push (DX,DY,DZ) should be a finite number"),
    (["--push", "thorax:100:0,0,0:1:0.1"], "option --push (DX,DY,DZ) should be a non-zero direction"),
    (["--push", "thorax:100:1,0,0:-1:0.1"], "option --push (START, s) should be a finite number >= 0"),
    (["--push", "thorax:100:1,0,0:1:0"], "option --push (DURATION, s) should be a finite number > 0"),
    (["--push", "thorax:1:1,0,0:1:1"] * 33, "option --push should be given at most 32 times"),
    (["--command", "1:0.5:0"], "option --command should be T:FORWARD:SIDE:TURN"),
    (["--command", "1:0.5:0:inf"], "option --command (TURN, rad/s) should be a finite number"),
    (["--command", "2:0.5:0:0", "--command", "1:0:0:0"], "option --command (T, s) should be at least the last command's 2 s"),
    (["--command", "1:nan:0:0"], "option --command (FORWARD, m/s) should be a finite number"),
    (["--command", "1:0:0:0"] * 257, "option --command should be given at most 256 times"),
    (["--command", "1:0.5:0:0"], "option --command should be a controller with a stepper"),
    (["--json", "/nonexistent-folder/r.json"], "option --json should be a file in a folder that exists and is writable"),
    (["--json", "."], "option --json should be a file path (not a folder)"),
    (["--trajectory", "/nonexistent-folder/t.npy"], "option --trajectory should be a file in a folder"),
    (["--fps", "0"], "option --fps should be an integer in 1..10000"),
    (["--fps", "2.5"], "option --fps should be an integer in 1..10000"),
    (["--bench", "5000"], "option --bench should be an integer in 1..1000"),
    (["--size", "10x10", "--view"], "option --size should be WIDTHxHEIGHT"),
    (["--view", "--realtime"], "option --realtime should be left out with --view"),
    (["--bench", "--realtime"], "option --realtime should be left out with --bench"),
    (["--frames", "3"], "option --frames should be given with --view"),
    (["--quiet=yes"], "option --quiet should be a flag without a value"),
    (["--bogus"], "option '--bogus' should be one of the harness's options"),
    (["stray"], "option 'stray' should be an option"),
    (["--duration"], "option --duration should be followed by a value"),
    (["--model", "/nonexistent.xml"], "option --model should be an MJCF file"),
    (["--without", "all"], "option --without should be a list that leaves at least one module of --modules on"),
    (["--modules", "posing", "--without", "posing"], "mask 0, every module off"),
    (["--duration", "3", "--push", "thorax:100:1,0,0:3:0.1"], "should be a start before the run ends (--duration 3 s)"),
    (["--json", "/dev/null"], "option --json should be a regular file path (not a device"),
    (["--json", "DANGLING"], "option --json should be a file in a folder that exists and is writable"),
    (["--json", "DEVLINK"], "option --json should be a regular file path (not a device"),
    (["--duration", "1", "--duration", "2"], "option --duration should be given once (--push and --command may repeat), got it 2 times"),
    (["--model", "/dev/null"], "not an MJCF file (a folder, a device or another special file)"),
    (["--engine", "bullet", "--model", str(DEFAULT_MODEL.parent / "humanoid27_muscles_spatial.xml")],
     "option --engine bullet should be run on a model whose muscles pull fixed tendons"),
]


@pytest.mark.parametrize("args,fragment", BAD_OPTIONS, ids=[" ".join(a)[:40] for a, _ in BAD_OPTIONS])
def test_bad_options_refused_before_building(tmp_path, monkeypatch, capsys, args, fragment):
    """`ontogeny harness RUN OPTIONS`: exit 2 and one line naming the option, before any build."""
    def no_build(*a, **kw):
        raise AssertionError("built the harness for options that should have been refused")

    monkeypatch.setattr(harness, "build", no_build)
    if "DANGLING" in args:  # a link into a missing folder: the file written is its target
        (tmp_path / "r.json").symlink_to(tmp_path / "missing" / "r.json")
        args = [str(tmp_path / "r.json") if a == "DANGLING" else a for a in args]
    if "DEVLINK" in args:  # a link to a device
        (tmp_path / "r.json").symlink_to("/dev/null")
        args = [str(tmp_path / "r.json") if a == "DEVLINK" else a for a in args]
    assert cli.main(["harness", str(FIXTURE), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err


def test_model_with_other_joints_refused_before_building(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(harness, "build", lambda *a, **kw: pytest.fail("built"))
    model = tmp_path / "renamed.xml"
    model.write_text(DEFAULT_MODEL.read_text().replace('"knee_r_flexion"', '"knee_r_bend"'))
    assert cli.main(["harness", str(FIXTURE), "--model", str(model)]) == 2
    err = capsys.readouterr().err
    assert "option --model should be a model whose actuated joints are the controller's" in err and str(model) in err


def test_good_options_pass_the_checks(tmp_path):
    harness.check_run(FIXTURE, ["--duration", "2.5", "--physics-hz=500", "--control-hz", "50", "--modules", "all",
                                "--without", "standing", "--push", "thorax:150:1,0,0:2:0.2", "--json",
                                str(tmp_path / "r.json"), "--bench", "3", "--quiet", "--stop-on-failure"])
    harness.check_run(FIXTURE, ["--help", "--bogus"])  # --help: the harness prints its usage


def test_joints_the_model_lacks_are_refused_before_building(tmp_path, capsys):
    """A controller whose joints are not the model's DoF (its model hash names no shipped model, so
    controller.json's own check cannot compare) is refused by the harness, naming the key."""
    import json

    from ontogeny.core import controller as ctlmod
    from ontogeny.core.paths import TRAINED_DIR

    doc = json.loads((TRAINED_DIR / "standing" / "controller.json").read_text())
    doc["outputs"][3]["name"] = "tail_wag"
    doc["model"]["sha256"] = "0" * 64
    doc["hash"] = ctlmod.from_json(json.loads(json.dumps(doc)), Path("x"), verify_hash=False).hash
    path = tmp_path / "controller.json"
    path.write_text(json.dumps(doc))
    build = tmp_path / "build"
    assert cli.main(["harness", str(path), "--build-dir", str(build), "--duration", "0.5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "key 'outputs[3].name'" in err and "'tail_wag'" in err, err
    assert not build.exists()


def test_a_build_folder_that_cannot_be_made_is_named(capsys):
    assert cli.main(["harness", str(FIXTURE), "--build-dir", "/proc/ontogeny-nope", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--build-dir /proc/ontogeny-nope: cannot be made" in err, err


def test_a_model_changed_since_training_is_noted(tmp_path, monkeypatch, capsys):
    """model.sha256 not the model file's: the run goes on (the model is at hand), with a note."""
    from ontogeny.core import controller as ctlmod

    doc = json.loads(FIXTURE.read_text())
    doc["model"]["sha256"] = "0" * 64
    doc["hash"] = ctlmod.from_json(json.loads(json.dumps(doc)), tmp_path / "c.json", verify_hash=False).hash
    path = tmp_path / "controller.json"
    path.write_text(json.dumps(doc))
    harness.check_run(path, ["--duration", "0.1"])
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "note:" in err and "model.sha256 is not humanoid27.xml's" in err, err
