"""The stepper (issue 25): a closed-loop stepping controller with state, on top of the network.

A small state machine in the spirit of SIMBICON (Yin, Loken, van de Panne 2007) and Coros,
Beaudoin, van de Panne 2010, with capture-point foot placement (Pratt et al. 2006). It reads
only the controller's existing inputs (READS, each times its scale: the COM and its velocity
from the soles' midpoint, the feet, the sole heights, the pelvis's tilt), so every engine that
fills the sensing runs it, and the network's targets of the eight leg roles (ROLES). Every good
control tick, after the network (and the step reflex, if any):

  - **Sensing.** The capture point xi = c + v / omega, omega = sqrt(G / com_height_m); the soles
    at +-f / 2 of their midpoint; a sole is in contact below contact_height_m, moving slower
    than contact_speed_mps. xi outside the support box (the soles' bounding box grown by
    support_front_m, support_back_m, support_side_m) starts a step.
  - **QUIET / RETURN -> SWING** when armed: across, the near foot (side_near > 0) or the far one
    (a crossing); along, the unloaded foot; only from a stance foot in contact; up to max_steps
    in a row. The targets of that moment are held.
  - **SWING.** First the weight shift (shift_s: stance hip adduction stance_shift_rad), then the
    swing (swing_s): the sole's target relative to the stance sole is init + gain * (xi - init/2)
    (gain_forward along, gain_side outward; width_min_m <= outward, every way <= reach_max_m),
    reached on a smoothstep path. The swing leg's angle to the path point is set in the world
    frame ((point - hip) / leg_length_m, the pelvis's tilt taken out, feedback_per_m on the
    measured sole), with a lift 4s(1-s) on knee and hip and the sole kept level; the swing
    leg's targets move `authority` of the way from the network's to these. The stance knee
    flexes stance_knee_rad by the end, the stance hip holds the pelvis (torso_gain).
  - **TOUCHDOWN** (the swing sole back in contact, from swing_min_s, at the latest swing_max_s):
    xi still outside the new box, a second step with the other foot; else RETURN: the targets
    of that moment held, fading to the network's over return_s, both hips holding the pelvis.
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
# the eight offsets, in this order: right leg, then left (index 4 * leg + k)
ROLES = ("hip_r_flexion", "hip_r_adduction", "knee_r_flexion", "ankle_r_dorsiflexion",
         "hip_l_flexion", "hip_l_adduction", "knee_l_flexion", "ankle_l_dorsiflexion")
NOFF = len(ROLES)
# the inputs it reads, in the order of the C's x[NREAD] (each input times its scale)
READS = ("com_forward", "com_left", "vel_forward", "vel_left", "feet_forward", "feet_left", "sole_r_height",
         "sole_l_height", "tilt_forward", "tilt_left")
NREAD = len(READS)
# (name, lo, hi, default, meaning): the parameter vector, in the C's order (p[k])
PARAMS = (
    ("com_height_m", 0.3, 3.0, 0.9, "standing COM height: omega = sqrt(G / this)"),
    ("arm_s", 0.0, 60.0, 1.0, "no step before this long after init or a fault"),
    ("support_front_m", 0.0, 1.0, 0.10, "the support box reaches this far ahead of the foremost sole"),
    ("support_back_m", 0.0, 1.0, 0.06, "and this far behind the hindmost"),
    ("support_side_m", 0.0, 1.0, 0.06, "and this far out beside the outer soles"),
    ("contact_height_m", 0.0, 1.0, 0.03, "a sole below this height ..."),
    ("contact_speed_mps", 0.0, 100.0, 0.3, "... moving up or down slower than this is in contact"),
    ("gain_forward", -5.0, 5.0, 1.5, "swing sole target along the heading per m of capture point past the stance sole"),
    ("gain_side", -5.0, 5.0, 1.0, "the same across, outward"),
    ("side_near", -1.0, 1.0, 1.0, "a side step with the near foot if > 0, else a crossing with the far foot"),
    ("width_min_m", 0.0, 1.0, 0.12, "the target never closer across to the stance sole than this"),
    ("reach_max_m", 0.05, 2.0, 0.45, "nor farther along or across than this"),
    ("authority", 0.0, 1.0, 1.0, "in a swing, the swing leg's targets move this share of the way from the network's to the stepper's"),
    ("leg_length_m", 0.3, 2.0, 0.9, "hip to sole: the swing leg's angle to its target is (target - hip) / this"),
    ("hip_half_m", 0.0, 0.5, 0.09, "the swing hip's joint, this far outward of the COM"),
    ("feedback_per_m", -20.0, 20.0, 1.0, "rad of swing leg angle per m between the target and the measured swing sole"),
    ("lift_knee_rad", -2.5, 2.5, 0.8, "swing knee flexion at mid swing"),
    ("lift_hip_rad", -2.5, 2.5, 0.3, "swing hip flexion at mid swing (toe clearance)"),
    ("ankle_level", -2.0, 2.0, 1.0, "swing ankle dorsiflexion per rad of (knee flexion - the leg's forward angle): the sole level"),
    ("stance_shift_rad", -1.0, 1.0, -0.2, "stance hip adduction (swing hip: minus) once the weight has moved"),
    ("stance_knee_rad", -1.0, 1.0, 0.2, "stance knee flexion at the end of the swing: the hip lowers, the swing sole lands"),
    ("torso_gain", -5.0, 5.0, 2.0, "stance hip flexion and adduction against the pelvis's tilt (rad per unit of tilt)"),
    ("shift_s", 0.0, 2.0, 0.05, "the weight moves onto the stance foot over this long before the swing sole lifts"),
    ("ankle_fb_per_m", -20.0, 20.0, 0.0, "stance ankle dorsiflexion per m of capture point ahead (of the midpoint; in a swing, of the stance sole)"),
    ("hip_fb_per_m", -20.0, 20.0, 0.0, "stance hip flexion per m of capture point ahead (the same)"),
    ("side_fb_per_m", -20.0, 20.0, 0.0, "hip adduction, right plus and left minus, per m of capture point to the left (both feet down)"),
    ("swing_min_s", 0.0, 5.0, 0.15, "a touchdown counts from this long after lift-off (shift_s after the step began)"),
    ("swing_s", 0.02, 5.0, 0.25, "the lift and the placement ramp last this long"),
    ("swing_max_s", 0.02, 10.0, 0.6, "touchdown by this long after lift-off at the latest"),
    ("return_s", 0.01, 10.0, 2.0, "the targets held at touchdown fade to the network's over this"),
    ("max_steps", 1.0, 8.0, 2.0, "steps in a row before the offsets must return (a whole number)"),
)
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
        checks.number(checks.required(params, name, E, path, where + ".params."), E, path, f"{where}.params.{name}",
                      lo=lo, hi=hi)
    if float(params["max_steps"]) != int(params["max_steps"]):
        checks.refuse(E, path, where + ".params.max_steps", "a whole number from 1 to 8", params["max_steps"])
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
    """The parameter vector p (PARAMS' order) of a step section, as doubles."""
    return [float(step["params"][n]) for n in PARAM_NAMES]


def section(p, outputs=ROLES, source: str | None = None) -> dict:
    """A step section from a parameter vector (PARAMS' order)."""
    doc = {"params": {n: float(v) for n, v in zip(PARAM_NAMES, p)}, "outputs": list(outputs)}
    doc["params"]["max_steps"] = float(int(round(doc["params"]["max_steps"])))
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

    FIELDS = ("phase", "swing", "cross", "lifted", "frames", "since", "fade", "steps", "taken", "prev_h", "init", "target", "hold",
              "off", "out")

    def __init__(self, p, control_hz: float, joint=None):
        self.p = [float(v) for v in p]
        if len(self.p) != NPARAM:
            raise ValueError(f"a step parameter vector has {NPARAM} numbers, got {len(self.p)}")
        self.hz = float(control_hz)
        self.joint = list(joint) if joint is not None else [-1] * NOFF
        self.reset()

    def reset(self) -> None:
        self.phase, self.swing, self.frames, self.since, self.fade, self.steps = QUIET, -1, 0, 0, 0, 0
        self.cross, self.lifted = 0, 0
        self.taken = 0
        self.prev_h = [float("inf"), float("inf")]
        self.init, self.target = [0.0, 0.0], [0.0, 0.0]
        self.hold, self.off, self.out = [0.0] * NOFF, [0.0] * NOFF, [0.0] * NOFF

    def state(self) -> dict:
        return {f: copy.copy(getattr(self, f)) for f in self.FIELDS}

    def _outside(self, xi_x, xi_y, fx, fy) -> bool:
        p = self.p
        rx, ry = 0.5 * fx, 0.5 * fy
        lx, ly = -rx, -ry
        x0 = (rx if rx < lx else lx) - p[IDX["support_back_m"]]
        x1 = (rx if rx > lx else lx) + p[IDX["support_front_m"]]
        y0 = (ry if ry < ly else ly) - p[IDX["support_side_m"]]
        y1 = (ry if ry > ly else ly) + p[IDX["support_side_m"]]
        return xi_x < x0 or xi_x > x1 or xi_y < y0 or xi_y > y1

    def _choose(self, xi_x, xi_y, fx, fy) -> tuple:
        """The swing foot (0 right, 1 left) of a step that starts now, and whether it crosses."""
        p = self.p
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

    def _start(self, leg: int, fx: float, fy: float, cross: int, net: list) -> None:
        sig = 1.0 if leg == 0 else -1.0
        self.swing, self.cross, self.lifted = leg, cross, 0
        self.phase, self.frames, self.fade = SWING, 0, 0
        self.steps += 1
        self.taken += 1
        self.init = [sig * fx, -fy]
        self.hold = [n + o for n, o in zip(net, self.off)]  # the targets of now, held

    def frame(self, x, net=None) -> list:
        """x: the NREAD sensed values (READS' order); net: the network's targets of the eight roles
        (0 where a role drives no output; None: all 0). The eight offsets."""
        p, hz = self.p, self.hz
        cx, cy, vx, vy, fx, fy, hr, hl, pitch, roll = (float(v) for v in x)
        net = [0.0] * NOFF if net is None else [float(v) for v in net]
        omega = math.sqrt(G / p[IDX["com_height_m"]])
        xi_x = cx + vx / omega
        xi_y = cy + vy / omega
        contact = [hr < p[IDX["contact_height_m"]] and abs(hr - self.prev_h[0]) * hz < p[IDX["contact_speed_mps"]],
                   hl < p[IDX["contact_height_m"]] and abs(hl - self.prev_h[1]) * hz < p[IDX["contact_speed_mps"]]]
        self.prev_h = [hr, hl]
        armed = self.since / hz >= p[IDX["arm_s"]]
        if not armed:
            self.since += 1
        out = self._outside(xi_x, xi_y, fx, fy)
        more = self.steps < p[IDX["max_steps"]]
        if self.phase == SWING:
            self.frames += 1
            tl = self.frames / hz - p[IDX["shift_s"]]  # since lift-off (negative: the weight still moving)
            if tl > 0.0 and not contact[self.swing]:
                self.lifted = 1
            landed = self.lifted and contact[self.swing]
            if tl >= p[IDX["swing_min_s"]] and (landed or tl >= p[IDX["swing_max_s"]]):
                if out and more and landed:
                    self._start(1 - self.swing, fx, fy, 0, net)
                else:
                    self.phase, self.frames, self.fade = RETURN, 0, 0
                    self.hold = [n + o for n, o in zip(net, self.off)]
        elif armed and out and more:
            leg, cross = self._choose(xi_x, xi_y, fx, fy)
            if contact[1 - leg]:  # on a stance foot
                self._start(leg, fx, fy, cross, net)
        if self.phase != QUIET:  # the held offsets' clock (bounded: QUIET holds none)
            self.fade += 1
        keep = 1.0 - _smooth(self.fade / hz / p[IDX["return_s"]])
        # the held targets (the network's drift after a step kept out), fading to the network's
        off = [keep * (h - n) for h, n in zip(self.hold, net)] if self.phase != QUIET else [0.0] * NOFF
        if self.phase == SWING:
            leg = self.swing
            sig = 1.0 if leg == 0 else -1.0
            sx, sy = -sig * 0.5 * fx, -sig * 0.5 * fy  # the stance sole, from the midpoint
            ax = xi_x - sx
            au = -sig * (xi_y - sy)
            reach = p[IDX["reach_max_m"]]
            tx = self.init[0] + p[IDX["gain_forward"]] * (ax - 0.5 * self.init[0])
            tx = -reach if tx < -reach else (reach if tx > reach else tx)
            tu = self.init[1] + p[IDX["gain_side"]] * (au - 0.5 * self.init[1])
            least = -reach if self.cross else p[IDX["width_min_m"]]  # a crossing may pass the stance foot
            tu = least if tu < least else (reach if tu > reach else tu)
            self.target = [tx, tu]
            t = self.frames / hz
            ts = p[IDX["shift_s"]]
            w = _smooth(t / ts) if ts > 0.0 else 1.0  # the weight shift's share
            tl = t - ts
            s = tl / p[IDX["swing_s"]]
            s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
            lift = 4.0 * s * (1.0 - s)
            a = p[IDX["authority"]] * _smooth(2.0 * s)  # the swing leg's share of the stepper's targets
            mx, mu = sig * fx, -fy  # the swing sole, measured
            fb = p[IDX["feedback_per_m"]] if tl > 0.0 else 0.0
            lean = -sig * roll  # the pelvis leaning toward the swing side
            hx = cx - sx  # the swing hip over the stance sole: the COM, hip_half_m outward of it
            hu = -sig * (cy - sy) + p[IDX["hip_half_m"]]
            m = _smooth(s)  # the sole's way from lift-off to the target
            px = self.init[0] + m * (tx - self.init[0])
            pu = self.init[1] + m * (tu - self.init[1])
            leg_x = (px - hx) / p[IDX["leg_length_m"]] + fb * (px - mx)  # the leg's angles wanted, world frame
            leg_u = (pu - hu) / p[IDX["leg_length_m"]] + fb * (pu - mu)
            knee = p[IDX["lift_knee_rad"]] * lift
            thigh = leg_x + p[IDX["lift_hip_rad"]] * lift
            want = [thigh + pitch, -(leg_u + lean), knee, p[IDX["ankle_level"]] * (knee - thigh)]
            shift = p[IDX["stance_shift_rad"]] * w
            b, st = 4 * leg, 4 * (1 - leg)
            for k in range(4):
                off[b + k] = (1.0 - a) * off[b + k] + a * (want[k] - net[b + k])
            off[b + 1] = off[b + 1] - shift * (1.0 - a)
            torso = p[IDX["torso_gain"]]
            off[st] = off[st] - torso * pitch
            off[st + 1] = off[st + 1] + (shift - torso * lean)
            off[st + 2] = off[st + 2] + p[IDX["stance_knee_rad"]] * s
        elif self.phase == RETURN and keep <= 0.0:
            self.phase, self.frames, self.steps, self.swing, self.cross = QUIET, 0, 0, -1, 0
            self.hold = [0.0] * NOFF
            off = [0.0] * NOFF
        elif self.phase == RETURN:  # both feet down: both hips hold the pelvis, fading with the held targets
            hold = p[IDX["torso_gain"]] * keep
            for st in (0, 4):
                off[st] = off[st] - hold * pitch
            off[1] = off[1] + hold * roll
            off[5] = off[5] - hold * roll
        self.off = off
        self.out = self._balance(list(off), xi_x, xi_y, fx)
        return list(self.out)

    def _balance(self, out: list, xi_x: float, xi_y: float, fx: float) -> list:
        """The stance legs' balance feedback (ankle and hip strategies) on the step's offsets
        (not held: each tick's own). Both feet down: on both legs, xi from the midpoint; in a
        swing: on the stance leg, xi along from the stance sole."""
        p = self.p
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

    def apply(self, target: list, lo, hi, x) -> int:
        """One good control tick: the offsets added to the driven targets, clamped; the phase."""
        off = self.frame(x, [target[j] if j >= 0 else 0.0 for j in self.joint])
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
