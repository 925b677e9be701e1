"""Push feasibility probe (issue 15): can the shipped recovery controller's body recover from a
0.1 s thorax push at 2 s, given the best OPEN-LOOP help on top of its own outputs?

An upper bound on what a module stacked on the shipped `hierarchies/trained/recovery` could do:
the controller runs every module, as the harness runs it (docs/push-feasibility/probe_episode.c
is sim_harness/harness_sim.c's loop, built against hierarchies/libontogeny.so: the same sensing,
network, PD law (contract.pd: project gains, kv = 2 sqrt(kp), tau max 200 Nm), 500 Hz physics,
100 Hz control, the reach state machine and the harness's fall rules com_low / foot_high 0.20 m /
feet_apart 0.50 m), plus an open-loop offset added to the target angles of a few leg and trunk
outputs (then clamped to the joint range): piecewise linear in time over knots after the push
onset, 0 at the onset and 0 from END_S on. CMA-ES (`cma`) searches the knot values per direction
and force.

Objective (minimised): -(seconds to the fall after the onset, at most 6); standing 6 s later adds
-10 and a penalty 5 |COM offset from the soles' midpoint| + 5 max(0, final feet_apart - 0.25 m),
so a stand with the COM over the feet and the soles together-ish wins over a wide, leaning one.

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
import ctypes as ct
import hashlib
import json
import subprocess
import sys
import time
from pathlib import Path

import cma
import numpy as np

from ontogeny import controller, harness, mujoco_build, reflex, runtime

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
RUN = ROOT / "hierarchies" / "trained" / "recovery"
PUSH_AT, PUSH_S, WINDOW_S = 2.0, 0.1, 6.0
DIRECTIONS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}
# the outputs the offset drives: recovery's ten leg and trunk outputs, plus both hips' rotation
DOFS = ("lumbar_flexion", "lumbar_bending", "hip_r_flexion", "hip_r_adduction", "hip_r_rotation", "knee_r_flexion",
        "ankle_r_dorsiflexion", "hip_l_flexion", "hip_l_adduction", "hip_l_rotation", "knee_l_flexion",
        "ankle_l_dorsiflexion")
KNOTS_S = (0.08, 0.18, 0.30, 0.45, 0.62, 0.82, 1.05)  # after the onset; the offset is 0 at 0 and at END_S
END_S = 1.35
SIGMA0 = 0.25  # rad
TRACE = 16  # probe_episode.c's PROBE_TRACE
REASONS = {2: "com_low", 3: "foot_high", 4: "feet_apart", 6: "diverged"}  # ont_reason


def build_shim() -> Path:
    """Compile probe_episode.c against the runtime library (same flags: no FP contraction)."""
    src = HERE / "probe_episode.c"
    # named by the source's hash: a search still running keeps the library it loaded
    out = ROOT / "build" / "push-feasibility" / f"libprobe-{hashlib.sha256(src.read_bytes()).hexdigest()[:12]}.so"
    lib = ROOT / "hierarchies" / "libontogeny.so"
    if out.is_file() and out.stat().st_mtime > max(src.stat().st_mtime, lib.stat().st_mtime):
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    mj_c, mj_l = mujoco_build.cflags().split(), mujoco_build.libs().split()
    cmd = ["cc", "-O2", "-ffp-contract=off", "-std=c99", "-shared", "-fPIC", str(src), "-I", str(ROOT / "runtime_c"),
           *mj_c, "-L", str(lib.parent), "-l:libontogeny.so", f"-Wl,-rpath,{lib.parent}", *mj_l, "-lm", "-o", str(out)]
    subprocess.run(cmd, check=True)
    return out


class Probe:
    """The shipped recovery controller in the harness's loop, with an open-loop target offset."""

    def __init__(self, run=RUN):
        path = harness.controller_path(run)
        self.ctl = controller.load(path)
        tasks = harness.tasks(self.ctl, path)
        runtime.lib()  # loads libontogeny.so (and MuJoCo) before the shim that links them
        self.sim = runtime.Simulator(tasks.model, passive_springs=tasks.passive_springs)
        names = self.ctl.output_names
        self.names = names
        self.lo = [o["lo"] for o in self.ctl.outputs]
        self.hi = [o["hi"] for o in self.ctl.outputs]
        main, fall = tasks.task, tasks.fall
        main.duration_s = fall.duration_s = PUSH_AT + WINDOW_S
        self.task = main.to_struct(names, self.sim.rest, self.sim.timestep)
        self.fall_task = fall.to_struct(names, self.sim.rest, self.sim.timestep)
        self.net = runtime.NetHandle(self.ctl.net)
        self.ndof = len(names)
        self.cols = [names.index(d) for d in DOFS]
        self.dt_ctl = 1.0 / main.control_hz
        self.nframe = -(-self.task.nstep // self.task.control_every)  # control frames
        self.thorax = self.sim.body_id("thorax")
        self.shim = ct.CDLL(str(build_shim()))
        f = self.shim.probe_episode
        f.restype = ct.c_int
        f.argtypes = [ct.c_void_p, ct.POINTER(runtime.TaskStruct), ct.POINTER(runtime.TaskStruct),
                      ct.POINTER(runtime.NetStruct), ct.POINTER(runtime.PerturbStruct), ct.POINTER(ct.c_double),
                      ct.c_int, ct.c_int, ct.POINTER(ct.c_int), ct.POINTER(ct.c_double)]
        self.evaluations = 0

    def push(self, direction: str, force: float) -> runtime.PerturbStruct:
        p = runtime.PerturbStruct()
        p.npush, p.mass_scale, p.friction_scale = 1, 1.0, 1.0
        q = p.push[0]
        q.body, q.start, q.end = self.thorax, PUSH_AT, PUSH_AT + PUSH_S
        ux, uy = DIRECTIONS[direction]
        q.force[0], q.force[1], q.force[2] = force * ux, force * uy, 0.0
        return p

    def offsets(self, knots: np.ndarray | None, delay: int = 0) -> np.ndarray:
        """(frames, ndof) offsets from knot values (len(KNOTS_S), len(DOFS)): linear in between,
        0 at the onset and from END_S on, `delay` control frames later than the push onset (what
        a controller that notices the push later plays). The values are ontogeny.reflex.Player's
        to the bit: delay 0 is the step reflex firing on the first frame that feels the push."""
        off = np.zeros((self.nframe, self.ndof))
        if knots is None:
            return off
        onset = int(round(PUSH_AT / self.dt_ctl)) + delay
        schedule = {"direction": "forward", "threshold": 1.0, "knots_s": list(KNOTS_S), "end_s": END_S,
                    "outputs": list(DOFS), "offsets_rad": np.asarray(knots).tolist()}
        player = reflex.Player({"arm_s": 0.0, "quiet": 1.0, "schedules": [schedule]}, self.names, 1.0 / self.dt_ctl)
        zero = [0.0] * self.ndof
        for k in range(onset + 1, self.nframe):
            if k == onset + 1:
                player.fire(0)  # the reflex fires on the first frame that feels the push
            row = list(zero)
            if player.play(row, self.lo, self.hi, clamp=False) < 0:
                break
            off[k] = row
        return off

    def run(self, direction: str, force: float, knots=None, trace: bool = False, delay: int = 0):
        """(fall reason or 0, fall time in s or None, trace array or None)."""
        off = np.ascontiguousarray(self.offsets(knots, delay))
        p = self.push(direction, force)
        step = ct.c_int(-1)
        tr = np.zeros((self.nframe, TRACE)) if trace else None
        dp = ct.POINTER(ct.c_double)
        r = self.shim.probe_episode(self.sim._ptr, ct.byref(self.task), ct.byref(self.fall_task),
                                    ct.byref(self.net.struct), ct.byref(p), off.ctypes.data_as(dp), self.nframe,
                                    0 if trace else 1, ct.byref(step), tr.ctypes.data_as(dp) if trace else None)
        if r < 0:
            raise RuntimeError("probe_episode: could not allocate mjData")
        self.evaluations += 1
        return r, (step.value * self.sim.timestep if r else None), tr

    def objective(self, direction: str, force: float, knots, delay: int = 0) -> float:
        r, t_fall, _ = self.run(direction, force, knots, delay=delay)
        if r:
            return -max(0.0, t_fall - PUSH_AT)
        # stood: score the final stance (one traced rerun only for survivors is cheap enough)
        _, _, tr = self.run(direction, force, knots, trace=True, delay=delay)
        last = tr[-1]
        return -WINDOW_S - 10.0 + 5.0 * float(np.hypot(last[1], last[2])) + 5.0 * max(0.0, last[6] - 0.25)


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
    """CMA-ES over the knots. With `forces` (and `delays`, onset delays in control frames), one
    schedule for every pair of them: the objective is the worst pair's (so a schedule that stands
    every one of them is what wins), `force` unused."""
    shape = (len(KNOTS_S), len(DOFS))
    x0 = np.zeros(shape) if init is None else np.array(json.loads(Path(init).read_text())["knots_rad"])
    if forces:
        def objective(d, _f, k):
            return max(probe.objective(d, g, k, delay) for g in forces for delay in delays)
        force = max(forces)
    else:
        objective = probe.objective
    base = objective(direction, force, None)
    es = cma.CMAEvolutionStrategy(x0.ravel(), sigma0, {"seed": seed, "bounds": [-1.2, 1.2], "verbose": -9,
                                                       "maxfevals": evaluations})
    t0, best, best_f, gens = time.time(), x0.ravel(), objective(direction, force, x0 if init else None), 0
    while not es.stop() and time.time() - t0 < seconds:
        xs = es.ask()
        fs = [objective(direction, force, x.reshape(shape)) for x in xs]
        es.tell(xs, fs)
        gens += 1
        i = int(np.argmin(fs))
        if fs[i] < best_f:
            best, best_f = xs[i], fs[i]
        print(f"gen {gens:3d} evals {probe.evaluations:5d} best {best_f:8.3f} gen-best {fs[i]:8.3f} "
              f"sigma {es.sigma:.3f} {time.time() - t0:5.0f} s", flush=True)
    knots = np.asarray(best).reshape(shape)
    return {"direction": direction, "force_N": force, "impulse_Ns": force * PUSH_S, "seed": seed, "sigma0": sigma0,
            "init": str(init) if init else None,
            "forces_N": list(forces) if forces else None, "delays_frames": list(delays),
            "stood_per_force_delay": {f"{g:g} N, {delay}": not probe.run(direction, g, knots, delay=delay)[0]
                                      for g in (forces or (force,)) for delay in delays},
            "baseline_objective": round(base, 4), "best_objective": round(float(best_f), 4),
            "stood": bool(best_f < -WINDOW_S - 5), "evaluations": probe.evaluations, "generations": gens,
            "seconds": round(time.time() - t0, 1), "dofs": list(DOFS), "knots_s": list(KNOTS_S), "end_s": END_S,
            "knots_rad": knots.tolist(), "motion": describe(probe, direction, force, knots),
            "motion_without_offset": describe(probe, direction, force, None)}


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
    forces = [float(f) for f in args.forces.split(",")] if args.forces else None
    delays = [int(x) for x in args.delays.split(",")]
    res = search(probe, args.direction, args.force, args.seconds, args.evaluations, args.seed, args.init, forces,
                 delays, args.sigma)
    out = Path(args.out) if args.out else HERE / "schedules" / f"{args.direction}-{args.force:g}.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(res, indent=1) + "\n")
    print(json.dumps({k: v for k, v in res.items() if k not in ("knots_rad",)}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
