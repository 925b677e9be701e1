"""Stood or fell, force by force: the harness (the generated C) on 0.1 s thorax pushes at 2 s in
the four compass directions, every STEP newtons from 0 to MAX, for one or more controllers.

`ontogeny robustness` bisects, which assumes a controller that stands a push stands every
smaller one. A step reflex breaks that: it fires only above its threshold, so between the
network's own limit and the reflex's band there can be forces it falls at. This scan shows
them; it writes scan.md (one row of # stood / . fell per controller and direction) and
scan.png (the same as a picture) into OUT.

    nice -n 5 .venv/bin/python docs/step-reflex/scan.py OUT RUN [RUN ...] [--step 10] [--max 500]
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ontogeny.harness import driver as harness
from ontogeny.robustness.measure import run_name, trial
from ontogeny.robustness.settings import Settings

DIRECTIONS = (("forward", 0.0), ("backward", 180.0), ("left", 90.0), ("right", 270.0))


def scan(run, forces, threads: int = 2) -> dict:
    b, s = harness.build(run), Settings()
    with ThreadPoolExecutor(threads) as pool:  # each trial is a harness process
        return {name: list(pool.map(lambda f: not trial(b, s, None, float(f), ang)["fell"], forces))
                for name, ang in DIRECTIONS}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--max", type=float, default=500.0)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    forces = [args.step * k for k in range(int(args.max / args.step) + 1)]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = {run_name(Path(r)): scan(r, forces, args.threads) for r in args.runs}
    lines = [f"Stood (#) or fell (.) 6 s after a 0.1 s thorax push at 2 s, {forces[0]:g}-{forces[-1]:g} N "
             f"every {args.step:g} N (0-{forces[-1] / 10:g} N·s); the harness, nominal model.", "",
             "| controller | direction | stood, by force | all stood up to | stood of |", "| --- | --- | --- | ---: | ---: |"]
    for name, rows in results.items():
        for d, stood in rows.items():
            upto = next((forces[i - 1] for i, ok in enumerate(stood) if not ok), forces[-1]) if stood[0] else 0.0
            lines.append(f"| {name} | {d} | `{''.join('#' if ok else '.' for ok in stood)}` | {upto:g} N "
                         f"({upto / 10:g} N·s) | {sum(stood)}/{len(stood)} |")
    (out / "scan.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 0.45 * len(results) * 4 + 1.2))
    y, labels = 0, []
    for name, rows in results.items():
        for d, stood in rows.items():
            for f, ok in zip(forces, stood):
                ax.barh(y, args.step, left=f - args.step / 2, color="#3a7d44" if ok else "#d9d9d9", height=0.8)
            labels.append(f"{name}: {d}")
            y += 1
    ax.axvline(400, color="#b03030", lw=1.2, ls="--")
    ax.text(402, -0.9, "goal: 400 N (40 N·s)", color="#b03030", fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("push force, N (0.1 s: N·s = N / 10); green: standing 6 s later")
    ax.set_xlim(-args.step / 2, forces[-1] + args.step / 2)
    fig.tight_layout()
    fig.savefig(out / "scan.png", dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
