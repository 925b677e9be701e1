"""Property-based fuzzing of hierarchy specs (Hypothesis, pinned in the dev extra).

Each example takes a shipped spec (standing.toml, reaching.toml, recovery.toml, whose pushes,
randomize and episodes keys and recovery inputs get mutated too, or stepping.toml and walking.toml,
whose stepper and walker modules' keys and `stepper` tables do) as parsed by tomllib, applies
one to three mutations (a value replaced by a hostile one, a key added or removed, a number
nudged, a module copied), writes it back as TOML (tests/toml_writer.py) and loads it. Exactly
one of two things must happen:

- refused: spec.SpecError (never another exception) whose message is one line, starts with
  the file's path and names a key path (key '...');
- accepted, and then really usable: the trainer's validation (the C runtime's character and
  task check, every module's NEAT config and initial links) passes, one short batch of
  episodes per module through the C runtime gives finite fitness within the maximum, and for
  a sample of the examples a real `Trainer` run (population 2, 2 generations: evaluation and
  reproduction) writes a controller.json that controller.load reads back, the harness can
  make its tasks from and the generator turns into C with one macro per module.

Deterministic (derandomize=True, no example database): the same examples on every run.
"""

from __future__ import annotations

import copy
import math
import re
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from toml_writer import dumps
from ontogeny.core import controller, network
from ontogeny.harness import driver as harness
from ontogeny.train import perturb, spec, trainer as train
from ontogeny.generator import codegen
from ontogeny.train.neat_thesis import PARAM_RANGES, THESIS_PARAMS
from ontogeny.core.paths import SPECS_DIR
from ontogeny.core.runtime import FAIL_BITS, OBJECTIVES

EXAMPLES = 500
SHIPPED = {n: tomllib.loads((SPECS_DIR / f"{n}.toml").read_text()) for n in ("standing", "reaching", "recovery", "stepping",
                                                                                   "walking")}
DOFS = ["hip_r_flexion", "elbow_r_flexion", "lumbar_rotation", "mtp_l_flexion"]
JOINTS = ["hip_r", "elbow_r", "lumbar", "wrist_l", "shoulder_r"]
NAMES = ["posing", "standing", "reaching", "tail", "all", "POSING", "tail_wag", "bias", "reach", "com_height",
         "pose", "com_low", "arm", "hip", "thorax", "tilt_forward", "sole_l_height", *DOFS, *JOINTS]
KEYS = [*spec.MODULE_KEYS, *OBJECTIVES, *THESIS_PARAMS, *FAIL_BITS, "connect", "inputs", "outputs", "hip", "knee",
        *JOINTS, *DOFS, *perturb.PUSH_KEYS, *perturb.RANDOMIZE_KEYS, *spec.STEPPER_KEYS, "tail", "model", "description", "passive_springs",
        "colour", "a b", "x\ny"]

HOSTILE = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0, -1, 1, 2, 0.5, 1.5, 2**31, 2**31 - 1, -2**31 - 1, 2**63,
                     1e-300, 1e300, -0.0, True, False, "", "tail", "all", "balance", "none", "stepper", "walker", "cma", "p" * 300, [], {},
                     [math.nan, 0, 0], [0.3, 0.0, 0.2], ["tail"], {"tail": 1}, {"hip": math.nan}, {"rest": 1.0},
                     [0.5, 2.0], [2.0, 0.5], [0, 1e6], {"force": [10.0, 20.0]}, {"mass_scale": [0.9, 1.1]}]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10, max_value=1000),
    st.integers(min_value=-2**64, max_value=2**64),
    st.integers(min_value=0, max_value=600),
    st.text(max_size=12),
    st.lists(st.sampled_from(NAMES), max_size=4),
    st.dictionaries(st.sampled_from(KEYS), st.floats(min_value=-1, max_value=1e4), max_size=3),
).map(copy.deepcopy)  # a fresh copy each draw: one list placed twice, then mutated, once made a cycle


def leaves(node, path=()):
    """Every (path, value) in the parsed document, tables and lists included."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, path + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from leaves(v, path + (k,))


def get(doc, path):
    for k in path:
        doc = doc[k]
    return doc


@st.composite
def hostile_specs(draw):
    name = draw(st.sampled_from(sorted(SHIPPED)))
    doc = copy.deepcopy(SHIPPED[name])
    for _ in range(draw(st.integers(1, 3))):
        paths = sorted((p for p, _ in leaves(doc) if p), key=len, reverse=True)  # deep keys first: Hypothesis favours the start
        op = draw(st.sampled_from(["replace", "replace", "add", "add", "nudge", "nudge", "nudge", "bound", "bound", "delete",
                                          "copy_module"]))
        if op == "replace" and paths:
            path = draw(st.sampled_from(paths))
            get(doc, path[:-1])[path[-1]] = draw(HOSTILE)
        elif op == "add":
            tables = sorted((p for p, v in leaves(doc) if isinstance(v, dict)), key=len, reverse=True)
            path = draw(st.sampled_from(tables))
            get(doc, path)[draw(st.sampled_from(KEYS))] = draw(HOSTILE)
        elif op == "nudge":
            numbers = sorted((p for p, v in leaves(doc) if p and isinstance(v, (int, float)) and not isinstance(v, bool)),
                             key=len, reverse=True)
            if numbers:
                path = draw(st.sampled_from(numbers))
                factor = draw(st.sampled_from([0, -1, 0.5, 0.9, 1.1, 2, 10, 1e6, 1e-6]))
                old = get(doc, path)
                new = old * factor if isinstance(old, float) or draw(st.booleans()) else int(old * factor)
                get(doc, path[:-1])[path[-1]] = new
        elif op == "bound":  # a number at the edge of its range: accepted, so it must work
            tables = [doc.setdefault("defaults", {})] + [m for m in doc.get("module", []) if isinstance(m, dict)]
            table = draw(st.sampled_from(tables)) if all(isinstance(t, dict) for t in tables) else {}
            ranges = {**{k: (lo, hi) for k, (lo, hi, _) in spec.NUMBERS.items()}, **spec.INTEGERS}
            if draw(st.booleans()):
                key = draw(st.sampled_from(sorted(PARAM_RANGES)))
                if PARAM_RANGES[key] is not None and isinstance(table.get("neat", {}), dict):
                    table.setdefault("neat", {})[key] = draw(st.sampled_from(PARAM_RANGES[key]))
            else:
                key = draw(st.sampled_from(sorted(ranges)))
                lo, hi = ranges[key]
                lo_open = key in spec.NUMBERS and spec.NUMBERS[key][2]
                table[key] = draw(st.sampled_from([hi, lo + (1e-3 if lo_open else 0)]))
        elif op == "delete" and paths:
            path = draw(st.sampled_from(paths))
            parent = get(doc, path[:-1])
            del parent[path[-1]]
        elif op == "copy_module" and isinstance(doc.get("module"), list) and doc["module"]:
            m = copy.deepcopy(draw(st.sampled_from(doc["module"])))
            if isinstance(m, dict) and draw(st.booleans()):
                m["name"] = draw(st.sampled_from(["walking", "Standing", "posing", "w" * 70, "x y"]))
            doc["module"].append(m)
    return name, doc, draw(st.integers(0, 3)) == 0


def refused(err: Exception, path: Path) -> None:
    msg = str(err)
    assert "\n" not in msg, f"refusal is not one line: {msg!r}"
    assert msg.startswith(f"{path}: "), f"refusal does not name the file: {msg!r}"
    assert re.search(r"key '.+'", msg), f"refusal does not name a key: {msg!r}"


def usable(hier: spec.HierarchySpec, path: Path, full_run: bool, tmp: Path) -> str:
    """The trainer's checks, a short C evaluation of every module, and for some a real run."""
    t = train.Trainer(path, tmp / "run", threads=1, population=2, max_generations=2, progress=False)
    t.spec = hier
    try:
        t.validate()
    except spec.SpecError as err:  # refused by the C runtime or neat-python: still before anything is written
        refused(err, path)
        return "refused after loading"
    assert not (tmp / "run").exists()
    frozen = []
    for m in hier.modules:
        if m.optimizer in spec.SEARCH_OPTIMIZERS:  # no network: its options in range, its task built for the C runtime
            assert m.builds_on and m.validation_episodes >= 1
            assert m.perturb.pushes is not None or m.optimizer == "walker"
            if m.optimizer == "walker":  # on the stepper module alone
                assert [hier.module(b).optimizer for b in m.builds_on] == ["stepper"]
            for key, (lo, hi, _d) in spec.STEPPER_KEYS.items():
                assert lo <= m.stepper[key] <= hi, (key, m.stepper)
            assert m.name in t.task_structs and m.task.fail == ("com_low",)
            continue
        config, _ = train.module_config(m, 2)
        gc = config.genome_config
        from itertools import count

        from neat.innovation import InnovationTracker

        gc.innovation_tracker = InnovationTracker()
        gc.node_indexer = count(train.NODE_ID_STRIDE * (m.index + 1))
        gc.initial_links, gc.allowed_sources = t.links[m.name]
        genomes = []
        for k in range(2):
            g = config.genome_type(k)
            g.configure_new(gc)
            g.mutate(gc)
            genomes.append(g)
        nets = [network.merge(frozen + [(m.index, g)], gc.input_keys, gc.output_keys) for g in genomes]
        ts = t.task_structs[m.name]
        short = type(ts).from_buffer_copy(ts)
        short.nstep = min(ts.nstep, 100)
        res = perturb.evaluate(t.sim, short, nets, None, m.perturb, m.episodes, 7, m.index, 0, threads=1)
        assert np.isfinite(res.fitness).all() and (res.fitness >= 0).all(), res.fitness
        assert (res.fraction <= 1 + 1e-12).all(), res.fraction
        frozen.append((m.index, genomes[0]))
    steps = sum(m.task.nstep for m in hier.modules)
    # a stepper module's search runs its validation pushes at least twice (tens of seconds even at
    # population 2): tests/test_stepper_module.py trains one end to end instead
    if not full_run or steps > 30_000 or any(m.optimizer in spec.SEARCH_OPTIMIZERS for m in hier.modules):
        return "accepted"
    ctl = train.Trainer(path, tmp / "run", seed=7, threads=1, population=2, max_generations=2, progress=False).run()
    again = controller.load(tmp / "run" / "controller.json")
    assert again.hash == ctl.hash and again.module_names == [m.name for m in hier.modules]
    tasks = harness.tasks(again, tmp / "run" / "controller.json")
    assert "harness_task" in harness.config_source(again, tasks)
    header = codegen.render(again, prefix="ctl", real="double", source_name="controller.json")["ctl.h"]
    assert all(f"CTL_MODULE_{m.name.upper()} " in header for m in hier.modules)
    return "accepted and trained"


_STATS = {"n": 0, "t0": None}


@settings(max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(hostile_specs())
def test_mutated_shipped_specs_are_refused_or_usable(case):
    if _STATS["t0"] is None:
        _STATS["t0"] = time.process_time()  # CPU time: on a shared machine the wall clock measures the others
    _STATS["n"] += 1
    name, doc, full_run = case
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = tmp / f"{name}-mutated.toml"
        path.write_text(dumps(doc))
        try:
            hier = spec.load(path)
        except spec.SpecError as err:
            refused(err, path)
            event("refused")
            return
        event(usable(hier, path, full_run, tmp))


def test_the_fuzzing_ran_its_examples():
    """Runs after the property (file order): every example ran, within the test budget."""
    if _STATS["t0"] is None:
        pytest.skip("the property test did not run in this session")
    assert _STATS["n"] >= EXAMPLES
    assert time.process_time() - _STATS["t0"] < 240
