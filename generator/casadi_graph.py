"""The controller as CasADi SX graphs, and CasADi's C for them, cleaned up and prefixed.

Two functions, split by rate:

    network(input[ninput], module_on[nmodule]) -> target[njoint]        control rate
    pd(target[njoint], theta[njoint], dtheta[njoint]) -> (tau, ok)[njoint] physics rate

Both must compute what runtime_c computes (ont_net_eval, ont_output_to_angle, ont_pd) to
the last bit in double, so the graphs are built operation for operation like the C, with
CasADi's simplification on the fly switched OFF while they are built. With it on, CasADi
rewrites expressions as they are made (casadi 3.8.2, checked):

    w * (1/d)  -> w/d        every link out of a hidden node would become a division,
                             slower and rounded differently from the interpreter's v*w
    0 + x -> x, x + 0 -> x   the interpreter's sum starts from 0.0; 0.0 + (-0.0) = +0.0
    x * 0 -> 0, x * 1 -> x   kp = 0 or a zero weight: the signed zero of the result differs
    x - x -> 0, x == x -> 1  (no use here, but a NaN test written so would vanish)

Off, each SX node is one C operation in the emitted code, in the order written here. (CasADi
still evaluates nodes whose operands are all constants when they are made: a node with no
links is the constant sigmoid(0) = 0.5, computed exactly as at run time.)

CasADi's SX has no ternary operator: if_else(c, a, b) is if_else_zero(c, a) +
if_else_zero(!c, b), i.e. `(c?a:0) + (!c?b:0)`. That equals `c ? a : b` exactly except that
a -0.0 result becomes +0.0 (a NaN operand in the branch not taken is multiplied by nothing:
the select yields 0, so it does not leak). Where that matters the graph is built so that it
does not, piece by piece:

  mask       per link `sum = sum + (on ? v*w : 0)`: one if_else_zero, no second branch.
             A switched-off link adds +0.0, which leaves every sum the interpreter can reach
             unchanged (its sums start at +0.0 and round-to-nearest never makes -0.0 from
             +0.0 + x), so the sums are bit-identical with every mask.
  sigmoid    the +-60 clamp as the sum-of-selects form: exact for every z, NaN included
             (it stays NaN, as in ont_sigmoid), except z = -0.0 -> +0.0, and
             exp(-(+0.0)) = exp(-(-0.0)) = 1.0, so the node value is the same.
  output map `lo + s (hi - lo)`, no select; hi - lo is folded here, in the same double
             arithmetic as the C computes it.
  PD clamp   NOT as selects: tau = -0.0 would come out +0.0. The clamp is fmin(fmax(tau,
             -tau_max), tau_max), exact for every finite tau (-0.0 included), and the
             non-finite case is taken out first: `fabs(tau) < inf ? clamp : 0`, one
             if_else_zero, so fmax(NaN, -200) = -200 (C99 fmax ignores a NaN) never
             reaches the output: a NaN or infinite torque is 0, as in ont_pd.

The C: CasADi's CodeGenerator writes both functions with its own API around them (unprefixed
names; its CASADI_CODEGEN_PREFIX macro pastes CODEGEN_PREFIX, not the value, so two
controllers in one program would collide). Only the two evaluation bodies are kept, renamed
<prefix>_casadi_network and <prefix>_casadi_pd (static), with the API written around them in
generator/templates.py.

Float output (real="float") uses the same graphs with every constant rounded to float
first; CasADi's casadi_real=float only changes the typedef, so the C is then rewritten to
float literals (1.5f) and float libm calls (expf, fabsf, fminf, fmaxf).
"""

from __future__ import annotations

import math
import re
from contextlib import contextmanager
from dataclasses import dataclass

import casadi as ca
import numpy as np

CASADI_VERSION = ca.__version__

# Code generator options (casadi 3.8.2): no with_mem (its header mallocs), no main, static
# helpers, no export macros, int indices.
CODEGEN_OPTIONS = {
    "with_header": True,
    "static_aux": True,
    "with_export": False,
    "casadi_int": "int",
    "max_declarations_per_line": 10,
}


class CasadiCodegenError(RuntimeError):
    """CasADi's output did not have the shape this module rewrites (a CasADi change)."""


@contextmanager
def literal_sx():
    """Build SX graphs with CasADi's simplification on the fly switched off (restored after)."""
    old = ca.GlobalOptions.getSimplificationOnTheFly()
    ca.GlobalOptions.setSimplificationOnTheFly(False)
    try:
        yield
    finally:
        ca.GlobalOptions.setSimplificationOnTheFly(old)


def _select(cond, value):
    """`cond ? value : 0` as one SX node (CasADi's if_else_zero)."""
    return ca.SX.binary(ca.OP_IF_ELSE_ZERO, cond, value)


def rounder(real: str):
    if real == "double":
        return float
    if real == "float":
        return lambda v: float(np.float32(v))
    raise ValueError(f"real should be double or float, got {real!r}")


@dataclass
class Graphs:
    network: ca.Function
    pd: ca.Function
    nlink: int
    neval: int


def build(c, real: str = "double") -> Graphs:
    """The controller's network and PD as CasADi Functions (see the module docstring)."""
    K = rounder(real)
    net = c.net
    modules = sorted(m["index"] for m in c.modules)
    slot = {index: k for k, index in enumerate(modules)}
    first, src = net.first_link.tolist(), net.link_src.tolist()
    w, mod = net.link_w.tolist(), net.link_module.tolist()
    neval = net.nnode - net.ninput
    nj = net.noutput
    with literal_sx():
        const = lambda v: ca.SX(K(v))  # noqa: E731
        x = ca.SX.sym("input", net.ninput)
        on = ca.SX.sym("module_on", max(1, len(modules)))
        value = [x[k] for k in range(net.ninput)] + [None] * neval
        slope, zmax, zmin, one, zero = (const(v) for v in (c.sigmoid_slope, 60.0, -60.0, 1.0, 0.0))
        for i in range(neval):
            s = zero  # ont_net_eval: double sum = 0.0; sum += value[src] * w for active links
            for link in range(first[i], first[i + 1]):
                s = s + _select(on[slot[mod[link]]], value[src[link]] * const(w[link]))
            z = slope * s  # ont_sigmoid: z = SLOPE x, clamped to +-60, 1/(1+exp(-z))
            above, below = zmax < z, z < zmin
            z = _select(above, zmax) + _select(ca.logic_not(above), _select(below, zmin) + _select(ca.logic_not(below), z))
            value[net.ninput + i] = one / (one + ca.exp(-z))
        target = []
        for o, k in enumerate(net.output_node.tolist()):
            lo, hi = K(c.outputs[o]["lo"]), K(c.outputs[o]["hi"])
            target.append(const(lo) + value[k] * const(K(hi - lo)))  # ont_output_to_angle: lo + s (hi - lo)
        network = ca.Function("network", [x, on], [ca.vertcat(*target)], ["input", "module_on"], ["target"])

        td, th, dth = (ca.SX.sym(n, nj) for n in ("target", "theta", "dtheta"))
        inf, tmax, tmin = ca.SX(math.inf), const(c.tau_max), const(-c.tau_max)
        tau, ok = [], []
        for j in range(nj):
            t = const(c.outputs[j]["kp"]) * (td[j] - th[j]) - const(c.outputs[j]["kv"]) * dth[j]  # ont_pd
            finite = ca.fabs(t) < inf
            tau.append(_select(finite, ca.fmin(ca.fmax(t, tmin), tmax)))
            ok.append(finite)
        pd = ca.Function("pd", [td, th, dth], [ca.vertcat(*tau), ca.vertcat(*ok)],
                         ["target", "theta", "dtheta"], ["tau", "ok"])
    return Graphs(network=network, pd=pd, nlink=net.nlink, neval=neval)


# --- CasADi's C, rewritten --------------------------------------------------------------

_FUNC_RE = re.compile(r"^/\* (\w+):\(.*?\) \*/\nstatic int (casadi_f\d+)\(const casadi_real\*\* arg, "
                      r"casadi_real\*\* res, casadi_int\* iw, casadi_real\* w, int mem\) \{\n(.*?)\n  return 0;\n\}$",
                      re.S | re.M)
_LITERAL_RE = re.compile(r"(?<![\w.])(\d+\.\d*(?:e[+-]?\d+)?)(?![\w.])")
_ALLOWED_CALLS = {"exp", "fabs", "fmin", "fmax"}


def casadi_source(graphs: Graphs, real: str = "double") -> str:
    """Run CasADi's CodeGenerator on both functions; return its whole C file."""
    opts = dict(CODEGEN_OPTIONS, casadi_real=real)
    cg = ca.CodeGenerator("ontogeny_casadi", opts)
    cg.add(graphs.network)
    cg.add(graphs.pd)
    return cg.dump()


def function_bodies(source: str, prefix: str, real: str = "double") -> dict[str, str]:
    """The bodies of CasADi's evaluation functions, as static C functions named
    `<prefix>_casadi_<function>(const <prefix>_real** arg, <prefix>_real** res)`.

    Rewrites: CasADi's types to the prefix's, its null checks on arg/res dropped (the API
    always passes every array), iw/w/mem dropped (SX code keeps its work in locals), the
    casadi_fabs/fmin/fmax helpers replaced by libm calls, and for float the literals and
    calls made float. Raises CasadiCodegenError where the output is not what is expected.
    """
    found = {m.group(1): m.group(3) for m in _FUNC_RE.finditer(source)}
    if set(found) != {"network", "pd"}:
        raise CasadiCodegenError(f"CasADi {CASADI_VERSION}: expected functions network and pd, found {sorted(found)}")
    suffix = "f" if real == "float" else ""
    out = {}
    for name, body in found.items():
        body = body.replace("casadi_real", f"{prefix}_real")
        body = re.sub(r"arg\[(\d+)\]\? arg\[\1\]\[(\d+)\] : 0", r"arg[\1][\2]", body)
        body = re.sub(r"if \(res\[(\d+)\]!=0\) res\[\1\]\[(\d+)\]=", r"res[\1][\2]=", body)
        body = re.sub(r"\bcasadi_(fabs|fmin|fmax)\(", lambda m: m.group(1) + suffix + "(", body)
        body = re.sub(r"\bcasadi_inf\b", "HUGE_VALF" if real == "float" else "HUGE_VAL", body)
        if real == "float":
            body = re.sub(r"\bexp\(", "expf(", body)
            body = _LITERAL_RE.sub(r"\1f", body)
        leftovers = sorted(set(re.findall(r"\bcasadi_\w+|\biw\b|\bw\[|\bmem\b|\?\s*arg|res\[\d+\]!=0", body)))
        if leftovers:
            raise CasadiCodegenError(f"CasADi {CASADI_VERSION}: unexpected {', '.join(leftovers)} in {name}")
        calls = set(re.findall(r"\b([A-Za-z_]\w*)\(", body)) - {f + suffix for f in _ALLOWED_CALLS}
        if calls:
            raise CasadiCodegenError(f"CasADi {CASADI_VERSION}: unexpected calls {sorted(calls)} in {name}")
        unused = "".join(f"  (void){a}; /* a constant graph (no links) reads no {a} */\n"
                         for a in ("arg", "res") if not re.search(rf"\b{a}\[", body))
        out[name] = (f"static void {prefix}_casadi_{name}(const {prefix}_real** arg, {prefix}_real** res) {{\n"
                     f"{unused}{body}\n}}\n")
    return out
