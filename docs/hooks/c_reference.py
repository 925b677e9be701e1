"""MkDocs hook: the generated C reference page, made at build time from a real generated header.

At every build it runs the project's own generator on three shipped controllers

    ontogeny codegen hierarchies/trained/reaching/controller.json --out TMP/reaching
    ontogeny codegen hierarchies/trained/recovery-cma-reflex/controller.json --out TMP/reflex
    ontogeny codegen hierarchies/trained/walking/controller.json --out TMP/walking

and replaces the markers in docs/generated-c.md with what it wrote: the header's opening comment
(its usage and promises), its contract section, the step reflex's and the stepper's sections, the MuJoCo adapter's
opening comment, the list of files and the whole header. So the page is the generator's output
of today, not a copy. A marker missing from the page, a failing codegen or a header without the
sections fails the build.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from mkdocs.exceptions import PluginError

PAGE = "generated-c.md"
CONTROLLERS = {"reaching": "hierarchies/trained/reaching/controller.json",
               "reflex": "hierarchies/trained/recovery-cma-reflex/controller.json",
               "walking": "hierarchies/trained/walking/controller.json"}
_cache: dict = {}


def _ontogeny() -> str:
    exe = Path(sys.executable).parent / "ontogeny"  # the console script of the venv mkdocs runs in
    return str(exe) if exe.is_file() else "ontogeny"


def _generate(repo: Path) -> dict:
    if _cache:
        return _cache
    tmp = Path(tempfile.mkdtemp(prefix="ontogeny-docs-c-"))
    for name, rel in CONTROLLERS.items():
        p = subprocess.run([_ontogeny(), "codegen", str(repo / rel), "--out", str(tmp / name)],
                           capture_output=True, text=True)
        if p.returncode != 0:
            raise PluginError(f"docs/hooks/c_reference.py: ontogeny codegen {rel} failed: "
                              f"{(p.stderr or p.stdout).strip()[-500:]}")
    _cache["dir"] = tmp
    return _cache


def _first_comment(text: str) -> str:
    m = re.match(r"\s*(/\*.*?\*/)", text, re.S)
    if not m:
        raise PluginError("docs/hooks/c_reference.py: the generated header does not open with a comment")
    return m.group(1)


def _section(text: str, title: str) -> str:
    """From the '/* ==== TITLE' banner to the next '/* ====' or '/* ----' banner (or the header's end)."""
    start = text.find(f"/* ==== {title}")
    if start < 0:
        raise PluginError(f"docs/hooks/c_reference.py: no section '/* ==== {title}' in the generated header")
    ends = [i for i in (text.find("/* ====", start + 8), text.find("/* ----", start + 8),
                        text.find("#ifdef __cplusplus", start + 8)) if i > 0]
    return text[start:min(ends) if ends else len(text)].rstrip()


def _code(text: str, lang: str = "c") -> str:
    return f"```{lang}\n{text}\n```"


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri != PAGE:
        return markdown
    repo = Path(config["config_file_path"]).resolve().parent
    d = _generate(repo)["dir"]
    header = (d / "reaching" / "ontogeny.h").read_text()
    adapter = (d / "reaching" / "ontogeny_mujoco.h").read_text()
    reflex_header = (d / "reflex" / "ontogeny.h").read_text()
    walking_header = (d / "walking" / "ontogeny.h").read_text()
    listing = "\n".join(f"| `{f.name}` | {f.stat().st_size:,} bytes |"
                        for f in sorted((d / "reaching").iterdir()) if f.is_file())
    fill = {
        "<!-- c:header-comment -->": _code(_first_comment(header)),
        "<!-- c:contract -->": _code(_section(header, "The contract")),
        "<!-- c:sensing -->": _code(_section(header, "Sensing")),
        "<!-- c:reach -->": _code(_section(header, "The reach state machine")),
        "<!-- c:falling -->": _code(_section(header, "Falling")),
        "<!-- c:reflex -->": _code(_section(reflex_header, "The step reflex")),
        "<!-- c:stepper -->": _code(_section(walking_header, "The stepper")),
        "<!-- c:adapter-comment -->": _code(_first_comment(adapter)),
        "<!-- c:files -->": "| file | size |\n| --- | ---: |\n" + listing,
        "<!-- c:header -->": _code(header.rstrip()),
    }
    for marker, text in fill.items():
        if marker not in markdown:
            raise PluginError(f"docs/{PAGE}: the marker {marker} is missing (docs/hooks/c_reference.py fills it)")
        markdown = markdown.replace(marker, text)
    return markdown


def on_post_build(config):
    if _cache:
        shutil.rmtree(_cache.pop("dir"), ignore_errors=True)
