"""`ontogeny sweep SPEC --out DIR`: a grid of spec overrides x seeds, each training run a Ray task.

    ontogeny sweep standing --out runs/sweep --seeds 1 2 3 \\
        --set standing.neat.add_node_prob=0.01,0.03,0.1 [--ray-address ADDR] [--runs-per-node N] [--threads N]

The plan. Every `--set KEY=V1,V2,...` is one axis of the grid (a single value: the same for every
run); every grid point runs once per seed. Each run is what `ontogeny train SPEC --seed S --set
KEY=V ...` trains (the trainer itself, ontogeny.train.trainer, inside the task), and its run.json records
that command. Each KEY is checked against the spec before anything starts (ontogeny.train.overrides);
a value the spec refuses fails that run alone, with the spec's one-line refusal.

Where the files go. A task trains in a scratch folder on its worker and ships the run folder's
files back to the driver after every generation (the checkpoint) and at the end (controller.json):
an actor pinned to the driver's node (RunStore) writes them into DIR/RUN atomically, so no shared
disk is needed and DIR/RUN is at all times a run folder `ontogeny train --resume` can continue.

Faults. A task whose worker dies is retried by Ray (RETRIES times); the retry fetches the run's
last shipped checkpoint from RunStore and resumes it (the trainer's --resume: the same final
controller as an uninterrupted run). A killed driver stops the sweep; `ontogeny sweep --resume
--out DIR` continues it from DIR/sweep.json, keeping finished runs and resuming the others from
their checkpoints. A run that fails is reported (DIR/status.json, the report) and the others go on.

Cores. Ray gives every run (task) `cpus / runs_per_node` of its node's CPUs, cpus being the
smallest CPU count among the cluster's nodes; each run evaluates its population on `threads` C
threads. Defaults: threads 1 and as many runs per node as it has CPUs; with only --runs-per-node,
threads = cpus // runs_per_node.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import os
import re
import shutil
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from ontogeny.core import checks, controller
from ontogeny.train import overrides, trainer as train
from ontogeny.train import spec as specmod
from ontogeny.experiments import sweep_report
from ontogeny.experiments.sweep_folder import FORMAT, VERSION, SweepError, describe, finished, read_sweep  # noqa: F401 - sweep.finished, .SweepError as callers know them

RETRIES = 3  # retries of a run whose worker died (Ray's max_retries); application errors are not retried
RUN_FILES = ("metrics.jsonl", "spec.toml", "run.json", "checkpoint.pkl", "controller.json")  # the order they land in
RAY_PIN = "ray==2.61.0"
MAX_GRID = 10_000
POLL_S = 0.5
LOCAL_OBJECT_STORE = 256 * 2**20  # bytes


def import_ray():
    """Ray, or the one line that says how to get it (Ray is the `ontogeny[ray]` extra)."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage-stats notice, no upload attempt
    try:
        import ray
    except ImportError:
        raise SweepError(f"Ray is not installed; `pip install 'ontogeny[ray]'` (or `pip install {RAY_PIN}`) "
                         "installs it, `make setup` does in a checkout") from None
    return ray


# --- the plan -----------------------------------------------------------------------------
@dataclass
class Run:
    """One training run: what `ontogeny train SPEC --out OUT/NAME --seed SEED --set ... [--max-generations N]` gets."""

    name: str  # its folder under the sweep's (or experiment's) folder
    seed: int
    sets: list  # ["KEY=VALUE", ...], every --set of the sweep (the grid's values and the constants)
    point: list = field(default_factory=list)  # [(KEY, VALUE), ...] the grid's axes only (what differs between grid points)
    spec: str | None = None  # the spec name or file (None: the sweep's)
    max_generations: int | None = None  # the trainer's --max-generations (the experiment's baseline caps)


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=+-]+", "_", text).strip("_.") or "x"


def plan(spec_arg, seeds, set_options) -> tuple[specmod.HierarchySpec, list, list]:
    """(the base spec, the runs, the axes [(KEY, [VALUE, ...])]); every key checked, nothing written."""
    base = specmod.load(spec_arg)
    if not seeds:
        raise SweepError("option --seeds should name at least one seed")
    for k, seed in enumerate(seeds):
        checks.integer(seed, SweepError, None, f"--seeds[{k}]")
    checks.unique(list(seeds), SweepError, None, "--seeds")
    axes = []
    for text in set_options:
        key, values = overrides.split_assignment(text)
        if any(key == a for a, _ in axes):
            raise SweepError(f"option --set {key}: given twice; list its values once, separated by commas")
        overrides.check_key(base.text, base.path, key)
        vals = overrides.split_values(values, key)
        seen = {}
        for k, v in enumerate(vals):  # 8 and 8.0 are one value: two runs alike under two names
            x = overrides.parse_value(v)
            same = json.dumps(float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else x, sort_keys=True,
                              default=str)
            if same in seen:
                raise SweepError(f"option --set {key}: value {checks.show(v)} given twice (also {checks.show(vals[seen[same]])}); "
                                 "list each value once")
            seen[same] = k
        axes.append((key, vals))
    size = len(seeds)
    for _, vals in axes:
        size *= len(vals)
    if size > MAX_GRID:
        raise SweepError(f"option --set: the grid has {size:,} runs; at most {MAX_GRID:,}")
    grid = list(itertools.product(*[[(k, v) for v in vals] for k, vals in axes]))
    runs, names = [], set()
    for point in grid:
        varying = [(k, v) for k, v in point if len(dict(axes)[k]) > 1]
        for seed in seeds:
            stem = "_".join(f"{k}={v}" for k, v in varying)
            name = _safe(f"{stem}-s{seed}" if stem else f"{base.name}-s{seed}")[:120]
            while name in names:  # two values that read alike once made safe for a folder name
                name += "+"
            names.add(name)
            runs.append(Run(name, seed, [f"{k}={v}" for k, v in point], varying, spec=str(spec_arg)))
    return base, runs, axes


def train_command(out: Path, run: Run, threads: int) -> list:
    """The `ontogeny train` command that makes the same run (recorded in its run.json)."""
    argv = ["ontogeny", "train", str(run.spec), "--out", str(out / run.name), "--seed", str(run.seed),
            "--threads", str(threads)]
    if run.max_generations:
        argv += ["--max-generations", str(run.max_generations)]
    for s in run.sets:
        argv += ["--set", s]
    return argv


def _sweep_doc(spec_arg, base, runs, axes, seeds) -> dict:
    return {"format": FORMAT, "version": VERSION, "spec": str(spec_arg), "spec_name": base.name,
            "spec_sha256": base.sha256, "seeds": list(seeds), "set": [f"{k}={','.join(v)}" for k, v in axes],
            "axes": [[k, list(v)] for k, v in axes],
            "runs": [{"name": r.name, "seed": r.seed, "set": r.sets, "point": [list(p) for p in r.point]} for r in runs]}


# --- the two Ray parts: the driver's file store and the training task ----------------------
class RunStore:
    """Lives on the driver's node (a Ray actor); the only writer of DIR's run folders. Also the
    sweep's progress board: each task notes its state and every generation here."""

    def __init__(self, out: str):
        self.out = Path(out)
        self.status: dict = {}
        self.seq: dict = {}  # per run, the generations its last written files hold

    def files(self, name: str):
        """The run's shipped files, for a retry to resume from; None if no checkpoint came back yet."""
        folder = self.out / name
        if not (folder / "checkpoint.pkl").is_file():
            return None
        return {f: (folder / f).read_bytes() for f in RUN_FILES if (folder / f).is_file()}

    def put(self, name: str, files: dict, note: dict | None = None, seq: float = 0) -> None:
        """Write a run's files; a put older than the last one written (a dead attempt's, late) is dropped."""
        if seq < self.seq.get(name, -1):
            return
        self.seq[name] = seq
        folder = self.out / name
        folder.mkdir(parents=True, exist_ok=True)
        for f in RUN_FILES:  # metrics before the checkpoint that counts its lines; controller.json last
            if f in files:
                controller.write_atomic(folder / f, files[f])
        if note:
            self.note(name, note)

    def note(self, name: str, note: dict) -> None:
        entry = self.status.setdefault(name, {"attempts": 0})
        if note.get("state") == "started":
            entry["attempts"] += 1
        entry.update(note)

    def snapshot(self) -> dict:
        return self.status


def _read_files(folder: Path) -> dict:
    return {f: (folder / f).read_bytes() for f in RUN_FILES if (folder / f).is_file()}


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0][:500]


def train_task(store, run: dict, spec_file: str, spec_text: str, threads: int, command: list) -> dict:
    """One run, on a worker: resume from the store's checkpoint if it has one, train in a scratch
    folder, ship the files back after every generation and at the end."""
    import ray

    name = run["name"]
    scratch = Path(tempfile.mkdtemp(prefix="ontogeny-sweep-"))
    try:
        folder = scratch / name
        shipped = ray.get(store.files.remote(name))
        resume = shipped is not None
        if resume:
            folder.mkdir()
            for f, data in shipped.items():
                (folder / f).write_bytes(data)
        spec_path = scratch / "spec" / spec_file  # the driver's spec text, wherever this worker is
        spec_path.parent.mkdir()
        spec_path.write_text(spec_text)
        ray.get(store.note.remote(name, {"state": "started", "pid": os.getpid(), "resumed": resume,
                                         "node": ray.get_runtime_context().get_node_id()}))

        def ship(line):  # not waited for: a task blocked in ray.get lends its CPUs to another task
            files = _read_files(folder)
            store.put.remote(name, files, {
                "state": "running", "module": line["module"], "generation": line["generation"],
                "best_fraction": line["best_fraction"], "evaluations": line["evaluations"]},
                seq=files["metrics.jsonl"].count(b"\n"))

        if resume:
            argv = ["ontogeny", "train", "--resume", "--out", command[command.index("--out") + 1], "--threads", str(threads)]
            t = train.Trainer(None, folder, threads=threads, progress=False, argv=argv, on_generation=ship)
        else:
            t = train.Trainer(spec_path, folder, seed=run["seed"], threads=threads, progress=False, argv=command,
                              sets=run["set"], max_generations=run["max_generations"], on_generation=ship)
        t.run(resume=resume)
        ray.get(store.put.remote(name, _read_files(folder), {"state": "done"}, seq=float("inf")))
        return {"state": "done"}
    except Exception as exc:  # noqa: BLE001 - any failure of this run is this run's, reported, not the sweep's
        result = {"state": "failed", "error": _one_line(exc)}
        if not isinstance(exc, ValueError):  # a refusal says all in its line; anything else keeps its traceback
            result["traceback"] = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        with contextlib.suppress(Exception):
            ray.get(store.note.remote(name, result))
        return result
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


# --- Ray: start or join, and the cores ----------------------------------------------------
def check_address(address: str | None, timeout_s: float = 5.0) -> None:
    """A HOST:PORT that nothing answers on refused in one line at once (Ray itself retries for minutes)."""
    if not address or address in ("local", "auto") or "://" in address:
        return
    import socket

    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise SweepError(f"option --ray-address should be HOST:PORT of a Ray head (or auto, local), got {checks.show(address)}")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise SweepError(f"option --ray-address {address}: no Ray head answers there ({exc.strerror or exc}); "
                         "start one with `ray start --head --port PORT`") from None


@contextlib.contextmanager
def _stderr_to(path: Path):
    """Ray's own start-up lines (its services inherit the process's stderr) into a file."""
    sys.stderr.flush()
    saved = os.dup(2)
    with open(path, "ab") as f:
        os.dup2(f.fileno(), 2)
    try:
        yield
    finally:
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)


@contextlib.contextmanager
def ray_session(address: str | None, log: Path):
    """A Ray to run on: the one already initialised in this process (kept), the cluster at address
    (joined, left at the end) or a new local instance (started, stopped at the end)."""
    ray = import_ray()
    if ray.is_initialized():
        yield ray
        return
    kwargs = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.ERROR}
    try:
        with _stderr_to(log):
            if address and address != "local":
                ray.init(address=address, **kwargs)
            else:
                # run files are small: a small object store, not Ray's default of 30 % of the memory
                ray.init(address="local", num_cpus=os.cpu_count() or 1, object_store_memory=LOCAL_OBJECT_STORE, **kwargs)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        where = f"the Ray cluster at {address}" if address else "a local Ray instance"
        raise SweepError(f"could not start or join {where}: {_one_line(exc)} (Ray's messages: {log})") from None
    try:
        yield ray
    finally:
        with _stderr_to(log):
            ray.shutdown()


def _node_cpus(ray) -> list:
    return [c for c in (n["Resources"].get("CPU", 0.0) for n in ray.nodes() if n.get("Alive")) if c > 0]


def slots(ray, per_run: float) -> int:
    """How many runs the cluster's nodes hold at once, now (nodes may come and go)."""
    return max(1, sum(int(c / per_run + 1e-9) for c in _node_cpus(ray)))


def cores(ray, runs_per_node: int | None, threads: int | None) -> tuple[float, int, int, float]:
    """(cpus of the smallest node, runs per node, threads per run, CPUs Ray reserves per run)."""
    cpus = _node_cpus(ray)
    if not cpus:
        raise SweepError("the Ray cluster has no node with CPUs")
    smallest = min(cpus)
    if threads is None:
        threads = max(1, int(smallest // runs_per_node)) if runs_per_node else 1
    if runs_per_node is None:
        runs_per_node = max(1, int(smallest // threads))
    per_run = max(0.0001, int(smallest / runs_per_node * 10_000) / 10_000)  # Ray's resolution
    return smallest, runs_per_node, threads, per_run


# --- the driver ---------------------------------------------------------------------------
def run(spec_arg, out: Path, seeds=(), sets=(), address: str | None = None, runs_per_node: int | None = None,
        threads: int | None = None, resume: bool = False, progress: bool = True, on_poll=None,
        write_report: bool = True) -> dict:
    """Plan, check, run every unfinished run on Ray, write status.json and the report. Returns
    {run name: state}. on_poll(status) is called with RunStore's board at every poll (tests)."""
    out = Path(out)
    if runs_per_node is not None:
        checks.integer(runs_per_node, SweepError, None, "--runs-per-node", lo=1, hi=train.THREADS_MAX)
    if threads is not None:
        checks.integer(threads, SweepError, None, "--threads", lo=1, hi=train.THREADS_MAX)
    if resume:  # the plan is sweep.json's; what the command gives again must agree with it
        before = read_sweep(out)
        given = {"SPEC": (spec_arg, before["spec"]), "--seeds": (list(seeds) or None, before["seeds"]),
                 "--set": (list(sets) or None, before["set"])}
        for option, (mine, theirs) in given.items():
            if mine is not None and (str(mine) if option == "SPEC" else mine) != theirs:
                raise SweepError(f"{out}: {option} differs from the sweep's plan (`{describe(before)}`); resume with "
                                 "--resume --out alone, or use a new folder")
        spec_arg, seeds, sets = before["spec"], before["seeds"], before["set"]
    elif spec_arg is None:
        raise SweepError("SPEC is required unless --resume continues a sweep in --out")
    seeds = list(seeds) or [1]
    base, runs, axes = plan(spec_arg, seeds, list(sets))
    doc = _sweep_doc(spec_arg, base, runs, axes, seeds)
    if resume and before.get("spec_sha256") != base.sha256:
        raise SweepError(f"{out / 'sweep.json'}: key 'spec_sha256': spec {spec_arg} changed since the sweep started; "
                         "use a new folder")
    if not resume and out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise SweepError(f"{out}: exists and is not an empty folder; use --resume to continue a sweep there, or a new folder")
    import_ray()  # the missing-Ray line before anything is written
    check_address(address)
    out.mkdir(parents=True, exist_ok=True)
    controller.write_atomic(out / "sweep.json", json.dumps(doc, indent=1) + "\n")
    states, errors = execute(runs, out, address, runs_per_node, threads, progress, on_poll)
    status = {"runs": {r.name: {"state": states[r.name], **({"error": errors[r.name]} if r.name in errors else {})}
                       for r in runs}}
    controller.write_atomic(out / "status.json", json.dumps(status, indent=1) + "\n")
    if write_report:
        sweep_report.write(out)
    return states


def execute(runs, out: Path, address=None, runs_per_node=None, threads=None, progress=True, on_poll=None,
            what: str = "sweep") -> tuple[dict, dict]:
    """Train every run not finished in OUT on Ray, run folders landing in OUT/NAME; returns
    ({name: 'done' | 'failed'}, {name: the failure's one line})."""
    todo = [r for r in runs if not finished(out / r.name)]
    states, errors = {r.name: "done" for r in runs if r not in todo}, {}
    if todo:
        specs = {}
        for r in todo:  # every spec read here, on the driver, and shipped to the workers as text
            if r.spec not in specs:
                specs[r.spec] = specmod.load(r.spec)
        with ray_session(address, out / "ray.log") as ray:
            states.update(_execute(ray, specs, out, todo, runs_per_node, threads, progress, on_poll, errors,
                                   len(states), what))
    return states, errors


def _execute(ray, specs, out, todo, runs_per_node, threads, progress, on_poll, errors, already_done, what) -> dict:
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    smallest, runs_per_node, threads, per_run = cores(ray, runs_per_node, threads)
    here = ray.get_runtime_context().get_node_id()
    store = ray.remote(RunStore).options(num_cpus=0, scheduling_strategy=NodeAffinitySchedulingStrategy(here, soft=False)
                                         ).remote(str(out.resolve()))
    task = ray.remote(train_task).options(num_cpus=per_run, max_retries=RETRIES, retry_exceptions=False)
    queue, pending = list(todo), {}

    def submit(window):
        # Ray lends a task's CPUs to another while it waits in ray.get (the task's start), so the
        # driver keeps no more runs in flight than the nodes hold: no run is ever doubled up on a core
        while queue and len(pending) < window:
            r = queue.pop(0)
            run_doc = {"name": r.name, "seed": r.seed, "set": r.sets, "max_generations": r.max_generations}
            spec = specs[r.spec]
            pending[task.remote(store, run_doc, Path(spec.path).name, spec.text, threads, train_command(out, r, threads))] = r

    window, window_t = slots(ray, per_run), time.monotonic()
    submit(window)
    states = {}
    thresholds = {r.name: {m.name: m.threshold for m in specs[r.spec].modules} for r in todo}
    board = _Progress(len(todo) + already_done, already_done, thresholds, enabled=progress,
                      header=f"{what}: {len(todo)} runs to train on {runs_per_node} per node "
                             f"({per_run:g} of {smallest:g} CPUs each), {threads} thread{'s' if threads != 1 else ''} each")
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=len(pending), timeout=POLL_S)
            for ref in ready:
                r = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayError as exc:  # the worker died more often than RETRIES
                    result = {"state": "failed", "error": f"{type(exc).__name__}: {_one_line(exc)}"}
                states[r.name] = result["state"]
                if result["state"] == "failed":
                    errors[r.name] = result["error"]
                    if "traceback" in result:
                        controller.write_atomic(out / f"{r.name}.error.txt", result["traceback"])
                    board.say(f"{what}: run {r.name} failed: {result['error']}")
            if time.monotonic() - window_t > 10:
                window, window_t = slots(ray, per_run), time.monotonic()
            submit(window)
            status = ray.get(store.snapshot.remote())
            board.update(status, states)
            if on_poll is not None:
                on_poll(status)
    finally:
        board.close()
    return states


def experiment_runs(seeds, out: Path, hierarchies, baselines, budget, address: str, threads=None,
                    progress: bool = True) -> list:
    """`ontogeny experiment --ray-address`: the experiment's runs (ontogeny.experiments.experiment's folders,
    commands and caps) on Ray: every seed's hierarchies at once, then the baselines, whose budgets
    the first hierarchy of their seed sets: budget(baseline, the hierarchy's run.json) generations
    (experiment.baseline_cap). Returns the run folders in the serial order."""
    out = Path(out)
    import_ray()
    check_address(address)
    out.mkdir(parents=True, exist_ok=True)
    failed = {}
    with ray_session(address, out / "ray.log"):
        first = [Run(f"{h}-s{seed}", seed, [], spec=h) for seed in seeds for h in hierarchies]
        states, errors = execute(first, out, address, threads=threads, progress=progress, what="experiment")
        failed.update(errors)
        second = []
        for seed in seeds:
            lead = out / f"{hierarchies[0]}-s{seed}" if hierarchies else None
            if lead is None or states.get(lead.name) != "done":
                continue
            h = json.loads((lead / "run.json").read_text())
            second += [Run(f"{b}-s{seed}", seed, [], spec=b, max_generations=budget(b, h))
                       for b in baselines]
        _, errors = execute(second, out, address, threads=threads, progress=progress, what="experiment")
        failed.update(errors)
    if failed:
        name, error = next(iter(failed.items()))
        raise SweepError(f"experiment: {len(failed)} run(s) failed, first {name}: {error} (the others are in {out})")
    return [out / f"{x}-s{seed}" for seed in seeds for x in (*hierarchies, *baselines)]


class _Progress:
    """The sweep's progress on stderr (tqdm): runs done / running / failed on one bar, and one line
    per running run: its module, generation and best fraction of the maximum."""

    SHOWN = 8  # running runs shown one per line; the rest are counted

    def __init__(self, total: int, done: int, thresholds: dict, enabled: bool, header: str):
        self.enabled = enabled
        self.thresholds = thresholds  # run name -> module -> threshold
        self.lines: dict = {}
        if not enabled:
            return
        from tqdm import tqdm

        self.tqdm = tqdm
        print(header, file=sys.stderr)
        self.bar = tqdm(total=total, initial=done, desc="runs", unit="run", file=sys.stderr, dynamic_ncols=True)
        self.t0 = time.time()

    def say(self, text: str) -> None:
        if self.enabled:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr)

    def update(self, status: dict, states: dict) -> None:
        if not self.enabled:
            return
        done = sum(1 for s in states.values() if s == "done")
        failed = sum(1 for s in states.values() if s == "failed")
        running = [n for n, s in status.items() if s.get("state") in ("started", "running") and n not in states]
        self.bar.n = self.bar.initial + done + failed
        self.bar.set_postfix_str(f"{done} done, {len(running)} running, {failed} failed", refresh=False)
        self.bar.refresh()
        for name in [n for n in self.lines if n not in running[: self.SHOWN]]:
            self.lines.pop(name).close()
        for name in running[: self.SHOWN]:
            s = status[name]
            if name not in self.lines:
                self.lines[name] = self.tqdm(total=0, bar_format="  {desc}", file=sys.stderr, leave=False)
            what = "starting"
            if "module" in s:
                what = (f"{s['module']} generation {s['generation'] + 1}, best {s['best_fraction']:.3f} of max "
                        f"(threshold {self.thresholds[name].get(s['module'], float('nan')):.2f})")
            retry = f", retry {s['attempts'] - 1}" if s.get("attempts", 1) > 1 else ""
            self.lines[name].set_description_str(f"{name}: {what}{retry}", refresh=True)

    def close(self) -> None:
        if self.enabled:
            for line in self.lines.values():
                line.close()
            self.bar.close()
