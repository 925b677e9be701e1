"""`python -m ontogeny.muscles --write | --check`: the muscle models, written from humanoid27.xml.

    models/humanoid27_muscles.xml          fixed tendons (ontogeny.muscles.muscle_model)
    models/humanoid27_muscles_spatial.xml  the legs on spatial tendons (ontogeny.muscles.muscle_paths)

--check exits 1 if a file is stale (tests/test_muscles*.py run it).
"""

import sys

from ontogeny.core.rendered import write_or_check
from ontogeny.muscles import muscle_model, muscle_paths


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv not in (["--write"], ["--check"]):
        print(f"python -m ontogeny.muscles: expected --write or --check, got {' '.join(argv) or 'nothing'}", file=sys.stderr)
        return 2
    a = write_or_check(muscle_model.MUSCLE_MODEL, muscle_model.render(), "ontogeny.muscles", argv)
    b = write_or_check(muscle_paths.SPATIAL_MODEL, muscle_paths.render(), "ontogeny.muscles", argv)
    return max(a, b)


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.muscles", main))
