"""The text of the generated controller: header and source (the contract's sections:
ontogeny.generator.templates_contract; the MuJoCo adapter: templates_mujoco; examples:
templates_mujoco_examples; build files: templates_build).

Everything here is plain string building from a codegen.Spec; CasADi's two function bodies
arrive ready (ontogeny.generator.casadi_graph). The output is deterministic: the same controller,
prefix and real type give the same bytes.
"""

from __future__ import annotations

import math

import numpy as np

from . import templates_contract, templates_motor, templates_muscle, templates_reflex, templates_step
from .c_text import c_comment, c_string, table as _table  # noqa: F401 - templates.c_string, as the harness driver knows it

INPUT_DOC = {
    "com_forward": "COM minus the midpoint of the soles (sites foot_r, foot_l), forward (pelvis heading frame)",
    "com_left": "COM minus the midpoint of the soles, to the left",
    "vel_forward": "COM velocity, forward",
    "vel_left": "COM velocity, to the left",
    "com_height": "COM height minus the standing COM height (see Sensing)",
    "reach": "the reach state machine's state: 0 rest, 1 reach",
    "bias": "always 1",
}


def c_real(x: float, real: str) -> str:
    """A C floating constant that reads back as x (as float for real="float"): repr for double,
    the shortest float repr plus f for float. Refuses NaN, infinity and values beyond float's
    range, which C can only spell through macros (a bare `nan` would name libm's nan())."""
    value = float(x)
    if real == "float":
        with np.errstate(over="ignore"):
            rounded = np.float32(value)
        text, suffix = str(rounded), "f"
    else:
        rounded, text, suffix = value, repr(value), ""
    if not math.isfinite(rounded):
        raise ValueError(f"{x!r} is not a finite {real}; a controller constant must be (controller.load refuses it)")
    if "e" not in text and "." not in text:
        text += ".0"
    return text + suffix


def _aligned(rows, indent: str = "") -> str:
    """(code, comment) rows with the comments in one column."""
    width = max(len(code) for code, _ in rows)
    return "\n".join(f"{indent}{code:<{width}}  /* {doc} */" if doc else f"{indent}{code}" for code, doc in rows)


def _name_bytes(name) -> int:
    return len(str(name).encode("utf-8"))


def _names(spec) -> dict:
    c = spec.c
    inputs = [i["name"] for i in c.inputs]
    joints = [o["name"] for o in c.outputs]
    units = [i.get("unit", "") for i in c.inputs]
    longest = max(_name_bytes(n) for n in inputs + joints + spec.module_names + units)
    return {"inputs": inputs, "joints": joints, "units": units, "name_max": longest + 1}


def _net_summary(spec) -> list[str]:
    c, net = spec.c, spec.c.net
    mods = net.link_module.tolist()
    node_module = net.node_module.tolist() if net.node_module is not None else [-1] * net.nnode
    lines = []
    for name, bit, m in zip(spec.module_names, spec.module_bits, sorted(x["index"] for x in c.modules)):
        links = sum(1 for x in mods if x == m)
        hidden = sum(1 for x in node_module if x == m)
        lines.append(f"module {c_comment(name)} (bit {m}): {links} links, {hidden} hidden nodes")
    return lines


# --- the header -------------------------------------------------------------------------

def header(spec) -> str:
    P, U, c, r = spec.prefix, spec.upper, spec.c, spec.real
    n = _names(spec)
    nin, nj, nmod = c.net.ninput, c.net.noutput, len(spec.module_names)
    every = int(round(c.physics_hz / c.control_hz))
    scale = {i["name"]: i.get("scale", 1.0) for i in c.inputs}
    unit = {i["name"]: i.get("unit", "") for i in c.inputs}
    ex_lines = []
    for name, ident in zip(n["inputs"], spec.input_idents):
        if name == "bias":
            ex_lines.append(f" *     in[{U}_IN_{ident}] = 1;")
        elif unit[name]:
            ex_lines.append(f" *     in[{U}_IN_{ident}] = {c_comment(name)}_{c_comment(unit[name]).replace('/', '_per_')} / {scale[name]!r};")
        else:
            ex_lines.append(f" *     in[{U}_IN_{ident}] = {c_comment(name)};")
    first_mod = spec.module_idents[0]
    mask_example = " | ".join(f"{U}_MODULE_{m}" for m in spec.module_idents[:-1]) or f"{U}_MODULE_{first_mod}"
    in_enum_rows = []
    for k, (name, ident) in enumerate(zip(n["inputs"], spec.input_idents)):
        doc = INPUT_DOC.get(name, c_comment(name))
        per = f", per {scale[name]!r} {c_comment(unit[name])}" if unit[name] else ""
        in_enum_rows.append((f"{U}_IN_{ident} = {k}{',' if k < nin - 1 else ''}", f"{doc}{per}"))
    joint_enum = [f"  {U}_JOINT_{ident} = {k}{',' if k < nj - 1 else ''}" for k, ident in enumerate(spec.joint_idents)]
    mod_rows = [(f"#define {U}_MODULE_{ident} 0x{bit:X}u", c_comment(name))
                for ident, bit, name in zip(spec.module_idents, spec.module_bits, spec.module_names)]
    summary = "\n".join(f" *   {line}" for line in _net_summary(spec))
    ex = "\n".join(ex_lines)
    sizes = _aligned([
        (f"{U}_NINPUT = {nin},", "network inputs"),
        (f"{U}_NJOINT = {nj},", "actuated joints (DoF): one target angle and one torque each"),
        (f"{U}_NMODULE = {nmod},", "control modules (behaviours), each switched by its mask bit"),
        (f"{U}_NHIDDEN = {c.net.nhidden},", "hidden nodes of the merged network"),
        (f"{U}_NLINK = {c.net.nlink},", "links of the merged network"),
        (f"{U}_NAME_MAX = {n['name_max']}", "bytes per name-table entry, the terminating NUL included"),
    ], "  ")
    rates = _aligned([
        (f"#define {U}_PHYSICS_HZ {c_real(c.physics_hz, 'double')}", f"the PD step ({P}_physics_step)"),
        (f"#define {U}_CONTROL_HZ {c_real(c.control_hz, 'double')}", f"the network step ({P}_control_step)"),
        (f"#define {U}_CONTROL_EVERY {every}", "physics steps per control step"),
        (f"#define {U}_TAU_MAX {c_real(c.tau_max, 'double')}", f"Nm: every torque is within +-{U}_TAU_MAX"),
    ])
    in_enum = _aligned(in_enum_rows, "  ")
    mod_bits = _aligned(mod_rows)
    status = _aligned([
        (f"{U}_OK = 0,", ""),
        (f"{U}_BAD_INPUT = 0x10000,", "+ i: input[i] is NaN or infinite; targets rest, torque 0"),
        (f"{U}_BAD_NETWORK = 0x20000,", "+ j: finite inputs so large that target j overflowed; as above"),
        (f"{U}_BAD_TARGET = 0x30000,", f"+ j: {P}_pd's target[j] is NaN or infinite; tau[j] = 0"),
        (f"{U}_BAD_THETA = 0x40000,", "+ j: theta[j] is NaN or infinite; tau[j] = 0"),
        (f"{U}_BAD_DTHETA = 0x50000,", "+ j: dtheta[j] is NaN or infinite; tau[j] = 0"),
        (f"{U}_BAD_TORQUE = 0x60000", "+ j: finite operands so large that torque j overflowed; tau[j] = 0"),
    ], "  ")
    fields = _aligned([
        (f"{P}_real target[{U}_NJOINT];", "joint target angles (rad), from the last control step"),
        ("uint32_t mask;", f"modules on ({U}_MODULE_* bits); {U}_MASK_ALL after {P}_init"),
        ("int status;", f"the last control step's status; not {U}_OK: torques are 0"),
    ] + templates_contract.state_fields(spec) + templates_reflex.state_fields(spec) + templates_step.state_fields(spec), "  ")
    data = _aligned([
        (f"extern const char {P}_controller_hash[65];", "sha256 of the controller.json contents"),
        (f"extern const char {P}_ontogeny_version[];", "the generator's version"),
        (f"extern const char {P}_casadi_version[];", ""),
        (f"extern const char {P}_input_names[{U}_NINPUT][{U}_NAME_MAX];", ""),
        (f"extern const char {P}_input_units[{U}_NINPUT][{U}_NAME_MAX];", ""),
        (f"extern const {P}_real {P}_input_scale[{U}_NINPUT];", "physical units per unit of input"),
        (f"extern const char {P}_joint_names[{U}_NJOINT][{U}_NAME_MAX];", ""),
        (f"extern const {P}_real {P}_joint_lo[{U}_NJOINT];", "rad: the target at network output 0"),
        (f"extern const {P}_real {P}_joint_hi[{U}_NJOINT];", "rad: at output 1 (linear in between)"),
        (f"extern const {P}_real {P}_joint_rest[{U}_NJOINT];", "rad: the rest pose (targets after init or a fault)"),
        (f"extern const {P}_real {P}_kp[{U}_NJOINT];", "Nm/rad"),
        (f"extern const {P}_real {P}_kv[{U}_NJOINT];", "Nm s/rad"),
        (f"extern const char {P}_module_names[{U}_NMODULE][{U}_NAME_MAX];", ""),
        (f"extern const uint32_t {P}_module_bits[{U}_NMODULE];", ""),
    ])
    ind_phys = " " * len(f"int {P}_physics_step(")
    ind_pd = " " * len(f"int {P}_pd(")
    if r == "float":
        accuracy = (" * Float build: constants are the double controller's rounded to float, arithmetic and libm\n"
                    " * calls are float. Against the double controller: targets within 1e-4 of each joint's\n"
                    " * range (hi - lo), torques within 0.05 Nm (tests/test_generator.py).")
    else:
        accuracy = (" * Double build: the same results as Ontogeny's trainer (runtime_c's interpreter) to the\n"
                    " * last bit, every module mask, given -ffp-contract=off and the same libm exp.")
    return f"""\
/* {P}.h: an Ontogeny character controller as plain C (generated by `ontogeny codegen`; do not edit).
 *
 * Usage, for one character (a game keeps one {P}_state per character):
 *
 *     #include "{P}.h"
 *
 *     {P}_state ctl;
 *     {P}_init(&ctl);                      // rest-pose targets, every module on
 *
 *     // every 1/{U}_CONTROL_HZ s: sensors -> joint target angles (the network)
 *     {P}_real in[{U}_NINPUT];
{ex}
 *     int status = {P}_control_step(&ctl, in);
 *     if (status != {U}_OK) report({P}_status_string(status));  // torques are 0 until a good step
 *
 *     // every 1/{U}_PHYSICS_HZ s: joint angles (rad) and velocities (rad/s) -> torques (Nm)
 *     {P}_real tau[{U}_NJOINT];
 *     {P}_physics_step(&ctl, theta, dtheta, tau);   // |tau[j]| <= {U}_TAU_MAX, always finite
 *
 *     ctl.mask = {mask_example};  // behaviours on and off at run time
 *
 * Arrays are in the orders of {P}_input_names and {P}_joint_names ({U}_IN_*, {U}_JOINT_*);
 * outputs must not overlap inputs. Or let the controller sense: fill a {P}_body (the COM, the
 * pelvis, the soles and the hand in world coordinates; "Sensing" below) and call
 * {P}_control_step_body(&ctl, &body) instead of {P}_control_step: it runs the reach state
 * machine too. {P}_mujoco.h does all of it for MuJoCo; example_mujoco.c runs one character,
 * example_mujoco_many.cpp many in a game loop. The contract (the model, its joints, rates,
 * springs, what a reset is, how a push is applied, the engine settings to match) follows the
 * controller's data; what the controller does after a fall is under "Falling".
 *
 * Build: compile {P}.c with any C99 or C++ compiler and link libm; or add_subdirectory()
 * this folder (CMake target {P}); or `make` here (lib{P}.a). Compile {P}.c with
 * -ffp-contract=off (the build files do) to reproduce the trainer's numbers to the last bit.
 *
 * No allocation, no global or static mutable state, no stdio, no locks: every function is
 * reentrant, and thread-safe on distinct states. libm only (exp, fabs, fmin, fmax{', as float' if r == 'float' else ''}; sqrt, fabs in
 * the double sensing{' and the stepper' if getattr(c, 'step', None) is not None else ''}).
 * A NaN or infinite argument never becomes a full-torque command: the step returns a status
 * naming it, and the torque is 0 (see {U}_OK below).
{accuracy}
 *
 * Controller {spec.hash}
 *   {nin} inputs, {nj} joints, {c.net.nhidden} hidden nodes, {c.net.nlink} links; physics {c.physics_hz!r} Hz, control {c.control_hz!r} Hz
{summary}
 *   trained with {c_comment(', '.join(f'{k} {v}' for k, v in sorted(c.versions.items())) or 'unknown versions')}
 *   generated by ontogeny {spec.ontogeny_version} through CasADi {spec.casadi_version}, real type {r}
 */
#ifndef {U}_H
#define {U}_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {{
#endif

typedef {r} {P}_real;

/* Sizes */
enum {{
{sizes}
}};

/* Rates and limits, as trained */
{rates}

/* Network inputs, in order: input = physical value / {P}_input_scale[i] */
enum {{
{in_enum}
}};

/* Joints, in actuator order: target angles, theta, dtheta and tau are indexed so */
enum {{
{chr(10).join(joint_enum)}
}};

/* Module mask bits ({P}_state.mask, {P}_network's mask); other bits are ignored */
{mod_bits}
#define {U}_MASK_ALL 0x{spec.mask_all:X}u

/* Status: {U}_OK, or the kind of the first bad operand plus its index.
 * kind = {U}_STATUS_KIND(status), index = {U}_STATUS_INDEX(status). */
enum {{
{status}
}};
#define {U}_STATUS_KIND(status) ((status) & ~0xFFFF)
#define {U}_STATUS_INDEX(status) ((status) & 0xFFFF)

{templates_step.header_types(spec)}/* One character's controller: plain data, copy it freely. */
typedef struct {P}_state {{
{fields}
}} {P}_state;

/* Rest-pose targets, every module on, status {U}_OK. */
void {P}_init({P}_state* s);

/* The network, at {U}_CONTROL_HZ: input -> s->target with the modules of s->mask. Returns
 * and stores the status; on a bad input the targets are the rest pose and, until the next
 * good step, {P}_physics_step gives zero torque. */
int {P}_control_step({P}_state* s, const {P}_real input[{U}_NINPUT]);

/* The PD law, at {U}_PHYSICS_HZ: tau[j] = kp (target - theta) - kv dtheta, clamped to
 * +-{U}_TAU_MAX. Every tau is 0 while s->status is not {U}_OK (that status is returned);
 * otherwise as {P}_pd. */
int {P}_physics_step(const {P}_state* s, const {P}_real theta[{U}_NJOINT],
{ind_phys}const {P}_real dtheta[{U}_NJOINT], {P}_real tau[{U}_NJOINT]);

/* The same without a state. {P}_network writes the targets for input under mask (rest-pose
 * targets and a status on a bad input). {P}_pd writes every tau; a joint whose target, theta
 * or dtheta is NaN or infinite, or whose torque overflows, gets 0, and the status names the
 * first such operand (targets first, then theta, dtheta, torques). */
int {P}_network(const {P}_real input[{U}_NINPUT], uint32_t mask, {P}_real target[{U}_NJOINT]);
int {P}_pd(const {P}_real target[{U}_NJOINT], const {P}_real theta[{U}_NJOINT],
{ind_pd}const {P}_real dtheta[{U}_NJOINT], {P}_real tau[{U}_NJOINT]);

/* A constant English phrase for a status's kind ("ok", "a network input is NaN or infinite"). */
const char* {P}_status_string(int status);

/* The controller's data */
{data}
{templates_contract.header(spec)}{templates_reflex.header(spec)}{templates_step.header(spec)}{templates_muscle.header(spec)}{templates_motor.header(spec)}
#ifdef __cplusplus
}}
#endif
#endif /* {U}_H */
"""


# --- the source -------------------------------------------------------------------------

def source(spec) -> str:
    P, U, c, r = spec.prefix, spec.upper, spec.c, spec.real
    n = _names(spec)
    real = lambda values: _table([c_real(v, r) for v in values], 6)  # noqa: E731
    strings = lambda values: _table([c_string(v) for v in values], 4)  # noqa: E731
    col = lambda key: [o[key] for o in c.outputs]  # noqa: E731
    summary = "\n".join(f" *   {line}" for line in _net_summary(spec))
    has_reflex = c.reflex is not None
    reflex_decl = (f"static void {P}_reflex_reset({P}_state* s);\n"
                   f"static void {P}_reflex_frame({P}_state* s, const {P}_real input[{U}_NINPUT]);\n") if has_reflex else ""
    reflex_init = f"\n  s->reflex_on = 1;\n  s->reflex_fired = 0;\n  {P}_reflex_reset(s);" if has_reflex else ""
    reflex_step = (f"\n  if (s->status == {U}_OK) {P}_reflex_frame(s, input); /* the step reflex, on the network's targets */"
                   f"\n  else {P}_reflex_reset(s);") if has_reflex else ""
    has_step = getattr(c, "step", None) is not None
    if has_step:
        reflex_decl += (f"static void {P}_step_reset({P}_step_state* s);\n"
                        f"static void {P}_step_control({P}_state* s, const {P}_real input[{U}_NINPUT]);\n")
        reflex_init += f"\n  s->step_on = 1;\n  s->command[0] = 0.0, s->command[1] = 0.0, s->command[2] = 0.0;\n  {P}_step_reset(&s->step);"
        reflex_step += (f"\n  if (s->status == {U}_OK) {P}_step_control(s, input); /* the stepper, after the reflex */"
                        f"\n  else {P}_step_reset(&s->step);")
    return f"""\
/* {P}.c: generated by `ontogeny codegen` from {c_comment(spec.source_name)} (see {P}.h); do not edit.
 *
 * Controller {spec.hash}
 * Every module is merged into one network; a link counts when its module's bit is in the
 * mask, so a module switched off is as if its links were removed (thesis 3.3.2).
{summary}
 *
 * {P}_casadi_network and {P}_casadi_pd, at the bottom, are CasADi {spec.casadi_version}'s code for the
 * network and PD graphs (generator/casadi_graph.py). They follow runtime_c's interpreter
 * (ont_net_eval, ont_output_to_angle, ont_pd) operation for operation{', in float' if r == 'float' else ''}:{''' with
 * -ffp-contract=off and the same libm, they give the interpreter's results to the last bit.''' if r == 'double' else '''
 * constants are the double controller's rounded to float, arithmetic and libm calls are float.'''}
 */
#include "{P}.h"

#include <math.h>

/* ---- the controller's data ---------------------------------------------------------- */

const char {P}_controller_hash[65] = {c_string(spec.hash)};
const char {P}_ontogeny_version[] = {c_string(spec.ontogeny_version)};
const char {P}_casadi_version[] = {c_string(spec.casadi_version)};

const char {P}_input_names[{U}_NINPUT][{U}_NAME_MAX] = {{
{strings(n['inputs'])}
}};
const char {P}_input_units[{U}_NINPUT][{U}_NAME_MAX] = {{
{strings(n['units'])}
}};
const {P}_real {P}_input_scale[{U}_NINPUT] = {{
{real([i.get('scale', 1.0) for i in c.inputs])}
}};

const char {P}_joint_names[{U}_NJOINT][{U}_NAME_MAX] = {{
{strings(n['joints'])}
}};
const {P}_real {P}_joint_lo[{U}_NJOINT] = {{
{real(col('lo'))}
}};
const {P}_real {P}_joint_rest[{U}_NJOINT] = {{
{real(col('rest'))}
}};
const {P}_real {P}_joint_hi[{U}_NJOINT] = {{
{real(col('hi'))}
}};
const {P}_real {P}_kp[{U}_NJOINT] = {{
{real(col('kp'))}
}};
const {P}_real {P}_kv[{U}_NJOINT] = {{
{real(col('kv'))}
}};

const char {P}_module_names[{U}_NMODULE][{U}_NAME_MAX] = {{
{strings(spec.module_names)}
}};
const uint32_t {P}_module_bits[{U}_NMODULE] = {{
{_table([f'0x{b:X}u' for b in spec.module_bits], 8)}
}};

/* ---- the API ------------------------------------------------------------------------ */

static void {P}_casadi_network(const {P}_real** arg, {P}_real** res);
static void {P}_casadi_pd(const {P}_real** arg, {P}_real** res);
{reflex_decl}
static void {P}_rest_targets({P}_real target[{U}_NJOINT]) {{
  int j;
  for (j = 0; j < {U}_NJOINT; j++) target[j] = {P}_joint_rest[j];
}}

void {P}_init({P}_state* s) {{
  {P}_rest_targets(s->target);
  s->mask = {U}_MASK_ALL;
  s->status = {U}_OK;
  {P}_reach_reset(s);{reflex_init}
}}

int {P}_network(const {P}_real input[{U}_NINPUT], uint32_t mask, {P}_real target[{U}_NJOINT]) {{
  {P}_real on[{U}_NMODULE];
  const {P}_real* arg[2];
  {P}_real* res[1];
  int i;
  for (i = 0; i < {U}_NINPUT; i++) {{
    if (!isfinite(input[i])) {{
      {P}_rest_targets(target);
      return {U}_BAD_INPUT + i;
    }}
  }}
  for (i = 0; i < {U}_NMODULE; i++) on[i] = (mask & {P}_module_bits[i]) ? 1 : 0;
  arg[0] = input;
  arg[1] = on;
  res[0] = target;
  {P}_casadi_network(arg, res);
  for (i = 0; i < {U}_NJOINT; i++) {{
    if (!isfinite(target[i])) {{ /* finite inputs beyond any sensor's range overflowed */
      {P}_rest_targets(target);
      return {U}_BAD_NETWORK + i;
    }}
  }}
  return {U}_OK;
}}

/* Which operand made joint torques non-finite (the slow path of {P}_pd). */
static int {P}_pd_status(const {P}_real target[{U}_NJOINT], const {P}_real theta[{U}_NJOINT],
                         const {P}_real dtheta[{U}_NJOINT], const {P}_real ok[{U}_NJOINT]) {{
  int j;
  for (j = 0; j < {U}_NJOINT; j++)
    if (!isfinite(target[j])) return {U}_BAD_TARGET + j;
  for (j = 0; j < {U}_NJOINT; j++)
    if (!isfinite(theta[j])) return {U}_BAD_THETA + j;
  for (j = 0; j < {U}_NJOINT; j++)
    if (!isfinite(dtheta[j])) return {U}_BAD_DTHETA + j;
  for (j = 0; j < {U}_NJOINT; j++)
    if (!ok[j]) return {U}_BAD_TORQUE + j;
  return {U}_OK;
}}

int {P}_pd(const {P}_real target[{U}_NJOINT], const {P}_real theta[{U}_NJOINT],
           const {P}_real dtheta[{U}_NJOINT], {P}_real tau[{U}_NJOINT]) {{
  {P}_real ok[{U}_NJOINT];
  const {P}_real* arg[3];
  {P}_real* res[2];
  int j;
  arg[0] = target;
  arg[1] = theta;
  arg[2] = dtheta;
  res[0] = tau;
  res[1] = ok;
  {P}_casadi_pd(arg, res);
  for (j = 0; j < {U}_NJOINT; j++)
    if (!ok[j]) return {P}_pd_status(target, theta, dtheta, ok);
  return {U}_OK;
}}

int {P}_control_step({P}_state* s, const {P}_real input[{U}_NINPUT]) {{
  s->status = {P}_network(input, s->mask, s->target);{reflex_step}
  return s->status;
}}

int {P}_physics_step(const {P}_state* s, const {P}_real theta[{U}_NJOINT],
                     const {P}_real dtheta[{U}_NJOINT], {P}_real tau[{U}_NJOINT]) {{
  int j;
  if (s->status != {U}_OK) {{
    for (j = 0; j < {U}_NJOINT; j++) tau[j] = 0;
    return s->status;
  }}
  return {P}_pd(s->target, theta, dtheta, tau);
}}

const char* {P}_status_string(int status) {{
  if (status == {U}_OK) return "ok";
  switch ({U}_STATUS_KIND(status)) {{
    case {U}_BAD_INPUT: return "a network input is NaN or infinite";
    case {U}_BAD_NETWORK: return "the network overflowed (inputs far out of range)";
    case {U}_BAD_TARGET: return "a target angle is NaN or infinite";
    case {U}_BAD_THETA: return "a joint angle is NaN or infinite";
    case {U}_BAD_DTHETA: return "a joint velocity is NaN or infinite";
    case {U}_BAD_TORQUE: return "a torque overflowed (joint state far out of range)";
    default: break;
  }}
  return "unknown status";
}}

{templates_contract.source(spec)}{templates_reflex.source(spec)}{templates_step.source(spec)}{templates_muscle.source(spec)}{templates_motor.source(spec)}
/* ---- CasADi {spec.casadi_version}: network(input, module_on) -> target ---------------------------- */

{spec.network_body}
/* ---- CasADi {spec.casadi_version}: pd(target, theta, dtheta) -> (tau, ok) ------------------------- */

{spec.pd_body}"""

# The MuJoCo adapter, examples and build files: ontogeny.generator.templates_mujoco,
# templates_mujoco_examples, templates_build.
