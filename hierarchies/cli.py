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

    p = sub.add_parser("bench", help="benchmarks, measured side by side in one run")
    p.add_argument("what", choices=["rollout"], help="rollout: C episodes vs plain mj_step vs a Python loop")
    p.add_argument("--threads", type=_positive_int, default=2, help="threads for the batched runs (default 2)")
    p.add_argument("--episodes", type=_positive_int, default=16, help="episodes per batch (default 16)")
    p.set_defaults(func=_bench)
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
