"""`ontogeny sweep` on a local Ray instance of 2 workers (CPUs): results equal `ontogeny train`,
a killed worker's run resumes to the same controller, a killed driver continues with --resume,
a bad key is refused before anything starts and a bad value fails its run alone."""

from __future__ import annotations

import json
import logging
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from ontogeny import cli
from ontogeny.experiments import report, sweep

ray = pytest.importorskip("ray", reason="Ray is missing (the ontogeny[ray] extra; `make setup` installs it)")

# tiny runs: posing (seeded) passes in its first generation; standing cannot reach a threshold of
# 1.0, so it runs its whole budget of 1 s episodes
# 1 s episodes, and the standing spec's pushes moved inside them (a push after the end is refused)
TINY = ["population=8", "standing.duration_s=1", "standing.threshold=1",
        'standing.pushes={ body = "thorax", directions = [0, 120, 240], force = [40.0, 100.0], duration_s = 0.1, '
        'start_s = [0.2, 0.5] }']
WALL_KEYS = ("eval_s", "reproduce_s", "module_wall_s", "time")


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray per test module (its start takes 5-30 s on a busy 2-core machine)."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR,
             object_store_memory=sweep.LOCAL_OBJECT_STORE)
    yield ray
    ray.shutdown()


def _controller(folder: Path) -> dict:
    doc = json.loads((folder / "controller.json").read_text())
    for m in doc["modules"]:
        m.pop("wall_s")
    return doc


def _metrics(folder: Path) -> list:
    lines = [json.loads(x) for x in (folder / "metrics.jsonl").read_text().splitlines()]
    for line in lines:
        for k in WALL_KEYS:
            line.pop(k)
    return lines


def _same_as_train(run_folder: Path, scratch: Path) -> None:
    """Train the run again from the command its run.json records, one run alone, and compare."""
    argv = shlex.split(json.loads((run_folder / "run.json").read_text())["command"])
    assert argv[:2] == ["ontogeny", "train"]
    argv[argv.index("--out") + 1] = str(scratch / run_folder.name)
    assert cli.main(argv[1:] + ["--quiet"]) == 0
    alone = scratch / run_folder.name
    assert _controller(run_folder) == _controller(alone)
    assert _metrics(run_folder) == _metrics(alone)


def test_sweep_equals_train_and_a_bad_value_fails_alone(local_ray, tmp_path):
    out = tmp_path / "sweep"
    states = sweep.run("standing", out, seeds=[1, 2], progress=False,
                       sets=["standing.neat.add_node_prob=0.05,0.5,2.0", "standing.max_generations=3", *TINY])
    good = [n for n in states if "=2.0-" not in n]
    bad = [n for n in states if "=2.0-" in n]
    assert len(good) == 4 and len(bad) == 2, states
    assert all(states[n] == "done" for n in good) and all(states[n] == "failed" for n in bad), states
    status = json.loads((out / "status.json").read_text())["runs"]
    for n in bad:  # the spec's own refusal, naming the override and the key
        assert "--set standing.neat.add_node_prob=2.0" in status[n]["error"]
        assert "module[1].neat.add_node_prob" in status[n]["error"] and "<= 1" in status[n]["error"]
    for n in good:
        run_json = json.loads((out / n / "run.json").read_text())
        assert run_json["state"] == "done" and "standing.neat.add_node_prob=" in " ".join(run_json["set"])
        _same_as_train(out / n, tmp_path / "alone")
    # the two values really train differently (the override reached the trainer)
    assert _controller(out / good[0]) != _controller(out / good[2])
    md = (out / "sweep.md").read_text()
    assert "| standing.neat.add_node_prob=0.05 | 2/2 | 8 |" in md and "| standing.neat.add_node_prob=2.0 | 0/2 |" in md
    assert "Failed runs" in md and (out / "sweep.png").stat().st_size > 1000
    # `ontogeny report` reads the sweep's runs as it reads any run folder
    path = report.write([out / n for n in good], tmp_path / "report", with_frames=False, with_rates=False)
    assert "| standing |" in path.read_text()


def test_killed_worker_resumes_to_the_same_controller(local_ray, tmp_path):
    out = tmp_path / "sweep"
    killed = {}

    def kill_mid_run(status):
        for name, s in status.items():
            if not killed and s.get("module") == "standing" and s.get("generation", 0) >= 2 and s.get("state") == "running":
                os.kill(s["pid"], signal.SIGKILL)  # the worker process running the task
                killed[name] = s["generation"]

    states = sweep.run("standing", out, seeds=[1, 2], sets=["standing.max_generations=20", *TINY],
                       progress=False, on_poll=kill_mid_run, write_report=False)
    assert killed, "no worker was killed mid-run (the runs finished too quickly to catch)"
    assert set(states.values()) == {"done"}, states
    name = next(iter(killed))
    run_json = json.loads((out / name / "run.json").read_text())
    assert any("--resume" in c for c in run_json.get("resumed_by", [])), run_json  # resumed, not restarted
    for n in states:
        _same_as_train(out / n, tmp_path / "alone")


def test_killed_driver_continues_with_resume(local_ray, tmp_path):
    out = tmp_path / "sweep"
    argv = [sys.executable, "-m", "ontogeny.cli", "sweep", "standing", "--out", str(out), "--seeds", "1", "2", "3",
            "--quiet", "--runs-per-node", "2", "--set", "standing.max_generations=12"]
    for s in TINY:
        argv += ["--set", s]
    names = [f"standing-s{k}" for k in (1, 2, 3)]
    driver = subprocess.Popen(argv, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and driver.poll() is None:
            done = [n for n in names if sweep.finished(out / n)]
            partial = [n for n in names if (out / n / "checkpoint.pkl").is_file() and n not in done]
            if done and partial:
                break
            time.sleep(0.2)
        assert driver.poll() is None, f"the sweep ended before it could be killed: {driver.stderr.read().decode()[-2000:]}"
        assert done and partial, "no finished and unfinished run to kill the driver between"
    finally:
        with_group = driver.poll() is None
        if with_group:
            os.killpg(driver.pid, signal.SIGKILL)  # the driver and the local Ray it started
        driver.wait()
    kept = {n: (out / n / "controller.json").stat().st_mtime_ns for n in done}
    states = sweep.run(None, out, resume=True, progress=False, write_report=False)
    assert set(states.values()) == {"done"} and set(states) == set(names), states
    assert {n: (out / n / "controller.json").stat().st_mtime_ns for n in done} == kept  # finished runs skipped
    for n in partial:
        _same_as_train(out / n, tmp_path / "alone")


def test_bad_key_is_refused_before_anything_starts(tmp_path, capsys):
    out = tmp_path / "sweep"
    t0 = time.monotonic()
    rc = cli.main(["sweep", "standing", "--out", str(out), "--set", "standing.neat.add_node_probb=0.01,0.1"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    assert "standing.neat.add_node_probb" in err and "unknown key 'add_node_probb' of neat" in err
    assert not out.exists() and time.monotonic() - t0 < 10  # nothing written, no Ray started
    rc = cli.main(["sweep", "standing", "--out", str(out), "--set", "stand.population=8"])
    assert rc == 2 and "unknown key 'stand'" in capsys.readouterr().err and not out.exists()
    for values, twice in (("8,8", "'8'"), ("8,16,8.0", "'8.0'")):  # one value twice: two runs alike
        rc = cli.main(["sweep", "standing", "--out", str(out), "--set", f"population={values}"])
        err = capsys.readouterr().err
        assert rc == 2 and f"option --set population: value {twice} given twice" in err and not out.exists(), err


def test_missing_ray_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    rc = cli.main(["sweep", "standing", "--out", str(tmp_path / "s"), "--set", "population=8"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "Ray is not installed" in err and "ontogeny[ray]" in err
    assert not (tmp_path / "s").exists()


def test_resume_refuses_another_plan(tmp_path, capsys):
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.json").write_text(json.dumps({"format": sweep.FORMAT, "version": sweep.VERSION, "spec": "standing",
                                                "seeds": [1], "set": ["population=8"], "runs": []}))
    rc = cli.main(["sweep", "standing", "--out", str(out), "--resume", "--seeds", "2"])
    assert rc == 2 and "--seeds differs from the sweep's plan" in capsys.readouterr().err
    rc = cli.main(["sweep", "standing", "--out", str(out)])
    assert rc == 2 and "use --resume" in capsys.readouterr().err


def test_experiment_on_ray_caps_baselines_by_the_hierarchy(local_ray, tmp_path):
    """`ontogeny experiment --ray-address`: the hierarchies first, then each baseline under the cap
    its seed's first hierarchy sets, with the commands the serial experiment records."""
    from ontogeny.experiments import experiment

    out = tmp_path / "exp"
    runs = sweep.experiment_runs([1], out, ["standing"], ["standing-baseline"],
                                lambda b, h: experiment.baseline_cap(b, h, 0.5), "local", progress=False)
    assert [r.name for r in runs] == ["standing-s1", "standing-baseline-s1"]
    h = json.loads((out / "standing-s1" / "run.json").read_text())
    cap = experiment.baseline_cap("standing-baseline", h, 0.5)
    b = json.loads((out / "standing-baseline-s1" / "run.json").read_text())
    assert b["state"] == "done" and b["overrides"]["max_generations"] == cap
    assert f"--max-generations {cap}" in b["command"] and b["command"].startswith("ontogeny train standing-baseline ")


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _end_processes_of(mark: str) -> None:
    """End the processes whose command line holds mark (the cluster's own temp folder), and theirs."""
    rows = []
    for line in subprocess.run(["ps", "-ww", "-eo", "pid=,ppid=,args="], capture_output=True, text=True).stdout.splitlines():
        pid, ppid, *args = line.split(None, 2)
        rows.append((int(pid), int(ppid), args[0] if args else ""))
    tree = {p for p, _, a in rows if mark in a and p != os.getpid()}
    while True:
        more = {p for p, pp, _ in rows if pp in tree} - tree
        if not more:
            break
        tree |= more
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for p in tree:
            try:
                os.kill(p, sig)
            except ProcessLookupError:
                pass
        time.sleep(1)


def test_sweep_joins_a_cluster_by_address(tmp_path):
    """A Ray cluster started on its own (`ray start --head`, as on a real head node; on this machine)
    and a sweep that joins it with --ray-address, as a separate driver."""
    temp = Path(tempfile.mkdtemp(prefix="ontogeny-ray-", dir="/tmp"))  # Ray's socket paths must stay short
    port = _free_port()
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    ray_cli = Path(sys.executable).parent / "ray"
    try:
        subprocess.run([ray_cli, "start", "--head", "--port", str(port), "--num-cpus", "2",
                        "--object-store-memory", str(sweep.LOCAL_OBJECT_STORE),
                        "--include-dashboard", "false", "--temp-dir", temp, "--disable-usage-stats"],
                       check=True, capture_output=True, env=env, timeout=120)
        out = tmp_path / "sweep"
        argv = [sys.executable, "-m", "ontogeny.cli", "sweep", "standing", "--out", out, "--seeds", "1", "2", "--quiet",
                "--ray-address", f"127.0.0.1:{port}", "--set", "standing.max_generations=2"]
        for s in TINY:
            argv += ["--set", s]
        r = subprocess.run([str(a) for a in argv], capture_output=True, text=True, env=env, timeout=300)
        assert r.returncode == 0, r.stderr[-3000:]
        assert "sweep: 2 of 2 runs done, 0 failed" in r.stdout and r.stderr == "", r.stderr[-2000:]
        assert all(sweep.finished(out / f"standing-s{k}") for k in (1, 2))
    finally:
        _end_processes_of(str(temp))
        shutil.rmtree(temp, ignore_errors=True)


def test_an_address_nothing_answers_on_is_refused_at_once(tmp_path, capsys):
    rc = cli.main(["sweep", "standing", "--out", str(tmp_path / "s"), "--ray-address", f"127.0.0.1:{_free_port()}"])
    err = capsys.readouterr().err
    assert rc == 2 and "no Ray head answers there" in err and not (tmp_path / "s").exists()
