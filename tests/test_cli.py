"""The CLI's error contract: refusals are one line with exit 2, bugs one line with exit 1 and a
saved traceback, --debug shows the traceback instead."""

from __future__ import annotations

import sys

import pytest

from ontogeny import cli


def _raising(exc):
    def func(args):
        raise exc
    return func


@pytest.fixture
def patched_model_info(monkeypatch):
    """Make `ontogeny model-info` raise what the test asks for."""
    def patch(exc):
        original = cli.build_parser

        def build():
            parser = original()
            parser._subparsers._group_actions[0].choices["model-info"].set_defaults(func=_raising(exc))
            return parser
        monkeypatch.setattr(cli, "build_parser", build)
    return patch


def test_a_bug_is_one_line_and_its_traceback_is_saved(patched_model_info, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    patched_model_info(KeyError("deep inside"))
    assert cli.main(["model-info"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert "internal error" in err and "KeyError" in err and "--debug" in err
    saved = list((tmp_path / "ontogeny" / "crashes").glob("model-info-*.txt"))
    assert len(saved) == 1 and str(saved[0]) in err
    text = saved[0].read_text()
    assert "Traceback" in text and "deep inside" in text and "_raising" not in err


def test_debug_shows_the_traceback(patched_model_info):
    patched_model_info(KeyError("deep inside"))
    with pytest.raises(KeyError):
        cli.main(["model-info", "--debug"])
    with pytest.raises(KeyError):
        cli.main(["--debug", "model-info"])


@pytest.mark.parametrize("exc, status", [
    (ValueError("spec.toml: key 'a.b' should be a finite number, got nan"), 2),
    (PermissionError(13, "Permission denied", "/root/out"), 2),
    (KeyboardInterrupt(), 130),
])
def test_refusals_and_interrupts(patched_model_info, capsys, exc, status):
    patched_model_info(exc)
    assert cli.main(["model-info"]) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ontogeny model-info: ")
    if isinstance(exc, OSError):
        assert "/root/out: permission denied" in err
    elif isinstance(exc, ValueError):
        assert "key 'a.b'" in err


def test_a_real_refusal_from_the_command_line(capsys, tmp_path):
    assert cli.main(["codegen", str(tmp_path / "missing.json"), "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert "missing.json: controller file not found" in err and not (tmp_path / "c").exists()


def test_argument_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["codegen", "x.json", "--out", "o", "--prefix"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--prefix" in err and "ontogeny codegen --help" in err


def test_a_file_in_the_way_says_what_was_expected(capsys, tmp_path):
    (tmp_path / "afile").write_text("")
    status = cli.main(["report", "hierarchies/trained/standing", "--out", str(tmp_path / "afile"),
                       "--no-frames", "--no-rates"])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1
    assert "afile: is a file (expected a folder" in err


def test_a_device_is_not_a_controller_file(capsys, tmp_path):
    assert cli.main(["codegen", "/dev/zero", "--out", str(tmp_path / "c")]) == 2
    assert "/dev/zero: should be a controller.json file" in capsys.readouterr().err


def test_a_deeply_nested_spec_is_refused(capsys, tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert cli.main(["train", str(deep), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "deep.toml: not valid TOML: nested too deeply" in err and not (tmp_path / "r").exists()


@pytest.mark.parametrize("module,args,words", [
    ("ontogeny.recovery.reflex_build", [], "the following arguments are required"),
    ("ontogeny.recovery.reflex_build", ["/nonexistent", "/tmp/x", "--schedule", "forward=/nope.json"], "/nonexistent"),
    ("ontogeny.muscles.motor_train", ["compare", "/etc"], "/etc"),
    ("ontogeny.muscles.motor_train", ["compare", "/etc/hostname"], "/etc/hostname"),
    ("ontogeny.recovery.stepping", ["/nonexistent", "/tmp/x"], "/nonexistent"),
    ("ontogeny.muscles", ["--bogus"], "--bogus"),
])
def test_the_side_tools_refuse_in_one_line_too(module, args, words):
    """`python -m ontogeny.*` goes through the same front door as `ontogeny` (core/front_door.py):
    a refusal is one line naming what was wrong, exit 2, never a traceback."""
    import subprocess

    r = subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and words in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_a_side_tool_bug_is_one_line_with_the_traceback_saved(tmp_path, monkeypatch, capsys):
    from ontogeny.core import front_door

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))

    def broken():
        raise KeyError("oops")

    assert front_door.guarded("python -m ontogeny.x", broken) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error" in err and "KeyError" in err
    saved = list((tmp_path / "ontogeny" / "crashes").glob("*.txt"))
    assert len(saved) == 1 and "Traceback" in saved[0].read_text()
