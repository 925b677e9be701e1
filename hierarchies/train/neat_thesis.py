"""NEAT as the thesis ran it (Table A.3), on top of neat-python 2.0.

neat-python supplies the genes, genomes, innovation numbers, the speciation loop and the
spawn arithmetic; the classes here replace the parts where it differs from the original
C++ NEAT that the thesis used. Mapping of Table A.3:

| Table A.3                     | value (exp / baseline) | here                                            |
|-------------------------------|------------------------|-------------------------------------------------|
| weigh mut power               | 0.5                    | `weight_mutate_power` 0.1 (Gaussian sigma), retuned: our inputs are scaled to ~1 and 0.5 throws the steep sigmoid from limit to limit; new links start at `weight_init_stdev` 0.05, mid-sigmoid |
| mutate link weights prob      | 0.9                    | `mutate_link_weights_prob`: per offspring; then each link is perturbed with `weight_mutate_rate` 0.3 (perturbing all of a module's links at once was slower to converge on posing: 0.45 vs 0.55 of max after 40 generations) |
| mutate add node prob          | 0.03 / 0.003           | `add_node_prob`  (structural mutations exclude weight mutation, as in C++ NEAT) |
| mutate add link prob          | 0.05 / 0.005           | `add_link_prob`, with `newlink_tries` = 20 tries to find a new link |
| mutate toggle enable prob     | 0.001                  | `toggle_enable_prob`                            |
| mutate gene reenable prob     | 0.0001                 | `reenable_prob`                                 |
| mutate only prob              | 0.25                   | `mutate_only_prob`: offspring cloned from one parent, then mutated (neat-python always mates) |
| mate only prob                | 0.2                    | `mate_only_prob`: mated offspring left unmutated |
| interspecies mate rate        | 0.005                  | `interspecies_mate_rate`: second parent from another species (neat-python has none) |
| mate multipoint prob          | 0.6                    | `mate_multipoint_prob`: matching genes from either parent |
| mate multipoint avg prob      | 0.4                    | `mate_multipoint_avg_prob`: matching genes' weights averaged (neat-python has none) |
| mate singlepoint prob         | 0.0                    | not implemented (probability 0)                 |
| disjoint / excess coeff       | 1.0 / 1.0              | `compat_disjoint`, `compat_excess`: NEAT's own distance by innovation number |
| mutdiff coeff                 | 0.4                    | `compat_weight`: mean weight difference of matching genes |
| normalize                     | 1 / 0                  | `normalize`: divide gene counts by the larger genome's size |
| compat thresh                 | 3.0                    | `compat_threshold`, the start; steered each generation toward `target_species` by a factor 1 + `compat_step` (neat-python's distance has another scale, and a fixed 3.0 gives one species), never above the largest distance measured, within [`compat_threshold_min`, `compat_threshold_max`] |
| survival thresh               | 0.20                   | `survival_threshold`                            |
| (speciation, offspring)       | C++ NEAT               | `ThesisSpeciesSet`: a genome joins the first species, oldest first, whose representative (last generation's champion) is within the threshold, else founds one; a species left without members ends. `spawn_counts`: offspring in proportion to species' mean fitness (shifted and scaled to the population's range), rounded to whole genomes; a species whose share rounds to zero ends; the champion's species keeps at least one, and every species with offspring keeps its best (`elitism`) |
| dropoff age                   | 32 / 64                | `dropoff_age`: a species not improved for that long has its share multiplied by 0.01 (C++ NEAT) unless it holds the population's best genome; its share then rounds to no offspring and it ends |
| (population stagnation)       | C++ NEAT: delta coding | `delta_coding`: when the population's best has not improved for `dropoff_age` + 5 generations, the two best species get half the offspring each, all of them mutated copies of their champions, and every other species ends (C++ NEAT's `Population::epoch`); the count then starts again |
| age significance              | 1.0                    | no youth bonus                                  |
| pop size                      | 512                    | `population` in the spec                        |
| recur prob, traits            | 0                      | feed-forward only; no traits                    |

Also fixed: neat-python's crossover inherits `enabled` from a random parent and then
disables with 0.75, so a gene disabled in one parent ends up disabled 87.5 % of the time;
here it is exactly `disable_on_crossover` (0.75).

Every random draw goes through the `random` module, as neat-python's do, so one
`random.seed` makes a run reproducible and `random.getstate()` is all a checkpoint needs.
"""

from __future__ import annotations

import math
import random
from itertools import count

import neat
from neat.graphs import creates_cycle
from neat.config import ConfigParameter, DefaultClassConfig
from neat.math_util import mean
from neat.species import Species

THESIS_PARAMS = {  # Table A.3, experimental column, with the documented retuning
    "weight_init_stdev": 0.05,
    "weight_mutate_power": 0.1,
    "weight_max": 30.0,
    "mutate_link_weights_prob": 0.9,
    "weight_mutate_rate": 0.3,
    "weight_mutate_decades": 0.0,  # > 0: each sigma drawn log-uniformly over that many decades below the power
    "add_node_prob": 0.03,
    "add_link_prob": 0.05,
    "newlink_tries": 20,
    "toggle_enable_prob": 0.001,
    "reenable_prob": 0.0001,
    "mutate_only_prob": 0.25,
    "mate_only_prob": 0.2,
    "interspecies_mate_rate": 0.005,
    "mate_multipoint_prob": 0.6,
    "mate_multipoint_avg_prob": 0.4,
    "disable_on_crossover": 0.75,
    "compat_disjoint": 1.0,
    "compat_excess": 1.0,
    "compat_weight": 0.4,
    "normalize": True,
    "compat_threshold": 3.0,
    "target_species": 8,
    "compat_step": 0.3,
    "compat_threshold_min": 1e-4,
    "compat_threshold_max": 100.0,
    "survival_threshold": 0.2,
    "dropoff_age": 32,
    "delta_coding": True,
    "elitism": 1,
}
BASELINE_OVERRIDES = {"add_node_prob": 0.003, "add_link_prob": 0.005, "dropoff_age": 64, "normalize": False}
# The range each parameter may take in a spec (type: THESIS_PARAMS's); probabilities in [0, 1].
# Upper bounds keep every product finite (weights, distances, the adapted threshold).
PARAM_RANGES = {
    "weight_init_stdev": (0.0, 1e3), "weight_mutate_power": (0.0, 1e3), "weight_max": (1e-6, 1e6),
    "mutate_link_weights_prob": (0.0, 1.0), "weight_mutate_rate": (0.0, 1.0), "weight_mutate_decades": (0.0, 100.0),
    "add_node_prob": (0.0, 1.0), "add_link_prob": (0.0, 1.0), "newlink_tries": (0, 10_000),
    "toggle_enable_prob": (0.0, 1.0), "reenable_prob": (0.0, 1.0), "mutate_only_prob": (0.0, 1.0),
    "mate_only_prob": (0.0, 1.0), "interspecies_mate_rate": (0.0, 1.0), "mate_multipoint_prob": (0.0, 1.0),
    "mate_multipoint_avg_prob": (0.0, 1.0), "disable_on_crossover": (0.0, 1.0),
    "compat_disjoint": (0.0, 1e6), "compat_excess": (0.0, 1e6), "compat_weight": (0.0, 1e6), "normalize": None,
    "compat_threshold": (1e-3, 1e6), "target_species": (1, 100_000), "compat_step": (0.0, 1.0),
    "compat_threshold_min": (1e-12, 1e6), "compat_threshold_max": (1e-12, 1e6),
    "survival_threshold": (0.0, 1.0), "dropoff_age": (0, 2**31 - 1), "delta_coding": None, "elitism": (0, 100_000),
}
assert PARAM_RANGES.keys() == THESIS_PARAMS.keys()


class ThesisParams:
    """Holder for THESIS_PARAMS-style values, attached to the genome config as `thesis`."""

    def __init__(self, values: dict):
        unknown = set(values) - set(THESIS_PARAMS)
        if unknown:
            raise KeyError(f"unknown NEAT parameter {sorted(unknown)[0]!r}")
        merged = dict(THESIS_PARAMS)
        merged.update(values)
        self.__dict__.update(merged)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in THESIS_PARAMS}


class ThesisGenome(neat.DefaultGenome):
    """A module's genome: NEAT's operators as the thesis used them.

    The config carries `thesis` (ThesisParams) and `initial_links`, the (input, output) key
    pairs a new genome starts with (the module's initial topology), and optionally
    `start_weights`, an analytic start genome's weights that new links are drawn around, and
    `start_hidden`, its hidden node keys (ontogeny.train.seeds.Start): every new genome has those
    nodes and the start's links into and out of them, after its initial links.
    """

    def configure_new(self, config):
        for key in config.output_keys:
            self.nodes[key] = self.create_node(config, key)
        for key in getattr(config, "start_hidden", ()):
            self.nodes[key] = self.create_node(config, key)
        start = getattr(config, "start_weights", None) or {}  # an analytic start genome (ontogeny.train.seeds)
        initial = list(getattr(config, "initial_links", ()))
        for i, o in initial:
            innovation = config.innovation_tracker.get_innovation_number(i, o, "initial_connection")
            w = start.get((i, o), 0.0) + random.gauss(0.0, config.thesis.weight_init_stdev)
            self.add_connection(config, i, o, w, True, innovation)
        if getattr(config, "start_hidden", ()):  # the start's own links, the same innovations in every genome
            initial = set(initial)
            for (i, o), w0 in start.items():
                if (i, o) not in initial:
                    innovation = config.innovation_tracker.get_innovation_number(i, o, "start_link")
                    self.add_connection(config, i, o, w0 + random.gauss(0.0, config.thesis.weight_init_stdev), True, innovation)

    # --- crossover ------------------------------------------------------------------------
    def configure_crossover(self, genome1, genome2, config, average: bool = False):
        """Multipoint crossover by innovation number; `average` blends matching weights.
        Disjoint and excess genes come from the fitter parent (genome1 on a tie)."""
        if genome1 is genome2:  # a clone (mutate-only offspring): copy exactly
            self.connections = {k: cg.copy() for k, cg in genome1.connections.items()}
            self.nodes = {k: ng.copy() for k, ng in genome1.nodes.items()}
            return
        if genome2.fitness > genome1.fitness:
            genome1, genome2 = genome2, genome1
        p = config.thesis
        other = {cg.innovation: cg for cg in genome2.connections.values()}
        for cg1 in genome1.connections.values():
            cg2 = other.get(cg1.innovation)
            gene = cg1.copy()
            if cg2 is not None and cg2.key == cg1.key:
                if average:
                    gene.weight = 0.5 * (cg1.weight + cg2.weight)
                elif random.random() < 0.5:
                    gene.weight = cg2.weight
                if not cg1.enabled or not cg2.enabled:
                    gene.enabled = random.random() >= p.disable_on_crossover
                else:
                    gene.enabled = True
            self.connections[gene.key] = gene
        for key, ng in genome1.nodes.items():
            self.nodes[key] = ng.copy()
        # a link can only exist between nodes the child has
        for key in [k for k in self.connections if (k[0] >= 0 and k[0] not in self.nodes) or k[1] not in self.nodes]:
            del self.connections[key]

    # --- mutation -------------------------------------------------------------------------
    def mutate(self, config):
        """C++ NEAT's order: a structural mutation, or else the non-structural ones."""
        p = config.thesis
        if random.random() < p.add_node_prob:
            self.mutate_add_node(config)
        elif random.random() < p.add_link_prob:
            self.mutate_add_link(config)
        else:
            if random.random() < p.mutate_link_weights_prob:
                for cg in self.connections.values():
                    if random.random() < p.weight_mutate_rate:
                        sigma = p.weight_mutate_power * 10.0 ** (-p.weight_mutate_decades * random.random())
                        cg.weight = max(-p.weight_max, min(p.weight_max, cg.weight + random.gauss(0.0, sigma)))
            if self.connections and random.random() < p.toggle_enable_prob:
                cg = random.choice(list(self.connections.values()))
                cg.enabled = not cg.enabled
            if random.random() < p.reenable_prob:
                for cg in self.connections.values():
                    if not cg.enabled:
                        cg.enabled = True
                        break

    def mutate_add_node(self, config):
        """Split a random enabled link (neat-python's split, restricted to enabled links)."""
        enabled = [cg for cg in self.connections.values() if cg.enabled]
        if not enabled:
            return
        cg = random.choice(enabled)
        new = config.get_new_node_key(self.nodes)
        self.nodes[new] = self.create_node(config, new)
        cg.enabled = False
        i, o = cg.key
        tracker = config.innovation_tracker
        self.add_connection(config, i, new, 1.0, True, tracker.get_innovation_number(i, new, "add_node_in"))
        self.add_connection(config, new, o, cg.weight, True, tracker.get_innovation_number(new, o, "add_node_out"))

    def mutate_add_link(self, config):
        """Up to newlink_tries attempts at a new feed-forward link. Sources are inputs and
        hidden nodes, never outputs, so merged modules stay acyclic; inputs only from the
        module's `allowed_sources` (a module never learns to read an input that was constant
        while it trained: such links drift unselected and wake up later)."""
        hidden = [k for k in self.nodes if k not in config.output_keys]
        sources = list(getattr(config, "allowed_sources", config.input_keys)) + hidden
        targets = list(self.nodes)
        links = list(self.connections)
        for _ in range(config.thesis.newlink_tries):
            key = (random.choice(sources), random.choice(targets))
            if key in self.connections or key[0] == key[1]:
                continue
            if creates_cycle(links, key):
                continue
            innovation = config.innovation_tracker.get_innovation_number(key[0], key[1], "add_connection")
            self.add_connection(config, key[0], key[1], random.gauss(0.0, config.thesis.weight_init_stdev), True, innovation)
            return

    # --- compatibility --------------------------------------------------------------------
    def distance(self, other, config):
        """NEAT's distance: c_excess E / N + c_disjoint D / N + c_weight W, by innovation."""
        p = config.thesis
        a = {cg.innovation: cg for cg in self.connections.values()}
        b = {cg.innovation: cg for cg in other.connections.values()}
        if not a and not b:
            return 0.0
        last = min(max(a, default=0), max(b, default=0))
        matching = a.keys() & b.keys()
        unmatched = (a.keys() | b.keys()) - matching
        excess = sum(1 for k in unmatched if k > last)
        disjoint = len(unmatched) - excess
        w = mean([abs(a[k].weight - b[k].weight) for k in matching]) if matching else 0.0
        n = max(len(a), len(b)) if p.normalize else 1.0
        return (p.compat_excess * excess + p.compat_disjoint * disjoint) / max(n, 1.0) + p.compat_weight * w


class ThesisSpeciesSet(neat.DefaultSpeciesSet):
    """Speciation as C++ NEAT does it: each genome joins the first species, oldest first, whose
    representative (last generation's champion) is within the threshold, or founds a new one;
    a species left without members ends. The threshold is steered toward `target_species`.

    neat-python's own speciation gives every existing species its nearest genome whatever the
    distance, so no species could end or merge and the count froze where it overshot (the
    threshold then grew 30 % a generation without bound). Here raising the threshold lets older
    species absorb younger ones, lowering it lets genomes that moved apart found new ones.
    """

    @classmethod
    def parse_config(cls, param_dict):
        return DefaultClassConfig(param_dict, [ConfigParameter("compatibility_threshold", float)], "DefaultSpeciesSet")

    def speciate(self, config, population, generation):
        p = config.genome_config.thesis
        t = self.species_set_config.compatibility_threshold
        gc = config.genome_config
        reps = [(sid, self.species[sid].representative) for sid in sorted(self.species)]
        members: dict = {sid: [] for sid, _ in reps}
        farthest = 0.0
        for gid in sorted(population):
            g = population[gid]
            for sid, rep in reps:
                d = g.distance(rep, gc) if rep is not g else 0.0
                farthest = max(farthest, d)
                if d < t:
                    members[sid].append(gid)
                    break
            else:  # no species close enough: found one, this genome its representative
                sid = next(self.indexer)
                reps.append((sid, g))
                members[sid] = [gid]
        self.genome_to_species = {}
        kept = {}
        for sid, rep in reps:
            if not members[sid]:
                continue  # every genome went elsewhere: the species ends
            s = self.species.get(sid) or Species(sid, generation)
            s.update(rep, {gid: population[gid] for gid in members[sid]})
            kept[sid] = s
            for gid in members[sid]:
                self.genome_to_species[gid] = sid
        self.species = kept
        self.species_set_config.compatibility_threshold = steer_threshold(t, len(kept), farthest, p)


def steer_threshold(t: float, n: int, farthest: float, p) -> float:
    """One step of the threshold toward `target_species`: multiplicative (the useful threshold
    spans orders of magnitude as genomes grow), never above what separates anything (the
    largest distance this speciation measured, one step up) and within
    [compat_threshold_min, compat_threshold_max]."""
    if n < p.target_species:
        t = t / (1.0 + p.compat_step)
    elif n > p.target_species:
        t = t * (1.0 + p.compat_step)
    t = min(t, max(farthest, p.compat_threshold_min) * (1.0 + p.compat_step))
    return min(p.compat_threshold_max, max(p.compat_threshold_min, t))


def spawn_counts(shares: list, pop_size: int, keep: int | None = None) -> list:
    """Offspring per species in proportion to its share, rounded to whole genomes that add up
    to pop_size (largest remainders first). A species whose share rounds to zero gets none and
    ends; species `keep` (the one holding the population's champion) gets at least one."""
    total = sum(shares)
    if total <= 0:
        shares, total = [1.0] * len(shares), float(len(shares))
    exact = [pop_size * a / total for a in shares]
    counts = [int(math.floor(e)) for e in exact]
    order = sorted(range(len(exact)), key=lambda i: (-(exact[i] - counts[i]), i))
    for i in order[: pop_size - sum(counts)]:
        counts[i] += 1
    if keep is not None and counts[keep] == 0:
        counts[keep] = 1
        counts[max(range(len(counts)), key=lambda i: (counts[i], -i))] -= 1
    return counts


class ThesisReproduction(neat.DefaultReproduction):
    """Offspring as C++ NEAT makes them: offspring shares by species mean fitness, a species
    whose share rounds to zero ends, the dropoff-age penalty, mutate-only and mate-only
    offspring, interspecies mating, multipoint and multipoint-average crossover."""

    def __init__(self, config, reporters, stagnation):
        super().__init__(config, reporters, stagnation)

    def reproduce(self, config, species, pop_size, generation):
        p = config.genome_config.thesis
        config.genome_config.innovation_tracker = self.innovation_tracker
        self.innovation_tracker.reset_generation()

        all_species = [species.species[sid] for sid in sorted(species.species)]
        for s in all_species:  # improvement bookkeeping, as neat-python's stagnation does
            best = max(m.fitness for m in s.members.values())
            if not s.fitness_history or best > max(s.fitness_history):
                s.last_improved = generation
            s.fitness = best
            s.fitness_history.append(best)
        fits = [m.fitness for s in all_species for m in s.members.values()]
        lo, hi = min(fits), max(fits)
        span = max(1e-12, hi - lo)
        champion = max(range(len(all_species)), key=lambda i: (all_species[i].fitness, -all_species[i].key))
        for i, s in enumerate(all_species):
            af = (mean([m.fitness for m in s.members.values()]) - lo) / span
            if generation - s.last_improved > p.dropoff_age and i != champion:
                af *= 0.01  # C++ NEAT's dropoff: a stagnant species' share shrinks until it rounds to none
            s.adjusted_fitness = af

        spawn = spawn_counts([s.adjusted_fitness for s in all_species], pop_size, keep=champion)
        refocus = self._delta_coding(species, all_species, hi, pop_size, generation, p)
        if refocus:
            spawn = refocus

        ranked = {}
        for s in all_species:
            members = sorted(s.members.items(), key=lambda kv: (kv[1].fitness, kv[0]), reverse=True)
            cutoff = max(2, int(math.ceil(p.survival_threshold * len(members))))
            ranked[s.key] = members[:cutoff]

        new_population = {}
        species.species = {}
        for n, s in zip(spawn, all_species):
            if n == 0:
                continue  # its share rounded to nothing: the species ends
            members = sorted(s.members.items(), key=lambda kv: (kv[1].fitness, kv[0]), reverse=True)
            s.members = {}
            s.representative = members[0][1]  # C++ NEAT compares new genomes with the champion
            species.species[s.key] = s
            for gid, g in members[: min(p.elitism, n)]:
                new_population[gid] = g
            parents = members[:1] if refocus else ranked[s.key]  # delta coding: the champion's mutants
            for _ in range(n - min(p.elitism, n)):
                gid = next(self.genome_indexer)
                child = config.genome_type(gid)
                mom_id, mom = random.choice(parents)
                if random.random() < p.mutate_only_prob or len(parents) == 1:
                    child.configure_crossover(mom, mom, config.genome_config)
                    child.mutate(config.genome_config)
                    self.ancestors[gid] = (mom_id,)
                else:
                    if random.random() < p.interspecies_mate_rate and len(all_species) > 1:
                        others = [t for t in all_species if t.key != s.key]
                        dad_id, dad = random.choice(ranked[random.choice(others).key])
                    else:
                        dad_id, dad = random.choice(parents)
                    total = p.mate_multipoint_prob + p.mate_multipoint_avg_prob
                    average = random.random() * total >= p.mate_multipoint_prob
                    child.configure_crossover(mom, dad, config.genome_config, average=average)
                    if random.random() >= p.mate_only_prob or mom_id == dad_id:
                        child.mutate(config.genome_config)
                    self.ancestors[gid] = (mom_id, dad_id)
                new_population[gid] = child
        return new_population


    @staticmethod
    def _delta_coding(species, all_species, best: float, pop_size: int, generation: int, p) -> list | None:
        """C++ NEAT's answer to a stagnant population (`Population::epoch`, delta coding): when
        the population's best has not improved for dropoff_age + 5 generations, the offspring
        of the two best species, half the population each (None: no refocus this generation).
        The record lives on the species set, which the checkpoint holds."""
        if best > getattr(species, "population_best", -math.inf):
            species.population_best, species.best_changed = best, generation
        if not p.delta_coding or generation - species.best_changed < p.dropoff_age + 5:
            return None
        species.best_changed = generation  # C++ NEAT: highest_last_changed = 0
        top = sorted(range(len(all_species)), key=lambda i: (-all_species[i].fitness, all_species[i].key))[:2]
        spawn = [0] * len(all_species)
        spawn[top[0]] = pop_size if len(top) == 1 else pop_size // 2
        if len(top) == 2:
            spawn[top[1]] = pop_size - pop_size // 2
        for i in top:
            all_species[i].last_improved = generation
        return spawn


def indexer_next(counter) -> tuple[int, count]:
    """Read the next value of an itertools.count without losing it: (value, fresh counter).
    Checkpoints store ints, not counters: pickling the config would advance its counters."""
    value = next(counter)
    return value, count(value)
