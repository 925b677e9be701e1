"""The stepping prior's module (issue 15): a hand-made forward step when the capture point leaves
the stance, in the controller's own form (sigmoid hidden nodes and links). A spec's module can start
from it (`start = "step_prior"`, start below) so NEAT or CMA-ES evolves
it; `python -m ontogeny.recovery.stepping` appends it to a controller as it is.

With c = com_forward, v = vel_forward, f = feet_forward (the controller's scaled inputs: COM
over the soles' midpoint, its velocity, the right sole minus the left, heading frame) and
omega = sqrt(g / z) at the standing COM height z, the capture point ahead of the soles' midpoint
in c's unit is xi = c + v (scale_v / scale_c) / omega. Two hidden nodes (Eq. 2.1's sigmoid):

    gate  g = sigmoid(k (xi - threshold))                    1 once the capture point is past
                                                             `threshold_m` ahead, else 0
    lift  l = sigmoid(A g - kf f + kf L - A),  A = kf L + margin
                                                             g = 0: sigmoid(-margin - kf f), off;
                                                             g = 1: sigmoid(kf (L - f)), on until
                                                             the right sole is `step_m` (L) ahead

and two links: g -> hip_r_flexion, l -> knee_r_flexion, with the weights that move each target
by `hip_rad` and `knee_rad` from its rest angle (ontogeny.train.seeds.angle_weight; exact where the
rest of that output's sum is its rest-pose weight). So a push that carries the capture point
`threshold_m` ahead of the soles' midpoint (the stance's own edge is some 0.15 m ahead of the COM)
swings the right leg forward, lifted; once the foot is a step ahead the knee straightens
and the foot lands; the step moves the soles' midpoint forward, which brings xi back and closes
the gate. Every other module's links are unchanged; with the gate shut the module adds under
1e-5 to the two sums (standing, the gate sits at sigmoid(-k threshold / 0.1 m) = 2e-5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ontogeny.train import seeds

NAME = "stepping"
READS = ("com_forward", "vel_forward", "feet_forward", "bias")  # the inputs the prior's nodes read
WRITES = ("hip_r_flexion", "knee_r_flexion")  # the outputs its links drive


@dataclass(frozen=True)
class StepPrior:
    """The prior's numbers; the defaults are the ones measured in the README (chosen among 36
    combinations of threshold, hip, knee and step length by forward pushes of 200-500 N)."""

    threshold_m: float = 0.11  # capture point ahead of the soles' midpoint that opens the gate
    steepness: float = 2.0  # k: gate pre-activation per unit of com_forward (0.1 m)
    hip_rad: float = 0.4  # swing hip flexion while the gate is open
    knee_rad: float = 0.9  # swing knee flexion while lifting
    step_m: float = 0.20  # the right sole this far ahead of the left ends the lift
    progress_gain: float = 1.0  # kf: lift pre-activation per unit of feet_forward (0.1 m)
    margin: float = 3.0  # how far below 0 the lift's pre-activation sits with the gate shut


STEP = StepPrior()


def omega(model_path, standing_com_height: float | None = None) -> float:
    """sqrt(g / z): the model's gravity, z the standing COM height the sensing measures from
    (runtime.Simulator's, made here unless the caller has it: the trainer passes its own)."""
    import mujoco

    from ontogeny.core import runtime

    m = mujoco.MjModel.from_xml_path(str(model_path))
    z = standing_com_height if standing_com_height is not None else runtime.Simulator(model_path).standing_com_height
    return math.sqrt(-float(m.opt.gravity[2]) / z)


def module(prior: StepPrior, inputs: list, outputs: list, w: float) -> tuple[list, list]:
    """(hidden, links) for network.append_module. inputs: controller.json's [{name, scale}],
    outputs: its [{name, lo, rest, hi}], w: omega (1/s)."""
    scale = {i["name"]: i["scale"] for i in inputs}
    for name in READS:
        if name not in scale:
            raise ValueError(f"the stepping prior reads {name!r}; the controller's inputs are {', '.join(scale)}")
    k, kf = prior.steepness, prior.progress_gain
    xi_per_vel = scale["vel_forward"] / scale["com_forward"] / w  # capture point per unit of vel_forward
    length = prior.step_m / scale["feet_forward"]
    gain = kf * length + prior.margin
    gate = {"com_forward": k, "vel_forward": k * xi_per_vel, "bias": -k * prior.threshold_m / scale["com_forward"]}
    lift = {0: gain, "feet_forward": -kf, "bias": kf * length - gain}
    moved = _moved(outputs)
    hip, knee = WRITES
    links = [(0, hip, moved(hip, prior.hip_rad)), (1, knee, moved(knee, prior.knee_rad))]
    return [gate, lift], links


def _moved(outputs: list):
    by_name = {o["name"]: o for o in outputs}

    def moved(name: str, delta: float) -> float:
        if name not in by_name:
            raise ValueError(f"the stepping prior drives {name!r}; the controller has no such output")
        o = by_name[name]
        return seeds.angle_weight(o["lo"], o["rest"] + delta, o["hi"]) - seeds.rest_pose_weight(o["lo"], o["rest"], o["hi"])
    return moved


def start(links: list, input_keys: dict, first_hidden: int, inputs: list, outputs: list, omega: float) -> seeds.Start:
    """The stepping prior as a start genome: module() with its STEP numbers with
    hidden keys first_hidden, first_hidden + 1, ...; output key o is outputs[o]. inputs and
    outputs as controller.json has them ([{name, scale}], [{name, lo, rest, hi}]); links: the
    module's initial links, which start at 0 (the prior alone drives the outputs)."""
    hidden, out_links = module(STEP, inputs, outputs, omega)
    keys = tuple(first_hidden + j for j in range(len(hidden)))
    out_key = {o["name"]: k for k, o in enumerate(outputs)}

    def source(s):
        return input_keys[s] if isinstance(s, str) else keys[s]

    weights = {(i, o): 0.0 for i, o in links}
    for j, node in enumerate(hidden):  # each node's links in stepping's order: the sums' order
        weights.update({(source(s), keys[j]): w for s, w in node.items()})
    weights.update({(source(s), out_key[name]): w for s, name, w in out_links})
    return seeds.Start(weights=weights, hidden=keys)
