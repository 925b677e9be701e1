import sys, json, numpy as np
from multiprocessing import Pool
import simbicon as sb, sensed
from pushes import draws

def one(args):
    p, d = args
    t, x, n, _ = sensed.episode(p, d[0] + 6.0, push=d[:4])
    return t >= d[0] + 6.0 - 1e-9

if __name__ == "__main__":
    p = sb.DEF if len(sys.argv) < 2 else np.array(json.load(open(sys.argv[1]))["best"][1])
    n = 30 if len(sys.argv) < 3 else int(sys.argv[2])
    with Pool(2) as pool:
        for lo, hi in ((10, 40), (40, 60), (60, 80)):
            ds = draws(n, 5, lo, hi)
            print(lo, hi, sum(pool.map(one, [(p, d) for d in ds])), "/", len(ds), flush=True)
