"""The installed package: `pip wheel` of a copy of the repository, installed into a fresh venv
outside it, run from a folder outside it (issue 11).

The wheel is built without build isolation (setuptools and mujoco come from the dev venv,
pinned in the dev extra, so no download); `make setup` exercises the isolated build. The
temporary venv gets the dev venv's dependencies through a .pth line (a .pth inside a folder
that a .pth adds is not processed, so the dev venv's editable install does not leak in) and a
`mujoco` link beside the installed package, the layout a real install has, so that the
runtime library's rpath ($ORIGIN/../mujoco) is what resolves libmujoco.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

from ontogeny import cli
from ontogeny.harness import driver as harness
from ontogeny.core import runtime

REPO = Path(__file__).resolve().parents[1]


def _run(cmd, cwd, env=None, timeout=300) -> subprocess.CompletedProcess:
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} exited {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


def _outside_repo(path: Path) -> bool:
    return not path.resolve().is_relative_to(REPO)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel of a copy of the repository's files (tracked, and new ones not ignored)."""
    root = tmp_path_factory.mktemp("wheel")
    assert _outside_repo(root), f"{root} is inside the repository"
    src = root / "src"
    listed = _run(["git", "-C", REPO, "ls-files", "-z", "--cached", "--others", "--exclude-standard"], REPO).stdout
    for name in filter(None, listed.split("\0")):
        if (REPO / name).is_file():  # a tracked file deleted in the work tree is not copied
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            (src / name).write_bytes((REPO / name).read_bytes())
    assert not (src / "hierarchies" / "libontogeny.so").exists()  # built by the wheel, not copied
    _run([sys.executable, "-m", "pip", "wheel", src, "--no-deps", "--no-build-isolation", "--quiet",
          "--disable-pip-version-check", "-w", root / "dist"], root)
    wheels = list((root / "dist").glob("ontogeny-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> dict:
    """A fresh venv with the wheel installed; the environment to run it in, from outside the repo."""
    root = tmp_path_factory.mktemp("venv")
    env_dir = root / "venv"
    venv.create(env_dir, with_pip=False)
    py = env_dir / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", py, "install", "--no-deps", "--no-index", "--quiet",
          "--disable-pip-version-check", wheel], root)
    site = Path(_run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], root).stdout.strip())
    dev_site = Path(sysconfig.get_path("purelib"))
    import mujoco

    (site / "mujoco").symlink_to(Path(mujoco.__file__).resolve().parent, target_is_directory=True)
    (site / "dev-venv.pth").write_text(f"{dev_site}\n")
    work = root / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "ONTOGENY_BUILD_DIR", "VIRTUAL_ENV")}
    env["XDG_CACHE_HOME"] = str(root / "cache")
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return {"py": py, "bin": env_dir / "bin", "site": site, "work": work, "env": env, "cache": root / "cache"}


def test_wheel_has_one_top_level_name_and_ships_the_sources(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        info = next(n for n in names if n.endswith(".dist-info/RECORD")).rsplit("/", 1)[0]
        assert z.read(f"{info}/top_level.txt").decode().split() == ["ontogeny"]
        record = [line.split(",")[0] for line in z.read(f"{info}/RECORD").decode().splitlines() if line]
    assert {n.split("/")[0] for n in record} == {"ontogeny", info}
    for needed in ("ontogeny/libontogeny.so", "ontogeny/cli.py", "ontogeny/generator/codegen.py",
                   "ontogeny/models/humanoid27.xml", "ontogeny/specs/standing.toml",
                   "ontogeny/trained/standing/controller.json", "ontogeny/runtime_c/ont_net.h",
                   "ontogeny/trained/recovery-cma-reflex/reflex-train/forward-band1.json",
                   "ontogeny/runtime_c/ont_offset.c",
                   "ontogeny/runtime_c/ont_episode.c", "ontogeny/sim_harness/harness.c",
                   "ontogeny/sim_harness/harness_malloc.c"):
        assert needed in names, f"{needed} is not in {wheel.name}"
    # every C, C++ and header file of sim_harness/ (the harness builds from them at run time), and
    # among them every source the build names: the headless, Bullet, viewer and malloc builds
    harness_files = sorted(p.name for p in harness.HARNESS_DIR.iterdir() if p.suffix in (".c", ".h", ".cpp"))
    assert {*harness.SOURCES, *harness.BULLET_SOURCES, "harness_bullet.h", "viewer.c", "harness_malloc.c"} <= set(harness_files)
    missing = [n for n in harness_files if f"ontogeny/sim_harness/{n}" not in names]
    assert not missing, f"{missing} of sim_harness/ are not in {wheel.name}"
    assert not [n for n in names if n.startswith("tests/") or "/tests/" in n]


def test_installed_package_is_the_wheel_not_the_checkout(installed):
    code = ("import ontogeny, ontogeny.core.paths as p, ontogeny.core.runtime as r, json; print(json.dumps(["
            "ontogeny.__file__, p.IN_CHECKOUT, str(p.RUNTIME_C_DIR), str(p.HARNESS_C_DIR), str(p.build_dir()),"
            " str(r.library_path())]))")
    file, in_checkout, rt_dir, h_dir, build, lib = json.loads(_run([installed["py"], "-c", code], installed["work"],
                                                                   installed["env"]).stdout)
    site = installed["site"]
    assert Path(file).is_relative_to(site) and not in_checkout
    assert Path(rt_dir) == site / "ontogeny" / "runtime_c" and (Path(rt_dir) / "ont_net.h").is_file()
    assert Path(h_dir) == site / "ontogeny" / "sim_harness" and (Path(h_dir) / "harness.c").is_file()
    assert Path(build) == installed["cache"] / "ontogeny"
    assert Path(lib) == site / "ontogeny" / "libontogeny.so"
    # The library finds libmujoco through its own rpath ($ORIGIN/../mujoco), mujoco not imported;
    # it names no folder of the temporary build environment.
    data = Path(lib).read_bytes()
    assert b"$ORIGIN/../mujoco" in data and b"pip-build-env" not in data
    _run([installed["py"], "-c", f"import ctypes, sys; ctypes.CDLL({lib!r}); assert 'mujoco' not in sys.modules"],
         installed["work"], installed["env"])


def test_installed_cli_trains_generates_and_runs_the_harness(installed):
    work, env, ont = installed["work"], installed["env"], installed["bin"] / "ontogeny"
    info = _run([ont, "model-info"], work, env).stdout
    assert "humanoid27.xml" in info and str(installed["site"]) in info
    _run([ont, "train", "standing", "--out", "run", "--population", "8", "--max-generations", "1", "--quiet"], work, env)
    assert json.loads((work / "run" / "controller.json").read_text())["modules"]
    _run([ont, "codegen", "run/controller.json", "--out", "gen"], work, env)
    assert (work / "gen" / "ontogeny.h").is_file() and (work / "gen" / "ontogeny.c").is_file()
    out = _run([ont, "harness", "run", "--duration", "1"], work, env)
    assert out.stdout.strip(), out.stderr
    builds = list((installed["cache"] / "ontogeny" / "harness").glob("*/harness"))
    assert builds, "the harness was not built in the per-user cache"
    assert not (installed["site"] / "build").exists()


def test_missing_runtime_library_is_one_line_saying_what_to_run(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(runtime, "_lib", None)
    monkeypatch.setattr(runtime, "library_path", lambda: tmp_path / "libontogeny.so")
    code = cli.main(["train", "standing", "--out", str(tmp_path / "run"), "--population", "8",
                     "--max-generations", "1", "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "the C runtime is not built" in err and "make lib" in err and str(tmp_path) in err
