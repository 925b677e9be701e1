import pytest

from ontogeny import model, neat_config, network, runtime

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
    from ontogeny import contract, controller, model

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
    from ontogeny import controller

    path = tmp_path / "controller.json"
    controller.save(sample_controller(growth_config), path)
    return path
