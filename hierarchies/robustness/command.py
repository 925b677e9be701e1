"""`ontogeny robustness RUN...`: the largest push a controller survives, per direction, in the C harness.

    ontogeny robustness RUN... [--out DIR] [--json FILE] [--threads N] [--directions LIST]
                       [--durations LIST] [--variants LIST] [--body NAME] [--push-at S]
                       [--window S] [--tolerance N] [--max-force N] [--quiet]

For every (model variant, push duration, direction): the largest horizontal push on the
thorax the character survives, by bisection on the force (robustness_measure.py says how).
Output: OUT/robustness.md (tables), robustness.json, robustness.png (polar plot), models/.

The parts: robustness_settings.py (the options), robustness_measure.py (the bisections through
the harness, one controller), robustness_variants.py (the perturbed models),
robustness_capture_point.py (the stance's bound), robustness_report.py (tables, plot, files,
the report's section); this file: the command over several RUNs.
"""

from __future__ import annotations

import json
from pathlib import Path

from ontogeny.core import checks
from ontogeny.harness import driver as harness
from ontogeny.core.paths import TRAINED_DIR
from ontogeny.robustness.measure import measure, run_name
from ontogeny.robustness.report import FORMAT, FORMAT_VERSION, combine
from ontogeny.robustness.settings import RobustnessError, Settings


def default_out(run) -> Path:
    """RUN/robustness (beside the controller.json); for a shipped controller, which lives in the
    package, runs/robustness/NAME under the current folder."""
    p = Path(run)
    folder = p if p.is_dir() else p.parent
    if folder.resolve().is_relative_to(TRAINED_DIR.resolve()):
        return Path("runs") / "robustness" / run_name(harness.controller_path(run))
    return folder / "robustness"


def _outputs(runs, out: Path | None, json_file) -> list:
    """(RUN, its output folder) for each RUN, after the checks both kinds of measurement share."""
    paths = [harness.controller_path(r) for r in runs]
    if out is not None and out.exists() and not out.is_dir():
        raise RobustnessError(f"--out {out}: expected a folder, it is a file")
    if json_file is not None:
        problem = checks.output_file_problem(str(json_file))
        if problem in ("folder", "special"):
            raise RobustnessError(f"--json {json_file}: expected a regular file path, it is a folder, a device or "
                                  "another special file")
        if problem:
            raise RobustnessError(f"--json {json_file}: expected a file in a folder that exists and is writable")
    names = [run_name(p) for p in paths]
    if len(set(names)) != len(names):
        raise RobustnessError("RUN: two runs have the same name; measure them one at a time with --out")
    return [(r, (out / name if len(runs) > 1 else out) if out else default_out(r)) for r, name in zip(runs, names)]


def run_all(runs, out: Path | None, s: Settings, json_file: Path | None = None, progress: bool = True) -> list:
    """`ontogeny robustness RUN...`: one measurement per RUN (OUT/<name>/ when several), then a
    combined table and plot in OUT when several share it."""
    from ontogeny.core.controller import write_atomic

    results = [(measure(r, where, s, progress=progress), where) for r, where in _outputs(runs, out, json_file)]
    if out and len(runs) > 1:
        combine(results, out)
    if json_file:
        doc = results[0][0] if len(results) == 1 else {"format": FORMAT + "-set", "format_version": FORMAT_VERSION,
                                                       "runs": [r for r, _ in results]}
        write_atomic(Path(json_file), json.dumps(doc, indent=1) + "\n")
    return results


def run_random(runs, out: Path | None, s: Settings, n: int, seed: int, json_file: Path | None = None,
               progress: bool = True) -> list:
    """`ontogeny robustness RUN... --random N --seed S`: the same N drawn pushes on every RUN
    (random_pushes.py); OUT/<name>/ when several."""
    from ontogeny.core.controller import write_atomic
    from ontogeny.robustness import random_pushes

    random_pushes.draws(n, seed)  # a bad N is refused before anything is built
    results = [(random_pushes.measure_random(r, where, s, n, seed, progress=progress), where)
               for r, where in _outputs(runs, out, json_file)]
    if json_file:
        doc = results[0][0] if len(results) == 1 else {"format": random_pushes.FORMAT + "-set",
                                                       "format_version": random_pushes.FORMAT_VERSION,
                                                       "runs": [r for r, _ in results]}
        write_atomic(Path(json_file), json.dumps(doc, indent=1) + "\n")
    return results
