"""`ontogeny train`: evolve a hierarchy's modules one by one (thesis 3.3.2 and 4.1).

Modules train in dependency order. Each evolves with NEAT (ontogeny.neat_thesis) while
every module it builds on is frozen but active: an individual is evaluated as the merge of
the frozen modules' best genomes with its own genome, through runtime_c's batched episodes.
A module stops at its fitness threshold or its generation budget; its best genome is frozen.

The run folder:
    run.json         the command, seed, spec hash, versions, and state (running, done)
    spec.toml        the spec as trained (a resumed run must match it)
    metrics.jsonl    one line per generation (see METRIC_KEYS)
    checkpoint.pkl   the whole evolutionary state, written atomically every generation
    controller.json  at the end: the merged network and the per-module results

A killed run continues with --resume and reaches the same controller as an uninterrupted
run with the same seed: all randomness comes from the `random` module, whose state is in
the checkpoint, and the checkpoint stores counters as integers (neat-python's own
checkpointing re-seeds the RNG and advances the id counters when it pickles the config).
"""

from __future__ import annotations

import json
import pickle
import random
import shutil
import statistics
import sys
import time
from itertools import count
from pathlib import Path

from . import __version__, controller, model, network, neat_config, optimizers, runtime, seeds
from . import spec as specmod
from .optimizers import NODE_ID_STRIDE, genome_size, module_config  # noqa: F401 (the trainer's names)

CHECKPOINT_FORMAT = "ontogeny-checkpoint"
CHECKPOINT_VERSION = 2  # 2: speciation mended, optimizer snapshots, NumPy's generator state
METRIC_KEYS = ("module", "generation", "best_fitness", "best_fraction", "mean_fitness", "median_fitness",
               "species", "compat_threshold", "best_nodes", "best_links", "eval_s", "reproduce_s",
               "module_wall_s", "evaluations", "time", "optimizer", "sigma")
# species and compat_threshold are NEAT's; a CMA-ES module records species 1, compat_threshold
# null and its step size in sigma (null for NEAT)


class TrainError(ValueError):
    """A run that cannot start or continue; the message names the file and the problem."""


def _write_json(path: Path, doc: dict) -> None:
    controller.write_atomic(path, json.dumps(doc, indent=1) + "\n")


def _write_pickle(path: Path, obj) -> None:
    controller.write_atomic(path, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def load_checkpoint(path: Path) -> dict:
    """Read and check a checkpoint; refuse corrupt or foreign files with a clear message."""
    try:
        with open(path, "rb") as f:
            state = pickle.load(f)
    except FileNotFoundError:
        raise TrainError(f"{path}: no checkpoint to resume from") from None
    except Exception as exc:  # truncated or not a pickle at all
        raise TrainError(f"{path}: corrupt checkpoint ({type(exc).__name__}: {exc}); nothing was changed") from None
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise TrainError(f"{path}: not an Ontogeny checkpoint; nothing was changed")
    if state.get("version") != CHECKPOINT_VERSION:
        raise TrainError(f"{path}: checkpoint version {state.get('version')!r}, this Ontogeny reads {CHECKPOINT_VERSION}")
    return state


class Trainer:
    def __init__(self, spec_path, out: Path, seed: int = 1, threads: int = 0, population: int | None = None,
                 max_generations: int | None = None, progress: bool = True, argv: list | None = None,
                 only: list | None = None):
        self.spec_arg = spec_path
        self.out = Path(out)
        self.seed = seed
        self.threads = threads
        self.overrides = {"population": population, "max_generations": max_generations}
        self.progress = progress
        self.argv = argv or []
        self.only = list(only) if only else None  # train just these modules (and what they build on)
        self.command = " ".join(self.argv) if self.argv else None
        self.resumed_by: list = []  # a resumed run keeps the command that started it, and lists the resumes

    # --- run folder ---------------------------------------------------------------------
    def _prepare(self, resume: bool, force: bool) -> dict | None:
        out = self.out
        if resume:
            if not (out / "checkpoint.pkl").is_file():
                raise TrainError(f"{out}: nothing to resume (no checkpoint.pkl)")
            state = load_checkpoint(out / "checkpoint.pkl")
            self.spec = specmod.load(out / "spec.toml")
            if self.spec_arg is not None:
                given = specmod.load(self.spec_arg)
                if given.sha256 != self.spec.sha256:
                    raise TrainError(f"{out}: the run was trained from another spec than {given.path}; resume without SPEC or use a new folder")
            if state["spec_sha256"] != self.spec.sha256:
                raise TrainError(f"{out}/spec.toml: does not match the checkpoint (edited after the run started)")
            for key, value in self.overrides.items():
                if value is not None and value != state["overrides"][key]:
                    raise TrainError(f"{out}: --{key.replace('_', '-')} {value} differs from the run's {state['overrides'][key]}")
            self.overrides = state["overrides"]
            self.seed = state["seed"]
            try:
                before = json.loads((out / "run.json").read_text())
            except (OSError, json.JSONDecodeError):
                before = {}
            if before.get("command"):
                self.resumed_by = list(before.get("resumed_by", [])) + [self.command]
                self.command = before["command"]
            self._write_run_json("running")
            return state
        self.spec = specmod.load(self.spec_arg)
        if out.exists() and any(out.iterdir()):
            if not force:
                raise TrainError(f"{out}: folder exists and is not empty; use --resume to continue it or --force to overwrite")
            if not (out / "run.json").is_file():
                raise TrainError(f"{out}: --force only overwrites a run folder (one with run.json); this one is not, so nothing was removed")
            shutil.rmtree(out)
        out.mkdir(parents=True, exist_ok=True)
        controller.write_atomic(out / "spec.toml", self.spec.text)
        (out / "metrics.jsonl").write_text("")
        self._write_run_json("running")
        return None

    def _write_run_json(self, state: str, extra: dict | None = None) -> None:
        doc = {
            "command": self.command,
            "spec": self.spec.name,
            "spec_sha256": self.spec.sha256,
            "seed": self.seed,
            "threads": self.threads,
            "overrides": self.overrides,
            "versions": controller.current_versions(),
            "state": state,
        }
        if self.resumed_by:
            doc["resumed_by"] = self.resumed_by
        if extra:
            doc.update(extra)
        _write_json(self.out / "run.json", doc)

    # --- the loop -----------------------------------------------------------------------
    def run(self, resume: bool = False, force: bool = False) -> controller.Controller:
        state = self._prepare(resume, force)
        m = model.load(self.spec.model, passive_springs=self.spec.passive_springs)
        self.info = model.describe(m)
        self.sim = runtime.Simulator(self.spec.model, passive_springs=self.spec.passive_springs)
        if state is None:
            random.seed(self.seed)
            state = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "spec_sha256": self.spec.sha256,
                     "seed": self.seed, "overrides": self.overrides, "completed": {}, "current": None,
                     "metrics_lines": 0, "rng": None, "numpy_rng": None}
        else:
            random.setstate(state["rng"])
            optimizers.set_numpy_state(state["numpy_rng"])
            self._truncate_metrics(state["metrics_lines"])
        self.state = state
        modules = self.spec.modules
        if self.only:
            unknown = [n for n in self.only if n not in {m.name for m in modules}]
            if unknown:
                raise TrainError(f"{self.spec.path}: no module named {unknown[0]!r}")
            wanted = {m.name for n in self.only for m in self.spec.closure(n)}
            modules = [m for m in modules if m.name in wanted]
        for module in modules:
            if module.name in state["completed"]:
                continue
            self._train_module(module)
        return self._finish(modules)

    def _truncate_metrics(self, lines: int) -> None:
        path = self.out / "metrics.jsonl"
        kept = path.read_text().splitlines(keepends=True)[:lines] if path.exists() else []
        controller.write_atomic(path, "".join(kept))

    def _budget(self, module):
        pop = self.overrides["population"] or module.population
        gens = self.overrides["max_generations"] or module.max_generations
        return pop, gens

    def _checkpoint(self) -> None:
        self.state["rng"] = random.getstate()
        self.state["numpy_rng"] = optimizers.numpy_state()
        _write_pickle(self.out / "checkpoint.pkl", self.state)

    def _train_module(self, module: specmod.ModuleSpec) -> None:
        pop_size, max_gens = self._budget(module)
        if module.optimizer == "cma":  # its own population option; --population still overrides
            pop_size = self.overrides["population"] or module.cma["population"]
        st = self.state
        cur = st["current"]
        _, input_keys = module_config(module, 2)
        gc = neat_config.make_config().genome_config
        outputs = [d.name for d in self.info.dofs]
        want_outputs = module.initial_outputs or outputs
        for name in want_outputs:
            if name not in outputs:
                raise TrainError(f"{self.spec.path}: module {module.name!r} topology names unknown DoF {name!r}")
        links = [(input_keys[i], outputs.index(o)) for i in module.initial_inputs for o in want_outputs]
        allowed = [input_keys[i] for i in module.allowed_inputs]
        dofs = self.info.dofs
        start = seeds.start_weights(module.start, links, input_keys["bias"], [d.lo for d in dofs], list(self.sim.rest),
                                    [d.hi for d in dofs])
        frozen = [(m.index, st["completed"][m.name]["genome"]) for m in self.spec.closure(module.name) if m.name != module.name]
        task_struct = module.task.to_struct(outputs, self.sim.rest, self.sim.timestep)

        if cur is None:  # a fresh module
            search = optimizers.make(module, pop_size, links, allowed, start)
            cur = {"module": module.name, "optimizer": module.optimizer, "generation": 0, "best": None,
                   "wall_s": 0.0, "evaluations": 0}
            st["current"] = cur
        else:
            if cur["module"] != module.name or cur.get("optimizer") != module.optimizer:
                raise TrainError(f"{self.out}/checkpoint.pkl: checkpoint is inside module {cur['module']!r}, expected {module.name!r}")
            search = optimizers.make(module, pop_size, links, allowed, start, snapshot=cur["search"])

        bar = None
        if self.progress:
            from tqdm import tqdm

            bar = tqdm(total=max_gens, initial=cur["generation"], desc=f"{module.name:>10}", unit="gen",
                       file=sys.stderr, dynamic_ncols=True, leave=True)
        start_t = time.perf_counter() - cur["wall_s"]
        done = False
        while not done:
            gen = cur["generation"]
            t0 = time.perf_counter()
            members = search.genomes()
            ids = [g for g, _ in members]
            nets = [network.merge(frozen + [(module.index, genome)], gc.input_keys, gc.output_keys) for _, genome in members]
            res = self.sim.evaluate(task_struct, nets, threads=self.threads)
            cur["evaluations"] += len(ids)
            eval_s = time.perf_counter() - t0
            k = max(range(len(ids)), key=lambda i: (res.fitness[i], -ids[i]))
            best_now = members[k][1]
            best_now.fitness = float(res.fitness[k])
            best_fraction = float(res.fraction[k])
            if cur["best"] is None or res.fitness[k] > cur["best"]["fitness"]:
                cur["best"] = {"genome": best_now, "fitness": float(res.fitness[k]), "fraction": best_fraction,
                               "generation": gen, "reason": res.reason_names()[k], "frames": int(res.frames[k])}
            done = cur["best"]["fraction"] >= module.threshold or gen + 1 >= max_gens
            t1 = time.perf_counter()
            if not done:
                search.tell(res.fitness.tolist(), gen)
            else:
                for (_, genome), f in zip(members, res.fitness):
                    genome.fitness = float(f)
            repro_s = time.perf_counter() - t1
            hidden, nlinks = genome_size(best_now)
            sm = search.metrics()
            line = {
                "module": module.name, "generation": gen, "best_fitness": float(res.fitness[k]),
                "best_fraction": best_fraction, "mean_fitness": float(res.fitness.mean()),
                "median_fitness": float(statistics.median(res.fitness.tolist())), "species": sm["species"],
                "compat_threshold": sm["compat_threshold"], "best_nodes": hidden,
                "best_links": nlinks, "eval_s": eval_s, "reproduce_s": repro_s,
                "module_wall_s": time.perf_counter() - start_t, "evaluations": cur["evaluations"], "time": time.time(),
                "optimizer": module.optimizer, "sigma": sm.get("sigma"),
            }
            with open(self.out / "metrics.jsonl", "a") as f:
                f.write(json.dumps(line) + "\n")
            st["metrics_lines"] += 1
            if bar:
                what = f"{sm['species']} species" if module.optimizer == "neat" else f"sigma {sm['sigma']:.3g}"
                bar.set_postfix_str(f"best {best_fraction:.3f} of max (target {module.threshold:.2f}), {what}")
                bar.update(1)
            cur["generation"] = gen + 1
            cur["wall_s"] = time.perf_counter() - start_t
            cur["search"] = search.snapshot()
            if done:
                best = cur["best"]
                st["completed"][module.name] = {
                    "genome": best["genome"], "generations": gen + 1, "wall_s": cur["wall_s"],
                    "fitness": best["fitness"], "fraction": best["fraction"], "threshold": module.threshold,
                    "reached": best["fraction"] >= module.threshold, "evaluations": cur["evaluations"],
                    "best_generation": best["generation"], "population": len(ids), "optimizer": module.optimizer,
                }
                st["current"] = None
            self._checkpoint()
        if bar:
            bar.close()

    def _finish(self, trained) -> controller.Controller:
        st = self.state
        gc = neat_config.make_config().genome_config
        modules = [(m.index, st["completed"][m.name]["genome"]) for m in trained]
        net = network.merge(modules, gc.input_keys, gc.output_keys)
        dofs = self.info.dofs
        first = trained[0].task
        results = []
        for m in trained:
            c = st["completed"][m.name]
            hidden, links = genome_size(c["genome"])
            results.append({"name": m.name, "index": m.index, "depends_on": m.builds_on,
                            "generations": c["generations"], "wall_s": round(c["wall_s"], 3),
                            "fitness": c["fitness"], "fraction": c["fraction"], "threshold": c["threshold"],
                            "reached": c["reached"], "evaluations": c["evaluations"], "population": c["population"],
                            "optimizer": c.get("optimizer", "neat"),
                            "hidden": hidden, "links": links})
        ctl = controller.build(
            net, results, [d.name for d in dofs], [d.lo for d in dofs], self.sim.rest, [d.hi for d in dofs],
            [first.kp_of(d.name) for d in dofs], physics_hz=first.physics_hz, control_hz=first.control_hz,
            model_file=self.spec.model,
            spec={"name": self.spec.name, "sha256": self.spec.sha256, "text": self.spec.text},
        )
        controller.save(ctl, self.out / "controller.json")
        total = sum(r["wall_s"] for r in results)
        self._write_run_json("done", {"modules": results, "total_wall_s": round(total, 3),
                                      "total_generations": sum(r["generations"] for r in results),
                                      "ontogeny": __version__})
        return ctl
