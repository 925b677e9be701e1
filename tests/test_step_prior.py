"""`start = "step_prior"`: a NEAT module that starts from ontogeny.stepping's hand-made stepping
module, hidden nodes included. Generation 0's first genome, merged, is exactly the network
stepping.add_step builds (Python reference and C interpreter); the rest of the population carries
the same nodes and links around it; the spec refuses what the prior cannot run on; a tiny real
run is deterministic and resumes bit for bit (README "A stepping prior")."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from ontogeny import contract, controller, network, optimizers, perturb, runtime, seeds, stepping, train
from ontogeny import spec as specmod
from ontogeny.paths import DEFAULT_MODEL, SPECS_DIR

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

    made = stepping.add_step(base, DEFAULT_MODEL, builds_on="standing")  # the prior as ontogeny.stepping makes it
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

    calls, real = {"n": 0}, runtime.Simulator.evaluate

    def dying(self, task, nets, *args, **kw):
        calls["n"] += bool(nets)  # generations, not the trainer's task checks (no episodes)
        if calls["n"] == 4:  # posing, standing, stepping's generation 0; killed in its generation 1
            raise KeyboardInterrupt
        return real(self, task, nets, *args, **kw)

    monkeypatch.setattr(runtime.Simulator, "evaluate", dying)
    with pytest.raises(KeyboardInterrupt):
        train.Trainer(p, tmp_path / "d", seed=4, threads=2, progress=False).run()
    monkeypatch.setattr(runtime.Simulator, "evaluate", real)
    state = train.load_checkpoint(tmp_path / "d" / "checkpoint.pkl")
    assert state["current"]["module"] == "stepping" and state["current"]["generation"] == 1
    np.random.seed(12345)  # another process's NumPy state: the checkpoint's must win
    d = train.Trainer(None, tmp_path / "d", threads=2, progress=False).run(resume=True)
    assert d.hash == a.hash and _lines(tmp_path / "d") == _lines(tmp_path / "a")


STEP_MODULE = TINY.split("[[module]]\nname = \"stepping\"")[1]


@pytest.mark.parametrize("old, new, fragment", [
    ('start = "step_prior"\n', 'start = "step_prior"\noptimizer = "cma"\n',
     r"'step_prior' starts with hidden nodes, which only NEAT grows; CMA-ES .* cannot hold them"),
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


def test_cma_refuses_a_start_with_hidden_nodes_in_one_line():
    hier = specmod.from_dict(tomllib.loads(TINY), "step.toml")
    module = hier.module("stepping")
    start = seeds.Start(weights={(-1, 100_000 * 3): 1.0}, hidden=(100_000 * 3,))
    with pytest.raises(ValueError, match=r"module 'stepping': CMA-ES evolves a fixed single-layer topology; its start "
                                         r"cannot have hidden nodes \(1 given\)"):
        optimizers.CmaSearch(module, 6, [], [], start)


def test_the_prior_start_weights_are_stepping_modules_own():
    """seeds.step_prior_start is stepping.module's numbers under the genome's keys, in its order."""
    inputs = controller.default_inputs(contract.NINPUT)
    ctl = controller.load(SPECS_DIR.parent / "trained" / "recovery" / "controller.json")
    keys = {name: -(k + 1) for k, name in enumerate(contract.INPUT_NAMES)}
    w = stepping.omega(DEFAULT_MODEL)
    start = seeds.step_prior_start([(keys["bias"], 3)], keys, 400_000, inputs, ctl.outputs, w)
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
