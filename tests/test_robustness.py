"""`ontogeny robustness`: the largest survived push per direction, through the C harness.

A small real measurement of the shipped standing controller (2 directions, one duration, the
nominal model and one perturbed copy, a coarse bisection, short runs): its structure, that the
reported largest survived force survives and the smallest fallen force falls when run again
through the harness, that a second measurement gives the same table, the model variants, the
report's section, and the one-line refusals of bad arguments.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from ontogeny import cli
from ontogeny.harness import driver as harness
from ontogeny.experiments import report
from ontogeny.robustness import command as robustness, measure as robustness_measure, report as robustness_report
from ontogeny.core.paths import DEFAULT_MODEL, TRAINED_DIR
from ontogeny.robustness.settings import DIRECTIONS, RobustnessError, settings_from
from ontogeny.robustness.variants import variant_xml

STANDING = Path(os.environ.get("ONTOGENY_TEST_STANDING", harness.SHIPPED["standing"]))
SMALL = dict(directions="forward,left", durations="0.1", variants="nominal,mass-1.1", push_at="1",
             window="2", tolerance="40", max_force="640", threads="2")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    if not STANDING.is_file():
        pytest.fail(f"{STANDING}: the shipped standing controller is missing")
    s = settings_from(**SMALL)
    out = tmp_path_factory.mktemp("robustness")
    return s, out, robustness_measure.measure(STANDING, out, s, progress=False)


def test_structure(small):
    s, out, r = small
    assert r["format"] == robustness_report.FORMAT and r["settings"]["window"] == 2.0
    for name in ("robustness.json", "robustness.md", "robustness.png", "models/mass-1.1.xml", "models/nominal.xml"):
        assert (out / name).is_file(), name
    assert json.loads((out / "robustness.json").read_text())["variants"] == json.loads(json.dumps(r["variants"]))
    assert r["nominal_check"]["equal"], r["nominal_check"]
    assert [v["name"] for v in r["variants"]] == ["nominal", "mass-1.1"]
    for v in r["variants"]:
        assert not v["unpushed"]["fell"]
        assert [(c["direction"], c["duration_s"]) for c in v["cells"]] == [("forward", 0.1), ("left", 0.1)]
        for c in v["cells"]:
            assert c["steps"][0]["force_N"] == s.max_force and len(c["steps"]) <= s.max_steps()
            assert c["capped"] or c["min_fell_N"] - c["max_survived_N"] <= s.tolerance
            assert c["max_survived_Ns"] == pytest.approx(c["max_survived_N"] * 0.1)
            bis = [st for st in c["steps"] if st["probe"] == "bisection"]
            fell = [st["force_N"] for st in bis if st["fell"]]
            stood = [st["force_N"] for st in bis if not st["fell"]]
            assert min(fell) == c["min_fell_N"] and max(stood, default=0.0) == c["max_survived_N"]
            below = [st for st in c["steps"] if st["probe"] == "monotone"]
            assert all(st["force_N"] < c["max_survived_N"] for st in below)
            assert c["fell_below_N"] == [st["force_N"] for st in below if st["fell"]]
            assert c["after_push_s"] > 0
    bound = r["capture_point"]["bound_Ns"]
    assert set(bound) == set(DIRECTIONS) and 25 < bound["forward"] < 45 and bound["back"] < bound["forward"]
    assert r["capture_point"]["com_inside_support"] is True  # a standing stance: the COM over its soles
    table = robustness_report.tables(r)
    assert "| nominal | 0.1 s |" in table and "| capture point | bound |" in table


def test_bounds_hold_when_run_again(small):
    """The reported largest survived force survives and the smallest fallen one falls (the harness again)."""
    s, _, r = small
    b = harness.build(STANDING)
    for v in r["variants"]:
        model = None if v["model"] is None else Path(v["model"])
        for c in v["cells"]:
            angle = DIRECTIONS[c["direction"]]
            assert not robustness_measure.trial(b, s, model, c["max_survived_N"], angle, c["duration_s"])["fell"]
            again = robustness_measure.trial(b, s, model, c["min_fell_N"], angle, c["duration_s"])
            assert again["fell"] and again["after_push_s"] == c["after_push_s"]


def test_deterministic(small, tmp_path):
    s, _, r = small
    again = robustness_measure.measure(STANDING, tmp_path, settings_from(**{**SMALL, "threads": "1"}),
                                       progress=False)
    assert robustness_report.tables(again) == robustness_report.tables(r)
    assert [c["steps"] for v in again["variants"] for c in v["cells"]] == \
           [c["steps"] for v in r["variants"] for c in v["cells"]]


def test_variant_models():
    import mujoco

    m0 = mujoco.MjModel.from_xml_path(str(DEFAULT_MODEL))
    nominal = mujoco.MjModel.from_xml_string(variant_xml(DEFAULT_MODEL, "nominal", None))
    for a in ("body_mass", "body_inertia", "body_ipos", "geom_friction", "geom_size", "key_qpos", "jnt_range"):
        assert np.array_equal(getattr(m0, a), getattr(nominal, a)), a
    heavy = mujoco.MjModel.from_xml_string(variant_xml(DEFAULT_MODEL, "mass", 0.9))
    assert np.allclose(heavy.body_mass, m0.body_mass * 0.9) and np.allclose(heavy.body_inertia, m0.body_inertia * 0.9)
    slippery = mujoco.MjModel.from_xml_string(variant_xml(DEFAULT_MODEL, "friction", 0.4))
    assert np.all(slippery.geom_friction[:, 0] == 0.4) and np.array_equal(slippery.body_mass, m0.body_mass)


def test_report_section(small, tmp_path):
    _, out, _ = small
    run = tmp_path / "standing"
    shutil.copytree(TRAINED_DIR / "standing", run, ignore=shutil.ignore_patterns("robustness"))
    shutil.copytree(out, run / "robustness")
    path = report.write([run], tmp_path / "report", with_frames=False, with_rates=False)
    text = path.read_text()
    assert "## Robustness: pushes" in text and "| nominal | 0.1 s |" in text
    assert (tmp_path / "report" / "robustness-standing.png").is_file()


@pytest.mark.parametrize("args, option", [
    (["--threads", "0"], "--threads"),
    (["--threads", "two"], "--threads"),
    (["--directions", "up"], "--directions"),
    (["--directions", "left,left"], "--directions"),
    (["--durations", "-0.1"], "--durations"),
    (["--durations", "0.1,,0.2"], "--durations"),
    (["--variants", "mass-0"], "--variants"),
    (["--variants", "gravity-2"], "--variants"),
    (["--window", "0"], "--window"),
    (["--push-at", "nan"], "--push-at"),
    (["--tolerance", "5", "--max-force", "4"], "--max-force"),
    (["--durations", "3", "--window", "2"], "--durations"),
    (["--body", "tail"], "--body"),
    (["--json", "/nonexistent-folder/r.json"], "--json"),
    (["--json", "/dev/null"], "--json"),  # a device: the atomic write would replace it with a file
    (["--max-force", "1e9"], "--max-force"),
    (["--window", "1e6"], "--window"),
    (["--out", __file__], "--out"),
    (["--tolerance", "1e-300"], "--tolerance"),
    (["--tolerance", "5e-324"], "--tolerance"),
    (["--tolerance", "0.005"], "--tolerance"),
    (["--engine", "bullet", "--model", str(DEFAULT_MODEL.parent / "humanoid27_muscles_spatial.xml")], "--model"),
])
def test_refusals(args, option, capsys):
    assert cli.main(["robustness", str(STANDING), "--quiet", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("ontogeny robustness: ") and option in err, err


def test_default_out(tmp_path):
    assert robustness.default_out(TRAINED_DIR / "standing") == Path("runs/robustness/standing")  # not the package
    run = tmp_path / "mine"
    run.mkdir()
    (run / "controller.json").write_text("{}")
    assert robustness.default_out(run) == run / "robustness" == robustness.default_out(run / "controller.json")


def test_missing_run(tmp_path, capsys):
    assert cli.main(["robustness", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nothing" in err


def test_cli_several_runs(tmp_path, capsys):
    """Two controllers through the command: OUT/NAME/ each, the combined table and plot, --json."""
    reaching = Path(os.environ.get("ONTOGENY_TEST_REACHING", harness.SHIPPED["reaching"]))
    args = ["--directions", "back", "--durations", "0.2", "--variants", "nominal", "--push-at", "1", "--window", "1.5",
            "--tolerance", "80", "--max-force", "640", "--quiet"]
    assert cli.main(["robustness", str(STANDING), str(reaching), "--out", str(tmp_path / "out"),
                     "--json", str(tmp_path / "all.json"), *args]) == 0
    assert "robustness standing:" in capsys.readouterr().out
    doc = json.loads((tmp_path / "all.json").read_text())
    assert [r["name"] for r in doc["runs"]] == ["standing", "reaching"]
    for name in ("standing/robustness.json", "reaching/robustness.png", "robustness.png", "robustness.md"):
        assert (tmp_path / "out" / name).is_file(), name
    text = (tmp_path / "out" / "robustness.md").read_text()
    assert "| reaching | 0.2 s |" in text and "| standing | capture point |" in text


def test_without_switches_modules_off_in_every_run(tmp_path):
    """--without LIST reaches every harness run; a name the controller lacks is refused in one line."""
    s = settings_from(without="reaching")
    assert s.without == ("reaching",) and s.without_args() == ["--without", "reaching"]
    with pytest.raises(RobustnessError, match="--without"):
        settings_from(without="reaching,,posing")
    bad = settings_from(without="tail", directions="forward", durations="0.1", variants="nominal")
    with pytest.raises(RobustnessError, match=r"--without 'tail': expected modules of"):
        robustness_measure.measure(TRAINED_DIR / "standing", tmp_path / "out", bad, progress=False)


def test_capture_point_geometry_inside_and_outside_the_soles():
    """The bound's geometry on a 0.2 x 0.1 m rectangle: the distance to the edge from inside,
    and no finite distance claimed from outside (capture_bound then gives 0: a stance already
    falling takes no push without a step; a NaN there once broke the polar plot)."""
    from ontogeny.robustness.capture_point import _hull, _inside, _ray_to_edge

    hull = _hull([(0.1, 0.05), (-0.1, 0.05), (-0.1, -0.05), (0.1, -0.05), (0.0, 0.0)])
    assert len(hull) == 4
    assert _inside((0.0, 0.0), hull) and _inside((0.1, 0.0), hull)
    assert not _inside((0.15, 0.0), hull) and not _inside((0.0, -0.06), hull)
    assert _ray_to_edge((0.0, 0.0), (1.0, 0.0), hull) == pytest.approx(0.1)
    assert _ray_to_edge((0.05, 0.0), (-1.0, 0.0), hull) == pytest.approx(0.15)
    assert _ray_to_edge((0.0, 0.0), (0.0, 1.0), hull) == pytest.approx(0.05)


def test_a_failed_measurement_leaves_nothing(tmp_path, monkeypatch):
    """All or nothing (issue 27): the bisections write into a staging folder that a failure removes."""
    out = tmp_path / "out"

    def fails(*a, **k):
        raise RuntimeError("the harness died")

    monkeypatch.setattr(robustness_measure, "trial", fails)
    with pytest.raises(RuntimeError):
        robustness_measure.measure(STANDING, out, settings_from(**SMALL), progress=False)
    assert not out.exists() and list(tmp_path.iterdir()) == []
