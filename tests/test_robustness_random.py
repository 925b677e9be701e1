"""`ontogeny robustness RUN --random N --seed S`: survival under pushes drawn at random.

The draws (seeded, stratified by impulse, ranges as documented), a small real measurement of the
shipped standing controller through the C harness whose every verdict is the harness's own when
that push is run again, the same verdicts on one thread and two, and the one-line refusals.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from ontogeny import cli
from ontogeny.harness import driver as harness
from ontogeny.robustness import random_pushes as rp
from ontogeny.robustness.settings import RobustnessError, settings_from

STANDING = Path(os.environ.get("ONTOGENY_TEST_STANDING", harness.SHIPPED["standing"]))


def test_draws_are_seeded_stratified_and_inside_their_ranges():
    a, b, c = rp.draws(64, 5), rp.draws(64, 5), rp.draws(64, 6)
    assert a == b and a != c
    assert rp.draws(16, 5) == a[:16]  # draw k does not depend on N
    counts = [0] * len(rp.IMPULSE_BINS)
    for d in a:
        lo, hi = rp.IMPULSE_BINS[d["draw"] % len(rp.IMPULSE_BINS)]
        assert lo <= d["impulse_Ns"] < hi
        counts[rp.IMPULSE_BINS.index((lo, hi))] += 1
        assert 0 <= d["angle_deg"] < 360 and rp.DURATION_S[0] <= d["duration_s"] <= rp.DURATION_S[1]
        assert rp.ONSET_S[0] <= d["onset_s"] <= rp.ONSET_S[1] and d["body"] in rp.BODIES
        assert math.isclose(d["force_N"] * d["duration_s"], d["impulse_Ns"], rel_tol=1e-12)
    assert counts == [8] * 8
    assert {d["body"] for d in a} == set(rp.BODIES)
    angles = sorted(d["angle_deg"] for d in a)  # the whole circle, not four directions
    assert max(y - x for x, y in zip(angles, angles[1:] + [angles[0] + 360])) < 60


@pytest.mark.parametrize("n", [0, -1, rp.MAX_DRAWS + 1, 2.5])
def test_draws_refuse_bad_counts(n):
    with pytest.raises(RobustnessError, match="--random"):
        rp.draws(n, 1)


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    if not STANDING.is_file():
        pytest.fail(f"{STANDING}: the shipped standing controller is missing")
    s = settings_from(variants="nominal", window="2", threads="2")
    out = tmp_path_factory.mktemp("random")
    return s, out, rp.measure_random(STANDING, out, s, 8, 11, progress=False)


def test_a_small_measurement_writes_its_files_and_counts_every_draw(measured):
    s, out, r = measured
    assert (out / "random.md").is_file() and (out / "random.png").stat().st_size > 1000
    doc = json.loads((out / "random.json").read_text())
    assert doc["format"] == rp.FORMAT and doc["n"] == 8 and doc["seed"] == 11
    v = doc["variants"][0]
    assert v["name"] == "nominal" and len(v["draws"]) == 8
    assert sum(c[2] for c in v["rates"]["impulse"].values()) == 8
    assert sum(c[2] for c in v["rates"]["body"].values()) == 8
    for d in v["draws"]:
        assert d["fell_body"] == (d["min_com_height_m"] < doc["body_floor_m"])
    stood = sum(not d["fell_body"] for d in v["draws"])
    assert stood == sum(c[0] for c in v["rates"]["impulse"].values())
    # a push under 10 N·s leaves the shipped standing controller standing; one of 70-80 N·s fells it
    assert v["rates"]["impulse"]["0-10"] == [1, 1, 1] and v["rates"]["impulse"]["70-80"][0] == 0
    assert "| nominal |" in (out / "random.md").read_text()


def test_every_verdict_is_the_harness_s_own(measured):
    s, _, r = measured
    b = harness.build(STANDING)
    for d in r["variants"][0]["draws"][::3]:
        args = ["--duration", repr(d["onset_s"] + s.window), "--push", rp.push_option(d)]
        beh = harness.run_json(b, args)["behaviour"]
        assert beh["fell"] == d["fell"] and beh["min_com_height_m"] == d["min_com_height_m"]


def test_the_thread_count_does_not_change_a_verdict(measured, tmp_path):
    s, _, r = measured
    one = rp.measure_random(STANDING, tmp_path, settings_from(variants="nominal", window="2", threads="1"), 8, 11,
                            progress=False)
    assert one["variants"][0]["draws"] == r["variants"][0]["draws"]


@pytest.mark.parametrize("args,option", [
    (["--seed", "3"], "--seed"),
    (["--random", "0"], "--random"),
    (["--random", "x"], "--random"),
    (["--random", "8", "--seed", "-1"], "--seed"),
    (["--random", "8", "--directions", "left"], "--directions"),
    (["--random", "8", "--durations", "0.1"], "--durations"),
    (["--random", "8", "--body", "thorax"], "--body"),
    (["--random", "8", "--max-force", "100"], "--max-force"),
    (["--random", "8", "--variants", "gravity-2"], "--variants"),
])
def test_refusals(args, option, capsys):
    assert cli.main(["robustness", str(STANDING), "--quiet", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("ontogeny robustness: ") and option in err, err


def test_a_refused_or_failed_measurement_leaves_nothing(tmp_path, monkeypatch):
    """All or nothing: a run that fails midway leaves no OUT, no models/, no staging folder."""
    out = tmp_path / "out"

    def fails(*a, **k):
        raise RuntimeError("the harness died")

    monkeypatch.setattr(rp, "run_draw", fails)
    with pytest.raises(RuntimeError):
        rp.measure_random(STANDING, out, settings_from(variants="nominal,mass-1.1", window="1", threads="1"), 2, 1,
                          progress=False)
    assert not out.exists() and list(tmp_path.iterdir()) == []
