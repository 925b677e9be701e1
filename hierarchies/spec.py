"""Hierarchy specs: TOML files that say which modules to evolve, on what, and how.

A spec has a name, optional [defaults] that every module inherits, and one [[module]]
table per control module. A module names the modules it builds on (a set, so branching
hierarchies such as walking beside reaching, both on standing, are expressible); modules
train in dependency order, each merged with everything it builds on, directly or not.

    name = "standing"
    description = "posing -> standing"

    [defaults]
    population = 96
    duration_s = 4.0

    [[module]]
    name = "posing"
    weights = { rest = 3.0, rest_end = 1.0 }     # Table 4.1
    threshold = 0.95                             # of the theoretical maximum fitness
    fail = ["pose"]

    [[module]]
    name = "standing"
    builds_on = ["posing"]
    ...

Every key, its type and its default is in MODULE_KEYS below; `load` refuses unknown keys,
missing fields, wrong types, unknown dependencies and cycles before anything trains, with
a message naming the file, the key and what was expected.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from . import checks, contract, task
from .neat_thesis import BASELINE_OVERRIDES, THESIS_PARAMS
from .paths import MODELS_DIR, SPECS_DIR
from .runtime import FAIL_BITS, OBJECTIVES


class SpecError(ValueError):
    """A spec that cannot be trained; the message names the file and the key."""


NUMBER = (int, float)
# key: (type or tuple of types, default; None = required, description of the expectation)
MODULE_KEYS = {
    "name": (str, None, "a module name"),
    "builds_on": (list, [], "a list of module names"),
    "threshold": (NUMBER, None, "a fraction of the maximum fitness in (0, 1]"),
    "weights": (dict, None, f"a table of error weights over {', '.join(OBJECTIVES)}"),
    "fail": (list, [], f"a list of failure rules from {', '.join(FAIL_BITS)}"),
    "topology": (dict, {"connect": "balance"}, "a table: connect = 'balance' | 'all' | 'none' | a list of input names (the first links); outputs = 'all' or a list of DoF names; inputs = 'all' or the input names links may ever start from"),
    "duration_s": (NUMBER, 4.0, "the episode length in seconds"),
    "physics_hz": (NUMBER, 500.0, "the physics rate in Hz"),
    "control_hz": (NUMBER, 100.0, "the control rate in Hz, a whole divisor of physics_hz"),
    "population": (int, 512, "the population size (Table A.3: 512)"),
    "max_generations": (int, 200, "the generation budget"),
    "pose_joints": (list, [], "a list of anatomical joints in E_restPose (empty: all)"),
    "reach": (bool, False, "true to drive the reaching state machine"),
    "reach_offset": (list, [0.35, 0.0, 0.40], "three numbers: the goal from the rest hand, heading frame, m"),
    "reach_tol": (NUMBER, 0.08, "the distance that counts as reached, m"),
    "reach_hold_s": (NUMBER, 1.0, "the minimum time in a reaching state, s"),
    "bonus": (NUMBER, 100.0, "the fitness per goal reached"),
    "scales": (dict, {}, f"a table of error units over {', '.join(OBJECTIVES)}"),
    "pose_limit": (NUMBER, 200.0 * math.pi, "the E_restPose failure limit, rad^2"),
    "com_drop": (NUMBER, 0.20, "m below standing height that counts as fallen"),
    "foot_high": (NUMBER, 0.20, "m of sole height that counts as a failure"),
    "feet_apart": (NUMBER, 0.50, "m between the soles that counts as a failure"),
    "arm_penetration": (NUMBER, 0.02, "m of upper arm inside the thorax that counts as a failure"),
    "kp": (dict, {}, "a table of proportional gains by anatomical joint or DoF name"),
    "neat": (dict, {}, f"a table of NEAT parameters over {', '.join(THESIS_PARAMS)}"),
    "baseline": (bool, False, "true for Table A.3's baseline column (fewer structural mutations)"),
    "optimizer": (str, "neat", "'neat' (the thesis's) or 'cma' (CMA-ES on the weights of the initial topology)"),
    "cma": (dict, {}, "a table of CMA-ES options: sigma0 (> 0, default 0.05), population (>= 2, default 4 + 3 ln n)"),
    "start": (str, "random", "'random' (NEAT's small random weights) or 'rest_pose' (bias weights that put every target at its rest angle)"),
}
OPTIMIZERS = ("neat", "cma")
STARTS = ("random", "rest_pose")
CMA_KEYS = {"sigma0": "a finite number > 0", "population": "an integer >= 2"}
DEFAULTABLE = set(MODULE_KEYS) - {"name", "builds_on"}
TOP_KEYS = {"name", "description", "model", "passive_springs", "defaults", "module"}


@dataclass
class ModuleSpec:
    name: str
    index: int
    builds_on: list
    threshold: float
    task: task.Task
    population: int
    max_generations: int
    initial_inputs: list  # input names connected at the start
    initial_outputs: list  # DoF names connected at the start (empty list of names: all)
    allowed_inputs: list  # input names that links may start from, ever (mutation included)
    neat: dict  # ThesisParams values
    raw: dict = field(default_factory=dict)
    optimizer: str = "neat"  # OPTIMIZERS
    cma: dict = field(default_factory=dict)  # sigma0, population (None: CMA-ES's default)
    start: str = "random"  # STARTS: the module's initial genome


@dataclass
class HierarchySpec:
    name: str
    description: str
    path: Path
    text: str
    model: Path
    passive_springs: bool
    modules: list  # ModuleSpec, in training (dependency) order

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    def module(self, name: str) -> ModuleSpec:
        for m in self.modules:
            if m.name == name:
                return m
        raise KeyError(name)

    def closure(self, name: str) -> list:
        """The module and every module it builds on, directly or not, in training order."""
        want, stack = set(), [name]
        while stack:
            n = stack.pop()
            if n not in want:
                want.add(n)
                stack.extend(self.module(n).builds_on)
        return [m for m in self.modules if m.name in want]


def _type_name(t) -> str:
    if t is NUMBER:
        return "a number"
    return {str: "a string", list: "a list", dict: "a table", bool: "true or false", int: "an integer"}[t]


def _check_type(value, t, where, path):
    ok = isinstance(value, t) and not (t in (int, NUMBER) and isinstance(value, bool))
    if not ok:
        raise SpecError(f"{path}: key '{where}' should be {_type_name(t)}, got {type(value).__name__} {value!r}")


def _module(raw: dict, defaults: dict, where: str, path: Path, index: int) -> ModuleSpec:
    merged = {}
    for key, (t, default, what) in MODULE_KEYS.items():
        if key in raw:
            value, at = raw[key], f"{where}.{key}"
        elif key in defaults:
            value, at = defaults[key], f"defaults.{key}"
        elif default is None:
            raise SpecError(f"{path}: key '{where}.{key}' is missing; expected {what}")
        else:
            value, at = default, None
        if at:
            _check_type(value, t, at, path)
        merged[key] = (value, at or f"{where}.{key}")
    for key in raw:
        if key not in MODULE_KEYS:
            raise SpecError(f"{path}: unknown key '{where}.{key}'; expected one of {', '.join(MODULE_KEYS)}")

    def v(key):
        return merged[key][0]

    def bad(key, what):
        raise SpecError(f"{path}: key '{merged[key][1]}' {what}")

    name = v("name")
    if not name.isidentifier():
        bad("name", f"should be an identifier (letters, digits, _), got {name!r}")
    for dep in v("builds_on"):
        if not isinstance(dep, str):
            bad("builds_on", "should list module names (strings)")
    if not 0.0 < v("threshold") <= 1.0:
        bad("threshold", f"should be in (0, 1], got {v('threshold')}")
    for key in ("weights", "scales"):
        for obj, w in v(key).items():
            if obj not in OBJECTIVES:
                raise SpecError(f"{path}: unknown key '{merged[key][1]}.{obj}'; expected one of {', '.join(OBJECTIVES)}")
            if isinstance(w, bool) or not isinstance(w, NUMBER) or not math.isfinite(w) or w < 0 or (key == "scales" and w == 0):
                raise SpecError(f"{path}: key '{merged[key][1]}.{obj}' should be a {'positive' if key == 'scales' else 'non-negative'} number, got {w!r}")
    if not any(w > 0 for w in v("weights").values()):
        bad("weights", "needs at least one positive weight")
    for rule in v("fail"):
        if rule not in FAIL_BITS:
            bad("fail", f"names unknown rule {rule!r}; expected some of {', '.join(FAIL_BITS)}")
    for key in ("duration_s", "physics_hz", "control_hz", "reach_tol", "reach_hold_s", "com_drop", "foot_high", "feet_apart", "arm_penetration", "pose_limit"):
        if not v(key) > 0:
            bad(key, f"should be > 0, got {v(key)}")
    ratio = v("physics_hz") / v("control_hz")
    if abs(ratio - round(ratio)) > 1e-9:
        bad("control_hz", f"should divide physics_hz {v('physics_hz')}, got {v('control_hz')}")
    if v("population") < 2:
        bad("population", f"should be at least 2, got {v('population')}")
    if v("max_generations") < 1:
        bad("max_generations", f"should be at least 1, got {v('max_generations')}")
    offset = v("reach_offset")
    if len(offset) != 3 or not all(isinstance(x, NUMBER) and not isinstance(x, bool) for x in offset):
        bad("reach_offset", f"should be three numbers, got {offset!r}")
    for joint, kp in v("kp").items():
        if isinstance(kp, bool) or not isinstance(kp, NUMBER) or kp < 0:
            raise SpecError(f"{path}: key '{merged['kp'][1]}.{joint}' should be a non-negative number, got {kp!r}")
    neat_params = dict(BASELINE_OVERRIDES) if v("baseline") else {}
    for key, value in v("neat").items():
        if key not in THESIS_PARAMS:
            raise SpecError(f"{path}: unknown key '{merged['neat'][1]}.{key}'; expected one of {', '.join(THESIS_PARAMS)}")
        want = type(THESIS_PARAMS[key])
        if want is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, want) or (want is not bool and isinstance(value, bool)):
            raise SpecError(f"{path}: key '{merged['neat'][1]}.{key}' should be {_type_name(want if want is not float else NUMBER)}, got {value!r}")
        neat_params[key] = value

    if v("optimizer") not in OPTIMIZERS:
        bad("optimizer", f"should be one of {', '.join(OPTIMIZERS)}, got {v('optimizer')!r}")
    if v("start") not in STARTS:
        bad("start", f"should be one of {', '.join(STARTS)}, got {v('start')!r}")
    cma_opts = {"sigma0": 0.05, "population": None}
    for key, value in v("cma").items():
        at = f"{merged['cma'][1]}.{key}"
        if key not in CMA_KEYS:
            raise SpecError(f"{path}: unknown key '{at}'; expected one of {', '.join(CMA_KEYS)}")
        if key == "sigma0":
            cma_opts[key] = checks.number(value, SpecError, path, at, lo=0.0, lo_open=True, hi=1e3)
        else:
            cma_opts[key] = checks.integer(value, SpecError, path, at, lo=2, hi=100_000)
    if "cma" in raw and v("optimizer") != "cma":
        bad("cma", "is set but the module's optimizer is not 'cma'")

    topo = v("topology")
    for key in topo:
        if key not in ("connect", "outputs", "inputs"):
            raise SpecError(f"{path}: unknown key '{merged['topology'][1]}.{key}'; expected connect, outputs or inputs")
    connect = topo.get("connect", "balance")
    if connect == "balance":
        inputs = list(contract.BALANCE_INPUTS)
    elif connect == "all":
        inputs = list(contract.INPUT_NAMES)
    elif connect == "none":
        inputs = []
    elif isinstance(connect, list) and all(c in contract.INPUT_NAMES for c in connect):
        inputs = list(connect)
    else:
        raise SpecError(f"{path}: key '{merged['topology'][1]}.connect' should be 'balance', 'all', 'none' or a list of {', '.join(contract.INPUT_NAMES)}; got {connect!r}")
    allowed = topo.get("inputs", "all")
    if allowed == "all":
        allowed = list(contract.INPUT_NAMES)
    elif not (isinstance(allowed, list) and all(a in contract.INPUT_NAMES for a in allowed)):
        raise SpecError(f"{path}: key '{merged['topology'][1]}.inputs' should be 'all' or a list of {', '.join(contract.INPUT_NAMES)}; got {allowed!r}")
    missing = [i for i in inputs if i not in allowed]
    if missing:
        raise SpecError(f"{path}: key '{merged['topology'][1]}.connect' links from {missing[0]!r}, which 'inputs' does not allow")
    if v("start") == "rest_pose":
        if "bias" not in inputs:
            bad("start", "'rest_pose' sets bias links, but the module's topology.connect has no 'bias'")
        if v("builds_on"):
            bad("start", "'rest_pose' is for a module that builds on nothing (the modules below already pose)")
    if v("optimizer") == "cma" and not inputs:
        bad("optimizer", "'cma' evolves the initial topology's weights, but topology.connect is 'none'")
    outputs = topo.get("outputs", "all")
    if outputs != "all" and not (isinstance(outputs, list) and all(isinstance(o, str) for o in outputs)):
        raise SpecError(f"{path}: key '{merged['topology'][1]}.outputs' should be 'all' or a list of DoF names")

    t = task.Task(
        duration_s=float(v("duration_s")), physics_hz=float(v("physics_hz")), control_hz=float(v("control_hz")),
        weights={k: float(x) for k, x in v("weights").items()},
        scales={**task.DEFAULT_SCALES, **{k: float(x) for k, x in v("scales").items()}},
        fail=tuple(v("fail")), pose_limit=float(v("pose_limit")), com_drop=float(v("com_drop")),
        foot_high=float(v("foot_high")), feet_apart=float(v("feet_apart")), arm_penetration=float(v("arm_penetration")),
        pose_joints=tuple(v("pose_joints")), reach=v("reach"), reach_offset=tuple(float(x) for x in offset),
        reach_tol=float(v("reach_tol")), reach_hold_s=float(v("reach_hold_s")), bonus=float(v("bonus")),
        kp={k: float(x) for k, x in v("kp").items()},
    )
    return ModuleSpec(name=name, index=index, builds_on=list(v("builds_on")), threshold=float(v("threshold")),
                      task=t, population=v("population"), max_generations=v("max_generations"),
                      initial_inputs=inputs, initial_outputs=[] if outputs == "all" else list(outputs),
                      allowed_inputs=list(allowed),
                      neat=neat_params, raw=raw, optimizer=v("optimizer"), cma=cma_opts, start=v("start"))


def find(name_or_path: str | Path) -> Path:
    """A spec by path, or by name from hierarchies/specs/ ('reaching' -> specs/reaching.toml)."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    candidate = SPECS_DIR / f"{name_or_path}.toml"
    if candidate.is_file():
        return candidate
    known = ", ".join(sorted(q.stem for q in SPECS_DIR.glob("*.toml")))
    raise SpecError(f"{name_or_path}: no such spec file, and no shipped spec of that name (shipped: {known})")


def load(name_or_path: str | Path) -> HierarchySpec:
    path = find(name_or_path)
    text = path.read_text()
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML: {exc}") from None
    return from_dict(doc, path, text)


def from_dict(doc: dict, path: Path, text: str = "") -> HierarchySpec:
    for key in doc:
        if key not in TOP_KEYS:
            raise SpecError(f"{path}: unknown key '{key}'; expected one of {', '.join(sorted(TOP_KEYS))}")
    if "name" not in doc:
        raise SpecError(f"{path}: key 'name' is missing; expected the hierarchy's name")
    _check_type(doc["name"], str, "name", path)
    _check_type(doc.get("description", ""), str, "description", path)
    _check_type(doc.get("passive_springs", False), bool, "passive_springs", path)
    defaults = doc.get("defaults", {})
    _check_type(defaults, dict, "defaults", path)
    for key in defaults:
        if key not in DEFAULTABLE:
            raise SpecError(f"{path}: unknown key 'defaults.{key}'; expected one of {', '.join(sorted(DEFAULTABLE))}")
    raw_modules = doc.get("module")
    if not raw_modules:
        raise SpecError(f"{path}: key 'module' is missing; expected at least one [[module]] table")
    _check_type(raw_modules, list, "module", path)
    modules = []
    for i, raw in enumerate(raw_modules):
        _check_type(raw, dict, f"module[{i}]", path)
        modules.append(_module(raw, defaults, f"module[{i}]", path, i))
    names = [m.name for m in modules]
    for i, m in enumerate(modules):
        if names.count(m.name) > 1:
            raise SpecError(f"{path}: key 'module[{i}].name': module {m.name!r} is defined twice")
        for dep in m.builds_on:
            if dep not in names:
                raise SpecError(f"{path}: key 'module[{i}].builds_on' names unknown module {dep!r}; modules are {', '.join(names)}")
            if dep == m.name:
                raise SpecError(f"{path}: key 'module[{i}].builds_on': module {m.name!r} builds on itself")
    # dependency order (stable: spec order where free), refusing cycles
    ordered, done = [], set()
    pending = list(modules)
    while pending:
        ready = [m for m in pending if set(m.builds_on) <= done]
        if not ready:
            cycle = ", ".join(m.name for m in pending)
            raise SpecError(f"{path}: key 'module[].builds_on': the modules {cycle} depend on each other in a cycle")
        m = ready[0]
        ordered.append(m)
        done.add(m.name)
        pending.remove(m)
    for index, m in enumerate(ordered):
        m.index = index
    if len(ordered) > 32:
        raise SpecError(f"{path}: key 'module': at most 32 modules, got {len(ordered)}")
    first = ordered[0]
    for m in ordered[1:]:  # one controller, one PD loop: every module shares rates and gains
        for attr in ("physics_hz", "control_hz", "kp"):
            if getattr(m.task, attr) != getattr(first.task, attr):
                raise SpecError(f"{path}: key 'module[{modules.index(m)}].{attr}' differs from module {first.name!r}; all modules share one PD loop and its rates")
    model_name = doc.get("model", "humanoid27.xml")
    _check_type(model_name, str, "model", path)
    model_path = Path(model_name)
    if not model_path.is_absolute():
        local = Path(path).parent / model_path
        model_path = local if local.is_file() else MODELS_DIR / model_path
    if not model_path.is_file():
        raise SpecError(f"{path}: key 'model': no model file {model_name!r} beside the spec or in {MODELS_DIR}")
    return HierarchySpec(name=doc["name"], description=doc.get("description", ""), path=Path(path), text=text,
                         model=model_path, passive_springs=doc.get("passive_springs", False), modules=ordered)
