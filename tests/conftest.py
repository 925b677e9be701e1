import os
import subprocess

import pytest

from ontogeny.core import model, network, runtime
from ontogeny.train import neat_config

# Under pytest-xdist (`make test` runs two workers) each worker builds the harness into a folder
# of its own: harness.build caches by a hash of its inputs but takes no lock, so two workers
# building the same controller into one folder would compile over each other's objects. The
# environment variable reaches the CLI's subprocesses too. A run without xdist keeps build/.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER:
    _BASE = os.environ.get("ONTOGENY_BUILD_DIR") or os.path.join(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__))), "build")
    if os.path.basename(_BASE) != f"xdist-{_WORKER}":
        os.environ["ONTOGENY_BUILD_DIR"] = os.path.join(_BASE, f"xdist-{_WORKER}")

CC = os.environ.get("CC", "cc")
# what the generated C must compile clean under, with the floating point the bit-for-bit checks need
C99 = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-ffp-contract=off", "-O2"]


def sh(cmd, cwd=None, env=None, timeout=600):
    """Run cmd (a list; paths fine); its stdout, or an AssertionError with the command and the
    tails of its output."""
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, cmd))} -> {r.returncode}\n{r.stdout[-4000:]}\n{r.stderr[-4000:]}")
    return r.stdout


def assert_same_outputs(net, ref, masks, seed=15, bias_input=None, ref_masks=None):
    """net under each of `masks` gives ref's outputs (under ref_masks, default the same masks) to
    the bit, on 20 random input vectors (bias input at 1), in the Python reference and the C
    interpreter: what an appended module must leave untouched."""
    import numpy as np

    from ontogeny.core import contract

    bias = contract.INPUT_NAMES.index("bias") if bias_input is None else bias_input
    rng = np.random.default_rng(seed)
    for _ in range(20):
        x = rng.normal(0.0, 2.0, contract.NINPUT)
        x[bias] = 1.0
        for mask, ref_mask in zip(masks, ref_masks or masks):
            want = network.evaluate(ref, x, ref_mask)
            assert network.evaluate(net, x, mask) == want
            assert list(runtime.net_eval(net, x, mask)) == want  # the C interpreter too


def run_killed(monkeypatch, make_trainer, at_call, every_call=False):
    """make_trainer().run() killed by a KeyboardInterrupt at Simulator.evaluate's at_call-th call,
    as a killed training is: counting the calls that evaluate genomes (not the trainer's task
    checks, which pass none), or with every_call every call; evaluate is restored after."""
    calls = {"n": 0}
    real = runtime.Simulator.evaluate

    def dying(self, *args, **kw):
        nets = args[1] if len(args) > 1 else kw.get("nets")
        calls["n"] += bool(every_call or nets)
        if calls["n"] == at_call:
            raise KeyboardInterrupt
        return real(self, *args, **kw)

    monkeypatch.setattr(runtime.Simulator, "evaluate", dying)
    try:
        with pytest.raises(KeyboardInterrupt):
            make_trainer().run()
    finally:
        monkeypatch.setattr(runtime.Simulator, "evaluate", real)


@pytest.fixture(scope="session")
def sim():
    return runtime.Simulator()

@pytest.fixture(scope="session")
def dof_names():
    return [d.name for d in model.describe(model.load()).dofs]

def random_genome(config, rng_seed, mutations=30):
    """A neat-python genome grown by its own mutation operators (hidden nodes, links, weights)."""
    return neat_config.grown_genome(config, rng_seed, mutations)

@pytest.fixture(scope="session")
def growth_config():
    """A config that grows topology quickly, for random test genomes."""
    return neat_config.make_config({"DefaultGenome": {
        "initial_connection": "partial_direct 0.5", "node_add_prob": 0.5, "conn_add_prob": 0.8,
        "weight_init_stdev": 1.0, "weight_mutate_power": 0.5, "enabled_mutate_rate": 0.05,
    }})

def merged(config, genomes):
    gc = config.genome_config
    return network.merge(list(enumerate(genomes)), gc.input_keys, gc.output_keys)

def sample_controller(config, seeds=(11, 12, 13), names=("posing", "standing", "reaching")):
    """A controller.json-ready Controller from random module genomes (no training needed)."""
    from ontogeny.core import contract, controller, model

    info = model.describe(model.load())
    genomes = [random_genome(config, s) for s in seeds]
    net = merged(config, genomes)
    modules = [{"name": n, "index": i, "depends_on": list(names[:i])} for i, n in enumerate(names[: len(seeds)])]
    return controller.build(
        net, modules, [d.name for d in info.dofs], [d.lo for d in info.dofs],
        [0.0] * len(info.dofs), [d.hi for d in info.dofs], [contract.default_kp(d.name) for d in info.dofs],
    )

@pytest.fixture
def sample_controller_path(tmp_path, growth_config):
    from ontogeny.core import controller

    path = tmp_path / "controller.json"
    controller.save(sample_controller(growth_config), path)
    return path


# `make test` runs pytest-xdist with --dist loadfile: each test module goes to one worker whole,
# so its module- and session-scoped fixtures (a training, a wheel, a Bullet build, a local Ray)
# are made once, and tests that read what an earlier one of their module left (test_fuzz_spec)
# see it. The modules that take longest start first (with --no-loadscope-reorder the queue is in
# collection order), so neither worker is left running one of them alone at the end. CPU seconds
# on a 2-core AMD EPYC: the sweeps about 60 in pytest and as much again in Ray's workers,
# reflex-train, the fuzzers, the Bullet builds and the trainer's tests 60-120 each. A module
# missing here runs after these, in file order.
SLOW_FIRST = ("test_sweep", "test_reflex_train", "test_fuzz_controller", "test_bullet", "test_fuzz_spec", "test_train",
              "test_generator", "test_contract", "test_adapter_muscles", "test_trained", "test_install", "test_report",
              "test_robustness", "test_harness", "test_reflex", "test_motor_layer")


def _slow_rank(item) -> int:
    module = item.nodeid.split("::")[0].rsplit("/", 1)[-1].removesuffix(".py")
    return SLOW_FIRST.index(module) if module in SLOW_FIRST else len(SLOW_FIRST)


def pytest_collection_modifyitems(config, items):
    if os.environ.get("PYTEST_XDIST_WORKER"):
        items.sort(key=_slow_rank)  # stable: a module's tests keep their order
