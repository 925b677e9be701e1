"""Random pushes (robustness --random's law and seed) on a stepping controller in runtime_c's
episode: stood at 6 s and 12 s after the onset, and of those stood at 12 s, how many are quiet
again (the stepper back in QUIET) and how many steps they took. Usage: quiet.py RUN [N] [SEED]"""
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ontogeny.core import stepper
from ontogeny.train.step_search import StepRig, draws

run = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 800
seed = int(sys.argv[3]) if len(sys.argv) > 3 else 2026
rig = StepRig(run, threads=2)
p = stepper.vector(rig.ctl.step) if rig.ctl.step else None
ds = draws(n, seed)


def one(d):
    fell, t, steps, tr = rig.run(p, d, duration_s=d["onset_s"] + 12.0, trace=True, stop_on_fall=False)
    after = (t - d["onset_s"]) if fell else None
    quiet = bool(tr[-1, 15 + stepper.NOFF] == stepper.QUIET) if p is not None else True
    return d["impulse_Ns"], after, steps, quiet


rows = list(ThreadPoolExecutor(2).map(one, ds))
print(f"{run}: {n} draws, seed {seed}")
print("| impulse, N·s | stood 6 s | stood 12 s | of those, quiet at 12 s | steps (mean, stood at 12 s) |")
print("| --- | ---: | ---: | ---: | ---: |")
for lo, hi in ((10, 40), (40, 60), (60, 80)):
    sel = [r for r in rows if lo <= r[0] < hi]
    s6 = sum(1 for r in sel if r[1] is None or r[1] > 6.0)
    s12 = [r for r in sel if r[1] is None]
    q = sum(1 for r in s12 if r[3])
    st = np.mean([r[2] for r in s12]) if s12 else 0.0
    print(f"| {lo}–{hi} | {s6}/{len(sel)} | {len(s12)}/{len(sel)} | {q}/{len(s12)} | {st:.1f} |")
