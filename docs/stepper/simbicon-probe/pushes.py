import math, sys, numpy as np
from multiprocessing import Pool
import simbicon as sb

def draws(n, seed, lo, hi):
    rng = np.random.Generator(np.random.PCG64(seed))
    out = []
    for k in range(n):
        u = rng.random(5)
        imp = lo + (hi - lo) * u[0]; ang = 2 * math.pi * u[1]; dur = 0.05 + 0.15 * u[2]
        out.append((2.0 + u[4], dur, imp / dur * math.cos(ang), imp / dur * math.sin(ang), imp, math.degrees(ang)))
    return out

def one(args):
    p, d = args
    t, x, n, _ = sb.episode(p, d[0] + 6.0, push=d[:4])
    return t >= d[0] + 6.0 - 1e-9

def rate(p, ds, pool):
    return sum(pool.map(one, [(p, d) for d in ds]))

if __name__ == "__main__":
    p = sb.DEF
    with Pool(2) as pool:
        for lo, hi in ((10, 40), (40, 60), (60, 80)):
            ds = draws(30, 5, lo, hi)
            print(lo, hi, rate(p, ds, pool), "/", len(ds), flush=True)
