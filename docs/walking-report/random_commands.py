"""Issue 26's long walk: S seconds (default 300) of a new random command every 2-5 s, in the
harness (the generated C), in MuJoCo and in Bullet: fell or not, and the steps taken.

Each command: forward uniform on -0.3..1.0 m/s; 30 % of them also up to 0.2 m/s to the side;
40 % turning up to 0.8 rad/s either way; 10 % a stop (0, 0, 0). Seeded (numpy's PCG64).
With --hold-heading the harness holds the heading (the turn rates integrated,
<prefix>_heading_command).
--without LIST masks modules off (the harness's).
Usage: python docs/walking-report/random_commands.py RUN [--hold-heading] [--without LIST] [SECONDS] [SEED ...]"""
import sys

import numpy as np

from harness_args import engines, take

from ontogeny.harness import driver as harness


def schedule(seconds: float, seed: int) -> list:
    rng = np.random.Generator(np.random.PCG64(seed))
    t, out = 1.0, []
    while t < seconds:
        u = rng.random(6)
        if u[0] < 0.1:
            c = (0.0, 0.0, 0.0)
        else:
            c = (-0.3 + 1.3 * u[1], (-0.2 + 0.4 * u[3]) if u[2] < 0.3 else 0.0, (-0.8 + 1.6 * u[5]) if u[4] < 0.4 else 0.0)
        out.append((round(t, 3),) + tuple(round(float(v), 3) for v in c))
        t += 2.0 + 3.0 * float(rng.random())
    return out


argv = [a for a in sys.argv[1:] if a != "--hold-heading"]
held = len(argv) < len(sys.argv) - 1
without, argv = take(argv, "--without")
run = argv[0]
seconds = float(argv[1]) if len(argv) > 1 else 300.0
seeds = [int(s) for s in argv[2:]] or [1, 2, 3]
print(f"{run}: {seconds:g} s of random commands (a new one every 2-5 s), the harness (generated C)"
      + (", the heading held" if held else "") + (f", {without[1]} masked off" if without else ""))
print("| engine | seed | commands | fell | steps |")
print("| --- | ---: | ---: | --- | ---: |")
for engine, b, on in engines(run, 2):
    for seed in seeds:
        sched = schedule(seconds, seed)
        args = ["--duration", repr(seconds), *[a for c in sched for a in ("--command", ":".join(map(repr, c)))]]
        args += on + (["--hold-heading"] if held else []) + without
        beh = harness.run_json(b, args, timeout=3600)["behaviour"]
        fell = f"at {beh['fall_time_s']:.1f} s" if beh["fell"] else "no"
        print(f"| {engine} | {seed} | {len(sched)} | {fell} | {beh['steps_taken']} |", flush=True)
