"""Stopping's search (issue 26): CMA-ES over the stepper's stop_ parameters (the stop gait,
ontogeny.core.stepper.STOP_GAIT's copies, the stop box, the braking rate) on a controller that
walks, under walks drawn per episode and then the command 0, 0, 0.

Why a search of its own: stopped after a walk, walking's gait marches in place for ever (its
fixed point at zero command: docs/research-notes.md, "A quiet stop, by rule"); four stop rules
set by hand fell or marched. So a stop gait (stop_mode 1) takes over once the command is a
stand, and this searches it on what a stop must do: stand still, soon, in few steps, without a
fall. The recovery's and walking's parameters are left as they are (every record below it
reproduces to the bit); the prior is the recovery's gait (each stop_ copy at the value it copies).

An episode (`measure`, runtime_c's step episode with a schedule of commands): from rest, stand
until COMMAND_AT_S, walk the draw's command (forward, left, turn) for its walk_s, then 0, 0, 0
for AFTER_S. The objective (minimised), per episode:

    STEP_WEIGHT x the steps after the stop beyond STEPS_FREE (at most STEPS_COUNTED of them)
    + LATE_WEIGHT x the steps of the last LATE_S (at most STEPS_COUNTED: how far a march has faded)
    + QUIET_WEIGHT x the seconds from the stop to the stepper's last QUIET (NOT_QUIET if it is
      not quiet at the end)
    + the COM's speed over the last half second (m/s, at most 1)

and a fall scores FALL + FALL x the share of AFTER_S it did not stand: every stop that stands,
marching or not, scores below every fall (a first objective without the bound on the steps
scored a march of 23 steps above a fall, and its search learnt to fall). The figure reported is
on a fixed validation set of draws the search never sees.

Not a stop yet: its best so far stands quiet after some stops and falls in others, where the
march falls in none (docs/walking.md, "Stopping"); no shipped controller has stop_mode 1.
"""

from __future__ import annotations

import math

import numpy as np

from ontogeny.core import stepper
from ontogeny.train import step_search, walk_search
from ontogeny.train.step_search import StepRig

COMMAND_AT_S, WALK_S, AFTER_S = 0.5, (3.0, 5.0), 6.0
FORWARD_MPS, LEFT_MPS, SIDE_SHARE = (-0.4, 1.2), (-0.2, 0.2), 0.2  # the walks stopped from (`stops`)
TURN_RADPS, TURN_SHARE = (-0.6, 0.6), 0.3
FALL, STEP_WEIGHT, STEPS_FREE, STEPS_COUNTED = 12.0, 0.4, 2, 10  # issue 26: standing within 2 steps
QUIET_WEIGHT, NOT_QUIET = 0.2, 3.0  # a stand scores at most 4 + 3 + 3 + 1 = 11 < FALL
END_S = 0.5  # the speed at the end: the COM's mean over this last stretch
LATE_S, LATE_WEIGHT = 3.0, 0.3  # the steps of the last LATE_S: a march's fade, where quiet or not is all or nothing
# the parameters searched: every stop_ one but the switch; CMA-ES works on x, p = prior + scale * x
SEARCHED = tuple(n for n in stepper.PARAM_NAMES if n.startswith("stop_") and n != "stop_mode")
# (wider than the stepper search's: a stop gait lies farther from its prior than a recovery from
# its own; a first search with those scales had not left the falls after 20 generations)
SCALE = {"stop_accel_mps2": 0.5, "stop_support_m": 0.03, "stop_swing_hip_b_rad": 0.1, "stop_place_d": 0.1,
         "stop_place_v": 0.1, "stop_place_d_side": 0.1, "stop_place_v_side": 0.1, "stop_swing_out_rad": 0.05,
         "stop_stance_knee_rad": 0.1, "stop_torso_pitch_rad": 0.05, "stop_close_tol_m": 0.2, "stop_return_s": 0.3,
         "stop_ankle_fb_per_m": 0.3, "stop_hip_fb_per_m": 0.3}
# the prior's own values: a brisk stop (2 m/s^2: 1 m/s in half a second), the box of a stance,
# and no closing step of the stop gait (the soles never end 1 m from their quiet place)
PRIOR = {"stop_mode": 1.0, "stop_accel_mps2": 2.0, "stop_support_m": 0.08, "stop_close_tol_m": 1.0}


def stops(n: int, seed: int) -> list[tuple]:
    """n episodes' walks, from numpy's PCG64 with this seed: (forward, left, turn, walk_s);
    forward uniform on FORWARD_MPS; left 0, or (SIDE_SHARE of them) uniform on LEFT_MPS; turn 0,
    or (TURN_SHARE of them) uniform on TURN_RADPS; walk_s uniform on WALK_S."""
    rng = np.random.Generator(np.random.PCG64(seed))
    u = rng.random((n, 6))
    out = []
    for k in range(n):
        fwd = FORWARD_MPS[0] + (FORWARD_MPS[1] - FORWARD_MPS[0]) * float(u[k, 0])
        left = LEFT_MPS[0] + (LEFT_MPS[1] - LEFT_MPS[0]) * float(u[k, 2]) if u[k, 1] < SIDE_SHARE else 0.0
        turn = TURN_RADPS[0] + (TURN_RADPS[1] - TURN_RADPS[0]) * float(u[k, 4]) if u[k, 3] < TURN_SHARE else 0.0
        out.append((fwd, left, turn, WALK_S[0] + (WALK_S[1] - WALK_S[0]) * float(u[k, 5])))
    return out


def prior_of(rig: StepRig) -> dict:
    """The stop search's prior: the controller's step parameters, stop_mode 1, each stop_ copy
    of STOP_GAIT at the recovery's value (a stop is a recovery from the walk's speed: that gait
    stands pushes of 0.8 m/s; walking's, the prior of a first search, fell in most stops) and
    PRIOR's own values. Refused on a controller that does not walk."""
    if rig.ctl.step is None or not any(n.startswith("walk_") for n in rig.ctl.step["params"]):
        raise ValueError(f"{rig.path}: key 'step.params': the controller does not walk (no walk_ parameters); "
                         "stopping is searched on one that walks (a walker module, or ontogeny walk-train)")
    prior = dict(stepper.DEFAULTS)
    prior.update(rig.ctl.step["params"])
    for n in stepper.STOP_GAIT:
        prior["stop_" + n] = prior[n]
    prior.update(PRIOR)
    return prior


def measure(rig: StepRig, p, draw) -> dict:
    """One stop: {fell, fall_s, stop_s (when 0, 0, 0 was commanded), steps_after (steps started
    from then on; None if it fell), quiet (the stepper QUIET at the end, standing), quiet_s (from
    the stop to the start of that last QUIET), end_speed_mps (the COM's over the last END_S),
    feet_apart_m (the soles at the end), walk (the command walked), slip_m (walk_search's: the
    soles' travel in contact from its SETTLED_S on)}."""
    fwd, left, turn, walk_s = draw
    stop_s = COMMAND_AT_S + walk_s
    schedule = [(COMMAND_AT_S, fwd, left, turn), (stop_s, 0.0, 0.0, 0.0)]
    duration = stop_s + AFTER_S
    fell, t_fall, _taken, tr, ot = rig.run(p, None, duration_s=duration, trace=True, commands=schedule,
                                           stop_on_fall=True, offset_trace=True)
    ni = len(rig.ctl.inputs)
    phase, taken = tr[:, ni + stepper.NOFF], tr[:, ni + stepper.NOFF + 3]
    hz = rig.control_hz
    k0 = min(int(round(stop_s * hz)), tr.shape[0] - 1)
    ok = ~np.isnan(ot[:, 0])
    last = int(np.flatnonzero(ok)[-1])
    busy = np.flatnonzero(phase[:last + 1] != stepper.QUIET)
    quiet = not fell and phase[last] == stepper.QUIET
    tail = ok & (ot[:, 0] >= ot[last, 0] - END_S)
    k_late = max(k0, last - int(round(LATE_S * hz)))
    return {"fell": fell, "fall_s": t_fall, "stop_s": stop_s, "walk": (fwd, left, turn),
            "steps_after": None if fell else int(taken[last] - taken[k0]),
            "steps_late": None if fell else int(taken[last] - taken[k_late]),
            "quiet": bool(quiet), "quiet_s": (max(0.0, (busy[-1] + 1) / hz - stop_s) if len(busy) else 0.0) if quiet else None,
            "end_speed_mps": float(np.hypot(*np.mean(ot[tail][:, 14:16], axis=0))),
            "feet_apart_m": float(np.hypot(ot[last, 7] - ot[last, 9], ot[last, 8] - ot[last, 10])),
            "slip_m": walk_search.slip_of(ot)}


def score(m: dict) -> float:
    """The objective of one measured stop (minimised): the module docstring's."""
    if m["fell"]:
        return FALL + FALL * (1.0 - min(1.0, max(0.0, m["fall_s"] - m["stop_s"]) / AFTER_S))
    n = m["steps_after"]
    quiet = min(QUIET_WEIGHT * m["quiet_s"], NOT_QUIET) if m["quiet"] else NOT_QUIET
    return (STEP_WEIGHT * min(max(0, n - STEPS_FREE), STEPS_COUNTED) + LATE_WEIGHT * min(m["steps_late"], STEPS_COUNTED) +
            quiet + min(m["end_speed_mps"], 1.0))


def objective(rig: StepRig, p, draw) -> float:
    return score(measure(rig, p, draw))


class StopSearch(walk_search.WalkSearch):
    """CMA-ES over SEARCHED, as walk_search.WalkSearch (the same generation, validation and
    snapshot), its episodes stops (`stops`' draws), its prior and objective this module's."""

    searched, scale = SEARCHED, SCALE

    def __init__(self, rig: StepRig, seed: int, popsize: int = 12, sigma0: float = 1.0, snapshot: dict | None = None):
        super().__init__(rig, seed, popsize, sigma0, snapshot)

    def prior_of(self, rig: StepRig, start=None) -> dict:
        return prior_of(rig)

    def objective(self, p, episode) -> float:
        return objective(self.rig, p, episode)


draws = stops  # a search's episodes (walk_train.search's kind)


def make_search(rig: StepRig, seed: int, popsize: int, sigma0: float, start=None) -> StopSearch:
    """StopSearch (no start: its prior is the recovery's gait)."""
    return StopSearch(rig, seed, popsize, sigma0)


def report(rig: StepRig, p, episodes: list, pool) -> dict:
    """Stops on draws: how many fell, were quiet at the end, within STEPS_FREE steps; the steps
    after the stop and the time to quiet (median, of those quiet)."""
    ms = list(pool.map(lambda d: measure(rig, p, d), episodes))
    quiet = [m for m in ms if m["quiet"]]
    return {"episodes": len(ms), "fell": sum(m["fell"] for m in ms), "quiet": len(quiet),
            "within_2_steps": sum(1 for m in quiet if m["steps_after"] <= STEPS_FREE),
            "steps_after": [m["steps_after"] for m in ms],
            "steps_after_median": float(np.median([m["steps_after"] for m in quiet])) if quiet else math.nan,
            "quiet_s_median": float(np.median([m["quiet_s"] for m in quiet])) if quiet else math.nan,
            "end_speed_mps": [m["end_speed_mps"] for m in ms]}
