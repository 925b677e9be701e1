"""Builds the C runtime (runtime_c/*.c) into ontogeny/libontogeny.so at install time.

Everything else is in pyproject.toml. The library is a plain shared library that
ontogeny.runtime loads with ctypes, not a Python extension module: it is declared as an
Extension so that pip and setuptools build it (in place for `pip install -e .`, into the
wheel for `pip install .`) and tag the wheel for the platform, but it is compiled by
hierarchies/core/mujoco_build.py's build_runtime, the recipe `make lib` also runs: the same
flags (-ffp-contract=off among them), linked against the libmujoco.so.<version> of the
mujoco wheel in the build environment (build-system requires the version the package pins).
"""

import importlib.util
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = Path(__file__).resolve().parent
RUNTIME = "ontogeny.libontogeny"


def _mujoco_build():
    """hierarchies/core/mujoco_build.py, loaded by path: the package itself is not importable yet."""
    spec = importlib.util.spec_from_file_location("_ontogeny_mujoco_build", HERE / "hierarchies" / "core" / "mujoco_build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class BuildRuntime(build_ext):
    """build_ext for the runtime library: its own compiler line and a plain file name."""

    def get_ext_filename(self, fullname):
        if fullname.split(".")[-1] == RUNTIME.split(".")[-1]:
            return str(Path(*fullname.split(".")[:-1], "libontogeny.so"))
        return super().get_ext_filename(fullname)

    def build_extension(self, ext):
        if ext.name != RUNTIME:
            return super().build_extension(ext)
        _mujoco_build().build_runtime(HERE / "runtime_c", Path(self.get_ext_fullpath(ext.name)))


setup(
    ext_modules=[Extension(RUNTIME, sources=sorted(str(p.relative_to(HERE)) for p in (HERE / "runtime_c").glob("*.c")))],
    cmdclass={"build_ext": BuildRuntime},
)
