"""Networks as flat arrays: merging module genomes, validating, and the Python reference.

A controller network is the merge of its modules' genomes over one shared set of input and
output nodes (thesis 3.3.2). Hidden nodes belong to one module each; so does every link.
The flat form is what runtime_c's interpreter (ont_net.h), the generator and
controller.json all use:

    nodes 0..ninput-1 are the inputs; the rest follow in evaluation (topological) order.
    first_link[i]..first_link[i+1]: the links into node ninput+i, summed in that order.
    link_src, link_w, link_module: source node, weight and module of each link.
    output_node[o]: the node that is output o.

Only nodes on a path to an output are kept, as neat-python's FeedForwardNetwork does.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np

from ontogeny.core.contract import sigmoid

MAX_MODULES = 32


class NetworkError(ValueError):
    """A network that cannot be evaluated: a cycle, a bad index, a non-finite weight."""


@dataclass
class FlatNet:
    ninput: int
    noutput: int
    first_link: np.ndarray  # int32 (nnode - ninput + 1)
    link_src: np.ndarray  # int32
    link_w: np.ndarray  # float64
    link_module: np.ndarray  # int32
    output_node: np.ndarray  # int32 (noutput)
    node_module: np.ndarray = field(default=None)  # int32 (nnode): -1 for inputs and outputs
    node_key: list = field(default=None)  # the genome key of each node, for drawing and naming

    @property
    def nnode(self) -> int:
        return self.ninput + len(self.first_link) - 1

    @property
    def nlink(self) -> int:
        return len(self.link_src)

    @property
    def nhidden(self) -> int:
        return self.nnode - self.ninput - self.noutput

    def check(self) -> None:
        """Raise NetworkError naming the first problem (the same rules as ont_net_check)."""
        neval = self.nnode - self.ninput
        if self.ninput < 0 or self.noutput < 0 or neval < self.noutput:
            raise NetworkError(f"inconsistent sizes: {self.ninput} inputs, {self.noutput} outputs, {self.nnode} nodes")
        if not (len(self.link_w) == len(self.link_module) == self.nlink):
            raise NetworkError("link_src, link_w and link_module differ in length")
        if self.first_link[0] != 0 or self.first_link[-1] != self.nlink or np.any(np.diff(self.first_link) < 0):
            raise NetworkError("first_link is not a non-decreasing range from 0 to nlink")
        for i in range(neval):
            for link in range(self.first_link[i], self.first_link[i + 1]):
                if not 0 <= self.link_src[link] < self.ninput + i:
                    raise NetworkError(f"link {link}: source {self.link_src[link]} is out of range or not before its node (cycle or bad index)")
        bad = np.flatnonzero(~np.isfinite(self.link_w))
        if bad.size:
            raise NetworkError(f"link {bad[0]}: weight {self.link_w[bad[0]]} is not finite")
        bad = np.flatnonzero((self.link_module < 0) | (self.link_module >= MAX_MODULES))
        if bad.size:
            raise NetworkError(f"link {bad[0]}: module {self.link_module[bad[0]]} is outside 0..{MAX_MODULES - 1}")
        outs = list(self.output_node)
        if len(set(outs)) != len(outs) or any(not self.ninput <= k < self.nnode for k in outs):
            raise NetworkError("an output index is an input, out of range, or repeated")


def evaluate(net: FlatNet, inputs, mask: int = 0xFFFFFFFF) -> list[float]:
    """The reference interpreter: ont_net_eval operation for operation."""
    value = [float(v) for v in inputs] + [0.0] * (net.nnode - net.ninput)
    first, src, w, mod = net.first_link.tolist(), net.link_src.tolist(), net.link_w.tolist(), net.link_module.tolist()
    for i in range(net.nnode - net.ninput):
        s = 0.0
        for link in range(first[i], first[i + 1]):
            if mask >> mod[link] & 1:
                s += value[src[link]] * w[link]
        value[net.ninput + i] = sigmoid(s)
    return [value[k] for k in net.output_node.tolist()]


def masked(net: FlatNet, mask: int) -> FlatNet:
    """The network with the links of the modules outside mask taken out: evaluated with every
    module on it gives what net gives under mask, to the bit (ont_net_eval skips those links and
    sums the rest in the same order). For episodes that take no mask (runtime_c's step episodes)."""
    keep = np.array([(mask >> int(m)) & 1 == 1 for m in net.link_module], dtype=bool)
    counts = [int(keep[net.first_link[i]:net.first_link[i + 1]].sum()) for i in range(len(net.first_link) - 1)]
    first = np.concatenate([[0], np.cumsum(counts)]).astype(net.first_link.dtype)
    return FlatNet(net.ninput, net.noutput, first, net.link_src[keep].copy(), net.link_w[keep].copy(),
                   net.link_module[keep].copy(), net.output_node.copy(),
                   None if net.node_module is None else net.node_module.copy(),
                   None if net.node_key is None else list(net.node_key))


def merge(modules, input_keys, output_keys) -> FlatNet:
    """Merge module genomes into one flat network.

    modules: a list of (module_index, genome) with neat-python genomes (nodes and
    connections dicts); the shared inputs and outputs are input_keys and output_keys.
    Disabled links are dropped; hidden nodes are told apart by (module, key), so two modules
    may reuse a key without colliding. Raises NetworkError on a cycle.
    """
    inputs = {k: i for i, k in enumerate(input_keys)}
    outputs = {k: o for o, k in enumerate(output_keys)}

    def node_id(module, key):
        if key in inputs:
            return ("in", key)
        if key in outputs:
            return ("out", key)
        return ("hid", module, key)

    links = []  # (src, dst, weight, module) in module then genome order
    for module, genome in modules:
        if not 0 <= module < MAX_MODULES:
            raise NetworkError(f"module index {module} is outside 0..{MAX_MODULES - 1}")
        for (a, b), gene in genome.connections.items():
            if not gene.enabled:
                continue
            if b in inputs:
                raise NetworkError(f"module {module}: link {a}->{b} ends at an input")
            links.append((node_id(module, a), node_id(module, b), float(gene.weight), module))

    # keep nodes on a path to an output (neat-python's required_for_output)
    into: dict = {}
    for link in links:
        into.setdefault(link[1], []).append(link)
    required = {("out", k) for k in output_keys}
    frontier = list(required)
    while frontier:
        node = frontier.pop()
        for src, _, _, _ in into.get(node, ()):
            if src[0] != "in" and src not in required:
                required.add(src)
                frontier.append(src)
    links = [link for link in links if link[1] in required and (link[0][0] == "in" or link[0] in required)]

    # topological order, deterministic: hidden nodes by (module, key), then outputs in order
    def rank(node):
        return (1, outputs[node[1]], 0) if node[0] == "out" else (0, node[1], node[2])

    indegree = {node: 0 for node in required}
    children: dict = {}
    for src, dst, _, _ in links:
        if src[0] != "in":
            indegree[dst] += 1
            children.setdefault(src, []).append(dst)
    ready = [(rank(n), n) for n, deg in indegree.items() if deg == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        _, node = heapq.heappop(ready)
        order.append(node)
        for child in children.get(node, ()):
            indegree[child] -= 1
            if indegree[child] == 0:
                heapq.heappush(ready, (rank(child), child))
    if len(order) != len(required):
        raise NetworkError("the merged network has a cycle")

    index = {("in", k): i for k, i in inputs.items()}
    for n, node in enumerate(order):
        index[node] = len(inputs) + n
    first, src, w, mod = [0], [], [], []
    for node in order:
        for s, _, weight, module in into.get(node, ()):
            if s[0] == "in" or s in required:
                src.append(index[s])
                w.append(weight)
                mod.append(module)
        first.append(len(src))
    node_module = [-1] * len(inputs) + [-1 if n[0] == "out" else n[1] for n in order]
    node_key = list(input_keys) + [n[1] if n[0] == "out" else n[2] for n in order]
    net = FlatNet(
        ninput=len(inputs),
        noutput=len(outputs),
        first_link=np.array(first, dtype=np.int32),
        link_src=np.array(src, dtype=np.int32),
        link_w=np.array(w, dtype=np.float64),
        link_module=np.array(mod, dtype=np.int32),
        output_node=np.array([index[("out", k)] for k in output_keys], dtype=np.int32),
        node_module=np.array(node_module, dtype=np.int32),
        node_key=node_key,
    )
    net.check()
    return net


def append_module(net: FlatNet, module: int, hidden: list, links: list, input_names, output_names,
                  hidden_keys=None) -> FlatNet:
    """`net` with one more module made by hand (ontogeny.recovery.stepping): its hidden nodes first, before
    every node of `net` (they read only inputs and the module's earlier hidden nodes), then its
    links into outputs, summed after the links already there.

    hidden: one {source: weight} per hidden node, a source an input name or the index of an
    earlier hidden node of the module; links: (source, output name, weight) triples;
    hidden_keys: the node keys written for the hidden nodes (default their indices).
    """
    ni = net.ninput
    if not 0 <= module < MAX_MODULES:
        raise NetworkError(f"module index {module} is outside 0..{MAX_MODULES - 1}")
    if module in set(net.link_module.tolist()):
        raise NetworkError(f"module index {module} is already in the network")
    inputs = {name: i for i, name in enumerate(input_names)}
    outputs = {name: o for o, name in enumerate(output_names)}
    if len(inputs) != ni or len(outputs) != net.noutput:
        raise NetworkError(f"{len(inputs)} input and {len(outputs)} output names for a network of {ni} and {net.noutput}")
    nh = len(hidden)

    def source(src, before: int) -> int:
        if isinstance(src, str):
            if src not in inputs:
                raise NetworkError(f"module {module}: no input named {src!r}")
            return inputs[src]
        if not 0 <= src < before:
            raise NetworkError(f"module {module}: hidden source {src} is not an earlier hidden node (0..{before - 1})")
        return ni + src

    into = [[(source(s, j), float(w), module) for s, w in node.items()] for j, node in enumerate(hidden)]
    first = net.first_link.tolist()
    shift = [s if s < ni else s + nh for s in net.link_src.tolist()]
    for i in range(net.nnode - ni):
        into.append([(shift[k], float(net.link_w[k]), int(net.link_module[k])) for k in range(first[i], first[i + 1])])
    output_node = [int(k) + nh for k in net.output_node]
    for src, out, w in links:
        if out not in outputs:
            raise NetworkError(f"module {module}: no output named {out!r}")
        into[output_node[outputs[out]] - ni].append((source(src, nh), float(w), module))
    first_link, link_src, link_w, link_module = [0], [], [], []
    for node in into:
        for s, w, m in node:
            link_src.append(s)
            link_w.append(w)
            link_module.append(m)
        first_link.append(len(link_src))
    node_module = net.node_module.tolist() if net.node_module is not None else [-1] * net.nnode
    node_key = list(net.node_key) if net.node_key is not None else list(range(net.nnode))
    keys = list(hidden_keys) if hidden_keys is not None else list(range(nh))
    out = FlatNet(
        ninput=ni, noutput=net.noutput, first_link=np.array(first_link, dtype=np.int32),
        link_src=np.array(link_src, dtype=np.int32), link_w=np.array(link_w, dtype=np.float64),
        link_module=np.array(link_module, dtype=np.int32), output_node=np.array(output_node, dtype=np.int32),
        node_module=np.array(node_module[:ni] + [module] * nh + node_module[ni:], dtype=np.int32),
        node_key=node_key[:ni] + keys + node_key[ni:],
    )
    out.check()
    return out


def module_mask(modules) -> int:
    """Bit mask with the given module indices switched on."""
    mask = 0
    for m in modules:
        mask |= 1 << m
    return mask



def pose_net(lo, hi, pose, ninput: int, bias_input: int, module: int = 0) -> FlatNet:
    """A network whose only links run from the bias input to each output, with the weights
    that make the outputs hold `pose` (clipped inside the range): what a perfect posing
    module converges to. Used by tests and benchmarks as a known-good lower module."""
    from ontogeny.core.contract import SIGMOID_SLOPE

    w = []
    for a, b, p in zip(lo, hi, pose):
        s = min(max((p - a) / (b - a), 1e-6), 1 - 1e-6)
        w.append(float(np.log(s / (1.0 - s)) / SIGMOID_SLOPE))
    n = len(w)
    return FlatNet(
        ninput=ninput, noutput=n, first_link=np.arange(n + 1, dtype=np.int32),
        link_src=np.full(n, bias_input, dtype=np.int32), link_w=np.array(w),
        link_module=np.full(n, module, dtype=np.int32), output_node=np.arange(ninput, ninput + n, dtype=np.int32),
    )
