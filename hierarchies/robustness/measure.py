"""The measurement of `ontogeny robustness` for one controller: bisections through the C harness.

A push of force F for D seconds on the thorax, horizontal, in the world frame, at t = --push-at
(2 s), and the run goes on for --window (6 s) after it (issue 15); the character survived when
the harness's own fall rules did not fire in the whole run ("fell" in its --json report: the
standing module's com_low, foot_high and feet_apart, the same rules `ontogeny harness` reports).
For every (model variant, push duration, direction) a bisection on F: first F = --max-force (a
push that never fells the character is reported as ">= F"), then halving [largest survived,
smallest fallen] from [0, max] until it is --tolerance wide, then 1/4, 1/2 and 3/4 of the result
(MONOTONE_PROBES: does a smaller push fall?). Reported: the largest survived force and its
impulse F * D, the smallest force that fell, how long after the push began that push's fall
came, and any smaller force that fell. Every step is in the JSON.

The harness is built once (harness.build) and its binary runs --threads at a time (default: one
per CPU); the harness is deterministic, so the same RUN and options give the same table.
"""

from __future__ import annotations

import math
import os
import platform
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict
from pathlib import Path

from ontogeny.harness import driver as harness
from ontogeny.robustness.capture_point import capture_bound
from ontogeny.robustness.report import FORMAT, FORMAT_VERSION, staged, write
from ontogeny.robustness.settings import DIRECTIONS, MONOTONE_PROBES, RobustnessError, Settings, parse_variant
from ontogeny.robustness.variants import write_models


def _component(x: float) -> str:
    return "0" if abs(x) < 1e-12 else repr(x)


def push_option(s: Settings, force: float, angle_deg: float, duration: float) -> str:
    a = math.radians(angle_deg)
    return f"{s.body}:{force!r}:{_component(math.cos(a))},{_component(math.sin(a))},0:{s.push_at!r}:{duration!r}"


def trial(b: harness.Build, s: Settings, model: Path | None, force: float = 0.0, angle_deg: float = 0.0,
          duration: float = 0.1) -> dict:
    """One harness run; the behaviour that decides (force 0: no push)."""
    args = ["--duration", repr(s.run_s), "--engine", s.engine, *s.without_args()]
    if model is not None:
        args += ["--model", model]
    if force > 0:
        args += ["--push", push_option(s, force, angle_deg, duration)]
    rep = harness.run_json(b, args, timeout=None)
    beh = rep["behaviour"]
    fall = beh["fall_time_s"]
    return {"force_N": force, "impulse_Ns": force * duration, "fell": bool(beh["fell"]), "fall_time_s": fall,
            "after_push_s": None if fall is None or force == 0 else round(fall - s.push_at, 9), "fall_rule": beh["fall_rule"],
            "min_com_height_m": beh["min_com_height_m"]}


def bisect(run_force, s: Settings, tick=lambda: None) -> dict:
    """The largest force run_force(F) survives, to s.tolerance, from [0, s.max_force]; then the
    monotonicity probes below it. Every run is a step (probe: bisection or monotone)."""
    steps = []

    def probe(f, kind="bisection"):
        r = {**run_force(f), "probe": kind}
        steps.append(r)
        tick()
        return r

    top = probe(s.max_force)
    if not top["fell"]:
        return {"max_survived_N": s.max_force, "capped": True, "min_fell_N": None, "after_push_s": None,
                "fall_rule": None, "fell_below_N": [], "steps": steps}
    lo, hi, fell = 0.0, s.max_force, top
    while hi - lo > s.tolerance:
        mid = (lo + hi) / 2
        r = probe(mid)
        if r["fell"]:
            hi, fell = mid, r
        else:
            lo = mid
    done = {st["force_N"] for st in steps}  # every force below lo that was run survived
    below = [probe(lo * k, "monotone") for k in MONOTONE_PROBES if lo * k > 0 and lo * k not in done]
    return {"max_survived_N": lo, "capped": False, "min_fell_N": hi, "after_push_s": fell["after_push_s"],
            "fall_rule": fell["fall_rule"], "fell_below_N": [r["force_N"] for r in below if r["fell"]], "steps": steps}



def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _behaviour_equal(a: dict, b: dict) -> bool:
    return all(a[k] == b[k] for k in ("fell", "fall_time_s", "fall_rule", "min_com_height_m"))


def measure(run, out: Path, s: Settings, progress: bool = True) -> dict:
    """The whole measurement for one controller; writes OUT/robustness.{json,md,png}, OUT/models/
    (all or nothing: report.staged)."""
    t0 = time.perf_counter()
    path = harness.controller_path(run)
    b = harness.build(path, engine=s.engine)
    import mujoco

    base = Path(s.model) if s.model else b.tasks.model
    m = mujoco.MjModel.from_xml_path(str(base))
    if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, s.body) < 0:
        raise RobustnessError(f"--body {s.body!r}: the model {base} has no such body")
    bad = [n for n in s.without if n not in b.controller.module_names]
    if bad:
        raise RobustnessError(f"--without {bad[0]!r}: expected modules of {path} ({', '.join(b.controller.module_names)})")
    out = Path(out)
    with staged(out) as stage:
        result = _measure(b, path, base, s, out, stage, progress, t0)
    return result


def _measure(b, path: Path, base: Path, s: Settings, out: Path, stage: Path, progress: bool, t0: float) -> dict:
    """measure's runs, written into the staging folder; paths recorded as they will be in OUT."""
    from tqdm import tqdm

    models = write_models(base, s.variants, stage / "models")
    cells = [(v, dur, name) for v in s.variants for dur in s.durations for name in s.directions]
    bar = tqdm(total=5 + len(s.variants) + len(cells) * s.max_steps(), unit="run", disable=not progress,
               desc=f"robustness {path.parent.name}", dynamic_ncols=True)
    lock = threading.Lock()

    def tick(n=1):
        with lock:
            bar.update(n)

    def model_of(v):
        return s.model if v == "nominal" else models[v]

    stop = threading.Event()  # set when one run fails or on Ctrl-C: the queued runs are dropped

    def run_one(model, force=0.0, angle=0.0, dur=s.durations[0]):
        if stop.is_set():
            raise RobustnessError("stopped")
        return trial(b, s, model, force, angle, dur)

    def cell(c):
        v, dur, name = c
        if unpushed[v]["fell"]:
            tick(s.max_steps())
            return None
        res = bisect(lambda f: run_one(model_of(v), f, DIRECTIONS[name], dur), s, tick)
        tick(s.max_steps() - len(res["steps"]))
        return res

    pool = ThreadPoolExecutor(max_workers=s.threads)
    try:
        # the nominal copy against the model it copies (the controller's, or --model): unpushed and one mid push
        mid = min(s.max_force, 100.0)
        check_args = [(s.model, 0.0), (models["nominal"], 0.0), (s.model, mid), (models["nominal"], mid)]
        checks = list(pool.map(lambda a: run_one(*a), check_args))
        unpushed = dict(zip(s.variants, pool.map(lambda v: run_one(model_of(v)), s.variants)))
        tick(4 + len(s.variants))
        results = list(pool.map(cell, cells))
        bound = capture_bound(b, s, stage)
        tick()
    except BaseException:
        stop.set()
        pool.shutdown(wait=False, cancel_futures=True)
        bar.close()
        raise
    pool.shutdown()
    bar.close()
    nominal_check = {"equal": _behaviour_equal(checks[0], checks[1]) and _behaviour_equal(checks[2], checks[3]),
                     "default_model": [checks[0], checks[2]], "nominal_copy": [checks[1], checks[3]],
                     "push_N": mid}
    variants = []
    for v in s.variants:
        kind, value = parse_variant(v)
        rows = []
        for (cv, dur, name), res in zip(cells, results):
            if cv != v:
                continue
            row = {"direction": name, "angle_deg": DIRECTIONS[name], "duration_s": dur}
            if res is None:
                row.update(max_survived_N=None, capped=False, min_fell_N=None, after_push_s=None, fall_rule=None,
                           fell_below_N=[], steps=[])
            else:
                row.update(res)
            row["max_survived_Ns"] = None if row["max_survived_N"] is None else row["max_survived_N"] * dur
            rows.append(row)
        variants.append({"name": v, "kind": kind, "value": value,
                         "model": None if v == "nominal" else _show(out / "models" / models[v].name),
                         "unpushed": unpushed[v], "cells": rows})
    wall = time.perf_counter() - t0
    result = {"format": FORMAT, "format_version": FORMAT_VERSION, "controller": str(path),
              "controller_hash": b.controller.hash, "name": run_name(path), "model": _show(base),
              "harness": _show(b.exe), "settings": asdict(s), "fall_rules": list(b.tasks.fall.fail),
              "capture_point": bound, "nominal_check": nominal_check, "variants": variants,
              "runs": sum(len(r["steps"]) for v in variants for r in v["cells"]) + 4 + len(s.variants) + 1,
              "host": {"cpu": _cpu(), "cpus": os.cpu_count(), "threads": s.threads}, "wall_s": wall}
    write(result, stage)
    return result


def _show(path) -> str:
    """A path as given relative to the current folder where it is inside it (results travel)."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def run_name(path: Path) -> str:
    """A run's name in the tables: its folder for RUN/controller.json, else the file's stem."""
    return path.parent.name if path.name == "controller.json" else path.stem
