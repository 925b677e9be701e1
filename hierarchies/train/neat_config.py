"""neat-python configuration for one control module.

neat-python reads its configuration from an INI file; this writes one from a dict of
parameters (DEFAULTS below, overridden per module) into a temporary file and loads it.
The steepened sigmoid of Eq. 2.1 (ontogeny.core.contract.sigmoid, a module-level function
so that genomes pickle) is registered as 'steep_sigmoid'. Node biases are fixed at 0 and
responses at 1, as in the original NEAT, where the bias is an input node.
"""

from __future__ import annotations

import os
import tempfile

import neat

from ontogeny.core import contract

DEFAULTS = {
    "NEAT": {
        "fitness_criterion": "max",
        "fitness_threshold": 1e9,
        "no_fitness_termination": True,
        "pop_size": 512,
        "reset_on_extinction": False,
    },
    "DefaultGenome": {
        "activation_default": "steep_sigmoid",
        "activation_mutate_rate": 0.0,
        "activation_options": "steep_sigmoid",
        "aggregation_default": "sum",
        "aggregation_mutate_rate": 0.0,
        "aggregation_options": "sum",
        "bias_init_mean": 0.0,
        "bias_init_stdev": 0.0,
        "bias_init_type": "gaussian",
        "bias_max_value": 0.0,
        "bias_min_value": 0.0,
        "bias_mutate_power": 0.0,
        "bias_mutate_rate": 0.0,
        "bias_replace_rate": 0.0,
        "response_init_mean": 1.0,
        "response_init_stdev": 0.0,
        "response_init_type": "gaussian",
        "response_max_value": 1.0,
        "response_min_value": 1.0,
        "response_mutate_power": 0.0,
        "response_mutate_rate": 0.0,
        "response_replace_rate": 0.0,
        "compatibility_disjoint_coefficient": 1.0,
        "compatibility_weight_coefficient": 0.4,
        "conn_add_prob": 0.05,
        "conn_delete_prob": 0.0,
        "enabled_default": True,
        "enabled_mutate_rate": 0.001,
        "enabled_rate_to_true_add": 0.0,
        "enabled_rate_to_false_add": 0.0,
        "feed_forward": True,
        "initial_connection": "unconnected",
        "node_add_prob": 0.03,
        "node_delete_prob": 0.0,
        "num_hidden": 0,
        "num_inputs": contract.NINPUT_THESIS,  # a hierarchy reading the recovery inputs overrides it
        "num_outputs": 27,
        "single_structural_mutation": False,
        "structural_mutation_surer": "default",
        "weight_init_mean": 0.0,
        "weight_init_stdev": 0.05,
        "weight_init_type": "gaussian",
        "weight_max_value": 30.0,
        "weight_min_value": -30.0,
        "weight_mutate_power": 0.05,
        "weight_mutate_rate": 0.9,
        "weight_replace_rate": 0.0,
    },
    "DefaultSpeciesSet": {"compatibility_threshold": 3.0},
    "DefaultStagnation": {"species_fitness_func": "max", "max_stagnation": 32, "species_elitism": 1},
    "DefaultReproduction": {"elitism": 1, "survival_threshold": 0.2, "min_species_size": 1},
}


def _ini(sections: dict) -> str:
    lines = []
    for section, params in sections.items():
        lines.append(f"[{section}]")
        for key, value in params.items():
            if isinstance(value, bool):
                value = "True" if value else "False"
            lines.append(f"{key} = {value}")
        lines.append("")
    return "\n".join(lines)


def make_config(overrides: dict | None = None, genome_type=neat.DefaultGenome,
                reproduction_type=neat.DefaultReproduction, species_set_type=neat.DefaultSpeciesSet,
                stagnation_type=neat.DefaultStagnation) -> neat.Config:
    """A neat.Config from DEFAULTS with {section: {key: value}} overrides."""
    sections = {name: dict(params) for name, params in DEFAULTS.items()}
    for section, params in (overrides or {}).items():
        sections.setdefault(section, {}).update(params)
    # neat-python reads each class's section under the class's own name
    rename = {"DefaultGenome": genome_type.__name__, "DefaultReproduction": reproduction_type.__name__,
              "DefaultSpeciesSet": species_set_type.__name__, "DefaultStagnation": stagnation_type.__name__}
    sections = {rename.get(name, name): params for name, params in sections.items()}
    fd, path = tempfile.mkstemp(suffix=".ini", prefix="ontogeny-neat-")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(_ini(sections))
        config = neat.Config(genome_type, reproduction_type, species_set_type, stagnation_type, path)
    finally:
        os.unlink(path)
    config.genome_config.add_activation("steep_sigmoid", contract.sigmoid)
    return config


def grown_genome(config: neat.Config, seed: int, mutations: int = 30):
    """A genome grown by the config's own mutation operators from `seed` (hidden nodes, links,
    weights): random networks for tests and benchmarks. Seeds `random`."""
    import random

    from neat.innovation import InnovationTracker

    random.seed(seed)
    if config.genome_config.innovation_tracker is None:
        config.genome_config.innovation_tracker = InnovationTracker()
    genome = config.genome_type(seed)
    genome.configure_new(config.genome_config)
    for _ in range(mutations):
        genome.mutate(config.genome_config)
    return genome
