"""`ontogeny train`: evolve a hierarchy's modules one by one (thesis 3.3.2 and 4.1).

Modules train in dependency order. Each evolves with NEAT (ontogeny.train.neat_thesis) while
every module it builds on is frozen but active: an individual is evaluated as the merge of
the frozen modules' best genomes with its own genome, through runtime_c's batched episodes.
A module stops at its fitness threshold or its generation budget; its best genome is frozen.

The run folder:
    run.json         the command, seed, spec hash, versions, and state (running, done)
    spec.toml        the spec as trained (a resumed run must match it)
    metrics.jsonl    one line per generation (see METRIC_KEYS)
    checkpoint.pkl   the whole evolutionary state, written atomically every generation
    controller.json  at the end: the merged network and the per-module results

Nothing is written before everything is checked: the spec (ontogeny.train.spec's validation pass),
the command's options, and what training builds from them (the C runtime's character and each
module's task, NEAT configs); a new run folder then appears at once (staged beside --out and
renamed), and --resume checks checkpoint.pkl, run.json and metrics.jsonl against the spec first.

A killed run continues with --resume and reaches the same controller as an uninterrupted
run with the same seed: all randomness comes from the `random` module, whose state is in
the checkpoint, and the checkpoint stores counters as integers (neat-python's own
checkpointing re-seeds the RNG and advances the id counters when it pickles the config).
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import random
import shlex
import shutil
import statistics
import sys
import tempfile
import time
import tomllib
from pathlib import Path

from ontogeny import __version__
from ontogeny.core import checks, contract, controller, model, network, runtime, stepper
from ontogeny.train import neat_config, optimizers, overrides, perturb, seeds
from ontogeny.train import step_prior
from ontogeny.train import spec as specmod
from ontogeny.train.neat_thesis import ThesisGenome, ThesisSpeciesSet
from ontogeny.train.optimizers import NODE_ID_STRIDE, genome_size, module_config  # noqa: F401 (the trainer's names)

CHECKPOINT_FORMAT = "ontogeny-checkpoint"
CHECKPOINT_VERSION = 2  # 2: speciation mended (issue 14), optimizer snapshots
METRIC_KEYS = ("module", "generation", "best_fitness", "best_fraction", "mean_fitness", "median_fitness",
               "species", "compat_threshold", "best_nodes", "best_links", "eval_s", "reproduce_s",
               "module_wall_s", "evaluations", "time", "optimizer", "sigma")
# species and compat_threshold are NEAT's; a CMA-ES module records species 1, compat_threshold
# null and its step size in sigma (null for NEAT)


class TrainError(ValueError):
    """A run that cannot start or continue; the message names the file and the problem."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _write_json(path: Path, doc: dict) -> None:
    controller.write_atomic(path, json.dumps(doc, indent=1) + "\n")


def _write_pickle(path: Path, obj) -> None:
    controller.write_atomic(path, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


class _CheckpointUnpickler(pickle.Unpickler):
    """Unpickles only what a checkpoint holds (neat-python's and the thesis's classes, plain
    containers): a foreign pickle is refused before any of its code could run."""

    BUILTINS = {"float", "int", "bool", "complex", "set", "frozenset", "dict", "list", "tuple", "object", "str", "bytes"}

    def find_class(self, module, name):
        if module.startswith("hierarchies."):  # checkpoints pickled before the package was named ontogeny
            module = "ontogeny." + module[len("hierarchies."):]
        if module == "ontogeny.neat_thesis":  # pickled before the package was laid out by concern
            module = "ontogeny.train.neat_thesis"
        if (module == "neat" or module.startswith("neat.") or module == "ontogeny.train.neat_thesis"
                or (module == "builtins" and name in self.BUILTINS) or (module, name) in
                {("itertools", "count"), ("copyreg", "_reconstructor"), ("collections", "OrderedDict")}):
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"it names {module}.{name}, which no checkpoint holds")


def load_checkpoint(path: Path) -> dict:
    """Read a checkpoint and check its envelope; refuse corrupt or foreign files with one line.
    check_checkpoint checks its contents against the spec."""
    try:
        with open(path, "rb") as f:
            state = _CheckpointUnpickler(f).load()
    except FileNotFoundError:
        raise TrainError(f"{path}: no checkpoint to resume from") from None
    except Exception as exc:  # noqa: BLE001 - truncated, not a pickle, foreign classes, ...
        msg = checks.show(str(exc).splitlines()[0] if str(exc) else "", 160)
        raise TrainError(f"{path}: corrupt checkpoint ({type(exc).__name__}: {msg}); nothing was changed") from None
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise TrainError(f"{path}: not an Ontogeny checkpoint (key 'format' should be {CHECKPOINT_FORMAT!r}); nothing was changed")
    if state.get("version") != CHECKPOINT_VERSION:
        raise TrainError(f"{path}: key 'version' should be {CHECKPOINT_VERSION} (what this Ontogeny reads), got {checks.show(state.get('version'))}; nothing was changed")
    return state


CHECKPOINT_KEYS = {"format", "version", "spec_sha256", "seed", "overrides", "completed", "current", "metrics_lines", "rng"}
COMPLETED_KEYS = {"genome", "generations", "wall_s", "fitness", "fraction", "threshold", "reached", "evaluations",
                  "best_generation", "population"}
CURRENT_KEYS = {"module", "generation", "population", "species", "best", "wall_s", "evaluations", "node_next",
                "genome_next", "tracker", "compat"}  # a NEAT module's (optimizers.NeatSearch.snapshot)
CMA_CURRENT_KEYS = {"module", "generation", "best", "wall_s", "evaluations", "cma_seed", "cma_fitness"}  # CmaSearch's
STEPPER_CURRENT_KEYS = {"module", "generation", "wall_s", "evaluations", "cma_seed", "step_search"}  # _train_stepper's
STEPPER_COMPLETED_KEYS = (COMPLETED_KEYS - {"genome"}) | {"params", "validation_stood", "validation_fraction"}
WALKER_CURRENT_KEYS = {"module", "generation", "wall_s", "evaluations", "cma_seed", "walk_search"}  # _train_walker's
WALKER_COMPLETED_KEYS = (COMPLETED_KEYS - {"genome"}) | {"params", "validation_objective"}  # a stopper's too
STOPPER_CURRENT_KEYS = {"module", "generation", "wall_s", "evaluations", "cma_seed", "stop_search"}  # _train_walker's, stopping
SNAPSHOT_KEY = {"walker": "walk_search", "stopper": "stop_search"}  # the search's state in current
BEST_KEYS = {"genome", "fitness", "fraction", "generation", "reason", "frames"}
VALIDATED = {"validation_fraction"}  # in completed and current.best where the module has validation_episodes


def _check_genome(g, ndof: int, path, key: str) -> None:
    """A module genome the merge can use: output nodes 0..ndof-1, links between known nodes, finite weights."""
    err = TrainError
    if not isinstance(g, ThesisGenome) or not isinstance(getattr(g, "nodes", None), dict) \
            or not isinstance(getattr(g, "connections", None), dict):
        checks.refuse(err, path, key, "a ThesisGenome", got=f"got {type(g).__name__}")
    for node in g.nodes:
        if isinstance(node, bool) or not isinstance(node, int) or not 0 <= node <= checks.INT32_MAX:
            checks.refuse(err, path, f"{key}.nodes", "node ids in 0..2147483647", node)
    missing = [o for o in range(ndof) if o not in g.nodes]
    if missing:
        checks.refuse(err, path, f"{key}.nodes", f"the {ndof} output nodes 0..{ndof - 1}", got=f"output {missing[0]} is missing")
    for ck, cg in g.connections.items():
        if not (isinstance(ck, tuple) and len(ck) == 2 and all(isinstance(x, int) and not isinstance(x, bool) for x in ck)
                and (-contract.NINPUT <= ck[0] < 0 or ck[0] in g.nodes) and ck[1] in g.nodes
                and ck[1] >= 0 and getattr(cg, "key", None) == ck):
            checks.refuse(err, path, f"{key}.connections", "links between the genome's inputs and nodes", ck)
        checks.number(getattr(cg, "weight", None), err, path, f"{key}.connections[{ck}].weight",
                      lo=-controller.WEIGHT_MAX, hi=controller.WEIGHT_MAX)  # what controller.json admits
        if not isinstance(getattr(cg, "enabled", None), bool):
            checks.refuse(err, path, f"{key}.connections[{ck}].enabled", "true or false", getattr(cg, "enabled", None))


def _check_keys(doc, keys: set, path, key: str, optional: set = frozenset()) -> None:
    if not isinstance(doc, dict):
        checks.refuse(TrainError, path, key, "a table", got=f"got {type(doc).__name__}")
    missing, extra = keys - set(doc), set(doc) - keys - optional
    if missing or extra:
        what = f"'{sorted(missing)[0]}' is missing" if missing else f"unknown key {checks.show(sorted(map(str, extra))[0])}"
        checks.refuse(TrainError, path, key, f"a table of {', '.join(sorted(keys))}", got=what)


def check_checkpoint(state: dict, path: Path, spec: specmod.HierarchySpec, metrics_lines: int) -> None:
    """Every key of a checkpoint against the run's spec: types, ranges, module names, genomes."""
    err, ndof = TrainError, len(spec.dof_names)
    _check_keys(state, CHECKPOINT_KEYS, path, "(top level)", {"starts"})
    sha = state["spec_sha256"]
    if not isinstance(sha, str) or len(sha) != 64:
        checks.refuse(err, path, "spec_sha256", "a SHA-256 in hex", sha)
    checks.integer(state["seed"], err, path, "seed")
    _check_keys(state["overrides"], {"population", "max_generations"}, path, "overrides")
    for key in ("population", "max_generations"):
        lo, hi = specmod.INTEGERS[key]
        if state["overrides"][key] is not None:
            checks.integer(state["overrides"][key], err, path, f"overrides.{key}", lo=lo, hi=hi)
    checks.integer(state["metrics_lines"], err, path, "metrics_lines", lo=0, hi=metrics_lines)
    try:
        random.Random().setstate(state["rng"])
    except Exception:  # noqa: BLE001 - any malformed state
        checks.refuse(err, path, "rng", "a state of Python's random module", got=f"got {type(state['rng']).__name__}")
    names = [m.name for m in spec.modules]
    _check_starts(state.get("starts", {}), path, spec)
    completed = state["completed"]
    if not isinstance(completed, dict):
        checks.refuse(err, path, "completed", "a table of module results", got=f"got {type(completed).__name__}")
    for name, c in completed.items():
        key = f"completed.{specmod.key_part(name)}"
        if name not in names:
            checks.refuse(err, path, key, f"a module of the spec ({', '.join(names)})", name)
        missing = [d for d in spec.module(name).builds_on if d not in completed]
        if missing:
            checks.refuse(err, path, key, "a module whose dependencies are done", got=f"{missing[0]!r} is not")
        if spec.module(name).optimizer == "stepper":
            _check_keys(c, STEPPER_COMPLETED_KEYS, path, key)
            _check_step_params(c["params"], path, f"{key}.params")
            checks.integer(c["validation_stood"], err, path, f"{key}.validation_stood", lo=0,
                           hi=spec.module(name).validation_episodes)
        elif spec.module(name).optimizer in SNAPSHOT_KEY:
            _check_keys(c, WALKER_COMPLETED_KEYS, path, key)
            _check_step_params(c["params"], path, f"{key}.params")
            checks.number(c["validation_objective"], err, path, f"{key}.validation_objective", lo=0.0)
        else:
            _check_keys(c, COMPLETED_KEYS, path, key, VALIDATED)
            _check_genome(c["genome"], ndof, path, f"{key}.genome")
        if c.get("validation_fraction") is not None:
            checks.number(c["validation_fraction"], err, path, f"{key}.validation_fraction", lo=0.0)
        for k in ("generations", "evaluations", "best_generation", "population"):
            checks.integer(c[k], err, path, f"{key}.{k}", lo=0)
        for k in ("wall_s", "fitness", "fraction", "threshold"):
            checks.number(c[k], err, path, f"{key}.{k}", lo=0.0)
        if not isinstance(c["reached"], bool):
            checks.refuse(err, path, f"{key}.reached", "true or false", c["reached"])
    cur = state["current"]
    if cur is None:
        return
    optimizer = spec.module(cur["module"]).optimizer if isinstance(cur, dict) and cur.get("module") in names else None
    is_cma = optimizer == "cma"
    _check_keys(cur, {"cma": CMA_CURRENT_KEYS, "stepper": STEPPER_CURRENT_KEYS,
                      "walker": WALKER_CURRENT_KEYS, "stopper": STOPPER_CURRENT_KEYS}.get(optimizer, CURRENT_KEYS), path,
                "current")
    name = cur["module"]
    if name not in names or name in completed:
        checks.refuse(err, path, "current.module", f"a module of the spec not yet done ({', '.join(n for n in names if n not in completed)})", name)
    missing = [d for d in spec.module(name).builds_on if d not in completed]
    if missing:
        checks.refuse(err, path, "current.module", "a module whose dependencies are done", got=f"{missing[0]!r} is not")
    for k in ("generation", "evaluations"):
        checks.integer(cur[k], err, path, f"current.{k}", lo=0)
    checks.number(cur["wall_s"], err, path, "current.wall_s", lo=0.0)
    if optimizer == "stepper":
        _check_stepper(cur, path, spec.module(name))
        return
    if optimizer in SNAPSHOT_KEY:
        _check_walker(cur, path, optimizer)
        return
    if is_cma:
        _check_cma(cur, path)
    else:
        _check_neat(cur, path, spec, ndof)
    best = cur["best"]
    if best is not None:
        _check_keys(best, BEST_KEYS, path, "current.best", VALIDATED)
        _check_genome(best["genome"], ndof, path, "current.best.genome")
        checks.number(best["fitness"], err, path, "current.best.fitness", lo=0.0)
        checks.number(best["fraction"], err, path, "current.best.fraction", lo=0.0)
        checks.integer(best["generation"], err, path, "current.best.generation", lo=0)
        checks.integer(best["frames"], err, path, "current.best.frames", lo=0)
        if best["reason"] not in runtime.REASONS:
            checks.refuse(err, path, "current.best.reason", f"one of {', '.join(runtime.REASONS)}", best["reason"])


def _check_neat(cur: dict, path, spec: specmod.HierarchySpec, ndof: int) -> None:
    """A NEAT module's state: population, species, counters, innovation tracker."""
    from neat.innovation import InnovationTracker
    from neat.species import Species

    err, name = TrainError, cur["module"]
    for k in ("node_next", "genome_next"):
        checks.integer(cur[k], err, path, f"current.{k}", lo=0)
    checks.number(cur["compat"], err, path, "current.compat", lo=0.0, lo_open=True)
    pop = cur["population"]
    if not isinstance(pop, dict) or not pop:
        checks.refuse(err, path, "current.population", "a non-empty table of genomes", got=f"got {type(pop).__name__}")
    for gid, g in pop.items():
        checks.integer(gid, err, path, "current.population (genome id)", lo=0)
        _check_genome(g, ndof, path, f"current.population[{gid}]")
    # the counters go on from here: no new node or genome may reuse an id the population holds
    module = spec.module(name)
    first_node = NODE_ID_STRIDE * (module.index + 1)
    highest = max((k for g in pop.values() for k in g.nodes), default=0)
    checks.integer(cur["node_next"], err, path, "current.node_next", lo=max(first_node, highest + 1))
    checks.integer(cur["genome_next"], err, path, "current.genome_next", lo=max(pop) + 1)
    species = cur["species"]
    if not isinstance(species, ThesisSpeciesSet) or not isinstance(getattr(species, "species", None), dict) \
            or not isinstance(getattr(species, "genome_to_species", None), dict):
        checks.refuse(err, path, "current.species", "a ThesisSpeciesSet", got=f"got {type(species).__name__}")
    members = set()
    for sid, s in species.species.items():
        if not isinstance(s, Species) or not isinstance(getattr(s, "members", None), dict) \
                or not set(s.members) <= set(pop) or any(pop[g] is not s.members[g] for g in s.members):
            checks.refuse(err, path, f"current.species.species[{checks.show(sid)}]", "a species of genomes in current.population",
                          got=f"got {type(s).__name__}")
        members |= set(s.members)
    if members != set(pop) or set(species.genome_to_species) != set(pop):
        checks.refuse(err, path, "current.species", "the species of exactly the genomes in current.population",
                      got=f"{len(members)} genomes in species, {len(pop)} in the population")
    if not isinstance(cur["tracker"], InnovationTracker):
        checks.refuse(err, path, "current.tracker", "an InnovationTracker", got=f"got {type(cur['tracker']).__name__}")


def _check_cma(cur: dict, path) -> None:
    """A CMA-ES module's state: its generator's seed and one list of finite fitness per generation
    it was told (as many as it ran, each as long as its population)."""
    err = TrainError
    checks.integer(cur["cma_seed"], err, path, "current.cma_seed", lo=1, hi=2**31 - 2)
    _check_told(cur["cma_fitness"], cur["generation"], path, "current.cma_fitness",
                f"a list of {cur['generation']} generations' fitness (current.generation)",
                "a list of the population's fitness (all generations alike)")


def _check_told(rows, generations: int, path, key: str, whole: str, each: str) -> None:
    """What an optimizer was told: one list per generation run, all of one length (at least 2),
    of finite numbers (CMA-ES modules' fitness, the stepper's objectives)."""
    if not isinstance(rows, list) or len(rows) != generations:
        checks.refuse(TrainError, path, key, whole,
                      got=f"got {type(rows).__name__} of {len(rows) if isinstance(rows, list) else '?'}")
    for g, row in enumerate(rows):
        if not isinstance(row, list) or len(row) < 2 or len(row) != len(rows[0]):
            checks.refuse(TrainError, path, f"{key}[{g}]", each, got=f"got {type(row).__name__}")
        for k, f in enumerate(row):
            checks.number(f, TrainError, path, f"{key}[{g}][{k}]")


def _check_step_params(params, path, key: str) -> None:
    """A stepper's parameters: every name of stepper.PARAMS (the OPTIONAL ones may be absent: a
    checkpoint written before walking existed), each finite and inside its bounds."""
    if not isinstance(params, dict) or not set(stepper.PARAM_NAMES) - set(stepper.OPTIONAL) <= set(params) <= \
            set(stepper.PARAM_NAMES):
        checks.refuse(TrainError, path, key, f"a table of the stepper's {stepper.NPARAM} parameters",
                      got=f"got {type(params).__name__}")
    for name, lo, hi, _d, _doc in stepper.PARAMS:
        if name in params:
            checks.number(params[name], TrainError, path, f"{key}.{name}", lo=lo, hi=hi)


def _check_stepper(cur: dict, path, module) -> None:
    """A stepper module's state: its CMA-ES seed and StepSearch's snapshot (every told generation's
    objectives, one per candidate; the best so far; the history)."""
    from ontogeny.train import step_search

    err = TrainError
    checks.integer(cur["cma_seed"], err, path, "current.cma_seed", lo=1, hi=2**31 - 2)
    snap = cur["step_search"]
    if snap is None:
        if cur["generation"]:
            checks.refuse(err, path, "current.step_search", "the search's snapshot after a generation", snap)
        return
    _check_keys(snap, {"told", "best", "history"}, path, "current.step_search")
    _check_told(snap["told"], cur["generation"], path, "current.step_search.told",
                f"a list of {cur['generation']} generations' objectives", "a list of one objective per candidate")
    best = snap["best"]
    _check_keys(best, {"x", "validation_stood", "generation"}, path, "current.step_search.best")
    x = checks.array(best["x"], err, path, "current.step_search.best.x", lo=len(step_search.SEARCHED),
                     hi=len(step_search.SEARCHED), what=f"{len(step_search.SEARCHED)} numbers")
    for k, v in enumerate(x):
        checks.number(v, err, path, f"current.step_search.best.x[{k}]")
    checks.integer(best["validation_stood"], err, path, "current.step_search.best.validation_stood", lo=0,
                   hi=module.validation_episodes)
    checks.integer(best["generation"], err, path, "current.step_search.best.generation", lo=0, hi=cur["generation"])
    if not isinstance(snap["history"], list):
        checks.refuse(err, path, "current.step_search.history", "a list", got=f"got {type(snap['history']).__name__}")


def _check_starts(starts, path, spec: specmod.HierarchySpec) -> None:
    """The gaits the walker modules start from (spec key stepper.start, read when the run began)."""
    from ontogeny.train import walk_search

    if not isinstance(starts, dict):
        checks.refuse(TrainError, path, "starts", "a table of walker modules' starting gaits", got=f"got {type(starts).__name__}")
    for name, gait in starts.items():
        key = f"starts.{specmod.key_part(name)}"
        if name not in [m.name for m in spec.modules if m.stepper.get("start")]:
            checks.refuse(TrainError, path, key, "a walker module of the spec with stepper.start", name)
        if not isinstance(gait, dict) or not gait:
            checks.refuse(TrainError, path, key, "a table of walk_ parameters", got=f"got {type(gait).__name__}")
        for n, v in gait.items():
            if n not in walk_search.SEARCHED:
                checks.refuse(TrainError, path, f"{key}.{specmod.key_part(n)}", "a walk_ parameter of the stepper", n)
            checks.number(v, TrainError, path, f"{key}.{n}")


def _check_walker(cur: dict, path, optimizer: str = "walker") -> None:
    """A walker's or a stopper's state: its CMA-ES seed and WalkSearch's (StopSearch's) snapshot
    (as a stepper's, the best judged by its validation objective)."""
    from ontogeny.train import stop_search, walk_search

    err = TrainError
    key = SNAPSHOT_KEY[optimizer]
    checks.integer(cur["cma_seed"], err, path, "current.cma_seed", lo=1, hi=2**31 - 2)
    snap = cur[key]
    if snap is None:
        if cur["generation"]:
            checks.refuse(err, path, f"current.{key}", "the search's snapshot after a generation", snap)
        return
    _check_keys(snap, {"told", "best", "history"}, path, f"current.{key}")
    _check_told(snap["told"], cur["generation"], path, f"current.{key}.told",
                f"a list of {cur['generation']} generations' objectives", "a list of one objective per candidate")
    best = snap["best"]
    _check_keys(best, {"x", "validation_objective", "generation"}, path, f"current.{key}.best")
    n = len((walk_search if optimizer == "walker" else stop_search).SEARCHED)
    x = checks.array(best["x"], err, path, f"current.{key}.best.x", lo=n, hi=n, what=f"{n} numbers")
    for k, v in enumerate(x):
        checks.number(v, err, path, f"current.{key}.best.x[{k}]")
    checks.number(best["validation_objective"], err, path, f"current.{key}.best.validation_objective", lo=0.0)
    checks.integer(best["generation"], err, path, f"current.{key}.best.generation", lo=0, hi=cur["generation"])
    if not isinstance(snap["history"], list):
        checks.refuse(err, path, f"current.{key}.history", "a list", got=f"got {type(snap['history']).__name__}")


def _module_seed(seed: int, index: int, *tag) -> int:
    """A module's own 32-bit seed for a purpose (tag) from the run's seed: numpy's SeedSequence."""
    import numpy as np

    return int(np.random.SeedSequence([*tag, seed & 0xFFFFFFFF, index]).generate_state(1)[0])


def read_run_json(path: Path) -> dict:
    """run.json of an existing run: a JSON object whose command and resumes are strings."""
    doc = checks.read_json(path, TrainError, "not a run folder that --resume can continue", "; nothing was changed")
    if not isinstance(doc, dict):
        checks.refuse(TrainError, path, "(top level)", "a JSON object", got=f"got {type(doc).__name__}")
    if doc.get("command") is not None and not isinstance(doc["command"], str):
        checks.refuse(TrainError, path, "command", "a string", doc["command"])
    resumed = doc.get("resumed_by", [])
    if not isinstance(resumed, list) or not all(isinstance(c, str) or c is None for c in resumed):
        checks.refuse(TrainError, path, "resumed_by", "a list of commands (strings)", resumed)
    return doc


def read_metrics(path: Path, spec: specmod.HierarchySpec) -> int:
    """metrics.jsonl of an existing run: the number of lines, each before the last a JSON object of
    METRIC_KEYS (the last may be cut short by a kill; resuming truncates to the checkpoint's count)."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise TrainError(f"{path}: missing; not a run folder that --resume can continue") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TrainError(f"{path}: cannot be read as text ({checks.show(str(exc), 120)}); nothing was changed") from None
    names = {m.name for m in spec.modules}
    good = 0
    for k, line in enumerate(lines):
        try:
            doc = json.loads(line)
        except json.JSONDecodeError:
            doc = None
        if not isinstance(doc, dict) or not set(METRIC_KEYS) <= set(doc) or doc.get("module") not in names:
            if k == len(lines) - 1:
                break
            raise TrainError(f"{path}: line {k + 1} should be a JSON object of {', '.join(METRIC_KEYS)} for a module of the spec; nothing was changed")
        good += 1
    return good


THREADS_MAX = 1024


def check_options(seed, threads, population, max_generations, only) -> None:
    """The training command's own numbers and names, as the spec's: one line naming the option."""
    err = TrainError
    checks.integer(seed, err, None, "--seed")
    checks.integer(threads, err, None, "--threads", lo=0, hi=THREADS_MAX)
    for option, value, key in (("--population", population, "population"), ("--max-generations", max_generations, "max_generations")):
        if value is not None:
            lo, hi = specmod.INTEGERS[key]
            checks.integer(value, err, None, option, lo=lo, hi=hi)
    for k, name in enumerate(only or []):
        checks.text(name, err, None, f"--only[{k}]", pattern=specmod.MODULE_NAME, what="a module name")


class Trainer:
    def __init__(self, spec_path, out: Path, seed: int = 1, threads: int = 0, population: int | None = None,
                 max_generations: int | None = None, progress: bool = True, argv: list | None = None,
                 only: list | None = None, sets: list | None = None, on_generation=None):
        check_options(seed, threads, population, max_generations, only)
        self.spec_arg = spec_path
        # spec overrides, ["KEY=VALUE", ...] (ontogeny.train.overrides): applied to the spec before
        # anything is checked; the run folder's spec.toml is the spec they made
        self.sets = [overrides.split_assignment(a) for a in (sets or [])]
        self.on_generation = on_generation  # called with each metrics line, after its checkpoint
        self.out = Path(out)
        self.seed = seed
        self.threads = threads
        self.overrides = {"population": population, "max_generations": max_generations}
        self.progress = progress
        self.argv = argv or []
        self.only = list(only) if only else None  # train just these modules (and what they build on)
        self.command = shlex.join(self.argv) if self.argv else None  # quoted: a --set value with spaces reproduces
        self.resumed_by: list = []  # a resumed run keeps the command that started it, and lists the resumes
        self.starts: dict = {}  # walker module -> the gait its search starts from (stepper.start), read once

    # --- validation: everything that could fail later, before anything is written -------
    def validate(self) -> None:
        """Build what training needs for every module it will train (the C runtime's character
        and tasks, each module's NEAT config and initial links) from self.spec and the
        overrides; refuse with one line naming the file and key. Writes nothing."""
        spec = self.spec
        modules = spec.modules
        if self.only:
            names = [m.name for m in modules]
            for k, n in enumerate(self.only):
                if n not in names:
                    checks.refuse(TrainError, None, f"--only[{k}]", f"a module of {spec.path} ({', '.join(names)})", n)
            wanted = {m.name for n in self.only for m in spec.closure(n)}
            modules = [m for m in modules if m.name in wanted]
        self.modules = modules
        try:
            self.sim = runtime.Simulator(spec.model, passive_springs=spec.passive_springs)
        except (ValueError, OSError) as exc:
            raise specmod.SpecError(f"{spec.path}: key 'model': the C runtime cannot drive {spec.model}: {checks.show(str(exc), 200)}") from None
        if spec.motor_layer is not None:  # the evolved lower motor layer drives the muscles
            from ontogeny.core.motor_layer import MotorLayer

            try:
                self.sim.set_motor(MotorLayer.load(spec.motor_layer))
            except ValueError as exc:
                raise specmod.SpecError(f"{spec.path}: key 'motor_layer': {checks.show(str(exc), 300)}") from None
        outputs = list(spec.dof_names)
        if self.sim.ndof != len(outputs):
            raise specmod.SpecError(f"{spec.path}: key 'model': the C runtime finds {self.sim.ndof} DoF in {spec.model}, MuJoCo {len(outputs)}")
        self.outputs = outputs
        self.task_structs, self.links = {}, {}
        for m in modules:
            try:
                ts = m.task.to_struct(outputs, self.sim.rest, self.sim.timestep)
                self.sim.evaluate(ts, [])  # no episode: ont_task_check alone
            except (ValueError, runtime.RuntimeError_) as exc:
                raise specmod.SpecError(f"{spec.path}: key '{m.where}': the C runtime refuses its task: {checks.show(str(exc), 200)}") from None
            if m.optimizer in specmod.SEARCH_OPTIMIZERS:  # no network: CMA-ES on the stepper's parameters
                self.task_structs[m.name] = ts
                if m.stepper.get("start") and m.name not in self.starts:  # read when the run begins, kept in
                    # the checkpoint: a resume (the run folder's spec.toml) needs the file no more
                    from ontogeny.train import walk_search

                    where = self.spec.path.parent / m.stepper["start"]
                    self.starts[m.name] = walk_search.gait_of(
                        where, specmod.SpecError, f"{spec.path}: key '{m.where}.stepper.start': ")
                continue
            pop, _ = self._budget(m)
            try:
                config, input_keys = module_config(m, pop)
            except Exception as exc:  # noqa: BLE001 - neat-python's own config checks
                raise specmod.SpecError(f"{spec.path}: key '{m.where}.neat': neat-python refuses the config: {checks.show(str(exc), 200)}") from None
            if config.genome_config.num_outputs != len(outputs):
                raise specmod.SpecError(f"{spec.path}: key 'model' should name a model with {config.genome_config.num_outputs} "
                                        f"actuated hinges (the networks' outputs), {spec.model} has {len(outputs)}")
            want = m.initial_outputs or outputs
            self.task_structs[m.name] = ts
            self.links[m.name] = ([(input_keys[i], outputs.index(o)) for i in m.initial_inputs for o in want],
                                  [input_keys[i] for i in m.allowed_inputs])

    # --- run folder ---------------------------------------------------------------------
    def _prepare(self, resume: bool, force: bool) -> dict | None:
        out = self.out
        if resume:
            if not (out / "checkpoint.pkl").is_file():
                raise TrainError(f"{out}: nothing to resume (no checkpoint.pkl)")
            state = load_checkpoint(out / "checkpoint.pkl")
            self.spec = specmod.load(out / "spec.toml")
            if self.spec_arg is not None:
                given = overrides.load(self.spec_arg, self.sets)
                if given.sha256 != self.spec.sha256:
                    raise TrainError(f"{out}: the run was trained from another spec than {given.path}; resume without SPEC or use a new folder")
            if state.get("spec_sha256") != self.spec.sha256:
                checks.refuse(TrainError, out / "checkpoint.pkl", "spec_sha256", f"the SHA-256 of {out / 'spec.toml'} "
                              "(spec.toml was edited after the run started, or the checkpoint is another run's)",
                              state.get("spec_sha256"))
            before = read_run_json(out / "run.json")
            layer_sha = before.get("motor_layer_sha256")
            if layer_sha is not None and self.spec.motor_layer is not None:
                now = hashlib.sha256(self.spec.motor_layer.read_bytes()).hexdigest()
                if now != layer_sha:
                    checks.refuse(TrainError, out / "run.json", "motor_layer_sha256",
                                  f"the SHA-256 of {self.spec.motor_layer} (the motor layer changed after the run started)", layer_sha)
            lines = read_metrics(out / "metrics.jsonl", self.spec)
            check_checkpoint(state, out / "checkpoint.pkl", self.spec, lines)
            self.starts = dict(state.get("starts", {}))
            for key, value in self.overrides.items():
                if value is not None and value != state["overrides"][key]:
                    raise TrainError(f"{out}: --{key.replace('_', '-')} {value} differs from the run's {state['overrides'][key]}")
            self.overrides = state["overrides"]
            self.seed = state["seed"]
            recorded = before.get("set", [])
            if not isinstance(recorded, list) or not all(isinstance(x, str) for x in recorded):
                checks.refuse(TrainError, out / "run.json", "set", "a list of KEY=VALUE strings", recorded)
            given = [f"{k}={v}" for k, v in self.sets]
            if given and given != recorded:
                raise TrainError(f"{out}: --set {' '.join(given)} differs from the run's ({' '.join(recorded) or 'none'}); "
                                 "resume without --set or use a new folder")
            self.sets = [overrides.split_assignment(x) for x in recorded]
            self.validate()
            if before.get("command"):
                self.resumed_by = list(before.get("resumed_by", [])) + [self.command]
                self.command = before["command"]
            self._write_run_json("running")
            return state
        self.spec = overrides.load(self.spec_arg, self.sets)
        if out.exists() and not out.is_dir():
            raise TrainError(f"{out}: exists and is not a folder; nothing was changed")
        if out.exists() and any(out.iterdir()):
            if not force:
                raise TrainError(f"{out}: folder exists and is not empty; use --resume to continue it or --force to overwrite")
            if not (out / "run.json").is_file():
                raise TrainError(f"{out}: --force only overwrites a run folder (one with run.json); this one is not, so nothing was removed")
        self.validate()
        self._create_folder()
        return None

    def _create_folder(self) -> None:
        """The new run folder, all or nothing: made beside --out under a temporary name with
        spec.toml, metrics.jsonl and run.json, then renamed into place (an old run that --force
        replaces is renamed away first and removed last). Modes follow the umask."""
        out = self.out
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".new", dir=out.parent))
        old = None
        try:
            os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700
            controller.write_atomic(tmp / "spec.toml", self.spec.text)
            self._copy_motor_layer(tmp)
            controller.write_atomic(tmp / "metrics.jsonl", "")
            self._write_run_json("running", folder=tmp)
            if out.is_dir() and any(out.iterdir()):  # --force, checked to hold a run
                old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
                os.rename(out, old / "run")
            elif out.is_dir():
                out.rmdir()
            os.rename(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            if old is not None and (old / "run").exists() and not out.exists():
                os.rename(old / "run", out)
                old.rmdir()
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def _copy_motor_layer(self, folder: Path) -> None:
        """The spec's motor layer file, copied into the run folder under the name the spec gives it,
        so the folder's spec.toml finds its own copy first (spec.motor_layer_path): a layer
        retrained later changes neither a resumed run nor the C generated from this one."""
        layer = self.spec.motor_layer
        if layer is None:
            return
        name = Path(tomllib.loads(self.spec.text)["motor_layer"])
        if name.is_absolute() or ".." in name.parts:
            return  # outside the folder by the spec's own words; run.json records its SHA-256
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        controller.write_atomic(folder / name, layer.read_text(encoding="utf-8"))

    def _write_run_json(self, state: str, extra: dict | None = None, folder: Path | None = None) -> None:
        doc = {
            "command": self.command,
            "spec": self.spec.name,
            "spec_sha256": self.spec.sha256,
            **({"motor_layer_sha256": hashlib.sha256(self.spec.motor_layer.read_bytes()).hexdigest()}
               if self.spec.motor_layer is not None else {}),
            "seed": self.seed,
            "threads": self.threads,
            "overrides": self.overrides,
            **({"set": [f"{k}={v}" for k, v in self.sets]} if self.sets else {}),
            **({"walker_starts": {n: {"path": self.spec.module(n).stepper["start"], "gait": g}
                                  for n, g in self.starts.items()}} if self.starts else {}),
            "versions": controller.current_versions(),
            "state": state,
        }
        if self.resumed_by:
            doc["resumed_by"] = self.resumed_by
        if extra:
            doc.update(extra)
        _write_json((folder or self.out) / "run.json", doc)

    # --- the loop -----------------------------------------------------------------------
    def run(self, resume: bool = False, force: bool = False) -> controller.Controller:
        state = self._prepare(resume, force)
        if state is None:
            random.seed(self.seed)
            state = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "spec_sha256": self.spec.sha256,
                     "seed": self.seed, "overrides": self.overrides, "completed": {}, "current": None,
                     "metrics_lines": 0, "rng": None, **({"starts": dict(self.starts)} if self.starts else {})}
        else:
            random.setstate(state["rng"])
            self._truncate_metrics(state["metrics_lines"])
        self.state = state
        modules = self.modules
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
        _write_pickle(self.out / "checkpoint.pkl", self.state)

    def _train_module(self, module: specmod.ModuleSpec) -> None:
        if module.optimizer == "stepper":
            return self._train_stepper(module)
        if module.optimizer in SNAPSHOT_KEY:
            return self._train_walker(module)
        pop_size, max_gens = self._budget(module)
        if module.optimizer == "cma":  # its own population option; --population still overrides
            pop_size = self.overrides["population"] or module.cma["population"]
        st = self.state
        cur = st["current"]
        gc = neat_config.make_config({"DefaultGenome": {"num_inputs": self.spec.ninput}}).genome_config
        links, allowed = self.links[module.name]
        start = None  # the module's analytic start genome (spec key start), if any
        if module.start != "random":
            _, input_keys = module_config(module, 2)
            mj_model = model.load(self.spec.model, passive_springs=self.spec.passive_springs)
            dofs = model.describe(mj_model).dofs
            reach_angles = None
            if module.start == "reach_pose":
                moved = sorted({o for i, o in links if i == input_keys["reach"]})
                kp = [module.task.kp_of(d.name) for d in dofs]
                reach_angles = seeds.reach_pose_angles(mj_model, dofs, moved, module.task.reach_offset, kp)
            if module.start == "step_prior":  # ontogeny.train.step_prior's module, hidden nodes and all
                outputs = [{"name": d.name, "lo": d.lo, "rest": float(r), "hi": d.hi} for d, r in zip(dofs, self.sim.rest)]
                start = step_prior.start(links, input_keys, NODE_ID_STRIDE * (module.index + 1),
                                               controller.default_inputs(self.spec.ninput), outputs,
                                               step_prior.omega(self.spec.model, self.sim.standing_com_height))
            else:
                start = seeds.start_weights(module.start, links, input_keys, [d.lo for d in dofs],
                                            list(self.sim.rest), [d.hi for d in dofs], reach_angles)
        frozen = [(m.index, st["completed"][m.name]["genome"]) for m in self.spec.closure(module.name) if m.name != module.name]
        task_struct = self.task_structs[module.name]

        if cur is None:  # a fresh module
            search = optimizers.make(module, pop_size, links, allowed, start)
            cur = {"module": module.name, "generation": 0, "best": None, "wall_s": 0.0, "evaluations": 0}
            st["current"] = cur
        else:
            if cur["module"] != module.name:
                raise TrainError(f"{self.out}/checkpoint.pkl: checkpoint is inside module {cur['module']!r}, expected {module.name!r}")
            search = optimizers.make(module, pop_size, links, allowed, start, snapshot=cur)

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
            res = perturb.evaluate(self.sim, task_struct, nets, None, module.perturb, module.episodes, self.seed,
                                   module.index, gen, threads=self.threads)
            cur["evaluations"] += len(ids) * module.episodes
            eval_s = time.perf_counter() - t0
            k = max(range(len(ids)), key=lambda i: (res.fitness[i], -ids[i]))
            best_now = members[k][1]
            best_now.fitness = float(res.fitness[k])
            best_fraction = float(res.fraction[k])
            # a best from a generation whose pushes were still ramping up is replaced (perturb.settled)
            if cur["best"] is None or res.fitness[k] > cur["best"]["fitness"] or \
                    not perturb.settled(module.perturb, cur["best"]["generation"]):
                cur["best"] = {"genome": best_now, "fitness": float(res.fitness[k]), "fraction": best_fraction,
                               "generation": gen, "reason": res.reason_names()[k], "frames": int(res.frames[k])}
            validation = None
            if module.validation_episodes and best_fraction >= module.threshold and perturb.settled(module.perturb, gen):
                # the threshold on draws no generation trains on: this generation's best, run on them
                v = perturb.evaluate(self.sim, task_struct, [nets[k]], None, module.perturb, module.validation_episodes,
                                     self.seed, module.index, None, threads=self.threads)
                cur["evaluations"] += module.validation_episodes
                validation = float(v.fraction[0])
                if validation >= module.threshold:  # the module ends with the genome that passed
                    cur["best"] = {"genome": best_now, "fitness": float(res.fitness[k]), "fraction": best_fraction,
                                   "generation": gen, "reason": res.reason_names()[k], "frames": int(res.frames[k]),
                                   "validation_fraction": validation}
            passed = cur["best"]["fraction"] >= module.threshold and perturb.settled(module.perturb, gen)
            if module.validation_episodes:
                passed = cur["best"].get("validation_fraction", -1.0) >= module.threshold
            done = passed or gen + 1 >= max_gens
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
                **({"validation_fraction": validation} if module.validation_episodes else {}),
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
            cur.update(search.snapshot())
            if done:
                best = cur["best"]
                st["completed"][module.name] = {
                    "genome": best["genome"], "generations": gen + 1, "wall_s": cur["wall_s"],
                    "fitness": best["fitness"], "fraction": best["fraction"], "threshold": module.threshold,
                    "reached": passed, "evaluations": cur["evaluations"],
                    "best_generation": best["generation"], "population": len(ids),
                    **({"validation_fraction": best.get("validation_fraction")} if module.validation_episodes else {}),
                }
                st["current"] = None
            self._checkpoint()
            if self.on_generation is not None:
                self.on_generation(line)
        if bar:
            bar.close()

    def _train_stepper(self, module: specmod.ModuleSpec) -> None:
        """A stepper module: CMA-ES on the stepper's parameters (ontogeny.train.step_search's
        StepSearch) with the merged network of the modules it builds on, in runtime_c's episode.
        Every candidate of a generation meets that generation's pushes (perturb.draw, the module's
        `episodes`); the distribution's mean is run on the held-out validation pushes
        (perturb.draw_validation) every stepper.validate_every generations and at the end, and the
        best of those is the module's result. It ends when that best stands `threshold` of the
        validation pushes or at max_generations. A checkpoint after every generation holds the
        search's plain-data snapshot, so a killed run resumes to the same controller."""
        from concurrent.futures import ThreadPoolExecutor

        import numpy as np

        from ontogeny.train import step_search

        st, opts = self.state, module.stepper
        popsize, max_gens, threads, rig, cur, bar = self._search_start(module, "step_search")
        duration = module.task.duration_s
        validation = perturb.draw_validation(module.perturb, module.validation_episodes, self.seed, module.index,
                                             rig.sim.body_id)
        search = step_search.StepSearch(rig, cur["cma_seed"], popsize, opts["sigma0"], snapshot=cur["step_search"])
        start_t = time.perf_counter() - cur["wall_s"]
        n_val = module.validation_episodes
        with ThreadPoolExecutor(threads) as pool:
            if search.best is None:  # the prior first: the result never stands fewer than it
                search.validate(np.zeros(len(step_search.SEARCHED)), validation, 0, pool, duration_s=duration)
                cur["evaluations"] += n_val
            done = False
            while not done:
                gen = cur["generation"]
                t0 = time.perf_counter()
                ds = perturb.draw(module.perturb, module.episodes, self.seed, module.index, gen, rig.sim.body_id)
                fs = search.generation(ds, pool, duration_s=duration)
                cur["evaluations"] += len(fs) * module.episodes
                validated = None
                last = gen + 1 >= max_gens
                if (gen + 1) % opts["validate_every"] == 0 or last:
                    validated = search.validate(search.mean(), validation, gen + 1, pool, duration_s=duration) / n_val
                    cur["evaluations"] += n_val
                best_fraction = search.best["validation_stood"] / n_val
                passed = best_fraction >= module.threshold
                done = passed or last
                eval_s = time.perf_counter() - t0
                line = {"module": module.name, "generation": gen, "best_fitness": -float(min(fs)),
                        "best_fraction": best_fraction, "mean_fitness": -float(np.mean(fs)),
                        "median_fitness": -float(np.median(fs)), "species": 1, "compat_threshold": None,
                        "best_nodes": 0, "best_links": 0, "eval_s": eval_s, "reproduce_s": 0.0,
                        "module_wall_s": time.perf_counter() - start_t, "evaluations": cur["evaluations"],
                        "time": time.time(), "optimizer": "stepper", "sigma": float(search.es.sigma),
                        "validation_fraction": validated}
                record = {"validation_stood": round(validated * n_val)} if validated is not None else {}
                done_row = None if not done else lambda wall_s, b=search.best: {
                    "params": dict(zip(stepper.PARAM_NAMES, search.params(b["x"]))),
                    "validation_stood": b["validation_stood"], "generations": gen + 1,
                    "wall_s": wall_s, "fitness": best_fraction, "fraction": best_fraction,
                    "threshold": module.threshold, "reached": passed, "evaluations": cur["evaluations"],
                    "best_generation": b["generation"], "population": popsize,
                    "validation_fraction": best_fraction,
                }
                self._search_generation_done(module, search, "step_search", gen, fs, line, record, bar,
                                             f"validation {search.best['validation_stood']}/{n_val} stood "
                                             f"(target {module.threshold:.2f}), sigma {search.es.sigma:.3g}",
                                             start_t, done_row)
        if bar:
            bar.close()

    def _search_generation_done(self, module, search, snapshot_key: str, gen: int, fs, line: dict, record: dict,
                                bar, postfix: str, start_t: float, done_row) -> None:
        """A stepper's or a walker's generation, after it ran: its history row (record: the
        validation figure, if any), the metrics line, the bar, the search's state in the
        checkpoint and, when done_row (wall_s -> the module's result) is given, the module
        completed; then the checkpoint is written."""
        import numpy as np

        st, cur = self.state, self.state["current"]
        search.history.append({"generation": gen + 1, "best_f": float(min(fs)), "median_f": float(np.median(fs)),
                               "evaluations": cur["evaluations"], **record})
        with open(self.out / "metrics.jsonl", "a") as f:
            f.write(json.dumps(line) + "\n")
        st["metrics_lines"] += 1
        if bar:
            bar.set_postfix_str(postfix)
            bar.update(1)
        cur["generation"] = gen + 1
        cur["wall_s"] = time.perf_counter() - start_t
        cur[snapshot_key] = search.snapshot()
        if done_row is not None:
            st["completed"][module.name] = done_row(cur["wall_s"])
            st["current"] = None
        self._checkpoint()
        if self.on_generation is not None:
            self.on_generation(line)

    def _search_start(self, module: specmod.ModuleSpec, snapshot_key: str) -> tuple:
        """What a stepper's and a walker's search start from: the budget, a rig on the controller
        of the modules below (the module's own fall of the body), the checkpoint's current state
        (a new one: generation 0, its CMA-ES seed from the run's seed and the module's index,
        snapshot_key's search state None) and the progress bar (or None)."""
        popsize = self.overrides["population"] or module.stepper["popsize"]
        max_gens = self.overrides["max_generations"] or module.max_generations
        from ontogeny.train import step_search

        base = self._controller([m for m in self.spec.closure(module.name) if m.name != module.name])
        threads = self.threads or os.cpu_count() or 1
        rig = step_search.StepRig(self.out / "controller.json", threads=threads, ctl=base)
        rig.fall.com_drop = module.task.com_drop
        cur = self.state["current"]
        if cur is None:
            cur = {"module": module.name, "generation": 0, "wall_s": 0.0, "evaluations": 0,
                   "cma_seed": _module_seed(self.seed, module.index, perturb.VALIDATION_TAG) % (2**31 - 2) + 1,
                   snapshot_key: None}
            self.state["current"] = cur
        elif cur["module"] != module.name:
            raise TrainError(f"{self.out}/checkpoint.pkl: checkpoint is inside module {cur['module']!r}, expected {module.name!r}")
        bar = None
        if self.progress:
            from tqdm import tqdm

            bar = tqdm(total=max_gens, initial=cur["generation"], desc=f"{module.name:>10}", unit="gen",
                       file=sys.stderr, dynamic_ncols=True, leave=True)
        return popsize, max_gens, threads, rig, cur, bar

    def _train_walker(self, module: specmod.ModuleSpec) -> None:
        """A walker module: CMA-ES on the stepper's walk_ parameters (ontogeny.train.walk_search's
        WalkSearch) on the controller of the modules below (the stepper module's section
        included, kept as it is); or a stopper module, the same on the stop_ parameters
        (ontogeny.train.stop_search's StopSearch, its episodes stops). Every candidate of a
        generation meets that generation's `episodes` command schedules (stops); the distribution's mean is run on `validation_episodes`
        held-out schedules every stepper.validate_every generations and at the end, and the best
        (the lowest mean objective) is the module's result. It ends when that best is at most
        `threshold` or at max_generations. A checkpoint after every generation holds the
        search's snapshot, so a killed run resumes to the same controller."""
        from concurrent.futures import ThreadPoolExecutor

        import numpy as np

        from ontogeny.train import stop_search, walk_search

        st, opts = self.state, module.stepper
        key = SNAPSHOT_KEY[module.optimizer]
        popsize, max_gens, threads, rig, cur, bar = self._search_start(module, key)
        seed_of = lambda *tag: _module_seed(self.seed, module.index, *tag)  # noqa: E731
        if module.optimizer == "walker":
            kind, draws = walk_search, walk_search.commands
            search = walk_search.WalkSearch(rig, cur["cma_seed"], popsize, opts["sigma0"], snapshot=cur[key],
                                            start=self.starts.get(module.name))
        else:
            kind, draws = stop_search, stop_search.stops
            search = stop_search.StopSearch(rig, cur["cma_seed"], popsize, opts["sigma0"], snapshot=cur[key])
        validation = draws(module.validation_episodes, seed_of(perturb.VALIDATION_TAG, 1))
        start_t = time.perf_counter() - cur["wall_s"]
        n_val = module.validation_episodes
        with ThreadPoolExecutor(threads) as pool:
            if search.best is None:  # the prior first: the result is never worse than it
                search.validate(np.zeros(len(kind.SEARCHED)), validation, 0, pool)
                cur["evaluations"] += n_val
            done = False
            while not done:
                gen = cur["generation"]
                t0 = time.perf_counter()
                schedules = draws(module.episodes, seed_of(gen))
                fs = search.generation(schedules, pool)
                cur["evaluations"] += len(fs) * module.episodes
                validated = None
                last = gen + 1 >= max_gens
                if (gen + 1) % opts["validate_every"] == 0 or last:
                    validated = search.validate(search.mean(), validation, gen + 1, pool)
                    cur["evaluations"] += n_val
                best = search.best["validation_objective"]
                passed = best <= module.threshold
                done = passed or last
                line = {"module": module.name, "generation": gen, "best_fitness": -float(min(fs)),
                        "best_fraction": best, "mean_fitness": -float(np.mean(fs)),  # a walker's: its objective
                        "median_fitness": -float(np.median(fs)), "species": 1, "compat_threshold": None,
                        "best_nodes": 0, "best_links": 0, "eval_s": time.perf_counter() - t0, "reproduce_s": 0.0,
                        "module_wall_s": time.perf_counter() - start_t, "evaluations": cur["evaluations"],
                        "time": time.time(), "optimizer": module.optimizer, "sigma": float(search.es.sigma),
                        "validation_objective": validated}
                record = {"validation_objective": validated} if validated is not None else {}
                done_row = None if not done else lambda wall_s, b=search.best: {
                    "params": dict(zip(stepper.PARAM_NAMES, search.params(b["x"]))),
                    "validation_objective": b["validation_objective"], "generations": gen + 1,
                    "wall_s": wall_s, "fitness": b["validation_objective"],
                    "fraction": b["validation_objective"], "threshold": module.threshold, "reached": passed,
                    "evaluations": cur["evaluations"], "best_generation": b["generation"], "population": popsize,
                }
                self._search_generation_done(module, search, key, gen, fs, line, record, bar,
                                             f"validation objective {best:.3f} (target {module.threshold:.2f}), "
                                             f"sigma {search.es.sigma:.3g}", start_t, done_row)
        if bar:
            bar.close()

    def _controller(self, trained) -> controller.Controller:
        """The controller of these network modules (trained, in training order): their merged
        network and the character's joints; a stepper module among them gives its step section."""
        st = self.state
        nets = [m for m in trained if m.optimizer not in specmod.SEARCH_OPTIMIZERS]
        gc = neat_config.make_config({"DefaultGenome": {"num_inputs": self.spec.ninput}}).genome_config
        net = network.merge([(m.index, st["completed"][m.name]["genome"]) for m in nets], gc.input_keys, gc.output_keys)
        dofs = model.describe(model.load(self.spec.model, passive_springs=self.spec.passive_springs)).dofs
        first = nets[0].task
        ctl = controller.build(
            net, [self._result(m) for m in nets], [d.name for d in dofs], [d.lo for d in dofs], self.sim.rest,
            [d.hi for d in dofs], [first.kp_of(d.name) for d in dofs], physics_hz=first.physics_hz,
            control_hz=first.control_hz, model_file=self.spec.model,
            spec={"name": self.spec.name, "sha256": self.spec.sha256, "text": self.spec.text},
        )
        for m in trained:  # a walker's parameters (the stepper's, its walk_ ones searched) come after the stepper's,
            # a stopper's (the walker's, its stop_ ones searched) after the walker's
            if m.optimizer in specmod.SEARCH_OPTIMIZERS:
                c = st["completed"][m.name]
                judged = (f"validation {c['validation_stood']}/{m.validation_episodes} stood" if m.optimizer == "stepper"
                          else f"validation objective {c['validation_objective']:.4f}")
                source = (f"module {m.name!r} of spec {self.spec.name!r} (CMA-ES under random "
                          f"{ {'stepper': 'pushes', 'walker': 'commands'}.get(m.optimizer, 'stops after walks')}, generation "
                          f"{c['best_generation']}, {judged})" + (f", trained by: {self.command}" if self.command else ""))
                ctl = stepper.with_step(ctl, stepper.section([c["params"].get(n, stepper.DEFAULTS[n])
                                                              for n in stepper.PARAM_NAMES],
                                                             source=source))
        return ctl

    def _result(self, m) -> dict:
        """A trained module's entry in controller.json's and run.json's modules."""
        c = self.state["completed"][m.name]
        hidden, links = genome_size(c["genome"]) if m.optimizer not in specmod.SEARCH_OPTIMIZERS else (0, 0)
        return {"name": m.name, "index": m.index, "depends_on": m.builds_on,
                "generations": c["generations"], "wall_s": round(c["wall_s"], 3),
                "fitness": c["fitness"], "fraction": c["fraction"], "threshold": c["threshold"],
                "reached": c["reached"], "evaluations": c["evaluations"], "population": c["population"],
                "optimizer": m.optimizer,
                "hidden": hidden, "links": links,
                **({"validation_fraction": c["validation_fraction"]}
                   if c.get("validation_fraction") is not None else {}),
                **({"validation_stood": c["validation_stood"], "validation_n": m.validation_episodes}
                   if m.optimizer == "stepper" else {}),
                **({"validation_objective": c["validation_objective"], "validation_n": m.validation_episodes}
                   if m.optimizer in SNAPSHOT_KEY else {})}

    def results(self) -> list:
        """Every trained module's entry (run.json's modules), in training order."""
        return [self._result(m) for m in self.modules if m.name in self.state["completed"]]

    def _finish(self, trained) -> controller.Controller:
        ctl = self._controller(trained)
        controller.save(ctl, self.out / "controller.json")
        results = [self._result(m) for m in trained]
        total = sum(r["wall_s"] for r in results)
        self._write_run_json("done", {"modules": results, "total_wall_s": round(total, 3),
                                      "total_generations": sum(r["generations"] for r in results),
                                      "ontogeny": __version__})
        return ctl
