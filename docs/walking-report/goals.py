"""Issue 26's chained behaviour: walk 3 m to a goal, stop, reach it. N random goals (seed S,
numpy's PCG64) on a circle of 3 m around the start, at 1.2 m high, each walked to with the
harness's --goal (the generated <prefix>_goal_command every control tick; from arrival 0, 0, 0
and the reach input 1): when it arrived, the hand's least distance to the goal after, the
reaches counted, whether it fell.
Usage: python docs/walking-report/goals.py RUN [N] [SECONDS] [SEED]"""
import math
import sys

import numpy as np

from ontogeny.harness import driver as harness

run = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 5
seconds = float(sys.argv[3]) if len(sys.argv) > 3 else 30.0
seed = int(sys.argv[4]) if len(sys.argv) > 4 else 2026
rng = np.random.Generator(np.random.PCG64(seed))
b = harness.build(run)
print(f"{run}: {n} goals 3 m away (seed {seed}), {seconds:g} s each, the harness (generated C, MuJoCo)")
print("| goal (x, y, z) m | arrived (s) | hand's least distance after (m) | reaches | fell |")
print("| --- | ---: | ---: | ---: | --- |")
for _ in range(n):
    a = float(rng.uniform(0.0, 2.0 * math.pi))
    goal = (3.0 * math.cos(a), 3.0 * math.sin(a), 1.2)
    beh = harness.run_json(b, ["--goal", ",".join(f"{v:.3f}" for v in goal), "--duration", repr(seconds)])["behaviour"]
    g = beh["goal"]
    arrived = "-" if g["arrived_s"] is None else f"{g['arrived_s']:.1f}"
    near = "-" if g["hand_min_m"] is None else f"{g['hand_min_m']:.3f}"
    fell = f"at {beh['fall_time_s']:.1f} s" if beh["fell"] else "no"
    print(f"| {goal[0]:+.2f}, {goal[1]:+.2f}, {goal[2]:.1f} | {arrived} | {near} | {beh['reaches']} | {fell} |", flush=True)
