"""Perturbations in training (issue 15): pushes during episodes and randomised model parameters.

A module's spec may ask for them (hierarchies/train/spec.py, per module or in [defaults]):

    episodes = 4                      # episodes per evaluation; the fitness is their mean
    pushes = { body = "thorax", directions = [0, 90, 180, 270], force = [100.0, 400.0],
               ramp_generations = 10, duration_s = 0.1, start_s = [1.5, 2.0], count = 1, interval_s = 3.0 }
    randomize = { mass_scale = [0.9, 1.1], friction_scale = [0.6, 1.4] }

Pushes drawn as a game would push (issue 25): `impulse = [lo, hi]` N·s in place of force (the
force is the drawn impulse over the drawn duration), `duration_range_s = [lo, hi]` in place of
duration_s, `bodies = ["thorax", "pelvis"]` in place of body (one drawn per push, equally likely),
`direction_range = [0, 360]` for the whole circle:

    pushes = { bodies = ["thorax", "pelvis"], direction_range = [0, 360], impulse = [10.0, 60.0],
               duration_range_s = [0.05, 0.2], start_s = [1.5, 4.0] }

A module's `validation_episodes = N` (spec.py) judges its threshold on N episodes drawn once, from
their own seed (VALIDATION_TAG), that no generation trains on: a generation's best that reaches the
threshold on its own draws ends the module only if it also does on those.

Pushes are horizontal forces in the world frame on a body's centre of mass, as the harness's
--push and `ontogeny robustness` push: the angle in degrees from +x (forward, where the toes point)
towards +y (the character's left). Episode k's j-th push takes directions[(k + j) mod n] (so with
`episodes` a multiple of n every direction is tried every generation) or, with direction_range =
[lo, hi], a uniform draw. Force: uniform in [lo, hi] N; with ramp_generations G > 0, a curriculum:
in generation g the upper end is lo + (hi - lo) min(1, (g + 1) / G). The first push starts at a
uniform draw in start_s, push j at start + j interval_s, each lasting duration_s. randomize: every
body's mass and inertia times a uniform draw in mass_scale, every geom's sliding friction times one
in friction_scale (ont_perturb_model: the C runtime writes them into a copy of the model).

Draws are deterministic per (run seed, module, generation, episode), from NumPy's SeedSequence of
those numbers, and the same for every genome of a generation (each is judged on the same pushes);
they depend on nothing else, so a resumed run draws what an uninterrupted one drew, and any
thread count gives the same bits (the C batch is order-free). Failure rules and fitness are each
episode's Eq. 4.1 unchanged; with several episodes the fitness is their mean (the same maximum).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ontogeny.core import checks, runtime

PUSH_KEYS = {"body": "a body name of the model", "bodies": "a list of body names, one drawn per push",
             "directions": "a list of angles in degrees",
             "direction_range": "two angles [lo, hi] in degrees", "force": "two forces [lo, hi] in N",
             "impulse": "two impulses [lo, hi] in N·s (force = impulse / duration)",
             "ramp_generations": "an integer >= 0", "duration_s": "a duration in s",
             "duration_range_s": "two durations [lo, hi] in s, one drawn per push",
             "start_s": "two times [lo, hi] in s", "count": "pushes per episode", "interval_s": "s between pushes"}
RANDOMIZE_KEYS = {"mass_scale": "two scales [lo, hi] > 0", "friction_scale": "two scales [lo, hi] > 0"}
FORCE_MAX_N = 1e6  # what the harness's --push takes
TIME_MAX_S = 3600.0
SCALE_RANGE = (1e-3, 1e3)
EPISODES_MAX = 64
DEFAULT_DIRECTIONS = (0.0, 90.0, 180.0, 270.0)
SEED_TAG = 15  # issue 15: keeps these draws apart from any other SeedSequence of the same numbers
VALIDATION_TAG = 25  # issue 25: the validation episodes' own stream, apart from every generation's
IMPULSE_MAX_NS = 1e5


@dataclass(frozen=True)
class Pushes:
    body: str
    directions: tuple  # degrees; empty when direction_range is used
    direction_range: tuple | None
    force: tuple  # (lo, hi) N, or (lo, hi) N·s when impulse
    ramp_generations: int
    duration_s: float  # the longest push's with duration_range_s
    start_s: tuple  # (lo, hi) s
    count: int
    interval_s: float
    impulse: bool = False  # force is an impulse range: the force is the draw over the duration
    duration_range_s: tuple | None = None  # (lo, hi) s: drawn per push, in place of duration_s
    bodies: tuple = ()  # drawn per push, in place of body


@dataclass(frozen=True)
class Perturbations:
    """A module's perturbations: pushes (or None), model parameter ranges (None: the model's)."""

    pushes: Pushes | None = None
    mass_scale: tuple | None = None
    friction_scale: tuple | None = None

    @property
    def any(self) -> bool:
        return self.pushes is not None or self.mass_scale is not None or self.friction_scale is not None


NONE = Perturbations()


def _pair(value, error, path, key: str, lo: float, hi: float, what: str, lo_open: bool = False) -> tuple:
    if not isinstance(value, list) or len(value) != 2:
        checks.refuse(error, path, key, f"two numbers [lo, hi]: {what}", value)
    a, b = (checks.number(x, error, path, f"{key}[{i}]", lo=lo, hi=hi, lo_open=lo_open) for i, x in enumerate(value))
    if a > b:
        checks.refuse(error, path, key, f"[lo, hi] with lo <= hi: {what}", value)
    return (a, b)


def parse(pushes: dict, randomize: dict, error, path, at_pushes: str, at_randomize: str, bodies) -> Perturbations:
    """The spec's `pushes` and `randomize` tables, checked; a refusal names file and key."""
    p = None
    if pushes:
        checks.known_keys(pushes, PUSH_KEYS, error, path, at_pushes + ".")
        for a, b in (("body", "bodies"), ("force", "impulse"), ("duration_s", "duration_range_s")):
            if a in pushes and b in pushes:
                checks.refuse(error, path, at_pushes, f"a table with {a} or {b}, not both", got="got both")
        shown = ", ".join(bodies[:30])
        body = pushes.get("body", "thorax")
        if not isinstance(body, str) or body not in bodies:
            checks.refuse(error, path, f"{at_pushes}.body", f"a body of the model ({shown})", body)
        drawn_bodies = ()
        if "bodies" in pushes:
            names = checks.array(pushes["bodies"], error, path, f"{at_pushes}.bodies", lo=1, hi=16,
                                 what="a list of 1 to 16 body names")
            for i, name in enumerate(names):
                if not isinstance(name, str) or name not in bodies:
                    checks.refuse(error, path, f"{at_pushes}.bodies[{i}]", f"a body of the model ({shown})", name)
            drawn_bodies = tuple(names)
            body = drawn_bodies[0]
        if "directions" in pushes and "direction_range" in pushes:
            checks.refuse(error, path, at_pushes, "a table with directions or direction_range, not both",
                          got="got both")
        drange = None
        directions = DEFAULT_DIRECTIONS
        if "direction_range" in pushes:
            drange = _pair(pushes["direction_range"], error, path, f"{at_pushes}.direction_range", -720.0, 720.0,
                           "degrees from forward towards left, within +-720")
            directions = ()
        elif "directions" in pushes:
            d = checks.array(pushes["directions"], error, path, f"{at_pushes}.directions", lo=1, hi=64,
                             what="a list of 1 to 64 angles in degrees")
            directions = tuple(checks.number(x, error, path, f"{at_pushes}.directions[{i}]", lo=-720.0, hi=720.0)
                               for i, x in enumerate(d))
        if "force" not in pushes and "impulse" not in pushes:
            raise error(f"{path}: key '{at_pushes}.force' is missing; expected two forces [lo, hi] in N "
                        "(or impulse = [lo, hi] in N·s)")
        impulse = "impulse" in pushes
        if impulse:
            force = _pair(pushes["impulse"], error, path, f"{at_pushes}.impulse", 0.0, IMPULSE_MAX_NS,
                          f"N·s, 0..{IMPULSE_MAX_NS:g}")
        else:
            force = _pair(pushes["force"], error, path, f"{at_pushes}.force", 0.0, FORCE_MAX_N, f"N, 0..{FORCE_MAX_N:g}")
        ramp = checks.integer(pushes.get("ramp_generations", 0), error, path, f"{at_pushes}.ramp_generations",
                              lo=0, hi=1_000_000)
        duration = checks.number(pushes.get("duration_s", 0.1), error, path, f"{at_pushes}.duration_s", lo=0.0,
                                 lo_open=True, hi=TIME_MAX_S)
        drange_s = None
        if "duration_range_s" in pushes:
            drange_s = _pair(pushes["duration_range_s"], error, path, f"{at_pushes}.duration_range_s", 0.0, TIME_MAX_S,
                             f"s, 0 < lo <= hi <= {TIME_MAX_S:g}", lo_open=True)
            duration = drange_s[1]
        if impulse and force[1] / (drange_s[0] if drange_s else duration) > FORCE_MAX_N:
            checks.refuse(error, path, f"{at_pushes}.impulse", f"at most {FORCE_MAX_N:g} N over the shortest duration",
                          pushes["impulse"])
        start = _pair(pushes.get("start_s", [1.0, 1.0]), error, path, f"{at_pushes}.start_s", 0.0, TIME_MAX_S,
                      f"s, 0..{TIME_MAX_S:g}")
        count = checks.integer(pushes.get("count", 1), error, path, f"{at_pushes}.count", lo=1, hi=runtime.MAX_PUSH)
        interval = checks.number(pushes.get("interval_s", 0.0), error, path, f"{at_pushes}.interval_s", lo=0.0,
                                 hi=TIME_MAX_S)
        if count > 1 and interval < duration:
            checks.refuse(error, path, f"{at_pushes}.interval_s", f"at least the longest push ({duration:g} s) when "
                          "count > 1 (one push at a time)", pushes.get("interval_s", 0.0))
        p = Pushes(body, directions, drange, force, ramp, duration, start, count, interval,
                   impulse, drange_s, drawn_bodies)
    scales = {}
    if randomize:
        checks.known_keys(randomize, RANDOMIZE_KEYS, error, path, at_randomize + ".")
        for key in RANDOMIZE_KEYS:
            if key in randomize:
                scales[key] = _pair(randomize[key], error, path, f"{at_randomize}.{key}", SCALE_RANGE[0],
                                    SCALE_RANGE[1], f"scales in {SCALE_RANGE[0]:g}..{SCALE_RANGE[1]:g}")
    return Perturbations(p, scales.get("mass_scale"), scales.get("friction_scale"))


def rng(seed: int, module_index: int, generation: int) -> np.random.Generator:
    """The generator of one generation's draws: (seed, module, generation) and nothing else."""
    return np.random.default_rng(np.random.SeedSequence([SEED_TAG, seed & 0xFFFFFFFF, module_index, generation]))


def draw(spec: Perturbations, episodes: int, seed: int, module_index: int, generation: int, body_id) -> list:
    """One PerturbStruct per episode of this generation, in episode order. body_id: name -> id."""
    return _draw(rng(seed, module_index, generation), spec, episodes, generation, body_id)


def draw_validation(spec: Perturbations, episodes: int, seed: int, module_index: int, body_id) -> list:
    """The module's validation episodes: drawn once from their own stream (no generation draws
    them), the pushes at their full range (no curriculum)."""
    g = np.random.default_rng(np.random.SeedSequence([VALIDATION_TAG, seed & 0xFFFFFFFF, module_index]))
    return _draw(g, spec, episodes, None, body_id)


def _draw(g: np.random.Generator, spec: Perturbations, episodes: int, generation: int | None, body_id) -> list:
    """The draws in a fixed order: per episode mass, friction, start, then per push direction and
    magnitude, and only where the spec asks for them duration and body (so a spec without those
    keys draws what it drew before they existed)."""
    out = []
    for k in range(episodes):
        s = runtime.PerturbStruct()
        s.mass_scale = g.uniform(*spec.mass_scale) if spec.mass_scale else 1.0
        s.friction_scale = g.uniform(*spec.friction_scale) if spec.friction_scale else 1.0
        p = spec.pushes
        if p is not None:
            lo, hi = p.force
            if generation is not None and p.ramp_generations and generation + 1 < p.ramp_generations:
                f = (generation + 1) / p.ramp_generations
                lo, hi = lo * f, hi * f
            start = g.uniform(*p.start_s)
            body = body_id(p.body)
            s.npush = p.count
            for j in range(p.count):
                angle = g.uniform(*p.direction_range) if p.direction_range else p.directions[(k + j) % len(p.directions)]
                magnitude = g.uniform(lo, hi)
                duration = g.uniform(*p.duration_range_s) if p.duration_range_s else p.duration_s
                force = magnitude / duration if p.impulse else magnitude
                q = s.push[j]
                q.body = body_id(p.bodies[int(g.integers(len(p.bodies)))]) if p.bodies else body
                dx, dy = direction(angle)
                q.force[0], q.force[1], q.force[2] = force * dx, force * dy, 0.0
                q.start = start + j * p.interval_s
                q.end = q.start + duration
        out.append(s)
    return out


def settled(spec: Perturbations, generation: int) -> bool:
    """True once the generation's pushes are the spec's full ones (the curriculum is over)."""
    p = spec.pushes
    return p is None or not p.ramp_generations or generation + 1 >= p.ramp_generations


def direction(angle_deg: float) -> tuple:
    """The unit vector of an angle from +x towards +y; exact on the compass points (cos 90 degrees
    is 6e-17 in floating point: snapped to 0, so "left" is the harness's 0,1,0 to the bit)."""
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    return (0.0 if abs(c) < 1e-15 else c, 0.0 if abs(s) < 1e-15 else s)


def describe(s) -> dict:
    """A PerturbStruct as plain numbers (for metrics and tests)."""
    return {"mass_scale": s.mass_scale, "friction_scale": s.friction_scale,
            "pushes": [{"body": s.push[j].body, "force": list(s.push[j].force), "start": s.push[j].start,
                        "end": s.push[j].end} for j in range(s.npush)]}


def evaluate(sim, task_struct, nets, masks, spec: Perturbations, episodes: int, seed: int, module_index: int,
             generation: int | None, threads: int = 0) -> runtime.Results:
    """Every network on this generation's episodes: one batch of len(nets) * episodes episodes on
    the C runtime's thread pool (generation None: the module's validation episodes). The fitness of a network is the mean of its episodes' (Eq. 4.1
    each, summed in episode order); the other figures are its worst episode's (lowest fitness,
    the first such). Without perturbations and with one episode, exactly sim.evaluate."""
    if not spec.any and episodes == 1:
        return sim.evaluate(task_struct, nets, masks=masks, threads=threads)
    draws = (draw(spec, episodes, seed, module_index, generation, sim.body_id) if generation is not None
             else draw_validation(spec, episodes, seed, module_index, sim.body_id))
    n = len(nets)
    masks = [0xFFFFFFFF] * n if masks is None else list(masks)
    all_nets = [net for net in nets for _ in range(episodes)]
    all_masks = [m for m in masks for _ in range(episodes)]
    all_perturbs = [draws[k] for _ in range(n) for k in range(episodes)]
    r = sim.evaluate(task_struct, all_nets, masks=all_masks, threads=threads, perturbs=all_perturbs)
    rows = np.arange(n) * episodes
    worst = rows + np.array([int(np.argmin(r.fitness[i:i + episodes])) for i in rows])
    fitness = np.zeros(n)
    for k in range(episodes):  # the mean in a fixed order: the same bits every time
        fitness = fitness + r.fitness[rows + k]
    fitness = fitness / episodes
    return runtime.Results(
        fitness, r.fitness_max[rows], r.frames[worst], r.frames_target[rows], r.reason[worst], r.error[worst],
        r.reaches[worst], r.returns[worst], r.min_com_height[worst], r.max_foot_height[worst],
        r.max_feet_apart[worst], r.hand_error[worst])
