"""The trainer: Table A.3's operators, merging, resume determinism, bad input, and a real
(small) training run of the posing module to its threshold."""

import json
import random

import numpy as np
import pytest

from conftest import random_genome, run_killed
from ontogeny.core import controller, network, runtime
from ontogeny.train import neat_thesis, trainer as train
from ontogeny.train import spec as specmod


@pytest.fixture(scope="module")
def config():
    module = specmod.load("reaching").module("standing")
    cfg, _ = train.module_config(module, 64)
    from neat.innovation import InnovationTracker

    cfg.genome_config.innovation_tracker = InnovationTracker()
    cfg.genome_config.node_indexer = __import__("itertools").count(train.NODE_ID_STRIDE * (module.index + 1))
    cfg.genome_config.initial_links = [(i, o) for i in cfg.genome_config.input_keys[:5] for o in cfg.genome_config.output_keys]
    return cfg


def population(config, n, seed=0):
    random.seed(seed)
    pop = {}
    for k in range(1, n + 1):
        g = config.genome_type(k)
        g.configure_new(config.genome_config)
        g.fitness = random.random() * 100
        pop[k] = g
    return pop


def offspring(config, n_children=4000, seed=1, **params):
    """Reproduce one generation and count how each child was made."""
    from neat.reporting import ReporterSet

    gc = config.genome_config
    old = gc.thesis
    gc.thesis = neat_thesis.ThesisParams({**old.as_dict(), **params, "target_species": 1})
    try:
        pop = population(config, 64, seed)
        reporters = ReporterSet()
        species = config.species_set_type(config.species_set_config, reporters)
        species.speciate(config, pop, 0)
        repro = config.reproduction_type(config.reproduction_config, reporters,
                                         config.stagnation_type(config.stagnation_config, reporters))
        repro.innovation_tracker = gc.innovation_tracker
        repro.genome_indexer = __import__("itertools").count(1000)
        mutated = []
        real = neat_thesis.ThesisGenome.mutate

        def counting(self, cfg):
            mutated.append(self.key)
            return real(self, cfg)

        neat_thesis.ThesisGenome.mutate = counting
        try:
            random.seed(seed)
            new = repro.reproduce(config, species, n_children, 0)
        finally:
            neat_thesis.ThesisGenome.mutate = real
        children = [k for k in new if k >= 1000]
        return children, set(mutated), repro.ancestors
    finally:
        gc.thesis = old


def test_mutate_only_and_mate_only_rates(config):
    children, mutated, ancestors = offspring(config)
    clones = [c for c in children if len(ancestors[c]) == 1]
    mated = [c for c in children if len(ancestors[c]) == 2 and ancestors[c][0] != ancestors[c][1]]
    assert len(clones) / len(children) == pytest.approx(0.25, abs=0.025)  # Table A.3 mutate only prob
    unmutated = sum(1 for c in mated if c not in mutated)
    assert unmutated / len(mated) == pytest.approx(0.2, abs=0.025)  # Table A.3 mate only prob
    assert all(c in mutated for c in clones)


def test_interspecies_mating_happens_at_its_rate(config):
    gc = config.genome_config

    def split(pop):  # two groups far apart in compatibility: odd genomes lose half their links
        for k, g in pop.items():
            if k % 2:
                for key in list(g.connections)[: len(g.connections) // 2]:
                    del g.connections[key]
        return pop

    global population
    plain = population
    population = lambda cfg, n, seed=0: split(plain(cfg, n, seed))  # noqa: E731
    config.species_set_config.compatibility_threshold = 0.2
    try:
        children, _, ancestors = offspring(config, n_children=2000, interspecies_mate_rate=0.5, mutate_only_prob=0.0)
    finally:
        population = plain
        config.species_set_config.compatibility_threshold = 3.0
    mated = [c for c in children if len(ancestors[c]) == 2 and ancestors[c][0] != ancestors[c][1]]
    across = sum(1 for c in mated if ancestors[c][0] % 2 != ancestors[c][1] % 2)
    # within a species a distinct partner is chosen with p ~ 1 - 1/parents; across: 0.5 of all
    assert across / len(mated) == pytest.approx(0.5 / (0.5 + 0.5 * (1 - 1 / 7)), abs=0.06)
    assert gc.thesis.interspecies_mate_rate == 0.005


def two_parents(config):
    gc = config.genome_config
    a, b = config.genome_type(1), config.genome_type(2)
    a.configure_new(gc)
    b.configure_crossover(a, a, gc)
    key = next(iter(a.connections))
    a.connections[key].enabled = False
    a.connections[key].weight, b.connections[key].weight = 1.0, 3.0
    a.fitness, b.fitness = 1.0, 1.0
    return a, b, key


def test_disable_on_crossover_is_exactly_its_rate(config):
    a, b, key = two_parents(config)
    random.seed(0)
    disabled = 0
    n = 4000
    for k in range(n):
        c = config.genome_type(10 + k)
        c.configure_crossover(a, b, config.genome_config)
        disabled += not c.connections[key].enabled
    assert disabled / n == pytest.approx(0.75, abs=0.02)


def test_neat_python_default_crossover_disables_more_often(config):
    """The defect this project works around: neat-python's rule gives about 0.875, not 0.75."""
    import neat

    a, b, key = two_parents(config)
    random.seed(0)
    n, disabled = 4000, 0
    for k in range(n):
        c = neat.DefaultGenome(10 + k)
        neat.DefaultGenome.configure_crossover(c, a, b, config.genome_config)
        disabled += not c.connections[key].enabled
    assert disabled / n == pytest.approx(0.875, abs=0.02)


def test_multipoint_average_crossover(config):
    a, b, key = two_parents(config)
    c = config.genome_type(5)
    c.configure_crossover(a, b, config.genome_config, average=True)
    assert c.connections[key].weight == 2.0
    picks = set()
    random.seed(1)
    for k in range(50):
        c = config.genome_type(6 + k)
        c.configure_crossover(a, b, config.genome_config)
        picks.add(c.connections[key].weight)
    assert picks == {1.0, 3.0}


def test_links_never_leave_output_nodes(config):
    gc = config.genome_config
    random.seed(3)
    g = config.genome_type(1)
    g.configure_new(gc)
    for _ in range(300):
        g.mutate_add_node(gc) if random.random() < 0.3 else g.mutate_add_link(gc)
    assert not any(a in gc.output_keys for a, _ in g.connections)
    assert any(b >= train.NODE_ID_STRIDE for _, b in g.connections)  # hidden nodes were grown


def test_links_only_from_allowed_inputs(config):
    """posing never sees the reach input change, so it must never link from it."""
    gc = config.genome_config
    gc.allowed_sources = [k for k in gc.input_keys if k != -6]
    try:
        random.seed(4)
        g = config.genome_type(1)
        g.configure_new(gc)
        for _ in range(400):
            g.mutate_add_node(gc) if random.random() < 0.2 else g.mutate_add_link(gc)
        sources = {a for a, _ in g.connections}
        assert -6 not in sources and {-7, -1} <= sources
    finally:
        del gc.allowed_sources


def test_module_node_ids_do_not_collide():
    s = specmod.load("reaching")
    starts = [train.NODE_ID_STRIDE * (m.index + 1) for m in s.modules]
    assert len(set(starts)) == 3 and min(starts) > 27


# --- whole runs -----------------------------------------------------------------------------

TINY = '''
name = "tiny"
[defaults]
population = 16
max_generations = 4
duration_s = 0.3
scales = { rest = 0.2, rest_end = 0.2 }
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
fail = ["com_low", "foot_high", "feet_apart"]
neat = { add_node_prob = 0.3, add_link_prob = 0.5 }
'''


@pytest.fixture
def tiny_spec(tmp_path):
    p = tmp_path / "tiny.toml"
    p.write_text(TINY)
    return p


def fitness_column(run):
    return [(d["module"], d["generation"], d["best_fitness"], d["mean_fitness"], d["species"])
            for d in map(json.loads, (run / "metrics.jsonl").read_text().splitlines())]


def test_run_folder_and_controller(tiny_spec, tmp_path):
    run = tmp_path / "run"
    ctl = train.Trainer(tiny_spec, run, seed=5, threads=2, progress=False).run()
    assert {p.name for p in run.iterdir()} >= {"run.json", "spec.toml", "metrics.jsonl", "checkpoint.pkl", "controller.json"}
    loaded = controller.load(run / "controller.json")
    assert loaded.hash == ctl.hash and loaded.module_names == ["posing", "standing"]
    lines = fitness_column(run)
    assert [(m, g) for m, g, *_ in lines] == [("posing", g) for g in range(4)] + [("standing", g) for g in range(4)]
    meta = json.loads((run / "run.json").read_text())
    assert meta["state"] == "done" and meta["seed"] == 5
    assert meta["modules"][0]["generations"] == 4
    # merging: standing alone (posing masked off) differs from both modules together
    x = np.array([0.5, -0.3, 0.2, 0.1, -0.4, 0.0, 1.0])  # standing's links read the balance inputs
    both = runtime.net_eval(loaded.net, x, loaded.mask_of(["posing", "standing"]))
    posing = runtime.net_eval(loaded.net, x, loaded.mask_of(["posing"]))
    assert not np.array_equal(both, posing) or loaded.net.nlink == 27


def test_same_seed_same_controller_and_resume_equals_uninterrupted(tiny_spec, tmp_path, monkeypatch):
    a = train.Trainer(tiny_spec, tmp_path / "a", seed=9, threads=1, progress=False).run()
    b = train.Trainer(tiny_spec, tmp_path / "b", seed=9, threads=2, progress=False).run()
    assert a.hash == b.hash  # same seed, any thread count: the same controller

    # killed in the middle of the second module
    run_killed(monkeypatch, lambda: train.Trainer(tiny_spec, tmp_path / "c", seed=9, threads=2, progress=False,
                                                  argv=["ontogeny", "train", "first"]), at_call=6, every_call=True)
    assert not (tmp_path / "c" / "controller.json").exists()
    c = train.Trainer(None, tmp_path / "c", threads=2, progress=False, argv=["ontogeny", "train", "again"]).run(resume=True)
    assert c.hash == a.hash
    assert fitness_column(tmp_path / "c") == fitness_column(tmp_path / "a")
    meta = json.loads((tmp_path / "c" / "run.json").read_text())  # the command that started it, then the resume
    assert meta["command"] == "ontogeny train first" and meta["resumed_by"] == ["ontogeny train again"]


def test_refuses_to_overwrite_and_refuses_bad_checkpoints(tiny_spec, tmp_path):
    run = tmp_path / "run"
    train.Trainer(tiny_spec, run, seed=1, threads=2, progress=False).run()
    with pytest.raises(train.TrainError, match="--resume .* --force"):
        train.Trainer(tiny_spec, run, progress=False).run()
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    (run / "checkpoint.pkl").write_bytes(b"\x80\x04garbage")
    with pytest.raises(train.TrainError, match="corrupt checkpoint"):
        train.Trainer(None, run, progress=False).run(resume=True)
    import pickle
    (run / "checkpoint.pkl").write_bytes(pickle.dumps({"format": "someone-else"}))
    with pytest.raises(train.TrainError, match="not an Ontogeny checkpoint"):
        train.Trainer(None, run, progress=False).run(resume=True)
    after = {p.name: p.read_bytes() for p in run.iterdir()}
    assert {k: v for k, v in after.items() if k != "checkpoint.pkl"} == {k: v for k, v in before.items() if k != "checkpoint.pkl"}
    other = tmp_path / "other"
    other.mkdir()
    (other / "precious.txt").write_text("keep me")
    with pytest.raises(train.TrainError, match="nothing was removed"):
        train.Trainer(tiny_spec, other, progress=False).run(force=True)
    assert (other / "precious.txt").read_text() == "keep me"


def test_cli_train_bad_spec_exits_2(tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[module]]\nname = "p"\nweights = { rest = 1.0 }\n')
    r = subprocess.run([sys.executable, "-m", "ontogeny.cli", "train", str(bad), "--out", str(tmp_path / "r")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "threshold" in r.stderr and str(bad) in r.stderr
    assert not (tmp_path / "r").exists() or not any((tmp_path / "r").iterdir())


SMALL_POSING = '''
name = "posing-small"
[defaults]
population = 24
max_generations = 60
duration_s = 1.0
scales = { rest = 0.2, rest_end = 0.2 }
[[module]]
name = "posing"
pose_joints = ["lumbar", "shoulder_r", "shoulder_l"]
topology = { connect = ["bias"], outputs = ["lumbar_flexion", "lumbar_bending", "lumbar_rotation",
  "shoulder_r_flexion", "shoulder_r_adduction", "shoulder_r_rotation",
  "shoulder_l_flexion", "shoulder_l_adduction", "shoulder_l_rotation"] }
weights = { rest = 3.0, rest_end = 1.0 }
threshold = 0.95
fail = ["pose"]
neat = { target_species = 1 }   # 24 genomes: one species (Table A.3: 8 in 512)
'''


def test_posing_trains_to_its_threshold(tmp_path):
    """A real run on a small budget: nine DoF of the posing task, 24 genomes, at most 60
    generations; the thresholds and the fitness are the spec's."""
    p = tmp_path / "posing-small.toml"
    p.write_text(SMALL_POSING)
    ctl = train.Trainer(p, tmp_path / "run", seed=1, threads=2, progress=False).run()
    (posing,) = ctl.modules
    assert posing["reached"] and posing["fraction"] >= 0.95
    assert posing["generations"] < 60
    first = json.loads((tmp_path / "run" / "metrics.jsonl").read_text().splitlines()[0])
    assert first["best_fraction"] < 0.5  # it really learned: a new network is far from the pose


SPECIATION_POSING = '''
name = "posing-speciation"
[defaults]
population = 128
max_generations = 30
duration_s = 0.3
scales = { rest = 0.2, rest_end = 0.2 }
[[module]]
name = "posing"
topology = { connect = ["bias"], inputs = ["bias", "com_forward", "com_left", "vel_forward", "vel_left", "com_height"] }
weights = { rest = 3.0, rest_end = 1.0 }
threshold = 0.999
fail = ["pose"]
'''


def test_speciation_holds_the_species_count_near_its_target(tmp_path):
    """A real posing run (128 genomes, 30 generations, short episodes): species end, merge and
    form, so after the first 15 generations the count stays within 3 of Table A.3's 8 in at
    least 80 % of generations, and the threshold stays bounded (it grew without bound when no
    species could end)."""
    p = tmp_path / "speciation.toml"
    p.write_text(SPECIATION_POSING)
    train.Trainer(p, tmp_path / "run", seed=1, threads=2, progress=False).run()
    lines = [json.loads(x) for x in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert len(lines) == 30
    later = [d["species"] for d in lines[15:]]
    assert sum(abs(n - 8) <= 3 for n in later) >= 0.8 * len(later), later
    assert max(d["compat_threshold"] for d in lines) <= 100.0
    assert len({d["species"] for d in lines}) > 2  # the count moves: species end and form


def test_offspring_shares_round_to_whole_genomes_and_a_zero_share_ends_its_species():
    assert neat_thesis.spawn_counts([10.0, 10.0, 0.01], 20) == [10, 10, 0]
    assert neat_thesis.spawn_counts([10.0, 10.0, 0.01], 20, keep=2) == [9, 10, 1]  # the champion's species
    assert sum(neat_thesis.spawn_counts([0.3, 0.3, 0.4], 7)) == 7
    assert neat_thesis.spawn_counts([0.0, 0.0], 6) == [3, 3]


def test_species_end_merge_and_form(config):
    """A raised threshold lets the oldest species absorb the others (they end); a lowered one
    lets genomes found new species; the threshold stays below what separates anything."""
    from neat.reporting import ReporterSet

    pop = population(config, 40, seed=3)
    species = config.species_set_type(config.species_set_config, ReporterSet())
    config.species_set_config.compatibility_threshold = 1e-9  # every genome its own species
    species.speciate(config, pop, 0)
    assert len(species.species) == 40
    t = species.species_set_config.compatibility_threshold
    assert t < 100
    config.species_set_config.compatibility_threshold = 1e9
    species.speciate(config, pop, 1)
    assert list(species.species) == [min(species.species)] == [1]  # all merged into the oldest
    assert species.species_set_config.compatibility_threshold < 1.0  # bounded by the distances


def test_stagnant_species_dies_out_unless_it_holds_the_best(config):
    from neat.reporting import ReporterSet

    gc = config.genome_config
    pop = population(config, 32, seed=4)
    species = config.species_set_type(config.species_set_config, ReporterSet())
    config.species_set_config.compatibility_threshold = 1e9
    species.speciate(config, pop, 0)
    # split into two species by hand: 0 stagnant for 40 generations, 1 the champion's
    (s,) = species.species.values()
    from neat.species import Species

    ids = sorted(pop)
    other = Species(2, 0)
    other.update(pop[ids[16]], {g: pop[g] for g in ids[16:]})
    s.update(pop[ids[0]], {g: pop[g] for g in ids[:16]})
    species.species[2] = other
    for g in ids:
        pop[g].fitness = 50.0 + (1.0 if g in other.members else 0.0) + g * 1e-3
    s.fitness_history, s.last_improved = [1e9], 0  # never improves on its record
    repro = config.reproduction_type(config.reproduction_config, ReporterSet(),
                                     config.stagnation_type(config.stagnation_config, ReporterSet()))
    repro.innovation_tracker = gc.innovation_tracker
    repro.genome_indexer = __import__("itertools").count(1000)
    random.seed(0)
    new = repro.reproduce(config, species, 32, 40)
    assert len(new) == 32 and set(species.species) == {2}  # stagnant: its share rounded to none
    # the same stagnant species holding the best genome survives
    pop = population(config, 32, seed=4)
    species = config.species_set_type(config.species_set_config, ReporterSet())
    species.speciate(config, pop, 0)
    (s,) = species.species.values()
    s.fitness_history, s.last_improved = [1e9], 0
    new = repro.reproduce(config, species, 32, 40)
    assert len(new) == 32 and set(species.species) == {s.key}


def _three_species(config, pop):
    from neat.reporting import ReporterSet
    from neat.species import Species

    species = config.species_set_type(config.species_set_config, ReporterSet())
    config.species_set_config.compatibility_threshold = 1e9
    species.speciate(config, pop, 0)
    ids = sorted(pop)
    species.species = {}
    for k in range(3):
        members = {g: pop[g] for g in ids[10 * k: 10 * k + 10]}
        sp = Species(k + 1, 0)
        sp.update(pop[ids[10 * k]], members)
        species.species[k + 1] = sp
    for g in ids:  # species 3 best, then 2, then 1
        pop[g].fitness = 10.0 + ids.index(g) // 10 + (ids.index(g) % 10) * 0.1
    return species


@pytest.mark.parametrize("stuck,enabled,refocused", [(37, True, True), (36, True, False), (37, False, False)])
def test_a_stagnant_population_refocuses_on_its_two_best_species(config, stuck, enabled, refocused):
    """C++ NEAT's delta coding: the population's best unchanged for dropoff_age (32) + 5
    generations, the two best species get half the population each, every offspring a mutant of
    its champion, and the others end; one generation earlier, or with delta_coding off, not."""
    import itertools

    from neat.reporting import ReporterSet

    gc = config.genome_config
    saved = gc.thesis.delta_coding
    gc.thesis.delta_coding = enabled
    try:
        pop = population(config, 30, seed=5)
        species = _three_species(config, pop)
        best = max(g.fitness for g in pop.values())
        champions = {k: max(s.members, key=lambda g: pop[g].fitness) for k, s in species.species.items()}
        for s in species.species.values():
            s.fitness_history, s.last_improved = [best], 100  # no species past its dropoff age
        species.population_best, species.best_changed = best, 100 - stuck
        repro = config.reproduction_type(config.reproduction_config, ReporterSet(),
                                         config.stagnation_type(config.stagnation_config, ReporterSet()))
        repro.innovation_tracker = gc.innovation_tracker
        repro.genome_indexer = itertools.count(1000)
        random.seed(0)
        new = repro.reproduce(config, species, 30, 100)
    finally:
        gc.thesis.delta_coding = saved
    assert len(new) == 30
    if refocused:
        assert set(species.species) == {2, 3}
        assert species.best_changed == 100  # the count starts again
        children = {gid: repro.ancestors[gid] for gid in new if gid >= 1000}
        assert sorted(set(children.values())) == sorted({(champions[2],), (champions[3],)})
        assert sum(1 for a in children.values() if a == (champions[3],)) == 15 - 1  # half, less its elite
    else:
        assert set(species.species) == {1, 2, 3}


# --- hostile run folders and command lines: refused in one line, nothing changed ------------

def _killed_run(tiny_spec, run, monkeypatch, at_call=6):
    """A run killed in the middle of its second module (a checkpoint with a current module)."""
    run_killed(monkeypatch, lambda: train.Trainer(tiny_spec, run, seed=3, threads=1, progress=False), at_call)


def _state(run):
    import pickle

    return pickle.loads((run / "checkpoint.pkl").read_bytes())


class _Evil:
    def __reduce__(self):
        import os

        return (os.system, ("echo pwned > /dev/null",))


def _edit_state(fn):
    def edit(run):
        import pickle

        st = _state(run)
        res = fn(st)  # a new state, or None / anything else after an edit in place
        st = res if isinstance(res, dict) and "format" in res else st
        (run / "checkpoint.pkl").write_bytes(pickle.dumps(st))
    return edit


def _genome_weight_nan(st):
    g = st["completed"]["posing"]["genome"]
    next(iter(g.connections.values())).weight = float("nan")


def _write(name, text):
    def edit(run):
        (run / name).write_text(text)
    return edit


BAD_RESUMES = [
    (_write("checkpoint.pkl", "not a pickle"), "checkpoint.pkl", "corrupt checkpoint"),
    (lambda run: (run / "checkpoint.pkl").write_bytes(__import__("pickle").dumps(_Evil())), "checkpoint.pkl",
     "which no checkpoint holds"),
    (_edit_state(lambda st: {**st, "version": 99}), "checkpoint.pkl", "key 'version' should be 2"),
    (_edit_state(lambda st: {**st, "seed": 2**40}), "checkpoint.pkl", "key 'seed'"),
    (_edit_state(lambda st: {**st, "rng": (3, (1, 2), None)}), "checkpoint.pkl", "key 'rng'"),
    (_edit_state(lambda st: {**st, "metrics_lines": 10**6}), "checkpoint.pkl", "key 'metrics_lines'"),
    (_edit_state(lambda st: {**st, "overrides": {"population": 1, "max_generations": None}}), "checkpoint.pkl",
     "key 'overrides.population'"),
    (_edit_state(lambda st: st["current"].update(module="flying")), "checkpoint.pkl", "key 'current.module'"),
    (_edit_state(lambda st: st["current"].update(generation=-1)), "checkpoint.pkl", "key 'current.generation'"),
    (_edit_state(lambda st: st["current"].update(population={})), "checkpoint.pkl", "key 'current.population'"),
    (_edit_state(lambda st: st["current"].pop("tracker")), "checkpoint.pkl", "key 'current'"),
    (_edit_state(lambda st: st["current"]["population"].popitem()), "checkpoint.pkl", "key 'current.species"),
    (_edit_state(lambda st: {**st, "completed": {"flying": st["completed"]["posing"]}}), "checkpoint.pkl",
     "key 'completed.flying'"),
    (_edit_state(_genome_weight_nan), "checkpoint.pkl", "key 'completed.posing.genome.connections"),
    (_write("run.json", "{ half"), "run.json", "not valid JSON"),
    (_write("run.json", '{"command": 5}'), "run.json", "key 'command'"),
    (_write("metrics.jsonl", "garbage\n{}\n"), "metrics.jsonl", "line 1"),
    (lambda run: (run / "metrics.jsonl").unlink(), "metrics.jsonl", "missing"),
    (_write("spec.toml", "name = 'tiny'\n"), "spec.toml", "key 'module' is missing"),
]


@pytest.mark.parametrize("edit,file,fragment", BAD_RESUMES, ids=[f"{c[1]}-{c[2]}" for c in BAD_RESUMES])
def test_resume_refuses_a_damaged_run_folder(tiny_spec, tmp_path, monkeypatch, capsys, edit, file, fragment):
    from ontogeny import cli

    run = tmp_path / "run"
    _killed_run(tiny_spec, run, monkeypatch)
    edit(run)
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    assert cli.main(["train", "--resume", "--out", str(run), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(run / file) in err and fragment in err, err
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before  # nothing changed


def test_a_killed_run_resumes_after_the_checks(tiny_spec, tmp_path, monkeypatch):
    run = tmp_path / "run"
    _killed_run(tiny_spec, run, monkeypatch)
    (run / "metrics.jsonl").write_text((run / "metrics.jsonl").read_text() + '{"module": "stand')  # cut by the kill
    ctl = train.Trainer(None, run, threads=1, progress=False).run(resume=True)
    assert ctl.module_names == ["posing", "standing"]
    whole = train.Trainer(tiny_spec, tmp_path / "whole", seed=3, threads=1, progress=False).run()
    assert ctl.hash == whole.hash


@pytest.mark.parametrize("args,fragment", [
    (["--seed", str(2**31)], "option --seed should be an integer in -2147483648..2147483647"),
    (["--threads", "-1"], "option --threads should be an integer in 0..1024"),
    (["--population", "1"], "option --population should be an integer in 2..100000"),
    (["--population", str(2**40)], "option --population should be an integer in 2..100000"),
    (["--max-generations", str(2**31)], "option --max-generations should be an integer in 1..1000000"),
    (["--only", "flying"], "option --only[0] should be a module of"),
    (["--only", "bad name"], "option --only[0] should be a module name"),
])
def test_training_options_refused_before_anything_is_written(tiny_spec, tmp_path, capsys, args, fragment):
    from ontogeny import cli

    out = tmp_path / "run"
    assert cli.main(["train", str(tiny_spec), "--out", str(out), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err
    assert not out.exists()


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_run_folder_modes_follow_the_umask(tiny_spec, tmp_path, umask):
    import os
    import stat

    old = os.umask(umask)
    try:
        run = tmp_path / "deep" / "run"
        train.Trainer(tiny_spec, run, seed=1, threads=1, population=4, max_generations=1, progress=False).run()
    finally:
        os.umask(old)
    for p in [run.parent, run, *run.iterdir()]:
        want = (0o777 if p.is_dir() else 0o666) & ~umask
        assert stat.S_IMODE(p.stat().st_mode) == want, (p, oct(p.stat().st_mode))
    assert sorted(p.name for p in run.parent.iterdir()) == ["run"]  # no staging folder left


def test_force_replaces_a_run_all_or_nothing(tiny_spec, tmp_path):
    run = tmp_path / "run"
    train.Trainer(tiny_spec, run, seed=1, threads=1, population=4, max_generations=1, progress=False).run()
    first = json.loads((run / "run.json").read_text())
    train.Trainer(tiny_spec, run, seed=2, threads=1, population=4, max_generations=1, progress=False).run(force=True)
    assert json.loads((run / "run.json").read_text())["seed"] == 2 and first["seed"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "tiny.toml"]


@pytest.mark.parametrize("end", [0, 1], ids=["lower-bounds", "upper-bounds"])
def test_every_neat_parameter_at_its_range_edge_trains(tmp_path, end):
    """What the spec accepts, the trainer runs: every NEAT parameter at the low (or high) end of
    its range at once, through evaluation and three reproductions (elitism 100000 with a
    population of 6 once made neat-python refuse the spawn sizes)."""
    import tomllib

    from toml_writer import dumps
    from ontogeny.train.neat_thesis import PARAM_RANGES
    from ontogeny.core.paths import SPECS_DIR

    doc = tomllib.loads((SPECS_DIR / "standing.toml").read_text())
    neat = {k: v[end] for k, v in PARAM_RANGES.items() if v is not None}
    neat["normalize"] = neat["delta_coding"] = bool(end)
    for m in doc["module"]:
        m.pop("start", None)  # from scratch: a seeded posing would meet its threshold in generation 1
        m.pop("pushes", None)  # 0.2 s episodes: the pushes (from 1.5 s) would never act, which the spec refuses
        m.update(neat=neat, duration_s=0.2)
    doc["defaults"]["population"] = specmod.INTEGERS["population"][end]
    path = tmp_path / "edges.toml"
    path.write_text(dumps(doc))
    ctl = train.Trainer(path, tmp_path / "run", threads=1, population=6, max_generations=4, progress=False).run()
    assert [(m["name"], m["generations"]) for m in ctl.modules] == [("posing", 4), ("standing", 4)]


def test_a_model_with_other_dof_than_the_networks_is_refused_before_training(tmp_path, capsys):
    from ontogeny import cli
    from ontogeny.core.paths import DEFAULT_MODEL, SPECS_DIR

    (tmp_path / "h26.xml").write_text("".join(line for line in DEFAULT_MODEL.read_text().splitlines(keepends=True)
                                              if 'motor name="wrist_l_deviation"' not in line))
    bad = tmp_path / "s.toml"
    bad.write_text('model = "h26.xml"\n' + (SPECS_DIR / "standing.toml").read_text())
    assert cli.main(["train", str(bad), "--out", str(tmp_path / "run"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: key 'model' should name a model with 27 actuated hinges" in err and "has 26" in err
    assert not (tmp_path / "run").exists()


def test_a_checkpoint_pickled_before_the_layout_by_concern_still_loads():
    """Checkpoints name ontogeny.neat_thesis (the flat package's) or hierarchies.neat_thesis; the
    restricted unpickler finds both at ontogeny.train.neat_thesis, and still refuses the rest."""
    import io
    import pickle

    params = neat_thesis.ThesisParams({})
    text = pickle.dumps({"p": params}, protocol=2, fix_imports=False)  # GLOBAL: module names as text
    assert b"ontogeny.train.neat_thesis" in text
    for old in (b"ontogeny.neat_thesis", b"hierarchies.neat_thesis"):
        back = train._CheckpointUnpickler(io.BytesIO(text.replace(b"ontogeny.train.neat_thesis", old))).load()
        assert back["p"].as_dict() == params.as_dict()
    with pytest.raises(pickle.UnpicklingError):
        train._CheckpointUnpickler(io.BytesIO(text.replace(b"ontogeny.train.neat_thesis\nThesisParams", b"os\nsystem"))).load()
