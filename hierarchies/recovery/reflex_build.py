"""Append step-reflex schedules made by hand or by `docs/push-feasibility/probe.py search` to a
controller (the reflex itself: ontogeny.core.reflex; trained schedules: `ontogeny reflex-train`).

    python -m ontogeny.recovery.reflex_build BASE OUT --schedule DIRECTION=FILE.json[@THRESHOLD] [...]
        [--arm-s 1.0] [--quiet 0.01]
"""

from __future__ import annotations

import sys
from pathlib import Path

from ontogeny.core import checks
from ontogeny.core.paths import REPO_DIR
from ontogeny.core.reflex import ARM_S, DIRECTIONS, QUIET, ReflexError, with_reflex
from ontogeny.core.front_door import Parser


def schedule_from_probe(file: Path, direction: str, threshold) -> dict:
    """A reflex schedule from a docs/push-feasibility/probe.py schedule JSON, with the forces it
    was searched on under `forces_N` (not a reflex key: the caller takes it out)."""
    doc = checks.read_json(file, ReflexError, "a probe schedule JSON (docs/push-feasibility/probe.py search --out)")
    for key in ("knots_s", "end_s", "dofs", "knots_rad"):
        checks.required(doc, key, ReflexError, file)
    try:  # the record names the file the same way from any folder
        source = Path(file).resolve().relative_to(REPO_DIR).as_posix()
    except ValueError:
        source = str(file)
    return {"direction": direction, "threshold": threshold, "knots_s": doc["knots_s"], "end_s": doc["end_s"],
            "outputs": doc["dofs"], "offsets_rad": doc["knots_rad"], "source": source,
            "forces_N": doc.get("forces_N") or [doc.get("force_N")]}  # forces_N: for the caller, not a reflex key


def _schedule_arg(text: str):
    """DIRECTION=FILE[@THRESHOLD] -> (direction, file, threshold or None)."""
    if "=" not in text:
        raise ReflexError(f"option --schedule should be DIRECTION=FILE.json[@THRESHOLD], got {text!r}")
    d, rest = text.split("=", 1)
    if d not in DIRECTIONS:
        checks.refuse(ReflexError, None, "--schedule", "DIRECTION=FILE with DIRECTION one of " + ", ".join(DIRECTIONS),
                      text)
    file, _, thr = rest.partition("@")
    return d, Path(file), (checks.number(_float(thr, text), ReflexError, None, "--schedule", lo=0.0, lo_open=True)
                           if thr else None)


def _float(text: str, whole: str):
    try:
        return float(text)
    except ValueError:
        raise ReflexError(f"option --schedule should end in @THRESHOLD (a number, m/s), got {whole!r}") from None


def default_threshold(force_n: float, mass_kg: float, control_hz: float) -> float:
    """The velocity jump of the first frame of a push of force_n on the whole body: F / M / rate."""
    return force_n / mass_kg / control_hz


def main(argv=None) -> int:
    from ontogeny.core.model import describe, load as load_model
    from ontogeny.recovery.stepping import write_appended

    ap = Parser(prog="python -m ontogeny.recovery.reflex_build", description=__doc__.split("\n\n")[0])
    ap.add_argument("base", help="a run folder or controller.json")
    ap.add_argument("out", help="where the controller with the reflex goes (a folder gets controller.json)")
    ap.add_argument("--schedule", action="append", required=True, metavar="DIRECTION=FILE[@THRESHOLD]",
                    help="a probe schedule played for pushes in DIRECTION whose first-frame velocity jump is over "
                         "THRESHOLD m/s (default: the schedule's smallest force, F / mass / control_hz); repeat")
    ap.add_argument("--arm-s", type=float, default=ARM_S, help="seconds after init before the reflex can fire")
    ap.add_argument("--quiet", type=float, default=QUIET, help="m/s: the last frame's jump must be under this")
    args = ap.parse_args(argv)
    prog = "ontogeny.recovery.reflex_build"
    try:
        parsed = [_schedule_arg(s) for s in args.schedule]
    except ReflexError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2

    def build(ctl, model_file):
        mass = describe(load_model(model_file)).total_mass
        scheds = []
        for d, f, thr in parsed:
            sched = schedule_from_probe(f, d, thr)
            if thr is None:  # the schedule's smallest force: the first-frame jump of that push
                sched["threshold"] = default_threshold(min(sched.pop("forces_N")), mass, ctl.control_hz)
            else:
                sched.pop("forces_N")
            scheds.append(sched)
        return with_reflex(ctl, {"arm_s": args.arm_s, "quiet": args.quiet, "schedules": scheds}, "--schedule")

    return write_appended(prog, args.base, args.out, f"a step reflex ({len(parsed)} schedules)", "every module",
                          build)


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.recovery.reflex_build", main))
