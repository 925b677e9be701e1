"""Tune the backward reflex (ontogeny.recovery.stepping.BackStep) with CMA-ES (issue 15).

Each candidate's numbers make the controller `python -m ontogeny.recovery.stepping --back` writes (the
shipped recovery + the forward prior STEP + the backward reflex); its episodes run in
runtime_c/ont_offset.c (through docs/push-feasibility/probe.py) with no offset, which is the harness's loop (every module,
reaching's state machine, the fall rules com_low / foot_high 0.20 m / feet_apart 0.50 m; `probe.py
verify` checks it against `ontogeny harness`). 0.1 s thorax pushes at 2 s, 8 s episodes.

Score (minimised): -(backward forces stood) - 0.5 * (seconds to each other backward fall, at most
3) / 3, + 3 per forward force of FORWARD_N that falls, + 5 if it falls unpushed.

    nice -n 10 .venv/bin/python docs/stepping-prior/back_tune.py --evaluations 600 --seed 1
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

from ontogeny.core import controller, runtime  # noqa: E402
from ontogeny.recovery import stepping
from ontogeny.core.paths import DEFAULT_MODEL, TRAINED_DIR  # noqa: E402

BACK_N = (160, 220, 280, 340, 400, 440)
FORWARD_N = (200, 260, 320)
BOUNDS = {"threshold_m": (0.0, 0.15), "steepness": (2.0, 12.0), "spin_gain": (-4.0, 4.0), "hip_rad": (0.0, 1.2),
          "knee_rad": (0.0, 1.8), "step_m": (0.08, 0.35), "left_after_m": (0.02, 0.30),
          "left_hip_rad": (-0.5, 1.0), "left_knee_rad": (0.0, 1.5), "trunk_rad": (-0.3, 0.9), "inhibit": (0.0, 12.0)}
KEYS = tuple(BOUNDS)


def to_prior(u) -> stepping.BackStep:
    return stepping.BackStep(**{k: float(lo + (hi - lo) * min(1.0, max(0.0, x)))
                                for (k, (lo, hi)), x in zip(BOUNDS.items(), u)})


def to_unit(p: stepping.BackStep) -> np.ndarray:
    return np.array([(getattr(p, k) - lo) / (hi - lo) for k, (lo, hi) in BOUNDS.items()])


class Tuner:
    def __init__(self):
        self.probe = probe_mod.Probe()
        self.base = controller.load(TRAINED_DIR / "recovery" / "controller.json")

    def episodes(self, prior, back=BACK_N, forward=FORWARD_N, unpushed=True):
        ctl = stepping.add_step(self.base, DEFAULT_MODEL, back=prior) if prior is not None else \
            stepping.add_step(self.base, DEFAULT_MODEL)
        self.probe.net = runtime.NetHandle(ctl.net)
        runs = [("backward", f) for f in back] + [("forward", f) for f in forward] + ([("forward", 0)] if unpushed else [])
        out = {}
        for d, f in runs:
            r, t, _ = self.probe.run(d, f)
            out[(d, f)] = None if not r else round(t - probe_mod.PUSH_AT, 3)
        return out

    def score(self, res) -> float:
        back = [res[("backward", f)] for f in BACK_N]
        s = -sum(1.0 if t is None else 0.5 * min(t, 3.0) / 3.0 for t in back)
        s += 3.0 * sum(res[("forward", f)] is not None for f in FORWARD_N) + 5.0 * (res[("forward", 0)] is not None)
        return s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--evaluations", type=int, default=600)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--popsize", type=int, default=12)
    ap.add_argument("--sigma", type=float, default=0.25)
    ap.add_argument("--init", help="a JSON with a 'prior' to start from (default stepping.BACK)")
    ap.add_argument("--out", default=str(Path(__file__).with_name("back_tune.json")))
    a = ap.parse_args(argv)
    tuner = Tuner()
    p0 = stepping.BackStep(**json.loads(Path(a.init).read_text())["prior"]) if a.init else stepping.BACK
    x0 = to_unit(p0)
    es = cma.CMAEvolutionStrategy(x0, a.sigma, {"seed": a.seed, "bounds": [0.0, 1.0], "verbose": -9,
                                                "popsize": a.popsize, "maxfevals": a.evaluations})
    t0 = time.process_time()
    best_u, best_f = x0, tuner.score(tuner.episodes(p0))
    print(f"start {best_f:.3f}", flush=True)
    gen = 0
    while not es.stop():
        us = es.ask()
        fs = [tuner.score(tuner.episodes(to_prior(u))) for u in us]
        es.tell(us, fs)
        gen += 1
        i = int(np.argmin(fs))
        if fs[i] < best_f:
            best_u, best_f = us[i], fs[i]
        print(f"gen {gen:3d} best {best_f:7.3f} gen-best {fs[i]:7.3f} sigma {es.sigma:.3f} {time.process_time() - t0:5.0f} s",
              flush=True)
    best = to_prior(best_u)
    res = tuner.episodes(best)
    doc = {"score": best_f, "evaluations": es.countevals, "generations": gen, "seed": a.seed,
           "cpu_s": round(time.process_time() - t0, 1), "back_forces_N": BACK_N, "forward_forces_N": FORWARD_N,
           "prior": {k: round(v, 4) for k, v in dataclasses.asdict(best).items()},
           "fall_after_onset_s": {f"{d} {f}": t for (d, f), t in res.items()}}
    Path(a.out).write_text(json.dumps(doc, indent=1) + "\n")
    print(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
