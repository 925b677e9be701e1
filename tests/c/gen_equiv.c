/* gen_equiv.c: generated controllers against runtime_c's interpreter.
 *
 *   gen_equiv N_RANDOM N_ADVERSARIAL     (built by tests/test_generator.py with gen_cases.inc)
 *
 * For every case and every module mask (all subsets of the controller's modules, none, all
 * 32 bits, a few random ones):
 *   double, random finite inputs: <prefix>_network's targets and <prefix>_pd's torques are
 *     bit-identical to ont_net_eval + ont_output_to_angle and ont_pd;
 *   double, adversarial inputs (NaN, +-inf, huge, subnormal, -0): the documented status
 *     (the first bad input; or the first overflowed output where the interpreter gives a
 *     non-finite target, rest-pose targets then), bit-identical otherwise; torques always
 *     finite, within +-tau_max, equal to ont_pd's;
 *   float: targets and torques within the reported error of the double interpreter on the
 *     same (float) inputs, and the same adversarial guarantees.
 * Prints one summary line per case and the first failures; exits 1 on any failure.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_cases.h"
#include "ont_control.h"

#include "gen_cases.inc"

#define MAXN 4096

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint64_t next_u64(void) {
  rng ^= rng >> 12;
  rng ^= rng << 25;
  rng ^= rng >> 27;
  return rng * 0x2545F4914F6CDD1Dull;
}
static double uniform(void) { return (double)(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

/* Finite inputs of the kinds a controller sees, and some it should not. */
static double finite_value(void) {
  static const double scales[] = {0.01, 0.3, 1.0, 3.0, 30.0};
  double u = uniform();
  if (u < 0.03) return 0.0;
  if (u < 0.05) return -0.0;
  if (u < 0.07) return 1.0;
  if (u < 0.09) return -1.0;
  return (2.0 * uniform() - 1.0) * scales[next_u64() % 5];
}

static double adversarial_value(void) {
  switch (next_u64() % 14) {
    case 0: return NAN;
    case 1: return -NAN;
    case 2: return INFINITY;
    case 3: return -INFINITY;
    case 4: return 1e300;
    case 5: return -1e300;
    case 6: return DBL_MAX;
    case 7: return -DBL_MAX;
    case 8: return 1e30;
    case 9: return 4.9e-324;
    case 10: return -1e-310;
    case 11: return -0.0;
    case 12: return 1e18;
    default: return finite_value();
  }
}

static float adversarial_float(void) {
  switch (next_u64() % 12) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return FLT_MAX;
    case 4: return -FLT_MAX;
    case 5: return 1e30f;
    case 6: return -1e20f;
    case 7: return 1e-45f;
    case 8: return -0.0f;
    default: return (float)finite_value();
  }
}

static int failures;
static void report(const gen_case* c, uint32_t mask, const char* what, int got, int want, int j) {
  failures++;
  if (failures <= 10)
    printf("FAIL %s mask 0x%X: %s (status 0x%X, expected 0x%X, index %d)\n", c->name, mask, what, got, want, j);
}

static int same_bits(const double* a, const double* b, int n) { return memcmp(a, b, (size_t)n * sizeof(double)) == 0; }

static int first_nonfinite(const double* x, int n) {
  for (int i = 0; i < n; i++)
    if (!isfinite(x[i])) return i;
  return -1;
}

/* The PD status as documented: first non-finite target, then theta, dtheta, then overflow. */
static int pd_status(const gen_case* c, const double* td, const double* th, const double* dth) {
  int n = c->net.noutput, j;
  if ((j = first_nonfinite(td, n)) >= 0) return GEN_BAD_TARGET + j;
  if ((j = first_nonfinite(th, n)) >= 0) return GEN_BAD_THETA + j;
  if ((j = first_nonfinite(dth, n)) >= 0) return GEN_BAD_DTHETA + j;
  for (j = 0; j < n; j++) {
    double t = c->kp[j] * (td[j] - th[j]) - c->kv[j] * dth[j];
    if (!isfinite(t)) return GEN_BAD_TORQUE + j;
  }
  return GEN_OK;
}

static void check_pd(const gen_case* c, uint32_t mask, const double* td, int adversarial) {
  int n = c->net.noutput;
  double th[MAXN], dth[MAXN], tau[MAXN], ref[MAXN], target[MAXN];
  memcpy(target, td, (size_t)n * sizeof(double));
  for (int j = 0; j < n; j++) {
    th[j] = 3.0 * (2.0 * uniform() - 1.0);
    dth[j] = 20.0 * (2.0 * uniform() - 1.0);
    if (adversarial && uniform() < 0.1) th[j] = adversarial_value();
    if (adversarial && uniform() < 0.1) dth[j] = adversarial_value();
    if (adversarial && uniform() < 0.05) target[j] = adversarial_value();
  }
  int st = c->pd(target, th, dth, tau);
  int want = pd_status(c, target, th, dth);
  if (st != want) report(c, mask, "pd status", st, want, -1);
  for (int j = 0; j < n; j++) {
    ref[j] = ont_pd(c->kp[j], c->kv[j], target[j], th[j], dth[j], c->tau_max);
    if (!isfinite(tau[j]) || fabs(tau[j]) > c->tau_max) report(c, mask, "torque not finite or beyond tau_max", st, want, j);
  }
  if (!same_bits(tau, ref, n)) report(c, mask, "torques differ from ont_pd", st, want, -1);
}

/* One double evaluation; returns 1 when the interpreter overflowed (a documented status). */
static int check_double(const gen_case* c, uint32_t mask, const double* in, int adversarial) {
  int nin = c->net.ninput, n = c->net.noutput;
  double got[MAXN], s[MAXN], ref[MAXN], value[MAXN];
  int st = c->network(in, mask, got);
  int bad = first_nonfinite(in, nin);
  if (bad >= 0) {
    if (st != GEN_BAD_INPUT + bad) report(c, mask, "bad-input status", st, GEN_BAD_INPUT + bad, bad);
    if (!same_bits(got, c->rest, n)) report(c, mask, "targets after a bad input are not the rest pose", st, 0, bad);
    check_pd(c, mask, got, adversarial);
    return 0;
  }
  ont_net_eval(&c->net, mask, in, value, s);
  for (int j = 0; j < n; j++) ref[j] = ont_output_to_angle(s[j], c->lo[j], c->hi[j]);
  bad = first_nonfinite(ref, n);
  if (bad >= 0) {
    if (st != GEN_BAD_NETWORK + bad) report(c, mask, "overflow status", st, GEN_BAD_NETWORK + bad, bad);
    if (!same_bits(got, c->rest, n)) report(c, mask, "targets after an overflow are not the rest pose", st, 0, bad);
    check_pd(c, mask, got, adversarial);
    return 1;
  }
  if (st != GEN_OK) report(c, mask, "status", st, GEN_OK, -1);
  if (!same_bits(got, ref, n)) {
    for (int j = 0; j < n; j++)
      if (memcmp(&got[j], &ref[j], sizeof(double)) != 0) {
        if (failures < 10) printf("  target %d: %.17g vs interpreter %.17g\n", j, got[j], ref[j]);
        report(c, mask, "targets differ from the interpreter", st, GEN_OK, j);
        break;
      }
  }
  check_pd(c, mask, got, adversarial);
  return 0;
}

typedef struct {
  long checked, bad;
  double err_s, err_rad, err_tau;
} float_stats;

static void check_float(const gen_case* c, uint32_t mask, int adversarial, float_stats* fs) {
  int nin = c->net.ninput, n = c->net.noutput;
  float in_f[MAXN], t_f[MAXN], th_f[MAXN], dth_f[MAXN], tau_f[MAXN];
  double in[MAXN], s[MAXN], value[MAXN], ref[MAXN];
  for (int i = 0; i < nin; i++) {
    in_f[i] = adversarial && uniform() < 0.3 ? adversarial_float() : (float)finite_value();
    in[i] = in_f[i];
  }
  int st = c->network_f(in_f, mask, t_f);
  int bad = first_nonfinite(in, nin);
  for (int j = 0; j < n; j++) {
    th_f[j] = (float)(3.0 * (2.0 * uniform() - 1.0));
    dth_f[j] = (float)(20.0 * (2.0 * uniform() - 1.0));
    if (adversarial && uniform() < 0.1) th_f[j] = adversarial_float();
    if (adversarial && uniform() < 0.1) dth_f[j] = adversarial_float();
    if (!isfinite(t_f[j])) report(c, mask, "float target not finite", st, 0, j);
  }
  if (bad >= 0) {
    if (st != GEN_BAD_INPUT + bad) report(c, mask, "float bad-input status", st, GEN_BAD_INPUT + bad, bad);
    if (memcmp(t_f, c->rest_f, (size_t)n * sizeof(float)) != 0) report(c, mask, "float targets after a bad input", st, 0, bad);
    fs->bad++;
  } else if (st != GEN_OK) {
    if ((st & ~0xFFFF) != GEN_BAD_NETWORK) report(c, mask, "float status", st, GEN_OK, -1);
    if (!adversarial) report(c, mask, "float overflow on ordinary inputs", st, GEN_OK, -1);
    fs->bad++;
  }
  int pst = c->pd_f(t_f, th_f, dth_f, tau_f);
  int pbad = 0;
  for (int j = 0; j < n; j++) {
    if (!isfinite(tau_f[j]) || fabs(tau_f[j]) > c->tau_max) report(c, mask, "float torque not finite or beyond tau_max", pst, 0, j);
    if ((!isfinite(t_f[j]) || !isfinite(th_f[j]) || !isfinite(dth_f[j])) && tau_f[j] != 0.0f)
      report(c, mask, "float torque not 0 for a non-finite operand", pst, 0, j);
    if (!isfinite(th_f[j]) || !isfinite(dth_f[j])) pbad = 1;
  }
  if (pbad && pst == GEN_OK) report(c, mask, "float pd status OK with a non-finite operand", pst, 0, -1);
  if (bad >= 0 || st != GEN_OK || adversarial) return;
  /* error against the double interpreter on the same inputs */
  ont_net_eval(&c->net, mask, in, value, s);
  fs->checked++;
  for (int j = 0; j < n; j++) {
    ref[j] = ont_output_to_angle(s[j], c->lo[j], c->hi[j]);
    double range = c->hi[j] - c->lo[j];
    double e = fabs((double)t_f[j] - ref[j]);
    if (e > fs->err_rad) fs->err_rad = e;
    if (range > 0 && e / range > fs->err_s) fs->err_s = e / range;
    double tau = ont_pd(c->kp[j], c->kv[j], ref[j], th_f[j], dth_f[j], c->tau_max);
    double et = fabs((double)tau_f[j] - tau);
    if (et > fs->err_tau) fs->err_tau = et;
  }
}

int main(int argc, char** argv) {
  long nrandom = argc > 1 ? atol(argv[1]) : 1000;
  long nadv = argc > 2 ? atol(argv[2]) : 1000;
  for (int k = 0; k < GEN_NCASES; k++) {
    const gen_case* c = &gen_cases[k];
    static const int kinds[7] = {GEN_OK, GEN_BAD_INPUT, GEN_BAD_NETWORK, GEN_BAD_TARGET, GEN_BAD_THETA, GEN_BAD_DTHETA, GEN_BAD_TORQUE};
    for (int i = 0; i < 7; i++)
      if (c->status_kinds[i] != kinds[i]) report(c, 0, "status constants differ from gen_cases.h", c->status_kinds[i], kinds[i], i);
    uint32_t masks[80];
    int nmask = 0;
    int nsub = c->nmodule < 6 ? 1 << c->nmodule : 64;
    for (int sub = 0; sub < nsub; sub++) {
      uint32_t m = 0;
      for (int b = 0; b < c->nmodule; b++)
        if (sub >> b & 1) m |= c->module_bits[b];
      masks[nmask++] = m;
    }
    masks[nmask++] = 0xFFFFFFFFu;
    for (int r = 0; r < 4; r++) masks[nmask++] = (uint32_t)next_u64();
    long checked = 0, overflow = 0, adv = 0;
    float_stats fs = {0, 0, 0.0, 0.0, 0.0};
    double in[MAXN];
    for (int mi = 0; mi < nmask; mi++) {
      for (long r = 0; r < nrandom; r++) {
        for (int i = 0; i < c->net.ninput; i++) in[i] = finite_value();
        overflow += check_double(c, masks[mi], in, 0);
        checked++;
        if (c->network_f) check_float(c, masks[mi], 0, &fs);
      }
      for (long r = 0; r < nadv; r++) {
        for (int i = 0; i < c->net.ninput; i++) in[i] = uniform() < 0.3 ? adversarial_value() : finite_value();
        overflow += check_double(c, masks[mi], in, 1);
        adv++;
        if (c->network_f) check_float(c, masks[mi], 1, &fs);
      }
    }
    printf("case %s masks %d checked %ld adversarial %ld overflow %ld float_checked %ld float_bad %ld "
           "float_err_s %.3g float_err_rad %.3g float_err_tau %.3g\n",
           c->name, nmask, checked, adv, overflow, fs.checked, fs.bad, fs.err_s, fs.err_rad, fs.err_tau);
  }
  printf("failures %d\n", failures);
  return failures ? 1 : 0;
}
