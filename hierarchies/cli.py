"""`ontogeny`: the one console command. Each subcommand lives in the module that does the work."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ontogeny import __version__
from ontogeny.core import front_door
from ontogeny.core.front_door import Parser as _Parser


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _module_list(text: str) -> tuple:
    """MODULE[,MODULE...]: module names (checked against the controller where it is loaded)."""
    names = tuple(n.strip() for n in text.split(","))
    if not all(names):
        raise argparse.ArgumentTypeError(f"expected comma-separated module names, got {text!r}")
    return names


def _seed(text: str) -> int:
    """A seed: a whole number 0..2**32-1 (what every generator the trainers use accepts)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0 to {2**32 - 1}, got {text!r}") from None
    if not 0 <= value <= 2**32 - 1:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0 to {2**32 - 1}, got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text}")
    return value


def _model_info(args: argparse.Namespace) -> int:
    from ontogeny.core import model

    m = model.load(args.model, passive_springs=args.passive_springs)
    info = model.describe(m)
    print(model.format_table(info, Path(args.model or model.DEFAULT_MODEL)))
    if args.muscles:
        from ontogeny.core import muscles

        print()
        print(muscles.format_table(m))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from ontogeny.harness import bench

    if args.what == "rollout":
        print(bench.format_rollout(bench.rollout(threads=args.threads, episodes=args.episodes)))
    elif args.what == "controller":
        from ontogeny.harness import bench_controller as codegen_bench

        from ontogeny.harness import driver as harness

        try:  # the stepper's cost: a controller with a step section, the shipped stepping by default
            path = codegen_bench.STEPPING if args.controller is None else harness.controller_path(args.controller)
            cost = codegen_bench.stepper_cost(path)
        except ValueError as exc:
            raise CliError(f"bench controller --controller: {exc}") from None
        print(codegen_bench.format_controller(codegen_bench.controller()))
        print()
        print(codegen_bench.format_stepper(cost))
    elif args.what == "harness":
        from ontogeny.harness import driver as harness

        print(harness.format_bench(harness.bench(args.controller, duration=args.duration)))
    elif args.what == "engines":
        from ontogeny.harness import driver as harness

        print(harness.format_bench_engines(harness.bench_engines(args.controller, duration=args.duration)))
    return 0


def _harness(args: argparse.Namespace) -> int:
    from ontogeny.harness import driver as harness

    return harness.cli(args.run, args.options)


def _render(args: argparse.Namespace) -> int:
    from ontogeny.harness import driver as harness

    options = list(args.options)  # --out, --fps and --size may come after RUN too
    out = harness.take_option(options, "--out") or args.out
    fps = harness.take_option(options, "--fps") or args.fps
    size = harness.take_option(options, "--size") or args.size
    if not out:
        raise CliError("--out DIR is required (the folder for the frames)")
    try:
        fps = _positive_int(str(fps))
    except argparse.ArgumentTypeError as exc:
        raise CliError(f"--fps: {exc}") from None
    harness.check_output_folder(str(out), "--out")
    harness.parse_size(size)
    harness.check_run(args.run, [*options, "--fps", str(fps)])
    b = harness.build(args.run, view=False, engine=harness.engine_of(options))
    return harness.record_frames(b, Path(out), options, size=size, fps=fps)


def _robustness(args: argparse.Namespace) -> int:
    from ontogeny.robustness import command as robustness, report as robustness_report, settings as robustness_settings

    if args.random is not None or args.seed is not None:
        return _robustness_random(args)
    if args.walk is not None:
        raise CliError("--walk: expected with --random N (pushes while it walks)")
    s = robustness_settings.settings_from(threads=args.threads, directions=args.directions, durations=args.durations,
                                          variants=args.variants, body=args.body, push_at=args.push_at,
                                          window=args.window, tolerance=args.tolerance, max_force=args.max_force,
                                          engine=args.engine, model=args.model, without=args.without)
    for result, where in robustness.run_all(args.runs, Path(args.out) if args.out else None, s,
                                            json_file=args.json, progress=not args.quiet):
        print(robustness_report.summary(result, where))
    return 0


def _robustness_random(args: argparse.Namespace) -> int:
    from ontogeny.robustness import command as robustness, random_pushes, settings as robustness_settings

    if args.random is None:
        raise CliError("--seed: expected with --random N (the bisections draw nothing)")
    given = [o for o, v in (("--directions", args.directions), ("--durations", args.durations), ("--body", args.body),
                            ("--push-at", args.push_at), ("--tolerance", args.tolerance),
                            ("--max-force", args.max_force)) if v is not None]
    if given:
        raise CliError(f"{given[0]}: left out with --random (each push draws its direction, duration, "
                       "body and onset)")
    n = _whole(args.random, "--random", 1, random_pushes.MAX_DRAWS)
    seed = _whole(args.seed, "--seed", 0, 2**63 - 1) if args.seed is not None else 1
    s = robustness_settings.settings_from(threads=args.threads, variants=args.variants or "nominal", window=args.window,
                                          engine=args.engine, model=args.model, without=args.without, walk=args.walk)
    for result, where in robustness.run_random(args.runs, Path(args.out) if args.out else None, s, n, seed,
                                               json_file=args.json, progress=not args.quiet):
        print(random_pushes.summary(result, where))
    return 0


def _whole(text: str, option: str, lo: int, hi: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise CliError(f"{option} {text!r}: expected a whole number from {lo} to {hi}") from None
    if not lo <= value <= hi:
        raise CliError(f"{option} {text}: expected a whole number from {lo} to {hi}")
    return value


def _check_search_counts(args: argparse.Namespace) -> None:
    """step-train's, walk-train's and stop-train's counts: bounded work, a cap on every count."""
    for option, value, lo, hi in (("--generations", args.generations, 1, 100_000),
                                  ("--per-generation", args.per_generation, 1, 10_000),
                                  ("--popsize", args.popsize, 2, 1_000), ("--validation", args.validation, 1, 100_000),
                                  ("--threads", args.threads, 1, 256)):
        _whole(str(value), option, lo, hi)


def _search_arguments(p, seeded: str, generations: int, episodes: str, per_generation: int, held_out: str) -> None:
    """walk-train's and stop-train's common arguments: BASE, OUT and the search's budget."""
    p.add_argument("out", metavar="OUT", help="output folder")
    p.add_argument("--seed", type=_seed, default=1, help=f"CMA-ES's and the {seeded}' seed (default 1)")
    p.add_argument("--generations", type=_positive_int, default=generations,
                   help=f"CMA-ES generations (default {generations})")
    p.add_argument("--per-generation", type=_positive_int, default=per_generation,
                   help=f"episodes ({episodes}) per candidate per generation (default {per_generation})")
    p.add_argument("--popsize", type=_positive_int, default=12, help="candidates per generation (default 12)")
    p.add_argument("--validation", type=_positive_int, default=16, help=f"held-out {held_out} (default 16)")
    p.add_argument("--threads", type=_positive_int, default=2, help="episodes at a time (default 2)")
    p.add_argument("--seconds", type=_positive_float, default=float("inf"), help="wall-clock budget (default none)")


def _step_train(args: argparse.Namespace) -> int:
    from ontogeny.recovery import step_train

    _check_search_counts(args)
    if args.window > 60.0:
        raise CliError(f"--window {args.window:g}: expected at most 60 s after the onset")

    return step_train.run_args(args)


def _walk_train(args: argparse.Namespace) -> int:
    from ontogeny.recovery import walk_train

    _check_search_counts(args)
    return walk_train.run_args(args)


def _stop_train(args: argparse.Namespace) -> int:
    from ontogeny.recovery import stop_train

    _check_search_counts(args)
    return stop_train.run_args(args)


def _walk_report(args: argparse.Namespace) -> int:
    from ontogeny.robustness import walking

    _whole(str(args.threads), "--threads", 1, 256)
    if not 0.0 <= args.long <= 3600.0:
        raise CliError(f"--long {args.long:g}: expected 0 to 3600 s")
    return walking.run_args(args)


def _reflex_train(args: argparse.Namespace) -> int:
    from ontogeny.recovery import reflex_train

    settings = {"directions": args.directions.split(",") if args.directions is not None else None, "top": args.top,
                "window": args.window, "per_band": args.per_band, "max_bands": args.max_bands,
                "evaluations": args.evaluations, "seed": args.seed}
    log = reflex_train.Log(quiet=args.quiet)
    try:
        report = reflex_train.train(args.base, args.out, settings, threads=args.threads or os.cpu_count() or 1, log=log)
    finally:
        log.close()
    print(reflex_train.summary(report))
    print(f"reflex-train: wrote {Path(args.out) / 'controller.json'} and {Path(args.out) / 'reflex-train.json'}")
    return 0


def _codegen(args: argparse.Namespace) -> int:
    from ontogeny.generator import codegen

    written = codegen.generate(args.controller, args.out, prefix=args.prefix, real=args.real)
    print(f"codegen: wrote {len(written)} files into {args.out}: {', '.join(p.name for p in written)}")
    from ontogeny.core import controller
    from ontogeny.harness.driver import controller_path
    from ontogeny.train.controller_task import tasks

    path = controller_path(args.controller)
    note = tasks(controller.load(path), path).note  # what the harness would note too (a changed model, no spec)
    if note:
        print(f"ontogeny codegen: note: {path}: {note}", file=sys.stderr)
    return 0


def _train(args: argparse.Namespace) -> int:
    from ontogeny.train import spec, trainer as train

    if args.spec is None and not args.resume:
        raise CliError("SPEC is required unless --resume continues an existing run folder")
    trainer = train.Trainer(args.spec, Path(args.out), seed=args.seed, threads=args.threads,
                            population=args.population, max_generations=args.max_generations,
                            progress=not args.quiet, argv=["ontogeny", *args.argv], only=args.only, sets=args.set)
    try:
        ctl = trainer.run(resume=args.resume, force=args.force)
    except (spec.SpecError, train.TrainError) as exc:
        raise CliError(str(exc)) from None
    print(f"trained {trainer.spec.name} -> {Path(args.out) / 'controller.json'}")
    for m in trainer.results():
        state = "reached" if m["reached"] else "NOT reached"
        what = (f"validation {m['validation_stood']}/{m['validation_n']} pushes stood" if m["optimizer"] == "stepper"
                else f"validation objective {m['validation_objective']:.3f} (at most)" if m["optimizer"] in ("walker", "stopper")
                else f"best {m['fraction']:.3f} of max")
        print(f"  {m['name']:<12} {m['generations']:>4} generations {m['wall_s']:>8.1f} s  "
              f"{what}, threshold {m['threshold']:.2f} {state}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from ontogeny.core import controller
    from ontogeny.experiments import report

    try:
        path = report.write(args.runs, Path(args.out), with_frames=not args.no_frames, with_rates=not args.no_rates)
    except (report.ReportError, controller.ControllerError) as exc:
        raise CliError(str(exc)) from None
    print(f"report: {path}")
    return 0


def _experiment(args: argparse.Namespace) -> int:
    from ontogeny.experiments import experiment

    try:
        result = experiment.run(args.seeds, Path(args.out), threads=args.threads, multiple=args.multiple,
                                progress=not args.quiet, baselines=args.baselines, write_report=not args.no_report,
                                ray_address=args.ray_address,
                                hierarchies=args.hierarchies)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    if args.no_report:
        print("experiment: runs in " + " ".join(str(r) for r in result))
    else:
        print(f"experiment: report in {result}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from ontogeny.experiments import sweep

    states = sweep.run(args.spec, Path(args.out), seeds=args.seeds or (), sets=args.set, address=args.ray_address,
                       runs_per_node=args.runs_per_node, threads=args.threads, resume=args.resume,
                       progress=not args.quiet)
    done = sum(1 for s in states.values() if s == "done")
    failed = [n for n, s in states.items() if s == "failed"]
    print(f"sweep: {done} of {len(states)} runs done, {len(failed)} failed; report in {Path(args.out) / 'sweep.md'}")
    return 1 if failed else 0


def _demo(args: argparse.Namespace) -> int:
    from ontogeny.experiments import demo

    demo.run(Path(args.out), seed=args.seed, threads=args.threads, seconds=args.seconds, frames=not args.no_frames)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="ontogeny",
        description="Train physics-based character controllers as developmental hierarchies "
        "of NEAT modules, and emit them as allocation-free C.",
    )
    parser.add_argument("--version", action="version", version=f"ontogeny {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback of an error (also after COMMAND)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("model-info", help="print the humanoid's bodies, joints, DoF and masses")
    p.add_argument("--model", type=str, default=None, help="MJCF file (default: the shipped humanoid)")
    p.add_argument("--passive-springs", action="store_true", help="add the 30 Nm/rad joint springs of section 5.2.1")
    p.add_argument("--muscles", action="store_true", help="also list the muscles, F_max and moment arms at the rest pose")
    p.set_defaults(func=_model_info)

    p = sub.add_parser("train", help="evolve a hierarchy's modules one by one")
    p.add_argument("spec", nargs="?", default=None, help="spec file or shipped spec name (reaching, standing, ...)")
    p.add_argument("--out", required=True, help="run folder")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    p.add_argument("--threads", type=int, default=0, help="evaluation threads (default: one per CPU)")
    p.add_argument("--resume", action="store_true", help="continue a killed run in --out")
    p.add_argument("--force", action="store_true", help="overwrite an existing run folder")
    p.add_argument("--max-generations", type=_positive_int, default=None, help="override every module's budget")
    p.add_argument("--population", type=_positive_int, default=None, help="override every module's population")
    p.add_argument("--only", nargs="+", default=None, metavar="MODULE",
                   help="train just these modules and what they build on")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a spec key (repeatable): standing.neat.add_node_prob=0.03 (one module's), "
                   "population=32 (every module's), defaults.KEY, passive_springs=true")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_train)

    p = sub.add_parser("demo", help="train, generate C, run the harness, write the report (make demo)")
    p.add_argument("--out", default="runs/demo", help="run folder (default runs/demo; reused when finished)")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    p.add_argument("--threads", type=int, default=0, help="evaluation threads (default: one per CPU)")
    p.add_argument("--seconds", type=_positive_float, default=5.0, help="real-time harness run length (default 5)")
    p.add_argument("--no-frames", action="store_true", help="skip rendering the character")
    p.set_defaults(func=_demo)

    p = sub.add_parser("report", help="the thesis's tables and figures from run folders")
    p.add_argument("runs", nargs="+", help="run folders written by `ontogeny train`")
    p.add_argument("--out", required=True, help="report folder (report.md and pictures)")
    p.add_argument("--no-frames", action="store_true", help="skip rendering the character")
    p.add_argument("--no-rates", action="store_true", help="skip compiling the generated C for Table 5.2")
    p.set_defaults(func=_report)

    p = sub.add_parser("experiment", help="hierarchy vs baselines over seeds, then the report")
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3], help="seeds (default 1 2 3)")
    p.add_argument("--out", default="runs/experiment", help="folder of the runs (default runs/experiment)")
    p.add_argument("--multiple", type=_positive_float, default=3.0,
                   help="a baseline's budget in evaluations, as a multiple of the hierarchy's (default 3)")
    p.add_argument("--hierarchies", nargs="*", default=None, metavar="HIERARCHY",
                   help="hierarchies to train (default: reaching-thesis reaching reaching-cma; the first sets the "
                   "baselines' budget)")
    p.add_argument("--baselines", nargs="*", default=None, metavar="BASELINE",
                   help="baselines to train (default: standing-baseline standing-baseline-cma reaching-baseline)")
    p.add_argument("--no-report", action="store_true", help="train only; write the report later with `ontogeny report`")
    p.add_argument("--threads", type=int, default=0, help="evaluation threads (default: one per CPU; with Ray, 1 per run)")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="run the seeds at once as Ray tasks (as `ontogeny sweep` does): `local` for a local instance, "
                   "or a cluster's HOST:PORT or auto")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_experiment)

    p = sub.add_parser("sweep", help="a grid of spec overrides x seeds, each run a Ray task, then the sweep's report",
                       description="Train every combination of the --set values, once per seed, on Ray (a local instance, "
                       "started and stopped here, or the cluster at --ray-address). Each run is what `ontogeny train SPEC "
                       "--seed S --set KEY=V ...` makes, and its run.json says so; run folders land in --out (shipped back "
                       "from the workers, no shared disk needed); DIR/sweep.md and sweep.png compare the values.")
    p.add_argument("spec", nargs="?", default=None, help="spec file or shipped spec name (not needed with --resume)")
    p.add_argument("--out", required=True, help="sweep folder: one run folder per run, sweep.json, status.json, sweep.md")
    p.add_argument("--seeds", type=int, nargs="+", default=None, help="seeds of every grid point (default 1)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="a spec key and its values, one axis of the grid (repeatable); KEY as for `train --set`: "
                   "standing.neat.add_node_prob (one module's), population (every module's), defaults.KEY")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="join this Ray cluster (HOST:PORT of its head, or auto) instead of starting a local instance")
    p.add_argument("--runs-per-node", type=_positive_int, default=None, metavar="N",
                   help="runs at a time on each node (default: its CPUs / --threads)")
    p.add_argument("--threads", type=_positive_int, default=None, metavar="N",
                   help="C rollout threads per run (default 1, or CPUs / --runs-per-node)")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out: finished runs kept, the others resumed")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_sweep)

    p = sub.add_parser("bench", help="benchmarks, measured side by side in one run")
    p.add_argument("what", choices=["rollout", "controller", "harness", "engines"],
                   help="rollout: C episodes vs plain mj_step vs a Python loop; "
                   "controller: generated C vs the interpreter vs neat-python, control steps/s; "
                   "harness: the harness's physics steps/s with the controller in the loop vs plain mj_step; "
                   "engines: physics time per step, MuJoCo against Bullet, the controller in the loop")
    p.add_argument("--threads", type=_positive_int, default=2, help="threads for the batched runs (default 2)")
    p.add_argument("--episodes", type=_positive_int, default=16, help="episodes per batch (default 16)")
    p.add_argument("--controller", type=str, default=None,
                   help="harness, engines: the run folder or controller.json (default: the shipped standing controller); "
                        "controller: one with a stepper, whose cost it measures (default: the shipped stepping)")
    p.add_argument("--duration", type=_positive_float, default=4.0,
                   help="harness: simulated seconds per run (default 4; the best of 15 interleaved runs counts); "
                   "engines: per run (5 pairs)")
    p.set_defaults(func=_bench)

    p = sub.add_parser("harness", help="build the C harness for a controller and run it (timing, behaviour, viewer)",
                       description="Generate the controller's C, build sim_harness against MuJoCo and run it. "
                       "Options after RUN go to the harness binary (`ontogeny harness RUN --help` lists them): "
                       "--duration S, --physics-hz HZ, --control-hz HZ, --realtime, --modules LIST, --without LIST, "
                       "--push BODY:FORCE:DX,DY,DZ:START:DURATION, --command T:FORWARD:SIDE:TURN, --hold-heading, --goal X,Y,Z, "
                       "--stepper-off, "
                       "--model FILE, --json PATH, --stop-on-failure, "
                       "--no-rt, --bench [N], --view [--frames N --screenshot FILE --size WxH], --quiet. "
                       "Taken here: --rebuild, --build-dir DIR, --record DIR (PNG frames, headless), --record-size WxH.",
                       epilog="A push, --push BODY:FORCE:DX,DY,DZ:START:DURATION (repeatable; e.g. "
                       "thorax:400:-1,0,0:2:0.1): a constant force of FORCE N along the unit vector of (DX, DY, DZ), "
                       "world frame, at the body's centre of mass (MuJoCo's xfrc_applied of the body; no torque). "
                       "It acts on physics step k, counted from the reset at 0, when START <= k * timestep < "
                       "START + DURATION (k times the timestep in double, not an accumulated time), set before the "
                       "step's physics for the whole step: at 500 Hz, START 2 and DURATION 0.1 are steps 1000 to "
                       "1049, an impulse of FORCE * 0.1 N s. The reset is the model's 'rest' keyframe as written, "
                       "every velocity 0, no settling. Training's pushes and the generated MuJoCo adapter's "
                       "NAME_mj_push_init / NAME_mj_apply_pushes (`ontogeny codegen`) apply them the same way, "
                       "bit for bit.")
    p.add_argument("run", type=str, help="a run folder or a controller.json")
    p.add_argument("options", nargs=argparse.REMAINDER, help="harness options (see above)")
    p.set_defaults(func=_harness)

    p = sub.add_parser("render", help="run the harness headless and draw it into PNG frames (EGL or OSMesa)")
    p.add_argument("run", type=str, help="a run folder or a controller.json")
    p.add_argument("--out", type=str, default=None, help="folder for frame_NNNNN.png (and trajectory.npy); required")
    p.add_argument("--fps", type=_positive_int, default=30, help="frames per simulated second (default 30)")
    p.add_argument("--size", type=str, default="640x480", help="frame size WIDTHxHEIGHT (default 640x480)")
    p.add_argument("options", nargs=argparse.REMAINDER, help="harness options, e.g. --duration 4 --push ...")
    p.set_defaults(func=_render)

    p = sub.add_parser("robustness", help="the largest push each direction survives, through the C harness",
                       description="Bisect the force of a horizontal push on the thorax (at 2 s, for 0.1 and 0.2 s) "
                       "in 8 directions until the harness's fall rules fire, on the controller's model and on "
                       "perturbed copies (mass, friction): a table, a polar plot and every step as JSON.")
    p.add_argument("runs", nargs="+", metavar="RUN", help="run folders or controller.json files")
    p.add_argument("--out", default=None, help="output folder (default RUN/robustness, runs/robustness/NAME for a shipped controller; "
                   "OUT/NAME/ for each of several)")
    p.add_argument("--json", default=None, metavar="FILE", help="also write the result as JSON into FILE")
    p.add_argument("--threads", default=None, help="harness processes at a time (default: one per CPU)")
    p.add_argument("--directions", default=None, metavar="LIST",
                   help="all (default) or names: forward,forward-left,left,back-left,back,back-right,right,forward-right")
    p.add_argument("--durations", default=None, metavar="LIST", help="push durations in s (default 0.1,0.2)")
    p.add_argument("--variants", default=None, metavar="LIST",
                   help="models: nominal, mass-K, friction-MU (default nominal,mass-0.9,mass-1.1,friction-0.4,friction-1.2)")
    p.add_argument("--body", default=None, help="the body pushed (default thorax)")
    p.add_argument("--push-at", default=None, metavar="S", help="when the push starts, s (default 2)")
    p.add_argument("--window", default=None, metavar="S", help="how long the run goes on after the push starts, s (default 6)")
    p.add_argument("--tolerance", default=None, metavar="N", help="bisection width at the end, N (default 2)")
    p.add_argument("--max-force", default=None, metavar="N", help="largest force tried, N (default 2000)")
    p.add_argument("--engine", default=None, help="the harness's physics: mujoco (default) or bullet")
    p.add_argument("--model", default=None, metavar="FILE",
                   help="MJCF the runs and variants use (default: the controller's; e.g. the muscle humanoid)")
    p.add_argument("--without", default=None, metavar="LIST", help="modules switched off in every run (the harness's --without)")
    p.add_argument("--walk", default=None, metavar="MPS", help="with --random: walk this fast forward (m/s, commanded from "
                   "0 s: the harness's --command) while pushed; a controller with a stepper")
    p.add_argument("--random", default=None, metavar="N",
                   help="instead of bisections: N pushes drawn at random (impulse 0-80 N·s stratified in 10 N·s bins, "
                        "any direction, 0.05-0.2 s, thorax or pelvis, onset 1.5-4 s), survival per bin (default variants: nominal)")
    p.add_argument("--seed", default=None, metavar="S", help="the random pushes' seed (default 1; with --random)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_robustness)

    p = sub.add_parser("reflex-train", help="search step schedules and thresholds: a controller with a step reflex",
                       description="For each direction: the forces the controller alone stands, then step schedules "
                       "searched by CMA-ES band by band from the force it falls at up to --top, each with the threshold "
                       "its pushes jump the sensed velocity over; writes OUT/controller.json and OUT/reflex-train.json. "
                       "A killed run resumes where it stopped.")
    p.add_argument("base", metavar="BASE", help="a run folder or controller.json (with vel_forward / vel_left inputs)")
    p.add_argument("out", metavar="OUT", help="output folder")
    p.add_argument("--directions", default=None, metavar="LIST", help="some of forward,backward,left,right (default all)")
    p.add_argument("--top", type=_positive_float, default=None, metavar="N", help="the largest force a band is searched for (default 600: 60 N·s)")
    p.add_argument("--window", type=_positive_float, default=None, metavar="N", help="the span of forces one band is searched on (default 60)")
    p.add_argument("--per-band", type=_positive_int, default=None, metavar="K", help="forces searched per band (default 4)")
    p.add_argument("--max-bands", type=_positive_int, default=None, metavar="K", help="bands per direction at most (default 8)")
    p.add_argument("--evaluations", type=_positive_int, default=None, metavar="N",
                   help="episodes one band's search may run (default 40000)")
    p.add_argument("--seed", type=_positive_int, default=None, help="CMA-ES's seed (band k uses seed + k - 1; default 1)")
    p.add_argument("--threads", type=_positive_int, default=None,
                   help="episodes at a time (default: one per CPU; the result does not depend on it)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_reflex_train)

    p = sub.add_parser("step-train", help="search the stepper's parameters under random pushes: a controller that steps",
                       description="CMA-ES over the stepper's parameters (ontogeny.core.stepper) in runtime_c's episode, "
                       "each generation on its own random pushes, the best chosen on a held-out validation set; writes "
                       "OUT/controller.json (BASE with a step section) and OUT/step_train.json.")
    p.add_argument("base", metavar="BASE", help="a run folder or controller.json with the recovery inputs")
    p.add_argument("out", metavar="OUT", help="output folder")
    p.add_argument("--seed", type=_seed, default=1, help="CMA-ES's and the draws' seed (default 1)")
    p.add_argument("--generations", type=_positive_int, default=20, help="CMA-ES generations (default 20)")
    p.add_argument("--per-generation", type=_positive_int, default=12,
                   help="random pushes per candidate per generation (default 12)")
    p.add_argument("--popsize", type=_positive_int, default=8, help="candidates per generation (default 8)")
    p.add_argument("--validation", type=_positive_int, default=32, help="held-out validation draws (default 32)")
    p.add_argument("--window", type=_positive_float, default=10.0,  # ontogeny.train.step_search.WINDOW_S
                   help="seconds after the onset a push is judged on (default 10)")
    p.add_argument("--max-impulse", type=_positive_float, default=60.0, help="the largest impulse drawn, N·s (default 60)")
    p.add_argument("--min-impulse", type=float, default=0.0, help="the smallest 10 N·s bin drawn from, N·s (default 0)")
    p.add_argument("--threads", type=_positive_int, default=2, help="episodes at a time (default 2)")
    p.add_argument("--seconds", type=_positive_float, default=float("inf"), help="wall-clock budget (default none)")
    p.set_defaults(func=_step_train)

    p = sub.add_parser("walk-train", help="search walking's parameters under commanded velocities: a controller that walks",
                       description="CMA-ES over the stepper's walk_ parameters (its walking gait; the recovery's are "
                       "kept) in runtime_c's episode, each generation on its own commanded velocities (two per "
                       "episode), the best chosen on held-out ones; writes OUT/controller.json and OUT/walk_train.json.")
    p.add_argument("base", metavar="BASE", help="a run folder or controller.json with a stepper (step section)")
    _search_arguments(p, "commands", 20, "command schedules", 8, "schedules")
    p.add_argument("--start", default=None, metavar="FILE",
                   help="start from a gait found before: a walk_train.json record or a controller with one "
                        "(default: the stepping's own gait)")
    p.set_defaults(func=_walk_train)

    p = sub.add_parser("stop-train", help="search the stop gait on a controller that walks: a stop after a walk",
                       description="CMA-ES over the stepper's stop_ parameters (the stop gait, stop_mode 1; the "
                       "recovery's and walking's are kept) in runtime_c's episode, each generation on its own walks "
                       "that end in 0, 0, 0, the best chosen on held-out ones; writes OUT/controller.json and "
                       "OUT/stop_train.json. Experimental: docs/walking.md, Stopping.")
    p.add_argument("base", metavar="BASE", help="a run folder or controller.json that walks (walk_ parameters)")
    _search_arguments(p, "walks", 40, "walks stopped", 16, "stops")
    p.add_argument("--without", type=_module_list, default=(), metavar="LIST",
                   help="modules masked off in the episodes (e.g. the character's reaching, not trained to walk)")
    p.set_defaults(func=_stop_train)

    p = sub.add_parser("walk-report", help="how a controller with a stepper walks when told: speeds, stop, footsteps",
                       description="Commanded velocities from rest in runtime_c's episode (the harness's loop): "
                       "measured against commanded, falls, steps, slip per step; a stop from 1 m/s; a table, JSON "
                       "and a plot (speed tracking, footsteps from above).")
    p.add_argument("run", metavar="RUN", help="a run folder or controller.json with a stepper")
    p.add_argument("--out", default=None, help="output folder (default RUN/walk_report, runs/walk_report/NAME for a "
                   "shipped controller)")
    p.add_argument("--long", type=float, default=0.0, help="also walk this many seconds at 1 m/s (default 0: not)")
    p.add_argument("--without", type=_module_list, default=(), metavar="LIST",
                   help="modules masked off, comma-separated (e.g. the character's reaching, not trained to walk)")
    p.add_argument("--threads", type=_positive_int, default=2, help="episodes at a time (default 2)")
    p.set_defaults(func=_walk_report)

    p = sub.add_parser("codegen", help="controller.json -> allocation-free C (header, source, MuJoCo adapter, examples, CMake, Makefile)")
    p.add_argument("controller", type=str, help="a trained controller.json (RUN/controller.json)")
    p.add_argument("--out", type=str, required=True, help="output folder (made if missing; other files in it are kept)")
    p.add_argument("--prefix", type=str, default="ontogeny",
                   help="C name prefix of the files, functions and macros (default ontogeny)")
    p.add_argument("--real", choices=["double", "float"], default="double",
                   help="floating-point type of the generated code (default double: bit-identical to the trainer)")
    p.set_defaults(func=_codegen)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand. Exit status: 0 done, 2 refused (one line naming file, key and what was
    expected), 1 a bug (one line, the traceback saved to a file; --debug prints it instead)."""
    raw = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in raw  # anywhere on the line, also after a subcommand
    parser = build_parser()
    args = parser.parse_args([a for a in raw if a != "--debug"])
    args.argv = [a for a in raw if a != "--debug"]  # the command as given (run.json records it), also in-process
    return front_door.guarded(f"ontogeny {args.command}", lambda: args.func(args), debug, refusals=(CliError,),
                              command=args.command)


if __name__ == "__main__":
    sys.exit(main())
