"""Training a step reflex (ontogeny.recovery.reflex_search, ontogeny.recovery.reflex_train; issue 15): the rig's
snapshot continues to the bit, the trainer's verdicts are the generated C's in the harness, and
a run is reproducible, resumable and refuses bad settings with the file and the key."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from ontogeny import cli
from ontogeny.core import controller
from ontogeny.harness import driver as harness
from ontogeny.recovery import reflex_search as rs
from ontogeny.recovery import reflex_train as rt
from ontogeny.core.paths import REPO_DIR, TRAINED_DIR

BASE = TRAINED_DIR / "recovery-cma"
SCHEDULE = REPO_DIR / "docs" / "push-feasibility" / "schedules" / "robust-forward.json"
# a small real budget: two bands forward, a few generations each (about 20 s)
SMALL = ["--directions", "forward", "--top", "440", "--evaluations", "300", "--max-bands", "2", "--quiet"]


@pytest.fixture(scope="module")
def rig():
    return rs.PushRig(BASE)


def test_run_from_the_snapshot_is_the_run_from_rest_to_the_bit(rig):
    knots = rs.load_schedule(SCHEDULE)
    for force, k in ((250, None), (400, None), (400, knots), (470, knots)):
        r0, t0, s0, tr0 = rig.run("forward", force, k, trace=True, from_rest=True, stop_on_fall=False)
        r1, t1, s1, tr1 = rig.run("forward", force, k, trace=True, from_rest=False, stop_on_fall=False)
        assert (r0, t0) == (r1, t1)
        assert np.array_equal(s0, s1)
        assert np.array_equal(tr0[rig.onset:], tr1[rig.onset:])  # rows before the snapshot are left 0
        assert not tr1[:rig.onset].any()
        r2, t2, s2, _ = rig.run("forward", force, k)  # the search's run: from the snapshot, stops at the fall
        assert (r2, t2) == (r0, t0)
        if not r0:
            assert np.array_equal(s2, s0) and np.array_equal(s0, tr0[-1, [1, 2, 6]])
    assert rig.run("forward", 400)[0] and not rig.run("forward", 400, knots)[0]  # the schedule is what stands it


def test_combine_is_the_mean_plus_a_fifth_of_the_worst():
    assert rs.combine([-16.0, -2.0], 0.2) == pytest.approx(-9.0 - 0.4)
    # one more force stood beats a later fall of the hardest one
    assert rs.combine([-16.0, -16.0, -1.0], 0.2) < rs.combine([-16.0, -3.0, -3.0], 0.2)


def test_band_forces_and_covered_run():
    assert rt.band_forces(310, 440, 5, 120) == [310.0, 340.0, 370.0, 400.0, 430.0]
    assert rt.band_forces(400, 440, 5, 120) == [400.0, 410.0, 420.0, 430.0, 440.0]
    assert rt.band_forces(440, 440, 5, 120) == [440.0]
    forces = rt.grid(300, 360)
    assert forces == [300.0, 310.0, 320.0, 330.0, 340.0, 350.0, 360.0]
    stood = [False, True, True, False, True, True, True]
    assert rt.covered_to(forces, stood, 310.0) == 320.0
    assert rt.covered_to(forces, stood, 350.0) == 360.0


@pytest.mark.parametrize("run, push", [("recovery-cma", "backward:300"), ("muscle-standing-evolved", "forward:60"),
                                       ("muscle-standing-evolved", "forward:0")])
def test_rig_verdict_is_the_harness_verdict(run, push):
    """The rig is the harness's loop, the evolved motor layer included (muscle-standing-evolved)."""
    direction, force = push.split(":")
    rig = rs.PushRig(TRAINED_DIR / run)
    r, t_fall, _, _ = rig.run(direction, float(force))
    ux, uy = rs.PUSH_VECTORS[direction]
    beh = harness.run_json(harness.build(TRAINED_DIR / run),
                           ["--duration", "8", "--push", f"thorax:{force}:{ux:g},{uy:g},0:2:0.1"])["behaviour"]
    assert bool(r) == beh["fell"] and (not r or abs(t_fall - beh["fall_time_s"]) < 1e-9)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("reflex-train") / "forward"
    assert cli.main(["reflex-train", str(BASE), str(out), *SMALL, "--threads", "2"]) == 0
    return out


def test_trained_reflex_stands_in_the_harness_what_the_trainer_says(trained):
    """Real physics through the generated C: the trainer's coverage, force by force, is the
    harness's verdict on the controller it wrote (the first band's and the controller's own)."""
    report = json.loads((trained / "reflex-train.json").read_text())
    fwd = report["directions"]["forward"]
    cov = fwd["coverage"]
    assert cov["forces_N"] == [0.0, 500.0, 10.0]
    ctl = controller.load(trained / "controller.json")
    assert ctl.reflex and all(s["direction"] == "forward" for s in ctl.reflex["schedules"])
    assert len(ctl.reflex["schedules"]) == sum(b["covers_N"] is not None for b in fwd["bands"]) >= 1
    built = harness.build(trained / "controller.json")
    f0 = fwd["first_fall_alone_N"]
    check = sorted({f0 - 10, f0, *(b["covers_N"][0] for b in fwd["bands"] if b["covers_N"]),
                    *(b["covers_N"][1] for b in fwd["bands"] if b["covers_N"]), 450.0})
    for f in check:
        beh = harness.run_json(built, ["--duration", "8", "--push", f"thorax:{f:g}:1,0,0:2:0.1"])["behaviour"]
        assert (not beh["fell"]) == (cov["stood"][int(f // 10)] == "#"), f"{f} N: harness fell={beh['fell']}"
    first = next(b for b in fwd["bands"] if b["covers_N"])["covers_N"][0]
    beh = harness.run_json(built, ["--duration", "8", "--push", f"thorax:{first:g}:1,0,0:2:0.1"])["behaviour"]
    assert beh["reflex_fired"] == 1 and not beh["fell"]  # the band's own push fires it once, and it stands
    assert not harness.run_json(built, ["--duration", "20"])["behaviour"]["fell"]
    assert report["searches"]["evaluations"] == sum(b["evaluations"] for b in fwd["bands"])


def test_the_shipped_reflex_is_its_recorded_bands_to_the_bit(tmp_path):
    """The shipped folder keeps reflex-train's work folder: run on it again (every band done),
    the command rebuilds the shipped controller.json and coverage to the bit."""
    shipped = TRAINED_DIR / "recovery-cma-reflex"
    shutil.copytree(shipped / "reflex-train", tmp_path / "reflex-train")
    assert cli.main(["reflex-train", str(BASE), str(tmp_path), "--seed", "1", "--threads", "2", "--quiet"]) == 0
    assert (tmp_path / "controller.json").read_bytes() == (shipped / "controller.json").read_bytes()
    report, ours = (json.loads((d / "reflex-train.json").read_text()) for d in (shipped, tmp_path))
    for d, r in report["directions"].items():
        assert ours["directions"][d]["coverage"] == r["coverage"]
        assert r["coverage"]["all_stood_below_N"] > 600  # every 10 N to the 60 N·s, in every direction
    assert report["searches"] == ours["searches"]


def test_same_seed_same_controller_whatever_the_threads(trained, tmp_path):
    assert cli.main(["reflex-train", str(BASE), str(tmp_path), *SMALL, "--threads", "1"]) == 0
    assert (tmp_path / "controller.json").read_bytes() == (trained / "controller.json").read_bytes()


def test_a_killed_run_resumes_to_the_same_controller(trained, tmp_path, monkeypatch):
    """Killed in the second generation of the first band (after its checkpoint), run again."""
    real = rt.Log.__call__
    calls = []

    def dies(self, message, progress=False):
        calls.append(message)
        if progress and "gen 2," in message:
            raise KeyboardInterrupt
        return real(self, message, progress)

    monkeypatch.setattr(rt.Log, "__call__", dies)
    assert cli.main(["reflex-train", str(BASE), str(tmp_path), *SMALL]) == 130
    assert (tmp_path / "reflex-train" / "forward-band1.search.json").is_file()
    assert not (tmp_path / "controller.json").exists()
    monkeypatch.setattr(rt.Log, "__call__", real)
    assert cli.main(["reflex-train", str(BASE), str(tmp_path), *SMALL]) == 0
    assert (tmp_path / "controller.json").read_bytes() == (trained / "controller.json").read_bytes()
    assert not list((tmp_path / "reflex-train").glob("*.search.json"))


def test_resuming_with_other_settings_is_refused_with_file_and_key(trained, capsys):
    assert cli.main(["reflex-train", str(BASE), str(trained), *SMALL, "--seed", "2"]) == 2
    err = capsys.readouterr().err
    assert "settings.json" in err and "seed" in err


@pytest.mark.parametrize("args, words", [
    (["--directions", "up"], ["--directions", "'up'"]),
    (["--evaluations", "0"], ["--evaluations", "positive integer"]),
    (["--top", "nan"], ["--top", "positive finite"]),
    (["--max-bands", "9"], ["--max-bands", "at most 8"]),
    (["--directions", ""], ["--directions", "distinct directions"]),
    (["--directions", "left,left"], ["--directions", "distinct directions"]),
    (["--directions", "left,"], ["--directions", "distinct directions"]),
])
def test_bad_arguments_are_refused(tmp_path, capsys, args, words):
    try:
        status = cli.main(["reflex-train", str(BASE), str(tmp_path / "out"), *args])
    except SystemExit as exc:  # argparse's refusals exit
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words), err
    assert not (tmp_path / "out" / "controller.json").exists()


def test_stop_when_stood_and_the_evaluation_budget(rig):
    """The search stops at its budget, counted in episodes, and reports what it found."""
    res = rs.search(rig, "forward", [250.0], evaluations=60, seed=1)
    assert res["stood"] and res["generations"] == 0  # 250 N is stood without a schedule: nothing to search
    res = rs.search(rig, "forward", [400.0, 430.0], evaluations=100, seed=1)
    assert res["evaluations"] >= 100 and res["generations"] == math.ceil((100 - 2) / (2 * 17))


def test_corrupt_work_files_are_refused_with_the_file(tmp_path, capsys):
    (tmp_path / "reflex-train").mkdir()
    (tmp_path / "reflex-train" / "settings.json").write_text("{not json")
    assert cli.main(["reflex-train", str(BASE), str(tmp_path), *SMALL]) == 2
    assert "settings.json: not valid JSON" in capsys.readouterr().err


@pytest.mark.parametrize("content,words", [
    (b"\x80\x04cos\nsystem\n(S'touch /tmp/pwned'\ntR.", "not valid JSON"),  # a pickle that runs a command
    (json.dumps({"format": "ontogeny-reflex-search-1"}).encode(), "expected the keys"),
    (json.dumps({"format": "x"}).encode(), "format"),
])
def test_a_crafted_or_damaged_search_checkpoint_is_refused_not_run(trained, tmp_path, capsys, content, words):
    """The search's work file is JSON read through the same checks as the others: a pickle (which
    would run code on plain pickle.loads) or a damaged state is refused with the file's name."""
    work = tmp_path / "reflex-train"
    work.mkdir()
    shutil.copy(trained / "reflex-train" / "settings.json", work / "settings.json")
    (work / "forward-band1.search.json").write_bytes(content)
    assert cli.main(["reflex-train", str(BASE), str(tmp_path), *SMALL]) == 2
    err = capsys.readouterr().err
    assert "forward-band1.search.json" in err and words in err and len(err.strip().splitlines()) == 1, err


def test_out_as_base_is_refused(tmp_path, capsys):
    base = tmp_path / "base"
    shutil.copytree(BASE, base)
    before = sorted(p.name for p in base.iterdir())
    assert cli.main(["reflex-train", str(base), str(base), *SMALL]) == 2
    assert "BASE's own folder" in capsys.readouterr().err
    assert sorted(p.name for p in base.iterdir()) == before


def test_out_inside_base_is_refused_and_nothing_is_written(tmp_path, capsys):
    base = tmp_path / "base"
    shutil.copytree(BASE, base)
    before = sorted(p.name for p in base.iterdir())
    assert cli.main(["reflex-train", str(base), str(base / "with-reflex"), *SMALL]) == 2
    assert "is inside BASE's folder" in capsys.readouterr().err
    assert sorted(p.name for p in base.iterdir()) == before


@pytest.mark.parametrize("before", ["nothing", "an empty OUT", "an empty OUT/reflex-train"])
def test_a_refusal_after_the_scan_leaves_nothing_it_made(tmp_path, capsys, before):
    """--top 20: the controller stands every push to 20 N alone, which the scan finds (runs made,
    a work folder written); the refusal then removes what this run made, and only that."""
    out = tmp_path / "out"
    if before != "nothing":
        (out / "reflex-train" if "reflex-train" in before else out).mkdir(parents=True)
    assert cli.main(["reflex-train", str(BASE), str(out), "--directions", "forward", "--top", "20", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "stands every push up to --top (20 N) alone" in err and "nothing written" in err, err
    left = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))
    assert left == {"nothing": [], "an empty OUT": ["out"], "an empty OUT/reflex-train": ["out", "out/reflex-train"]}[before]


def test_an_out_with_a_controller_reflex_train_did_not_make_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    shutil.copy(BASE / "controller.json", out / "controller.json")
    assert cli.main(["reflex-train", str(BASE), str(out), *SMALL]) == 2
    assert "holds a controller.json that reflex-train did not make" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["controller.json"]
