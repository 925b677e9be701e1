"""Compiler and linker flags for building C against the MuJoCo that the mujoco wheel ships,
and the one recipe for the C runtime library the trainer loads (libontogeny.so).

The wheel carries its headers in site-packages/mujoco/include and the library as
libmujoco.so.<version> beside them, with no unversioned symlink, so C code links with
-l:libmujoco.so.<version> and an rpath. Nothing here is hard-coded: it is read from the
installed package.

    python -m ontogeny.core.mujoco_build --cflags
    python -m ontogeny.core.mujoco_build --libs
    python -m ontogeny.core.mujoco_build --runtime SRC_DIR OUT    (what `make lib` runs)

The runtime recipe is shared by `make lib`, `make setup` and `pip install` (setup.py loads
this file by path, so it imports nothing from the package). It links with the rpath
$ORIGIN/../mujoco, where an installed wheel's libmujoco lies (site-packages/ontogeny beside
site-packages/mujoco), never with the folder it was built against (pip's build environment
is temporary); ontogeny.core.runtime imports mujoco before loading it, which loads libmujoco under
its soname and so satisfies the runtime's dependency wherever the library lies.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
from pathlib import Path

WARN = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
# -ffp-contract=off: no fused multiply-adds, so C and Python agree to the last bit (after
# CFLAGS, so that it wins).
RUNTIME_FLAGS = ["-ffp-contract=off", "-fPIC", "-shared"]
RUNTIME_RPATH = "$ORIGIN/../mujoco"
RUNTIME_LIBRARY = "libontogeny.so"


def package_dir() -> Path:
    import mujoco  # imported late: `--help` works without it

    return Path(mujoco.__file__).resolve().parent


def include_dir() -> Path:
    path = package_dir() / "include"
    if not (path / "mujoco" / "mujoco.h").is_file():
        raise FileNotFoundError(f"mujoco wheel has no headers at {path}/mujoco/mujoco.h")
    return path


def library_path() -> Path:
    import mujoco

    lib = package_dir() / f"libmujoco.so.{mujoco.__version__}"
    if lib.is_file():
        return lib
    found = sorted(package_dir().glob("libmujoco.so.*"))
    if not found:
        raise FileNotFoundError(f"mujoco wheel has no libmujoco.so.* in {package_dir()}")
    return found[-1]


def cflags() -> str:
    # -isystem: MuJoCo's own headers are not -pedantic clean; ours must be.
    return f"-isystem {include_dir()}"


def libs() -> str:
    lib = library_path()
    return f"-L{lib.parent} -l:{lib.name} -Wl,-rpath,{lib.parent}"


def runtime_command(src_dir: Path, out: Path, cc: str | None = None, optflags: str | None = None) -> list[str]:
    """The compiler line that builds src_dir/*.c into the runtime library out (CC, CFLAGS from
    the environment unless given as cc and optflags; CFLAGS defaults to -O2 -g, the Makefile's)."""
    cc = cc or os.environ.get("CC") or "cc"
    optflags = optflags if optflags is not None else os.environ.get("CFLAGS", "-O2 -g")
    sources = sorted(str(p) for p in Path(src_dir).glob("*.c"))
    if not sources:
        raise FileNotFoundError(f"no C sources in {src_dir}")
    lib = library_path()
    return [*shlex.split(cc), *WARN, *shlex.split(optflags), *RUNTIME_FLAGS, "-isystem", str(include_dir()), *sources,
            "-o", str(out), f"-L{lib.parent}", f"-l:{lib.name}", f"-Wl,-rpath,{RUNTIME_RPATH}", "-lm"]


def build_runtime(src_dir: Path, out: Path, cc: str | None = None, optflags: str | None = None) -> Path:
    """Compile the C runtime into out (printing the command, as make does); raises on failure."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")  # never a half-written library where Python loads it
    cmd = runtime_command(src_dir, tmp, cc, optflags)
    print(shlex.join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    os.replace(tmp, out)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ontogeny.core.mujoco_build", description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--cflags", action="store_true", help="print the -isystem flag for MuJoCo's headers")
    group.add_argument("--libs", action="store_true", help="print the linker flags for libmujoco")
    group.add_argument("--library", action="store_true", help="print the path of libmujoco.so.<version>")
    group.add_argument("--runtime", nargs=2, metavar=("SRC_DIR", "OUT"),
                       help="build SRC_DIR/*.c into the runtime library OUT (CC and CFLAGS from the environment)")
    args = parser.parse_args(argv)
    try:
        if args.runtime:
            build_runtime(Path(args.runtime[0]), Path(args.runtime[1]))
        else:
            print(cflags() if args.cflags else libs() if args.libs else library_path())
    except (ImportError, FileNotFoundError) as exc:
        print(f"mujoco_build: {exc} (run `make setup`)", file=sys.stderr)
        return 1
    except subprocess.CalledProcessError as exc:
        print(f"mujoco_build: the compiler failed (exit {exc.returncode})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.core.mujoco_build", main))
