/* gen_motor: the evolved lower motor layer of runtime_c (ont_motor_excitations) and of a generated
 * controller trained through it (<prefix>_motor_excitations, here prefix g) on the same inputs,
 * for tests/test_motor_layer.py.
 *
 *   gen_motor LAYER CASES OUT_RUNTIME OUT_GENERATED
 *
 * LAYER: doubles, nmuscle, ngroup, group[G_NJOINT], param[ngroup][ONT_MOTOR_NPARAM], pos[G_NJOINT],
 * neg[G_NJOINT], lo[G_NJOINT], hi[G_NJOINT]. CASES: doubles, per case target, theta, dtheta
 * (G_NJOINT each), act (nmuscle). Writes the excitations (nmuscle doubles a case) into the two files. */
#include <stdio.h>
#include <stdlib.h>

#include "g.h"
#include "ont_motor.h"

static double next(FILE* f) {
  double x;
  if (fread(&x, sizeof(x), 1, f) != 1) {
    fprintf(stderr, "gen_motor: short file\n");
    exit(2);
  }
  return x;
}

int main(int argc, char** argv) {
  static ont_motor om;
  int pos[G_NJOINT], neg[G_NJOINT], nm, j, k;
  double lo[G_NJOINT], hi[G_NJOINT], tg[G_NJOINT], th[G_NJOINT], dth[G_NJOINT], act[256], c1[256], c2[256];
  FILE *t, *c, *o1, *o2;
  if (argc != 5 || !(t = fopen(argv[1], "rb")) || !(c = fopen(argv[2], "rb")) || !(o1 = fopen(argv[3], "wb")) ||
      !(o2 = fopen(argv[4], "wb"))) {
    fprintf(stderr, "usage: gen_motor LAYER CASES OUT_RUNTIME OUT_GENERATED\n");
    return 2;
  }
  nm = (int)next(t);
  om.ndof = G_NJOINT;
  om.ngroup = (int)next(t);
  if (nm > 256 || om.ngroup > ONT_MOTOR_MAX_GROUP) return 2;
  for (j = 0; j < G_NJOINT; j++) om.group[j] = (int)next(t);
  for (j = 0; j < om.ngroup; j++)
    for (k = 0; k < ONT_MOTOR_NPARAM; k++) om.param[j][k] = next(t);
  for (j = 0; j < G_NJOINT; j++) pos[j] = (int)next(t);
  for (j = 0; j < G_NJOINT; j++) neg[j] = (int)next(t);
  for (j = 0; j < G_NJOINT; j++) lo[j] = next(t);
  for (j = 0; j < G_NJOINT; j++) hi[j] = next(t);
  if (ont_motor_check(&om, G_NJOINT) != 0) return 3;
  for (;;) {
    double x;
    if (fread(&x, sizeof(x), 1, c) != 1) break;
    tg[0] = x;
    for (j = 1; j < G_NJOINT; j++) tg[j] = next(c);
    for (j = 0; j < G_NJOINT; j++) th[j] = next(c);
    for (j = 0; j < G_NJOINT; j++) dth[j] = next(c);
    for (k = 0; k < nm; k++) act[k] = next(c);
    ont_motor_excitations(&om, pos, neg, tg, th, dth, lo, hi, act, c1);
    if (g_motor_excitations(pos, neg, tg, th, dth, act, c2) != G_OK) return 4;
    fwrite(c1, sizeof(double), (size_t)nm, o1);
    fwrite(c2, sizeof(double), (size_t)nm, o2);
  }
  fclose(o1);
  fclose(o2);
  return 0;
}
