"""The README stays a short manual (issue 28): under 250 lines, and every file it links exists
(mkdocs build --strict checks the site's own links in make test)."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def test_the_readme_is_short():
    lines = (REPO / "README.md").read_text().splitlines()
    assert len(lines) < 250, f"README.md has {len(lines)} lines: move the detail into docs/"


def test_every_file_the_readme_links_exists():
    text = (REPO / "README.md").read_text()
    targets = {t.split("#")[0] for t in re.findall(r"\]\(([^)\s]+)\)", text) if "://" not in t}
    assert targets, "the README links into the docs"
    missing = sorted(t for t in targets if t and not (REPO / t).exists())
    assert not missing, f"README.md links to missing files: {missing}"
