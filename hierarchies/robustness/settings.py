"""The options of `ontogeny robustness` (robustness.py): what is measured and how finely.

Directions are the eight compass points of the character's stance, angles from +x (forward,
where the toes point) towards +y (its left): forward 0, forward-left 45, left 90, ... right 270.
Model variants are named nominal, mass-K or friction-MU (robustness_variants.py writes them).
settings_from turns the command line's strings into Settings; a bad one is a RobustnessError
whose message names the option and what was expected.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from ontogeny.harness import driver as harness

DIRECTIONS = {"forward": 0, "forward-left": 45, "left": 90, "back-left": 135, "back": 180,
              "back-right": 225, "right": 270, "forward-right": 315}
DEFAULT_VARIANTS = ("nominal", "mass-0.9", "mass-1.1", "friction-0.4", "friction-1.2")
DEFAULT_DURATIONS = (0.1, 0.2)
# After a bisection, pushes of these fractions of the largest survived force are run too: the
# bisection assumes that a smaller push never fells the character where a larger one did not;
# these say where that does not hold (fell_below_N in the JSON, * in the table).
MONOTONE_PROBES = (0.25, 0.5, 0.75)
MAX_FORCE_N = harness.PUSH_FORCE_MAX_N  # what the harness takes
MAX_RUN_S = 86_400.0
# The bisection's floor: a tolerance below TOLERANCE_MIN_N says nothing the harness can resolve;
# with MAX_FORCE_N it bounds a cell to log2(1e6 / 0.01) = 27 halvings (2000 N to 2 N takes 10).
TOLERANCE_MIN_N = 0.01
WALK_MAX_MPS = 2.0  # <PREFIX>_COMMAND_MAX


class RobustnessError(ValueError):
    """A request that cannot be met; the message names the option and what was expected."""


@dataclass
class Settings:
    body: str = "thorax"
    push_at: float = 2.0  # s, when the push starts
    window: float = 6.0  # s after the push starts that the run goes on
    durations: tuple = DEFAULT_DURATIONS
    directions: tuple = tuple(DIRECTIONS)
    variants: tuple = DEFAULT_VARIANTS
    tolerance: float = 2.0  # N: the bisection stops when [survived, fell] is this narrow
    max_force: float = 2000.0  # N: the first probe; a cell that survives it is ">= max_force"
    threads: int = field(default_factory=lambda: os.cpu_count() or 1)
    engine: str = "mujoco"  # the harness's physics (--engine): mujoco or bullet
    model: str | None = None  # --model: the MJCF file the runs and variants use (default: the controller's)
    without: tuple = ()  # modules switched off in every run (the harness's --without)
    walk: float | None = None  # --walk: m/s forward commanded from 0 s (the harness's --command), or None

    @property
    def run_s(self) -> float:
        return self.push_at + self.window

    def max_steps(self) -> int:
        """Harness runs one bisection takes at most: the probe at max_force, the halvings, the
        monotonicity probes below the result."""
        return 1 + max(0, math.ceil(math.log2(self.max_force / self.tolerance))) + len(MONOTONE_PROBES)

    def without_args(self) -> list:
        """The harness's --without option for the modules switched off (none: no option)."""
        return ["--without", ",".join(self.without)] if self.without else []

    def walk_args(self) -> list:
        """The harness's --command for --walk (none: no option)."""
        return ["--command", f"0:{self.walk!r}:0:0"] if self.walk is not None else []


def _number(option: str, text, low: float | None = 0.0, strict: bool = True) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise RobustnessError(f"{option} {text!r}: expected a number") from None
    if not math.isfinite(value) or (low is not None and (value <= low if strict else value < low)):
        raise RobustnessError(f"{option} {text}: expected a finite number {'>' if strict else '>='} {low:g}")
    return value


def _names(option: str, text: str) -> list:
    items = [x.strip() for x in str(text).split(",")]
    if not all(items):
        raise RobustnessError(f"{option} {text!r}: expected a comma-separated list without empty items")
    if len(set(items)) != len(items):
        raise RobustnessError(f"{option} {text!r}: an item is given twice")
    return items


def parse_variant(name: str) -> tuple[str, float | None]:
    """'nominal', 'mass-K' or 'friction-MU' -> (kind, value)."""
    if name == "nominal":
        return "nominal", None
    kind, _, value = name.partition("-")
    if kind in ("mass", "friction") and value:
        try:
            v = float(value)
        except ValueError:
            v = float("nan")
        if math.isfinite(v) and v > 0:
            return kind, v
    raise RobustnessError(f"--variants {name!r}: expected nominal, mass-K (K > 0, e.g. mass-0.9) or "
                          f"friction-MU (MU > 0, e.g. friction-0.4)")


def settings_from(threads=None, directions=None, durations=None, variants=None, body=None, push_at=None,
                  window=None, tolerance=None, max_force=None, engine=None, model=None, without=None,
                  walk=None) -> Settings:
    """Settings from the command line's strings (None: the default); RobustnessError names the option."""
    s = Settings()
    if threads is not None:
        try:
            s.threads = int(threads)
        except ValueError:
            raise RobustnessError(f"--threads {threads!r}: expected a positive integer") from None
        if s.threads < 1:
            raise RobustnessError(f"--threads {threads}: expected a positive integer")
    if directions is not None:
        names = list(DIRECTIONS) if directions == "all" else _names("--directions", directions)
        bad = [n for n in names if n not in DIRECTIONS]
        if bad:
            raise RobustnessError(f"--directions {bad[0]!r}: expected 'all' or names from {', '.join(DIRECTIONS)}")
        s.directions = tuple(sorted(names, key=DIRECTIONS.get))
    if durations is not None:
        s.durations = tuple(sorted(_number("--durations", d) for d in _names("--durations", durations)))
    if variants is not None:
        names = _names("--variants", variants)
        for n in names:
            parse_variant(n)
        s.variants = tuple(names)
    if body is not None:
        if not body or any(c in body for c in ":, "):
            raise RobustnessError(f"--body {body!r}: expected a body name of the model")
        s.body = body
    if push_at is not None:
        s.push_at = _number("--push-at", push_at, strict=False)
    if window is not None:
        s.window = _number("--window", window)
    if tolerance is not None:
        s.tolerance = _number("--tolerance", tolerance)
        if s.tolerance < TOLERANCE_MIN_N:
            raise RobustnessError(f"--tolerance {tolerance}: expected at least {TOLERANCE_MIN_N:g} N")
    if max_force is not None:
        s.max_force = _number("--max-force", max_force)
        if s.max_force > MAX_FORCE_N:
            raise RobustnessError(f"--max-force {max_force}: expected at most {MAX_FORCE_N:g} N")
    if engine is not None:
        if engine not in harness.ENGINES:
            raise RobustnessError(f"--engine {engine!r}: expected one of {', '.join(harness.ENGINES)}")
        s.engine = engine
    if without is not None:
        s.without = tuple(_names("--without", without))
    if walk is not None:
        try:
            s.walk = float(walk)
        except ValueError:
            s.walk = float("nan")
        if not -WALK_MAX_MPS <= s.walk <= WALK_MAX_MPS:
            raise RobustnessError(f"--walk {walk!r}: expected a forward speed from -{WALK_MAX_MPS:g} to {WALK_MAX_MPS:g} m/s "
                                  "(the generated controller's COMMAND_MAX)")
    if model is not None:
        from ontogeny.core import model as modelmod

        try:
            modelmod.describe(modelmod.load(model))
        except modelmod.ModelError as exc:
            raise RobustnessError(f"--model {model}: expected an MJCF file of a humanoid MuJoCo loads: "
                                  f"{str(exc).splitlines()[0]}") from None
        s.model = str(Path(model).resolve())
        if s.engine == "bullet" and modelmod.muscles_on_general_tendons(modelmod.load(model)):
            raise RobustnessError(f"--model {model}: has muscles on spatial tendons; --engine bullet simulates muscles on "
                                  "fixed tendons only (measure it with --engine mujoco)")
    if s.push_at + s.window > MAX_RUN_S:
        raise RobustnessError(f"--window {s.window:g}: --push-at + --window should be at most {MAX_RUN_S:g} s")
    if s.max_force <= s.tolerance:
        raise RobustnessError(f"--max-force {s.max_force:g}: expected more than --tolerance ({s.tolerance:g} N)")
    for d in s.durations:
        if d > s.window:
            raise RobustnessError(f"--durations {d:g}: a push must end inside --window ({s.window:g} s)")
    return s
