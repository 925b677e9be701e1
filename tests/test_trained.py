"""The shipped controllers (hierarchies/trained/): made by `ontogeny train`, and reproducible."""

import json
import tomllib
from pathlib import Path

import pytest

from ontogeny.core import controller, runtime
from ontogeny.train import perturb, spec as specmod, trainer as train
from ontogeny.core.paths import PACKAGE_DIR

TRAINED = PACKAGE_DIR / "trained"


def shipped(name):
    path = TRAINED / name / "controller.json"
    if not path.is_file():
        pytest.fail(f"{path} is missing: train it with the command in {path.parent}/README.md")
    return path


# modules shipped short of their threshold (their README gives the numbers)
SHORT_OF_THRESHOLD = {"recovery": {"recovery"}, "recovery-cma": {"recovery"}, "standing-baseline": {"standing"}}


@pytest.mark.parametrize("name,modules", [("reaching", ["posing", "standing", "reaching"]),
                                          ("standing", ["posing", "standing"]),
                                          ("standing-baseline", ["standing"]),
                                          ("standing-baseline-cma", ["standing"]),
                                          ("recovery", ["posing", "standing", "recovery", "reaching"]),
                                          ("recovery-cma", ["posing", "standing", "recovery"])])
def test_shipped_controller_is_complete(name, modules):
    ctl = controller.load(shipped(name))
    meta = json.loads((TRAINED / name / "run.json").read_text())
    assert ctl.module_names == modules
    short = SHORT_OF_THRESHOLD.get(name, set())
    assert all(m["reached"] != (m["name"] in short) for m in ctl.modules), [(m["name"], m["fraction"]) for m in ctl.modules]
    assert meta["state"] == "done" and meta["spec"] == name and ctl.spec["name"] == name
    # the recorded command is the one that made it; a run that was resumed records the resume
    # (older trainers) and its README gives the starting command with the recorded seed
    started = meta["command"] if "--resume" not in meta["command"] else None
    if started:
        assert started.startswith(f"ontogeny train {name} ") and "--seed" in started
    else:
        readme = (TRAINED / name / "README.md").read_text()
        assert f"ontogeny train {name} " in readme and f"--seed {meta['seed']}" in readme
    assert meta["spec_sha256"] == ctl.spec["sha256"]
    assert (TRAINED / name / "README.md").read_text().count(meta["command"]) == 1


@pytest.mark.parametrize("name", ["reaching", "standing", "standing-baseline", "standing-baseline-cma", "recovery",
                                  "recovery-cma", "character"])
def test_each_module_reevaluates_to_its_recorded_fitness(name, sim):
    """Each module, with the modules it builds on, on its own training task: the very bits
    training recorded (determinism from the file alone; a pushed module on the pushes of the
    generation its best genome came from, drawn again from the run's seed)."""
    path = shipped(name)
    ctl = controller.load(path)
    hier = specmod.from_dict(tomllib.loads(ctl.spec["text"]), path.parent / "spec.toml", ctl.spec["text"])
    seed = json.loads((path.parent / "run.json").read_text())["seed"]
    metrics = [json.loads(line) for line in (path.parent / "metrics.jsonl").read_text().splitlines()]
    names = ctl.output_names
    for m in ctl.modules:
        hm = hier.module(m["name"])
        task = hm.task.to_struct(names, sim.rest, sim.timestep)
        mask = ctl.mask_of([x.name for x in hier.closure(m["name"])])
        gens = [d["generation"] for d in metrics if d["module"] == m["name"] and d["best_fitness"] == m["fitness"]]
        r = perturb.evaluate(sim, task, [ctl.net], [mask], hm.perturb, hm.episodes, seed, hm.index, gens[-1])
        assert r.fitness[0] == m["fitness"], m["name"]


def _without_times(folder: Path) -> tuple:
    """controller.json and metrics.jsonl with the wall times (which differ run to run) left out."""
    ctl = json.loads((folder / "controller.json").read_text())
    for m in ctl["modules"]:
        m.pop("wall_s", None)
    metrics = [json.loads(line) for line in (folder / "metrics.jsonl").read_text().splitlines()]
    for d in metrics:
        for k in ("eval_s", "reproduce_s", "module_wall_s", "time"):
            d.pop(k, None)
    return ctl, metrics


def test_retraining_standing_from_its_recorded_command_gives_the_same_controller(tmp_path):
    """The shipped `standing` is what its recorded command makes: retrained from the seed and
    spec in run.json, every genome, fitness and metric comes out the same (wall times aside)."""
    folder = TRAINED / "standing"
    meta = json.loads((folder / "run.json").read_text())
    assert meta["command"].startswith("ontogeny train standing ")
    t = train.Trainer(folder / "spec.toml", tmp_path / "again", seed=meta["seed"], threads=2, progress=False)
    t.run()
    got, want = _without_times(tmp_path / "again"), _without_times(folder)
    assert got[0]["network"] == want[0]["network"]
    assert got == want
