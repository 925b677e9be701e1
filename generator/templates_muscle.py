"""One definition of the muscle layer (torque -> excitation), rendered twice, like the sensing.

CORE is the C that turns the PD law's joint torques into muscle excitations for a model whose
DoF are each driven by an antagonist pair of MuJoCo muscles on fixed tendons
(models/humanoid27_muscles.xml), together with MuJoCo's own muscle curves, copied so that an
engine without MuJoCo's muscles can still run (and simulate) them:

  PFX_muscle_gain, _bias, _dynamics   mju_muscleGain, mju_muscleBias, mju_muscleDynamics
                                      (MuJoCo's engine_util_misc.c, operation for operation)
  PFX_muscle_excitation               one-step inversion of the activation dynamics: the
                                      excitation that brings act to a target in one Euler step
  PFX_muscle_activations              the layer, per DoF j with desired torque tau_j:
      the agonist is the muscle that pulls the way tau_j points, the other the antagonist;
      the antagonist is driven toward COCONTRACTION, and its force is taken at the activation
      it reaches this step (a muscle that was the agonist deactivates over tens of ms: the
      agonist pulls against that too); the agonist's activation is the one whose force at the
      current length and velocity (force-length-velocity gain and passive bias, MuJoCo's
      curves) makes coef_ag * F_ag + coef_an * F_an = tau_j (feed-forward correction), clamped
      to [0, 1] and turned into an excitation by the inversion; where the agonist cannot relax
      to it within the step, the antagonist is raised to cancel the excess.
  With actearly="true" MuJoCo's force uses the activation after this step's update, so an
  unsaturated torque is met in the same step; otherwise one step (2 ms) later.
  PFX_muscle_solve                    the general layer, for muscles that span several DoF
      (spatial tendons, two-joint muscles: models/humanoid27_muscles_spatial.xml), whose moment
      arms the engine gives every step: the activations within one step's reach that best make
      the torques (bounded least squares, a fixed count of coordinate-descent sweeps, warm-started
      at the current activations), inverted into excitations as above. The regularisation weight
      is relative to each muscle's own torque per unit activation, so it biases a wrist muscle as
      little as a calf muscle (about SOLVE_LAMBDA of the torque); README "Muscles" has the designs
      measured.

NaN policy: a non-finite torque, angle, velocity or activation gives activation 0 and an
excitation of 0 for the muscles it touches (never a full contraction); a zero gain (the muscle
past its length or velocity limits) gives 1 where force is wanted, else 0.

It is rendered into runtime_c/ont_muscle.c (prefix `ont`, external linkage; tests/test_muscles.py
fails if it is stale: `python -m ontogeny.generator.templates_muscle --write`) and into every
generated controller's <prefix>.c (static, wrapped by public <prefix>_muscle_* functions).
hierarchies/core/muscles.py is the Python reference, kept to the same operation order (tested to
the bit). Compile with -ffp-contract=off (both sides do).
"""

from __future__ import annotations

import sys
from pathlib import Path
from ontogeny.core.muscles import COCONTRACTION, SOLVE_AREF, SOLVE_LAMBDA, SOLVE_SWEEPS  # noqa: F401 - the C's constants
from ontogeny.core.rendered import write_or_check

# The layer's constants are defined with its Python reference (ontogeny.core.muscles).
MINVAL = "1e-15"  # mjMINVAL
MAX_MUSCLE = 128  # the generated workspace's size (ONT_MAX_MUSCLE in runtime_c)

# PFX_ is the prefix, LINK the linkage ("static " in generated code, "" in runtime_c).
CORE = """\
static double PFX_muscle_max(double a, double b) { return a > b ? a : b; }

/* [0, 1]; NaN -> 0 */
static double PFX_muscle_unit(double x) { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

/* mju_muscleGainLength: the normalised force-length curve, 1 at length 1 */
LINKdouble PFX_muscle_gain_length(double length, double lmin, double lmax) {
  if (lmin <= length && length <= lmax) {
    double a = 0.5 * (lmin + 1), b = 0.5 * (1 + lmax), x;
    if (length <= a) {
      x = (length - lmin) / PFX_muscle_max(MINVAL, a - lmin);
      return 0.5 * x * x;
    } else if (length <= 1) {
      x = (1 - length) / PFX_muscle_max(MINVAL, 1 - a);
      return 1 - 0.5 * x * x;
    } else if (length <= b) {
      x = (length - 1) / PFX_muscle_max(MINVAL, b - 1);
      return 1 - 0.5 * x * x;
    } else {
      x = (lmax - length) / PFX_muscle_max(MINVAL, lmax - b);
      return 0.5 * x * x;
    }
  }
  return 0.0;
}

/* the muscle's F_max: prm[2], or scale / acc0 where it is negative (MuJoCo's rule) */
static double PFX_muscle_fmax(const MUSCLE_T* mu) {
  return mu->prm[2] < 0 ? mu->prm[3] / PFX_muscle_max(MINVAL, mu->acc0) : mu->prm[2];
}

/* mju_muscleGain: active force per unit activation at actuator length len and velocity vel, N (<= 0) */
LINKdouble PFX_muscle_gain(const MUSCLE_T* mu, double len, double vel) {
  const double* prm = mu->prm;
  double force = PFX_muscle_fmax(mu), vmax = prm[6], fvmax = prm[8];
  double L0 = (mu->lengthrange[1] - mu->lengthrange[0]) / PFX_muscle_max(MINVAL, prm[1] - prm[0]);
  double L = prm[0] + (len - mu->lengthrange[0]) / PFX_muscle_max(MINVAL, L0);
  double V = vel / PFX_muscle_max(MINVAL, L0 * vmax);
  double FL = PFX_muscle_gain_length(L, prm[4], prm[5]), FV, y = fvmax - 1;
  if (V <= -1) FV = 0;
  else if (V <= 0) FV = (V + 1) * (V + 1);
  else if (V <= y) FV = fvmax - (y - V) * (y - V) / PFX_muscle_max(MINVAL, y);
  else FV = fvmax;
  return -force * FL * FV;
}

/* mju_muscleBias: passive force at actuator length len, N (<= 0) */
LINKdouble PFX_muscle_bias(const MUSCLE_T* mu, double len) {
  const double* prm = mu->prm;
  double force = PFX_muscle_fmax(mu), lmax = prm[5], fpmax = prm[7];
  double L0 = (mu->lengthrange[1] - mu->lengthrange[0]) / PFX_muscle_max(MINVAL, prm[1] - prm[0]);
  double L = prm[0] + (len - mu->lengthrange[0]) / PFX_muscle_max(MINVAL, L0);
  double b = 0.5 * (1 + lmax), x;
  if (L <= 1) return 0;
  if (L <= b) {
    x = (L - 1) / PFX_muscle_max(MINVAL, b - 1);
    return -force * fpmax * 0.5 * x * x;
  }
  x = (L - b) / PFX_muscle_max(MINVAL, b - 1);
  return -force * fpmax * (0.5 + x);
}

/* mju_muscleDynamics: d act / dt for excitation ctrl (Millard et al. 2013 time scales) */
LINKdouble PFX_muscle_dynamics(const MUSCLE_T* mu, double ctrl, double act) {
  double ctrlclamp = ctrl < 0 ? 0 : (ctrl > 1 ? 1 : ctrl), actclamp = act < 0 ? 0 : (act > 1 ? 1 : act);
  double tau_act = mu->dynprm[0] * (0.5 + 1.5 * actclamp), tau_deact = mu->dynprm[1] / (0.5 + 1.5 * actclamp);
  double dctrl = ctrlclamp - act, tau;
  if (mu->dynprm[2] < MINVAL) {
    tau = dctrl > 0 ? tau_act : tau_deact;
  } else { /* mju_sigmoid of the smoothed switch */
    double x = dctrl / mu->dynprm[2] + 0.5;
    double s = x <= 0 ? 0 : (x >= 1 ? 1 : x * x * x * (3 * x * (2 * x - 5) + 10));
    tau = tau_deact + (tau_act - tau_deact) * s;
  }
  return dctrl / PFX_muscle_max(MINVAL, tau);
}

/* The excitation in [0, 1] that takes act to act_next in one Euler step of dt (hard switching,
 * dynprm[2] = 0, as the layer requires); NaN -> 0. */
LINKdouble PFX_muscle_excitation(const MUSCLE_T* mu, double act, double act_next, double dt) {
  double actclamp = act < 0 ? 0 : (act > 1 ? 1 : act);
  double tau = act_next > act ? mu->dynprm[0] * (0.5 + 1.5 * actclamp) : mu->dynprm[1] / (0.5 + 1.5 * actclamp);
  return PFX_muscle_unit(act + (act_next - act) * tau / dt);
}

/* The layer: for DoF j = 0..ndof-1 driven by muscles pos[j] (pulls the angle up, coef < 0) and
 * neg[j] (coef > 0), the excitations ctrl[] (indexed like mus[] and act[]) that produce the
 * joint torques tau[] at angles theta[] and velocities dtheta[] (DoF order), from the current
 * activations act[], one physics step dt ahead; the antagonist driven toward cocontraction. */
LINKvoid PFX_muscle_activations(const MUSCLE_T* mus, const int* pos, const int* neg, int ndof,
                              const double* tau, const double* theta, const double* dtheta,
                              const double* act, double cocontraction, double dt, double* ctrl) {
  int j;
  for (j = 0; j < ndof; j++) {
    int ag = tau[j] < 0 ? neg[j] : pos[j], an = tau[j] < 0 ? pos[j] : neg[j];
    const MUSCLE_T *g = &mus[ag], *n = &mus[an];
    double len_n = n->coef * theta[j], vel_n = n->coef * dtheta[j];
    double u_n = PFX_muscle_excitation(n, act[an], cocontraction, dt);
    double a_n = act[an] + PFX_muscle_dynamics(n, u_n, act[an]) * dt; /* where it gets this step */
    double gain_n = PFX_muscle_gain(n, len_n, vel_n);
    double f_n = gain_n * a_n + PFX_muscle_bias(n, len_n);
    double len_g = g->coef * theta[j], vel_g = g->coef * dtheta[j];
    double need = (tau[j] - n->coef * f_n) / g->coef;
    double gain = PFX_muscle_gain(g, len_g, vel_g), bias = PFX_muscle_bias(g, len_g);
    double a = gain < 0 ? (need - bias) / gain : (need < bias ? 1.0 : 0.0);
    double u_g = PFX_muscle_excitation(g, act[ag], PFX_muscle_unit(a), dt);
    /* an agonist that cannot relax as fast as tau falls overshoots: the antagonist takes it up */
    double a_g = act[ag] + PFX_muscle_dynamics(g, u_g, act[ag]) * dt;
    double rest = tau[j] - g->coef * (gain * a_g + bias) - n->coef * f_n;
    double extra = gain_n < 0 ? rest / (n->coef * gain_n) : 0.0;
    if (extra > 0) u_n = PFX_muscle_excitation(n, act[an], PFX_muscle_unit(a_n + extra), dt);
    ctrl[ag] = u_g;
    ctrl[an] = u_n;
  }
}

/* [lo, hi]; NaN -> lo */
static double PFX_muscle_clamp(double x, double lo, double hi) { return x > lo ? (x < hi ? x : hi) : lo; }

/* The general layer: muscles that may span several DoF (spatial tendons, two-joint muscles).
 * Muscle i's force is affine in its activation at the current length and velocity,
 * F_i = a_i gain_i + bias_i (MuJoCo's curves, N, <= 0), and pulls DoF j with the torque
 * moment_ij F_i, moment_ij = d length_i / d q_j (MuJoCo's actuator_moment; CSR: row i holds
 * rownnz[i] entries from rowadr[i], DoF colind[k] in [0, ndof), value moment[k]). The
 * activations a after this step solve, by SWEEPS sweeps of projected Gauss-Seidel (coordinate
 * descent) warm-started at act, the bounded least squares
 *     min_a || tau - sum_i moment_i (a_i gain_i + bias_i) ||^2 + LAMBDA || a - AREF ||^2,
 *     a_i in [lo_i, hi_i], the activations reachable from act_i within one step of dt
 * (excitation 0 and 1), so each excitation inverts one Euler step of the dynamics exactly.
 * work: 7 * nmuscle + ndof doubles, the caller's. NaN policy: a muscle whose length, velocity,
 * activation, gain, bias or one of its moment arms is not finite, or that spans a DoF whose
 * torque is not finite, is left out of the solve and gets excitation 0; a NaN step lands on lo. */
LINKvoid PFX_muscle_solve(const MUSCLE_T* mus, int nmuscle, int ndof, const double* len, const double* vel,
                        const int* rownnz, const int* rowadr, const int* colind, const double* moment,
                        const double* tau, const double* act, double dt, double* work, double* ctrl) {
  double *gain = work, *bias = work + nmuscle, *lo = work + 2 * nmuscle, *hi = work + 3 * nmuscle;
  double *a = work + 4 * nmuscle, *norm = work + 5 * nmuscle, *weight = work + 6 * nmuscle, *r = work + 7 * nmuscle;
  int i, j, k, sweep;
  for (j = 0; j < ndof; j++) r[j] = tau[j];
  for (i = 0; i < nmuscle; i++) {
    const MUSCLE_T* mu = &mus[i];
    double ok;
    gain[i] = PFX_muscle_gain(mu, len[i], vel[i]);
    bias[i] = PFX_muscle_bias(mu, len[i]);
    lo[i] = act[i] + PFX_muscle_dynamics(mu, 0.0, act[i]) * dt;
    hi[i] = act[i] + PFX_muscle_dynamics(mu, 1.0, act[i]) * dt;
    ok = gain[i] * 0.0 + bias[i] * 0.0 + lo[i] * 0.0 + hi[i] * 0.0 + len[i] * 0.0 + vel[i] * 0.0;
    for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) ok += moment[k] * 0.0 + r[colind[k]] * 0.0;
    norm[i] = ok == 0.0 ? 0.0 : -1.0; /* -1: left out (a product with 0 is 0 only if finite) */
  }
  for (j = 0; j < ndof; j++)
    if (!(r[j] * 0.0 == 0.0)) r[j] = 0.0;
  for (i = 0; i < nmuscle; i++) {
    if (norm[i] < 0) continue;
    a[i] = PFX_muscle_clamp(act[i], lo[i], hi[i]);
    for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) {
      double c = moment[k] * gain[i];
      r[colind[k]] -= c * a[i] + moment[k] * bias[i];
      norm[i] += c * c;
    }
    weight[i] = LAMBDA * norm[i] + 1e-9;
    norm[i] += weight[i];
  }
  for (sweep = 0; sweep < SWEEPS; sweep++)
    for (i = 0; i < nmuscle; i++) {
      double dot = 0.0, next, step;
      if (norm[i] < 0) continue;
      for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) dot += moment[k] * gain[i] * r[colind[k]];
      next = PFX_muscle_clamp(a[i] + (dot - weight[i] * (a[i] - AREF)) / norm[i], lo[i], hi[i]);
      step = next - a[i];
      for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++) r[colind[k]] -= moment[k] * gain[i] * step;
      a[i] = next;
    }
  for (i = 0; i < nmuscle; i++) ctrl[i] = norm[i] < 0 ? 0.0 : PFX_muscle_excitation(&mus[i], act[i], a[i], dt);
}
"""


def runtime_file() -> Path:
    from ontogeny.core.paths import RUNTIME_C_DIR

    return RUNTIME_C_DIR / "ont_muscle.c"


def core(prefix: str, static: bool, muscle_type: str | None = None) -> str:
    """CORE with this prefix; static functions for generated code, external for runtime_c.
    muscle_type names the struct (default <prefix>_muscle)."""
    text = CORE.replace("MUSCLE_T", muscle_type or f"{prefix}_muscle")
    text = text.replace("SWEEPS", str(SOLVE_SWEEPS)).replace("LAMBDA", repr(SOLVE_LAMBDA)).replace("AREF", repr(SOLVE_AREF))
    return text.replace("PFX_", f"{prefix}_").replace("LINK", "static " if static else "").replace("MINVAL", MINVAL)


def header(spec) -> str:
    """The generated header's muscle section: the muscle type, MuJoCo's curves, the layer."""
    P, U = spec.prefix, spec.upper
    return f"""
/* ---- muscles: joint torques -> muscle excitations (a muscle-actuated character) ----------
 *
 * For a character whose every joint is driven by an antagonist pair of muscles on fixed
 * tendons (Ontogeny's models/humanoid27_muscles.xml, `ontogeny model-info --muscles`): every
 * physics step, after {P}_physics_step,
 *
 *     {P}_muscle_excitations(mus, nmuscle, pos, neg, tau, theta, dtheta, act, dt, ctrl);
 *
 * turns the torques into excitations ctrl[] in [0, 1] (MuJoCo's ctrl for a muscle) from the
 * activations act[] now (MuJoCo's act), one step of dt ahead: the agonist's force through the
 * force-length-velocity and passive curves at the current length coef * theta and velocity
 * coef * dtheta meets tau with the antagonist at {U}_MUSCLE_COCONTRACTION, and the excitation
 * inverts one Euler step of the activation dynamics (as Ontogeny's runtime does, to the bit).
 * mus[] describes the muscles (MuJoCo: actuator_gainprm, _dynprm, _lengthrange, _acc0 and the
 * tendon coefficient times the gear), pos[j] / neg[j] index the muscle that pulls joint j up /
 * down. An engine without MuJoCo's muscles simulates them with the same curves: force =
 * {P}_muscle_gain(mu, len, vel) * act + {P}_muscle_bias(mu, len) along the tendon (N, <= 0:
 * a pull; joint torque coef * force), act += dt * {P}_muscle_dynamics(mu, ctrl, act) (with
 * MuJoCo's actearly the force uses the act after the update). Double precision throughout.
 * NaN policy: a non-finite torque, angle, velocity or activation gives an excitation of 0 to
 * the muscles it touches. Returns {U}_OK, or -1 (nothing written) if pos or neg leaves [0, nmuscle). */
#define {U}_MUSCLE_COCONTRACTION {COCONTRACTION!r}

typedef struct {P}_muscle {{
  int dof;                /* the joint it spans ({P}_joint_names order) */
  double coef;            /* m of length per rad; < 0: pulls the angle up */
  double lengthrange[2];  /* actuator length range, m */
  double prm[9];          /* MuJoCo's gainprm: range[2], force, scale, lmin, lmax, vmax, fpmax, fvmax */
  double dynprm[3];       /* tau_act, tau_deact (s), tausmooth (0: hard switching, as the layer needs) */
  double acc0;            /* MuJoCo's actuator_acc0 (only where force < 0) */
}} {P}_muscle;

int {P}_muscle_excitations(const {P}_muscle* mus, int nmuscle, const int pos[{U}_NJOINT], const int neg[{U}_NJOINT],
                          const {P}_real tau[{U}_NJOINT], const {P}_real theta[{U}_NJOINT],
                          const {P}_real dtheta[{U}_NJOINT], const double* act, double dt, double* ctrl);

/* Muscles that span several DoF (spatial tendons, two-joint muscles: Ontogeny's
 * models/humanoid27_muscles_spatial.xml): every physics step, after {P}_physics_step,
 *
 *     {P}_muscle_solve(mus, nmuscle, len, vel, rownnz, rowadr, colind, moment, tau, act, dt, &work, ctrl);
 *
 * finds the activations a in the range reachable within dt from act (excitation 0 and 1) whose
 * forces a_i * gain_i + bias_i (the curves below at length len[i], velocity vel[i]) best make
 * the torques tau: {U}_MUSCLE_SOLVE_SWEEPS sweeps of projected coordinate descent on
 * || tau - R^T (a gain + bias) ||^2 + {U}_MUSCLE_SOLVE_LAMBDA || a - {U}_MUSCLE_SOLVE_AREF ||^2,
 * warm-started at act (a fixed count: deterministic, the same bits as Ontogeny's runtime), and
 * writes the excitations ctrl[] that reach a in one Euler step of the activation dynamics.
 * The contract with the engine, read every step at the state the torques were computed for:
 *   len[i], vel[i]   muscle i's actuator length (m) and velocity (m/s): MuJoCo's actuator_length,
 *                    actuator_velocity (after mj_step1 or mj_forward);
 *   R, sparse rows   moment[k] = d len[i] / d theta[colind[k]] (m/rad; gear included) for k in
 *                    rowadr[i] .. rowadr[i] + rownnz[i] - 1, colind in {P}_joint_names order:
 *                    MuJoCo's actuator_moment, moment_rownnz/_rowadr/_colind with the columns
 *                    mapped from qvel addresses to joints and the free root's dropped;
 *   act[i]           the activation now (MuJoCo's act); the muscle's force is
 *                    gain * act_next + bias with actearly (MuJoCo's actearly="true").
 * NaN policy: a muscle whose length, velocity, activation, curves or moment arms are not finite,
 * or that spans a joint whose torque is not finite, gets excitation 0 (and is left out of the
 * solve). No allocation: work is the caller's ({U}_MUSCLE_MAX muscles). Returns {U}_OK, or -1
 * (nothing written) if nmuscle is outside [0, {U}_MUSCLE_MAX] or a row or column is out of range. */
#define {U}_MUSCLE_MAX {MAX_MUSCLE}
#define {U}_MUSCLE_SOLVE_SWEEPS {SOLVE_SWEEPS}
#define {U}_MUSCLE_SOLVE_LAMBDA {SOLVE_LAMBDA!r}
#define {U}_MUSCLE_SOLVE_AREF {SOLVE_AREF!r}

typedef struct {P}_muscle_work {{
  double w[7 * {U}_MUSCLE_MAX + {U}_NJOINT];
}} {P}_muscle_work;

int {P}_muscle_solve(const {P}_muscle* mus, int nmuscle, const double len[], const double vel[], const int rownnz[],
                    const int rowadr[], const int colind[], const double moment[], const {P}_real tau[{U}_NJOINT],
                    const double act[], double dt, {P}_muscle_work* work, double ctrl[]);
double {P}_muscle_gain(const {P}_muscle* mu, double len, double vel);   /* mju_muscleGain */
double {P}_muscle_bias(const {P}_muscle* mu, double len);               /* mju_muscleBias */
double {P}_muscle_dynamics(const {P}_muscle* mu, double ctrl, double act); /* mju_muscleDynamics */
"""


def source(spec) -> str:
    """The generated source's muscle section: CORE (static, prefix <prefix>_core) and its wrappers."""
    P, U = spec.prefix, spec.upper
    return f"""
/* ---- muscles: generator/templates_muscle.py's CORE, the text of runtime_c/ont_muscle.c ---- */

{core(P + "_core", static=True, muscle_type=P + "_muscle")}
double {P}_muscle_gain(const {P}_muscle* mu, double len, double vel) {{ return {P}_core_muscle_gain(mu, len, vel); }}
double {P}_muscle_bias(const {P}_muscle* mu, double len) {{ return {P}_core_muscle_bias(mu, len); }}
double {P}_muscle_dynamics(const {P}_muscle* mu, double ctrl, double act) {{
  return {P}_core_muscle_dynamics(mu, ctrl, act);
}}

int {P}_muscle_excitations(const {P}_muscle* mus, int nmuscle, const int pos[{U}_NJOINT], const int neg[{U}_NJOINT],
                          const {P}_real tau[{U}_NJOINT], const {P}_real theta[{U}_NJOINT],
                          const {P}_real dtheta[{U}_NJOINT], const double* act, double dt, double* ctrl) {{
  double t[{U}_NJOINT], q[{U}_NJOINT], dq[{U}_NJOINT];
  int j;
  for (j = 0; j < {U}_NJOINT; j++)
    if (pos[j] < 0 || pos[j] >= nmuscle || neg[j] < 0 || neg[j] >= nmuscle) return -1;
  for (j = 0; j < {U}_NJOINT; j++) t[j] = (double)tau[j], q[j] = (double)theta[j], dq[j] = (double)dtheta[j];
  {P}_core_muscle_activations(mus, pos, neg, {U}_NJOINT, t, q, dq, act, {U}_MUSCLE_COCONTRACTION, dt, ctrl);
  return {U}_OK;
}}

int {P}_muscle_solve(const {P}_muscle* mus, int nmuscle, const double len[], const double vel[], const int rownnz[],
                    const int rowadr[], const int colind[], const double moment[], const {P}_real tau[{U}_NJOINT],
                    const double act[], double dt, {P}_muscle_work* work, double ctrl[]) {{
  double t[{U}_NJOINT];
  int i, j, k;
  if (nmuscle < 0 || nmuscle > {U}_MUSCLE_MAX) return -1;
  for (i = 0; i < nmuscle; i++) {{
    if (rownnz[i] < 0 || rowadr[i] < 0) return -1;
    for (k = rowadr[i]; k < rowadr[i] + rownnz[i]; k++)
      if (colind[k] < 0 || colind[k] >= {U}_NJOINT) return -1;
  }}
  for (j = 0; j < {U}_NJOINT; j++) t[j] = (double)tau[j];
  {P}_core_muscle_solve(mus, nmuscle, {U}_NJOINT, len, vel, rownnz, rowadr, colind, moment, t, act, dt, work->w, ctrl);
  return {U}_OK;
}}
"""


def runtime_source() -> str:
    """runtime_c/ont_muscle.c, as it must be checked in."""
    return ("/* ont_muscle.c: rendered from generator/templates_muscle.py (CORE); do not edit here.\n"
            " * Every generated controller carries the same text (static, with its prefix).\n"
            " * `python -m ontogeny.generator.templates_muscle --write` rewrites this file;\n"
            " * tests/test_muscles.py checks that it is current. See ont_muscle.h. */\n"
            "#include \"ont_muscle.h\"\n\n" + core("ont", static=False))


def main(argv=None) -> int:
    return write_or_check(runtime_file(), runtime_source(), "ontogeny.generator.templates_muscle", argv)


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.generator.templates_muscle", main))
