/* gen_muscle_solve: the general muscle layer of runtime_c (ont_muscle_solve) and of a generated
 * controller (<prefix>_muscle_solve, here prefix g) on the same inputs, for tests/test_muscles_spatial.py.
 *
 *   gen_muscle_solve TABLE CASES OUT_RUNTIME OUT_GENERATED
 *
 * TABLE: doubles, nmuscle, ndof, nnz, then per muscle lengthrange[2], prm[9], dynprm[3], acc0, then
 * the CSR pattern rownnz[nmuscle], rowadr[nmuscle], colind[nnz], then dt. CASES: doubles, per case
 * len, vel (nmuscle each), moment (nnz), tau (ndof), act (nmuscle). Writes the excitations of every
 * case (nmuscle doubles) into the two output files. */
#include <stdio.h>
#include <stdlib.h>

#include "g.h"
#include "ont_muscle.h"

#define MAXNNZ 1024

static double next(FILE* f) {
  double x;
  if (fread(&x, sizeof(x), 1, f) != 1) {
    fprintf(stderr, "gen_muscle_solve: short file\n");
    exit(2);
  }
  return x;
}

int main(int argc, char** argv) {
  static ont_muscle om[ONT_MAX_MUSCLE];
  static g_muscle gm[ONT_MAX_MUSCLE];
  static g_muscle_work gw;
  static double ow[ONT_MUSCLE_SOLVE_WORK(ONT_MAX_MUSCLE, G_NJOINT)];
  static int rownnz[ONT_MAX_MUSCLE], rowadr[ONT_MAX_MUSCLE], colind[MAXNNZ];
  int n, ndof, nnz, i, k;
  double dt;
  FILE *t, *c, *o1, *o2;
  if (argc != 5 || !(t = fopen(argv[1], "rb")) || !(c = fopen(argv[2], "rb")) || !(o1 = fopen(argv[3], "wb")) ||
      !(o2 = fopen(argv[4], "wb"))) {
    fprintf(stderr, "usage: gen_muscle_solve TABLE CASES OUT_RUNTIME OUT_GENERATED\n");
    return 2;
  }
  n = (int)next(t);
  ndof = (int)next(t);
  nnz = (int)next(t);
  if (n > ONT_MAX_MUSCLE || n > G_MUSCLE_MAX || ndof != G_NJOINT || nnz > MAXNNZ) return 2;
  for (i = 0; i < n; i++) {
    om[i].dof = gm[i].dof = -1;
    om[i].coef = gm[i].coef = 0.0;
    for (k = 0; k < 2; k++) om[i].lengthrange[k] = gm[i].lengthrange[k] = next(t);
    for (k = 0; k < 9; k++) om[i].prm[k] = gm[i].prm[k] = next(t);
    for (k = 0; k < 3; k++) om[i].dynprm[k] = gm[i].dynprm[k] = next(t);
    om[i].acc0 = gm[i].acc0 = next(t);
  }
  for (i = 0; i < n; i++) rownnz[i] = (int)next(t);
  for (i = 0; i < n; i++) rowadr[i] = (int)next(t);
  for (i = 0; i < nnz; i++) colind[i] = (int)next(t);
  dt = next(t);
  for (;;) {
    double len[ONT_MAX_MUSCLE], vel[ONT_MAX_MUSCLE], moment[MAXNNZ], tau[G_NJOINT], act[ONT_MAX_MUSCLE],
        u1[ONT_MAX_MUSCLE], u2[ONT_MAX_MUSCLE];
    g_real gt[G_NJOINT];
    double x;
    if (fread(&x, sizeof(x), 1, c) != 1) break;
    len[0] = x;
    for (i = 1; i < n; i++) len[i] = next(c);
    for (i = 0; i < n; i++) vel[i] = next(c);
    for (i = 0; i < nnz; i++) moment[i] = next(c);
    for (i = 0; i < ndof; i++) tau[i] = next(c);
    for (i = 0; i < n; i++) act[i] = next(c);
    for (i = 0; i < ndof; i++) gt[i] = tau[i];
    ont_muscle_solve(om, n, ndof, len, vel, rownnz, rowadr, colind, moment, tau, act, dt, ow, u1);
    if (g_muscle_solve(gm, n, len, vel, rownnz, rowadr, colind, moment, gt, act, dt, &gw, u2) != G_OK) return 3;
    fwrite(u1, sizeof(double), (size_t)n, o1);
    fwrite(u2, sizeof(double), (size_t)n, o2);
  }
  /* the generated layer's refusals: a column past the joints, too many muscles */
  colind[0] = G_NJOINT;
  if (g_muscle_solve(gm, n, NULL, NULL, rownnz, rowadr, colind, NULL, NULL, NULL, dt, &gw, NULL) != -1) return 4;
  if (g_muscle_solve(gm, G_MUSCLE_MAX + 1, NULL, NULL, rownnz, rowadr, colind, NULL, NULL, NULL, dt, &gw, NULL) != -1)
    return 5;
  fclose(o1);
  fclose(o2);
  return 0;
}
