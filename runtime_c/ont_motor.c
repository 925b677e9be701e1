/* ont_motor.c: the evolved lower motor layer (see ont_motor.h; Python twin hierarchies/motor_layer.py,
 * kept to the same operation order: compile with -ffp-contract=off). */
#include "ont_motor.h"

#include <math.h>

static int finite(double x) { return x * 0.0 == 0.0; }

int ont_motor_check(const ont_motor* motor, int ndof) {
  if (!motor || ndof != motor->ndof || ndof < 0 || ndof > ONT_MOTOR_MAX_DOF || motor->ngroup < 1 ||
      motor->ngroup > ONT_MOTOR_MAX_GROUP)
    return -1;
  for (int j = 0; j < ndof; j++)
    if (motor->group[j] < 0 || motor->group[j] >= motor->ngroup) return -1 - j;
  for (int g = 0; g < motor->ngroup; g++)
    for (int k = 0; k < ONT_MOTOR_NPARAM; k++)
      if (!finite(motor->param[g][k])) return -1 - (g * ONT_MOTOR_NPARAM + k);
  return 0;
}

void ont_motor_module(const double* param, const double x[ONT_MOTOR_NIN], double u[2]) {
  const double* W = param;
  const double* b = W + ONT_MOTOR_NHID * ONT_MOTOR_NIN;
  const double* V = b + ONT_MOTOR_NHID;
  const double* c = V + 2 * ONT_MOTOR_NHID;
  double h[ONT_MOTOR_NHID];
  for (int k = 0; k < ONT_MOTOR_NHID; k++) {
    double s = b[k];
    for (int i = 0; i < ONT_MOTOR_NIN; i++) s += W[k * ONT_MOTOR_NIN + i] * x[i];
    h[k] = tanh(s);
  }
  for (int m = 0; m < 2; m++) {
    double o = c[m];
    for (int k = 0; k < ONT_MOTOR_NHID; k++) o += V[m * ONT_MOTOR_NHID + k] * h[k];
    double e = 1.0 / (1.0 + exp(-o));
    u[m] = finite(e) ? e : 0.0;
  }
}

void ont_motor_excitations(const ont_motor* motor, const int* pos, const int* neg, const double* target,
                           const double* theta, const double* dtheta, const double* lo, const double* hi,
                           const double* act, double* ctrl) {
  for (int j = 0; j < motor->ndof; j++) {
    double x[ONT_MOTOR_NIN], u[2] = {0.0, 0.0};
    x[0] = ONT_MOTOR_ERR_SCALE * (target[j] - theta[j]) / (hi[j] - lo[j]);
    x[1] = ONT_MOTOR_VEL_SCALE * dtheta[j];
    x[2] = act[pos[j]];
    x[3] = act[neg[j]];
    if (finite(x[0]) && finite(x[1]) && finite(x[2]) && finite(x[3]))
      ont_motor_module(motor->param[motor->group[j]], x, u);
    ctrl[pos[j]] = u[0];
    ctrl[neg[j]] = u[1];
  }
}
