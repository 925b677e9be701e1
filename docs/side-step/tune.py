"""Tune ontogeny.recovery.stepping_side's numbers with CMA-ES (issue 15): sideways 0.1 s thorax pushes at
2 s on the shipped recovery (+ the forward stepping prior), 8 s episodes in the harness's loop
(runtime_c/ont_offset.c, through docs/push-feasibility/probe.py: every module on, the reach state machine, the harness's
fall rules), maximising pushes stood, then seconds to the fall.

    nice -n 10 .venv/bin/python docs/side-step/tune.py search --swing out --seconds 600 --seed 1
    nice -n 10 .venv/bin/python docs/side-step/tune.py sweep docs/side-step/out-s1.json
    nice -n 10 .venv/bin/python docs/side-step/tune.py harness-sweep docs/side-step/controller.json

One thread; the seed and --evaluations fix the result (a --seconds budget stops where the clock
says). `search` writes docs/side-step/SWING-sSEED.json (the numbers, the score, the sweep).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict, fields
from pathlib import Path

import cma
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "push-feasibility"))
import probe as probemod  # noqa: E402

from ontogeny.core import runtime  # noqa: E402
from ontogeny.recovery import stepping, stepping_side
from ontogeny.core.paths import DEFAULT_MODEL  # noqa: E402

FORCES = (180, 240, 300, 360, 400, 440)
SWEEP = tuple(range(180, 461, 20))
# the numbers CMA-ES moves, each with its scale (CMA-ES works in x / scale), and bounds
TUNED = {"threshold_m": (0.05, 0.0, 0.2), "steepness": (2.0, 0.5, 10.0), "roll_gain": (1.0, -5.0, 5.0),
         "swing_adduction_rad": (0.3, -0.52, 0.35), "swing_flexion_rad": (0.3, -0.5, 1.2), "knee_rad": (0.4, 0.0, 1.5),
         "step_m": (0.1, -0.2, 0.6), "stance_adduction_rad": (0.3, -0.52, 0.35), "bend_rad": (0.3, -0.5, 0.5),
         "lean_rad": (0.3, -0.6, 0.6), "progress_gain": (0.5, 0.2, 4.0)}
START = {"out": stepping_side.SideStep(swing="out"),
         "cross": stepping_side.SideStep(swing="cross", swing_adduction_rad=0.3, swing_flexion_rad=0.4, step_m=0.1)}


class Tuner:
    def __init__(self, forward: bool = True, base=probemod.RUN):
        self.probe = probemod.Probe(base)
        self.base = stepping.add_step(self.probe.ctl, DEFAULT_MODEL) if forward else self.probe.ctl
        self.w = stepping.omega(DEFAULT_MODEL)

    def prior(self, swing: str, x) -> stepping_side.SideStep:
        d = asdict(START[swing])
        for (name, (sc, lo, hi)), v in zip(TUNED.items(), x):
            d[name] = float(np.clip(v * sc, lo, hi))
        return stepping_side.SideStep(**d)

    def x0(self, prior: stepping_side.SideStep):
        return [getattr(prior, n) / sc for n, (sc, _, _) in TUNED.items()]

    def use(self, prior):
        ctl = stepping_side.add_side_step(self.base, DEFAULT_MODEL, prior) if prior else self.base
        self.probe.net = runtime.NetHandle(ctl.net)

    def episode(self, direction: str, force: float):
        """(stood?, seconds from the onset to the fall, at most 6)."""
        r, t_fall, _ = self.probe.run(direction, force)
        return (not r), (probemod.WINDOW_S if not r else max(0.0, t_fall - probemod.PUSH_AT))

    def score(self, prior, forces=FORCES) -> tuple[float, dict]:
        self.use(prior)
        stood0, _ = self.episode("left", 0.0)
        res, total = {}, 0.0 if stood0 else -20.0
        for d in ("left", "right"):
            for f in forces:
                ok, t = self.episode(d, f)
                res[f"{d} {f}"] = ok
                total += 1.0 if ok else 0.5 * t / probemod.WINDOW_S
        return total, res


def search(t: Tuner, swing: str, seconds: float, evaluations: int, seed: int, popsize: int,
           start: stepping_side.SideStep | None = None) -> dict:
    x0 = t.x0(start or START[swing])
    es = cma.CMAEvolutionStrategy(x0, 0.5, {"seed": seed, "verbose": -9, "popsize": popsize, "maxfevals": evaluations})
    t0, best, best_f, gens = time.time(), x0, t.score(t.prior(swing, x0))[0], 0
    print(f"start {best_f:.3f}", flush=True)
    while not es.stop() and time.time() - t0 < seconds:
        xs = es.ask()
        fs = [t.score(t.prior(swing, x))[0] for x in xs]
        es.tell(xs, [-f for f in fs])
        gens += 1
        i = int(np.argmax(fs))
        if fs[i] > best_f:
            best, best_f = list(xs[i]), fs[i]
        print(f"gen {gens:3d} best {best_f:.3f} gen-best {fs[i]:.3f} sigma {es.sigma:.3f} {time.time() - t0:5.0f} s",
              flush=True)
    p = t.prior(swing, best)
    return {"swing": swing, "seed": seed, "score": round(best_f, 4), "generations": gens, "popsize": popsize,
            "evaluations": gens * popsize, "seconds": round(time.time() - t0, 1), "prior": asdict(p),
            "sweep": sweep(t, p)}


def sweep(t: Tuner, prior) -> dict:
    t.use(prior)
    out = {}
    for d in ("left", "right"):
        out[d] = [f for f in SWEEP if t.episode(d, f)[0]]
    return out


def harness_sweep(run) -> dict:
    """The same sweep through `ontogeny harness` (the generated C): {direction: forces stood}."""
    from ontogeny.harness import driver as harness

    b = harness.build(run)
    out = {}
    for d, uy in (("left", 1), ("right", -1)):
        out[d] = [f for f in SWEEP if not harness.run_json(b, ["--duration", probemod.PUSH_AT + probemod.WINDOW_S,
                                                              "--push", f"thorax:{f}:0,{uy},0:2:0.1"])["behaviour"]["fell"]]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("search")
    s.add_argument("--swing", choices=stepping_side.SWINGS, required=True)
    s.add_argument("--seconds", type=float, default=600.0)
    s.add_argument("--evaluations", type=int, default=100000)
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--popsize", type=int, default=10)
    s.add_argument("--no-forward", action="store_true", help="tune on recovery alone (no forward stepping prior)")
    s.add_argument("--init", help="a result JSON whose prior to start from (default START[swing])")
    s.add_argument("--out", help="the result JSON to write (default docs/side-step/SWING-sSEED.json)")
    w = sub.add_parser("sweep")
    w.add_argument("result", nargs="?", help="a search result JSON (none: the base alone)")
    w.add_argument("--no-forward", action="store_true")
    for p in (s, w):
        p.add_argument("--base", default=str(probemod.RUN),
                       help="the run folder or controller.json to tune on (default the shipped recovery)")
    h = sub.add_parser("harness-sweep")
    h.add_argument("run", help="a run folder or controller.json")
    a = ap.parse_args(argv)
    if a.cmd == "harness-sweep":
        print(json.dumps(harness_sweep(a.run)))
        return 0
    t = Tuner(forward=not a.no_forward, base=a.base)
    names = {f.name for f in fields(stepping_side.SideStep)}

    def read(path):
        return stepping_side.SideStep(**{k: v for k, v in json.loads(Path(path).read_text())["prior"].items()
                                         if k in names})
    if a.cmd == "sweep":
        print(json.dumps(sweep(t, read(a.result) if a.result else None)))
        return 0
    start = read(a.init) if a.init else None
    if start is not None and start.swing != a.swing:
        ap.error(f"--init {a.init}: its swing is {start.swing!r}, not --swing {a.swing!r}")
    res = search(t, a.swing, a.seconds, a.evaluations, a.seed, a.popsize, start)
    res["base"], res["forward"], res["init"] = str(a.base), not a.no_forward, a.init
    Path(a.out or HERE / f"{a.swing}-s{a.seed}.json").write_text(json.dumps(res, indent=1) + "\n")
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
