/* ont_character: the MuJoCo adapter. Finds the humanoid's parts in an mjModel once, then fills
 * the controller's input vector and the per-frame measurements from mjData.
 *
 * Requires of a model: a free root body named "pelvis", one hinge-driving motor per
 * controlled DoF (actuator order is output order) or, a muscle model, only muscles: either
 * each on a fixed tendon of one hinge, an antagonist pair per hinge (the pair layer), or on
 * tendons of any kind (spatial, several joints: the general layer), at least one muscle pulling
 * each hinge each way at rest (the DoF are then the hinges in joint order; ont_muscle.h), sites "foot_r", "foot_l" (sole centres) and "hand_r", geoms
 * "humerus_r" and "thorax", and a keyframe "rest".
 */
#ifndef ONT_CHARACTER_H
#define ONT_CHARACTER_H

#include <mujoco/mujoco.h>

#include "ont_control.h"
#include "ont_muscle.h"
#include "ont_sense.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ONT_MAX_DOF 64
#define ONT_MAX_QVEL 128
#define ONT_MAX_MOMENT 1024 /* nonzero moment arms of a muscle model (MuJoCo's nJmom) */

typedef struct ont_character_ {
  int ndof;                    /* actuated hinges, in actuator order */
  int qpos[ONT_MAX_DOF];       /* qpos address of each */
  int dof[ONT_MAX_DOF];        /* qvel address of each */
  double lo[ONT_MAX_DOF];      /* joint range */
  double hi[ONT_MAX_DOF];
  double rest[ONT_MAX_DOF];    /* angle in the rest keyframe */
  int root_body;               /* pelvis */
  int foot_site[2];            /* right, left */
  int hand_site;               /* right hand */
  int humerus_geom, thorax_geom;
  int rest_key;
  double standing_com_height;  /* COM height standing in the rest pose, soles on the floor */
  double rest_hand[3];         /* right hand in the heading frame of the rest pose */
  int nmuscle;                 /* 0: one torque motor per DoF; else muscles, actuator order */
  int muscle_pos[ONT_MAX_DOF]; /* per DoF: the muscle that pulls the angle up (coef < 0) */
  int muscle_neg[ONT_MAX_DOF]; /* and the one that pulls it down */
  int muscle_act[ONT_MAX_MUSCLE]; /* address of each muscle's activation in d->act */
  ont_muscle muscle[ONT_MAX_MUSCLE];
  int muscle_general;          /* 1: muscles on spatial (or multi-joint) tendons, ont_muscle_solve */
  int dof_of_qvel[ONT_MAX_QVEL]; /* the general layer: the DoF of each qvel address, -1 for the root */
} ont_character;

/* What the objectives need from one frame. Positions in the heading frame are relative to
 * the pelvis; heights are world z. */
typedef struct ont_frame_ {
  double theta[ONT_MAX_DOF];   /* joint angles, actuator order */
  double com_offset[2];        /* COM minus midpoint of the feet, heading frame, m */
  double com_height_error;     /* COM height minus standing_com_height, m */
  double foot_height[2];       /* sole heights, right and left, m */
  double feet_apart;           /* horizontal distance between the soles, m */
  double hand[3];              /* right hand, heading frame relative to the pelvis, m */
  double arm_penetration;      /* how deep humerus_r is inside the thorax, m (0 if apart) */
} ont_frame;

/* Find the parts; 0 on success, else -1 with a message naming what is missing. */
int ont_character_init(ont_character* c, const mjModel* m, char* error, int error_sz);

/* Measure a frame. d must have positions computed (mj_step1 or mj_forward). */
void ont_character_measure(const ont_character* c, const mjModel* m, mjData* d, ont_frame* f);

/* The same from world-frame points b that need not come from d (another engine's kinematics);
 * d gives the joint angles and the geoms humerus_r and thorax their poses. */
void ont_character_measure_body(const ont_character* c, const mjModel* m, mjData* d, const ont_body* b,
                                ont_frame* f);

/* The world-frame points ont_sense works on (subtree_com and subtree_linvel of the pelvis, its
 * xpos and x axis, sites foot_r, foot_l, hand_r, the pelvis's z axis and its angular velocity cvel), copied from d as
 * they are. */
void ont_character_body(const ont_character* c, const mjData* d, ont_body* b);

/* The actuators' controls for the DoF torques tau: the torques themselves for motors; for
 * muscles the excitations of ont_muscle_activations (pairs) or ont_muscle_solve (general: the
 * moment arms, lengths and velocities of d, so d must have mj_step1 or mj_forward done) at the
 * current state and activations (m->nu values). */
void ont_character_ctrl(const ont_character* c, const mjModel* m, const mjData* d, const double* tau,
                        double* ctrl);

/* The general layer's moment arms from d: MuJoCo's sparse actuator_moment rows with the columns
 * mapped to DoF (the root's dropped); colind and moment hold up to ONT_MAX_MOMENT entries. */
void ont_character_moments(const ont_character* c, const mjModel* m, const mjData* d, int* rownnz, int* rowadr,
                           int* colind, double* moment);

/* Scale of every input, in input order (ONT_SCALE_*; 1 for reach and bias, which are not divided). */
extern const double ont_sense_scale[ONT_NINPUT];

/* Fill the input vector (ont_sense_inputs). d must have positions and velocities computed; calls mj_subtreeVel. */
void ont_character_inputs(const ont_character* c, const mjModel* m, mjData* d, double reach,
                          double in[ONT_NINPUT]);

#ifdef __cplusplus
}
#endif
#endif /* ONT_CHARACTER_H */
