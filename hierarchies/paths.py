"""Where Ontogeny's files live: the repository, the shipped model, the C build folder."""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_DIR = PACKAGE_DIR.parent
MODELS_DIR = PACKAGE_DIR / "models"
SPECS_DIR = PACKAGE_DIR / "specs"
DEFAULT_MODEL = MODELS_DIR / "humanoid27.xml"


def build_dir() -> Path:
    """The folder `make` builds C into (override with ONTOGENY_BUILD_DIR)."""
    return Path(os.environ.get("ONTOGENY_BUILD_DIR", REPO_DIR / "build"))
