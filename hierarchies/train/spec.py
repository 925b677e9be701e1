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

Every key, its type and its default is in MODULE_KEYS below, and every number's range in
NUMBERS, INTEGERS and neat_thesis.PARAM_RANGES. `load` is one validation pass over the whole
file before anything trains or is written: types, finiteness and ranges of every number,
integers as int32, names' length and charset, joint, DoF and input names against the model the
`model` key names, uniqueness (module names also as the C identifiers the generator makes of
them), unknown keys, dependencies and cycles, and each module's episode task built as the C
runtime receives it. A refusal is a SpecError of one line naming the file, the key path and
what was expected (the CLI prints it and exits with status 2).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ontogeny.core import checks, contract
from ontogeny.train import perturb, task
from ontogeny.train import step_prior
from ontogeny.core.controller import CONTROL_EVERY_MAX
from ontogeny.train.neat_thesis import BASELINE_OVERRIDES, PARAM_RANGES, THESIS_PARAMS
from ontogeny.core.paths import MODELS_DIR, SPECS_DIR, TRAINED_DIR
from ontogeny.core.runtime import FAIL_BITS, MAX_DOF, OBJECTIVES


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
    "physics_hz": (NUMBER, 500.0, "the physics rate in Hz (the model's timestep)"),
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
    "optimizer": (str, "neat", "'neat' (the thesis's), 'cma' (CMA-ES on the weights of the initial topology), 'stepper' (CMA-ES on the stepper's parameters: ontogeny.core.stepper, no network), 'walker' (CMA-ES on the stepper's walk_ parameters, on a stepper module: ontogeny.train.walk_search) or 'stopper' (CMA-ES on the stepper's stop_ parameters, on a walker module: ontogeny.train.stop_search)"),
    "cma": (dict, {}, "a table of CMA-ES options: sigma0 (> 0, default 0.05), population (>= 2, default 4 + 3 ln n)"),
    "start": (str, "random", "'random' (NEAT's small random weights), 'rest_pose' (bias weights that put every target at its rest angle), 'reach_pose' (reach-input weights that move the arm to the reach goal) or 'step_prior' (ontogeny.train.step_prior's stepping module, hidden nodes included; CMA-ES keeps them fixed)"),
    "episodes": (int, 1, "episodes per evaluation, each with its own pushes and model parameters; the fitness is their mean"),
    "pushes": (dict, {}, "a table of pushes during episodes: force = [lo, hi] N or impulse = [lo, hi] N·s, body or bodies (one drawn per push), directions (degrees) or direction_range, ramp_generations, duration_s or duration_range_s = [lo, hi], start_s = [lo, hi], count, interval_s"),
    "validation_episodes": (int, 0, "episodes drawn once from their own seed that the threshold is judged on as well (0: the generation's own draws alone); each generation's best that reaches the threshold is run on them"),
    "randomize": (dict, {}, "a table of model parameters drawn per episode: mass_scale, friction_scale = [lo, hi]"),
    "stepper": (dict, {}, "a table of the stepper search's options: popsize (2..1000, default 8), sigma0 (in (0, 4], default 1), validate_every (generations, default 5); a walker's also start (the search from a gait found before: a walk_train.json record or a controller with one, relative to the spec file)"),
}
OPTIMIZERS = ("neat", "cma", "stepper", "walker", "stopper")
# A stepper module (optimizer = "stepper", issue 25) adds no network: CMA-ES searches the stepper's
# parameters (ontogeny.train.step_search) on the merged network of the modules it builds on,
# under its pushes, and the controller gets its `step` section. These are its keys (of the
# [defaults], it inherits those it has; the others are the network modules'), and its falls are
# the body's (com_low, com_drop below the standing height): a character that steps wide stands.
STEPPER_MODULE_KEYS = ("name", "builds_on", "optimizer", "threshold", "max_generations", "episodes",
                       "validation_episodes", "pushes", "duration_s", "physics_hz", "control_hz", "kp", "com_drop",
                       "stepper")
STEPPER_KEYS = {"popsize": (2, 1000, 8), "sigma0": (0.0, 4.0, 1.0), "validate_every": (1, 1000, 5)}
# A walker module (optimizer = "walker", issue 26) builds on a stepper module and searches the
# stepper's walk_ parameters (its walking gait) under commanded velocities, leaving the
# stepper's recovery as it was. Its keys are a stepper module's; `episodes` are the command
# schedules per candidate per generation (ontogeny.train.walk_search.commands), `threshold` the
# held-out validation objective (m/s of tracking error plus the slip term) that ends the search
# early, `pushes` are not drawn yet, and `stepper` holds the search's options.
# A walker's `stepper.start`: the search starts from that gait instead of the stepper's own
# (ontogeny.train.walk_search.gait_of; `ontogeny walk-train --start` does the same).
WALKER_START = ("a path (relative to the spec file's folder) of a walk_train.json record, or of a controller "
                "(its run folder or controller.json) whose step section has a walking gait")
# A stopper module (optimizer = "stopper", issue 26) builds on a walker module and searches the
# stepper's stop_ parameters (the stop gait, stop_mode 1) on walks that end in 0, 0, 0
# (ontogeny.train.stop_search): `episodes` are those stops per candidate per generation,
# `threshold` the held-out validation objective that ends the search early.
SEARCH_OPTIMIZERS = ("stepper", "walker", "stopper")  # no network: CMA-ES on the stepper's parameters
STARTS = ("random", "rest_pose", "reach_pose", "step_prior")
CMA_KEYS = {"sigma0": "a finite number > 0", "population": "an integer >= 2"}
DEFAULTABLE = set(MODULE_KEYS) - {"name", "builds_on"}
TOP_KEYS = {"name", "description", "model", "motor_layer", "passive_springs", "defaults", "module"}

# The range of every number (lo, hi, lo open): finite, and far enough inside double's range
# that every product the fitness forms stays finite; distances in m, times in s.
NUMBERS = {
    "threshold": (0.0, 1.0, True),
    "duration_s": (0.0, 3600.0, True),
    "physics_hz": (1.0, 100_000.0, False),  # what controller.json admits (controller.PHYSICS_HZ_MIN)
    "control_hz": (0.0, 100_000.0, True),
    "reach_tol": (0.0, 10.0, True),
    "reach_hold_s": (0.0, 3600.0, True),
    "bonus": (0.0, 1e6, False),
    "pose_limit": (0.0, 1e9, True),
    "com_drop": (0.0, 10.0, True),
    "foot_high": (0.0, 10.0, True),
    "feet_apart": (0.0, 10.0, True),
    "arm_penetration": (0.0, 10.0, True),
}
INTEGERS = {"population": (2, 100_000), "max_generations": (1, 1_000_000), "episodes": (1, perturb.EPISODES_MAX),
            "validation_episodes": (0, perturb.EPISODES_MAX * 4)}
WEIGHT_MAX = 1e6  # error weights in [0, WEIGHT_MAX]
SCALE_RANGE = (1e-6, 1e6)  # error units: squared, still a normal double
KP_MAX = 1e6  # Nm/rad; torques are clamped to tau_max anyway
REACH_OFFSET_MAX = 10.0  # m, each component
MAX_MODULES = 32  # bits of the module mask
DESCRIPTION_MAX_BYTES = 4096
# Module names become C macros (PREFIX_MODULE_<NAME upper-cased>) and --modules list items.
MODULE_NAME = r"[A-Za-z][A-Za-z0-9_]{0,63}"
SPEC_NAME = r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}"
RESERVED_MODULE_NAMES = {"all"}  # `ontogeny harness --modules all`
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]{1,64}")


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
    where: str = ""  # its key path in the file: module[2]
    optimizer: str = "neat"  # OPTIMIZERS
    cma: dict = field(default_factory=dict)  # sigma0, population (None: CMA-ES's default)
    start: str = "random"  # STARTS: the module's initial genome
    episodes: int = 1  # episodes per evaluation
    perturb: perturb.Perturbations = perturb.NONE  # pushes and model parameters per episode
    validation_episodes: int = 0  # the threshold's held-out episodes (perturb.draw_validation)
    stepper: dict = field(default_factory=dict)  # a stepper module's search options (STEPPER_KEYS)
    ninput: int = contract.NINPUT_THESIS  # the hierarchy's network inputs (set by from_dict)


@dataclass
class HierarchySpec:
    name: str
    description: str
    path: Path
    text: str
    model: Path
    passive_springs: bool
    modules: list  # ModuleSpec, in training (dependency) order
    dof_names: list = field(default_factory=list)  # the model's, in actuator order
    motor_layer: Path | None = None  # the evolved lower motor layer (motor_layer.py) in place of PD + pair layer

    @property
    def ninput(self) -> int:
        """The network's inputs: Figure 4.3's seven, or all when a module reads a recovery input."""
        return contract.input_count([i for m in self.modules for i in m.allowed_inputs + m.initial_inputs])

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


def key_part(name) -> str:
    """A table key as it appears in a key path: bare, or quoted and escaped (one line, short)."""
    name = str(name)
    if _BARE_KEY.fullmatch(name):
        return name
    quoted = json.dumps(name)  # as TOML writes a quoted key: "a b", "line\nbreak"
    return quoted if len(quoted) <= 40 else quoted[:36] + ' ..."'



def _check_type(value, t, where, path):
    ok = isinstance(value, t) and not (t in (int, NUMBER) and isinstance(value, bool))
    if not ok:
        checks.refuse(SpecError, path, where, _type_name(t), got=f"got {type(value).__name__} {checks.show(value)}")


def _names(values, path, at: str, allowed, what: str) -> list:
    """A list of unique names, each one of allowed."""
    _check_type(values, list, at, path)
    known = list(allowed)
    for k, v in enumerate(values):
        if not isinstance(v, str) or v not in known:
            shown = ", ".join(known) if len(known) <= 30 else ", ".join(known[:30]) + ", ..."
            checks.refuse(SpecError, path, f"{at}[{k}]", f"{what} ({shown})", v)
    checks.unique(values, SpecError, path, at)
    return list(values)


@dataclass(frozen=True)
class ModelFacts:
    """What a spec is checked against: the model's names, timestep and rest angles."""

    dof_names: tuple  # actuator order
    joints: tuple  # anatomical joints (hip_r), in order
    groups: tuple  # joint groups as kp names them (hip)
    bodies: tuple
    timestep: float
    rest: tuple  # rest keyframe angle per DoF


_FACTS: dict = {}


def model_facts(model_path: Path, path: Path) -> ModelFacts:
    """The model's facts, loaded once per file version; a refusal names the spec's 'model' key."""
    from ontogeny.core import model as modelmod

    st = model_path.stat()
    cache_key = (str(model_path.resolve()), st.st_mtime_ns, st.st_size)
    if cache_key in _FACTS:
        return _FACTS[cache_key]
    try:
        m = modelmod.load(model_path)
        info = modelmod.describe(m)
    except (ValueError, IndexError, KeyError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SpecError(f"{path}: key 'model' should name a humanoid MJCF file Ontogeny can drive; {model_path}: {checks.show(msg, 200)}") from None
    if not 1 <= len(info.dofs) <= MAX_DOF:
        raise SpecError(f"{path}: key 'model' should name a model with 1..{MAX_DOF} actuated hinges, {model_path} has {len(info.dofs)}")
    import mujoco

    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "rest")
    rest = tuple(float(m.key_qpos[key][d.qpos]) for d in info.dofs)
    groups = []
    for d in info.dofs:
        g = d.name.split("_")[0]
        if g not in groups:
            groups.append(g)
    facts = ModelFacts(tuple(d.name for d in info.dofs), tuple(info.joints), tuple(groups),
                       tuple(b for b, _ in info.bodies), float(m.opt.timestep), rest)
    _FACTS[cache_key] = facts
    return facts


def _stepper_module(raw: dict, defaults: dict, where: str, path: Path, index: int, facts: ModelFacts,
                    optimizer: str = "stepper") -> ModuleSpec:
    """A stepper, walker or stopper module (optimizer = one of SEARCH_OPTIMIZERS): its own keys, checked as
    every module's are, a task whose only fall rule is the body's, and the stepper's reads as its
    inputs."""
    from ontogeny.core import stepper as stepmod

    for key in raw:
        if key in MODULE_KEYS and key not in STEPPER_MODULE_KEYS:
            raise SpecError(f"{path}: key '{where}.{key_part(key)}' does not apply to a {optimizer} module (optimizer = "
                            f"'{optimizer}': no network, falls of the body); expected only {', '.join(STEPPER_MODULE_KEYS)}")
    fixed = {"weights": {"com": 1.0}, "fail": ["com_low"], "optimizer": "neat",
             "topology": {"connect": "none", "inputs": list(stepmod.READS)}}
    m = _module({**{k: v for k, v in raw.items() if k != "stepper"}, **fixed},
                {k: v for k, v in defaults.items() if k in STEPPER_MODULE_KEYS and k not in ("optimizer", "stepper")},
                where, path, index, facts)
    if not m.builds_on:
        raise SpecError(f"{path}: key '{where}.builds_on' is missing; a stepper module steps a standing body: "
                        "expected the module(s) whose network it runs on")
    if "pushes" in raw and optimizer == "stopper":  # its episodes are stops, unpushed (stop_search)
        raise SpecError(f"{path}: key '{where}.pushes' does not apply to a stopper module: its episodes are walks "
                        "that end in 0, 0, 0, unpushed; remove it")
    if m.perturb.pushes is None and optimizer == "stepper":
        raise SpecError(f"{path}: key '{where}.pushes' is missing; a stepper module is searched under pushes "
                        "(e.g. impulse = [10.0, 60.0], direction_range = [0, 360])")
    if m.validation_episodes < 1:
        raise SpecError(f"{path}: key '{where}.validation_episodes' should be at least 1: the stepper's threshold and "
                        "its choice of candidate are judged on held-out pushes")
    table = raw.get("stepper", defaults.get("stepper", {}))
    at = f"{where}.stepper" if "stepper" in raw else "defaults.stepper"
    _check_type(table, dict, at, path)
    opts = {}
    known = (*STEPPER_KEYS, "start") if optimizer == "walker" else tuple(STEPPER_KEYS)
    for key, value in table.items():
        if key not in known:
            raise SpecError(f"{path}: unknown key '{at}.{key_part(key)}'; expected one of {', '.join(known)}")
    for key, (lo, hi, default) in STEPPER_KEYS.items():
        value = table.get(key, default)
        if isinstance(default, int):
            opts[key] = checks.integer(value, SpecError, path, f"{at}.{key}", lo=lo, hi=hi)
        else:
            opts[key] = checks.number(value, SpecError, path, f"{at}.{key}", lo=lo, lo_open=True, hi=hi)
    if "start" in table:  # a walker's search from a gait found before (read by the trainer: WALKER_START)
        start = table["start"]
        if not isinstance(start, str) or not start.strip() or "\x00" in start:
            raise SpecError(f"{path}: key '{at}.start' should be {WALKER_START}, got {checks.show(repr(start), 80)}")
        opts["start"] = start
    m.optimizer, m.stepper, m.raw = optimizer, opts, raw
    m.population = opts["popsize"]
    return m


def _module(raw: dict, defaults: dict, where: str, path: Path, index: int, facts: ModelFacts) -> ModuleSpec:
    if raw.get("optimizer", defaults.get("optimizer")) in SEARCH_OPTIMIZERS:
        opt = raw.get("optimizer", defaults.get("optimizer"))
        if "optimizer" not in raw:
            raise SpecError(f"{path}: key 'defaults.optimizer' '{opt}' is for one module; set it in that module "
                            f"(a {opt} module runs on the modules it builds on)")
        return _stepper_module(raw, defaults, where, path, index, facts, opt)
    for key in raw:
        if key not in MODULE_KEYS:
            raise SpecError(f"{path}: unknown key '{where}.{key_part(key)}'; expected one of {', '.join(MODULE_KEYS)}")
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

    def v(key):
        return merged[key][0]

    def at(key):
        return merged[key][1]

    def bad(key, what):
        raise SpecError(f"{path}: key '{at(key)}' {what}")

    name = checks.text(v("name"), SpecError, path, at("name"), pattern=MODULE_NAME,
                       what="a module name: a letter, then up to 63 letters, digits or _")
    if name.lower() in RESERVED_MODULE_NAMES:
        checks.refuse(SpecError, path, at("name"), f"a module name other than {', '.join(sorted(RESERVED_MODULE_NAMES))} (the harness's word for every module)", name)
    builds_on = v("builds_on")
    for k, dep in enumerate(builds_on):
        checks.text(dep, SpecError, path, f"{at('builds_on')}[{k}]", pattern=MODULE_NAME, what="a module name")
    checks.unique(builds_on, SpecError, path, at("builds_on"))
    numbers = {}
    for key, (lo, hi, lo_open) in NUMBERS.items():
        numbers[key] = checks.number(v(key), SpecError, path, at(key), lo=lo, hi=hi, lo_open=lo_open)
    integers = {key: checks.integer(v(key), SpecError, path, at(key), lo=lo, hi=hi) for key, (lo, hi) in INTEGERS.items()}
    tables = {}
    for key in ("weights", "scales"):
        tables[key] = {}
        for obj, w in v(key).items():
            if obj not in OBJECTIVES:
                raise SpecError(f"{path}: unknown key '{at(key)}.{key_part(obj)}'; expected one of {', '.join(OBJECTIVES)}")
            if key == "weights":
                tables[key][obj] = checks.number(w, SpecError, path, f"{at(key)}.{obj}", lo=0.0, hi=WEIGHT_MAX)
            else:
                tables[key][obj] = checks.number(w, SpecError, path, f"{at(key)}.{obj}", lo=SCALE_RANGE[0], hi=SCALE_RANGE[1])
    if not any(w > 0 for w in tables["weights"].values()):
        bad("weights", "should have at least one positive weight")
    for k, rule in enumerate(v("fail")):
        if not isinstance(rule, str) or rule not in FAIL_BITS:
            checks.refuse(SpecError, path, f"{at('fail')}[{k}]", f"a failure rule ({', '.join(FAIL_BITS)})", rule)
    checks.unique(v("fail"), SpecError, path, at("fail"))

    # rates: the model's timestep fixes the physics rate; control divides it
    physics_hz, control_hz = numbers["physics_hz"], numbers["control_hz"]
    if abs(facts.timestep * physics_hz - 1.0) > 1e-9:
        checks.refuse(SpecError, path, at("physics_hz"), f"{1.0 / facts.timestep:g} Hz, the model's timestep ({facts.timestep:g} s)", v("physics_hz"))
    ratio = physics_hz / control_hz
    if not ratio <= CONTROL_EVERY_MAX + 1 or abs(ratio - round(ratio)) > 1e-9 or not 1 <= round(ratio) <= CONTROL_EVERY_MAX:
        checks.refuse(SpecError, path, at("control_hz"), f"a whole divisor of physics_hz {physics_hz:g} "
                      f"(at most {CONTROL_EVERY_MAX} physics steps per control step)", v("control_hz"))
    if round(numbers["duration_s"] * physics_hz) < 1:
        checks.refuse(SpecError, path, at("duration_s"), f"at least one physics step (> {0.5 / physics_hz:g} s)", v("duration_s"))

    offset = v("reach_offset")
    if len(offset) != 3:
        checks.refuse(SpecError, path, at("reach_offset"), "three numbers", offset)
    offset = [checks.number(x, SpecError, path, f"{at('reach_offset')}[{k}]", lo=-REACH_OFFSET_MAX, hi=REACH_OFFSET_MAX)
              for k, x in enumerate(offset)]
    pose_joints = _names(v("pose_joints"), path, at("pose_joints"), facts.joints, "an anatomical joint of the model")
    kp_names = list(facts.groups) + list(facts.joints) + list(facts.dof_names)
    kp = {}
    for joint, gain in v("kp").items():
        if joint not in kp_names:
            raise SpecError(f"{path}: unknown key '{at('kp')}.{key_part(joint)}'; expected a joint group ({', '.join(facts.groups)}), an anatomical joint (e.g. {facts.joints[0]}) or a DoF (e.g. {facts.dof_names[0]}) of the model")
        kp[joint] = checks.number(gain, SpecError, path, f"{at('kp')}.{joint}", lo=0.0, hi=KP_MAX)

    neat_params = dict(BASELINE_OVERRIDES) if v("baseline") else {}
    for key, value in v("neat").items():
        if key not in THESIS_PARAMS:
            raise SpecError(f"{path}: unknown key '{at('neat')}.{key_part(key)}'; expected one of {', '.join(THESIS_PARAMS)}")
        want, where_k = type(THESIS_PARAMS[key]), f"{at('neat')}.{key}"
        if want is bool:
            _check_type(value, bool, where_k, path)
        elif want is int:
            lo, hi = PARAM_RANGES[key]
            value = checks.integer(value, SpecError, path, where_k, lo=lo, hi=hi)
        else:
            lo, hi = PARAM_RANGES[key]
            value = checks.number(value, SpecError, path, where_k, lo=lo, hi=hi)
        neat_params[key] = value

    if v("optimizer") not in OPTIMIZERS:
        checks.refuse(SpecError, path, at("optimizer"), f"one of {', '.join(OPTIMIZERS)}", v("optimizer"))
    if v("start") not in STARTS:
        checks.refuse(SpecError, path, at("start"), f"one of {', '.join(STARTS)}", v("start"))
    if neat_params.get("compat_threshold_min", THESIS_PARAMS["compat_threshold_min"]) > neat_params.get(
            "compat_threshold_max", THESIS_PARAMS["compat_threshold_max"]):
        bad("neat", "should have compat_threshold_min <= compat_threshold_max")
    cma_opts = {"sigma0": 0.05, "population": None}
    for key, value in v("cma").items():
        where_c = f"{at('cma')}.{key_part(key)}"
        if key not in CMA_KEYS:
            raise SpecError(f"{path}: unknown key '{where_c}'; expected one of {', '.join(CMA_KEYS)}")
        if key == "sigma0":
            cma_opts[key] = checks.number(value, SpecError, path, where_c, lo=0.0, lo_open=True, hi=1e3)
        else:
            cma_opts[key] = checks.integer(value, SpecError, path, where_c, lo=2, hi=100_000)
    if "cma" in raw and v("optimizer") != "cma":
        bad("cma", "is set but the module's optimizer is not 'cma'")
    if "stepper" in raw:
        bad("stepper", "is set but the module's optimizer is not 'stepper'")

    topo = v("topology")
    for key in topo:
        if key not in ("connect", "outputs", "inputs"):
            raise SpecError(f"{path}: unknown key '{at('topology')}.{key_part(key)}'; expected connect, outputs or inputs")
    connect = topo.get("connect", "balance")
    inputs_what = "an input name"
    if connect == "balance":
        inputs = list(contract.BALANCE_INPUTS)
    elif connect == "all":  # Figure 4.3's seven: a recovery input is read only where it is named
        inputs = list(contract.THESIS_INPUTS)
    elif connect == "none":
        inputs = []
    elif isinstance(connect, list):
        inputs = _names(connect, path, f"{at('topology')}.connect", contract.INPUT_NAMES, inputs_what)
    else:
        checks.refuse(SpecError, path, f"{at('topology')}.connect",
                      f"'balance', 'all', 'none' or a list of {', '.join(contract.INPUT_NAMES)}", connect)
    allowed = topo.get("inputs", "all")
    if allowed == "all":
        allowed = list(contract.THESIS_INPUTS)
    elif isinstance(allowed, list):
        allowed = _names(allowed, path, f"{at('topology')}.inputs", contract.INPUT_NAMES, inputs_what)
    else:
        checks.refuse(SpecError, path, f"{at('topology')}.inputs", f"'all' or a list of {', '.join(contract.INPUT_NAMES)}", allowed)
    missing = [i for i in inputs if i not in allowed]
    if missing:
        raise SpecError(f"{path}: key '{at('topology')}.connect' links from {missing[0]!r}, which 'inputs' does not allow")
    if v("start") == "rest_pose":
        if "bias" not in inputs:
            bad("start", "'rest_pose' sets bias links, but the module's topology.connect has no 'bias'")
        if v("builds_on"):
            bad("start", "'rest_pose' is for a module that builds on nothing (the modules below already pose)")
    if v("start") == "reach_pose":
        if "reach" not in inputs:
            bad("start", "'reach_pose' sets the links from the reach input, but the module's topology.connect has no 'reach'")
        if not v("reach"):
            bad("start", "'reach_pose' is for a reaching module (reach = true)")
        if not v("builds_on"):
            bad("start", "'reach_pose' moves the arm from the rest pose that the modules below hold; the module builds on nothing")
    if v("start") == "step_prior":  # what ontogeny.train.step_prior's module reads and drives
        if not v("builds_on"):
            bad("start", "'step_prior' steps a standing body: the module must build on a module that balances (com in its weights)")
        unread = [i for i in step_prior.READS if i not in allowed]
        if unread:
            bad("start", f"'step_prior' reads {', '.join(step_prior.READS)}, but the module's topology.inputs does not allow {unread[0]!r}")
        missing = [o for o in step_prior.WRITES if o not in facts.dof_names]
        if missing:
            bad("start", f"'step_prior' drives {', '.join(step_prior.WRITES)}, but the model has no DoF {missing[0]!r}")
    if v("optimizer") == "cma" and not inputs and v("start") != "step_prior":  # step_prior's links are weights
        bad("optimizer", "'cma' evolves the initial topology's weights, but topology.connect is 'none'")
    outputs = topo.get("outputs", "all")
    if outputs != "all":
        if not isinstance(outputs, list) or not outputs:
            checks.refuse(SpecError, path, f"{at('topology')}.outputs", "'all' or a non-empty list of DoF names of the model", outputs)
        outputs = _names(outputs, path, f"{at('topology')}.outputs", facts.dof_names, "a DoF of the model")
        if v("start") == "step_prior":
            undriven = [o for o in step_prior.WRITES if o not in outputs]
            if undriven:
                bad("start", f"'step_prior' drives {', '.join(step_prior.WRITES)}, but the module's topology.outputs "
                    f"does not list {undriven[0]!r}")

    t = task.Task(
        duration_s=numbers["duration_s"], physics_hz=physics_hz, control_hz=control_hz,
        weights=tables["weights"], scales={**task.DEFAULT_SCALES, **tables["scales"]},
        fail=tuple(v("fail")), pose_limit=numbers["pose_limit"], com_drop=numbers["com_drop"],
        foot_high=numbers["foot_high"], feet_apart=numbers["feet_apart"], arm_penetration=numbers["arm_penetration"],
        pose_joints=tuple(pose_joints), reach=v("reach"), reach_offset=tuple(offset),
        reach_tol=numbers["reach_tol"], reach_hold_s=numbers["reach_hold_s"], bonus=numbers["bonus"], kp=kp,
    )
    try:  # the ont_task the C runtime will get: whatever it would refuse, refused here
        t.to_struct(list(facts.dof_names), list(facts.rest), facts.timestep)
    except ValueError as exc:
        raise SpecError(f"{path}: key '{where}': its episode task is refused: {checks.show(str(exc), 200)}") from None
    perturbations = perturb.parse(v("pushes"), v("randomize"), SpecError, path, at("pushes"), at("randomize"),
                                  list(facts.bodies))
    pushes = perturbations.pushes
    if pushes is not None:  # a push that starts after the episode ends never acts: a spec that says nothing
        last = pushes.start_s[1] + (pushes.count - 1) * pushes.interval_s
        if last >= t.duration_s:
            more = f" and {pushes.count} pushes {pushes.interval_s:g} s apart" if pushes.count > 1 else ""
            checks.refuse(SpecError, path, f"{at('pushes')}.start_s", f"pushes that start before the episode ends "
                          f"(duration_s {t.duration_s:g} s)", got=f"got start_s up to {pushes.start_s[1]:g} s{more}: "
                          f"a push from {last:g} s never acts")
    return ModuleSpec(name=name, index=index, builds_on=list(builds_on), threshold=numbers["threshold"],
                      task=t, population=integers["population"], max_generations=integers["max_generations"],
                      initial_inputs=inputs, initial_outputs=[] if outputs == "all" else list(outputs),
                      allowed_inputs=list(allowed), neat=neat_params, raw=raw, where=where,
                      optimizer=v("optimizer"), cma=cma_opts, start=v("start"), episodes=integers["episodes"],
                      perturb=perturbations, validation_episodes=integers["validation_episodes"])


def _below(m: ModuleSpec, by_name: dict) -> list:
    """Every module that m builds on, directly or not."""
    seen, stack = {}, list(m.builds_on)
    while stack:
        name = stack.pop()
        if name not in seen:
            seen[name] = by_name[name]
            stack.extend(by_name[name].builds_on)
    return list(seen.values())


def find(name_or_path: str | Path) -> Path:
    """A spec by path, or by name from hierarchies/specs/ ('reaching' -> specs/reaching.toml)."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    if p.exists():
        raise SpecError(f"{name_or_path}: not a spec file (a TOML file)")
    candidate = SPECS_DIR / f"{name_or_path}.toml"
    if re.fullmatch(SPEC_NAME, str(name_or_path)) and candidate.is_file():
        return candidate
    known = ", ".join(sorted(q.stem for q in SPECS_DIR.glob("*.toml")))
    raise SpecError(f"{checks.show(str(name_or_path), 200)}: no such spec file, and no shipped spec of that name (shipped: {known})")


def load(name_or_path: str | Path) -> HierarchySpec:
    path = find(name_or_path)
    text = checks.read_text(path, SpecError)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML: {checks.show(str(exc), 200)}") from None
    except RecursionError:
        raise SpecError(f"{path}: not valid TOML: nested too deeply (a spec nests a few levels)") from None
    return from_dict(doc, path, text)


def _model_path(doc: dict, path: Path) -> Path:
    model_name = doc.get("model", "humanoid27.xml")
    checks.text(model_name, SpecError, path, "model", max_bytes=4096, what="a model file name or path")
    if "\0" in model_name:
        checks.refuse(SpecError, path, "model", "a model file name or path", model_name)
    model_path = Path(model_name)
    if not model_path.is_absolute():
        local = Path(path).parent / model_path
        model_path = local if local.is_file() else MODELS_DIR / model_path
    if not model_path.is_file():
        raise SpecError(f"{path}: key 'model': no model file {checks.show(model_name)} beside the spec or in {MODELS_DIR}")
    return model_path


def motor_layer_path(doc: dict, path: Path) -> Path | None:
    """Key motor_layer: a motor layer JSON (ontogeny.core.motor_layer), beside the spec or under trained/."""
    if "motor_layer" not in doc:
        return None
    name = doc["motor_layer"]
    checks.text(name, SpecError, path, "motor_layer", max_bytes=4096, what="a motor layer file name or path")
    p = Path(name)
    if not p.is_absolute():
        local = Path(path).parent / p
        p = local if local.is_file() else TRAINED_DIR / p
    if not p.is_file():
        raise SpecError(f"{path}: key 'motor_layer': no file {checks.show(name)} beside the spec or in {TRAINED_DIR}")
    return p


def from_dict(doc: dict, path: Path, text: str = "") -> HierarchySpec:
    for key in doc:
        if key not in TOP_KEYS:
            raise SpecError(f"{path}: unknown key '{key_part(key)}'; expected one of {', '.join(sorted(TOP_KEYS))}")
    if "name" not in doc:
        raise SpecError(f"{path}: key 'name' is missing; expected the hierarchy's name")
    checks.text(doc["name"], SpecError, path, "name", pattern=SPEC_NAME,
                what="a hierarchy name: a letter or digit, then up to 63 letters, digits, _, . or -")
    description = doc.get("description", "")
    _check_type(description, str, "description", path)
    if len(description.encode("utf-8", "replace")) > DESCRIPTION_MAX_BYTES:
        checks.refuse(SpecError, path, "description", f"at most {DESCRIPTION_MAX_BYTES} bytes",
                      got=f"got {len(description.encode('utf-8', 'replace'))}")
    _check_type(doc.get("passive_springs", False), bool, "passive_springs", path)
    defaults = doc.get("defaults", {})
    _check_type(defaults, dict, "defaults", path)
    for key in defaults:
        if key not in DEFAULTABLE:
            raise SpecError(f"{path}: unknown key 'defaults.{key_part(key)}'; expected one of {', '.join(sorted(DEFAULTABLE))}")
    raw_modules = doc.get("module")
    if raw_modules is None or raw_modules == []:
        raise SpecError(f"{path}: key 'module' is missing; expected at least one [[module]] table")
    _check_type(raw_modules, list, "module", path)
    if len(raw_modules) > MAX_MODULES:
        checks.refuse(SpecError, path, "module", f"at most {MAX_MODULES} modules (the bits of the module mask)",
                      got=f"got {len(raw_modules)}")
    model_path = _model_path(doc, path)
    facts = model_facts(model_path, path)
    modules = []
    for i, raw in enumerate(raw_modules):
        _check_type(raw, dict, f"module[{i}]", path)
        modules.append(_module(raw, defaults, f"module[{i}]", path, i, facts))
    # [defaults] on its own, also the keys every module sets itself: nothing in the file goes unchecked
    probe = {"name": "defaults", "threshold": 0.5, "weights": {"rest": 1.0}}
    _module({k: v for k, v in probe.items() if k not in defaults}, defaults, "defaults", path, 0, facts)
    names = [m.name for m in modules]
    # unique as written and as the C identifiers the generator makes of them (upper case)
    for i, m in enumerate(modules):
        for j in range(i):
            if names[j].upper() == m.name.upper():
                same = "is defined twice" if names[j] == m.name else f"is {names[j]!r} (module[{j}]) as a C name"
                raise SpecError(f"{path}: key 'module[{i}].name' should be unique: module {m.name!r} {same}")
    for i, m in enumerate(modules):
        for k, dep in enumerate(m.builds_on):
            if dep == m.name:
                raise SpecError(f"{path}: key '{m.where}.builds_on[{k}]': module {m.name!r} builds on itself")
            if dep not in names:
                raise SpecError(f"{path}: key '{m.where}.builds_on[{k}]' names unknown module {dep!r}; modules are {', '.join(names)}")
    # dependency order (stable: spec order where free), refusing cycles
    ordered, done = [], set()
    pending = list(modules)
    while pending:
        ready = [m for m in pending if set(m.builds_on) <= done]
        if not ready:
            cycle = ", ".join(m.name for m in pending)
            raise SpecError(f"{path}: key '{pending[0].where}.builds_on' should not close a cycle; the modules {cycle} "
                            "depend on each other")
        m = ready[0]
        ordered.append(m)
        done.add(m.name)
        pending.remove(m)
    by_name = {m.name: m for m in ordered}
    steppers = [m for m in ordered if m.optimizer == "stepper"]
    if len(steppers) > 1:
        raise SpecError(f"{path}: key '{steppers[1].where}.optimizer': a second stepper module; a controller has one "
                        f"stepper ({steppers[0].name!r})")
    walkers = [m for m in ordered if m.optimizer == "walker"]
    if len(walkers) > 1:
        raise SpecError(f"{path}: key '{walkers[1].where}.optimizer': a second walker module; a controller has one "
                        f"stepper and one walking gait ({walkers[0].name!r})")
    for m in walkers:  # walking is the stepper's gait: it builds on the stepper module, and on nothing else
        if len(m.builds_on) != 1 or by_name[m.builds_on[0]].optimizer != "stepper":
            raise SpecError(f"{path}: key '{m.where}.builds_on' should name one module, the stepper module whose "
                            f"walking gait it searches (optimizer = 'stepper'); got {m.builds_on}")
    stoppers = [m for m in ordered if m.optimizer == "stopper"]
    if len(stoppers) > 1:
        raise SpecError(f"{path}: key '{stoppers[1].where}.optimizer': a second stopper module; a controller has one "
                        f"stepper and one stop gait ({stoppers[0].name!r})")
    for m in stoppers:  # the stop ends a walk: it builds on the walker module, and on nothing else
        if len(m.builds_on) != 1 or by_name[m.builds_on[0]].optimizer != "walker":
            raise SpecError(f"{path}: key '{m.where}.builds_on' should name one module, the walker module whose "
                            f"walks it stops (optimizer = 'walker'); got {m.builds_on}")
    on = {"stepper": "walker", "walker": "stopper"}  # the one module each search may carry on
    for m in ordered:  # a stepper adds no network: a module on it would train without it
        for k, dep in enumerate(m.builds_on):
            if by_name[dep].optimizer in SEARCH_OPTIMIZERS and m.optimizer != on.get(by_name[dep].optimizer):
                raise SpecError(f"{path}: key '{m.where}.builds_on[{k}]' names {by_name[dep].optimizer} module {dep!r}; "
                                f"a {by_name[dep].optimizer} adds no network and runs after every module's, so build on "
                                "the modules it builds on")
        if m.optimizer == "stepper" and not any(b.task.weights.get("com", 0.0) > 0 for b in _below(m, by_name)):
            raise SpecError(f"{path}: key '{m.where}.builds_on': a stepper steps a standing body: it must build on a "
                            f"module that balances (com in its weights); {', '.join(m.builds_on)} and below have none")
    for m in ordered:  # the stepping prior steps a body that a module below already balances
        if m.start == "step_prior" and not any(b.task.weights.get("com", 0.0) > 0
                                               for b in _below(m, by_name)):
            raise SpecError(f"{path}: key '{m.where}.start' 'step_prior' steps a standing body: the module must build on "
                            f"a module that balances (com in its weights); {', '.join(m.builds_on)} and below have none")
    ninput = contract.input_count([i for m in ordered for i in m.allowed_inputs + m.initial_inputs])
    for index, m in enumerate(ordered):
        m.index = index
        m.ninput = ninput
    first = ordered[0]
    for m in ordered[1:]:  # one controller, one PD loop: every module shares rates and gains
        for attr in ("physics_hz", "control_hz", "kp"):
            mine, theirs = getattr(m.task, attr), getattr(first.task, attr)
            if attr == "kp":
                mine, theirs = ([t.kp_of(d) for d in facts.dof_names] for t in (m.task, first.task))
            if mine != theirs:
                raise SpecError(f"{path}: key '{m.where}.{attr}' differs from module {first.name!r}; all modules share one PD loop and its rates")
    return HierarchySpec(name=doc["name"], description=description, path=Path(path), text=text,
                         model=model_path, passive_springs=doc.get("passive_springs", False), modules=ordered,
                         dof_names=list(facts.dof_names), motor_layer=motor_layer_path(doc, path))
