"""A hand-made stepping prior (issue 15): a module that takes a forward step when the capture
point leaves the stance, in the controller's own form (sigmoid hidden nodes and links).

    python -m ontogeny.recovery.stepping BASE OUT [--builds-on MODULE]

BASE is a run folder or controller.json with the 15 inputs (the shipped `recovery`); OUT gets
BASE with one more module, `stepping`, on top of MODULE (default recovery), made here, not
trained. README "Push recovery", "A stepping prior" has what it does and what it measured.
The module itself (its numbers, the capture-point gate, what it drives) is ontogeny.train.step_prior,
which a spec's `start = "step_prior"` also starts from.
"""

from __future__ import annotations

import copy
import math
import sys
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from ontogeny.core import controller as ctlmod
from ontogeny.core import network
from ontogeny.train.optimizers import NODE_ID_STRIDE
from ontogeny.train.step_prior import NAME, READS, STEP, WRITES, StepPrior, _moved, module, omega  # noqa: F401 - stepping.STEP, .module, .omega as the tools know them
from ontogeny.core.front_door import Parser


BACK_NAME = "stepping_back"
BACK_READS = ("com_forward", "vel_forward", "spin_forward", "feet_forward", "bias")
BACK_REACH_M = 0.5  # the soles' farthest apart (the fall rule's feet_apart): both lifts shut to here
BACK_WRITES = ("hip_r_flexion", "knee_r_flexion", "hip_l_flexion", "knee_l_flexion", "lumbar_flexion")


@dataclass(frozen=True)
class BackStep:
    """The backward reflex's numbers (module `stepping_back`, `--back`): a gate on the capture
    point behind the soles' midpoint (plus pelvis spin), a right step back, a left step after it,
    the trunk flexed (or, tuned, extended) while the gate is open. The tuned numbers: BACK."""

    threshold_m: float = 0.07  # capture point behind the soles' midpoint that opens the gate
    steepness: float = 6.0  # gate pre-activation per unit of com_forward (0.1 m) behind
    spin_gain: float = 0.0  # gate pre-activation per rad/s of spin_forward
    hip_rad: float = 0.3  # right hip extension while its lift is on
    knee_rad: float = 1.5  # right knee flexion while its lift is on
    step_m: float = 0.20  # the right sole this far behind the left ends the right lift
    left_after_m: float = 0.10  # the left lifts while the right sole is more than this behind it
    left_hip_rad: float = 0.3  # left hip extension while its lift is on
    left_knee_rad: float = 1.0  # left knee flexion while its lift is on
    trunk_rad: float = 0.3  # lumbar flexion forward while the gate is open
    inhibit: float = 6.0  # the left lift holds the right lift off by this much pre-activation
    progress_gain: float = 1.0  # lift pre-activation per unit of feet_forward (0.1 m)
    margin: float = 3.0  # how far below 0 each lift's pre-activation sits with the gate shut


BACK = BackStep(threshold_m=0.0821, steepness=2.0253, spin_gain=3.9999, hip_rad=0.145, knee_rad=0.5648, step_m=0.1839, left_after_m=0.1808, left_hip_rad=0.6103, left_knee_rad=1.1483, trunk_rad=-0.2992, inhibit=10.9165)
# ^ tuned: docs/stepping-prior/back_tune.py (CMA-ES seed 1, 432 evaluations; back_tune.json)


def back_module(prior: BackStep, inputs: list, outputs: list, w: float) -> tuple[list, list]:
    """(hidden, links) of the backward reflex for network.append_module, the forward prior's form
    mirrored. With xi the capture point (module's docstring) and f = feet_forward:

        gate   g = sigmoid(k (-xi - threshold) + s spin_forward)   the capture point behind
        left   l = sigmoid(A g + kf (-f - a) - A)     g = 1: on while the right sole is more than
                                                      a = left_after_m behind the left
        right  r = sigmoid(B g + kf (f + L) - B - i l) g = 1: on until the right sole is
                                                      L = step_m behind, held off while l is on
        A = kf (R - a) + margin, B = kf (L + R) + margin, R = BACK_REACH_M: with g = 0 both
        lifts sit at least `margin` below 0 for |f| <= R (after a forward step too)

    links: r -> hip_r_flexion (-hip_rad), r -> knee_r_flexion (+knee_rad), l -> hip_l_flexion
    (-left_hip_rad), l -> knee_l_flexion (+left_knee_rad), g -> lumbar_flexion (+trunk_rad)."""
    scale = {i["name"]: i["scale"] for i in inputs}
    for name in BACK_READS:
        if name not in scale:
            raise ValueError(f"the stepping prior reads {name!r}; the controller's inputs are {', '.join(scale)}")
    k, kf = prior.steepness, prior.progress_gain
    xi_per_vel = scale["vel_forward"] / scale["com_forward"] / w
    length, after = prior.step_m / scale["feet_forward"], prior.left_after_m / scale["feet_forward"]
    reach = BACK_REACH_M / scale["feet_forward"]
    a_gain, b_gain = kf * (reach - after) + prior.margin, kf * (length + reach) + prior.margin
    gate = {"com_forward": -k, "vel_forward": -k * xi_per_vel, "spin_forward": prior.spin_gain,
            "bias": -k * prior.threshold_m / scale["com_forward"]}
    left = {0: a_gain, "feet_forward": -kf, "bias": -kf * after - a_gain}
    right = {0: b_gain, 1: -prior.inhibit, "feet_forward": kf, "bias": kf * length - b_gain}
    moved = _moved(outputs)
    hip_r, knee_r, hip_l, knee_l, trunk = BACK_WRITES
    links = [(2, hip_r, moved(hip_r, -prior.hip_rad)), (2, knee_r, moved(knee_r, prior.knee_rad)),
             (1, hip_l, moved(hip_l, -prior.left_hip_rad)), (1, knee_l, moved(knee_l, prior.left_knee_rad)),
             (0, trunk, moved(trunk, prior.trunk_rad))]
    return [gate, left, right], links


def append_prior(ctl: ctlmod.Controller, name: str, builds_on: str, hidden: list, links: list, prior,
                 made_by: str = "ontogeny.recovery.stepping (hand-made, not trained)") -> ctlmod.Controller:
    """ctl with a hand-made module `name` on top of `builds_on` (every other module bit for bit as
    before), its numbers `prior` (a dataclass) recorded in controller.json."""
    names = ctl.module_names
    if builds_on not in names:
        raise ValueError(f"the controller has no module {builds_on!r} to build on (it has {', '.join(names)})")
    if name in names:
        raise ValueError(f"the controller already has a module named {name!r}")
    index = min(set(range(network.MAX_MODULES)) - {m["index"] for m in ctl.modules}, default=None)
    if index is None:
        raise ValueError(f"the controller has {network.MAX_MODULES} modules already")
    out = copy.deepcopy(ctl)
    out.net = network.append_module(ctl.net, index, hidden, links, [i["name"] for i in ctl.inputs], ctl.output_names,
                                    hidden_keys=[NODE_ID_STRIDE * (index + 1) + j for j in range(len(hidden))])
    out.modules = copy.deepcopy(ctl.modules) + [{
        "name": name, "index": index, "depends_on": [builds_on], "hidden": len(hidden),
        "links": sum(len(h) for h in hidden) + len(links), "made_by": made_by, "prior": asdict(prior)}]
    return out


def add_step(ctl: ctlmod.Controller, model_path, prior: StepPrior = STEP, builds_on: str = "recovery",
             back: BackStep | None = None) -> ctlmod.Controller:
    """ctl with the stepping module on top of `builds_on` (its spec, if any, kept: the harness then
    runs the task of ctl's own top module, for recovery reaching's reach state machine), and with
    `back`, the backward reflex as one more module, `stepping_back`, on `builds_on` too."""
    if builds_on not in ctl.module_names:  # before omega's simulator: the message the user needs
        raise ValueError(f"the controller has no module {builds_on!r} to build on (it has {', '.join(ctl.module_names)})")
    w = omega(model_path)
    hidden, links = module(prior, ctl.inputs, ctl.outputs, w)
    out = append_prior(ctl, NAME, builds_on, hidden, links, prior)
    if back is not None:
        out = append_prior(out, BACK_NAME, builds_on, *back_module(back, ctl.inputs, ctl.outputs, w), back)
    return out


def load_prior(path, cls, texts: dict | None = None):
    """cls (a prior's dataclass) from a JSON file: {"prior": {...}} (what the tuners write) or the
    numbers alone. Keys left out keep cls's defaults; unknown keys, non-numbers and non-finite
    numbers are errors naming the file and key. `texts`: {key: allowed values} for string keys."""
    import json

    names = {f.name: f for f in fields(cls)}
    texts = texts or {}
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read a prior: {exc}") from None
    doc = doc.get("prior", doc) if isinstance(doc, dict) else doc
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: expected an object of {cls.__name__}'s numbers (or {{\"prior\": {{...}}}})")
    vals = {}
    for k, v in doc.items():
        if k not in names:
            raise ValueError(f"{path}: key {k!r}: not one of {cls.__name__}'s numbers ({', '.join(names)})")
        if k in texts:
            if v not in texts[k]:
                raise ValueError(f"{path}: key {k!r}: expected one of {', '.join(map(repr, texts[k]))}, got {v!r}")
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{path}: key {k!r}: expected a finite number, got {v!r}")
        vals[k] = v if k in texts else float(v)
    return cls(**vals)


def main(argv=None) -> int:
    ap = Parser(prog="python -m ontogeny.recovery.stepping", description=__doc__.split("\n\n")[0])
    ap.add_argument("base", help="a run folder or controller.json with the recovery inputs")
    ap.add_argument("out", help="the controller.json to write (or a folder for it)")
    ap.add_argument("--builds-on", default="recovery", help="the module the stepping module goes on top of")
    ap.add_argument("--back", action="store_true", help="add the backward reflex too (module stepping_back, BACK)")
    ap.add_argument("--prior", help="a JSON of StepPrior's numbers (or a tuner's result, {\"prior\": {...}}) "
                                    "instead of STEP; keys left out keep STEP's defaults")
    a = ap.parse_args(argv)
    try:
        prior = load_prior(a.prior, StepPrior) if a.prior else STEP
    except ValueError as exc:
        print(f"stepping: {exc}", file=sys.stderr)
        return 2
    added = f"modules {NAME!r} and {BACK_NAME!r}" if a.back else f"module {NAME!r}"
    return write_appended("stepping", a.base, a.out, added, a.builds_on,
                          lambda ctl, model: add_step(ctl, model, prior=prior, builds_on=a.builds_on,
                                                      back=BACK if a.back else None))


def write_appended(prog: str, base, out, added: str, builds_on: str, build) -> int:
    """The two CLIs' common part: load BASE (a run folder or controller.json), build(ctl, model
    path) the controller with the hand-made module(s) appended, write it to OUT (a folder gets
    controller.json); 2 and one line on stderr for what cannot be built."""
    from ontogeny.harness.driver import controller_path
    from ontogeny.core.paths import DEFAULT_MODEL, MODELS_DIR

    try:
        ctl = ctlmod.load(controller_path(base))
        file = MODELS_DIR / ctl.model.get("file", "")
        made = build(ctl, file if file.is_file() else DEFAULT_MODEL)
    except ValueError as exc:  # ControllerError, HarnessError: they name the file already
        print(f"{prog}: {exc}" if str(base) in str(exc) else f"{prog}: {base}: {exc}", file=sys.stderr)
        return 2
    dest = Path(out)
    dest = dest / "controller.json" if dest.is_dir() or not dest.suffix else dest
    ctlmod.save(made, dest)
    print(f"{prog}: {dest} ({added} on {builds_on!r}, {made.net.nhidden} hidden nodes)")
    return 0


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.recovery.stepping", main))
