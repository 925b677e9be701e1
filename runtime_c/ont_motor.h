/* ont_motor: the evolved lower motor layer (the thesis's §4.2, Figure 4.2), engine-agnostic.
 *
 * For a character whose every DoF is driven by an antagonist pair of muscles on fixed tendons
 * (hierarchies/models/humanoid27_muscles.xml): per DoF j a small fixed-topology network, its
 * weights those of DoF j's group (DoF alike share them: left and right of a joint), maps
 *   x0 = ONT_MOTOR_ERR_SCALE * (target_j - theta_j) / (hi_j - lo_j)   angle error, 10 % of the range = 1
 *   x1 = ONT_MOTOR_VEL_SCALE * dtheta_j                                angular velocity
 *   x2 = act_pos, x3 = act_neg                                          the pair's activations now
 * through ONT_MOTOR_NHID tanh units to two excitations by the logistic function:
 *   h_k = tanh(b_k + sum_i W_ki x_i),  u_m = 1 / (1 + exp(-(c_m + sum_k V_mk h_k)))
 * u_0 drives the muscle that pulls the angle up (muscle_pos), u_1 the one that pulls it down.
 * It replaces the PD law and the torque -> excitation layer (ont_muscle): the posing network's
 * target angles go straight to it. Weights are evolved on a fixed-pelvis tracking task
 * (hierarchies/core/motor_layer.py, the Python reference of this file, the same bits in double).
 * ont_motor.c is rendered from generator/templates_motor.py, whose CORE every controller
 * generated from a run trained through the layer carries too.
 *
 * Parameter layout per group (ONT_MOTOR_NPARAM doubles): W row-major (NHID x NIN), b (NHID),
 * V row-major (2 x NHID), c (2). NaN policy: a non-finite target, angle, velocity or activation
 * (or an output that is not finite) gives both muscles of that DoF excitation 0 (relaxed, never
 * a full contraction); ont_motor_check refuses non-finite weights. No allocation, libm only.
 */
#ifndef ONT_MOTOR_H
#define ONT_MOTOR_H

#ifdef __cplusplus
extern "C" {
#endif

#define ONT_MOTOR_NIN 4
#define ONT_MOTOR_NHID 4
#define ONT_MOTOR_NPARAM (ONT_MOTOR_NHID * (ONT_MOTOR_NIN + 1) + 2 * (ONT_MOTOR_NHID + 1))
#define ONT_MOTOR_MAX_GROUP 32
#define ONT_MOTOR_MAX_DOF 64
#define ONT_MOTOR_ERR_SCALE 10.0
#define ONT_MOTOR_VEL_SCALE 0.1

typedef struct ont_motor_ {
  int ndof;                                           /* DoF, controller output order */
  int ngroup;
  int group[ONT_MOTOR_MAX_DOF];                       /* each DoF's group */
  double param[ONT_MOTOR_MAX_GROUP][ONT_MOTOR_NPARAM];
} ont_motor;

/* 0 if usable for ndof DoF; else -1 - (index of the first bad group entry or weight). */
int ont_motor_check(const ont_motor* motor, int ndof);

/* One DoF's module: the two excitations (up, down) from its inputs x (see above). */
void ont_motor_module(const double* param, const double x[ONT_MOTOR_NIN], double u[2]);

/* The layer on explicit tables (what ont_motor_excitations and the generated code call). */
void ont_motor_layer(int ndof, const int* group, const double (*param)[ONT_MOTOR_NPARAM], const int* pos,
                     const int* neg, const double* target, const double* theta, const double* dtheta,
                     const double* lo, const double* hi, const double* act, double* ctrl);

/* Every DoF: ctrl[pos[j]], ctrl[neg[j]] from target, theta, dtheta, the range [lo, hi] and the
 * activations act (indexed like ctrl). */
void ont_motor_excitations(const ont_motor* motor, const int* pos, const int* neg, const double* target,
                           const double* theta, const double* dtheta, const double* lo, const double* hi,
                           const double* act, double* ctrl);

#ifdef __cplusplus
}
#endif
#endif /* ONT_MOTOR_H */
