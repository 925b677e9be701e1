"""What the walking-report scripts share: their harness options and a build per engine."""
from ontogeny.harness import driver as harness


def take(argv: list, flag: str) -> tuple:
    """(the harness options flag FLAG VALUE makes, argv without them): [] if not given."""
    if flag not in argv:
        return [], argv
    k = argv.index(flag)
    if k + 1 >= len(argv):
        raise SystemExit(f"{flag}: expected a value after it")
    return [flag, argv[k + 1]], argv[:k] + argv[k + 2:]


def engines(run, blanks: int):
    """(engine, its harness build, its extra options) for MuJoCo then Bullet; an engine that does
    not build prints a table row saying why (after `blanks` empty cells) and is left out."""
    for engine in ("mujoco", "bullet"):
        try:
            b = harness.build(run, engine=engine)
        except harness.HarnessError as err:
            print(f"| {engine} | " + "- | " * blanks + f"not built: {str(err).splitlines()[0]} |")
            continue
        yield engine, b, ["--engine", "bullet"] if engine == "bullet" else []
