"""Issue 26 probe: the SIMBICON swing (sensed-only, as the product's stepper) with the balance
law on (v - v_cmd) instead of v: does it walk at a commanded speed? Mean forward speed from 2 s
to 12 s, from a standing start. Run here (cd docs/stepper/simbicon-probe):

    ../../../.venv/bin/python walk.py '{"torso_pitch": 0.08}'       # overrides of simbicon.PARAMS
    VCMDS=-0.5,0.45,0.8,1.2,1.5 ../../../.venv/bin/python walk.py '{"torso_pitch": 0.08}'
"""
import sys, json
import numpy as np
import simbicon as sb, sensed

VCMDS = tuple(float(v) for v in __import__("os").environ.get("VCMDS", "0,0.3,0.6,1.0").split(","))

class Cmd(sensed.SensedGait):
    vcmd = 0.0
    def sense(self):
        c, v, f, hr, hl, tilt, w = super().sense()
        v = v.copy(); v[0] -= self.vcmd
        return c, v, f, hr, hl, tilt, w

def run(vcmd, over):
    p = dict(zip(sb.NAMES, sb.DEF)); p.update(over)
    orig = sb.Gait
    Cmd.vcmd = vcmd
    sb.Gait = lambda sim, p_: Cmd(sim, p_)
    try:
        t, x, n, tr = sb.episode(np.array([p[k] for k in sb.NAMES]), 12.0, trace=True)
    finally:
        sb.Gait = orig
    tr = np.array([(r[0], r[1], r[2]) for r in tr])
    sel = (tr[:, 0] >= 2.0)
    speed = (tr[sel][-1, 1] - tr[sel][0, 1]) / (tr[sel][-1, 0] - tr[sel][0, 0]) if t >= 11.9 else float("nan")
    return t, speed, n

if __name__ == "__main__":
    for over in (json.loads(a) for a in (sys.argv[1:] or ["{}"])):
        for vcmd in VCMDS:
            t, speed, n = run(vcmd, over)
            print(over, f"vcmd {vcmd:.1f}: survived {t:.1f} s, speed {speed:+.2f} m/s, steps {n}", flush=True)
