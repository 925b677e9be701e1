"""The optimizers a module can train with: one class each, `make` is the one place that chooses.

The trainer's loop (ontogeny.train.trainer) is the same for every optimizer: it asks for the genomes
of the current generation, evaluates them merged with the frozen modules through runtime_c's
batched episodes, and tells the optimizer their fitness, which makes the next generation. An
optimizer's whole state is `snapshot()`, the keys it adds to the checkpoint's `current`; built
again from it (with the `random` state restored, which the checkpoint also holds) it continues
bit for bit.

    NeatSearch   NEAT as the thesis ran it (ontogeny.train.neat_thesis): topology and weights, speciated
    CmaSearch    CMA-ES (the `cma` package, thesis 6.2) on the weights of the module's initial
                 topology, a fixed single-layer network; its genomes are ThesisGenomes, so they
                 merge into controller.json like any module

Both start from the module's start genome (`start` in the spec, ontogeny.train.seeds): NEAT seeds its
initial population with it (one genome exactly, the rest with NEAT's initial weight noise added;
a start with hidden nodes, step_prior, gives every genome those nodes and links), CMA-ES takes it
as its starting mean (with a start's hidden nodes fixed and their links' weights in the mean).
"""

from __future__ import annotations

import math
import random
from itertools import count

import numpy as np

from ontogeny.core import contract
from ontogeny.train import neat_config, seeds
from ontogeny.train.neat_thesis import ThesisGenome, ThesisParams, ThesisReproduction, ThesisSpeciesSet, indexer_next

NODE_ID_STRIDE = 100_000  # module k's hidden nodes are numbered from NODE_ID_STRIDE * (k + 1)


def module_config(module, population: int, threshold: float | None = None):
    """neat-python config for one module: the thesis's operators and its initial topology."""
    config = neat_config.make_config(
        {"NEAT": {"pop_size": population}, "DefaultGenome": {"num_inputs": module.ninput},
         "DefaultSpeciesSet": {"compatibility_threshold": threshold if threshold is not None else ThesisParams(module.neat).compat_threshold}},
        genome_type=ThesisGenome, reproduction_type=ThesisReproduction, species_set_type=ThesisSpeciesSet,
    )
    gc = config.genome_config
    gc.thesis = ThesisParams(module.neat)
    inputs = {name: key for name, key in zip(contract.INPUT_NAMES, gc.input_keys)}
    return config, inputs


def genome_size(genome) -> tuple[int, int]:
    """(hidden nodes, enabled links) of a module genome."""
    hidden = sum(1 for k in genome.nodes if k >= NODE_ID_STRIDE)
    return hidden, sum(1 for cg in genome.connections.values() if cg.enabled)


class NeatSearch:
    """NEAT (ontogeny.train.neat_thesis) over a population of `pop_size` genomes."""

    name = "neat"

    def __init__(self, module, pop_size: int, links: list, allowed_sources: list, start_weights: dict | None,
                 snapshot: dict | None = None):
        from neat.reporting import ReporterSet

        self.pop_size = pop_size
        config, _ = module_config(module, pop_size, snapshot["compat"] if snapshot else None)
        gc = config.genome_config
        gc.initial_links = list(links)
        gc.allowed_sources = list(allowed_sources)
        start = seeds.as_start(start_weights)
        gc.start_weights, gc.start_hidden = dict(start.weights), tuple(start.hidden)
        reporters = ReporterSet()
        stagnation = config.stagnation_type(config.stagnation_config, reporters)
        self.repro = config.reproduction_type(config.reproduction_config, reporters, stagnation)
        self.config, self.gc = config, gc
        if snapshot is None:
            # new nodes are numbered after the start's own (ontogeny.train.seeds.Start: its hidden keys)
            gc.node_indexer = count(max(start.hidden, default=NODE_ID_STRIDE * (module.index + 1) - 1) + 1)
            self.population = self.repro.create_new(config.genome_type, gc, pop_size)
            if start.weights:  # the start genome itself, exactly, as the first genome
                first = self.population[min(self.population)]
                for key, cg in first.connections.items():
                    cg.weight = gc.start_weights.get(key, cg.weight)
            self.species = config.species_set_type(config.species_set_config, reporters)
            self.species.speciate(config, self.population, 0)
        else:
            gc.node_indexer = count(snapshot["node_next"])
            self.repro.genome_indexer = count(snapshot["genome_next"])
            self.repro.innovation_tracker = snapshot["tracker"]
            gc.innovation_tracker = snapshot["tracker"]
            self.population, self.species = snapshot["population"], snapshot["species"]
            self.species.species_set_config = config.species_set_config
            self.species.species_set_config.compatibility_threshold = snapshot["compat"]
            self.species.reporters = reporters

    def genomes(self) -> list:
        return [(g, self.population[g]) for g in self.population]

    def tell(self, fitness: list, generation: int) -> None:
        for (gid, genome), f in zip(self.genomes(), fitness):
            genome.fitness = float(f)
        self.population = self.repro.reproduce(self.config, self.species, self.pop_size, generation)
        self.species.speciate(self.config, self.population, generation + 1)

    def metrics(self) -> dict:
        return {"species": len(self.species.species),
                "compat_threshold": self.species.species_set_config.compatibility_threshold}

    def snapshot(self) -> dict:
        node_next, self.gc.node_indexer = indexer_next(self.gc.node_indexer)
        genome_next, self.repro.genome_indexer = indexer_next(self.repro.genome_indexer)
        return {"population": self.population, "species": self.species, "node_next": node_next,
                "genome_next": genome_next, "tracker": self.repro.innovation_tracker,
                "compat": self.species.species_set_config.compatibility_threshold}


class CmaSearch:
    """CMA-ES on the weights of the module's initial links: one genome per sample, the topology
    fixed (no hidden nodes, or a start's, step_prior's, whose links' weights it evolves too). Its
    Gaussian draws come from its own NumPy generator, seeded from the run's `random` stream, so
    nothing else's NumPy use can change it. The snapshot is plain data (that seed and every
    generation's fitness): built from it, CMA-ES replays its generations (no episodes, only its
    own arithmetic) and stands where it stood, bit for bit."""

    name = "cma"

    def __init__(self, module, pop_size: int | None, links: list, allowed_sources: list, start_weights: dict | None,
                 snapshot: dict | None = None):
        import cma

        start = seeds.as_start(start_weights)
        config, _ = module_config(module, 2)
        self.gc = config.genome_config
        # a start with hidden nodes (step_prior) fixes them and its links: CMA-ES evolves every
        # weight, the initial links' and the start's, in the order NEAT's genome makes them
        self.hidden = tuple(start.hidden)
        initial = set(links)
        self.links = list(links) + ([k for k in start.weights if k not in initial] if self.hidden else [])
        x0 = [float(start.weights.get(key, 0.0)) for key in self.links]
        self.seed = snapshot["cma_seed"] if snapshot else random.randrange(1, 2**31 - 1)
        self.rng = np.random.RandomState(self.seed)
        opts = {"randn": self.rng.randn, "seed": float("nan"), "verbose": -10, "verb_log": 0, "verb_disp": 0,
                "tolfun": 0.0, "tolflatfitness": 10**9, "tolx": 0.0, "tolstagnation": 10**9, "maxiter": 10**9}
        if pop_size is not None:
            opts["popsize"] = pop_size
        self.es = cma.CMAEvolutionStrategy(x0, module.cma["sigma0"], opts)
        self.history: list = []  # every told generation's fitness
        self.samples = self.es.ask()
        for fitness in (snapshot["cma_fitness"] if snapshot else []):
            self._tell(fitness)
        self._genomes = self._make_genomes()

    @property
    def pop_size(self) -> int:
        return self.es.popsize

    def _genome(self, gid: int, x) -> ThesisGenome:
        g = ThesisGenome(gid)
        # genes set, not drawn: neat-python's create_node and add_connection consume `random`
        for key in list(self.gc.output_keys) + list(self.hidden):
            node = self.gc.node_gene_type(key)
            node.bias, node.response, node.time_constant = 0.0, 1.0, 1.0
            node.activation, node.aggregation = self.gc.activation_default, self.gc.aggregation_default
            g.nodes[key] = node
        for innovation, ((i, o), w) in enumerate(zip(self.links, x)):
            link = self.gc.connection_gene_type((i, o), innovation=innovation)
            link.weight, link.enabled = float(w), True
            g.connections[(i, o)] = link
        return g

    def _make_genomes(self) -> list:
        first = 1 + len(self.history) * len(self.samples)  # genome ids count on across generations
        return [(first + k, self._genome(first + k, x)) for k, x in enumerate(self.samples)]

    def _tell(self, fitness: list) -> None:
        fitness = [float(f) for f in fitness]
        self.es.tell(self.samples, [-f for f in fitness])  # CMA-ES minimises
        self.history.append(fitness)
        self.samples = self.es.ask()

    def genomes(self) -> list:
        return self._genomes

    def tell(self, fitness: list, generation: int) -> None:
        self._tell(fitness)
        self._genomes = self._make_genomes()

    def metrics(self) -> dict:
        return {"species": 1, "compat_threshold": None, "sigma": float(self.es.sigma)}  # one search distribution

    def snapshot(self) -> dict:
        return {"cma_seed": self.seed, "cma_fitness": [list(f) for f in self.history]}


OPTIMIZERS = {"neat": NeatSearch, "cma": CmaSearch}


def evaluations_per_generation(module, population: int, n_outputs: int) -> int:
    """Genomes one generation of MODULE evaluates: NEAT's population, or CMA-ES's own
    (`cma.population`, else the cma package's default 4 + 3 ln N for its N initial link weights)."""
    if module.optimizer != "cma":
        return population
    if module.cma["population"]:
        return module.cma["population"]
    n = len(module.initial_inputs) * len(module.initial_outputs or range(n_outputs))
    if module.start == "step_prior":  # the prior's own links are weights too
        n += step_prior_links()
    return 4 + int(3 * math.log(n))


def step_prior_links() -> int:
    """How many links ontogeny.train.step_prior's module makes (its structure; the numbers do not matter)."""
    from ontogeny.core import controller
    from ontogeny.train import step_prior

    outputs = [{"name": name, "lo": -1.0, "rest": 0.0, "hi": 1.0} for name in step_prior.WRITES]
    hidden, links = step_prior.module(step_prior.STEP, controller.default_inputs(contract.NINPUT), outputs, 1.0)
    return sum(len(node) for node in hidden) + len(links)


def make(module, pop_size, links, allowed_sources, start_weights=None, snapshot=None):
    """The module's optimizer (spec key `optimizer`), new or from its checkpointed snapshot."""
    return OPTIMIZERS[module.optimizer](module, pop_size, links, allowed_sources, start_weights, snapshot)

