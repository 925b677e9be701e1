/* gen_muscle: the muscle layer of runtime_c (ont_muscle_activations) and of a generated controller
 * (<prefix>_muscle_excitations, here prefix g) on the same inputs, for tests/test_muscles.py.
 *
 *   gen_muscle TABLE CASES OUT_RUNTIME OUT_GENERATED
 *
 * TABLE: doubles, nmuscle, ndof, then per muscle dof, coef, lengthrange[2], prm[9], dynprm[3], acc0,
 * then pos[ndof], neg[ndof], dt. CASES: doubles, per case tau, theta, dtheta (ndof each), act
 * (nmuscle). Writes the excitations of every case (nmuscle doubles) into the two output files. */
#include <stdio.h>
#include <stdlib.h>

#include "g.h"
#include "ont_muscle.h"

static double next(FILE* f) {
  double x;
  if (fread(&x, sizeof(x), 1, f) != 1) {
    fprintf(stderr, "gen_muscle: short file\n");
    exit(2);
  }
  return x;
}

int main(int argc, char** argv) {
  static ont_muscle om[ONT_MAX_MUSCLE];
  static g_muscle gm[ONT_MAX_MUSCLE];
  int pos[G_NJOINT], neg[G_NJOINT], n, ndof, i, k;
  double dt;
  FILE *t, *c, *o1, *o2;
  if (argc != 5 || !(t = fopen(argv[1], "rb")) || !(c = fopen(argv[2], "rb")) || !(o1 = fopen(argv[3], "wb")) ||
      !(o2 = fopen(argv[4], "wb"))) {
    fprintf(stderr, "usage: gen_muscle TABLE CASES OUT_RUNTIME OUT_GENERATED\n");
    return 2;
  }
  n = (int)next(t);
  ndof = (int)next(t);
  if (n > ONT_MAX_MUSCLE || ndof != G_NJOINT) return 2;
  for (i = 0; i < n; i++) {
    om[i].dof = gm[i].dof = (int)next(t);
    om[i].coef = gm[i].coef = next(t);
    for (k = 0; k < 2; k++) om[i].lengthrange[k] = gm[i].lengthrange[k] = next(t);
    for (k = 0; k < 9; k++) om[i].prm[k] = gm[i].prm[k] = next(t);
    for (k = 0; k < 3; k++) om[i].dynprm[k] = gm[i].dynprm[k] = next(t);
    om[i].acc0 = gm[i].acc0 = next(t);
  }
  for (i = 0; i < ndof; i++) pos[i] = (int)next(t);
  for (i = 0; i < ndof; i++) neg[i] = (int)next(t);
  dt = next(t);
  for (;;) {
    double tau[G_NJOINT], theta[G_NJOINT], dtheta[G_NJOINT], act[ONT_MAX_MUSCLE], u1[ONT_MAX_MUSCLE],
        u2[ONT_MAX_MUSCLE];
    g_real gt[G_NJOINT], gq[G_NJOINT], gdq[G_NJOINT];
    double x;
    if (fread(&x, sizeof(x), 1, c) != 1) break;
    tau[0] = x;
    for (i = 1; i < ndof; i++) tau[i] = next(c);
    for (i = 0; i < ndof; i++) theta[i] = next(c);
    for (i = 0; i < ndof; i++) dtheta[i] = next(c);
    for (i = 0; i < n; i++) act[i] = next(c);
    for (i = 0; i < ndof; i++) gt[i] = tau[i], gq[i] = theta[i], gdq[i] = dtheta[i];
    ont_muscle_activations(om, pos, neg, ndof, tau, theta, dtheta, act, ONT_MUSCLE_COCONTRACTION, dt, u1);
    if (g_muscle_excitations(gm, n, pos, neg, gt, gq, gdq, act, dt, u2) != G_OK) return 3;
    fwrite(u1, sizeof(double), (size_t)n, o1);
    fwrite(u2, sizeof(double), (size_t)n, o2);
  }
  fclose(o1);
  fclose(o2);
  return 0;
}
