"""What a controller was trained on, read back from the spec inside its controller.json: the task
of its top module, what falling means (the standing module's rules; the body's alone, the COM's
height, for a controller with a stepper), the model, and the evolved
motor layer it drives. The harness, the generator's model contract and the recovery search all
run a controller on this; a controller without a spec gets the thesis's default tasks.
"""

from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ontogeny.core import controller as ctlmod
from ontogeny.core.motor_layer import MotorLayer
from ontogeny.core.paths import DEFAULT_MODEL, MODELS_DIR
from ontogeny.train import spec as specmod
from ontogeny.train import task as taskmod

FALL_RULES = ("com_low", "foot_high", "feet_apart")  # the standing rules that mean falling
STEPPER_FALL_RULES = ("com_low",)  # a controller with a stepper: the COM's height alone


class ControllerTaskError(ValueError):
    """A controller whose spec cannot be read back; the message names the file and key."""


@dataclass
class Tasks:
    module: str  # the module whose training task the harness runs
    task: taskmod.Task
    fall: taskmod.Task  # what falling means: the standing module's rules
    model: Path
    passive_springs: bool
    note: str = ""
    motor_layer: Path | None = None  # the spec's evolved lower motor layer


def tasks(ctl: ctlmod.Controller, path: Path) -> Tasks:
    """The controller's training task (its last module's), from the spec it was trained on."""
    names = ctl.module_names
    hier = None
    if ctl.spec and ctl.spec.get("text"):
        try:
            doc = tomllib.loads(ctl.spec["text"])
            hier = specmod.from_dict(doc, Path(path).parent / "spec.toml", ctl.spec["text"])
        except (tomllib.TOMLDecodeError, specmod.SpecError) as exc:
            raise ControllerTaskError(f"{path}: key 'spec.text': {exc}") from None
        except RecursionError:
            raise ControllerTaskError(f"{path}: key 'spec.text': not valid TOML: nested too deeply") from None
    if hier is not None:
        known = [m for m in hier.modules if m.name in names]
        if not known:
            raise ControllerTaskError(f"{path}: key 'spec': none of the controller's modules ({', '.join(names)}) is in its spec")
        top = known[-1]
        by_name = {m.name: m for m in hier.modules}
        standing = by_name["standing"].task if "standing" in by_name else taskmod.standing()
        model, springs, note, main = hier.model, hier.passive_springs, "", top.task
        module = top.name
        file = (ctl.model or {}).get("file")
        if file and file != Path(model).name:
            raise ControllerTaskError(f"{path}: key 'model.file' should be its spec's model {Path(model).name!r} "
                                      f"(the one it was trained on), got {file!r}")
    else:
        module = names[-1]
        main = taskmod.reaching() if "reaching" in names else taskmod.standing()
        main.physics_hz, main.control_hz = ctl.physics_hz, ctl.control_hz
        standing = taskmod.standing()
        file = (ctl.model or {}).get("file")
        if file and not (MODELS_DIR / file).is_file():
            raise ControllerTaskError(f"{path}: key 'model.file' should name a model of {MODELS_DIR} "
                                      f"({', '.join(sorted(p.name for p in MODELS_DIR.glob('*.xml')))}), got {file!r}: no such file")
        model = MODELS_DIR / file if file else DEFAULT_MODEL
        springs, note = False, (f"no 'spec' in the controller: run with the thesis's default {module} task "
                                f"({main.duration_s:g} s, {'reach goals' if main.reach else 'standing'}) and its fall rules")
    want = (ctl.model or {}).get("sha256")
    if want and Path(model).is_file() and hashlib.sha256(Path(model).read_bytes()).hexdigest() != want:
        note = "; ".join(x for x in (note, f"model.sha256 is not {Path(model).name}'s: the model changed since this "
                                           "controller was trained (it may not behave as it did)") if x)
    fall = taskmod.Task(**{**standing.__dict__})
    fall.fail = tuple(r for r in standing.fail if r in FALL_RULES) or FALL_RULES
    if getattr(ctl, "step", None) is not None:  # a stepper may stand with its feet wide or one lifted:
        fall.fail = STEPPER_FALL_RULES  # a fall is the body's (issue 25), for the harness, robustness and the C
    fall.reach = False
    fall.physics_hz, fall.control_hz = main.physics_hz, main.control_hz
    return Tasks(module, main, fall, Path(model).resolve(), springs, note, hier.motor_layer if hier is not None else None)



def motor_layer(ctl, controller_path) -> MotorLayer | None:
    """The layer a controller was trained through (its spec's motor_layer), or None."""
    if not ctl.spec or not ctl.spec.get("text"):
        return None
    doc = tomllib.loads(ctl.spec["text"])
    where = Path(controller_path).parent / "spec.toml" if controller_path else Path("spec.toml")
    path = specmod.motor_layer_path(doc, where)
    if path is None:
        return None
    layer = MotorLayer.load(path)
    if layer.dof_names != [o["name"] for o in ctl.outputs]:
        raise ValueError(f"{path}: dof_names: expected the controller's joints, in its order")
    return layer
