"""`ontogeny demo` (`make demo`): the whole loop a user walks, on a fresh machine.

Trains the default `reaching` hierarchy (posing -> standing -> reaching) into runs/demo,
generates C, builds the harness against MuJoCo's C API, runs it headless in real time for a
few seconds (once with every module, once with reaching switched off), writes the report; then
runs the shipped character (hierarchies/trained/character: it stands, steps, walks, turns and
reaches) walking to a goal GOAL and reaching there; and prints what it did and where everything is. A finished runs/demo is
reused; a killed one resumes.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from ontogeny.core import controller as ctlmod
from ontogeny.experiments import report
from ontogeny.train import trainer as train


GOAL = (1.5, 1.5, 1.2)  # m, world: the character starts at the origin facing +x


def _say(text: str) -> None:
    print(f"demo: {text}", flush=True)


def run(out: Path = Path("runs/demo"), seed: int = 1, threads: int = 0, seconds: float = 5.0,
        frames: bool = True) -> dict:
    from ontogeny.generator import codegen

    from ontogeny.harness import driver as harness

    out = Path(out)
    t0 = time.perf_counter()
    summary: dict = {"run": str(out)}

    # 1. train
    if (out / "controller.json").is_file():
        _say(f"{out}/controller.json exists: reusing it (delete {out} to train again)")
    else:
        resume = (out / "checkpoint.pkl").is_file()
        _say(("resuming" if resume else "training") + f" the reaching hierarchy (seed {seed}) into {out}")
        argv = ["ontogeny", "train", "reaching", "--out", str(out), "--seed", str(seed), "--threads", str(threads)]
        train.Trainer(None if resume else "reaching", out, seed=seed, threads=threads, argv=argv).run(resume=resume)
    ctl = ctlmod.load(out / "controller.json")
    summary["modules"] = [{k: m[k] for k in ("name", "generations", "wall_s", "fraction", "threshold", "reached")}
                          for m in ctl.modules]
    t_train = time.perf_counter()

    # 2. generate C
    c_dir = out / "c"
    codegen.generate(out / "controller.json", c_dir, prefix="ontogeny")
    _say(f"generated C in {c_dir}/ (ontogeny.h, ontogeny.c, ontogeny_mujoco.h, example_mujoco.c, example_mujoco_many.cpp, CMakeLists.txt, Makefile)")

    # 3. the harness, real time, with and without the top module
    b = harness.build(out)
    _say(f"built the harness in {b.folder}")
    names = ctl.module_names
    runs = {"all modules": harness.run_json(b, ["--realtime", "--duration", str(seconds)])}
    if len(names) > 1:
        runs[f"{names[-1]} off"] = harness.run_json(b, ["--realtime", "--duration", str(seconds),
                                                        "--modules", ",".join(names[:-1])])
    summary["harness"] = runs
    (out / "harness.json").write_text(json.dumps(runs, indent=1) + "\n")

    # 4. the report
    rep = report.write([out], out / "report", with_frames=frames, with_rates=True)
    summary["report"] = str(rep)

    # 5. the shipped character walks to a goal and reaches there (the generated C, headless)
    from ontogeny.core.paths import TRAINED_DIR

    character = TRAINED_DIR / "character"
    wb = harness.build(character)
    goal = ",".join(repr(v) for v in GOAL)
    summary["walking"] = harness.run_json(wb, ["--goal", goal, "--duration", "20"])
    _say(f"the shipped character walked to a goal: ontogeny harness {character} --goal {goal} --view shows it")
    summary["wall_s"] = {"train": t_train - t0, "total": time.perf_counter() - t0}
    print(format_summary(summary, out))
    return summary


def _get(d: dict, *keys, default=float("nan")):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return default
        d = d[k]
    return d


def format_summary(s: dict, out: Path) -> str:
    lines = ["", "== Ontogeny demo ==", ""]
    lines.append(f"{'module':<10}{'generations':>12}{'wall time':>12}{'best/max':>10}{'threshold':>11}")
    for m in s["modules"]:
        mark = "" if m["reached"] else "  (not reached)"
        lines.append(f"{m['name']:<10}{m['generations']:>12}{m['wall_s']:>11.0f}s{m['fraction']:>10.3f}{m['threshold']:>11.2f}{mark}")
    lines.append("")
    for label, r in s["harness"].items():
        fell = _get(r, "behaviour", "fell", default=None)
        lines.append(f"harness, {label}: {'FELL' if fell else 'stood'} for {_get(r, 'run', 'sim_time_s'):.1f} s; "
                     f"reaches {_get(r, 'behaviour', 'reaches', default='?')}, returns {_get(r, 'behaviour', 'returns', default='?')}; "
                     f"controller p50 {_get(r, 'timing', 'controller_ns', 'p50'):.0f} ns, "
                     f"physics p50 {_get(r, 'timing', 'physics_ns', 'p50'):.0f} ns per tick; "
                     f"real-time factor {_get(r, 'run', 'real_time_factor'):.3f}; deadline misses {_get(r, 'realtime', 'deadline_misses', default='?')}")
    if "walking" in s:
        g = _get(s["walking"], "behaviour", "goal", default={})
        arrived = g.get("arrived_s") if isinstance(g, dict) else None
        lines.append(f"the character, to the goal {tuple(g.get('goal_m', ())) if isinstance(g, dict) else '?'}: "
                     + (f"arrived at {arrived:.1f} s, the hand then within {g.get('hand_min_m', float('nan')):.2f} m of it"
                        if arrived is not None else "did not arrive")
                     + f"; {'FELL' if _get(s['walking'], 'behaviour', 'fell', default=None) else 'stood'}")
    lines += ["", f"training {s['wall_s']['train'] / 60:.1f} min, demo total {s['wall_s']['total'] / 60:.1f} min",
              f"controller   {out}/controller.json", f"generated C  {out}/c/", f"report       {s['report']}",
              f"harness      {out}/harness.json", ""]
    return "\n".join(lines)
