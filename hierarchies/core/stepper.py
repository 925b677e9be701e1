"""The stepper (issue 25): a closed-loop stepping controller with state, on top of the network.

A state machine whose swing is SIMBICON's (Yin, Loken, van de Panne 2007): a lift, then a
reach, the swing thigh's angle set in the world frame by one balance law on the COM's position
and velocity over the stance foot, and the pelvis held upright by the stance hip. It starts when
the capture point (Pratt et al. 2006) leaves the support box and steps again while it stays out.
It reads only the controller's inputs (READS, each times its scale: the COM and its velocity
from the soles' midpoint, the feet, the sole heights, the pelvis's tilt and spin), so every
engine that fills the sensing runs it, and the network's targets of the eight leg roles (ROLES).
Every good control tick, after the network (and the step reflex, if any):

  - **Sensing.** The capture point xi = c + v / omega, omega = sqrt(G / com_height_m); the soles
    at +-f / 2 of their midpoint; a sole is in contact below contact_height_m, moving slower
    than contact_speed_mps. xi outside the support box (the soles' bounding box grown by
    support_front_m, support_back_m, support_side_m) starts a step.
  - **QUIET / RETURN -> SWING** when armed: across, the near foot (side_near > 0) or the far one
    (a crossing); along, the unloaded foot; only from a stance foot in contact; up to max_steps
    in a row. The targets of that moment are held. Or, xi inside but the soles farther than
    close_tol_m from their quiet place (stance_width_m apart across): a closing step with the
    sole farther from xi, placed beside the other at stance_width_m.
  - **SWING.** For swing_s the lift (swing_hip_a_rad, swing_knee_a_rad, swing_ankle_a_rad), then
    the reach (the _b_ angles). The swing thigh's world angle is that angle plus place_d x d +
    place_v x v (d, v: the COM from the stance sole and its velocity; across: swing_out_rad,
    place_d_side, place_v_side), the pelvis's tilt taken out. The stance hip holds the pelvis at
    torso_pitch_rad and upright: its target is its angle (estimated from the COM over the stance
    sole, leg_length_m, hip_half_m) plus torso_kp x the tilt error minus torso_kd_s x the spin,
    leading by hip_lag_s x its estimated speed (the PD's kv / kp): SIMBICON's torso torque,
    given as a target. The stance knee is stance_knee_rad, the stance ankle stance_ankle_rad.
    The legs' targets move `authority` of the way from the network's to these.
  - **TOUCHDOWN** (the swing sole back in contact, from swing_min_s, at the latest swing_max_s):
    xi still outside the new box, the next step with the other foot; else RETURN: the targets
    of that moment held for the knees and ankles, fading to the network's over return_s; the hips
    hold the legs where they are (their angles estimated as the stance hip's) and share the
    pelvis's hold, fading alike.
  - **Always** the stance legs' balance feedback on the capture point (ankle_fb_per_m,
    hip_fb_per_m; side_fb_per_m with both feet down).
  - **Output.** Eight offsets added to the network's targets of the outputs the section names,
    each sum clamped to its joint's range. A control step with a bad status resets it.

docs/stepper/README.md says why each part is there. controller.json's `step` section:
{"params": {name: value for every name of PARAMS}, "outputs": [names of ROLES it drives],
"source": optional text}. This file is the Python reference (Stepper, operation for operation
in double); the C is one text (ontogeny.generator.templates_step) rendered into every generated
controller with a step section and into runtime_c/ont_step.c, which training episodes run
(ont_offset_episode_step); tests/test_stepper.py checks the three agree to the last bit. The
parameters are searched by CMA-ES under random pushes (ontogeny.train.step_search: a spec's module
with optimizer = "stepper", or `ontogeny step-train` on a trained controller).
"""

from __future__ import annotations

import copy
import math

from ontogeny.core import checks

G = 9.81  # m/s^2, omega = sqrt(G / com_height_m)
QUIET, SWING, RETURN = 0, 1, 2
PHASES = ("quiet", "swing", "return")
# the offsets, in this order: right leg, then left (index 4 * leg + k), then the hips' yaws
# (index TURN + leg), which only turning moves (0 otherwise: a section that leaves them out
# walks and recovers the same, to the bit)
ROLES = ("hip_r_flexion", "hip_r_adduction", "knee_r_flexion", "ankle_r_dorsiflexion",
         "hip_l_flexion", "hip_l_adduction", "knee_l_flexion", "ankle_l_dorsiflexion", "hip_r_rotation", "hip_l_rotation")
NOFF = len(ROLES)
TURN = 8  # ROLES[TURN + leg]: the hip's yaw (positive: inward, both legs)
LEG_ROLES = ROLES[:TURN]  # a recovery's (a stepper that never turns)
# the inputs it reads, in the order of the C's x[NREAD] (each input times its scale)
READS = ("com_forward", "com_left", "vel_forward", "vel_left", "feet_forward", "feet_left", "sole_r_height",
         "sole_l_height", "tilt_forward", "tilt_left", "spin_forward", "spin_left")
NREAD = len(READS)
# (name, lo, hi, default, meaning): the parameter vector, in the C's order (p[k])
PARAMS = (
    ("com_height_m", 0.3, 3.0, 0.9, "standing COM height: omega = sqrt(G / this)"),
    ("arm_s", 0.0, 60.0, 1.0, "no step before this long after init or a fault"),
    ("support_front_m", 0.0, 1.0, 0.02, "the support box reaches this far ahead of the foremost sole"),
    ("support_back_m", 0.0, 1.0, 0.02, "and this far behind the hindmost"),
    ("support_side_m", 0.0, 1.0, 0.02, "and this far out beside the outer soles"),
    ("contact_height_m", 0.0, 1.0, 0.03, "a sole below this height ..."),
    ("contact_speed_mps", 0.0, 100.0, 0.3, "... moving up or down slower than this is in contact"),
    ("side_near", -1.0, 1.0, 1.0, "a side step with the near foot if > 0, else a crossing with the far foot"),
    ("authority", 0.0, 1.0, 1.0, "in a swing, the legs' targets move this share of the way from the network's to the stepper's"),
    ("leg_length_m", 0.3, 2.0, 0.9, "hip to sole: the stance hip's angles are estimated from the COM over the stance sole"),
    ("hip_half_m", 0.0, 0.5, 0.09, "the hips' joints, this far outward of the COM"),
    ("swing_hip_a_rad", -2.5, 2.5, 0.5, "swing thigh forward of vertical (world frame), first part of the swing: the lift"),
    ("swing_knee_a_rad", -2.5, 2.5, 1.1, "swing knee flexion, the lift"),
    ("swing_ankle_a_rad", -2.0, 2.0, 0.3, "swing ankle dorsiflexion, the lift"),
    ("swing_hip_b_rad", -2.5, 2.5, -0.1, "swing thigh forward of vertical, second part: the leg reaches for the floor"),
    ("swing_knee_b_rad", -2.5, 2.5, 0.05, "swing knee flexion, the reach"),
    ("swing_ankle_b_rad", -2.0, 2.0, 0.0, "swing ankle dorsiflexion, the reach"),
    ("place_d", -5.0, 5.0, 0.5, "rad of swing thigh angle per m of COM ahead of the stance sole (SIMBICON's c_d)"),
    ("place_v", -5.0, 5.0, 0.2, "rad per m/s of COM velocity (SIMBICON's c_v)"),
    ("place_d_side", -5.0, 5.0, 0.5, "the same across: rad of swing thigh angle to the left per m of COM left of the stance sole"),
    ("place_v_side", -5.0, 5.0, 0.2, "rad per m/s of COM velocity to the left"),
    ("swing_out_rad", -1.0, 1.0, 0.0, "swing thigh outward of vertical (world frame)"),
    ("stance_knee_rad", -1.0, 2.0, 0.15, "stance knee flexion in a swing"),
    ("stance_ankle_rad", -1.0, 1.0, 0.0, "stance ankle dorsiflexion in a swing (before the balance feedback)"),
    ("torso_kp", 0.0, 20.0, 2.0, "stance hip: rad of target per rad of pelvis tilt (a torque on the pelvis of kp x this)"),
    ("torso_kd_s", 0.0, 5.0, 0.2, "stance hip: rad of target per rad/s of pelvis spin"),
    ("hip_lag_s", 0.0, 1.0, 0.0894, "stance hip: the PD's kv / kp, which the target leads by the estimated hip speed"),
    ("torso_pitch_rad", -1.0, 1.0, 0.0, "the pelvis's forward lean the stance hip holds in a swing"),
    ("ankle_fb_per_m", -20.0, 20.0, 0.0, "stance ankle dorsiflexion per m of capture point ahead (of the midpoint; in a swing, of the stance sole)"),
    ("hip_fb_per_m", -20.0, 20.0, 0.0, "stance hip flexion per m of capture point ahead (the same)"),
    ("side_fb_per_m", -20.0, 20.0, 0.0, "hip adduction, right plus and left minus, per m of capture point to the left (both feet down)"),
    ("stance_width_m", 0.0, 1.0, 0.18, "the soles' quiet distance across (the right sole to the right of the left), m"),
    ("close_tol_m", 0.0, 2.0, 0.06, "captured with the soles farther than this from their quiet place: a closing step"),
    ("swing_min_s", 0.0, 5.0, 0.25, "a touchdown counts from this long after lift-off"),
    ("swing_s", 0.02, 5.0, 0.25, "the lift lasts this long, then the reach"),
    ("swing_max_s", 0.02, 10.0, 0.9, "touchdown by this long after lift-off at the latest"),
    ("return_s", 0.01, 10.0, 2.0, "the targets held at touchdown fade to the network's over this"),
    ("max_steps", 1.0, 1000.0, 1000.0, "steps in a row before the offsets must return (a whole number)"),
    ("walk_lean_per_mps", -1.0, 1.0, 0.0, "walking: more pelvis lean per m/s of forward speed commanded, rad"),
    ("walk_place_per_mps", -5.0, 5.0, 0.0, "walking: swing thigh forward per m/s commanded forward, rad"),
    ("walk_place_side_per_mps", -5.0, 5.0, 0.0, "walking: swing thigh to the left per m/s commanded to the left, rad"),
    ("walk_accel_mps2", 0.01, 100.0, 0.5, "walking: the velocity walked at approaches the commanded one at this rate, m/s^2"),
    ("walk_turn_s", -1.0, 1.0, 0.35, "turning: in a swing each hip yaws this x the turn rate commanded (rad per rad/s), "
     "the swing foot toward the turn and the pelvis over the stance foot the same way: the heading turns about twice "
     "that per step"),
)
# Walking (a velocity commanded) has a gait of its own: while it walks, the stepper runs with
# each of these parameters replaced by its walk_ copy, so a walking module searches its gait and
# leaves the recovery's (the command 0, 0) as it was, to the bit. The copies' defaults are
# SIMBICON's published gait (PARAMS' defaults), the pelvis leaning 0.08 rad forward and a
# 0.3 s lift: the probe that walked untuned (docs/stepper/simbicon-probe/walk.py).
GAIT = ("swing_hip_a_rad", "swing_knee_a_rad", "swing_ankle_a_rad", "swing_hip_b_rad", "swing_knee_b_rad",
        "swing_ankle_b_rad", "place_d", "place_v", "place_d_side", "place_v_side", "swing_out_rad", "stance_knee_rad",
        "stance_ankle_rad", "torso_kp", "torso_kd_s", "torso_pitch_rad", "ankle_fb_per_m", "hip_fb_per_m",
        "swing_min_s", "swing_s", "swing_max_s")
_WALK_DEFAULT = {"torso_pitch_rad": 0.08, "swing_s": 0.3, "stance_knee_rad": 0.05}
PARAMS = PARAMS + tuple((f"walk_{n}", lo, hi, _WALK_DEFAULT.get(n, d), f"walking: {n}'s role")
                        for n, lo, hi, d, _doc in PARAMS if n in GAIT)
# Stopping (the command back to 0, 0, 0 after a walk) has a gait of its own too, when stop_mode
# is 1: the stop steps run with walking's swing but each of STOP_GAIT replaced by its stop_ copy
# (the support margins all stop_support_m); every touchdown goes to RETURN, whence the next step,
# with the foot the capture point calls for (as a recovery's), while it is outside that box, or a
# closing step (stop_close_tol_m) in the stop gait; the stance it ends in is kept (stopped). With
# stop_mode 0 (the default: every section written before it) the stop is walking's march in
# place, to the bit. ontogeny.train.stop_search searches them (experimental: docs/walking.md).
STOP_GAIT = ("swing_hip_b_rad", "place_d", "place_v", "place_d_side", "place_v_side", "swing_out_rad",
             "stance_knee_rad", "torso_pitch_rad", "close_tol_m", "return_s", "ankle_fb_per_m", "hip_fb_per_m")
STOP_BOX = ("support_front_m", "support_back_m", "support_side_m")
PARAMS = PARAMS + (
    ("stop_mode", 0.0, 1.0, 0.0, "stopping after a walk: 0, walking's march in place; 1, the stop gait's steps until a "
     "touchdown with the capture point inside the stop box, then quiet (a whole number)"),
    ("stop_accel_mps2", 0.01, 100.0, 0.5, "stopping (stop_mode 1, the command 0, 0, 0): the velocity walked at falls to "
     "0 at this rate, m/s^2"),
    ("stop_support_m", 0.0, 1.0, 0.05, "stopping: the support box reaches this far beyond the soles every way"),
) + tuple((f"stop_{n}", lo, hi, d, f"stopping: {n}'s role") for n, lo, hi, d, _doc in PARAMS if n in STOP_GAIT)
# parameters a step section may leave out (sections written before walking, or stopping,
# existed): their defaults
OPTIONAL = tuple(p[0] for p in PARAMS if p[0].startswith(("walk_", "stop_")))
PARAM_NAMES = tuple(p[0] for p in PARAMS)
NPARAM = len(PARAMS)
IDX = {n: k for k, n in enumerate(PARAM_NAMES)}
DEFAULTS = {p[0]: p[3] for p in PARAMS}
KEYS = {"params", "outputs", "source"}


class StepError(ValueError):
    """A step section that is malformed; names file and key."""


def parse(doc, outputs: list, inputs: list, path, error=StepError, where: str = "step") -> dict:
    """Validate a controller's `step` object against its inputs and outputs; the same object, checked."""
    E = error
    checks.mapping(doc, E, path, where)
    checks.known_keys(doc, KEYS, E, path, where + ".")
    params = checks.mapping(checks.required(doc, "params", E, path, where + "."), E, path, where + ".params")
    checks.known_keys(params, set(PARAM_NAMES), E, path, where + ".params.")
    for name, lo, hi, _default, _doc in PARAMS:
        if name in OPTIONAL and name not in params:
            continue
        checks.number(checks.required(params, name, E, path, where + ".params."), E, path, f"{where}.params.{name}",
                      lo=lo, hi=hi)
    if float(params["max_steps"]) != int(params["max_steps"]):
        checks.refuse(E, path, where + ".params.max_steps", "a whole number from 1 to 1000", params["max_steps"])
    if float(params.get("stop_mode", 0.0)) not in (0.0, 1.0):
        checks.refuse(E, path, where + ".params.stop_mode", "0 (the march in place) or 1 (the stop gait)",
                      params["stop_mode"])
    if float(params["swing_max_s"]) < float(params["swing_min_s"]):
        checks.refuse(E, path, where + ".params.swing_max_s", "at least swing_min_s", params["swing_max_s"])
    names = [o["name"] for o in outputs]
    outs = checks.array(checks.required(doc, "outputs", E, path, where + "."), E, path, where + ".outputs", lo=1,
                        hi=NOFF)
    for k, n in enumerate(outs):
        if n not in ROLES:
            checks.refuse(E, path, f"{where}.outputs[{k}]", "one of " + ", ".join(ROLES), n)
        if n not in names:
            checks.refuse(E, path, f"{where}.outputs[{k}]", "the name of one of the controller's outputs", n)
    checks.unique(outs, E, path, where + ".outputs")
    have = [i["name"] for i in inputs]
    for n in READS:
        if n not in have:
            checks.refuse(E, path, where, "on a controller whose inputs include " + ", ".join(READS),
                          got=f"its inputs lack {n} (the stepper senses it)")
    if "source" in doc:
        checks.printable(doc["source"], E, path, where + ".source", max_bytes=1024)
    return doc


def vector(step: dict) -> list:
    """The parameter vector p (PARAMS' order) of a step section, as doubles (OPTIONAL ones left
    out: their defaults)."""
    return [float(step["params"].get(n, DEFAULTS[n])) for n in PARAM_NAMES]


def section(p, outputs=ROLES, source: str | None = None) -> dict:
    """A step section from a parameter vector (PARAMS' order)."""
    doc = {"params": {n: float(v) for n, v in zip(PARAM_NAMES, p)}, "outputs": list(outputs)}
    doc["params"]["max_steps"] = float(int(round(doc["params"]["max_steps"])))
    doc["params"]["stop_mode"] = float(int(round(doc["params"]["stop_mode"])))
    if source is not None:
        doc["source"] = source
    return doc


def joints(step: dict, output_names: list) -> list:
    """Per role (ROLES' order): the index of the output it drives, or -1 (not driven)."""
    return [output_names.index(n) if n in step["outputs"] else -1 for n in ROLES]


def _smooth(s: float) -> float:
    """smoothstep on [0, 1]"""
    s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
    return s * s * (3.0 - 2.0 * s)


class Stepper:
    """The reference state machine (<prefix>_step_frame / ont_step_frame, operation for operation,
    in double). frame(x, net) takes the NREAD sensed values (READS' order, physical units) and the
    network's targets of the eight roles, and returns
    the eight offsets; apply(target, lo, hi, x) adds them to the driven targets (in place)."""

    FIELDS = ("phase", "swing", "cross", "close", "lifted", "walked", "stopped", "frames", "since", "fade", "steps", "taken",
              "prev_h", "init", "target", "hold", "off", "out", "walk_v", "yaw", "yaw_hold")

    def __init__(self, p, control_hz: float, joint=None):
        self.p = [float(v) for v in p]
        if len(self.p) != NPARAM:
            raise ValueError(f"a step parameter vector has {NPARAM} numbers, got {len(self.p)}")
        self.hz = float(control_hz)
        self.joint = list(joint) if joint is not None else [-1] * NOFF
        self.q = self.p
        self.reset()

    def reset(self) -> None:
        self.phase, self.swing, self.frames, self.since, self.fade, self.steps = QUIET, -1, 0, 0, 0, 0
        self.cross, self.close, self.lifted, self.walked = 0, 0, 0, 0
        self.stopped = 0  # 1: quiet where a stop (stop_mode 1) ended, no closing step of the recovery's, until a step
        self.taken = 0
        self.prev_h = [float("inf"), float("inf")]
        self.init, self.target = [0.0, 0.0], [0.0, 0.0]
        self.hold, self.off, self.out = [0.0] * NOFF, [0.0] * NOFF, [0.0] * NOFF
        self.walk_v = [0.0, 0.0]
        self.yaw = 0.0  # this step's hip yaw, rad: walk_turn_s x the turn commanded at lift-off
        self.yaw_hold = [0.0, 0.0]  # the hips' yaw offsets at the last touchdown, fading in RETURN

    def p_walk(self, kx: float) -> list:
        """The parameters a walking tick runs with: each of GAIT replaced by its walk_ copy, the
        lean walk_torso_pitch_rad + walk_lean_per_mps x the forward command kx."""
        q = list(self.p)
        for n in GAIT:
            q[IDX[n]] = q[IDX["walk_" + n]]
        q[IDX["torso_pitch_rad"]] = q[IDX["walk_torso_pitch_rad"]] + q[IDX["walk_lean_per_mps"]] * kx
        return q

    def p_stop(self) -> list:
        """The parameters a stopping tick runs with (stop_mode 1, after a walk, the command 0, 0,
        0): walking's (p_walk(0)), each of STOP_GAIT replaced by its stop_ copy, the support
        margins stop_support_m."""
        q = self.p_walk(0.0)
        for n in STOP_GAIT:
            q[IDX[n]] = q[IDX["stop_" + n]]
        for n in STOP_BOX:
            q[IDX[n]] = q[IDX["stop_support_m"]]
        return q

    def state(self) -> dict:
        return {f: copy.copy(getattr(self, f)) for f in self.FIELDS}

    def _outside(self, xi_x, xi_y, fx, fy) -> bool:
        p = self.q
        rx, ry = 0.5 * fx, 0.5 * fy
        lx, ly = -rx, -ry
        x0 = (rx if rx < lx else lx) - p[IDX["support_back_m"]]
        x1 = (rx if rx > lx else lx) + p[IDX["support_front_m"]]
        y0 = (ry if ry < ly else ly) - p[IDX["support_side_m"]]
        y1 = (ry if ry > ly else ly) + p[IDX["support_side_m"]]
        return xi_x < x0 or xi_x > x1 or xi_y < y0 or xi_y > y1

    def _choose(self, xi_x, xi_y, fx, fy) -> tuple:
        """The swing foot (0 right, 1 left) of a step that starts now, and whether it crosses."""
        p = self.q
        rx, ry = 0.5 * fx, 0.5 * fy
        lx, ly = -rx, -ry
        x0 = (rx if rx < lx else lx) - p[IDX["support_back_m"]]
        x1 = (rx if rx > lx else lx) + p[IDX["support_front_m"]]
        y0 = (ry if ry < ly else ly) - p[IDX["support_side_m"]]
        y1 = (ry if ry > ly else ly) + p[IDX["support_side_m"]]
        ex = xi_x - x1 if xi_x > x1 else (xi_x - x0 if xi_x < x0 else 0.0)
        ey = xi_y - y1 if xi_y > y1 else (xi_y - y0 if xi_y < y0 else 0.0)
        if abs(ey) >= abs(ex):  # across: a side step with the near foot, or a crossing with the far one
            if p[IDX["side_near"]] > 0.0:
                return (1 if ey > 0.0 else 0), 0
            return (0 if ey > 0.0 else 1), 1
        return (0 if abs(xi_y - ry) > abs(xi_y - ly) else 1), 0  # the foot farther across: unloaded

    def _start(self, leg: int, fx: float, fy: float, cross: int, net: list, yaw: float) -> None:
        sig = 1.0 if leg == 0 else -1.0
        self.yaw = yaw
        self.swing, self.cross, self.close, self.lifted = leg, cross, 0, 0
        self.phase, self.frames, self.fade = SWING, 0, 0
        self.steps += 1
        self.taken += 1
        self.stopped = 0
        self.init = [sig * fx, -fy]
        self.hold = [n + o for n, o in zip(net, self.off)]  # the targets of now, held

    def frame(self, x, net=None, cmd=None) -> list:
        """x: the NREAD sensed values (READS' order); net: the network's targets of the NOFF roles
        (0 where a role drives no output; None: all 0); cmd: the command (forward, to the left,
        m/s in the heading frame, and the turn rate, rad/s to the left; None: 0, 0, 0, stand).
        The NOFF offsets."""
        p, hz = self.p, self.hz
        cx, cy, vx, vy, fx, fy, hr, hl, pitch, roll = (float(v) for v in x[:10])  # x[10:12]: the spin (_hip_hold)
        net = [0.0] * NOFF if net is None else [float(v) for v in net]
        armed = self.since / hz >= p[IDX["arm_s"]]
        if not armed:
            self.since += 1
        # the command counts once armed (before, no step may start: a stand); the velocity walked
        # at approaches it at walk_accel_mps2 (exactly it once within a tick's change: 0 stands)
        want = (0.0, 0.0) if cmd is None or not armed else (float(cmd[0]), float(cmd[1]))
        turn = 0.0 if cmd is None or not armed else float(cmd[2])  # the turn counts at once
        stand = want[0] == 0.0 and want[1] == 0.0 and turn == 0.0
        stop = p[IDX["stop_mode"]] > 0.5
        dv = (p[IDX["stop_accel_mps2"]] if stop and stand else p[IDX["walk_accel_mps2"]]) / hz
        for i in (0, 1):
            d = want[i] - self.walk_v[i]
            self.walk_v[i] = want[i] if abs(d) <= dv else (self.walk_v[i] + dv if d > 0.0 else self.walk_v[i] - dv)
        kx, ky = self.walk_v
        walk = kx != 0.0 or ky != 0.0 or turn != 0.0  # walking: a step after every step, walking's gait
        # stopping: after a walk the stepper keeps walking's gait and its march, a step at every
        # touchdown and no closing step (the recovery's gait carried the body on; walking's closing
        # step, the soles 0.5 m across, fell), until quiet; from a quiet stance it is the recovery's
        self.walked = 1 if walk else (0 if self.phase == QUIET else self.walked)
        self.stopped = 0 if walk else self.stopped
        stopping = stop and not walk and bool(self.walked)  # the stop gait, until QUIET
        if stopping:
            p = self.p_stop()
        elif walk or self.walked:
            p = self.p_walk(kx)
        self.q = p  # the parameters of this tick (_hip_hold, _balance)
        ux, uy = vx - kx, vy - ky  # the velocity the capture point and the balance law see: from the commanded one
        omega = math.sqrt(G / p[IDX["com_height_m"]])
        xi_x = cx + ux / omega
        xi_y = cy + uy / omega
        contact = [hr < p[IDX["contact_height_m"]] and abs(hr - self.prev_h[0]) * hz < p[IDX["contact_speed_mps"]],
                   hl < p[IDX["contact_height_m"]] and abs(hl - self.prev_h[1]) * hz < p[IDX["contact_speed_mps"]]]
        self.prev_h = [hr, hl]
        out = self._outside(xi_x, xi_y, fx, fy)
        # max_steps bounds a recovery, not a walk nor the march after one (its 1000th step, some
        # 260 s on, ended the march and the body fell)
        more = walk or bool(self.walked) or self.steps < p[IDX["max_steps"]]
        ex, ey = fx - 0.0, fy + p[IDX["stance_width_m"]]  # the soles from their quiet place
        apart = ex * ex + ey * ey > p[IDX["close_tol_m"]] * p[IDX["close_tol_m"]]
        if self.phase == SWING:
            self.frames += 1
            tl = self.frames / hz  # since lift-off
            if not contact[self.swing]:
                self.lifted = 1
            landed = self.lifted and contact[self.swing]
            if tl >= p[IDX["swing_min_s"]] and (landed or tl >= p[IDX["swing_max_s"]]):
                # stopping: walking's march, no closing step; or (stop_mode 1) RETURN, whence a stop step
                # with the foot the capture point calls for (_choose) while it is out
                if (out or walk or self.walked) and not stopping and more and landed:
                    self._start(1 - self.swing, fx, fy, 0, net, p[IDX["walk_turn_s"]] * turn)
                else:
                    self.phase, self.frames, self.fade = RETURN, 0, 0
                    self.hold = [n + o for n, o in zip(net, self.off)]
                    self.yaw_hold = self.off[TURN:TURN + 2]
        elif armed and more and (out or walk or (apart and (stopping or not (self.walked or self.stopped)))):
            if out:
                leg, cross = self._choose(xi_x, xi_y, fx, fy)
            elif walk:  # walking on speed: the foot farther across from xi (the unloaded one)
                leg, cross = (0 if abs(xi_y - 0.5 * fy) > abs(xi_y - -(0.5 * fy)) else 1), 0
            else:  # captured, the soles apart: the sole farther from xi closes up
                rx, ry = xi_x - 0.5 * fx, xi_y - 0.5 * fy
                lx, ly = xi_x + 0.5 * fx, xi_y + 0.5 * fy
                leg, cross = (0 if rx * rx + ry * ry > lx * lx + ly * ly else 1), 0
            if contact[1 - leg]:  # on a stance foot
                self._start(leg, fx, fy, cross, net, p[IDX["walk_turn_s"]] * turn)
                self.close = 0 if out or walk else 1
        if self.phase != QUIET:  # the held offsets' clock (bounded: QUIET holds none)
            self.fade += 1
        keep = 1.0 - _smooth(self.fade / hz / p[IDX["return_s"]])
        # the held targets (the network's drift after a step kept out), fading to the network's
        off = [keep * (h - n) for h, n in zip(self.hold, net)] if self.phase != QUIET else [0.0] * NOFF
        if self.phase == SWING:
            leg = self.swing
            sig = 1.0 if leg == 0 else -1.0  # the swing side: right +1
            sx, sy = -sig * 0.5 * fx, -sig * 0.5 * fy  # the stance sole, from the midpoint
            dx, dy = cx - sx, cy - sy  # the COM from the stance sole
            L, a = p[IDX["leg_length_m"]], p[IDX["authority"]]
            lift = self.frames / hz < p[IDX["swing_s"]]  # SIMBICON's first state; then the reach
            # the swing thigh's world angles wanted (forward, to the left): the balance law; or,
            # closing up, the sole beside the stance sole at stance_width_m (hip: over the COM)
            if self.close:
                tx = (p[IDX["swing_hip_a_rad"]] - p[IDX["swing_hip_b_rad"]] if lift else 0.0) + (0.0 - dx) / L
                ty = (-sig * p[IDX["stance_width_m"]] - (dy - sig * p[IDX["hip_half_m"]])) / L
            else:
                tx = (p[IDX["swing_hip_a_rad"]] if lift else p[IDX["swing_hip_b_rad"]]) + p[IDX["place_d"]] * dx + \
                    p[IDX["place_v"]] * ux
                ty = -sig * p[IDX["swing_out_rad"]] + p[IDX["place_d_side"]] * dy + p[IDX["place_v_side"]] * uy
                if walk:  # the stride of the speed wanted (Raibert's neutral point moves with it)
                    tx = tx + p[IDX["walk_place_per_mps"]] * kx
                    ty = ty + p[IDX["walk_place_side_per_mps"]] * ky
            self.target = [tx, ty]
            want = [tx + pitch, sig * (ty + roll), p[IDX["swing_knee_a_rad"]] if lift else p[IDX["swing_knee_b_rad"]],
                    p[IDX["swing_ankle_a_rad"]] if lift else p[IDX["swing_ankle_b_rad"]]]
            # the stance hip turns the pelvis to torso_pitch_rad and upright, alone
            stance = self._hip_hold(-sig, 1.0, dx, dy, vx, vy, x) + [p[IDX["stance_knee_rad"]], p[IDX["stance_ankle_rad"]]]
            b, st = 4 * leg, 4 * (1 - leg)
            for k in range(4):
                off[b + k] = (1.0 - a) * off[b + k] + a * (want[k] - net[b + k])
            for k in range(4):
                off[st + k] = (1.0 - a) * off[st + k] + a * (stance[k] - net[st + k])
            # turning (the step's yaw, set at lift-off): the swing foot yaws toward the turn and
            # the pelvis the same way over the stance foot; both are inward yaw for sig (right +1)
            off[TURN] = off[TURN + 1] = a * (sig * self.yaw)
        elif self.phase == RETURN and keep <= 0.0:
            self.stopped = 1 if stopping else self.stopped  # the stop's stance stays: its own closing step was stop_close_tol_m's
            self.phase, self.frames, self.steps, self.swing, self.cross, self.close = QUIET, 0, 0, -1, 0, 0
            self.hold = [0.0] * NOFF
            self.yaw, self.yaw_hold = 0.0, [0.0, 0.0]
            off = [0.0] * NOFF
        elif self.phase == RETURN:  # both feet down: the hips hold the legs where they are and share
            # the pelvis's hold (not the touchdown's targets: the stance hip's was a torque), fading
            for leg in (0, 1):
                sg = 1.0 if leg == 0 else -1.0  # this leg's side: right +1
                qx, qy = self._hip_hold(sg, 0.5, cx - sg * 0.5 * fx, cy - sg * 0.5 * fy, vx, vy, x)
                off[4 * leg] = keep * (qx - net[4 * leg])
                off[4 * leg + 1] = keep * (qy - net[4 * leg + 1])
                off[TURN + leg] = keep * self.yaw_hold[leg]  # the touchdown's yaw, fading (0 unless it turned)
        self.off = off
        self.out = self._balance(list(off), xi_x, xi_y, fx)
        return list(self.out)

    def _hip_hold(self, sg: float, share: float, dx: float, dy: float, vx: float, vy: float, x) -> list:
        """A hip's targets (flexion, adduction) that hold its leg where it is and put share of
        SIMBICON's torso torque (the pelvis to torso_pitch_rad and upright) on the pelvis, as PD
        targets: the hip's angles estimated from the COM (dx, dy from its sole; vx, vy) and the
        pelvis's tilt, leading by hip_lag_s x their speed. sg: the leg's side, right +1."""
        p = self.q
        pitch, roll, spin_f, spin_l = (float(v) for v in x[8:12])
        L, kt, kd, lag = p[IDX["leg_length_m"]], p[IDX["torso_kp"]], p[IDX["torso_kd_s"]], p[IDX["hip_lag_s"]]
        hold_x = kt * (p[IDX["torso_pitch_rad"]] - pitch) - kd * spin_l
        hold_y = kt * (0.0 - roll) - kd * -spin_f
        return [-dx / L + pitch + share * hold_x + lag * (-vx / L + spin_l),
                sg * ((-dy + sg * p[IDX["hip_half_m"]]) / L + roll) + sg * share * hold_y + lag * sg * (-vy / L + -spin_f)]

    def _balance(self, out: list, xi_x: float, xi_y: float, fx: float) -> list:
        """The stance legs' balance feedback (ankle and hip strategies) on the step's offsets
        (not held: each tick's own). Both feet down: on both legs, xi from the midpoint; in a
        swing: on the stance leg, xi along from the stance sole."""
        p = self.q
        ka, kh, ks = p[IDX["ankle_fb_per_m"]], p[IDX["hip_fb_per_m"]], p[IDX["side_fb_per_m"]]
        if self.phase == SWING:
            st = 4 * (1 - self.swing)
            sig = 1.0 if self.swing == 0 else -1.0
            ax = xi_x - -sig * 0.5 * fx
            out[st] = out[st] + kh * ax
            out[st + 3] = out[st + 3] + ka * ax
        else:
            for st in (0, 4):
                out[st] = out[st] + kh * xi_x
                out[st + 3] = out[st + 3] + ka * xi_x
            out[1] = out[1] + ks * xi_y
            out[5] = out[5] - ks * xi_y
        return out

    def apply(self, target: list, lo, hi, x, cmd=None) -> int:
        """One good control tick: the offsets added to the driven targets, clamped; the phase."""
        off = self.frame(x, [target[j] if j >= 0 else 0.0 for j in self.joint], cmd)
        for k in range(NOFF):
            j = self.joint[k]
            if j < 0:
                continue
            v = target[j] + off[k]
            target[j] = lo[j] if v < lo[j] else (hi[j] if v > hi[j] else v)
        return self.phase


def sensed(ctl, inputs) -> list:
    """The NREAD values the stepper reads (READS' order) from one tick's network inputs."""
    names = [i["name"] for i in ctl.inputs]
    return [float(inputs[names.index(n)]) * float(ctl.inputs[names.index(n)].get("scale", 1.0)) for n in READS]


def with_step(ctl, step: dict, path="step"):
    """A copy of ctl with this step section (validated against its inputs and outputs)."""
    made = copy.deepcopy(ctl)
    made.step = parse(copy.deepcopy(step), made.outputs, made.inputs, path)
    return made
