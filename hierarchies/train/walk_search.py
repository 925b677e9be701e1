"""Walking's search (issue 26): CMA-ES over the stepper's walk_ parameters (its walking gait,
ontogeny.core.stepper.GAIT's copies, and the stride and lean per m/s commanded) on a controller
that already steps, under commands drawn per episode and changed within it.

The stepper's recovery parameters (the command 0, 0) are left as they are: a walking module is
searched on a stepping one, which stays what it was, as every lower module of the hierarchy
does. The prior is that stepping's own gait (each walk_ copy starts at the parameter it copies):
a stable march in place, which the search turns into a walk (prior_of).

An episode (`WalkRig.run`, runtime_c's step episode with a schedule of commands): from rest,
stand until COMMAND_AT_S, then the first command, at COMMAND_AT_S + SEGMENT_S the second (each
drawn by `commands`); each is measured over its segment after SETTLE_S (the harness's
HS_COMMAND_SETTLE_S): the COM's mean velocity in the heading frame (the sensed vel_forward and
vel_left, averaged) and the heading's turn rate (the pelvis's yaw, unwrapped, from the segment's
start to its end) against the command. The objective (minimised) is the mean over a
candidate's episodes of

    |v_f - forward| + |v_l - left| + TURN_WEIGHT |w - turn| per segment, averaged    (tracking)
    + SLIP_WEIGHT x the soles' slip per step (m; a sole flat on the floor, below CONTACT_M, on two ticks in a row,
      its travel along the floor: the exploit Wang, Fleet and Hertzmann's optimiser found)

and a fall (of the body, as the stepper's search judges it) scores FALL + FALL x the share of
the episode it did not stand. The figure reported is on a fixed validation set of draws that
the search never sees.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ontogeny.core import checks, controller, stepper
from ontogeny.train import step_search
from ontogeny.train.step_search import SCALE as STEP_SCALE
from ontogeny.train.step_search import StepRig

COMMAND_AT_S, SEGMENT_S, SETTLE_S = 0.5, 6.0, 2.0
DURATION_S = COMMAND_AT_S + 2 * SEGMENT_S
FORWARD_MPS, LEFT_MPS, SIDE_SHARE = (-0.4, 1.2), (-0.3, 0.3), 0.3  # the command law (`commands`)
TURN_RADPS, TURN_SHARE = (-1.0, 1.0), 0.4
FALL, SLIP_WEIGHT = 10.0, 5.0
TURN_WEIGHT = 0.5  # per rad/s of turn-rate error: a 1 m stride's worth of heading error is 1 rad
CONTACT_M = 0.01  # a sole below this height is flat on the floor: its travel there is slip
SETTLED_S = 1.0  # slip and the soles' travel count from here
# the parameters searched: every walk_ one; CMA-ES works on x, p = prior + scale * x
SEARCHED = tuple(n for n in stepper.PARAM_NAMES if n.startswith("walk_"))
SCALE = {**{f"walk_{n}": STEP_SCALE[n] for n in stepper.GAIT}, "walk_lean_per_mps": 0.03,
         "walk_place_per_mps": 0.1, "walk_place_side_per_mps": 0.1, "walk_accel_mps2": 0.1, "walk_turn_s": 0.03}


def commands(n: int, seed: int) -> list[list[tuple]]:
    """n episodes' schedules, from numpy's PCG64 with this seed: [(from s, forward, left, turn),
    x2], forward uniform on FORWARD_MPS; left 0, or (SIDE_SHARE of them) uniform on LEFT_MPS;
    turn 0, or (TURN_SHARE of them) uniform on TURN_RADPS."""
    rng = np.random.Generator(np.random.PCG64(seed))
    u = rng.random((n, 2, 5))
    out = []
    for k in range(n):
        sched = []
        for j in range(2):
            fwd = FORWARD_MPS[0] + (FORWARD_MPS[1] - FORWARD_MPS[0]) * float(u[k, j, 0])
            left = LEFT_MPS[0] + (LEFT_MPS[1] - LEFT_MPS[0]) * float(u[k, j, 2]) if u[k, j, 1] < SIDE_SHARE else 0.0
            turn = TURN_RADPS[0] + (TURN_RADPS[1] - TURN_RADPS[0]) * float(u[k, j, 4]) if u[k, j, 3] < TURN_SHARE else 0.0
            sched.append((COMMAND_AT_S + j * SEGMENT_S, fwd, left, turn))
        out.append(sched)
    return out


def prior_of(rig: StepRig, start: dict | None = None) -> dict:
    """The walk search's prior: the controller's step parameters, each walk_ copy of GAIT at the
    value it copies (the stepping's gait), the per-m/s terms at their defaults; or, given start
    (step parameters of a gait found before: {name: value}), its walk_ values where it has them."""
    if rig.ctl.step is None:
        raise ValueError(f"{rig.path}: key 'step': the controller has no stepper; walking is searched on one that steps "
                         "(ontogeny step-train, or a spec's stepper module)")
    prior = dict(stepper.DEFAULTS)
    prior.update(rig.ctl.step["params"])
    for n in stepper.GAIT:
        prior["walk_" + n] = prior[n]
    # but the stance leg's feedback on the capture point off: walking, the capture point is the
    # commanded velocity's (cmd / omega behind the COM when standing still), and the standing
    # gains on it brake the walk (a march in place from every command tried)
    prior["walk_ankle_fb_per_m"] = prior["walk_hip_fb_per_m"] = 0.0
    prior.update({n: float(v) for n, v in (start or {}).items() if n in SEARCHED})
    return prior


def gait_of(path, err=ValueError, what: str = "--start ") -> dict:
    """The walk_ parameters of a gait found before (a search's start): a walk_train.json
    record's best, or a controller (a run folder or its controller.json) whose step section has
    them. A refusal starts with `what` (the option or the spec file and key that gave the path),
    then names the file."""
    path = Path(path)
    if path.is_dir():
        path = path / "controller.json"
    if not path.is_file():
        raise err(f"{what}{path}: no such file; expected a walk_train.json record, a controller.json or its run folder")
    if path.name != "controller.json":
        doc = checks.read_json(path, err, "expected a walk_train.json record")
        params = doc.get("best", {}).get("params") if isinstance(doc, dict) and isinstance(doc.get("best"), dict) else None
        if not isinstance(params, dict):
            raise err(f"{what}{path}: key 'best.params' is missing; expected a walk_train.json record")
    else:
        try:
            params = (controller.load(path).step or {}).get("params", {})
        except ValueError as exc:
            raise err(f"{what}{path}: {checks.show(str(exc), 300)}") from None
    gait = {n: v for n, v in params.items() if n in SEARCHED}
    if not gait or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                           for v in gait.values()):
        raise err(f"{what}{path}: no walking gait (walk_ parameters, finite numbers) in it")
    return {n: float(v) for n, v in gait.items()}


def params_of(x, prior: dict) -> list:
    """The full parameter vector of a search point x (SEARCHED' order), clipped to PARAMS' bounds."""
    return step_search.params_of(x, prior, SEARCHED, SCALE)


def measure(rig: StepRig, p, schedule, duration_s: float = DURATION_S) -> dict:
    """One walking episode: {fell, fall_s, steps, segments: [(forward, left, turn, v_f, v_l, w)
    (the command, then the heading-frame velocity and the turn rate measured) or None if it
    fell before the segment's end], segment_work: [(the joints' mechanical work J, the length of
    the COM's path over the floor, and from where it started to where it ended, m) over each
    segment's measured part, or None], slip_m (the soles' travel in contact: path length, the
    rocking of a sole site included), slip_per_step_m, soles_moved_m (the farther sole's distance
    from where it was at SETTLED_S)}."""
    schedule = [tuple(c) + (0.0,) * (4 - len(c)) for c in schedule]  # (from s, forward, left[, turn: 0])
    fell, t_fall, taken, _tr, trace = rig.run(p, None, duration_s=duration_s, commands=schedule, stop_on_fall=True,
                                              offset_trace=True)
    t = trace[:, 0]
    yaw = np.unwrap(np.nan_to_num(trace[:, 16]))
    segs, work = [], []
    for k, (t0, fwd, left, turn) in enumerate(schedule):
        t1 = schedule[k + 1][0] if k + 1 < len(schedule) else duration_s
        sel = np.flatnonzero((t >= t0 + SETTLE_S) & (t < t1) & ~np.isnan(t))
        if fell and t_fall < t1 or len(sel) < 2:
            segs.append(None)
            work.append(None)
            continue
        a, b = sel[0], sel[-1]
        path = float(np.sum(np.hypot(np.diff(trace[a:b + 1, 11]), np.diff(trace[a:b + 1, 12]))))  # a curve's whole length
        chord = float(np.hypot(trace[b, 11] - trace[a, 11], trace[b, 12] - trace[a, 12]))
        work.append((float(trace[b, 17] - trace[a, 17]), path, chord))
        segs.append((fwd, left, turn, float(np.mean(trace[sel, 14])), float(np.mean(trace[sel, 15])),
                     (yaw[b] - yaw[a]) / (t[b] - t[a])))
    slip = slip_of(trace)
    ok = ~np.isnan(trace[:, 0]) & (trace[:, 0] >= SETTLED_S)
    first, last = (np.flatnonzero(ok)[[0, -1]] if ok.any() else (0, 0))
    moved = max(float(np.hypot(trace[last, x] - trace[first, x], trace[last, y] - trace[first, y]))
                for x, y in ((7, 8), (9, 10)))
    return {"fell": fell, "fall_s": t_fall, "steps": taken, "segments": segs, "segment_work": work, "slip_m": slip,
            "slip_per_step_m": slip / max(taken, 1), "soles_moved_m": moved}


def slip_of(trace) -> float:
    """The soles' slip in an offset trace, m: a sole flat on the floor (below CONTACT_M) on two
    ticks in a row, its travel (world x, y), from SETTLED_S (the rest keyframe's soles settle
    onto the floor, about 1 cm, before it)."""
    ok = ~np.isnan(trace[:, 0]) & (trace[:, 0] >= SETTLED_S)
    slip = 0.0
    for h, xy in ((4, (7, 8)), (5, (9, 10))):
        down = ok & (trace[:, h] < CONTACT_M)
        both = down[1:] & down[:-1]
        d = np.hypot(np.diff(trace[:, xy[0]]), np.diff(trace[:, xy[1]]))
        slip += float(np.sum(d[both]))
    return slip


def objective(rig: StepRig, p, schedule, duration_s: float = DURATION_S) -> float:
    """Minimised: tracking error (the segments' mean) + SLIP_WEIGHT x slip per step; a fall:
    FALL + FALL x the share of the episode not stood."""
    m = measure(rig, p, schedule, duration_s)
    if m["fell"]:
        return FALL + FALL * (1.0 - max(0.0, m["fall_s"]) / duration_s)
    err = [abs(vf - f) + abs(vl - lf) + TURN_WEIGHT * abs(w - tn) for f, lf, tn, vf, vl, w in m["segments"]]
    return float(np.mean(err)) + SLIP_WEIGHT * m["slip_per_step_m"]


class WalkSearch(step_search.ParamSearch):
    """CMA-ES over SEARCHED, one generation at a time, and the best by the validation objective.
    As step_search.StepSearch: every candidate of a generation meets the same schedules; the
    distribution's mean is validated every few generations on held-out schedules and kept when
    its mean objective is the lowest so far (the prior first). Its state: ParamSearch's snapshot."""

    searched, scale = SEARCHED, SCALE  # (a subclass searches other parameters on other episodes: stop_search)

    def __init__(self, rig: StepRig, seed: int, popsize: int = 12, sigma0: float = 1.0, snapshot: dict | None = None,
                 start: dict | None = None):
        super().__init__(len(self.searched), seed, popsize, sigma0, snapshot)  # best: {"x", "validation_objective", "generation"}
        self.rig = rig
        self.prior = self.prior_of(rig, start)

    def prior_of(self, rig: StepRig, start: dict | None) -> dict:
        return prior_of(rig, start)

    def objective(self, p, episode) -> float:
        """One episode's objective (minimised) for parameter vector p."""
        return objective(self.rig, p, episode)

    def params(self, x) -> list:
        return step_search.params_of(x, self.prior, self.searched, self.scale)

    def score(self, x, episodes: list, pool) -> float:
        p = self.params(x)
        return float(np.mean(list(pool.map(lambda e: self.objective(p, e), episodes))))

    def validate(self, x, validation: list, generation: int, pool) -> float:
        v = self.score(x, validation, pool)
        if self.best is None or v < self.best["validation_objective"]:
            self.best = {"x": np.asarray(x, dtype=float).tolist(), "validation_objective": v, "generation": generation}
        return v

    def generation(self, schedules: list, pool) -> list:
        xs = self.es.ask()
        fs = list(pool.map(lambda x: float(np.mean([self.objective(self.params(x), s) for s in schedules])), xs))
        return self.tell(xs, fs)


draws = commands  # a search's episodes (walk_train.search's kind)


def make_search(rig: StepRig, seed: int, popsize: int, sigma0: float, start: dict | None = None) -> WalkSearch:
    return WalkSearch(rig, seed, popsize, sigma0, start=start)


def report(rig: StepRig, p, schedules: list, pool) -> dict:
    """Tracking on schedules: per segment (forward, left, turn, v_f, v_l, w), falls, slip; the means."""
    ms = list(pool.map(lambda s: measure(rig, p, s), schedules))
    segs = [s for m in ms for s in m["segments"] if s is not None]
    err_f = [abs(vf - f) for f, _l, _t, vf, _vl, _w in segs]
    err_l = [abs(vl - lf) for _f, lf, _t, _vf, vl, _w in segs]
    err_t = [abs(w - tn) for _f, _l, tn, _vf, _vl, w in segs]
    return {"episodes": len(ms), "fell": sum(m["fell"] for m in ms), "segments": [list(s) for s in segs],
            "forward_error_mean_mps": float(np.mean(err_f)) if segs else math.nan,
            "left_error_mean_mps": float(np.mean(err_l)) if segs else math.nan,
            "turn_error_mean_radps": float(np.mean(err_t)) if segs else math.nan,
            "slip_per_step_mean_m": float(np.mean([m["slip_per_step_m"] for m in ms if not m["fell"]] or [math.nan])),
            "steps_mean": float(np.mean([m["steps"] for m in ms]))}
