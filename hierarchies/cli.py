"""`ontogeny`: the one console command. Each subcommand lives in the module that does the work."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__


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


def _model_info(args: argparse.Namespace) -> int:
    from . import model

    info = model.describe(model.load(args.model, passive_springs=args.passive_springs))
    print(model.format_table(info, Path(args.model or model.DEFAULT_MODEL)))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from . import bench

    if args.what == "rollout":
        print(bench.format_rollout(bench.rollout(threads=args.threads, episodes=args.episodes)))
    elif args.what == "controller":
        from generator import bench as codegen_bench

        print(codegen_bench.format_controller(codegen_bench.controller()))
    return 0


def _codegen(args: argparse.Namespace) -> int:
    from generator import codegen

    written = codegen.generate(args.controller, args.out, prefix=args.prefix, real=args.real)
    print(f"codegen: wrote {len(written)} files into {args.out}: {', '.join(p.name for p in written)}")
    return 0


def _train(args: argparse.Namespace) -> int:
    from . import spec, train

    if args.spec is None and not args.resume:
        raise CliError("SPEC is required unless --resume continues an existing run folder")
    trainer = train.Trainer(args.spec, Path(args.out), seed=args.seed, threads=args.threads,
                            population=args.population, max_generations=args.max_generations,
                            progress=not args.quiet, argv=["ontogeny", *sys.argv[1:]])
    try:
        ctl = trainer.run(resume=args.resume, force=args.force)
    except (spec.SpecError, train.TrainError) as exc:
        raise CliError(str(exc)) from None
    print(f"trained {trainer.spec.name} -> {Path(args.out) / 'controller.json'}")
    for m in ctl.modules:
        state = "reached" if m["reached"] else "NOT reached"
        print(f"  {m['name']:<12} {m['generations']:>4} generations {m['wall_s']:>8.1f} s  "
              f"best {m['fraction']:.3f} of max, threshold {m['threshold']:.2f} {state}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ontogeny",
        description="Train physics-based character controllers as developmental hierarchies "
        "of NEAT modules, and emit them as allocation-free C.",
    )
    parser.add_argument("--version", action="version", version=f"ontogeny {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("model-info", help="print the humanoid's bodies, joints, DoF and masses")
    p.add_argument("--model", type=str, default=None, help="MJCF file (default: the shipped humanoid)")
    p.add_argument("--passive-springs", action="store_true", help="add the 30 Nm/rad joint springs of section 5.2.1")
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
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_train)

    p = sub.add_parser("bench", help="benchmarks, measured side by side in one run")
    p.add_argument("what", choices=["rollout", "controller"],
                   help="rollout: C episodes vs plain mj_step vs a Python loop; "
                   "controller: generated C vs the interpreter vs neat-python, control steps/s")
    p.add_argument("--threads", type=_positive_int, default=2, help="threads for the batched runs (default 2)")
    p.add_argument("--episodes", type=_positive_int, default=16, help="episodes per batch (default 16)")
    p.set_defaults(func=_bench)

    p = sub.add_parser("codegen", help="controller.json -> allocation-free C (header, source, CMake, example)")
    p.add_argument("controller", type=str, help="a trained controller.json (RUN/controller.json)")
    p.add_argument("--out", type=str, required=True, help="output folder (made if missing; other files in it are kept)")
    p.add_argument("--prefix", type=str, default="ontogeny",
                   help="C name prefix of the files, functions and macros (default ontogeny)")
    p.add_argument("--real", choices=["double", "float"], default="double",
                   help="floating-point type of the generated code (default double: bit-identical to the trainer)")
    p.set_defaults(func=_codegen)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except CliError as exc:
        print(f"ontogeny {args.command}: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # validation errors carry file, key and expectation
        print(f"ontogeny {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
