"""Search one step schedule for the step reflex (`ontogeny.core.reflex`): CMA-ES (`cma`) over the
target offsets a schedule plays, judged in the harness's own loop.

A `PushRig` is a controller in runtime_c's ont_offset episode (the harness's loop, operation for
operation, plus an open-loop offset on the network's targets), pushed on the thorax for 0.1 s at
2 s, as `ontogeny harness --push` and `ontogeny robustness` push it. The offsets are
`reflex.Player`'s arithmetic to the bit, firing on the first control frame that feels the push,
so a verdict here is the harness's verdict for the reflex controller whose schedule fires then.

Objective (minimised), per force: -(seconds from the push to the fall, at most 6); standing 6 s
after the push adds -10 and a penalty 5 |COM offset from the soles' midpoint| + 5 max(0, feet
apart - 0.25 m) on the last frame, so a stand with the COM over the feet and the soles together-ish
wins over a wide, leaning one. A schedule for several forces scores the mean over them plus a
fifth of the worst (`combine`); a force scored below STOOD was stood.

Every candidate shares the 2 s before the push: the rig runs them once (a snapshot) and starts
each episode there, to the bit the episode from rest. Candidates of a generation run on
`threads` threads (ctypes lets go of the GIL); the result does not depend on how many.
"""

from __future__ import annotations

import ctypes as ct
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ontogeny.core import controller, reflex, runtime
from ontogeny.harness import driver as harness

PUSH_AT, PUSH_S, WINDOW_S = 2.0, 0.1, 6.0
PUSH_VECTORS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}  # world x, y
# the outputs a schedule drives: the trunk's two bends and both legs' hips, knees and ankles
DOFS = ("lumbar_flexion", "lumbar_bending", "hip_r_flexion", "hip_r_adduction", "hip_r_rotation", "knee_r_flexion",
        "ankle_r_dorsiflexion", "hip_l_flexion", "hip_l_adduction", "hip_l_rotation", "knee_l_flexion",
        "ankle_l_dorsiflexion")
KNOTS_S = (0.08, 0.18, 0.30, 0.45, 0.62, 0.82, 1.05)  # after the onset; the offset is 0 at 0 and at END_S
END_S = 1.35
SIGMA0 = 0.25  # rad, CMA-ES's initial step
BOUND = 1.2  # rad, the largest offset a knot may take
STOOD = -WINDOW_S - 5.0  # a force whose objective is below this was stood
WORST_WEIGHT = 0.2  # see combine
TRACE = runtime.OFFSET_TRACE
OFFSET_ERRORS = {-1: "out of memory", -2: "a perturbation that changes the model", -3: "a push before the snapshot",
                 -4: "a network that is not one output per DoF"}
REASONS = {2: "com_low", 3: "foot_high", 4: "feet_apart", 6: "diverged"}  # ont_reason


class PushRig:
    """A controller in the harness's loop, pushed, with an open-loop offset on its targets."""

    def __init__(self, run, threads: int = 1):
        path = self.path = harness.controller_path(run)
        self.ctl = controller.load(path)
        tasks = harness.tasks(self.ctl, path)
        self.lib = runtime.lib()
        self.sim = runtime.Simulator(tasks.model, passive_springs=tasks.passive_springs)
        self.names = self.ctl.output_names
        missing = [d for d in DOFS if d not in self.names]
        if missing:
            raise ValueError(f"{path}: key 'outputs': no {missing[0]!r} (a step schedule drives {', '.join(DOFS)})")
        self.lo = [o["lo"] for o in self.ctl.outputs]
        self.hi = [o["hi"] for o in self.ctl.outputs]
        if tasks.motor_layer is not None:  # the evolved lower motor layer drives the muscles, as in the harness
            from ontogeny.core.motor_layer import MotorLayer

            self.sim.set_motor(MotorLayer.load(tasks.motor_layer))
        main, fall = tasks.task, tasks.fall
        main.duration_s = fall.duration_s = PUSH_AT + WINDOW_S
        self.control_hz = main.control_hz
        self.task = main.to_struct(self.names, self.sim.rest, self.sim.timestep)
        self.fall_task = fall.to_struct(self.names, self.sim.rest, self.sim.timestep)
        self.net = runtime.NetHandle(self.ctl.net)
        self.ndof = len(self.names)
        self.cols = [self.names.index(d) for d in DOFS]  # the outputs a schedule drives
        self.nframe = -(-self.task.nstep // self.task.control_every)
        self.onset = int(round(PUSH_AT * self.control_hz))  # the control frame the push starts on
        if abs(self.onset * self.task.control_every * self.sim.timestep - PUSH_AT) > 1e-9:
            raise ValueError(f"{path}: key 'rates': the push at {PUSH_AT} s must start on a control frame "
                             f"(control at {self.control_hz} Hz)")
        self.thorax = self.sim.body_id("thorax")
        self.threads = threads
        self.evaluations = 0  # episodes run (counted under a lock: episodes run on worker threads)
        self._count = threading.Lock()
        # the state at the push onset, which no push or offset has touched yet
        self._snapshot = self.lib.ont_offset_snapshot_make(self.sim._ptr, ct.byref(self.task), ct.byref(self.fall_task),
                                                           ct.byref(self.net.struct), ct.byref(self.push(None, 0.0)),
                                                           self.onset)
        if not self._snapshot:
            raise ValueError(f"{path}: the search cannot run this controller (ont_offset_snapshot_make refused: "
                             f"out of memory, or a network that is not one output per DoF)")

    def __del__(self):
        if getattr(self, "_snapshot", None):
            self.lib.ont_offset_snapshot_free(self._snapshot)
            self._snapshot = None

    def push(self, direction: str | None, force: float) -> runtime.PerturbStruct:
        """The 0.1 s thorax push at 2 s (world frame), or none."""
        p = runtime.PerturbStruct()
        p.npush, p.mass_scale, p.friction_scale = 0 if direction is None else 1, 1.0, 1.0
        if direction is not None:
            q = p.push[0]
            q.body, q.start, q.end = self.thorax, PUSH_AT, PUSH_AT + PUSH_S
            ux, uy = PUSH_VECTORS[direction]
            q.force[0], q.force[1], q.force[2] = force * ux, force * uy, 0.0
        return p

    def schedule(self, knots, direction: str = "forward", threshold: float = 1.0) -> dict:
        """The reflex schedule (controller.json's form) of knot values (len(KNOTS_S), len(DOFS))."""
        return {"direction": direction, "threshold": threshold, "knots_s": list(KNOTS_S), "end_s": END_S,
                "outputs": list(DOFS), "offsets_rad": np.asarray(knots, dtype=float).tolist()}

    def offsets(self, knots, delay: int = 0) -> np.ndarray:
        """(frames, ndof) offsets: what reflex.Player adds to the targets when the schedule fires
        on the first frame that feels the push, `delay` control frames later (a controller that
        notices the push later); NaN where it adds nothing (ont_offset leaves those targets
        unclamped, as the player does)."""
        off = np.full((self.nframe, self.ndof), np.nan)
        if knots is None:
            return off
        player = reflex.Player({"arm_s": 0.0, "quiet": 1.0, "schedules": [self.schedule(knots)]}, self.names,
                               self.control_hz)
        zero = [0.0] * self.ndof
        start = self.onset + 1 + delay
        player.fire(0)
        for k in range(start, self.nframe):
            row = list(zero)
            if player.play(row, self.lo, self.hi, clamp=False) < 0:
                break
            off[k, self.cols] = np.asarray(row)[self.cols]
        return off

    def run(self, direction: str, force: float, knots=None, delay: int = 0, trace: bool = False, off=None,
            from_rest: bool | None = None, stop_on_fall: bool | None = None):
        """(fall reason or 0, fall time in s or None, last frame's [COM offset x, y, feet apart],
        trace array or None). The run starts at the snapshot (its trace rows before the push are
        0) or, from_rest (default: with a trace), at rest; it stops at the fall (default: without
        a trace). off: self.offsets(knots, delay), when the caller has it already."""
        from_rest = trace if from_rest is None else from_rest
        stop_on_fall = not trace if stop_on_fall is None else stop_on_fall
        off = np.ascontiguousarray(self.offsets(knots, delay) if off is None else off)
        p = self.push(direction, force)
        step = ct.c_int(-1)
        stance = np.zeros(3)
        tr = np.zeros((self.nframe, TRACE)) if trace else None
        dp = ct.POINTER(ct.c_double)
        r = self.lib.ont_offset_episode(self.sim._ptr, ct.byref(self.task), ct.byref(self.fall_task),
                                        ct.byref(self.net.struct), ct.byref(p), None if from_rest else self._snapshot,
                                        off.ctypes.data_as(dp), self.nframe, int(stop_on_fall), ct.byref(step),
                                        stance.ctypes.data_as(dp), tr.ctypes.data_as(dp) if trace else None)
        if r < 0:
            raise RuntimeError(f"ont_offset_episode refused ({r}: {OFFSET_ERRORS.get(r, 'unknown')})")
        with self._count:
            self.evaluations += 1
        return r, (step.value * self.sim.timestep if r else None), stance, tr

    def objective(self, direction: str, force: float, knots, delay: int = 0, off=None) -> float:
        r, t_fall, stance, _ = self.run(direction, force, knots, delay=delay, off=off)
        if r:
            return -max(0.0, t_fall - PUSH_AT)
        return -WINDOW_S - 10.0 + 5.0 * math.hypot(stance[0], stance[1]) + 5.0 * max(0.0, stance[2] - 0.25)

    def scores(self, direction: str, forces, knots, delays=(0,)) -> list:
        """The objective of every (force, delay) pair, forces first."""
        offs = {d: self.offsets(knots, d) for d in delays}
        return [self.objective(direction, f, knots, d, offs[d]) for f in forces for d in delays]


def combine(scores, worst_weight: float) -> float:
    """A candidate's fitness (minimised) from its per-force scores: the mean, plus worst_weight
    times the worst. The worst alone is flat for long (the hardest force falls at the same
    moment whatever the candidate); the mean ranks every force a candidate stands."""
    return sum(scores) / len(scores) + worst_weight * max(scores)


def search(rig: PushRig, direction: str, forces, evaluations: int, seed: int, init=None, sigma0: float = SIGMA0,
           delays=(0,), worst_weight: float = WORST_WEIGHT, seconds: float = math.inf, stop_when_stood: bool = True,
           state: dict | None = None, on_generation=None) -> dict:
    """CMA-ES over the knots for one schedule that stands every force in `forces` (fitness:
    `combine`). Stops when the best stands them all (stop_when_stood), after `evaluations`
    episodes (each candidate costs len(forces) x len(delays)), or after `seconds` (a wall-clock
    budget is not reproducible; an evaluation budget is). `state`, from an earlier call's
    on_generation, resumes a search where it was killed; on_generation(state) is called after
    each generation (its state is plain data, JSON: the fitnesses of every generation, the best so
    far, the counters; cma's strategy is not kept but replayed from its seed and those fitnesses,
    so a resumed search is the uninterrupted one to the bit and its work file holds no code)."""
    import cma

    shape = (len(KNOTS_S), len(DOFS))
    per = len(forces) * len(delays)
    x0 = np.zeros(shape) if init is None else np.asarray(init, dtype=float).reshape(shape)
    # its own generator (the seed's global draws, to the bit), so nothing else in the process changes them
    es = cma.CMAEvolutionStrategy(x0.ravel(), sigma0, {"seed": seed, "bounds": [-BOUND, BOUND], "verbose": -9,
                                                       "randn": np.random.RandomState(seed).randn})
    if state is None:
        sc = rig.scores(direction, forces, x0, delays)
        state = {"format": STATE_FORMAT, "fitness": [], "best": x0.ravel().tolist(), "best_f": combine(sc, worst_weight),
                 "best_scores": list(sc), "generations": 0, "evaluations": per, "seconds": 0.0}
    else:
        check_state(state, len(x0.ravel()))
        for fs in state["fitness"]:  # the strategy where it was: the same asks, told the same fitnesses
            es.tell(es.ask(), fs)
    t0, s0 = time.time(), state["seconds"]
    with ThreadPoolExecutor(rig.threads) as pool:
        while not es.stop() and state["evaluations"] < evaluations and time.time() - t0 + s0 < seconds:
            if stop_when_stood and max(state["best_scores"]) < STOOD:
                break
            xs = es.ask()
            scs = list(pool.map(lambda x: rig.scores(direction, forces, x.reshape(shape), delays), xs))
            fs = [combine(sc, worst_weight) for sc in scs]
            es.tell(xs, fs)
            state["fitness"].append([float(f) for f in fs])
            i = int(np.argmin(fs))
            if fs[i] < state["best_f"]:
                state["best"], state["best_f"], state["best_scores"] = xs[i].tolist(), fs[i], list(scs[i])
            state["generations"] += 1
            state["evaluations"] += per * len(xs)
            state["seconds"] = round(time.time() - t0 + s0, 1)
            if on_generation:
                on_generation(state)
    sc = state["best_scores"]
    return {"direction": direction, "forces_N": [float(f) for f in forces], "delays_frames": list(delays),
            "seed": seed, "sigma0": sigma0, "worst_weight": worst_weight, "best_objective": round(float(state["best_f"]), 4),
            "stood_per_force": {f"{f:g}": bool(sc[i * len(delays)] < STOOD) for i, f in enumerate(forces)},
            "stood": bool(max(sc) < STOOD), "evaluations": state["evaluations"],
            "generations": state["generations"], "seconds": state["seconds"], "dofs": list(DOFS),
            "knots_s": list(KNOTS_S), "end_s": END_S, "knots_rad": np.asarray(state["best"]).reshape(shape).tolist()}


STATE_FORMAT = "ontogeny-reflex-search-1"
STATE_KEYS = {"format", "fitness", "best", "best_f", "best_scores", "generations", "evaluations", "seconds"}


def check_state(state, n: int) -> None:
    """A search state read back from its work file: ValueError naming the key where it is not one
    this module wrote for a schedule of n knot values."""
    if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
        raise ValueError(f"format: expected {STATE_FORMAT!r}")
    if set(state) != STATE_KEYS:
        raise ValueError(f"expected the keys {', '.join(sorted(STATE_KEYS))}")

    def finite(v) -> bool:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return False
        try:
            return math.isfinite(float(v))
        except OverflowError:  # an integer past double's range
            return False

    def numbers(x, key, length=None):
        if not isinstance(x, list) or (length is not None and len(x) != length) or not all(finite(v) for v in x):
            raise ValueError(f"{key}: expected a list of {length or 'some'} finite numbers")

    numbers(state["best"], "best", n)
    numbers(state["best_scores"], "best_scores")
    if not isinstance(state["fitness"], list):
        raise ValueError("fitness: expected a list of generations")
    for g, fs in enumerate(state["fitness"]):
        numbers(fs, f"fitness[{g}]")
    for key in ("generations", "evaluations"):
        if not isinstance(state[key], int) or isinstance(state[key], bool) or state[key] < 0:
            raise ValueError(f"{key}: expected a whole number >= 0")
    if state["generations"] != len(state["fitness"]):
        raise ValueError("generations: expected the count of fitness rows")
    for key in ("best_f", "seconds"):
        if not finite(state[key]):
            raise ValueError(f"{key}: expected a finite number")


def load_schedule(path: Path) -> np.ndarray:
    """A search result's knots (the JSON `search` writes), checked against this module's shape."""
    import json

    doc = json.loads(Path(path).read_text())
    knots = np.asarray(doc.get("knots_rad"), dtype=float)
    if knots.shape != (len(KNOTS_S), len(DOFS)):
        raise ValueError(f"{path}: knots_rad: expected {len(KNOTS_S)} rows of {len(DOFS)} numbers, got shape {knots.shape}")
    return knots
