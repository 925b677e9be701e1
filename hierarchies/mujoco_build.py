"""Compiler and linker flags for building C against the MuJoCo that the mujoco wheel ships.

The wheel carries its headers in site-packages/mujoco/include and the library as
libmujoco.so.<version> beside them, with no unversioned symlink, so C code links with
-l:libmujoco.so.<version> and an rpath. Nothing here is hard-coded: it is read from the
installed package.

    python -m ontogeny.mujoco_build --cflags
    python -m ontogeny.mujoco_build --libs
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ontogeny.mujoco_build", description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--cflags", action="store_true", help="print the -isystem flag for MuJoCo's headers")
    group.add_argument("--libs", action="store_true", help="print the linker flags for libmujoco")
    group.add_argument("--library", action="store_true", help="print the path of libmujoco.so.<version>")
    args = parser.parse_args(argv)
    try:
        print(cflags() if args.cflags else libs() if args.libs else library_path())
    except (ImportError, FileNotFoundError) as exc:
        print(f"mujoco_build: {exc} (run `make setup`)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
