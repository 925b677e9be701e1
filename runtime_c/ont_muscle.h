/* ont_muscle: the torque -> muscle excitation layer and MuJoCo's muscle curves, engine-agnostic.
 *
 * For a character whose every DoF is driven by an antagonist pair of muscles on fixed tendons
 * (hierarchies/models/humanoid27_muscles.xml): the PD law's torques become excitations (what
 * MuJoCo's ctrl takes for a muscle, in [0, 1]) through the muscles' force-length-velocity and
 * passive curves at the current length and velocity and a one-step inversion of the activation
 * dynamics (ont_muscle_activations). For muscles that span several DoF
 * (hierarchies/models/humanoid27_muscles_spatial.xml) ont_muscle_solve does the same from the
 * engine's moment arms by a bounded least-squares solve. ont_muscle.c is rendered from generator/templates_muscle.py, whose text every
 * generated controller carries too; its docstring says what the layer does, and
 * hierarchies/core/muscles.py is its Python reference (the same bits).
 */
#ifndef ONT_MUSCLE_H
#define ONT_MUSCLE_H

#ifdef __cplusplus
extern "C" {
#endif

#define ONT_MAX_MUSCLE 128
#define ONT_MUSCLE_COCONTRACTION 0.05 /* the antagonist's activation (templates_muscle.COCONTRACTION) */

/* One muscle actuator: on a fixed tendon of one hinge (MuJoCo: <muscle> on <fixed>; the pair
 * layer) or on any tendon (the general layer, ont_muscle_solve: dof -1, coef 0). */
typedef struct ont_muscle_ {
  int dof;                /* the DoF it spans, in controller output order */
  double coef;            /* actuator length per radian, m (tendon coef times gear); < 0: pulls the angle up */
  double lengthrange[2];  /* actuator length range, m (MuJoCo's actuator_lengthrange) */
  double prm[9];          /* MuJoCo's gainprm: range[2], force, scale, lmin, lmax, vmax, fpmax, fvmax */
  double dynprm[3];       /* tau_act, tau_deact (s), tausmooth (0: the layer needs hard switching) */
  double acc0;            /* MuJoCo's actuator_acc0 (used only where force < 0) */
} ont_muscle;

double ont_muscle_gain_length(double length, double lmin, double lmax);
double ont_muscle_gain(const ont_muscle* mu, double len, double vel);
double ont_muscle_bias(const ont_muscle* mu, double len);
double ont_muscle_dynamics(const ont_muscle* mu, double ctrl, double act);
double ont_muscle_excitation(const ont_muscle* mu, double act, double act_next, double dt);
void ont_muscle_activations(const ont_muscle* mus, const int* pos, const int* neg, int ndof,
                            const double* tau, const double* theta, const double* dtheta,
                            const double* act, double cocontraction, double dt, double* ctrl);
/* The general layer (muscles spanning several DoF): bounded least squares on the moment-arm
 * matrix, rows in CSR (templates_muscle.py's CORE says what it solves; work: 7 * nmuscle + ndof). */
#define ONT_MUSCLE_SOLVE_WORK(nmuscle, ndof) (7 * (nmuscle) + (ndof))
void ont_muscle_solve(const ont_muscle* mus, int nmuscle, int ndof, const double* len, const double* vel,
                      const int* rownnz, const int* rowadr, const int* colind, const double* moment,
                      const double* tau, const double* act, double dt, double* work, double* ctrl);

#ifdef __cplusplus
}
#endif
#endif /* ONT_MUSCLE_H */
