/* gen_state.c: the state API of a controller generated with --prefix ctl, and allocations.
 *
 *   gen_state STEPS     (run under LD_PRELOAD=gen_malloc_count.so for the allocation count)
 *
 * Checks init, control and physics steps, the fault path (a NaN input: its status and zero
 * torque until a good step), status strings and name tables; then runs STEPS control steps
 * and STEPS physics steps (some with faults) and prints the allocator calls made meanwhile.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"

long gen_malloc_calls(void) __attribute__((weak));

static int failures;
#define CHECK(cond)                                                 \
  do {                                                              \
    if (!(cond)) {                                                  \
      failures++;                                                   \
      printf("FAIL line %d: %s\n", __LINE__, #cond);                \
    }                                                               \
  } while (0)

int main(int argc, char** argv) {
  long steps = argc > 1 ? atol(argv[1]) : 1000;
  ctl_state st;
  ctl_real in[CTL_NINPUT], theta[CTL_NJOINT], dtheta[CTL_NJOINT], tau[CTL_NJOINT], tau2[CTL_NJOINT];
  int j, s;

  ctl_init(&st);
  CHECK(st.mask == CTL_MASK_ALL && st.status == CTL_OK);
  CHECK(memcmp(st.target, ctl_joint_rest, sizeof st.target) == 0);
  for (j = 0; j < CTL_NINPUT; j++) in[j] = 0.1 * j;
  in[CTL_IN_BIAS] = 1;
  for (j = 0; j < CTL_NJOINT; j++) { theta[j] = 0.01 * j; dtheta[j] = -0.1; }

  CHECK(ctl_control_step(&st, in) == CTL_OK && st.status == CTL_OK);
  CHECK(ctl_physics_step(&st, theta, dtheta, tau) == CTL_OK);
  CHECK(ctl_pd(st.target, theta, dtheta, tau2) == CTL_OK && memcmp(tau, tau2, sizeof tau) == 0);
  {
    ctl_real t2[CTL_NJOINT];
    CHECK(ctl_network(in, CTL_MASK_ALL, t2) == CTL_OK && memcmp(t2, st.target, sizeof t2) == 0);
  }

  /* a NaN input: status names it, targets rest, torques 0 until the next good step */
  in[CTL_IN_VEL_LEFT] = NAN;
  s = ctl_control_step(&st, in);
  CHECK(s == CTL_BAD_INPUT + CTL_IN_VEL_LEFT);
  CHECK(CTL_STATUS_KIND(s) == CTL_BAD_INPUT && CTL_STATUS_INDEX(s) == CTL_IN_VEL_LEFT);
  CHECK(strcmp(ctl_input_names[CTL_STATUS_INDEX(s)], "vel_left") == 0);
  CHECK(strstr(ctl_status_string(s), "input") != NULL);
  CHECK(memcmp(st.target, ctl_joint_rest, sizeof st.target) == 0);
  CHECK(ctl_physics_step(&st, theta, dtheta, tau) == s);
  for (j = 0; j < CTL_NJOINT; j++) CHECK(tau[j] == 0.0 && !signbit(tau[j]));
  in[CTL_IN_VEL_LEFT] = INFINITY;
  CHECK(ctl_control_step(&st, in) == CTL_BAD_INPUT + CTL_IN_VEL_LEFT);
  in[CTL_IN_VEL_LEFT] = 0.3;
  CHECK(ctl_control_step(&st, in) == CTL_OK);
  CHECK(ctl_physics_step(&st, theta, dtheta, tau) == CTL_OK);

  /* a bad joint state: that joint's torque is 0, the status names it */
  theta[4] = NAN;
  s = ctl_physics_step(&st, theta, dtheta, tau);
  CHECK(s == CTL_BAD_THETA + 4 && tau[4] == 0.0);
  theta[4] = 0.0;
  dtheta[2] = -INFINITY;
  CHECK(ctl_physics_step(&st, theta, dtheta, tau) == CTL_BAD_DTHETA + 2 && tau[2] == 0.0);
  dtheta[2] = 0.0;
  theta[1] = 1e306;
  CHECK(ctl_physics_step(&st, theta, dtheta, tau) == CTL_BAD_TORQUE + 1 && tau[1] == 0.0);
  theta[1] = 0.0;

  /* modules off: mask 0 is every link removed, every output sigmoid(0) */
  st.mask = 0;
  CHECK(ctl_control_step(&st, in) == CTL_OK);
  for (j = 0; j < CTL_NJOINT; j++) CHECK(st.target[j] == ctl_joint_lo[j] + 0.5 * (ctl_joint_hi[j] - ctl_joint_lo[j]));
  st.mask = CTL_MASK_ALL;

  CHECK(strcmp(ctl_status_string(CTL_OK), "ok") == 0);
  CHECK(strcmp(ctl_status_string(12345), "unknown status") == 0);
  CHECK(strlen(ctl_controller_hash) == 64 && strlen(ctl_ontogeny_version) > 0 && strlen(ctl_casadi_version) > 0);
  CHECK(CTL_PHYSICS_HZ / CTL_CONTROL_HZ == CTL_CONTROL_EVERY);

  /* the allocation check */
  if (gen_malloc_calls) {
    long before = gen_malloc_calls();
    void* volatile probe = malloc(16);
    free(probe);
    long sanity = gen_malloc_calls() - before;
    double sum = 0.0;
    before = gen_malloc_calls();
    for (long i = 0; i < steps; i++) {
      in[CTL_IN_COM_FORWARD] = 1e-6 * (double)(i % 1000);
      in[CTL_IN_REACH] = (i / 5000) % 2 ? 1.0 : 0.0;
      in[CTL_IN_COM_LEFT] = i % 100003 == 0 ? NAN : 0.05;
      s = ctl_control_step(&st, in);
      if (s != CTL_OK) sum += (double)strlen(ctl_status_string(s));
      theta[i % CTL_NJOINT] = 1e-4 * (double)(i % 977);
      ctl_physics_step(&st, theta, dtheta, tau);
      sum += tau[i % CTL_NJOINT];
    }
    long during = gen_malloc_calls() - before;
    printf("alloc sanity %ld during %ld steps %ld (sum %g)\n", sanity, during, steps, sum);
  }
  printf("failures %d\n", failures);
  return failures ? 1 : 0;
}
