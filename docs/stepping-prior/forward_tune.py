"""Tune the forward stepping prior (ontogeny.recovery.stepping.StepPrior: threshold_m, hip_rad, knee_rad,
step_m) with CMA-ES on a given base (issue 15; written for the CMA-ES recovery base,
hierarchies/specs/recovery-cma.toml). Each candidate is the controller `python -m ontogeny.recovery.stepping
BASE OUT --prior RESULT.json` writes; its episodes run in runtime_c/ont_offset.c, through docs/push-feasibility/probe.py
(the harness's loop: every module, reaching's state machine, the fall rules), 0.1 s thorax pushes
at 2 s, 8 s episodes.

Score (maximised): per forward force of FORWARD_N, 1 if it stands, else 0.5 * (seconds to the fall,
at most 6) / 6; -3 per force of CHECK_N (backward, left, right) the base stands and the candidate
does not; -20 if it falls unpushed.

    nice -n 10 .venv/bin/python docs/stepping-prior/forward_tune.py --base RUN --seconds 300 --seed 1 --out R.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import cma
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "push-feasibility"))
import probe as probe_mod  # noqa: E402

from ontogeny.core import runtime  # noqa: E402
from ontogeny.recovery import stepping
from ontogeny.core.paths import DEFAULT_MODEL  # noqa: E402

FORWARD_N = (260, 300, 340, 380, 420, 460)
CHECK_N = (("backward", 180), ("left", 240), ("right", 240))
SWEEP = tuple(range(200, 521, 20))
BOUNDS = {"threshold_m": (0.0, 0.25), "hip_rad": (0.0, 1.2), "knee_rad": (0.0, 1.6), "step_m": (0.05, 0.45)}


def to_prior(u) -> stepping.StepPrior:
    return dataclasses.replace(stepping.STEP, **{k: float(lo + (hi - lo) * min(1.0, max(0.0, x)))
                                                 for (k, (lo, hi)), x in zip(BOUNDS.items(), u)})


def to_unit(p: stepping.StepPrior) -> np.ndarray:
    return np.array([(getattr(p, k) - lo) / (hi - lo) for k, (lo, hi) in BOUNDS.items()])


class Tuner:
    def __init__(self, base):
        self.probe = probe_mod.Probe(base)
        self.base = self.probe.ctl
        self.probe.net = runtime.NetHandle(self.base.net)
        self.checks = {c: self.stood(*c) for c in CHECK_N}  # what the base stands, kept

    def use(self, prior):
        ctl = stepping.add_step(self.base, DEFAULT_MODEL, prior) if prior is not None else self.base
        self.probe.net = runtime.NetHandle(ctl.net)

    def stood(self, direction, force):
        r, t, _ = self.probe.run(direction, force)
        return (not r), (probe_mod.WINDOW_S if not r else max(0.0, t - probe_mod.PUSH_AT))

    def score(self, prior) -> float:
        self.use(prior)
        s = 0.0 if self.stood("forward", 0)[0] else -20.0
        for f in FORWARD_N:
            ok, t = self.stood("forward", f)
            s += 1.0 if ok else 0.5 * t / probe_mod.WINDOW_S
        s -= 3.0 * sum(base_ok[0] and not self.stood(*c)[0] for c, base_ok in self.checks.items())
        return s

    def sweep(self, prior) -> list:
        self.use(prior)
        return [f for f in SWEEP if self.stood("forward", f)[0]]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--base", required=True, help="a run folder or controller.json (the recovery inputs, no stepping module)")
    ap.add_argument("--seconds", type=float, default=300.0, help="CPU seconds (process time) for the search")
    ap.add_argument("--evaluations", type=int, default=100000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.2)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    t = Tuner(a.base)
    x0 = to_unit(stepping.STEP)
    es = cma.CMAEvolutionStrategy(x0, a.sigma, {"seed": a.seed, "bounds": [0.0, 1.0], "verbose": -9,
                                                "popsize": a.popsize, "maxfevals": a.evaluations})
    t0 = time.process_time()
    best_u, best_f = x0, t.score(to_prior(x0))
    print(f"start {best_f:.3f}", flush=True)
    gen = 0
    while not es.stop() and time.process_time() - t0 < a.seconds:
        us = es.ask()
        fs = [t.score(to_prior(u)) for u in us]
        es.tell(us, [-f for f in fs])
        gen += 1
        i = int(np.argmax(fs))
        if fs[i] > best_f:
            best_u, best_f = us[i], fs[i]
        print(f"gen {gen:3d} best {best_f:.3f} gen-best {fs[i]:.3f} sigma {es.sigma:.3f} {time.process_time() - t0:5.0f} s",
              flush=True)
    best = to_prior(best_u)
    doc = {"base": str(a.base), "score": round(best_f, 4), "evaluations": es.countevals, "generations": gen,
           "seed": a.seed, "cpu_s": round(time.process_time() - t0, 1), "forward_forces_N": FORWARD_N,
           "checks": {f"{d} {f}": ok for (d, f), (ok, _) in t.checks.items()},
           "prior": dataclasses.asdict(best), "sweep_forward_stood_N": {"base": t.sweep(None), "tuned": t.sweep(best),
                                                                       "STEP": t.sweep(stepping.STEP)}}
    Path(a.out).write_text(json.dumps(doc, indent=1) + "\n")
    print(json.dumps(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
