/* ont_muscle.c: rendered from generator/templates_muscle.py (CORE); do not edit here.
 * Every generated controller carries the same text (static, with its prefix).
 * `python -m ontogeny.generator.templates_muscle --write` rewrites this file;
 * tests/test_muscles.py checks that it is current. See ont_muscle.h. */
#include "ont_muscle.h"

static double ont_muscle_max(double a, double b) { return a > b ? a : b; }

/* [0, 1]; NaN -> 0 */
static double ont_muscle_unit(double x) { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

/* mju_muscleGainLength: the normalised force-length curve, 1 at length 1 */
double ont_muscle_gain_length(double length, double lmin, double lmax) {
  if (lmin <= length && length <= lmax) {
    double a = 0.5 * (lmin + 1), b = 0.5 * (1 + lmax), x;
    if (length <= a) {
      x = (length - lmin) / ont_muscle_max(1e-15, a - lmin);
      return 0.5 * x * x;
    } else if (length <= 1) {
      x = (1 - length) / ont_muscle_max(1e-15, 1 - a);
      return 1 - 0.5 * x * x;
    } else if (length <= b) {
      x = (length - 1) / ont_muscle_max(1e-15, b - 1);
      return 1 - 0.5 * x * x;
    } else {
      x = (lmax - length) / ont_muscle_max(1e-15, lmax - b);
      return 0.5 * x * x;
    }
  }
  return 0.0;
}

/* the muscle's F_max: prm[2], or scale / acc0 where it is negative (MuJoCo's rule) */
static double ont_muscle_fmax(const ont_muscle* mu) {
  return mu->prm[2] < 0 ? mu->prm[3] / ont_muscle_max(1e-15, mu->acc0) : mu->prm[2];
}

/* mju_muscleGain: active force per unit activation at actuator length len and velocity vel, N (<= 0) */
double ont_muscle_gain(const ont_muscle* mu, double len, double vel) {
  const double* prm = mu->prm;
  double force = ont_muscle_fmax(mu), vmax = prm[6], fvmax = prm[8];
  double L0 = (mu->lengthrange[1] - mu->lengthrange[0]) / ont_muscle_max(1e-15, prm[1] - prm[0]);
  double L = prm[0] + (len - mu->lengthrange[0]) / ont_muscle_max(1e-15, L0);
  double V = vel / ont_muscle_max(1e-15, L0 * vmax);
  double FL = ont_muscle_gain_length(L, prm[4], prm[5]), FV, y = fvmax - 1;
  if (V <= -1) FV = 0;
  else if (V <= 0) FV = (V + 1) * (V + 1);
  else if (V <= y) FV = fvmax - (y - V) * (y - V) / ont_muscle_max(1e-15, y);
  else FV = fvmax;
  return -force * FL * FV;
}

/* mju_muscleBias: passive force at actuator length len, N (<= 0) */
double ont_muscle_bias(const ont_muscle* mu, double len) {
  const double* prm = mu->prm;
  double force = ont_muscle_fmax(mu), lmax = prm[5], fpmax = prm[7];
  double L0 = (mu->lengthrange[1] - mu->lengthrange[0]) / ont_muscle_max(1e-15, prm[1] - prm[0]);
  double L = prm[0] + (len - mu->lengthrange[0]) / ont_muscle_max(1e-15, L0);
  double b = 0.5 * (1 + lmax), x;
  if (L <= 1) return 0;
  if (L <= b) {
    x = (L - 1) / ont_muscle_max(1e-15, b - 1);
    return -force * fpmax * 0.5 * x * x;
  }
  x = (L - b) / ont_muscle_max(1e-15, b - 1);
  return -force * fpmax * (0.5 + x);
}

/* mju_muscleDynamics: d act / dt for excitation ctrl (Millard et al. 2013 time scales) */
double ont_muscle_dynamics(const ont_muscle* mu, double ctrl, double act) {
  double ctrlclamp = ctrl < 0 ? 0 : (ctrl > 1 ? 1 : ctrl), actclamp = act < 0 ? 0 : (act > 1 ? 1 : act);
  double tau_act = mu->dynprm[0] * (0.5 + 1.5 * actclamp), tau_deact = mu->dynprm[1] / (0.5 + 1.5 * actclamp);
  double dctrl = ctrlclamp - act, tau;
  if (mu->dynprm[2] < 1e-15) {
    tau = dctrl > 0 ? tau_act : tau_deact;
  } else { /* mju_sigmoid of the smoothed switch */
    double x = dctrl / mu->dynprm[2] + 0.5;
    double s = x <= 0 ? 0 : (x >= 1 ? 1 : x * x * x * (3 * x * (2 * x - 5) + 10));
    tau = tau_deact + (tau_act - tau_deact) * s;
  }
  return dctrl / ont_muscle_max(1e-15, tau);
}

/* The excitation in [0, 1] that takes act to act_next in one Euler step of dt (hard switching,
 * dynprm[2] = 0, as the layer requires); NaN -> 0. */
double ont_muscle_excitation(const ont_muscle* mu, double act, double act_next, double dt) {
  double actclamp = act < 0 ? 0 : (act > 1 ? 1 : act);
  double tau = act_next > act ? mu->dynprm[0] * (0.5 + 1.5 * actclamp) : mu->dynprm[1] / (0.5 + 1.5 * actclamp);
  return ont_muscle_unit(act + (act_next - act) * tau / dt);
}

/* The layer: for DoF j = 0..ndof-1 driven by muscles pos[j] (pulls the angle up, coef < 0) and
 * neg[j] (coef > 0), the excitations ctrl[] (indexed like mus[] and act[]) that produce the
 * joint torques tau[] at angles theta[] and velocities dtheta[] (DoF order), from the current
 * activations act[], one physics step dt ahead; the antagonist driven toward cocontraction. */
void ont_muscle_activations(const ont_muscle* mus, const int* pos, const int* neg, int ndof,
                              const double* tau, const double* theta, const double* dtheta,
                              const double* act, double cocontraction, double dt, double* ctrl) {
  int j;
  for (j = 0; j < ndof; j++) {
    int ag = tau[j] < 0 ? neg[j] : pos[j], an = tau[j] < 0 ? pos[j] : neg[j];
    const ont_muscle *g = &mus[ag], *n = &mus[an];
    double len_n = n->coef * theta[j], vel_n = n->coef * dtheta[j];
    double u_n = ont_muscle_excitation(n, act[an], cocontraction, dt);
    double a_n = act[an] + ont_muscle_dynamics(n, u_n, act[an]) * dt; /* where it gets this step */
    double gain_n = ont_muscle_gain(n, len_n, vel_n);
    double f_n = gain_n * a_n + ont_muscle_bias(n, len_n);
    double len_g = g->coef * theta[j], vel_g = g->coef * dtheta[j];
    double need = (tau[j] - n->coef * f_n) / g->coef;
    double gain = ont_muscle_gain(g, len_g, vel_g), bias = ont_muscle_bias(g, len_g);
    double a = gain < 0 ? (need - bias) / gain : (need < bias ? 1.0 : 0.0);
    double u_g = ont_muscle_excitation(g, act[ag], ont_muscle_unit(a), dt);
    /* an agonist that cannot relax as fast as tau falls overshoots: the antagonist takes it up */
    double a_g = act[ag] + ont_muscle_dynamics(g, u_g, act[ag]) * dt;
    double rest = tau[j] - g->coef * (gain * a_g + bias) - n->coef * f_n;
    double extra = gain_n < 0 ? rest / (n->coef * gain_n) : 0.0;
    if (extra > 0) u_n = ont_muscle_excitation(n, act[an], ont_muscle_unit(a_n + extra), dt);
    ctrl[ag] = u_g;
    ctrl[an] = u_n;
  }
}

/* [lo, hi]; NaN -> lo */
static double ont_muscle_clamp(double x, double lo, double hi) { return x > lo ? (x < hi ? x : hi) : lo; }

/* The general layer: muscles that may span several DoF (spatial tendons, two-joint muscles).
 * Muscle i's force is affine in its activation at the current length and velocity,
 * F_i = a_i gain_i + bias_i (MuJoCo's curves, N, <= 0), and pulls DoF j with the torque
 * moment_ij F_i, moment_ij = d length_i / d q_j (MuJoCo's actuator_moment; CSR: row i holds
 * rownnz[i] entries from rowadr[i], DoF colind[k] in [0, ndof), value moment[k]). The
 * activations a after this step solve, by 8 sweeps of projected Gauss-Seidel (coordinate
 * descent) warm-started at act, the bounded least squares
 *     min_a || tau - sum_i moment_i (a_i gain_i + bias_i) ||^2 + 0.001 || a - 0.0 ||^2,
 *     a_i in [lo_i, hi_i], the activations reachable from act_i within one step of dt
 * (excitation 0 and 1), so each excitation inverts one Euler step of the dynamics exactly.
 * work: 7 * nmuscle + ndof doubles, the caller's. NaN policy: a muscle whose length, velocity,
 * activation, gain, bias or one of its moment arms is not finite, or that spans a DoF whose
 * torque is not finite, is left out of the solve and gets excitation 0; a NaN step lands on lo. */
void ont_muscle_solve(const ont_muscle* mus, int nmuscle, int ndof, const double* len, const double* vel,
                        const int* rownnz, const int* rowadr, const int* colind, const double* moment,
                        const double* tau, const double* act, double dt, double* work, double* ctrl) {
  double *gain = work, *bias = work + nmuscle, *lo = work + 2 * nmuscle, *hi = work + 3 * nmuscle;
  double *a = work + 4 * nmuscle, *norm = work + 5 * nmuscle, *weight = work + 6 * nmuscle, *r = work + 7 * nmuscle;
  int i, j, k, sweep;
  for (j = 0; j < ndof; j++) r[j] = tau[j];
  for (i = 0; i < nmuscle; i++) {
    const ont_muscle* mu = &mus[i];
    double ok;
    gain[i] = ont_muscle_gain(mu, len[i], vel[i]);
    bias[i] = ont_muscle_bias(mu, len[i]);
    lo[i] = act[i] + ont_muscle_dynamics(mu, 0.0, act[i]) * dt;
    hi[i] = act[i] + ont_muscle_dynamics(mu, 1.0, act[i]) * dt;
    ok = gain[i] * 0.0 + bias[i] * 0.0 + lo[i] * 0.0 + hi[i] * 0.0 + len[i] * 0.0 + vel[i] * 0.0;
    for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) ok += moment[k] * 0.0 + r[colind[k]] * 0.0;
    norm[i] = ok == 0.0 ? 0.0 : -1.0; /* -1: left out (a product with 0 is 0 only if finite) */
  }
  for (j = 0; j < ndof; j++)
    if (!(r[j] * 0.0 == 0.0)) r[j] = 0.0;
  for (i = 0; i < nmuscle; i++) {
    if (norm[i] < 0) continue;
    a[i] = ont_muscle_clamp(act[i], lo[i], hi[i]);
    for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) {
      double c = moment[k] * gain[i];
      r[colind[k]] -= c * a[i] + moment[k] * bias[i];
      norm[i] += c * c;
    }
    weight[i] = 0.001 * norm[i] + 1e-9;
    norm[i] += weight[i];
  }
  for (sweep = 0; sweep < 8; sweep++)
    for (i = 0; i < nmuscle; i++) {
      double dot = 0.0, next, step;
      if (norm[i] < 0) continue;
      for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) dot += moment[k] * gain[i] * r[colind[k]];
      next = ont_muscle_clamp(a[i] + (dot - weight[i] * (a[i] - 0.0)) / norm[i], lo[i], hi[i]);
      step = next - a[i];
      for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) r[colind[k]] -= moment[k] * gain[i] * step;
      a[i] = next;
    }
  for (i = 0; i < nmuscle; i++) ctrl[i] = norm[i] < 0 ? 0.0 : ont_muscle_excitation(&mus[i], act[i], a[i], dt);
}
