"""`start = "step_prior"`: a NEAT module that starts from ontogeny.recovery.stepping's hand-made stepping
module, hidden nodes included. Generation 0's first genome, merged, is exactly the network
stepping.add_step builds (Python reference and C interpreter); the rest of the population carries
the same nodes and links around it; CMA-ES takes it as its mean with the nodes fixed; the spec
refuses what the prior cannot run on; tiny real runs are deterministic and resume bit for bit (README "A stepping prior")."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest
from conftest import run_killed

from ontogeny.core import contract, controller, network, runtime
from ontogeny.train import optimizers, perturb, step_prior, trainer as train
from ontogeny.recovery import stepping
from ontogeny.train import spec as specmod
from ontogeny.core.paths import DEFAULT_MODEL, SPECS_DIR

# posing and standing in a few tenths of a second, then the stepping module for two generations
# of 6 on two pushed episodes (forward and back) of 0.6 s
TINY = '''
name = "step"
[defaults]
population = 6
max_generations = 1
duration_s = 0.3
scales = { rest = 0.2, rest_end = 0.2 }
[[module]]
name = "posing"
start = "rest_pose"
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
[[module]]
name = "stepping"
builds_on = ["standing"]
start = "step_prior"
weights = { rest = 0.5, com = 1.0, feet = 1.0 }
threshold = 0.999
fail = ["com_low", "foot_high", "feet_apart"]
duration_s = 0.6
max_generations = 2
episodes = 2
pushes = { directions = [0, 180], force = [250.0, 300.0], duration_s = 0.1, start_s = [0.1, 0.15] }
topology = { connect = "none", inputs = ["bias", "com_forward", "vel_forward", "feet_forward", "tilt_forward"] }
'''

STEPPING = 2  # the stepping module's index in TINY


def _spec(tmp_path, text=TINY):
    p = tmp_path / "step.toml"
    p.write_text(text)
    return p


def _spy(monkeypatch):
    """Record the networks every generation evaluates, by (module index, generation)."""
    seen, real = {}, perturb.evaluate

    def spy(sim, task, nets, masks, pert, episodes, seed, index, gen, **kw):
        seen[(index, gen)] = nets
        return real(sim, task, nets, masks, pert, episodes, seed, index, gen, **kw)

    monkeypatch.setattr(perturb, "evaluate", spy)
    return seen


def _same(a: network.FlatNet, b: network.FlatNet) -> bool:
    arrays = ("first_link", "link_src", "link_w", "link_module", "output_node", "node_module")
    return all(np.array_equal(getattr(a, k), getattr(b, k)) and getattr(a, k).dtype == getattr(b, k).dtype
               for k in arrays) and list(a.node_key) == list(b.node_key) and (a.ninput, a.noutput) == (b.ninput, b.noutput)


def test_generation_0_holds_the_prior_exactly_once_and_the_rest_around_it(tmp_path, monkeypatch):
    p = _spec(tmp_path)
    # the modules below, alone: the same seed trains them to the same genomes as in the full run
    base = train.Trainer(p, tmp_path / "base", seed=3, threads=2, progress=False, only=["standing"]).run()
    seen = _spy(monkeypatch)
    full = train.Trainer(p, tmp_path / "full", seed=3, threads=2, progress=False).run()
    assert full.modules[0]["fitness"] == base.modules[0]["fitness"] and full.modules[1]["fitness"] == base.modules[1]["fitness"]
    gen0 = seen[(STEPPING, 0)]
    assert len(gen0) == 6

    made = stepping.add_step(base, DEFAULT_MODEL, builds_on="standing")  # the prior as ontogeny.recovery.stepping makes it
    assert made.modules[-1]["index"] == STEPPING
    assert _same(gen0[0], made.net)  # bit for bit: node order, links, weights, modules, keys
    assert gen0[0].nhidden == base.net.nhidden + 2
    rng = np.random.default_rng(15)
    for _ in range(20):
        x = rng.normal(0.0, 2.0, contract.NINPUT)
        x[contract.INPUT_NAMES.index("bias")] = 1.0
        want = network.evaluate(made.net, x)
        assert network.evaluate(gen0[0], x) == want
        assert list(runtime.net_eval(gen0[0], x, 0xFFFFFFFF)) == want  # the C interpreter too
    # the others: the same nodes and links, each weight moved by NEAT's initial noise
    for net in gen0[1:]:
        assert np.array_equal(net.first_link, made.net.first_link) and np.array_equal(net.link_src, made.net.link_src)
        mine = net.link_module == STEPPING
        assert mine.sum() == 8 and np.all(net.link_w[mine] != made.net.link_w[mine])
        assert np.max(np.abs(net.link_w[mine] - made.net.link_w[mine])) < 0.3  # N(0, 0.05) per weight
        assert np.array_equal(net.link_w[~mine], made.net.link_w[~mine])  # the frozen modules untouched
    (step,) = [m for m in full.modules if m["name"] == "stepping"]
    assert step["generations"] == 2 and step["hidden"] >= 2 and step["optimizer"] == "neat"


def _lines(run):
    return [(d["module"], d["generation"], d["best_fitness"], d["mean_fitness"], d["best_nodes"], d["best_links"])
            for d in map(json.loads, (run / "metrics.jsonl").read_text().splitlines())]


def test_a_tiny_run_from_the_prior_is_deterministic_and_resumes_bit_identically(tmp_path, monkeypatch):
    p = _spec(tmp_path)
    a = train.Trainer(p, tmp_path / "a", seed=4, threads=2, progress=False).run()
    b = train.Trainer(p, tmp_path / "b", seed=4, threads=1, progress=False).run()
    assert b.hash == a.hash and _lines(tmp_path / "b") == _lines(tmp_path / "a")
    assert [m["name"] for m in a.modules] == ["posing", "standing", "stepping"]

    # posing, standing, stepping's generation 0; killed in its generation 1
    run_killed(monkeypatch, lambda: train.Trainer(p, tmp_path / "d", seed=4, threads=2, progress=False), at_call=4)
    state = train.load_checkpoint(tmp_path / "d" / "checkpoint.pkl")
    assert state["current"]["module"] == "stepping" and state["current"]["generation"] == 1
    np.random.seed(12345)  # another process's NumPy state: the checkpoint's must win
    d = train.Trainer(None, tmp_path / "d", threads=2, progress=False).run(resume=True)
    assert d.hash == a.hash and _lines(tmp_path / "d") == _lines(tmp_path / "a")


STEP_MODULE = TINY.split("[[module]]\nname = \"stepping\"")[1]


@pytest.mark.parametrize("old, new, fragment", [
    ('"feet_forward", ', '', r"'step_prior' reads com_forward, vel_forward, feet_forward, bias, but the module's "
                             r"topology.inputs does not allow 'feet_forward'"),
    ('connect = "none", ', 'connect = "none", outputs = ["hip_r_flexion", "knee_l_flexion"], ',
     r"'step_prior' drives hip_r_flexion, knee_r_flexion, but the module's topology.outputs does not list 'knee_r_flexion'"),
    ('builds_on = ["standing"]\nstart', 'builds_on = ["posing"]\nstart',
     r"'step_prior' steps a standing body: the module must build on a module that balances .*; posing and below have none"),
    ('builds_on = ["standing"]\nstart', 'start', r"'step_prior' steps a standing body"),
])
def test_step_prior_refusals_name_file_and_key(tmp_path, old, new, fragment):
    text = TINY.replace("[[module]]\nname = \"stepping\"" + STEP_MODULE,
                        "[[module]]\nname = \"stepping\"" + STEP_MODULE.replace(old, new, 1))
    assert text != TINY
    p = _spec(tmp_path, text)
    with pytest.raises(specmod.SpecError, match=r"key 'module\[2\].start' " + fragment) as err:
        specmod.load(p)
    assert str(err.value).startswith(f"{p}: ") and "\n" not in str(err.value)


CMA = TINY.replace('start = "step_prior"\n', 'start = "step_prior"\noptimizer = "cma"\ncma = { population = 6 }\n')


def test_cma_takes_the_prior_as_its_mean_with_the_hidden_nodes_fixed(tmp_path, monkeypatch):
    """CMA-ES from step_prior: the mean is the prior's weights (the initial links' at 0), every
    sample has the prior's nodes and links, and the mean, merged, is add_step's network."""
    p = _spec(tmp_path, CMA.replace('connect = "none"', 'connect = ["tilt_forward"]'))
    base = train.Trainer(p, tmp_path / "base", seed=3, threads=2, progress=False, only=["standing"]).run()
    frozen = [(m, train.load_checkpoint(tmp_path / "base" / "checkpoint.pkl")["completed"][name]["genome"])
              for m, name in enumerate(["posing", "standing"])]
    hier = specmod.load(p)
    module = hier.module("stepping")
    t = train.Trainer(p, tmp_path / "unused", seed=3, threads=1, progress=False)
    t.spec = hier
    t.validate()  # the trainer's own links and allowed sources for the module
    links, allowed = t.links["stepping"]
    _, keys = optimizers.module_config(module, 2)
    outputs = [{"name": o["name"], "lo": o["lo"], "rest": o["rest"], "hi": o["hi"]} for o in base.outputs]
    start = step_prior.start(links, keys, 300_000, controller.default_inputs(contract.NINPUT), outputs,
                                   stepping.omega(DEFAULT_MODEL))
    search = optimizers.make(module, 6, links, allowed, start)
    assert search.links == list(start.weights) and len(search.links) == 27 + 8
    assert list(search.es.mean) == [start.weights[k] for k in search.links]
    made = stepping.add_step(base, DEFAULT_MODEL, builds_on="standing")
    input_keys, output_keys = search.gc.input_keys, search.gc.output_keys
    mean = network.merge(frozen + [(STEPPING, search._genome(0, search.es.mean))], input_keys, output_keys)
    rng = np.random.default_rng(17)
    for _ in range(10):
        x = rng.normal(0.0, 2.0, contract.NINPUT)
        x[contract.INPUT_NAMES.index("bias")] = 1.0
        assert list(runtime.net_eval(mean, x, 0xFFFFFFFF)) == network.evaluate(made.net, x)
    for _, g in search.genomes():
        assert optimizers.genome_size(g) == (2, 35) and set(start.hidden) <= set(g.nodes)
    assert optimizers.evaluations_per_generation(module, 6, 27) == 6
    assert optimizers.step_prior_links() == 8
    unset = CMA.replace("cma = { population = 6 }\n", "")
    assert optimizers.evaluations_per_generation(specmod.from_dict(tomllib.loads(unset), p).module("stepping"), 6, 27) \
        == 4 + int(3 * np.log(8))


def test_a_tiny_cma_run_from_the_prior_is_deterministic_and_resumes_bit_identically(tmp_path, monkeypatch):
    p = _spec(tmp_path, CMA)
    a = train.Trainer(p, tmp_path / "a", seed=4, threads=2, progress=False).run()
    assert train.Trainer(p, tmp_path / "b", seed=4, threads=1, progress=False).run().hash == a.hash
    step = a.modules[2]
    assert (step["optimizer"], step["hidden"], step["links"], step["evaluations"]) == ("cma", 2, 8, 24)
    # inside the CMA-ES stepping module, its generation 1
    run_killed(monkeypatch, lambda: train.Trainer(p, tmp_path / "d", seed=4, threads=2, progress=False), at_call=4)
    d = train.Trainer(None, tmp_path / "d", threads=2, progress=False).run(resume=True)
    assert d.hash == a.hash and _lines(tmp_path / "d") == _lines(tmp_path / "a")


def test_the_prior_start_weights_are_stepping_modules_own():
    """step_prior.start is stepping.module's numbers under the genome's keys, in its order."""
    inputs = controller.default_inputs(contract.NINPUT)
    ctl = controller.load(SPECS_DIR.parent / "trained" / "recovery" / "controller.json")
    keys = {name: -(k + 1) for k, name in enumerate(contract.INPUT_NAMES)}
    w = stepping.omega(DEFAULT_MODEL)
    start = step_prior.start([(keys["bias"], 3)], keys, 400_000, inputs, ctl.outputs, w)
    hidden, links = stepping.module(stepping.STEP, inputs, ctl.outputs, w)
    out = {o["name"]: k for k, o in enumerate(ctl.outputs)}
    want = [((keys["bias"], 3), 0.0)]
    want += [((keys[s] if isinstance(s, str) else 400_000 + s, 400_000 + j), x) for j, n in enumerate(hidden) for s, x in n.items()]
    want += [((400_000 + s, out[name]), x) for s, name, x in links]
    assert list(start.weights.items()) == want and start.hidden == (400_000, 400_001)


def test_the_recovery_step_spec_validates_on_recovery_s_modules():
    """recovery-step.toml: recovery.toml's posing, standing, recovery key for key, the stepping
    module from the prior on recovery, reaching on top; every module's task builds (not trained)."""
    mine, theirs = specmod.load("recovery-step"), specmod.load("recovery")
    assert [m.name for m in mine.modules] == ["posing", "standing", "recovery", "stepping", "reaching"]
    for name in ("posing", "standing", "recovery"):
        assert mine.module(name).raw == theirs.module(name).raw and mine.module(name).index == theirs.module(name).index
    step = mine.module("stepping")
    assert (step.start, step.builds_on, step.optimizer, step.initial_inputs) == ("step_prior", ["recovery"], "neat", [])
    assert mine.module("reaching").builds_on == ["stepping"]
    assert {k: v for k, v in mine.module("reaching").raw.items() if k != "builds_on"} == \
        {k: v for k, v in theirs.module("reaching").raw.items() if k != "builds_on"}
    assert step.perturb == theirs.module("recovery").perturb  # trained under recovery's pushes and draws


def test_initial_links_beside_the_prior_start_at_zero_and_change_no_output(tmp_path, monkeypatch):
    """With topology.connect links too, the first genome holds them at weight 0: the network has
    those links more than add_step's, and every output is the same to the bit."""
    text = TINY.replace('connect = "none"', 'connect = ["tilt_forward"]').replace("max_generations = 2\n", "")
    p = _spec(tmp_path, text)
    base = train.Trainer(p, tmp_path / "base", seed=3, threads=2, progress=False, only=["standing"]).run()
    seen = _spy(monkeypatch)
    train.Trainer(p, tmp_path / "full", seed=3, threads=2, progress=False).run()
    first = seen[(STEPPING, 0)][0]
    made = stepping.add_step(base, DEFAULT_MODEL, builds_on="standing")
    mine = first.link_module == STEPPING
    tilt = mine & (first.link_src == contract.INPUT_NAMES.index("tilt_forward"))
    assert tilt.sum() == 27 and np.all(first.link_w[tilt] == 0.0) and first.nlink == made.net.nlink + 27
    rng = np.random.default_rng(16)
    for _ in range(20):
        x = rng.normal(0.0, 2.0, contract.NINPUT)
        x[contract.INPUT_NAMES.index("bias")] = 1.0
        assert list(runtime.net_eval(first, x, 0xFFFFFFFF)) == network.evaluate(made.net, x)


def test_recovery_step_trains_recovery_s_three_modules_to_the_same_networks(tmp_path):
    """The same seed, a budget of one generation of 2: posing, standing and recovery of
    recovery-step.toml are recovery.toml's, link for link."""
    nets = []
    for name in ("recovery", "recovery-step"):
        ctl = train.Trainer(specmod.find(name), tmp_path / name, seed=1, threads=2, population=2, max_generations=1,
                            progress=False, only=["recovery"]).run()
        assert ctl.module_names == ["posing", "standing", "recovery"]
        nets.append(ctl.net)
    assert _same(*nets)


def test_below_modules_with_hidden_nodes_reorder_nodes_but_not_one_output_bit(tmp_path):
    """merge orders hidden nodes by module, add_step puts the prior's first: with a hidden node in
    standing the arrays differ in node order, every output is the same to the bit."""
    import copy
    import random

    p = _spec(tmp_path)
    base = train.Trainer(p, tmp_path / "base", seed=3, threads=2, progress=False, only=["standing"]).run()
    done = train.load_checkpoint(tmp_path / "base" / "checkpoint.pkl")["completed"]
    hier = specmod.load(p)
    t = train.Trainer(p, tmp_path / "unused", seed=3, threads=1, progress=False)
    t.spec = hier
    t.validate()
    config, keys = optimizers.module_config(hier.module("standing"), 2)
    standing = copy.deepcopy(done["standing"]["genome"])
    config.genome_config.node_indexer = iter(range(200_000, 200_010))
    from neat.innovation import InnovationTracker

    config.genome_config.innovation_tracker = InnovationTracker(10_000)
    random.seed(1)
    standing.mutate_add_node(config.genome_config)  # one hidden node in standing, module 1
    frozen = [(0, done["posing"]["genome"]), (1, standing)]
    gc = config.genome_config
    below = copy.deepcopy(base)
    below.net = network.merge(frozen, gc.input_keys, gc.output_keys)
    assert below.net.nhidden == 1
    made = stepping.add_step(below, DEFAULT_MODEL, builds_on="standing")
    links, allowed = t.links["stepping"]
    outputs = [{k: o[k] for k in ("name", "lo", "rest", "hi")} for o in base.outputs]
    start = step_prior.start(links, keys, 300_000, controller.default_inputs(contract.NINPUT), outputs,
                                   stepping.omega(DEFAULT_MODEL))
    first = optimizers.make(hier.module("stepping"), 6, links, allowed, start).genomes()[0][1]
    merged = network.merge(frozen + [(STEPPING, first)], gc.input_keys, gc.output_keys)
    assert merged.nhidden == 3 and not _same(merged, made.net)
    assert sorted(merged.link_w.tolist()) == sorted(made.net.link_w.tolist())
    rng = np.random.default_rng(18)
    for _ in range(20):
        x = rng.normal(0.0, 2.0, contract.NINPUT)
        x[contract.INPUT_NAMES.index("bias")] = 1.0
        assert list(runtime.net_eval(merged, x, 0xFFFFFFFF)) == network.evaluate(made.net, x)
