"""`ontogeny robustness RUN --random N [--seed S]`: survival under pushes drawn at random.

The bisections (measure.py) find the largest push of one shape a controller stands; a game hits
its character with pushes of every shape. Here each of N pushes is drawn, from one seeded
generator (numpy's PCG64), as:

    impulse    stratified over IMPULSE_BINS (10 N·s bins from 0 to 80): draw k falls in bin
               k mod 8, uniform inside it, so every bin gets N/8 draws
    direction  uniform on the circle, horizontal, in the world frame (the character faces +x)
    duration   uniform in DURATION_S (0.05-0.2 s); force = impulse / duration
    body       thorax or pelvis, equally likely
    onset      uniform in ONSET_S (1.5-4 s after the start)

and run once through the C harness for onset + --window (6 s) seconds. Two verdicts per run:
`fell` is the harness's fall rules (the standing module's, feet_apart among them), `fell_body` is
a fall of the body: the COM went below the standing COM height minus the com_low rule's drop
(com_drop) at any time in the run. A character that steps wide and stands is fallen by the first
and standing by the second (issue 25); the tables give both. The draws depend on N and the seed
only, so two controllers measured with the same N and seed meet the same pushes.

Output: OUT/random.json (every draw and verdict), OUT/random.md (survival per impulse bin, per
body and per duration), OUT/random.png (survival against impulse).
"""

from __future__ import annotations

import json
import math
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ontogeny.core.controller import write_atomic
from ontogeny.harness import driver as harness
from ontogeny.robustness.measure import run_name
from ontogeny.robustness.report import staged
from ontogeny.robustness.settings import RobustnessError, Settings
from ontogeny.robustness.variants import write_models

FORMAT = "ontogeny-robustness-random"
FORMAT_VERSION = 1
IMPULSE_BINS = tuple((10.0 * k, 10.0 * (k + 1)) for k in range(8))  # N·s
DURATION_S = (0.05, 0.2)
DURATION_BINS = ((0.05, 0.1), (0.1, 0.15), (0.15, 0.2))
ONSET_S = (1.5, 4.0)
BODIES = ("thorax", "pelvis")
MAX_DRAWS = 100_000


def draws(n: int, seed: int) -> list[dict]:
    """The N pushes of a seed (the same N and seed: the same pushes, bit for bit)."""
    if not isinstance(n, int) or not 1 <= n <= MAX_DRAWS:
        raise RobustnessError(f"--random {n!r}: expected a whole number of draws from 1 to {MAX_DRAWS}")
    rng = np.random.Generator(np.random.PCG64(seed))
    u = rng.random((n, 5))  # one row per draw, drawn up front: draw k does not depend on N
    out = []
    for k in range(n):
        lo, hi = IMPULSE_BINS[k % len(IMPULSE_BINS)]
        impulse = lo + (hi - lo) * float(u[k, 0])
        angle = 360.0 * float(u[k, 1])
        duration = DURATION_S[0] + (DURATION_S[1] - DURATION_S[0]) * float(u[k, 2])
        body = BODIES[int(u[k, 3] * len(BODIES))]
        onset = ONSET_S[0] + (ONSET_S[1] - ONSET_S[0]) * float(u[k, 4])
        out.append({"draw": k, "impulse_Ns": impulse, "angle_deg": angle, "duration_s": duration,
                    "force_N": impulse / duration, "body": body, "onset_s": onset})
    return out


def push_option(d: dict) -> str:
    """The harness's --push BODY:FORCE:DX,DY,DZ:START:DURATION for a draw."""
    a = math.radians(d["angle_deg"])
    return f"{d['body']}:{d['force_N']!r}:{math.cos(a)!r},{math.sin(a)!r},0:{d['onset_s']!r}:{d['duration_s']!r}"


def run_draw(b: harness.Build, s: Settings, model, d: dict, body_floor_m: float) -> dict:
    args = ["--duration", repr(d["onset_s"] + s.window), "--engine", s.engine, *s.without_args(), *s.walk_args(),
            "--push", push_option(d)]
    if model is not None:
        args += ["--model", str(model)]
    beh = harness.run_json(b, args, timeout=None)["behaviour"]
    low = beh["min_com_height_m"]
    return {**d, "fell": bool(beh["fell"]), "fall_rule": beh["fall_rule"], "fall_time_s": beh["fall_time_s"],
            "min_com_height_m": low, "fell_body": bool(low is None or not math.isfinite(low) or low < body_floor_m)}


def _bin_of(x: float, bins) -> int:
    for i, (lo, hi) in enumerate(bins):
        if lo <= x < hi or (i == len(bins) - 1 and x == hi):
            return i
    raise ValueError(x)


def rates(rows: list) -> dict:
    """Stood counts per impulse bin, per body, per duration bin: {key: [stood_body, stood_rules, n]}."""
    def count(select):
        r = [x for x in rows if select(x)]
        return [sum(not x["fell_body"] for x in r), sum(not x["fell"] for x in r), len(r)]
    return {
        "impulse": {f"{lo:g}-{hi:g}": count(lambda x, i=i: _bin_of(x["impulse_Ns"], IMPULSE_BINS) == i)
                    for i, (lo, hi) in enumerate(IMPULSE_BINS)},
        "body": {b: count(lambda x, b=b: x["body"] == b) for b in BODIES},
        "duration": {f"{lo:g}-{hi:g}": count(lambda x, i=i: _bin_of(x["duration_s"], DURATION_BINS) == i)
                     for i, (lo, hi) in enumerate(DURATION_BINS)},
        "goal_bands": {band: count(lambda x, lo=lo, hi=hi: lo <= x["impulse_Ns"] < hi)
                       for band, (lo, hi) in {"10-40": (10, 40), "40-60": (40, 60), "60-80": (60, 80.0001)}.items()},
    }


def measure_random(run, out: Path, s: Settings, n: int, seed: int, progress: bool = True) -> dict:
    """N random pushes on each model variant of s (default: nominal); writes OUT/random.* (all or
    nothing: report.staged)."""
    t0 = time.perf_counter()
    pushes = draws(n, seed)
    path = harness.controller_path(run)
    if s.walk is not None:
        from ontogeny.core import controller

        if controller.load(path).step is None:
            raise RobustnessError(f"--walk {s.walk:g}: {path} has no stepper (controller.json's step section) to walk "
                                  "with")
    b = harness.build(path, engine=s.engine)
    import mujoco

    base = Path(s.model) if s.model else b.tasks.model
    m = mujoco.MjModel.from_xml_path(str(base))
    for body in BODIES:
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body) < 0:
            raise RobustnessError(f"--random: the model {base} has no body {body!r} to push")
    bad = [x for x in s.without if x not in b.controller.module_names]
    if bad:
        raise RobustnessError(f"--without {bad[0]!r}: expected modules of {path} ({', '.join(b.controller.module_names)})")
    with staged(Path(out)) as stage:
        return _measure_random(b, path, base, s, n, seed, pushes, stage, progress, t0)


def _measure_random(b, path: Path, base: Path, s: Settings, n: int, seed: int, pushes: list, stage: Path,
                    progress: bool, t0: float) -> dict:
    from tqdm import tqdm

    models = write_models(base, s.variants, stage / "models")
    standing = harness.run_json(b, ["--duration", "0.01", "--engine", s.engine], timeout=None)["behaviour"]
    floor = float(standing["standing_com_height_m"]) - float(b.tasks.fall.com_drop)
    jobs = [(v, d) for v in s.variants for d in pushes]
    bar = tqdm(total=len(jobs), unit="run", disable=not progress, desc=f"random pushes {path.parent.name}",
               dynamic_ncols=True)
    lock = threading.Lock()
    stop = threading.Event()

    def one(job):
        if stop.is_set():
            raise RobustnessError("stopped")
        v, d = job
        r = run_draw(b, s, s.model if v == "nominal" else models[v], d, floor)
        with lock:
            bar.update()
        return r

    pool = ThreadPoolExecutor(max_workers=s.threads)
    try:
        rows = list(pool.map(one, jobs))
    except BaseException:
        stop.set()
        pool.shutdown(wait=False, cancel_futures=True)
        bar.close()
        raise
    pool.shutdown()
    bar.close()
    variants = []
    for v in s.variants:
        vr = [r for (jv, _), r in zip(jobs, rows) if jv == v]
        variants.append({"name": v, "rates": rates(vr), "draws": vr})
    result = {"format": FORMAT, "format_version": FORMAT_VERSION, "controller": str(path),
              "controller_hash": b.controller.hash, "name": run_name(path),
              "engine": s.engine, "n": n, "seed": seed, "window_s": s.window, "without": list(s.without),
              "walk_mps": s.walk,
              "body_floor_m": floor, "fall_rules": list(b.tasks.fall.fail),
              "draw_ranges": {"impulse_bins_Ns": IMPULSE_BINS, "duration_s": DURATION_S, "onset_s": ONSET_S,
                              "bodies": BODIES},
              "variants": variants, "host": {"cpus": os.cpu_count(), "threads": s.threads},
              "wall_s": time.perf_counter() - t0}
    write(result, stage)
    return result


def _cell(c) -> str:
    stood, _, total = c
    return f"{stood}/{total}" if total else "-"


def tables(result: dict) -> str:
    """Markdown: stood (body) per impulse bin for each variant, then per body and duration, and
    the harness's-rules count beside the body's (deterministic: no timings)."""
    lines = []
    if result.get("walk_mps") is not None:
        lines += [f"Walking: {result['walk_mps']:g} m/s forward commanded from 0 s (the harness's --command), pushed "
                  "while it walks.", ""]
    bins = list(result["variants"][0]["rates"]["impulse"])
    lines += ["Stood (the body did not fall), per impulse bin, N·s:", "",
              "| model |" + "".join(f" {b} |" for b in bins), "| --- |" + " ---: |" * len(bins)]
    for v in result["variants"]:
        lines.append(f"| {v['name']} |" + "".join(f" {_cell(v['rates']['impulse'][b])} |" for b in bins))
    lines += ["", "By the harness's fall rules (" + ", ".join(result["fall_rules"]) + "), the same draws:", "",
              "| model |" + "".join(f" {b} |" for b in bins), "| --- |" + " ---: |" * len(bins)]
    for v in result["variants"]:
        lines.append(f"| {v['name']} |" + "".join(
            f" {c[1]}/{c[2]} |" if c[2] else " - |" for c in (v["rates"]["impulse"][b] for b in bins)))
    nominal = result["variants"][0]
    for key, title in (("goal_bands", "impulse band, N·s"), ("body", "body pushed"), ("duration", "duration, s")):
        cols = list(nominal["rates"][key])
        lines += ["", f"Stood (body) by {title}, model {nominal['name']}:", "",
                  "| |" + "".join(f" {c} |" for c in cols), "| --- |" + " ---: |" * len(cols),
                  "| stood |" + "".join(f" {_cell(nominal['rates'][key][c])} |" for c in cols)]
    return "\n".join(lines)


def plot(result: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=120)
    mids = [(lo + hi) / 2 for lo, hi in IMPULSE_BINS]
    for v in result["variants"]:
        r = v["rates"]["impulse"]
        frac = [c[0] / c[2] if c[2] else float("nan") for c in r.values()]
        ax.plot(mids, frac, marker="o", label=f"{v['name']} (body)")
        if v is result["variants"][0]:
            ax.plot(mids, [c[1] / c[2] if c[2] else float("nan") for c in r.values()], marker="x", linestyle="--",
                    label=f"{v['name']} (harness rules)")
    ax.set_xlabel("impulse, N·s (10 N·s bins)")
    ax.set_ylabel("stood")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"{result['name']}: {result['n']} random pushes, seed {result['seed']}, {result['engine']}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def write(result: dict, out: Path) -> None:
    write_atomic(out / "random.json", json.dumps(result, indent=1) + "\n")
    plot(result, out / "random.png")
    text = (f"# Random pushes: {result['name']}\n\n{result['n']} pushes (seed {result['seed']}, engine "
            f"{result['engine']}): impulse stratified over 10 N·s bins 0-80, direction on the whole circle, "
            f"{DURATION_S[0]:g}-{DURATION_S[1]:g} s, thorax or pelvis, onset {ONSET_S[0]:g}-{ONSET_S[1]:g} s; "
            f"a body fall is the COM below {result['body_floor_m']:.3f} m.\n\n" + tables(result)
            + "\n\n![survival against impulse](random.png)\n")
    write_atomic(out / "random.md", text)


def summary(result: dict, where: Path) -> str:
    g = result["variants"][0]["rates"]["goal_bands"]
    parts = ", ".join(f"{band} N·s {c[0]}/{c[2]}" for band, c in g.items())
    return f"robustness --random: {result['name']}: stood (body) {parts}; wrote {where}/random.md, random.json, random.png"
