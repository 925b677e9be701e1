"""Push feasibility probe (issue 15): can the shipped recovery controller's body recover from a
0.1 s thorax push at 2 s, given the best OPEN-LOOP help on top of its own outputs?

An upper bound on what a module stacked on the shipped `hierarchies/trained/recovery` could do:
the controller runs every module, as the harness runs it (runtime_c/ont_offset.c is
sim_harness/harness_sim.c's loop: the same sensing, network, PD law (contract.pd: project gains,
kv = 2 sqrt(kp), tau max 200 Nm), 500 Hz physics, 100 Hz control, the reach state machine and the
harness's fall rules com_low / foot_high 0.20 m / feet_apart 0.50 m), plus an open-loop offset
added to the target angles of a few leg and trunk outputs (then clamped to the joint range):
piecewise linear in time over knots after the push onset, 0 at the onset and 0 from END_S on.
CMA-ES (`cma`) searches the knot values per direction and force. The rig, the objective and the
search are ontogeny.recovery.reflex_search's (what `ontogeny reflex-train` runs); this file is the
laboratory around them.

    nice -n 10 .venv/bin/python docs/push-feasibility/probe.py verify
    nice -n 10 .venv/bin/python docs/push-feasibility/probe.py search --direction forward --force 400 \
        --seconds 300 --seed 1 [--init docs/push-feasibility/schedules/forward-400.json]

`verify` checks this loop's verdict (fell, fall time) against `ontogeny harness ... --json` for
the unmodified controller. `search` writes docs/push-feasibility/schedules/DIR-FORCE.json: the
best knots (rad, per DoF), its objective, evaluations, and a description of the motion. One
thread; the seed fixes CMA-ES's draws, so a run with the same seed and evaluation budget
(--evaluations) gives the same schedule (a --seconds budget stops wherever the clock says).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ontogeny.harness import driver as harness
from ontogeny.recovery import reflex_search as rs
from ontogeny.recovery.reflex_search import PUSH_VECTORS as DIRECTIONS, DOFS, PUSH_AT, PUSH_S, REASONS, SIGMA0, WINDOW_S  # noqa: F401

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
RUN = ROOT / "hierarchies" / "trained" / "recovery"


class Probe:
    """reflex_search's rig with the probe's call, run(...) -> (fall reason, fall time, trace),
    always from rest: the tuning scripts (docs/stepping-prior, docs/side-step) swap `net`, which
    the rig's snapshot at the push would not follow."""

    def __init__(self, run=RUN):
        self.rig = rs.PushRig(run)
        self.ctl = self.rig.ctl

    @property
    def net(self):
        return self.rig.net

    @net.setter
    def net(self, handle):
        self.rig.net = handle

    @property
    def evaluations(self):
        return self.rig.evaluations

    def run(self, direction: str, force: float, knots=None, trace: bool = False, delay: int = 0):
        r, t_fall, _stance, tr = self.rig.run(direction, force, knots, delay=delay, trace=trace, from_rest=True)
        return r, t_fall, tr


def describe(probe: Probe, direction: str, force: float, knots) -> dict:
    """What the motion does: lift-off and landing of each sole, where it lands, the final stance."""
    r, t_fall, tr = probe.run(direction, force, knots, trace=True)
    t = tr[:, 0]
    n = int(np.searchsorted(t, t_fall, side="right")) if r else len(t)
    tr, t = tr[:n], t[:n]
    pre = tr[np.searchsorted(t, PUSH_AT) - 1]
    out = {"fell": bool(r), "fall_rule": REASONS.get(r), "fall_after_onset_s": None if not r else round(t_fall - PUSH_AT, 3),
           "feet_apart_before_m": round(pre[6], 3), "feet_apart_max_m": round(float(tr[:, 6].max()), 3),
           "feet_apart_final_m": round(tr[-1][6], 3), "com_offset_final_m": [round(tr[-1][1], 3), round(tr[-1][2], 3)],
           "steps": []}
    for side, hcol, xcol in (("right", 4, 7), ("left", 5, 9)):
        h = tr[:, hcol]
        up = False
        for k in range(np.searchsorted(t, PUSH_AT), n):
            if not up and h[k] > 0.02:
                up, k0 = True, k
            elif up and h[k] < 0.005:
                up = False
                out["steps"].append({"foot": side, "lift_off_after_onset_s": round(t[k0] - PUSH_AT, 2),
                                     "landing_after_onset_s": round(t[k] - PUSH_AT, 2),
                                     "peak_height_m": round(float(h[k0:k].max()), 3),
                                     "moved_xy_m": [round(tr[k][xcol] - tr[k0][xcol], 3),
                                                    round(tr[k][xcol + 1] - tr[k0][xcol + 1], 3)]})
        if up:
            out["steps"].append({"foot": side, "lift_off_after_onset_s": round(t[k0] - PUSH_AT, 2), "landing": None,
                                 "peak_height_m": round(float(h[k0:].max()), 3)})
    out["steps"].sort(key=lambda s: s["lift_off_after_onset_s"])
    if knots is not None:
        peak = {d: round(float(knots[np.argmax(np.abs(knots[:, i])), i]), 3) for i, d in enumerate(DOFS)}
        out["largest_offset_rad"] = {d: v for d, v in peak.items() if abs(v) >= 0.1}
    return out


def verify(probe: Probe) -> int:
    """This loop against `ontogeny harness --json` for the unmodified controller."""
    b = harness.build(RUN)
    bad = 0
    for direction, force in (("forward", 150), ("forward", 300), ("forward", 400), ("backward", 400),
                             ("left", 400), ("right", 400), ("backward", 140)):
        ux, uy = DIRECTIONS[direction]
        rep = harness.run_json(b, ["--duration", PUSH_AT + WINDOW_S, "--push",
                                   f"thorax:{force}:{ux:g},{uy:g},0:{PUSH_AT:g}:{PUSH_S:g}"])
        beh = rep["behaviour"]
        r, t_fall, _ = probe.run(direction, force)
        ok = bool(r) == beh["fell"] and (not r or abs(t_fall - beh["fall_time_s"]) < 1e-9)
        bad += not ok
        print(f"{direction:8s} {force:4d} N  harness: fell={beh['fell']} at {beh['fall_time_s']} "
              f"({beh['fall_rule']})  probe: fell={bool(r)} at {t_fall} ({REASONS.get(r)})  {'same' if ok else 'DIFFERENT'}")
    return 1 if bad else 0


def search(probe: Probe, direction: str, force: float, seconds: float, evaluations: int, seed: int, init,
           forces=None, delays=(0,), sigma0: float = SIGMA0) -> dict:
    """reflex_search.search for `force` or for every one of `forces`, with the motion described."""
    rig = probe.rig
    forces = list(forces) if forces else [force]
    x0 = None if init is None else rs.load_schedule(init)
    base = rs.combine(rig.scores(direction, forces, None, delays), rs.WORST_WEIGHT)

    def progress(st):
        print(f"gen {st['generations']:3d} evals {st['evaluations']:6d} best {st['best_f']:8.3f} worst "
              f"{max(st['best_scores']):8.3f} sigma {st['es'].sigma:.3f} {st['seconds']:5.0f} s", flush=True)

    res = rs.search(rig, direction, forces, evaluations, seed, init=x0, sigma0=sigma0, delays=delays, seconds=seconds,
                    stop_when_stood=False, on_generation=progress)
    knots = np.array(res["knots_rad"])
    return {**res, "force_N": max(forces), "impulse_Ns": max(forces) * PUSH_S, "init": str(init) if init else None,
            "baseline_objective": round(base, 4), "motion": describe(probe, direction, max(forces), knots),
            "motion_without_offset": describe(probe, direction, max(forces), None)}


def sweep(probe: Probe, doc: dict, forces, delays_frames) -> dict:
    """Which forces a saved schedule stands, with its onset shifted by each delay (control
    frames after the push onset: what a controller that detects the push later would do)."""
    knots, direction = np.array(doc["knots_rad"]), doc["direction"]
    rows = {}
    for delay in delays_frames:
        stood = [not probe.run(direction, f, knots, delay=delay)[0] for f in forces]
        rows[str(delay)] = "".join("#" if s else "." for s in stood)
        print(f"delay {delay:2d} frames: {rows[str(delay)]}  ({sum(stood)}/{len(forces)} stood)", flush=True)
    return {"direction": direction, "forces_N": list(forces), "stood_by_delay_frames": rows}


MIRRORED = {"left": "right", "right": "left", "forward": "forward", "backward": "backward"}
# humanoid27's left hip axes are the right's mirrored (adduction -1 0 0, rotation 0 0 -1), so the
# same angle is the mirror motion; only the trunk's sideways bend changes sign
MIRROR_NEGATE = ("lumbar_bending",)


def mirror(doc: dict) -> dict:
    """The schedule for the mirror push (left <-> right): the legs' columns swapped, the trunk's
    sideways bend negated. A starting point, not a result: the controller under it is not
    symmetric to the bit."""
    dofs = doc["dofs"]
    twin = [d.replace("_r_", "_x_").replace("_l_", "_r_").replace("_x_", "_l_") for d in dofs]
    knots = np.array(doc["knots_rad"])
    out = np.zeros_like(knots)
    for i, d in enumerate(dofs):
        out[:, dofs.index(twin[i])] = -knots[:, i] if d in MIRROR_NEGATE else knots[:, i]
    keep = ("knots_s", "end_s", "dofs", "forces_N", "seed", "evaluations", "generations", "seconds")
    return {"direction": MIRRORED[doc["direction"]], "mirrored_from": doc["direction"], **{k: doc[k] for k in keep if k in doc},
            "knots_rad": out.tolist()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("verify")
    s = sub.add_parser("search")
    s.add_argument("--direction", choices=DIRECTIONS, required=True)
    s.add_argument("--force", type=float, default=400.0)
    s.add_argument("--seconds", type=float, default=300.0)
    s.add_argument("--evaluations", type=int, default=100000)
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--init", help="a schedule JSON to start from (e.g. the 400 N one for 450 N)")
    s.add_argument("--forces", help="comma-separated forces, N: one schedule for all of them (the worst counts)")
    s.add_argument("--sigma", type=float, default=SIGMA0, help=f"CMA-ES's initial step, rad (default {SIGMA0})")
    s.add_argument("--delays", default="0", help="with --forces: comma-separated onset delays, control frames")
    s.add_argument("--run", help="the controller (default hierarchies/trained/recovery)")
    s.add_argument("--out", help="the schedule JSON (default schedules/DIR-FORCE.json)")
    d = sub.add_parser("describe")
    d.add_argument("schedule")
    d.add_argument("--force", type=float)
    mi = sub.add_parser("mirror", help="the schedule for the mirror push (left <-> right)")
    mi.add_argument("schedule")
    mi.add_argument("out")
    w = sub.add_parser("sweep", help="which forces a schedule stands, for a few onset delays")
    w.add_argument("schedule")
    w.add_argument("--run", help="the controller (default hierarchies/trained/recovery)")
    w.add_argument("--forces", default="200:480:10", help="first:last:step, N")
    w.add_argument("--delays", default="0,1,2,3", help="comma-separated onset delays, control frames")
    args = ap.parse_args(argv)
    if args.cmd == "mirror":
        Path(args.out).write_text(json.dumps(mirror(json.loads(Path(args.schedule).read_text())), indent=1) + "\n")
        return 0
    probe = Probe(getattr(args, "run", None) or RUN)
    if args.cmd == "search":
        forces = [float(f) for f in args.forces.split(",")] if args.forces else None
        delays = [int(x) for x in args.delays.split(",")]
        res = search(probe, args.direction, args.force, args.seconds, args.evaluations, args.seed, args.init,
                     forces, delays, args.sigma)
        out = Path(args.out) if args.out else HERE / "schedules" / f"{args.direction}-{args.force:g}.json"
        out.parent.mkdir(exist_ok=True)
        out.write_text(json.dumps(res, indent=1) + "\n")
        print(json.dumps({k: v for k, v in res.items() if k not in ("knots_rad",)}, indent=1))
        return 0
    if args.cmd == "verify":
        return verify(probe)
    if args.cmd == "sweep":
        a, b, c = (float(x) for x in args.forces.split(":"))
        sweep(probe, json.loads(Path(args.schedule).read_text()), list(np.arange(a, b + c / 2, c)),
              [int(x) for x in args.delays.split(",")])
        return 0
    if args.cmd == "describe":
        doc = json.loads(Path(args.schedule).read_text())
        print(json.dumps(describe(probe, doc["direction"], args.force or doc["force_N"], np.array(doc["knots_rad"])),
                         indent=1))
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
