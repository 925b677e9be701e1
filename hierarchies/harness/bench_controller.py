"""`ontogeny bench controller`: control steps per second of the generated C, side by side.

One control step is inputs -> joint target angles (the network and the output mapping).
Measured in one run, on the same machine, for two controllers:

    standing   the thesis-sized standing network (Table 5.2): the 5 balance inputs fully
               connected to the 27 outputs, 135 links, no hidden nodes
    trained reaching   the shipped controller (hierarchies/trained/reaching: posing,
               standing and reaching merged); where it is absent, three random modules
               grown by neat-python's own mutation operators

and four implementations:

    generated C, double    ontogeny codegen --real double, <prefix>_network
    generated C, float     ontogeny codegen --real float
    interpreter            runtime_c's ont_net_eval + ont_output_to_angle, same compiler flags
    neat-python            FeedForwardNetwork.activate (+ the output mapping), in Python

C is compiled with `cc -O2 -ffp-contract=off`; each figure is the best of many short timed
runs (about 2 ms each, every implementation in turn, for about 2 s per controller) over a
cycle of 64 input vectors; neat-python's is the best of ten runs of about 0.05 s. The
floor row times only the libm exp calls one step makes (one per sigmoid): bit-identity with
the interpreter needs the same exp, so no step can be faster than that. The thesis's 913.9 activations/s (Table 5.2) is
printed for scale.
"""

from __future__ import annotations

import os
import random
import re
import subprocess
import tempfile
import time
from pathlib import Path

from ontogeny.core import contract, model, network
from ontogeny.train import neat_config
from ontogeny.core import controller as controller_json
from ontogeny.core.paths import RUNTIME_C_DIR, TRAINED_DIR

from ontogeny.generator import codegen

THESIS_ACTIVATIONS_PER_S = 913.9  # Table 5.2
TARGET_STANDING_DOUBLE = 5e6

GROWTH = {"DefaultGenome": {
    "initial_connection": "partial_direct 0.5", "node_add_prob": 0.5, "conn_add_prob": 0.8,
    "weight_init_stdev": 1.0, "weight_mutate_power": 0.5, "enabled_mutate_rate": 0.05,
}}

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#include "ont_control.h"
#include "ont_net.h"
#include "bench_data.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef double (*bench_fn)(long n);
volatile double sink;

BENCH_FUNCTIONS

/* Interleaved rounds of short runs (about 2 ms each) of every implementation, best run kept:
 * on a shared machine each one sees the same conditions, and the best run is the figure a
 * core gives when nothing preempts it. */
int main(void) {
  enum { NFN = sizeof(fns) / sizeof(fns[0]) };
  long n[NFN];
  double best[NFN];
  for (int f = 0; f < NFN; f++) {
    n[f] = 16;
    for (;;) {
      double t0 = now();
      sink = fns[f](n[f]);
      if (now() - t0 > 2e-3) break;
      n[f] *= 2;
    }
    best[f] = 1e30;
  }
  double start = now();
  for (int round = 0; round < 2000 && now() - start < TOTAL_SECONDS; round++) {
    for (int f = 0; f < NFN; f++) {
      double t0 = now();
      sink = fns[f](n[f]);
      double dt = now() - t0;
      if (dt < best[f]) best[f] = dt;
    }
  }
  for (int f = 0; f < NFN; f++) printf("%s %.1f\n", names[f], (double)n[f] / best[f]);
  return 0;
}
"""


def _build(net, modules, info):
    names = [d.name for d in info.dofs]
    lo, hi = [d.lo for d in info.dofs], [d.hi for d in info.dofs]
    rest = [min(max(0.0, a), b) for a, b in zip(lo, hi)]
    kp = [contract.default_kp(n) for n in names]
    return controller_json.build(net, modules, names, lo, rest, hi, kp)


def controllers():
    """(label, Controller, neat FeedForwardNetwork) for the two benchmark controllers."""
    import neat

    from ontogeny.harness import bench as hbench

    info = model.describe(model.load())
    config = neat_config.make_config()
    gc = config.genome_config
    genome = hbench.thesis_standing_genome(config)
    standing_net = network.merge([(0, genome)], gc.input_keys, gc.output_keys)
    standing = _build(standing_net, [{"name": "standing", "index": 0, "depends_on": []}], info)
    standing_ffn = neat.nn.FeedForwardNetwork.create(genome, config)

    shipped = TRAINED_DIR / "reaching" / "controller.json"
    if shipped.is_file():  # the trained reaching controller (posing, standing, reaching)
        big = controller_json.load(shipped)
        big_net, label = big.net, "trained reaching"
    else:
        grow = neat_config.make_config(GROWTH)
        ggc = grow.genome_config
        genomes = [neat_config.grown_genome(grow, s, 60) for s in (21, 22, 23)]
        big_net = network.merge(list(enumerate(genomes)), ggc.input_keys, ggc.output_keys)
        names = ("posing", "standing", "reaching")
        big = _build(big_net, [{"name": n, "index": i, "depends_on": list(names[:i])} for i, n in enumerate(names)], info)
        label = "3 random modules"
    # neat-python's evaluator on the merged network: the same node_evals create() would make
    evals = [(big_net.ninput + i, contract.sigmoid, sum, 0.0, 1.0,
              [(int(big_net.link_src[k]), float(big_net.link_w[k]))
               for k in range(big_net.first_link[i], big_net.first_link[i + 1])])
             for i in range(big_net.nnode - big_net.ninput)]
    big_ffn = neat.nn.FeedForwardNetwork(list(range(big_net.ninput)), big_net.output_node.tolist(), evals)
    return [("standing", standing, standing_ffn), (label, big, big_ffn)]


def _inputs(n=64, seed=5):
    rng = random.Random(seed)
    rows = []
    for k in range(n):
        rows.append([rng.gauss(0.0, 0.5) for _ in contract.BALANCE_INPUTS] + [float(k % 2), 1.0])
    return rows


def _c_array(ctype, name, values):
    body = ", ".join(repr(float(v)) if ctype == "double" else str(int(v)) for v in values)
    return f"static const {ctype} {name}[] = {{{body}}};\n"


def _bench_data(cases, inputs) -> tuple[str, str]:
    """bench_data.h (interpreter arrays, inputs) and the driver's benchmark functions."""
    data = ["#include <stdint.h>\n"]
    fns, names, table = [], [], []
    flat = [v for row in inputs for v in row]
    data.append(_c_array("double", "inputs_d", flat))
    data.append(f"static const float inputs_f[] = {{{', '.join(repr(float(v)) + 'f' for v in flat)}}};\n")
    data.append(f"#define NIN {len(inputs[0])}\n#define TOTAL_SECONDS {2.0 * len(cases)}\n")
    for k, (label, c) in enumerate(cases):
        n, p, P = c.net, f"c{k}", f"C{k}"
        data.append(f'#include "{p}d.h"\n#include "{p}f.h"\n')
        for name, ctype, arr in (("first", "int", n.first_link), ("src", "int", n.link_src), ("w", "double", n.link_w),
                                 ("mod", "int", n.link_module), ("out", "int", n.output_node),
                                 ("lo", "double", [o["lo"] for o in c.outputs]), ("hi", "double", [o["hi"] for o in c.outputs])):
            data.append(_c_array(ctype, f"{p}_{name}", arr))
        data.append(f"static const ont_net {p}_net = {{{n.ninput}, {n.noutput}, {n.nnode}, {n.nlink}, {p}_first, "
                    f"{p}_src, {p}_w, {p}_mod, {p}_out}};\n")
        nj, nnode = n.noutput, n.nnode
        fns.append(f"""
static double {p}_double(long n) {{
  double t[{nj}], acc = 0;
  for (long i = 0; i < n; i++) {{
    {p}d_network(inputs_d + (i & 63) * NIN, {P}D_MASK_ALL, t);
    acc += t[i % {nj}];
  }}
  return acc;
}}
static double {p}_float(long n) {{
  float t[{nj}];
  double acc = 0;
  for (long i = 0; i < n; i++) {{
    {p}f_network(inputs_f + (i & 63) * NIN, {P}F_MASK_ALL, t);
    acc += t[i % {nj}];
  }}
  return acc;
}}
static double {p}_interpreter(long n) {{
  double t[{nj}], value[{nnode}], s[{nj}], acc = 0;
  for (long i = 0; i < n; i++) {{
    ont_net_eval(&{p}_net, 0xFFFFFFFFu, inputs_d + (i & 63) * NIN, value, s);
    for (int j = 0; j < {nj}; j++) t[j] = ont_output_to_angle(s[j], {p}_lo[j], {p}_hi[j]);
    acc += t[i % {nj}];
  }}
  return acc;
}}
static double {p}_pd(long n) {{
  double t[{nj}], th[{nj}] = {{0}}, dth[{nj}] = {{0}}, tau[{nj}], acc = 0;
  {p}d_network(inputs_d, {P}D_MASK_ALL, t);
  for (long i = 0; i < n; i++) {{
    th[i % {nj}] = 1e-3 * (double)(i & 255);
    {p}d_pd(t, th, dth, tau);
    acc += tau[i % {nj}];
  }}
  return acc;
}}""")
        nexp = sum(1 for i in range(len(n.first_link) - 1) if n.first_link[i + 1] > n.first_link[i])
        fns.append(f"""
static double {p}_exp(long n) {{ /* the floor: the libm exp calls of one step, nothing else */
  double x[{nexp}], acc = 0;
  for (int k = 0; k < {nexp}; k++) x[k] = -2.0 + 4.0 * k / {nexp};
  for (long i = 0; i < n; i++) {{
    for (int k = 0; k < {nexp}; k++) acc += exp(x[k]);
    x[i % {nexp}] += 1e-9;
  }}
  return acc;
}}""")
        for impl in ("double", "float", "interpreter", "pd", "exp"):
            table.append(f"{p}_{impl}")
            names.append(f'"{k} {impl}"')
    fns.append(f"\nstatic const bench_fn fns[] = {{{', '.join(table)}}};\n"
               f"static const char* const names[] = {{{', '.join(names)}}};\n")
    return "".join(data), "".join(fns)


def _run_c(cases, inputs, workdir: Path) -> dict:
    for k, (_, c) in enumerate(cases):
        for real in ("double", "float"):
            p = f"c{k}{real[0]}"
            files = codegen.render(c, prefix=p, real=real)
            (workdir / f"{p}.h").write_text(files[f"{p}.h"])
            (workdir / f"{p}.c").write_text(files[f"{p}.c"])
    data, body = _bench_data(cases, inputs)
    (workdir / "bench_data.h").write_text(data)
    (workdir / "bench.c").write_text(DRIVER.replace("BENCH_FUNCTIONS", body))
    runtime = RUNTIME_C_DIR
    sources = [str(workdir / "bench.c"), str(runtime / "ont_net.c")] + sorted(str(p) for p in workdir.glob("c*.c"))
    exe = workdir / "bench"
    cc = os.environ.get("CC", "cc")
    cmd = [cc, "-std=c99", "-O2", "-ffp-contract=off", f"-I{workdir}", f"-I{runtime}", *sources, "-lm", "-o", str(exe)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    figures = {}
    for line in out.splitlines():
        m = re.fullmatch(r"(\d+) (.+) ([\d.]+)", line.strip())
        if m:
            figures[(int(m.group(1)), m.group(2))] = float(m.group(3))
    return figures


def _neat_rate(ffn, c, inputs, seconds=0.5) -> float:
    lo, hi = [o["lo"] for o in c.outputs], [o["hi"] for o in c.outputs]

    def run(n):
        for i in range(n):
            s = ffn.activate(inputs[i & 63])
            [a + v * (b - a) for v, a, b in zip(s, lo, hi)]

    n = 16
    while True:
        t0 = time.perf_counter()
        run(n)
        dt = time.perf_counter() - t0
        if dt > seconds / 10:
            break
        n *= 2
    best = min(_timed(run, n) for _ in range(10))
    return n / best


def _timed(fn, n):
    t0 = time.perf_counter()
    fn(n)
    return time.perf_counter() - t0


def controller() -> dict:
    """Measure and return the figures (see the module docstring)."""
    cases = controllers()
    inputs = _inputs()
    with tempfile.TemporaryDirectory(prefix="ontogeny-bench-") as tmp:
        figures = _run_c([(label, c) for label, c, _ in cases], inputs, Path(tmp))
    rows = []
    for k, (label, c, ffn) in enumerate(cases):
        rows.append({
            "label": label, "links": c.net.nlink, "hidden": c.net.nhidden, "modules": len(c.modules),
            "double": figures[(k, "double")], "float": figures[(k, "float")],
            "interpreter": figures[(k, "interpreter")], "neat": _neat_rate(ffn, c, inputs),
            "pd": figures[(k, "pd")], "exp_floor": figures[(k, "exp")],
            "sigmoids": sum(1 for i in range(len(c.net.first_link) - 1) if c.net.first_link[i + 1] > c.net.first_link[i]),
        })
    return {"rows": rows, "cpu": _cpu(), "cc": _cc_version()}


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return f"{line.split(':', 1)[1].strip()}, {os.cpu_count()} CPUs"
    except OSError:
        pass
    return "unknown CPU"


def _cc_version() -> str:
    try:
        out = subprocess.run([os.environ.get("CC", "cc"), "--version"], capture_output=True, text=True).stdout
        return out.splitlines()[0]
    except (OSError, IndexError):
        return "unknown compiler"


def format_controller(r: dict) -> str:
    rows = r["rows"]
    w = 18
    head = [f"{row['label']} ({row['links']} links, {row['hidden']} hidden)" for row in rows]
    lines = [
        "controller benchmark: control steps/s (inputs -> 27 target angles), one thread",
        f"  {r['cpu']}; {r['cc']}, -O2 -ffp-contract=off",
        f"{'':<34}" + "".join(f"{h:>{max(w, len(h) + 2)}}" for h in head),
    ]
    widths = [max(w, len(h) + 2) for h in head]

    def line(label, values):
        return f"{label:<34}" + "".join(f"{v:>{wd}}" for v, wd in zip(values, widths))

    lines.append(line("generated C, double", [f"{row['double']:,.0f}" for row in rows]))
    lines.append(line("generated C, float", [f"{row['float']:,.0f}" for row in rows]))
    lines.append(line("runtime_c interpreter", [f"{row['interpreter']:,.0f}" for row in rows]))
    lines.append(line("neat-python activate", [f"{row['neat']:,.0f}" for row in rows]))
    lines.append(line("double / interpreter", [f"{row['double'] / row['interpreter']:.2f}x" for row in rows]))
    lines.append(line("float / double", [f"{row['float'] / row['double']:.2f}x" for row in rows]))
    lines.append(line("double / neat-python", [f"{row['double'] / row['neat']:,.0f}x" for row in rows]))
    lines.append(line("double / thesis 913.9 act/s", [f"{row['double'] / THESIS_ACTIVATIONS_PER_S:,.0f}x" for row in rows]))
    lines.append(line("PD step (physics rate), double", [f"{row['pd']:,.0f}" for row in rows]))
    lines.append(line("floor: the step's libm exp calls", [f"{row['exp_floor']:,.0f}" for row in rows]))
    lines.append(line("  (exp calls per step)", [f"{row['sigmoids']}" for row in rows]))
    std = rows[0]["double"]
    verdict = "met" if std >= TARGET_STANDING_DOUBLE else "NOT met"
    lines.append(f"target >= {TARGET_STANDING_DOUBLE / 1e6:.0f} M steps/s for the standing network in double: "
                 f"{std / 1e6:.2f} M, {verdict}; generated vs interpreter: "
                 + ", ".join(f"{row['double'] / row['interpreter']:.2f}x" for row in rows))
    return "\n".join(lines)


def activation_rates(cases) -> list[dict]:
    """Control steps/s of the generated C (double, float) and the interpreter for each
    (label, Controller): the Table 5.2 column of `ontogeny report`."""
    inputs = _inputs()
    with tempfile.TemporaryDirectory(prefix="ontogeny-bench-") as tmp:
        figures = _run_c(cases, inputs, Path(tmp))
    return [{"label": label, "double": figures[(k, "double")], "float": figures[(k, "float")],
             "interpreter": figures[(k, "interpreter")]} for k, (label, _) in enumerate(cases)]


STEPPING = TRAINED_DIR / "stepping" / "controller.json"
WALK_MPS = 1.0  # the walking command of the stepper's cost
STEP_PUSH = {"impulse_Ns": 30.0, "angle_deg": 180.0, "duration_s": 0.1, "force_N": 300.0, "body": "thorax",
             "onset_s": 2.0}  # a 30 N*s backward push: the stepper steps (QUIET, SWING, RETURN all run)


def stepper_cost(path: Path = STEPPING, seconds: float = 4.0) -> dict:
    """A controller with a stepper (issue 25's goal: its control step costs at most 2x the one
    without): <prefix>_control_step of its generated C (double) with the stepper on and with
    step_on = 0, side by side in one run, on the inputs of a pushed episode (runtime_c's, the
    first 2 s after STEP_PUSH's onset, in a cycle); and walking: the stepper on with the command
    WALK_MPS forward, on the inputs of an unpushed episode walking at it (from 2 s to 4 s)."""
    from ontogeny.core import stepper
    from ontogeny.train import step_search

    c = controller_json.load(path)
    if c.step is None:
        raise ValueError(f"{path}: key 'step' is missing; expected a controller with a stepper")
    rig = step_search.StepRig(path)
    _, _, taken, trace = rig.run(stepper.vector(c.step), STEP_PUSH, window_s=2.0, trace=True, stop_on_fall=False)
    first = int(round(STEP_PUSH["onset_s"] * rig.control_hz))
    rows = trace[first:, :c.net.ninput]
    ninput, nframe = c.net.ninput, len(rows)
    _, _, _, walk_trace = rig.run(stepper.vector(c.step), None, duration_s=4.0, trace=True, stop_on_fall=False,
                                  commands=[(0.0, WALK_MPS, 0.0)])
    walk_rows = walk_trace[int(round(2.0 * rig.control_hz)):, :c.net.ninput]
    with tempfile.TemporaryDirectory(prefix="ontogeny-bench-") as tmp:
        work = Path(tmp)
        files = codegen.render(c, prefix="sc", real="double")
        (work / "sc.h").write_text(files["sc.h"])
        (work / "sc.c").write_text(files["sc.c"])
        data = [_c_array("double", "inputs_d", [float(v) for row in rows for v in row]),
                _c_array("double", "inputs_w", [float(v) for row in walk_rows for v in row]),
                f"#define NIN {ninput}\n#define NFRAME {nframe}\n#define NWALK {len(walk_rows)}\n"
                f"#define TOTAL_SECONDS {float(seconds)!r}\n", '#include "sc.h"\n']
        (work / "bench_data.h").write_text("".join(data))
        body = "\n".join(f"""
static double step_{name}(long n) {{
  sc_state s;
  double acc = 0;
  sc_init(&s);
  s.step_on = {on};
  for (long i = 0; i < n; i++) {{
    sc_control_step(&s, inputs_d + (i % NFRAME) * NIN);
    acc += s.target[i % SC_NJOINT];
  }}
  return acc;
}}""" for name, on in (("on", 1), ("off", 0)))
        body += f"""
static double step_walk(long n) {{
  sc_state s;
  double acc = 0;
  sc_init(&s);
  (void)sc_set_command(&s, {WALK_MPS!r}, 0.0, 0.0);
  for (long i = 0; i < n; i++) {{
    sc_control_step(&s, inputs_w + (i % NWALK) * NIN);
    acc += s.target[i % SC_NJOINT];
  }}
  return acc;
}}"""
        body += ('\nstatic const bench_fn fns[] = {step_on, step_off, step_walk};\n'
                 'static const char* const names[] = {"0 on", "0 off", "0 walk"};\n')
        (work / "bench.c").write_text(DRIVER.replace("BENCH_FUNCTIONS", body))
        exe = work / "bench"
        cmd = [os.environ.get("CC", "cc"), "-std=c99", "-O2", "-ffp-contract=off", f"-I{work}", f"-I{RUNTIME_C_DIR}",
               str(work / "bench.c"), str(work / "sc.c"), "-lm", "-o", str(exe)]
        subprocess.run(cmd, check=True, capture_output=True, text=True)
        out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    rate = {m.group(1): float(m.group(2)) for m in re.finditer(r"0 (on|off|walk) ([\d.]+)", out)}
    return {"controller": str(path), "frames": nframe, "steps_taken": taken, "on": rate["on"], "off": rate["off"],
            "cost_ratio": rate["off"] / rate["on"], "walk": rate["walk"], "walk_cost_ratio": rate["off"] / rate["walk"],
            "cpu": _cpu(), "cc": _cc_version()}


def format_stepper(r: dict) -> str:
    return "\n".join([
        f"stepper cost: {r['controller']}'s generated C (double), control steps/s, one thread, side by side",
        f"  on the inputs of a pushed episode ({r['frames']} control ticks, {r['steps_taken']} steps taken); "
        f"{r['cpu']}; {r['cc']}",
        f"  stepper on  {r['on']:>14,.0f}",
        f"  stepper off {r['off']:>14,.0f}  (step_on = 0: the network and the reflex alone)",
        f"  a control step with the stepper costs {r['cost_ratio']:.2f}x one without (goal: at most 2x)",
        f"  walking ({WALK_MPS:g} m/s commanded) {r['walk']:>10,.0f}: {r['walk_cost_ratio']:.2f}x one without the stepper",
    ])


if __name__ == "__main__":  # pragma: no cover
    print(format_controller(controller()))
