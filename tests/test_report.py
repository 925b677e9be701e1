"""`ontogeny report` on small real runs: the tables, the figures and the network drawing."""

import math
import os
import shutil

import pytest

from ontogeny.experiments import report
from ontogeny.train import trainer as train

HIER = '''
name = "tiny"
[defaults]
population = 12
max_generations = 3
duration_s = 0.3
[[module]]
name = "posing"
topology = { connect = ["bias"] }
weights = { rest = 3.0, rest_end = 1.0 }
threshold = 0.999
fail = ["pose"]
[[module]]
name = "standing"
builds_on = ["posing"]
weights = { rest = 1.0, com = 1.0, feet = 1.0 }
threshold = 0.999
fail = ["com_low"]
neat = { add_node_prob = 0.5 }
'''
BASE = '''
name = "tiny-baseline"
[defaults]
population = 12
max_generations = 4
duration_s = 0.3
baseline = true
[[module]]
name = "standing"
topology = { connect = "all" }
weights = { rest = 2.0, com = 1.0, feet = 1.0 }
threshold = 0.999
fail = ["com_low"]
'''


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("runs")
    out = []
    for name, text in (("tiny", HIER), ("tiny-baseline", BASE)):
        p = d / f"{name}.toml"
        p.write_text(text)
        for seed in (1, 2):
            run = d / f"{name}-s{seed}"
            train.Trainer(p, run, seed=seed, threads=2, progress=False).run()
            out.append(run)
    return out


def test_report_tables_and_figures(runs, tmp_path):
    path = report.write(runs, tmp_path / "rep", with_frames=False, with_rates=True)
    text = path.read_text()
    # two seeds, three generations each, stopped at the budget short of the 0.999 thresholds
    assert "| posing | 2 | > 36 | 0/2 | > 3 |" in text  # evaluations first: 3 generations of 12
    assert "| combined | 2 | > 72 | 0/2 | > 6 |" in text
    assert "| standing (baseline) | 2 | > 48 | 0/2 | > 4 |" in text
    assert "| 803 | 240 min 1 s |" in text  # the thesis's figures beside ours
    # each baseline beside its seed's hierarchy, at the evaluations posing + standing took (2 x 3 x 12)
    assert "Baselines at the hierarchy's budget" in text
    assert "| standing (baseline) | 1 | tiny | 72 |" in text and "| standing (baseline) | 2 | tiny | 72 |" in text
    # the baselines' own budget (4 generations of 12) is under the hierarchy's 72: said, not hidden
    row = next(line for line in text.splitlines() if line.startswith("| standing (baseline) | 1 | tiny | 72 |"))
    assert " at 48 (its cap) |" in row and row.endswith("| not within 48 |")
    assert "act/s" in text and "913.9" in text
    assert (tmp_path / "rep" / "fitness.png").stat().st_size > 10_000
    assert (tmp_path / "rep" / "species.png").stat().st_size > 10_000 and "![species](species.png)" in text
    dot = (tmp_path / "rep" / "network.dot").read_text()
    assert dot.startswith("digraph") and "doublecircle" in dot and "com_forward" in dot
    assert "style=dashed" in dot  # add-node mutations disabled the links they split
    if shutil.which("dot"):
        assert (tmp_path / "rep" / "network.svg").is_file() and "network.png" in text
    else:
        assert "not installed" in text


def test_several_hierarchies_get_a_group_each_and_meet_every_baseline(runs, tmp_path):
    """A second hierarchy spec (posing by CMA-ES) beside the first: each has its own rows in Table
    5.1, and each baseline is set beside both hierarchies of its seed at their own budgets."""
    spec = tmp_path / "tiny-cma.toml"
    spec.write_text(HIER.replace('name = "tiny"', 'name = "tiny-cma"').replace(
        'topology = { connect = ["bias"] }', 'topology = { connect = ["bias"] }\noptimizer = "cma"', 1))
    cma_run = tmp_path / "tiny-cma-s1"
    train.Trainer(spec, cma_run, seed=1, threads=2, progress=False).run()
    text = report.write(runs + [cma_run], tmp_path / "rep", with_frames=False, with_rates=False).read_text()
    per_gen = 4 + int(3 * math.log(27))  # CMA-ES's own population for 27 bias weights
    assert f"| posing (tiny-cma) | 1 | > {3 * per_gen} | 0/1 | > 3 |" in text
    assert "| posing (tiny) | 2 | > 36 | 0/2 | > 3 |" in text
    assert f"| standing (baseline) | 1 | tiny-cma | {3 * per_gen + 36:,} |" in text
    assert "| standing (baseline) | 1 | tiny | 72 |" in text


def test_a_cma_es_baseline_is_a_baseline_not_a_hierarchy(runs, tmp_path):
    """`standing-baseline-cma`-style names: a one-module spec with `baseline` among its name's
    parts is a baseline, trained by CMA-ES, with its own row, and it never stands as a hierarchy."""
    spec = tmp_path / "tiny-baseline-cma.toml"
    spec.write_text(BASE.replace('name = "tiny-baseline"', 'name = "tiny-baseline-cma"').replace(
        "baseline = true\n", "").replace('fail = ["com_low"]', 'fail = ["com_low"]\noptimizer = "cma"\nmax_generations = 2'))
    run = tmp_path / "tiny-baseline-cma-s1"
    train.Trainer(spec, run, seed=1, threads=2, progress=False).run()
    text = report.write(runs + [run], tmp_path / "rep", with_frames=False, with_rates=False).read_text()
    assert "| standing (baseline, CMA-ES) | 1 |" in text
    assert "| standing (baseline, CMA-ES) | 1 | tiny | 72 |" in text  # beside the hierarchy, at its budget
    assert "| tiny-baseline-cma |" not in text and "(tiny-baseline-cma)" not in text


def test_a_baseline_stands_for_its_module_and_what_it_builds_on():
    mods = [{"name": "posing", "depends_on": []}, {"name": "standing", "depends_on": ["posing"]},
            {"name": "reaching", "depends_on": ["standing"]}, {"name": "waving", "depends_on": ["posing"]}]
    assert report.stands_for(mods, "standing") == ["posing", "standing"]
    assert report.stands_for(mods, "reaching") == ["posing", "standing", "reaching"]
    assert report.stands_for(mods, "waving") == ["posing", "waving"]
    assert report.stands_for(mods, "walking") == []


def test_spread_marks_runs_that_stopped_short_of_their_threshold():
    assert report._spread([97, 120, 60], report._num) == "97 [60 – 120]"
    assert report._spread([184, 209, 150], report._num, [True, False, True]) == "≥ 184 [150 – > 209]"
    assert report._spread([118], report._num, [False]) == "> 118"
    assert report._spread([], report._num) == "-"


def test_report_refuses_unfinished_runs(tmp_path):
    (tmp_path / "half").mkdir()
    with pytest.raises(report.ReportError, match="not a finished run"):
        report.write([tmp_path / "half"], tmp_path / "rep")


def _shipped_copy(tmp_path, name="standing"):
    from ontogeny.core.paths import TRAINED_DIR

    run = tmp_path / name
    shutil.copytree(TRAINED_DIR / name, run)
    return run


def test_shipped_runs_report_with_their_checkpoints(tmp_path):
    """The shipped checkpoints were pickled when the package was called `hierarchies`: the
    restricted unpickler maps the old name, so the drawing still shows every module's genome."""
    run = _shipped_copy(tmp_path)
    assert report._checkpoint_genomes(run / "checkpoint.pkl").keys() == {"posing", "standing"}
    dot = report.network_dot(report.load_run(run))
    assert "->" in dot and "style=dashed" in dot


@pytest.mark.parametrize("damage,fragment", [
    (lambda r: (r / "run.json").write_text("[1, 2]"), "run.json: key '(top level)'"),
    (lambda r: (r / "run.json").write_text("{}"), "run.json: key 'spec'"),
    (lambda r: (r / "metrics.jsonl").write_text("{garbage\n{}\n"), "metrics.jsonl: key 'line 1'"),
    (lambda r: (r / "metrics.jsonl").write_bytes((r / "metrics.jsonl").read_bytes() + b"\xa2\xff\n"), "metrics.jsonl: cannot be read"),
    (lambda r: (r / "metrics.jsonl").write_text('{"module": "posing", "generation": NaN, "evaluations": 1, "best_fraction": 0.5}\n{}\n'),
     "metrics.jsonl: key 'line 1.generation'"),
])
def test_damaged_run_folders_are_refused_before_anything_is_written(tmp_path, capsys, damage, fragment):
    from ontogeny import cli

    run = _shipped_copy(tmp_path)
    damage(run)
    out = tmp_path / "rep"
    assert cli.main(["report", str(run), "--out", str(out), "--no-frames", "--no-rates"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err
    assert not out.exists() and not list(tmp_path.glob(".rep.*"))


def test_a_malicious_checkpoint_runs_no_code(tmp_path):
    import os
    import pickle

    class Evil:
        def __reduce__(self):
            return (os.system, (f"touch {tmp_path / 'PWNED'}",))

    run = _shipped_copy(tmp_path)
    (run / "checkpoint.pkl").write_bytes(pickle.dumps({"completed": Evil()}))
    report.network_dot(report.load_run(run))
    assert not (tmp_path / "PWNED").exists()


def test_a_report_into_an_existing_folder_keeps_other_files_and_follows_the_umask(tmp_path):
    run = _shipped_copy(tmp_path)
    out = tmp_path / "rep"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    report.write([run], out, with_frames=False, with_rates=False)
    assert (out / "notes.txt").read_text() == "mine" and (out / "report.md").is_file()
    old = os.umask(0o027)
    try:
        report.write([run], tmp_path / "new", with_frames=False, with_rates=False)
    finally:
        os.umask(old)
    assert (tmp_path / "new").stat().st_mode & 0o777 == 0o750
