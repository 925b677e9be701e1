/* ont_motor.c: rendered from generator/templates_motor.py (CORE); do not edit here.
 * A controller trained through an evolved layer carries the same text (static, with its prefix).
 * `python -m ontogeny.generator.templates_motor --write` rewrites this file;
 * tests/test_motor_layer.py checks that it is current. See ont_motor.h. */
#include "ont_motor.h"

#include <math.h>

static int ont_motor_finite(double x) { return x * 0.0 == 0.0; }

/* one DoF: h = tanh(b + W x), u = 1 / (1 + exp(-(c + V h))); u[0] pulls the angle up */
void ont_motor_module(const double* param, const double x[4], double u[2]) {
  const double* W = param;
  const double* b = W + 4 * 4;
  const double* V = b + 4;
  const double* c = V + 2 * 4;
  double h[4];
  int k, i, m;
  for (k = 0; k < 4; k++) {
    double s = b[k];
    for (i = 0; i < 4; i++) s += W[k * 4 + i] * x[i];
    h[k] = tanh(s);
  }
  for (m = 0; m < 2; m++) {
    double o = c[m], e;
    for (k = 0; k < 4; k++) o += V[m * 4 + k] * h[k];
    e = 1.0 / (1.0 + exp(-o));
    u[m] = ont_motor_finite(e) ? e : 0.0;
  }
}

/* every DoF j: ctrl[pos[j]], ctrl[neg[j]] from its group's module; a non-finite input: both 0 */
void ont_motor_layer(int ndof, const int* group, const double (*param)[30], const int* pos,
                          const int* neg, const double* target, const double* theta, const double* dtheta,
                          const double* lo, const double* hi, const double* act, double* ctrl) {
  int j;
  for (j = 0; j < ndof; j++) {
    double x[4], u[2] = {0.0, 0.0};
    x[0] = 10.0 * (target[j] - theta[j]) / (hi[j] - lo[j]);
    x[1] = 0.1 * dtheta[j];
    x[2] = act[pos[j]];
    x[3] = act[neg[j]];
    if (ont_motor_finite(x[0]) && ont_motor_finite(x[1]) && ont_motor_finite(x[2]) && ont_motor_finite(x[3]))
      ont_motor_module(param[group[j]], x, u);
    ctrl[pos[j]] = u[0];
    ctrl[neg[j]] = u[1];
  }
}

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
