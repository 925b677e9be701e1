"""The step reflex (issue 15): recorded stepping motions, played when a push is felt.

A memoryless network cannot sequence "shift the weight, lift, place"; this is the state it
lacks. A reflex is a list of schedules, each a direction (forward, backward, left, right of the
heading), a threshold and offsets on some outputs' target angles over the first END seconds:

  - **Detector.** Every control frame, the jump of the sensed COM velocity along the heading
    since the last frame (dv = the inputs vel_forward and vel_left times their scale, minus the
    last frame's; m/s) is compared with each schedule's threshold along its direction. A
    schedule fires when its jump is over its threshold, the body was quiet the frame before
    (both components of the last jump under `quiet`), the reflex has been armed for `arm_s`
    seconds since init (the first frames settle from the rest pose) and no schedule is playing.
    Among those over their thresholds the one with the largest threshold fires (a larger step
    for a harder push in the same direction); ties go to the first listed.
    A push of F newtons on the character's M kilograms jumps the velocity by about F / M / control_hz
    each frame it lasts (300 N on 75 kg at 100 Hz: 0.04 m/s), so the threshold picks the pushes
    a schedule was made for; a standing character's own jumps are under 1e-3 m/s.
  - **Player.** From the frame it fires (phase 1) the schedule adds, on each output it names,
    the offset interpolated linearly between its knots at t = phase / control_hz seconds (0 at
    t = 0 and from end_s on), to the network's target, then clamps the sum to the joint range.
    It stops at end_s; the detector is armed again arm_s later (the steps' own landings jump the
    velocity too, and must not fire another schedule).
  - **Faults.** A control step with a bad status (NaN or infinite input, overflow) resets the
    reflex: it stops playing and is armed again arm_s after the next good frame.

`ontogeny reflex-train BASE OUT` makes the schedules and their thresholds from a controller
(ontogeny.recovery.reflex_train: CMA-ES over the knots in the harness's loop, ontogeny.recovery.reflex_search);
`python -m ontogeny.recovery.reflex_build` appends schedules made by hand or by
`docs/push-feasibility/probe.py search` to a controller. This file is the Python reference of the
detector and the player; the generated C (ontogeny.generator.templates_reflex) does the same
operations in the same order, and tests/test_reflex.py checks the two agree to the last bit.
"""

from __future__ import annotations

import copy
import math

from ontogeny.core import checks

DIRECTIONS = {"forward": (0, 1.0), "backward": (0, -1.0), "left": (1, 1.0), "right": (1, -1.0)}
KEYS = {"arm_s", "quiet", "schedules"}
SCHEDULE_KEYS = {"direction", "threshold", "knots_s", "end_s", "outputs", "offsets_rad", "source"}
MAX_SCHEDULES = 32  # reflex-train makes up to max_bands (8) in each of 4 directions
MAX_KNOTS = 64
ARM_S, QUIET = 1.0, 0.01


class ReflexError(ValueError):
    """A reflex that cannot be built or a reflex key that is malformed; names file and key."""


def parse(doc, outputs: list, path, error=ReflexError, where: str = "reflex") -> dict:
    """Validate a controller's `reflex` object against its outputs; the same object, checked."""
    E = error
    checks.mapping(doc, E, path, where)
    checks.known_keys(doc, KEYS, E, path, where + ".")
    names = [o["name"] for o in outputs]
    checks.number(checks.required(doc, "arm_s", E, path, where + "."), E, path, where + ".arm_s", lo=0.0, hi=3600.0)
    checks.number(checks.required(doc, "quiet", E, path, where + "."), E, path, where + ".quiet", lo=0.0, lo_open=True,
                  hi=100.0)
    scheds = checks.array(checks.required(doc, "schedules", E, path, where + "."), E, path, where + ".schedules",
                          lo=1, hi=MAX_SCHEDULES)
    for i, s in enumerate(scheds):
        w = f"{where}.schedules[{i}]"
        checks.mapping(s, E, path, w)
        checks.known_keys(s, SCHEDULE_KEYS, E, path, w + ".")
        d = checks.required(s, "direction", E, path, w + ".")
        if d not in DIRECTIONS:
            checks.refuse(E, path, w + ".direction", "one of " + ", ".join(DIRECTIONS), d)
        checks.number(checks.required(s, "threshold", E, path, w + "."), E, path, w + ".threshold", lo=0.0,
                      lo_open=True, hi=100.0)
        knots = checks.array(checks.required(s, "knots_s", E, path, w + "."), E, path, w + ".knots_s", lo=1,
                             hi=MAX_KNOTS)
        last = 0.0
        for k, t in enumerate(knots):
            checks.number(t, E, path, f"{w}.knots_s[{k}]", lo=last, lo_open=True, hi=60.0)
            last = t
        checks.number(checks.required(s, "end_s", E, path, w + "."), E, path, w + ".end_s", lo=last, lo_open=True,
                      hi=60.0)
        outs = checks.array(checks.required(s, "outputs", E, path, w + "."), E, path, w + ".outputs", lo=1,
                            hi=len(names))
        for k, n in enumerate(outs):
            if n not in names:
                checks.refuse(E, path, f"{w}.outputs[{k}]", "the name of one of the controller's outputs", n)
        checks.unique(outs, E, path, w + ".outputs")
        rows = checks.array(checks.required(s, "offsets_rad", E, path, w + "."), E, path, w + ".offsets_rad",
                            lo=len(knots), hi=len(knots), what=f"a list of {len(knots)} rows (one per knot)")
        for k, row in enumerate(rows):
            checks.array(row, E, path, f"{w}.offsets_rad[{k}]", lo=len(outs), hi=len(outs),
                         what=f"a list of {len(outs)} numbers (one per output)")
            for j, v in enumerate(row):
                checks.number(v, E, path, f"{w}.offsets_rad[{k}][{j}]", lo=-2 * math.pi, hi=2 * math.pi)
        if "source" in s:
            checks.printable(s["source"], E, path, w + ".source", max_bytes=1024)
    # the detector plays the largest threshold over the jump: a second schedule of one direction and
    # threshold could never fire
    checks.unique([(s["direction"], float(s["threshold"])) for s in scheds], E, path, where + ".schedules",
                  what="schedules of distinct (direction, threshold): the second of two alike never fires")
    return doc


def table(reflex: dict, output_names: list) -> list:
    """Per schedule: (axis, sign, threshold, times [0, knots..., end], values[time][joint] with
    0 at both ends and 0 on joints it does not drive, used[joint])."""
    out = []
    for s in reflex["schedules"]:
        axis, sign = DIRECTIONS[s["direction"]]
        cols = [s["outputs"].index(n) if n in s["outputs"] else -1 for n in output_names]
        times = [0.0, *map(float, s["knots_s"]), float(s["end_s"])]
        rows = [[0.0] * len(output_names)]
        rows += [[float(r[c]) if c >= 0 else 0.0 for c in cols] for r in s["offsets_rad"]]
        rows.append([0.0] * len(output_names))
        out.append((axis, sign, float(s["threshold"]), times, rows, [c >= 0 for c in cols]))
    return out


class Player:
    """The reference detector and player (the generated <prefix>_reflex_frame, operation for
    operation, in double): frame(vel_forward_mps, vel_left_mps, target, lo, hi) adds the offsets
    to target (a list, changed in place) and returns the schedule playing or -1. fired counts
    the schedules fired since construction (the C state's reflex_fired since <prefix>_init);
    reset(), a bad step's reset, keeps it."""

    def __init__(self, reflex: dict, output_names: list, control_hz: float):
        self.schedules = table(reflex, output_names)
        self.arm_frames = int(math.ceil(float(reflex["arm_s"]) * control_hz - 1e-9))
        self.quiet = float(reflex["quiet"])
        self.control_hz = float(control_hz)
        self.fired = 0
        self.reset()

    def reset(self) -> None:
        """Stopped, not armed (init, or a bad step): the C's <prefix>_reflex_reset; fired is kept."""
        self.frames, self.active, self.phase = 0, -1, 0
        self.prev_vel, self.prev_jump = [0.0, 0.0], math.inf

    def frame(self, vel_forward: float, vel_left: float, target: list, lo, hi) -> int:
        dv = (vel_forward - self.prev_vel[0], vel_left - self.prev_vel[1])
        jump = max(abs(dv[0]), abs(dv[1]))
        if self.frames >= self.arm_frames and self.active < 0 and self.prev_jump < self.quiet:
            pick = -1
            for i, (axis, sign, thr, *_rest) in enumerate(self.schedules):
                if sign * dv[axis] > thr and (pick < 0 or thr > self.schedules[pick][2]):
                    pick = i
            if pick >= 0:
                self.fire(pick)
        self.prev_vel = [vel_forward, vel_left]
        self.prev_jump = jump
        if self.frames < self.arm_frames:
            self.frames += 1
        if self.active < 0:
            return -1
        return self.play(target, lo, hi)

    def fire(self, schedule: int) -> None:
        """Start a schedule on this frame (frame() does, when the detector fires)."""
        self.active, self.phase = schedule, 0
        self.fired += 1

    def play(self, target: list, lo, hi, clamp: bool = True) -> int:
        """The player's half of frame(): the playing schedule's next frame added to target (clamped
        to [lo, hi]); the schedule, or -1 once it has ended."""
        self.phase += 1
        _axis, _sign, _thr, times, rows, used = self.schedules[self.active]
        t = self.phase / self.control_hz
        if t >= times[-1]:  # done: armed again arm_s later (the landing's own jumps must not fire one)
            self.active, self.frames = -1, 0
            return -1
        k = 0
        while times[k + 1] <= t:
            k += 1
        for j, on in enumerate(used):
            if on:
                v0, v1 = rows[k][j], rows[k + 1][j]
                x = target[j] + (v0 + (v1 - v0) * (t - times[k]) / (times[k + 1] - times[k]))
                target[j] = x if not clamp else (lo[j] if x < lo[j] else (hi[j] if x > hi[j] else x))
        return self.active


def with_reflex(ctl, reflex: dict, path="reflex"):
    """A copy of ctl with this reflex (validated against its outputs)."""
    made = copy.deepcopy(ctl)
    made.reflex = parse(copy.deepcopy(reflex), made.outputs, path)
    return made
