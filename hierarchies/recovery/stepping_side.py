"""A hand-made sideways stepping prior (issue 15): a module that steps when a push carries the
lateral capture point out of the stance, mirrored for left and right pushes, in the controller's
own form (sigmoid hidden nodes and links), like ontogeny.recovery.stepping's forward one.

    python -m ontogeny.recovery.stepping_side BASE OUT [--builds-on MODULE]

BASE is a run folder or controller.json with the 15 inputs (the shipped `recovery`, with or
without the forward `stepping` module); OUT gets BASE with one more module, `side_stepping`, on
top of MODULE (default recovery), made here and tuned by CMA-ES (docs/side-step/), not trained by
`ontogeny train`. README "Push recovery", "A sideways stepping prior" has what it measured.

With c = com_left, v = vel_left (the controller's scaled inputs: the COM left of the soles'
midpoint and its velocity, heading frame) and omega = sqrt(g / z), the lateral capture point in
c's unit is xi = c + v (scale_v / scale_c) / omega. Per push side s (+1 left, -1 right), a pair
of hidden nodes (Eq. 2.1's sigmoid):

    gate  g_s = sigmoid(k (s xi - threshold) + roll s spin_forward)
                                                   1 once the capture point is `threshold_m`
                                                   past the midpoint toward the push side
    lift  l_s = sigmoid(A g_s + kf (L - p) - A),   A = kf (L - p_rest) + margin
                                                   p = the swing sole's progress (below), off
                                                   with the gate shut, on until p reaches L

The swing leg is the loaded one (`swing = "out"`: the leg on the push side steps out, p = the
soles' distance apart, -feet_left) or the unloaded one (`swing = "cross"`: the other leg crosses
in front of it, p = how far the swing sole is past the stance sole toward the push, +feet_left).
Links from the gate: the swing hip's adduction and flexion, the stance hip's adduction, the
trunk's bending (toward s) and flexion; from the lift: the swing knee. Each weight moves its
target by the number of radians named from its rest angle (ontogeny.train.seeds.angle_weight; exact
where the rest of that output's sum is its rest-pose weight). Hip adduction is mirrored in the
model (axis +x right, -x left), so one number serves both sides; lumbar bending is not, so its
sign follows s. Every other module's links are unchanged; with the gates shut the module adds
under 1e-4 to any sum.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

from ontogeny.core import controller as ctlmod
from ontogeny.train import seeds
from ontogeny.recovery import stepping
from ontogeny.recovery.stepping import load_prior, omega
from ontogeny.core.front_door import Parser

NAME = "side_stepping"
READS = ("com_left", "vel_left", "feet_left", "spin_forward", "bias")
SWINGS = ("out", "cross")
SIDES = ((+1, "l", "r"), (-1, "r", "l"))  # (push side s, the pushed side's leg, the other leg)


@dataclass(frozen=True)
class SideStep:
    """The prior's numbers (metres, radians; gains per unit of the scaled input). The defaults are
    the CMA-ES result docs/side-step/cross-s1.json, unrounded (README "A sideways stepping prior":
    the episodes are chaotic enough that rounding moves the forces stood)."""

    swing: str = "cross"  # "out": the loaded leg steps out; "cross": the other leg crosses in front
    threshold_m: float = 0.062008534986712806  # lateral capture point past the soles' midpoint that opens the gate
    steepness: float = 4.166910887071301  # k: gate pre-activation per unit of com_left (0.1 m)
    roll_gain: float = 0.39935351231717686  # gate pre-activation per unit of s * spin_forward (rad/s)
    swing_adduction_rad: float = 0.33601705778131435  # swing hip adduction while the gate is open (out: < 0)
    swing_flexion_rad: float = 0.12490675041990232  # swing hip flexion while the gate is open
    knee_rad: float = 0.0  # swing knee flexion while lifting
    step_m: float = -0.0871037550990851  # the lift ends once the swing sole's progress reaches this
    progress_gain: float = 0.9598026405120013  # kf: lift pre-activation per unit of feet_left (0.1 m)
    margin: float = 3.0  # how far below 0 the lift's pre-activation sits with the gate shut
    stance_m: float = 0.18  # the soles' distance apart standing (p_rest)
    stance_adduction_rad: float = 0.1563651832529407  # stance hip adduction while the gate is open
    bend_rad: float = 0.01226568348586544  # lumbar bending toward the push while the gate is open (+: toward)
    lean_rad: float = 0.0960931396573328  # lumbar flexion while the gate is open (+: forward)


SIDE = SideStep()


def writes(prior: SideStep) -> list[str]:
    """The outputs the module's links drive."""
    out = ["lumbar_bending", "lumbar_flexion"]
    for side in ("r", "l"):
        out += [f"hip_{side}_adduction", f"hip_{side}_flexion", f"knee_{side}_flexion"]
    return out


def module(prior: SideStep, inputs: list, outputs: list, w: float) -> tuple[list, list]:
    """(hidden, links) for network.append_module: [gate_left, lift_left, gate_right, lift_right].
    inputs: controller.json's [{name, scale}], outputs: its [{name, lo, rest, hi}], w: omega (1/s)."""
    if prior.swing not in SWINGS:
        raise ValueError(f"the sideways stepping prior's swing is 'out' or 'cross', not {prior.swing!r}")
    scale = {i["name"]: i["scale"] for i in inputs}
    for name in READS:
        if name not in scale:
            raise ValueError(f"the sideways stepping prior reads {name!r}; the controller's inputs are {', '.join(scale)}")
    by_name = {o["name"]: o for o in outputs}
    for name in writes(prior):
        if name not in by_name:
            raise ValueError(f"the sideways stepping prior drives {name!r}; the controller has no such output")

    def moved(name: str, delta: float) -> float:
        o = by_name[name]
        return seeds.angle_weight(o["lo"], o["rest"] + delta, o["hi"]) - seeds.rest_pose_weight(o["lo"], o["rest"], o["hi"])

    k, kf = prior.steepness, prior.progress_gain
    xi_per_vel = scale["vel_left"] / scale["com_left"] / w
    fs = scale["feet_left"]
    sign_p = -1.0 if prior.swing == "out" else 1.0  # progress p = sign_p * feet_left (in 0.1 m)
    length = prior.step_m / fs
    p_rest = sign_p * (-prior.stance_m / fs)  # feet_left standing is -stance_m (right sole minus left)
    gain = kf * (length - p_rest) + prior.margin
    hidden, links = [], []
    for s, pushed, other in SIDES:
        g = len(hidden)
        hidden.append({"com_left": s * k, "vel_left": s * k * xi_per_vel,
                       "bias": -k * prior.threshold_m / scale["com_left"], "spin_forward": s * prior.roll_gain})
        hidden.append({g: gain, "feet_left": -kf * sign_p, "bias": kf * length - gain})
        swing, stance = (pushed, other) if prior.swing == "out" else (other, pushed)
        links += [(g, f"hip_{swing}_adduction", moved(f"hip_{swing}_adduction", prior.swing_adduction_rad)),
                  (g, f"hip_{swing}_flexion", moved(f"hip_{swing}_flexion", prior.swing_flexion_rad)),
                  (g, f"hip_{stance}_adduction", moved(f"hip_{stance}_adduction", prior.stance_adduction_rad)),
                  (g, "lumbar_bending", moved("lumbar_bending", -s * prior.bend_rad)),  # axis +x: + bends right
                  (g, "lumbar_flexion", moved("lumbar_flexion", prior.lean_rad)),
                  (g + 1, f"knee_{swing}_flexion", moved(f"knee_{swing}_flexion", prior.knee_rad))]
    return hidden, links


def add_side_step(ctl: ctlmod.Controller, model_path, prior: SideStep = SIDE, builds_on: str = "recovery") -> ctlmod.Controller:
    """ctl with the side_stepping module on top of `builds_on` (its spec, if any, kept: the harness
    then runs the task of ctl's own top module, for recovery reaching's reach state machine)."""
    if builds_on not in ctl.module_names:  # before omega's simulator: the message the user needs
        raise ValueError(f"the controller has no module {builds_on!r} to build on (it has {', '.join(ctl.module_names)})")
    hidden, links = module(prior, ctl.inputs, ctl.outputs, omega(model_path))
    return stepping.append_prior(ctl, NAME, builds_on, hidden, links, prior,
                                 made_by="ontogeny.recovery.stepping_side (hand-made, numbers tuned by CMA-ES, not trained)")


def main(argv=None) -> int:
    ap = Parser(prog="python -m ontogeny.recovery.stepping_side", description=__doc__.split("\n\n")[0])
    ap.add_argument("base", help="a run folder or controller.json with the recovery inputs")
    ap.add_argument("out", help="the controller.json to write (or a folder for it)")
    ap.add_argument("--builds-on", default="recovery", help="the module the side_stepping module goes on top of")
    ap.add_argument("--prior", help="a JSON of SideStep's numbers (or docs/side-step/tune.py's result, "
                                    "{\"prior\": {...}}) instead of SIDE; keys left out keep SideStep's defaults")
    a = ap.parse_args(argv)
    try:
        prior = load_prior(a.prior, SideStep, texts={"swing": SWINGS}) if a.prior else SIDE
    except ValueError as exc:
        print(f"stepping_side: {exc}", file=sys.stderr)
        return 2
    return stepping.write_appended("stepping_side", a.base, a.out, f"module {NAME!r}", a.builds_on,
                                   lambda ctl, model: add_side_step(ctl, model, prior=prior, builds_on=a.builds_on))


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.recovery.stepping_side", main))
