"""The stepper's search (issue 25): a controller in runtime_c's episode with the stepper after its
network (`StepRig`), random pushes of `ontogeny robustness --random`'s law (`draws`), and CMA-ES
over the stepper's parameters, one generation at a time (`StepSearch`). `ontogeny step-train`
(ontogeny.recovery.step_train) runs it on a trained controller; a spec's stepper module
(optimizer = "stepper", ontogeny.train.trainer) runs it after the network modules.

A `StepRig` is a controller in runtime_c's ont_offset episode (the harness's loop, operation
for operation) with the stepper run after the network on every control frame
(ont_offset_episode_step: runtime_c/ont_step.c, the text every generated controller with a
`step` section carries), so a verdict here is the harness's verdict for the controller made.

The search (after Wang, Fleet and Hertzmann 2010): every candidate of a generation meets the
same draws, so the ranking is fair within it and the optimum is robust rather than tuned to one
push. A candidate's objective (minimised) is the mean over its pushes of -(seconds from the
onset to the fall of the body, at most the window), -10 more for a push stood (`objective`).
The figure reported is on a fixed validation set of draws that the search never sees.

Falls are judged by the body (the COM below the standing height minus the fall task's com_drop),
as `robustness --random`'s fell_body: a character that steps wide and stands has stood.
"""

from __future__ import annotations

import ctypes as ct
import functools
import math
import threading
from pathlib import Path

import numpy as np

from ontogeny.core import controller, model, network, runtime, stepper
from ontogeny.train.controller_task import tasks as controller_tasks

# s after the onset a training push is judged on: a stepper that steps for a few seconds and
# falls when it stops has not stood (with 3 s, and 6, searches found exactly that)
WINDOW_S = 10.0
STOOD_BONUS = 10.0
IMPULSE_BINS = tuple((10.0 * k, 10.0 * (k + 1)) for k in range(8))  # N·s, as robustness --random
DURATION_S, ONSET_S, BODIES = (0.05, 0.2), (1.5, 4.0), ("thorax", "pelvis")
# the parameters searched (the others keep the prior's values: the character's constants)
SEARCHED = ("support_front_m", "support_back_m", "support_side_m", "side_near", "authority", "swing_hip_a_rad",
            "swing_knee_a_rad", "swing_ankle_a_rad", "swing_hip_b_rad", "swing_knee_b_rad", "swing_ankle_b_rad",
            "place_d", "place_v", "place_d_side", "place_v_side", "swing_out_rad", "stance_knee_rad",
            "stance_ankle_rad", "torso_kp", "torso_kd_s", "torso_pitch_rad", "ankle_fb_per_m", "hip_fb_per_m",
            "side_fb_per_m", "close_tol_m", "swing_min_s", "swing_s", "swing_max_s", "return_s")
# CMA-ES works on x, p = prior + scale * x (each parameter's scale: about its plausible range)
SCALE = {"support_front_m": 0.02, "support_back_m": 0.02, "support_side_m": 0.02, "side_near": 0.5, "authority": 0.05,
         "swing_hip_a_rad": 0.05, "swing_knee_a_rad": 0.1, "swing_ankle_a_rad": 0.1, "swing_hip_b_rad": 0.05,
         "swing_knee_b_rad": 0.05, "swing_ankle_b_rad": 0.05, "place_d": 0.1, "place_v": 0.05, "place_d_side": 0.1,
         "place_v_side": 0.05, "swing_out_rad": 0.03, "stance_knee_rad": 0.05, "stance_ankle_rad": 0.05,
         "torso_kp": 0.2, "torso_kd_s": 0.02, "torso_pitch_rad": 0.02, "ankle_fb_per_m": 0.3, "hip_fb_per_m": 0.3,
         "side_fb_per_m": 0.3, "close_tol_m": 0.03, "swing_min_s": 0.02, "swing_s": 0.02, "swing_max_s": 0.05,
         "return_s": 0.2}
# (the scales are small: the prior stands; a swing 0.05 s shorter falls from most pushes it stood)
OFFSET_ERRORS = {-1: "out of memory", -2: "a perturbation that changes the model", -4: "a network that is not one "
                 "output per DoF"}


def draws(n: int, seed: int, max_impulse: float = 80.0, min_impulse: float = 0.0) -> list[dict]:
    """n pushes of robustness --random's law (the impulse stratified over the bins from
    min_impulse to max_impulse), from numpy's PCG64 with this seed."""
    bins = [b for b in IMPULSE_BINS if min_impulse <= b[0] < max_impulse]
    rng = np.random.Generator(np.random.PCG64(seed))
    u = rng.random((n, 5))
    out = []
    for k in range(n):
        lo, hi = bins[k % len(bins)]
        impulse = lo + (min(hi, max_impulse) - lo) * float(u[k, 0])
        duration = DURATION_S[0] + (DURATION_S[1] - DURATION_S[0]) * float(u[k, 2])
        out.append({"impulse_Ns": impulse, "angle_deg": 360.0 * float(u[k, 1]), "duration_s": duration,
                    "force_N": impulse / duration, "body": BODIES[int(u[k, 3] * len(BODIES))],
                    "onset_s": ONSET_S[0] + (ONSET_S[1] - ONSET_S[0]) * float(u[k, 4])})
    return out


class StepRig:
    """A controller in runtime_c's episode with the stepper after its network; pushes of any shape."""

    def __init__(self, run, threads: int = 1, ctl: controller.Controller | None = None, roles=None, without=()):
        """run: a run folder or controller.json; or, with ctl (a controller in memory, as the
        trainer builds one from its modules), the controller.json path it stands for. roles: the
        stepper roles its offsets drive (default: the controller's step section's outputs, as
        its generated C drives them; all of stepper.ROLES for a controller without one). without:
        modules masked off (their links out of the network, network.masked: as the harness's
        --without, to the bit; runtime_c's step episodes take no mask)."""
        path = Path(run)
        if ctl is None and path.is_dir():
            path = path / "controller.json"
        self.path = path
        self.ctl = ctl if ctl is not None else controller.load(path)
        tasks = controller_tasks(self.ctl, path)
        self.lib = runtime.lib()
        self.sim = runtime.Simulator(tasks.model, passive_springs=tasks.passive_springs)
        if tasks.motor_layer is not None:
            from ontogeny.core.motor_layer import MotorLayer

            self.sim.set_motor(MotorLayer.load(tasks.motor_layer))
        missing = [n for n in stepper.READS if n not in [i["name"] for i in self.ctl.inputs]]
        if missing:
            raise ValueError(f"{path}: key 'inputs': no {missing[0]!r} (the stepper reads {', '.join(stepper.READS)})")
        self.names = self.ctl.output_names
        self.control_hz = float(self.ctl.control_hz)
        self.main, self.fall = tasks.task, tasks.fall
        self.fall.fail = ["com_low"]  # a fall of the body (the harness's feet_apart would fell a wide stand)
        net = self.ctl.net
        if without:
            net = network.masked(net, self.ctl.mask_of(self.ctl.module_names) & ~self.ctl.mask_of(without))
        self.net = runtime.NetHandle(net)
        self.standing_com_height = float(self.sim.standing_com_height)
        self._model = (tasks.model, tasks.passive_springs)
        if roles is None:
            roles = self.ctl.step["outputs"] if getattr(self.ctl, "step", None) else stepper.ROLES
        self.joint = stepper.joints({"outputs": list(roles)}, self.names)
        self.threads = threads
        self.evaluations = 0
        self._count = threading.Lock()
        self._tasks: dict = {}

    @functools.cached_property
    def mass_kg(self) -> float:
        """The character's mass (MuJoCo's total of the model's bodies): for the cost of transport,
        read once when asked (a search never asks)."""
        import mujoco  # loaded already: the runtime's library needs it

        path, springs = self._model
        return float(mujoco.mj_getTotalmass(model.load(path, passive_springs=springs)))

    def _task_pair(self, duration_s: float):
        key = round(duration_s, 6)
        if key not in self._tasks:
            self.main.duration_s = self.fall.duration_s = key
            self._tasks[key] = (self.main.to_struct(self.names, self.sim.rest, self.sim.timestep),
                                self.fall.to_struct(self.names, self.sim.rest, self.sim.timestep))
        return self._tasks[key]

    def perturb(self, d) -> runtime.PerturbStruct:
        """The episode's perturbation: a draw of `draws` (a dict), or a PerturbStruct as
        ontogeny.train.perturb draws them for a spec's pushes (used as it is)."""
        if isinstance(d, runtime.PerturbStruct):
            return d
        p = runtime.PerturbStruct()
        p.npush, p.mass_scale, p.friction_scale = 0 if d is None else 1, 1.0, 1.0
        if d is not None:
            q = p.push[0]
            q.body = self.sim.body_id(d["body"])
            q.start, q.end = d["onset_s"], d["onset_s"] + d["duration_s"]
            a = math.radians(d["angle_deg"])
            q.force[0], q.force[1], q.force[2] = d["force_N"] * math.cos(a), d["force_N"] * math.sin(a), 0.0
        return p

    def run(self, p, d: dict | None, window_s: float = WINDOW_S, duration_s: float | None = None,
            trace: bool = False, stop_on_fall: bool = True, commands=(), offset_trace: bool = False):
        """(fell: the body, fall time s or None, steps taken, step trace or None) of one episode
        from rest with the stepper of parameter vector p (None: no stepper), pushed by draw d,
        under a schedule of commands ((from s, forward, left m/s): runtime.step_config). With
        offset_trace, a fifth item: ont_offset.h's trace per control frame (ONT_OFFSET_TRACE
        columns: [0] time s, [4], [5] the soles' heights, [7:11] their world x, y, [11], [12] the
        root's COM world x, y; NaN rows after a stop on a fall)."""
        dur = duration_s if duration_s is not None else onset_of(d) + window_s
        task, fall = self._task_pair(dur)
        pert = self.perturb(d)
        cfg = runtime.step_config(p, self.joint, self.control_hz, commands) if p is not None else None
        nframe = -(-task.nstep // task.control_every)
        tr = np.zeros((nframe, runtime.STEP_TRACE)) if trace else None
        ot = np.full((nframe, runtime.OFFSET_TRACE), np.nan) if offset_trace else None
        step, taken = ct.c_int(-1), ct.c_int(0)
        dp = ct.POINTER(ct.c_double)
        r = self.lib.ont_offset_episode_step(self.sim._ptr, ct.byref(task), ct.byref(fall), ct.byref(self.net.struct),
                                             ct.byref(pert), None, 0, ct.byref(cfg) if cfg is not None else None,
                                             int(stop_on_fall), ct.byref(step), None,
                                             ot.ctypes.data_as(dp) if offset_trace else None,
                                             tr.ctypes.data_as(dp) if trace else None, ct.byref(taken))
        if r < 0:
            raise RuntimeError(f"ont_offset_episode_step refused ({r}: {OFFSET_ERRORS.get(r, 'unknown')})")
        with self._count:
            self.evaluations += 1
        out = bool(r), (step.value * self.sim.timestep if r else None), taken.value, tr
        return out + (ot,) if offset_trace else out

    def objective(self, p, d, window_s: float = WINDOW_S, duration_s: float | None = None) -> float:
        """Minimised: -(s from the onset to the fall, at most the window), -STOOD_BONUS more for
        a push stood. The window: window_s after the onset, or up to duration_s when given."""
        fell, t_fall, _, _ = self.run(p, d, window_s, duration_s)
        onset = onset_of(d)
        window = window_s if duration_s is None else duration_s - onset
        if fell:
            return -min(window, max(0.0, t_fall - onset))
        return -window - STOOD_BONUS


def onset_of(d) -> float:
    """When a draw's (first) push starts: a `draws` dict, a PerturbStruct, or None (no push)."""
    if d is None:
        return 0.0
    if isinstance(d, runtime.PerturbStruct):
        return float(d.push[0].start) if d.npush else 0.0
    return d["onset_s"]


def params_of(x, prior: dict, searched=SEARCHED, scale=SCALE) -> list:
    """The full parameter vector of a search point x (searched's order: p = prior + scale * x),
    clipped to PARAMS' bounds, each swing's latest touchdown no earlier than its first."""
    p = dict(prior)
    for name, v in zip(searched, x):
        p[name] = prior[name] + scale[name] * float(v)
    for name, lo, hi, _d, _doc in stepper.PARAMS:
        p[name] = min(hi, max(lo, p[name]))
    for gait in ("", "walk_"):
        p[gait + "swing_max_s"] = max(p[gait + "swing_max_s"], p[gait + "swing_min_s"])
    return [p[n] for n in stepper.PARAM_NAMES]


def prior_of(rig: StepRig) -> dict:
    """The prior: PARAMS' defaults, the character's standing COM height."""
    prior = dict(stepper.DEFAULTS)
    prior["com_height_m"] = rig.standing_com_height
    return prior


def stood(rig: StepRig, p, ds, window_s: float, pool, duration_s: float | None = None) -> list:
    return list(pool.map(lambda d: not rig.run(p, d, window_s, duration_s)[0], ds))


class ParamSearch:
    """CMA-ES over n of the stepper's parameters from x = 0 (the prior), with its state as plain
    data: every generation's told objectives, the best, the history (`snapshot`). Built from a
    snapshot, CMA-ES replays its generations (its own arithmetic only, no episodes) and stands
    where it stood, bit for bit, so a killed training resumes to the same controller. StepSearch
    and walk_search.WalkSearch say what a generation and a validation are."""

    def __init__(self, n: int, seed: int, popsize: int, sigma0: float, snapshot: dict | None = None):
        import cma

        self.es = cma.CMAEvolutionStrategy(np.zeros(n), sigma0, {"seed": seed, "popsize": popsize, "verbose": -9,
                                                                 "bounds": [-4.0, 4.0],
                                                                 "randn": np.random.RandomState(seed).randn})
        self.told: list = []  # every generation's objectives, in ask order
        self.history: list = []
        self.best: dict | None = None
        for fs in (snapshot or {}).get("told", []):
            self.es.tell(self.es.ask(), [float(f) for f in fs])
            self.told.append([float(f) for f in fs])
        if snapshot:
            self.best, self.history = snapshot["best"], list(snapshot["history"])

    def tell(self, xs, fs: list) -> list:
        self.es.tell(xs, fs)
        self.told.append(fs)
        return fs

    def mean(self):
        return self.es.result.xfavorite  # the distribution's mean

    def snapshot(self) -> dict:
        return {"told": [list(f) for f in self.told], "best": self.best, "history": list(self.history)}


class StepSearch(ParamSearch):
    """CMA-ES over SEARCHED, one generation at a time, and the best by validation survival.

    x is the search point (p = prior + SCALE * x, params_of); each generation asks the
    distribution for popsize points, scores each by its mean objective on that generation's
    draws and tells CMA-ES. `validate` runs the distribution's mean on the validation draws and
    keeps it when it stands more than the best so far. Its state: ParamSearch's snapshot."""

    def __init__(self, rig: StepRig, seed: int, popsize: int = 10, sigma0: float = 1.0, snapshot: dict | None = None):
        super().__init__(len(SEARCHED), seed, popsize, sigma0, snapshot)  # best: {"x", "validation_stood", "generation"}
        self.rig = rig
        self.prior = prior_of(rig)

    def params(self, x) -> list:
        return params_of(x, self.prior)

    def validate(self, x, validation: list, generation: int, pool, window_s: float = WINDOW_S,
                 duration_s: float | None = None) -> int:
        """x's survival on the validation draws; kept as the best when it beats it (the first always)."""
        v = int(sum(stood(self.rig, self.params(x), validation, window_s, pool, duration_s)))
        if self.best is None or v > self.best["validation_stood"]:
            self.best = {"x": np.asarray(x, dtype=float).tolist(), "validation_stood": v, "generation": generation}
        return v

    def generation(self, ds: list, pool, window_s: float = WINDOW_S, duration_s: float | None = None) -> list:
        """One generation on the draws ds: every candidate's mean objective (minimised), told."""
        xs = self.es.ask()
        fs = list(pool.map(lambda x: float(np.mean([self.rig.objective(self.params(x), d, window_s, duration_s)
                                                    for d in ds])), xs))
        return self.tell(xs, fs)
