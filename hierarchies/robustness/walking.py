"""`ontogeny walk-report RUN`: how a controller with a stepper walks when told (issue 26).

In runtime_c's step episode (the harness's loop; `ontogeny harness RUN --command` runs the same
schedule on the generated C), from rest:

  - **tracking**: each command (FORWARD, SIDE, then TURN: turning while walking and in place)
    from 0 s for DURATION_S, the COM's mean velocity in the heading frame and the heading's turn
    rate from SETTLE_S on (walk_search.measure), against it; falls, steps and the soles' slip
    per step (a sole in contact on two ticks in a row, its travel);
  - **stop**: STOP_FROM_MPS forward for STOP_AT_S, then 0, 0: the steps taken after the stop and
    whether it stands (no fall by the end, the COM slower than QUIET_MPS over the last second);
  - **long walk** (--long S): S seconds at STOP_FROM_MPS, fallen or not;
  - **cost of transport** of each row that ended COT_MIN_M or farther from where its measured part began: the
    joints' mechanical work (the PD torques times the joint speeds, |.|, summed) over the body's
    weight times the length of the COM's path, dimensionless (runtime_c's offset trace).

Written to OUT: walk_report.json (every number), walk_report.md (the table) and walk_report.png
(commanded against measured speed, the footsteps of one walk seen from above, and the cost of
transport against the speed walked).
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ontogeny.core import controller, stepper
from ontogeny.core.paths import TRAINED_DIR
from ontogeny.train import walk_search
from ontogeny.train.step_search import StepRig

FORWARD = (-0.5, 0.3, 0.6, 0.9, 1.2, 1.5)
SIDE = (0.2, -0.2)
TURN = ((0.6, 0.5), (0.6, -0.5), (0.6, 1.0), (0.0, 0.5))  # (forward m/s, turn rad/s)
DURATION_S, SETTLE_S = 12.0, walk_search.SETTLE_S
STOP_FROM_MPS, STOP_AT_S, STOP_END_S, QUIET_MPS = 1.0, 6.0, 12.0, 0.05
COT_MIN_M, G = 0.5, 9.81  # a cost of transport over less than this distance says little
TAKEN = 15 + stepper.NOFF + 3  # the step trace's column of steps taken (ont_offset.h's ONT_STEP_TRACE)


def track(rig: StepRig, p, forward: float, left: float, turn: float = 0.0) -> dict:
    m = walk_search.measure(rig, p, [(0.0, forward, left, turn)], DURATION_S)
    seg = m["segments"][0]
    got = (None, None, None) if seg is None else seg[3:]
    return {"forward_mps": forward, "left_mps": left, "turn_radps": turn, "fell": m["fell"], "fall_s": m["fall_s"],
            "steps": m["steps"], "measured_forward_mps": got[0], "measured_left_mps": got[1],
            "measured_turn_radps": got[2],
            "forward_error_mps": None if seg is None else abs(got[0] - forward),
            "left_error_mps": None if seg is None else abs(got[1] - left),
            "turn_error_radps": None if seg is None else abs(got[2] - turn),
            "slip_per_step_m": m["slip_per_step_m"], "cost_of_transport": cost_of_transport(rig, m["segment_work"][0])}


def cost_of_transport(rig: StepRig, work) -> float | None:
    """The joints' work over the weight times the COM's path, for a segment of COT_MIN_M or more."""
    if work is None or work[2] < COT_MIN_M:  # in place (its sway's path is no distance walked)
        return None
    return work[0] / (rig.mass_kg * G * work[1])


def stop(rig: StepRig, p) -> dict:
    sched = [(0.0, STOP_FROM_MPS, 0.0), (STOP_AT_S, 0.0, 0.0)]
    fell, t_fall, taken, tr, ot = rig.run(p, None, duration_s=STOP_END_S, commands=sched, trace=True,
                                          stop_on_fall=True, offset_trace=True)
    k_stop = int(round(STOP_AT_S * rig.control_hz))
    before = int(tr[k_stop - 1, TAKEN]) if not fell or t_fall > STOP_AT_S else None
    last = ot[~np.isnan(ot[:, 0])]
    tail = last[last[:, 0] >= last[-1, 0] - 1.0]
    speed = float(np.hypot(tail[-1, 11] - tail[0, 11], tail[-1, 12] - tail[0, 12]) / max(tail[-1, 0] - tail[0, 0], 1e-9))
    k1 = max(0, len(last) - 1 - int(round(rig.control_hz)))  # the steps in the last second: 0 is a quiet stance
    steps_last = None if fell else int(tr[len(last) - 1, TAKEN] - tr[k1, TAKEN])
    return {"from_mps": STOP_FROM_MPS, "stop_at_s": STOP_AT_S, "fell": fell, "fall_s": t_fall,
            "steps_after_stop": None if before is None else taken - before, "speed_last_second_mps": speed,
            "standing": (not fell) and speed < QUIET_MPS, "steps_last_second": steps_last}


def _stop_word(s: dict) -> str:
    """Where the stop ended: moving on, in place but stepping (the march), or standing still."""
    if not s["standing"]:
        return "not in place"
    if s.get("steps_last_second"):
        return f"in place, but stepping: {s['steps_last_second']} steps in the last second"
    return "standing still"


def long_walk(rig: StepRig, p, seconds: float) -> dict:
    fell, t_fall, taken, _ = rig.run(p, None, duration_s=seconds, commands=[(0.0, STOP_FROM_MPS, 0.0)])
    return {"forward_mps": STOP_FROM_MPS, "seconds": seconds, "fell": fell, "fall_s": t_fall, "steps": taken}


def footsteps(rig: StepRig, p, forward: float, turn: float = 0.0) -> np.ndarray:
    """The soles' world x, y at each touchdown of a walk at this speed and turn rate (rows: x, y,
    0 right / 1 left)."""
    _f, _t, _n, _tr, ot = rig.run(p, None, duration_s=DURATION_S, commands=[(0.0, forward, 0.0, turn)],
                                  offset_trace=True)
    ot = ot[~np.isnan(ot[:, 0])]
    rows = []
    contact = p[stepper.IDX["contact_height_m"]]  # the stepper's own touchdown height
    for leg, (h, x, y) in enumerate(((4, 7, 8), (5, 9, 10))):
        down = ot[:, h] < contact
        for k in np.flatnonzero(down[1:] & ~down[:-1]) + 1:
            rows.append((ot[k, x], ot[k, y], leg))
    return np.array(rows) if rows else np.zeros((0, 3))


def report(run, out: Path | None = None, forward=FORWARD, side=SIDE, turn=TURN, long_s: float = 0.0,
           threads: int = 2, without=()) -> dict:
    rig = StepRig(run, threads=threads, without=without)
    if rig.ctl.step is None:
        raise ValueError(f"{rig.path}: key 'step': the controller has no stepper; walk-report measures one that steps")
    p = stepper.vector(rig.ctl.step)
    cmds = [(f, 0.0, 0.0) for f in forward] + [(0.0, s, 0.0) for s in side] + [(f, 0.0, w) for f, w in turn]
    with ThreadPoolExecutor(threads) as pool:
        rows = list(pool.map(lambda c: track(rig, p, *c), cmds))
    result = {"controller": str(rig.path), "hash": rig.ctl.compute_hash(), "duration_s": DURATION_S,
              "settle_s": SETTLE_S, "tracking": rows, "stop": stop(rig, p)}
    fwd = [r for r in rows if r["left_mps"] == 0.0 and r["turn_radps"] == 0.0 and 0.3 <= r["forward_mps"] <= 1.2]
    for key, col in (("forward_0.3_1.2_error_mean_mps", "forward_error_mps"), ("forward_0.3_1.2_drift_mean_mps",
                                                                             "left_error_mps")):
        errs = [r[col] for r in fwd]
        result[key] = None if not errs or any(e is None for e in errs) else float(np.mean(errs))
    if long_s > 0:
        result["long_walk"] = long_walk(rig, p, long_s)
    result["footsteps"] = footsteps(rig, p, 0.9).tolist()
    result["footsteps_turning"] = footsteps(rig, p, 0.6, 0.5).tolist()  # 0.6 m/s turning 0.5 rad/s
    out = Path(out) if out is not None else default_out(rig.path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: expected a folder, it is a file")
    out.mkdir(parents=True, exist_ok=True)
    controller.write_atomic(out / "walk_report.json", json.dumps(result, indent=1) + "\n")
    controller.write_atomic(out / "walk_report.md", markdown(result))
    plot(result, out / "walk_report.png")
    return result


def default_out(path: Path) -> Path:
    """RUN/walk_report; for a shipped controller (in the package) runs/walk_report/NAME here."""
    if path.parent.resolve().is_relative_to(TRAINED_DIR.resolve()):
        return Path("runs") / "walk_report" / path.parent.name
    return path.parent / "walk_report"


def _num(v, fmt: str = "{:+.2f}") -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def markdown(r: dict) -> str:
    lines = [f"# Walking: `{r['controller']}`", "",
             f"Commanded from rest at 0 s; measured from {r['settle_s']:g} s to {r['duration_s']:g} s: the COM's mean "
             "velocity in the heading frame (forward, left) and the heading's turn rate (runtime_c's episode; "
             "`ontogeny walk-report`).", "",
             "| forward (m/s) | left (m/s) | turn (rad/s) | measured forward | measured left | measured turn | "
             "\\|forward error\\| | \\|left error\\| | \\|turn error\\| | fell at (s) | steps | slip per step (cm) | "
             "cost of transport |",
             "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for t in r["tracking"]:
        lines.append(f"| {t['forward_mps']:+.2f} | {t['left_mps']:+.2f} | {t['turn_radps']:+.2f} | "
                     f"{_num(t['measured_forward_mps'])} | {_num(t['measured_left_mps'])} | "
                     f"{_num(t['measured_turn_radps'])} | {_num(t['forward_error_mps'], '{:.2f}')} | "
                     f"{_num(t['left_error_mps'], '{:.2f}')} | {_num(t['turn_error_radps'], '{:.2f}')} | "
                     f"{_num(t['fall_s'], '{:.1f}') if t['fell'] else '-'} | {t['steps']} | "
                     f"{100 * t['slip_per_step_m']:.1f} | {_num(t.get('cost_of_transport'), '{:.2f}')} |")
    s = r["stop"]
    lines += ["", f"Commanded 0.3-1.2 m/s forward: mean \\|forward error\\| {_num(r['forward_0.3_1.2_error_mean_mps'], '{:.2f}')} m/s, "
              f"mean sideways drift {_num(r['forward_0.3_1.2_drift_mean_mps'], '{:.2f}')} m/s (heading frame).", "",
              f"Stop: {s['from_mps']:g} m/s, then 0, 0 at {s['stop_at_s']:g} s: "
              + (f"fell at {s['fall_s']:.1f} s" if s["fell"] else
                 f"{s['steps_after_stop']} steps after the stop, COM {s['speed_last_second_mps']:.2f} m/s over the last "
                 f"second ({_stop_word(s)})") + "."]
    if "long_walk" in r:
        w = r["long_walk"]
        lines.append(f"Long walk: {w['seconds']:g} s at {w['forward_mps']:g} m/s: "
                     + (f"fell at {w['fall_s']:.1f} s" if w["fell"] else f"no fall, {w['steps']} steps") + ".")
    return "\n".join(lines) + "\n"


def plot(r: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4))
    fw = [t for t in r["tracking"] if t["left_mps"] == 0.0 and t["turn_radps"] == 0.0]
    cmd = [t["forward_mps"] for t in fw]
    a.plot([min(cmd), max(cmd)], [min(cmd), max(cmd)], color="0.7", lw=1, label="commanded")
    a.plot([t["forward_mps"] for t in fw if not t["fell"]], [t["measured_forward_mps"] for t in fw if not t["fell"]], "o",
           label="measured (stood)")
    fell = [t for t in fw if t["fell"]]
    if fell:
        a.plot([t["forward_mps"] for t in fell], [0.0] * len(fell), "x", color="C3", label="fell")
    a.set_xlabel("commanded forward speed (m/s)")
    a.set_ylabel("measured (m/s)")
    a.set_title("speed tracking")
    a.legend(fontsize=8)
    for key, marker, what in (("footsteps", "s", "0.9 m/s"), ("footsteps_turning", "o", "0.6 m/s, 0.5 rad/s")):
        steps = np.asarray(r[key]).reshape(-1, 3)
        for leg, color, name in ((0, "C0", "right"), (1, "C1", "left")):
            s = steps[steps[:, 2] == leg]
            b.plot(s[:, 0], s[:, 1], marker, color=color, ms=4, mfc="none" if marker == "o" else color,
                   label=f"{name} sole, {what}")
    b.set_aspect("equal", adjustable="datalim")
    b.set_xlabel("x (m)")
    b.set_ylabel("y (m)")
    b.set_title("footsteps from above (touchdowns)")
    b.legend(fontsize=8)
    cot = [t for t in r["tracking"] if t.get("cost_of_transport") is not None]
    c.plot([math.hypot(t["measured_forward_mps"], t["measured_left_mps"]) for t in cot],
           [t["cost_of_transport"] for t in cot], "o")
    for t in cot:
        c.annotate(f"{t['forward_mps']:g}, {t['left_mps']:g}, {t['turn_radps']:g}",
                   (math.hypot(t["measured_forward_mps"], t["measured_left_mps"]), t["cost_of_transport"]), fontsize=7,
                   xytext=(3, 3), textcoords="offset points")
    c.set_xlabel("speed walked (m/s)")
    c.set_ylabel("joint work / (weight x distance)")
    c.set_title("cost of transport (labels: the command)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def run_args(a) -> int:
    r = report(a.run, a.out, long_s=a.long, threads=a.threads, without=a.without)
    print(markdown(r), end="")
    return 0
