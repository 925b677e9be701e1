/* gen_cases.h: one generated controller as tests/test_generator.py's C drivers see it.
 *
 * The test writes gen_cases.inc: for each controller, the interpreter's arrays and the joint
 * constants straight from controller.json (not from the generated tables, so that those are
 * checked too), and the generated functions of its double and float builds.
 */
#ifndef GEN_CASES_H
#define GEN_CASES_H

#include <stdint.h>

#include "ont_net.h"

/* The status kinds every generated controller uses (checked against its macros). */
#define GEN_OK 0
#define GEN_BAD_INPUT 0x10000
#define GEN_BAD_NETWORK 0x20000
#define GEN_BAD_TARGET 0x30000
#define GEN_BAD_THETA 0x40000
#define GEN_BAD_DTHETA 0x50000
#define GEN_BAD_TORQUE 0x60000

typedef int (*gen_network_d)(const double* input, uint32_t mask, double* target);
typedef int (*gen_pd_d)(const double* target, const double* theta, const double* dtheta, double* tau);
typedef int (*gen_network_f)(const float* input, uint32_t mask, float* target);
typedef int (*gen_pd_f)(const float* target, const float* theta, const float* dtheta, float* tau);

typedef struct gen_case_ {
  const char* name;
  ont_net net;
  const double *lo, *hi, *rest, *kp, *kv;
  double tau_max;
  int nmodule;
  const uint32_t* module_bits;
  int status_kinds[7]; /* the generated OK, BAD_INPUT ... BAD_TORQUE */
  gen_network_d network;
  gen_pd_d pd;
  gen_network_f network_f;
  gen_pd_f pd_f;
  const float *rest_f;
} gen_case;

#endif
