"""`ontogeny experiment`: baselines get a stated multiple of the hierarchy's evaluations.

Training itself is covered by test_train and test_report; here the trainer call is recorded
instead of run, so the budgeting and the order of runs are checked exactly.
"""

import json
import math

import pytest

from ontogeny import cli
from ontogeny.experiments import experiment

HIER_RUN = {"modules": [
    {"name": "posing", "evaluations": 12416, "depends_on": []},
    {"name": "standing", "evaluations": 960, "depends_on": ["posing"]},
    {"name": "reaching", "evaluations": 1728, "depends_on": ["standing"]},
]}


def test_baseline_cap_counts_the_modules_the_baseline_stands_for():
    # standing-baseline stands for posing + standing; reaching-baseline for all three.
    assert experiment.baseline_cap("standing-baseline", HIER_RUN, 2.0) == math.ceil(2 * (12416 + 960) / 128)
    assert experiment.baseline_cap("reaching-baseline", HIER_RUN, 1.0) == math.ceil((12416 + 960 + 1728) / 128)
    assert experiment.baseline_cap("reaching-baseline", HIER_RUN, 1e-9) == 1


def test_experiment_trains_hierarchy_then_each_baseline_per_seed(monkeypatch, tmp_path):
    calls = []

    def fake_train(spec_name, out, seed, threads, max_generations=None, progress=True):
        calls.append((spec_name, out.name, seed, max_generations))
        return HIER_RUN

    monkeypatch.setattr(experiment, "_train", fake_train)
    runs = experiment.run([4, 5], tmp_path, multiple=2.0, baselines=["standing-baseline"], write_report=False,
                          hierarchies=["reaching-thesis", "reaching"])
    cap = experiment.baseline_cap("standing-baseline", HIER_RUN, 2.0)
    assert calls == [("reaching-thesis", "reaching-thesis-s4", 4, None), ("reaching", "reaching-s4", 4, None),
                     ("standing-baseline", "standing-baseline-s4", 4, cap),
                     ("reaching-thesis", "reaching-thesis-s5", 5, None), ("reaching", "reaching-s5", 5, None),
                     ("standing-baseline", "standing-baseline-s5", 5, cap)]
    assert [r.name for r in runs] == ["reaching-thesis-s4", "reaching-s4", "standing-baseline-s4",
                                      "reaching-thesis-s5", "reaching-s5", "standing-baseline-s5"]


def test_a_cma_baseline_is_capped_in_its_own_generations(tmp_path):
    """CMA-ES's generation is its own population (19 for the standing baseline's 162 weights), so
    its cap in generations is the same evaluations divided by that, as the trainer really runs it."""
    from ontogeny.train import optimizers, spec as specmod, trainer as train

    cap = experiment.baseline_cap("standing-baseline-cma", HIER_RUN, 1.0)
    t = train.Trainer("standing-baseline-cma", tmp_path / "b", seed=1, threads=1, progress=False, max_generations=1)
    t.run()
    per_gen = json.loads((tmp_path / "b" / "metrics.jsonl").read_text().splitlines()[0])["evaluations"]
    assert per_gen == 19
    assert cap == math.ceil((12416 + 960) / per_gen)
    module = specmod.load("reaching-cma").modules[0]
    assert optimizers.evaluations_per_generation(module, 128, 27) == 13  # bias only: 27 weights


def test_experiment_refuses_unknown_baseline(tmp_path, capsys):
    with pytest.raises(ValueError, match="unknown baseline 'walking-baseline'"):
        experiment.run([1], tmp_path, baselines=["walking-baseline"])
    assert cli.main(["experiment", "--baselines", "walking-baseline", "--out", str(tmp_path)]) == 2
    assert "expected one of standing-baseline, standing-baseline-cma, reaching-baseline" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # refused before anything trained


@pytest.mark.parametrize("bad", ["0", "-1", "inf", "x"])
def test_cli_refuses_bad_multiple(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["experiment", "--multiple", bad, "--out", "unused"])
    assert exc.value.code == 2
    assert "--multiple" in capsys.readouterr().err


@pytest.mark.parametrize("args,fragment", [
    (["--seeds", "1", str(2**31)], "option --seeds[1] should be an integer in -2147483648..2147483647"),
    (["--seeds", "1", "1"], "option --seeds[1] should be unique"),
    (["--threads", "-3"], "option --threads should be an integer in 0..1024"),
    (["--multiple", "1e300"], "option --multiple should be a finite number > 0 and <= 1000"),
])
def test_experiment_checks_its_numbers_before_training(monkeypatch, tmp_path, capsys, args, fragment):
    from ontogeny import cli
    from ontogeny.train import trainer as train

    monkeypatch.setattr(train.Trainer, "run", lambda *a, **kw: pytest.fail("trained before refusing"))
    assert cli.main(["experiment", "--out", str(tmp_path / "x"), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err
    assert not (tmp_path / "x").exists()


def test_cli_passes_hierarchies_and_refuses_an_unknown_one(monkeypatch, tmp_path, capsys):
    """`--hierarchies` as the README shows it reaches experiment.run; an unknown name is refused
    in one line before anything trains."""
    seen = {}

    def fake_run(seeds, out, **kw):
        seen.update(kw, seeds=seeds)
        return []

    monkeypatch.setattr(experiment, "run", fake_run)
    assert cli.main(["experiment", "--seeds", "1", "--hierarchies", "reaching", "reaching-cma", "--baselines",
                     "standing-baseline-cma", "--out", str(tmp_path / "x"), "--no-report", "--quiet"]) == 0
    assert seen["hierarchies"] == ["reaching", "reaching-cma"] and seen["baselines"] == ["standing-baseline-cma"]
    monkeypatch.undo()
    assert cli.main(["experiment", "--hierarchies", "walking", "--out", str(tmp_path / "y"), "--quiet"]) == 2
    assert "unknown hierarchy 'walking'" in capsys.readouterr().err
    assert not (tmp_path / "y").exists()
