"""One definition of the evolved lower motor layer's evaluation, rendered twice, like the muscle layer.

CORE is the C of one DoF's module and of the whole layer (runtime_c/ont_motor.h says what it
computes; hierarchies/core/motor_layer.py is the Python reference, the same bits in double). It is
rendered into runtime_c/ont_motor.c (prefix `ont`, external linkage; tests/test_motor_layer.py
fails if it is stale: `python -m ontogeny.generator.templates_motor --write`) and, for a
controller trained through an evolved layer (its spec's motor_layer), into the generated
<prefix>.c (static), with the layer's weights as constant data and a public
<prefix>_motor_excitations. Compile with -ffp-contract=off (both sides do).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ontogeny.core.motor_layer import ERR_SCALE, NHID, NIN, NPARAM, VEL_SCALE  # noqa: F401 - the C's constants
from ontogeny.core.rendered import write_or_check


CORE = """\
static int PFX_motor_finite(double x) { return x * 0.0 == 0.0; }

/* one DoF: h = tanh(b + W x), u = 1 / (1 + exp(-(c + V h))); u[0] pulls the angle up */
LINK void PFX_motor_module(const double* param, const double x[NIN], double u[2]) {
  const double* W = param;
  const double* b = W + NHID * NIN;
  const double* V = b + NHID;
  const double* c = V + 2 * NHID;
  double h[NHID];
  int k, i, m;
  for (k = 0; k < NHID; k++) {
    double s = b[k];
    for (i = 0; i < NIN; i++) s += W[k * NIN + i] * x[i];
    h[k] = tanh(s);
  }
  for (m = 0; m < 2; m++) {
    double o = c[m], e;
    for (k = 0; k < NHID; k++) o += V[m * NHID + k] * h[k];
    e = 1.0 / (1.0 + exp(-o));
    u[m] = PFX_motor_finite(e) ? e : 0.0;
  }
}

/* every DoF j: ctrl[pos[j]], ctrl[neg[j]] from its group's module; a non-finite input: both 0 */
LINK void PFX_motor_layer(int ndof, const int* group, const double (*param)[NPARAM], const int* pos,
                          const int* neg, const double* target, const double* theta, const double* dtheta,
                          const double* lo, const double* hi, const double* act, double* ctrl) {
  int j;
  for (j = 0; j < ndof; j++) {
    double x[NIN], u[2] = {0.0, 0.0};
    x[0] = ERR_SCALE * (target[j] - theta[j]) / (hi[j] - lo[j]);
    x[1] = VEL_SCALE * dtheta[j];
    x[2] = act[pos[j]];
    x[3] = act[neg[j]];
    if (PFX_motor_finite(x[0]) && PFX_motor_finite(x[1]) && PFX_motor_finite(x[2]) && PFX_motor_finite(x[3]))
      PFX_motor_module(param[group[j]], x, u);
    ctrl[pos[j]] = u[0];
    ctrl[neg[j]] = u[1];
  }
}
"""


def core(prefix: str, static: bool) -> str:
    text = CORE.replace("LINK ", "static " if static else "").replace("PFX_", f"{prefix}_")
    for k, v in (("NPARAM", str(NPARAM)), ("NHID", str(NHID)), ("NIN", str(NIN)), ("ERR_SCALE", repr(ERR_SCALE)),
                 ("VEL_SCALE", repr(VEL_SCALE))):
        text = text.replace(k, v)
    return text


def runtime_file() -> Path:
    from ontogeny.core.paths import RUNTIME_C_DIR

    return RUNTIME_C_DIR / "ont_motor.c"


def runtime_source() -> str:
    """runtime_c/ont_motor.c, as it must be checked in: CORE and ont_motor.h's API around it."""
    return ("/* ont_motor.c: rendered from generator/templates_motor.py (CORE); do not edit here.\n"
            " * A controller trained through an evolved layer carries the same text (static, with its prefix).\n"
            " * `python -m ontogeny.generator.templates_motor --write` rewrites this file;\n"
            " * tests/test_motor_layer.py checks that it is current. See ont_motor.h. */\n"
            "#include \"ont_motor.h\"\n\n#include <math.h>\n\n" + core("ont", static=False) + """
int ont_motor_check(const ont_motor* motor, int ndof) {
  if (!motor || ndof != motor->ndof || ndof < 0 || ndof > ONT_MOTOR_MAX_DOF || motor->ngroup < 1 ||
      motor->ngroup > ONT_MOTOR_MAX_GROUP)
    return -1;
  for (int j = 0; j < ndof; j++)
    if (motor->group[j] < 0 || motor->group[j] >= motor->ngroup) return -1 - j;
  for (int g = 0; g < motor->ngroup; g++)
    for (int k = 0; k < ONT_MOTOR_NPARAM; k++)
      if (!ont_motor_finite(motor->param[g][k])) return -1 - (g * ONT_MOTOR_NPARAM + k);
  return 0;
}

void ont_motor_excitations(const ont_motor* motor, const int* pos, const int* neg, const double* target,
                           const double* theta, const double* dtheta, const double* lo, const double* hi,
                           const double* act, double* ctrl) {
  ont_motor_layer(motor->ndof, motor->group, (const double(*)[ONT_MOTOR_NPARAM])motor->param, pos, neg, target, theta,
                  dtheta, lo, hi, act, ctrl);
}
""")


def header(spec) -> str:
    """The generated header's motor-layer section: {U}_MOTOR_LAYER, and the call where it is 1."""
    P, U = spec.prefix, spec.upper
    layer = spec.motor_layer
    if layer is None:
        return f"""
/* ---- the evolved lower motor layer: none (trained through the PD law) ---- */
#define {U}_MOTOR_LAYER 0
"""
    return f"""
/* ---- the evolved lower motor layer: target angles -> muscle excitations ----------------------
 *
 * This controller was trained through an evolved lower motor layer (Ontogeny's
 * hierarchies/core/motor_layer.py: per joint a {NIN}-{NHID}-2 network, {len(layer.params)} weight groups, evolved on a
 * fixed-pelvis tracking task) in place of the PD law and {P}_muscle_excitations. Every physics step
 * (instead of {P}_physics_step's torques and {P}_muscle_excitations):
 *
 *     {P}_motor_excitations(pos, neg, s.target, theta, dtheta, act, ctrl);
 *
 * writes the excitations ctrl[] in [0, 1] of every joint's antagonist pair (pos[j] / neg[j] index
 * the muscle that pulls joint j up / down, as for {P}_muscle_excitations; act[] the activations
 * now) from the targets, angles and velocities: the same bits as Ontogeny's runtime in double.
 * NaN policy: a non-finite target, angle, velocity or activation gives both muscles of that
 * joint excitation 0. Returns {U}_OK, or -1 (nothing written) if pos or neg is negative. */
#define {U}_MOTOR_LAYER 1

int {P}_motor_excitations(const int pos[{U}_NJOINT], const int neg[{U}_NJOINT], const {P}_real target[{U}_NJOINT],
                         const {P}_real theta[{U}_NJOINT], const {P}_real dtheta[{U}_NJOINT], const double* act,
                         double* ctrl);
"""


def source(spec) -> str:
    """The generated source's motor-layer section: CORE (static), the weights, the wrapper."""
    P, U = spec.prefix, spec.upper
    layer = spec.motor_layer
    if layer is None:
        return ""
    params = ",\n  ".join("{" + ", ".join(repr(float(v)) for v in p) + "}" for p in layer.params)
    lo = ", ".join(repr(float(o["lo"])) for o in spec.c.outputs)
    hi = ", ".join(repr(float(o["hi"])) for o in spec.c.outputs)
    return f"""
/* ---- the evolved lower motor layer: generator/templates_motor.py's CORE, the text of runtime_c/ont_motor.c ---- */

{core(P + "_core", static=True)}
static const int {P}_motor_group[{U}_NJOINT] = {{{", ".join(map(str, layer.groups))}}};
static const double {P}_motor_param[{len(layer.params)}][{NPARAM}] = {{
  {params}}};
static const double {P}_motor_lo[{U}_NJOINT] = {{{lo}}};
static const double {P}_motor_hi[{U}_NJOINT] = {{{hi}}};

int {P}_motor_excitations(const int pos[{U}_NJOINT], const int neg[{U}_NJOINT], const {P}_real target[{U}_NJOINT],
                         const {P}_real theta[{U}_NJOINT], const {P}_real dtheta[{U}_NJOINT], const double* act,
                         double* ctrl) {{
  double t[{U}_NJOINT], q[{U}_NJOINT], dq[{U}_NJOINT];
  int j;
  for (j = 0; j < {U}_NJOINT; j++)
    if (pos[j] < 0 || neg[j] < 0) return -1;
  for (j = 0; j < {U}_NJOINT; j++) t[j] = (double)target[j], q[j] = (double)theta[j], dq[j] = (double)dtheta[j];
  {P}_core_motor_layer({U}_NJOINT, {P}_motor_group, {P}_motor_param, pos, neg, t, q, dq, {P}_motor_lo, {P}_motor_hi,
                      act, ctrl);
  return {U}_OK;
}}
"""


def main(argv=None) -> int:
    return write_or_check(runtime_file(), runtime_source(), "ontogeny.generator.templates_motor", argv)


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.generator.templates_motor", main))
