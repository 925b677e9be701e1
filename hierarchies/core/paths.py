"""Where Ontogeny's files live, in a checkout and in an installed wheel.

    checkout (make setup)              installed (pip install .)
    hierarchies/                       site-packages/ontogeny/         PACKAGE_DIR
    hierarchies/libontogeny.so         ontogeny/libontogeny.so         RUNTIME_LIBRARY
    runtime_c/                         ontogeny/runtime_c/             RUNTIME_C_DIR
    sim_harness/                       ontogeny/sim_harness/           HARNESS_C_DIR
    build/                             ~/.cache/ontogeny               build_dir()

The wheel ships the C sources (the harness and the controller benchmark compile them at run
time) as package data under ontogeny/; a checkout keeps them beside the package.
"""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # ontogeny/, above core/
REPO_DIR = PACKAGE_DIR.parent
# A checkout: the package is the hierarchies/ folder of the repository, not an installed copy.
IN_CHECKOUT = PACKAGE_DIR.name == "hierarchies" and (REPO_DIR / "pyproject.toml").is_file()
_SOURCES = REPO_DIR if IN_CHECKOUT else PACKAGE_DIR
RUNTIME_C_DIR = _SOURCES / "runtime_c"
HARNESS_C_DIR = _SOURCES / "sim_harness"
RUNTIME_LIBRARY = PACKAGE_DIR / "libontogeny.so"  # built by make setup, make lib or pip install
MODELS_DIR = PACKAGE_DIR / "models"
SPECS_DIR = PACKAGE_DIR / "specs"
TRAINED_DIR = PACKAGE_DIR / "trained"
DEFAULT_MODEL = MODELS_DIR / "humanoid27.xml"


def build_dir() -> Path:
    """The folder C is built into at run time (the harness): ONTOGENY_BUILD_DIR, else build/
    in a checkout, else the per-user cache ($XDG_CACHE_HOME/ontogeny, ~/.cache/ontogeny), never
    inside site-packages."""
    if os.environ.get("ONTOGENY_BUILD_DIR"):
        return Path(os.environ["ONTOGENY_BUILD_DIR"])
    if IN_CHECKOUT:
        return REPO_DIR / "build"
    cache = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(cache) / "ontogeny"
