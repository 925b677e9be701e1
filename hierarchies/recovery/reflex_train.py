"""Train a step reflex for a controller (issue 15): `ontogeny reflex-train BASE OUT`.

The step reflex (`ontogeny.core.reflex`) plays a recorded step schedule when a push is felt. This
makes the schedules and their thresholds from the controller alone, per direction:

 1. **Scan** the controller without a reflex: stood or fell under the 0.1 s thorax push at 2 s,
    every STEP newtons up to `top` + 60; F0 is the first force it falls at. The same runs give
    each force's first-frame velocity jump, what the reflex's detector sees.
 2. **Bands**, from F0 up. A band's schedule is searched (`reflex_search.search`, CMA-ES) on
    `per_band` forces over the `window` newtons from the lowest force still uncovered, and swept
    every STEP newtons; it takes over at that force (or the first it stands above it) and covers
    the run of forces it stands from there. The next band starts above that run, from this
    band's schedule with half the initial step size (a harder push wants a bigger step of the
    same kind, which is a short search from the last one), until `top` is covered or `max_bands` are made. Forces sampled 20 N
    apart: one schedule searched on forces 30 N apart stood all of them and fell between two.
 3. **Thresholds**: a band fires for pushes whose first-frame jump is over the midpoint of the
    jumps of its first covered force and the force STEP below it; of the bands over, the
    detector picks the one with the largest threshold, so each band plays where it takes over.

It writes OUT/controller.json (BASE with the reflex), OUT/reflex-train/ (each band's schedule,
settings.json, the search in progress) and OUT/reflex-train.json: per direction F0, the bands,
what each search cost (generations, evaluations, seconds) and the coverage, stood or fell every
STEP newtons with the reflex (the rig's verdicts, which are the harness's: the schedule fires on
the frame the detector does). Its `seconds` is the wall clock of every session on OUT, summed
(`sessions_s`); a band's `seconds` is its search's, over sessions; a direction's, this session's. A killed run resumes where it stopped: finished bands are kept, the
search in progress goes on from its last generation. The evaluation budget makes it
reproducible: the same seed and settings give the same controller, whatever `threads`.
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ontogeny.core import checks
from ontogeny.core import controller as ctlmod
from ontogeny.core import reflex
from ontogeny.recovery import reflex_search as rs

STEP = 10.0  # N, the force grid of the scans
SETTINGS = ("directions", "top", "window", "per_band", "max_bands", "evaluations", "seed", "sigma", "worst_weight",
            "base_hash")
DEFAULTS = {"directions": ["forward", "backward", "left", "right"], "top": 600.0, "window": 60.0, "per_band": 4,
            "max_bands": 8, "evaluations": 40000, "seed": 1, "sigma": rs.SIGMA0, "worst_weight": rs.WORST_WEIGHT}
# the trace column of the sensed velocity along each direction's axis (ont_offset.h: 14 forward, 15 left), and its sign
AXIS = {d: (14 + axis, sign) for d, (axis, sign) in reflex.DIRECTIONS.items()}


class ReflexTrainError(ValueError):
    """Settings or a work folder that cannot be used; names the file and the key."""


def grid(lo: float, hi: float) -> list:
    """Forces lo, lo + STEP, ..., hi (N)."""
    n = int(round((hi - lo) / STEP))
    return [round(lo + i * STEP, 6) for i in range(n + 1)] if n >= 0 else []


def band_forces(lo: float, hi: float, per_band: int, window: float) -> list:
    """per_band forces evenly over [lo, min(hi, lo + window)], on the STEP grid, distinct."""
    b = min(hi, lo + window)
    return sorted({round(round(f / STEP) * STEP, 6) for f in np.linspace(lo, b, per_band)})


def scan(rig: rs.PushRig, direction: str, forces, knots=None) -> tuple:
    """(stood per force, first-frame velocity jump per force, m/s) with the schedule firing
    with the push (knots None: the controller alone), on the rig's threads."""
    col, sign = AXIS[direction]
    off = rig.offsets(knots)

    def one(f):
        r, _t, _s, tr = rig.run(direction, f, knots, trace=True, from_rest=False, stop_on_fall=True, off=off)
        return not r, sign * (tr[rig.onset + 1, col] - tr[rig.onset, col])

    with ThreadPoolExecutor(rig.threads) as pool:
        pairs = list(pool.map(one, forces))
    return [p[0] for p in pairs], [p[1] for p in pairs]


def covered_to(forces, stood, start: float) -> float:
    """The last force of the run of stood forces that begins at `start` (stood)."""
    i = forces.index(start)
    while i + 1 < len(forces) and stood[i + 1]:
        i += 1
    return forces[i]


def read(path: Path, what: str):
    """A JSON work file (checks.read_json: a refusal naming it)."""
    return checks.read_json(path, ReflexTrainError, f"expected {what}",
                            f"; expected {what} written by ontogeny reflex-train (delete it to redo that step)")


def read_checkpoint(path: Path, n: int) -> dict:
    """A search checkpoint (JSON, plain data: reflex_search.check_state), or a refusal naming it."""
    state = read(path, "a search checkpoint")
    try:
        rs.check_state(state, n)
    except ValueError as exc:
        raise ReflexTrainError(f"{path}: {exc}; expected a search checkpoint written by ontogeny reflex-train "
                               f"(delete it to restart that band's search)") from None
    return state


def read_band(path: Path) -> dict:
    """A finished band's JSON (what train_direction writes), checked key by key, or a refusal naming it."""
    band = checks.mapping(read(path, "a finished band"), ReflexTrainError, path, "(the document)")
    E, redo = ReflexTrainError, "; delete it to redo that band"
    try:
        for key in ("knots_rad", "forces_N", "sweep_forces_N", "stood", "covers_N", "generations", "evaluations", "seconds"):
            checks.required(band, key, E, path)
        knots = checks.array(band["knots_rad"], E, path, "knots_rad", lo=len(rs.KNOTS_S), hi=len(rs.KNOTS_S),
                             what=f"a list of {len(rs.KNOTS_S)} rows")
        for i, row in enumerate(knots):
            checks.array(row, E, path, f"knots_rad[{i}]", lo=len(rs.DOFS), hi=len(rs.DOFS),
                         what=f"a list of {len(rs.DOFS)} numbers")
            for j, v in enumerate(row):
                checks.number(v, E, path, f"knots_rad[{i}][{j}]", lo=-rs.BOUND, hi=rs.BOUND)
        for key in ("forces_N", "sweep_forces_N"):
            for i, v in enumerate(checks.array(band[key], E, path, key, lo=1, hi=100_000)):
                checks.number(v, E, path, f"{key}[{i}]", lo=0.0)
        stood = band["stood"]
        if not isinstance(stood, str) or len(stood) != len(band["sweep_forces_N"]) or set(stood) - {"#", "."}:
            checks.refuse(E, path, "stood", f"a string of '#' and '.', one per sweep force ({len(band['sweep_forces_N'])})",
                          stood)
        if band["covers_N"] is not None:
            lo, hi = checks.array(band["covers_N"], E, path, "covers_N", lo=2, hi=2, what="null or [from, to] in N")
            if checks.number(lo, E, path, "covers_N[0]", lo=0.0) > checks.number(hi, E, path, "covers_N[1]", lo=0.0):
                checks.refuse(E, path, "covers_N", "[from, to] with from <= to", band["covers_N"])
        if "threshold" in band:
            checks.number(band["threshold"], E, path, "threshold")
        for key in ("generations", "evaluations"):
            checks.integer(band[key], E, path, key, lo=0)
        checks.number(band["seconds"], E, path, "seconds", lo=0.0)
    except ReflexTrainError as exc:
        raise ReflexTrainError(f"{exc}{redo}") from None
    return band


class _Work:
    """OUT/reflex-train/: settings.json, a finished band's JSON, the search in progress."""

    def __init__(self, folder: Path, settings: dict):
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / "settings.json"
        if path.is_file():
            old = checks.mapping(read(path, "the run's settings"), ReflexTrainError, path, "(the document)")
            for key in SETTINGS:
                if old.get(key) != settings[key]:
                    raise ReflexTrainError(f"{path}: {key} is {old.get(key)!r} there but {settings[key]!r} now; "
                                           f"resume with the same settings or use another OUT")
        else:
            ctlmod.write_atomic(path, json.dumps({k: settings[k] for k in SETTINGS}, indent=1) + "\n")

    def band(self, direction: str, k: int) -> Path:
        return self.folder / f"{direction}-band{k + 1}.json"

    def checkpoint(self, direction: str, k: int) -> Path:
        return self.folder / f"{direction}-band{k + 1}.search.json"


def train_direction(rig: rs.PushRig, work: _Work, direction: str, st: dict, log) -> dict:
    """Scan, bands and thresholds for one direction (module docstring)."""
    t0 = time.time()
    top = st["top"]
    forces = grid(0.0, top + 60.0)
    alone, jumps = scan(rig, direction, forces)
    jump = dict(zip(forces, jumps))
    if not alone[0]:
        raise ReflexTrainError(f"{rig.path}: the controller falls without a push ({direction} scan at 0 N); "
                               f"expected one that stands")
    f0 = next((f for f, s in zip(forces, alone) if not s), None)
    out = {"direction": direction, "first_fall_alone_N": f0, "bands": [], "scan_seconds": round(time.time() - t0, 1)}
    if f0 is None or f0 > top:
        log(f"{direction}: stands every force up to {top:g} N alone (--top); no band")
        return out
    lo, init = f0, None
    for k in range(st["max_bands"]):
        if lo > top:
            break
        path = work.band(direction, k)
        if path.is_file():
            band = read_band(path)
        else:
            searched = band_forces(lo, top, st["per_band"], st["window"])
            ck = work.checkpoint(direction, k)
            state = read_checkpoint(ck, len(rs.KNOTS_S) * len(rs.DOFS)) if ck.is_file() else None

            def save(state, ck=ck, k=k, searched=searched):
                ctlmod.write_atomic(ck, json.dumps(state) + "\n")
                stood = sum(x < rs.STOOD for x in state["best_scores"])
                log(f"{direction} band {k + 1} ({searched[0]:g}-{searched[-1]:g} N): gen {state['generations']}, "
                    f"{state['evaluations']} episodes, best stands {stood}/{len(searched)}, {state['seconds']:.0f} s",
                    progress=True)

            res = rs.search(rig, direction, searched, st["evaluations"], st["seed"] + k, init=init,
                            sigma0=st["sigma"] if init is None else st["sigma"] / 2, worst_weight=st["worst_weight"],
                            state=state, on_generation=save)
            knots = np.array(res["knots_rad"])
            # from lo up: the band fires only from where it takes over (below, lower bands play)
            sweep_forces = grid(lo, top + 60.0)
            stood, _ = scan(rig, direction, sweep_forces, knots)
            # the band takes over at `lo`, or at the lowest force it stands above lo
            start = next((f for f, s in zip(sweep_forces, stood) if s and f >= lo), None)
            band = {**res, "sweep_forces_N": sweep_forces, "stood": "".join("#" if s else "." for s in stood),
                    "covers_N": None if start is None else [start, covered_to(sweep_forces, stood, start)]}
            if start is not None:
                # fire from `start`: the midpoint of its first-frame jump and the one STEP below
                band["threshold"] = round(0.5 * (jump[start] + jump[round(start - STEP, 6)]), 6)
            ctlmod.write_atomic(path, json.dumps(band, indent=1) + "\n")
            ck.unlink(missing_ok=True)
        out["bands"].append(band)
        log(f"{direction} band {k + 1}: searched {', '.join(f'{f:g}' for f in band['forces_N'])} N, "
            f"{band['generations']} generations, {band['evaluations']} episodes, {band['seconds']:.0f} s; "
            f"covers {band['covers_N']} N")
        if band["covers_N"] is None:
            break
        lo, init = round(band["covers_N"][1] + STEP, 6), band["knots_rad"]
    out["coverage"] = coverage(forces, alone, jumps, out["bands"])
    out["seconds"] = round(time.time() - t0, 1)
    return out


def coverage(forces, alone, jumps, bands) -> dict:
    """Stood or fell at every force with the reflex: the band whose threshold is the largest
    under the force's jump plays (stood as its sweep says), else the controller alone."""
    usable = [b for b in bands if b.get("threshold") is not None]
    marks = []
    for f, s, j in zip(forces, alone, jumps):
        fire = [b for b in usable if j > b["threshold"]]
        if fire:
            b = max(fire, key=lambda b: b["threshold"])
            sw = b["sweep_forces_N"]
            s = f in sw and b["stood"][sw.index(f)] == "#"
        marks.append("#" if s else ".")
    first_fall = next((f for f, m in zip(forces, marks) if m == "."), None)
    return {"forces_N": [forces[0], forces[-1], STEP], "stood": "".join(marks),
            "all_stood_below_N": first_fall, "stood_of": f"{marks.count('#')}/{len(marks)}"}


def train(base, out, settings: dict, threads: int = 1, log=print) -> dict:
    """Everything the module docstring says; returns the report (also OUT/reflex-train.json)."""
    from ontogeny.harness.driver import controller_path

    path = controller_path(base)
    ctl = ctlmod.load(path)
    st = {**DEFAULTS, **{k: v for k, v in settings.items() if v is not None}}
    if not all(st["directions"]) or len(set(st["directions"])) != len(st["directions"]):
        raise ReflexTrainError(f"--directions: {','.join(st['directions'])!r}: expected a comma-separated list of "
                               f"distinct directions from {', '.join(rs.PUSH_VECTORS)}")
    if Path(out).resolve() == path.parent.resolve():
        raise ReflexTrainError(f"OUT {out}: is BASE's own folder; expected another folder (BASE stays as it is)")
    if path.parent.resolve() in Path(out).resolve().parents:
        raise ReflexTrainError(f"OUT {out}: is inside BASE's folder {path.parent}; expected a folder outside it "
                               "(BASE stays as it is)")
    unknown = [d for d in st["directions"] if d not in rs.PUSH_VECTORS]
    if unknown:
        raise ReflexTrainError(f"--directions: {unknown[0]!r} is not a direction (expected some of {', '.join(rs.PUSH_VECTORS)})")
    st["base_hash"] = ctl.hash
    if len(st["directions"]) * st["max_bands"] > reflex.MAX_SCHEDULES:
        raise ReflexTrainError(f"--max-bands: {st['max_bands']} bands in each of {len(st['directions'])} directions "
                               f"could make more schedules than a reflex holds (expected at most "
                               f"{reflex.MAX_SCHEDULES // len(st['directions'])})")
    if not {"vel_forward", "vel_left"} <= {i["name"] for i in ctl.inputs}:
        raise ReflexTrainError(f"{path}: key 'inputs': a step reflex needs vel_forward and vel_left among them (its "
                               f"detector reads them); train BASE with the recovery inputs")
    out = Path(out)
    rig = rs.PushRig(path, threads=threads)
    zero = rig.schedule(np.zeros((len(rs.KNOTS_S), len(rs.DOFS))))
    reflex.with_reflex(ctl, {"arm_s": reflex.ARM_S, "quiet": reflex.QUIET, "schedules": [zero]}, path)  # before hours of search
    if (out / "controller.json").exists() and not (out / "reflex-train").is_dir():
        raise ReflexTrainError(f"OUT {out}: holds a controller.json that reflex-train did not make; expected a new folder "
                               "or one a reflex-train run left")
    # what this run makes, removed again after a refusal (a kill leaves the work: resume)
    made = [p for p in (out, out / "reflex-train", out / "reflex-train" / "settings.json") if not p.exists()]
    try:
        return _train(ctl, base, out, rig, st, threads, log)
    except ReflexTrainError:
        import shutil

        if made:
            first = made[0]  # the outermost path this run made: everything in it is this run's
            shutil.rmtree(first, ignore_errors=True) if first.is_dir() else first.unlink(missing_ok=True)
        raise


def _train(ctl, base, out: Path, rig, st: dict, threads: int, log) -> dict:
    work = _Work(out / "reflex-train", st)
    t0 = time.time()
    report = {"base": str(base), "settings": {k: st[k] for k in SETTINGS}, "threads": threads, "directions": {}}
    for d in st["directions"]:
        report["directions"][d] = train_direction(rig, work, d, st, log)
    schedules = []
    for d, r in report["directions"].items():
        for k, b in enumerate(r["bands"]):
            if b.get("threshold") is not None:
                schedules.append({**rig.schedule(b["knots_rad"], d, b["threshold"]),
                                  "source": f"reflex-train/{d}-band{k + 1}.json"})
    # the wall clock of every session on this OUT, summed (a resumed run reports its whole cost)
    before = out / "reflex-train.json"
    old = read(before, "the report") if before.is_file() else {}
    prior = old.get("sessions_s") or ([old["seconds"]] if "seconds" in old else [])  # older reports: one session
    report["sessions_s"] = [*prior, round(time.time() - t0, 1)]
    report["seconds"] = round(sum(report["sessions_s"]), 1)
    report["searches"] = {"bands": sum(len(r["bands"]) for r in report["directions"].values()),
                          "generations": sum(b["generations"] for r in report["directions"].values() for b in r["bands"]),
                          "evaluations": sum(b["evaluations"] for r in report["directions"].values() for b in r["bands"])}
    if not schedules:
        needed = [d for d, r in report["directions"].items() if r["bands"]]
        why = (f"no band of {', '.join(needed)} stood the pushes it was searched on after "
               f"{report['searches']['evaluations']} evaluations (expected a larger --evaluations)" if needed else
               f"the controller stands every push up to --top ({st['top']:g} N) alone: no direction needs a reflex")
        raise ReflexTrainError(f"OUT {out}: {why}, so there is no reflex to write; nothing written")
    made = reflex.with_reflex(ctl, {"arm_s": reflex.ARM_S, "quiet": reflex.QUIET, "schedules": schedules})
    # the report, then the controller (its presence says the run is done; a kill between: a resume rewrites both)
    ctlmod.write_atomic(out / "reflex-train.json", json.dumps(report, indent=1) + "\n")
    ctlmod.save(made, out / "controller.json")
    return report


class Log:
    """Lines on stderr, and the search in progress on one tqdm line (progress=True messages)."""

    def __init__(self, quiet: bool = False):
        from tqdm import tqdm

        self.tqdm, self.quiet, self.bar = tqdm, quiet, None

    def __call__(self, message: str, progress: bool = False) -> None:
        if self.quiet:
            return
        if progress:
            if self.bar is None:
                self.bar = self.tqdm(total=0, bar_format="{desc}", file=sys.stderr, leave=False)
            self.bar.set_description_str(message)
        else:
            self.close()
            print(message, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def summary(report: dict) -> str:
    """The report as a table, one row per direction."""
    rows = ["| direction | alone falls at | bands (covers, N) | searches: generations / episodes / s | stood with the reflex, "
            "every 10 N from 0 | all stood below |", "| --- | ---: | --- | --- | --- | ---: |"]
    for d, r in report["directions"].items():
        cov = r.get("coverage", {})
        bands = ", ".join(f"{b['covers_N'][0]:g}-{b['covers_N'][1]:g}" if b["covers_N"] else "none" for b in r["bands"])
        cost = ", ".join(f"{b['generations']} / {b['evaluations']} / {b['seconds']:.0f}" for b in r["bands"])
        rows.append(f"| {d} | {r['first_fall_alone_N']} N | {bands or '-'} | {cost or '-'} | `{cov.get('stood', '')}` | "
                    f"{cov.get('all_stood_below_N')} N |")
    s = report["searches"]
    rows.append(f"\n{s['bands']} searches, {s['generations']} generations, {s['evaluations']} episodes, "
                f"{report['seconds']:.0f} s on {report['threads']} threads.")
    return "\n".join(rows)
