/* ont_sense: sensing and the reach state machine on world-frame points, engine-agnostic.
 *
 * What a character's sensors are, in any physics engine, world coordinates, z up, metres:
 *   com, com_vel   the whole body's centre of mass and its linear velocity (MuJoCo: the
 *                  pelvis subtree's subtree_com, and subtree_linvel after mj_subtreeVel)
 *   pelvis_pos     the pelvis body's frame origin (MuJoCo: xpos)
 *   pelvis_x       the pelvis's local x axis in world coordinates, the first column of its
 *                  body-to-world rotation (MuJoCo: xmat[0], xmat[3], xmat[6]); the heading
 *                  ("forward") is its projection on the floor, "left" is z cross forward
 *   sole_r, sole_l the sole reference points (sites foot_r, foot_l: the sole centres)
 *   hand_r         the right hand (site hand_r)
 *   pelvis_z       the pelvis's local z axis in world coordinates, the third column of its
 *                  rotation (MuJoCo: xmat[2], xmat[5], xmat[8]); for the recovery inputs
 *   pelvis_angvel  the pelvis's angular velocity, world frame, rad/s (MuJoCo: cvel[0..2] of
 *                  the pelvis, after mj_comVel, which mj_step1 runs)
 * sampled from the current state (positions and velocities of the same instant: after
 * mj_step1 or mj_forward, not the state mj_step leaves behind).
 *
 * ont_sense.c is rendered from generator/templates_sensing.py, whose text every generated
 * controller carries too (as static <prefix>_sense_* functions): one definition, the same bits
 * in the trainer (ont_character.c, ont_episode.c), the harness and the generated controller.
 */
#ifndef ONT_SENSE_H
#define ONT_SENSE_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ont_body_ {
  double com[3];        /* whole-body centre of mass, m */
  double com_vel[3];    /* its linear velocity, m/s */
  double pelvis_pos[3]; /* pelvis frame origin, m */
  double pelvis_x[3];   /* pelvis local x axis (unit vector) */
  double sole_r[3];     /* right sole centre, m */
  double sole_l[3];     /* left sole centre, m */
  double hand_r[3];     /* right hand, m */
  double pelvis_z[3];   /* pelvis local z axis (unit vector) */
  double pelvis_angvel[3]; /* pelvis angular velocity, world, rad/s */
} ont_body;

double ont_sense_dist3(const double a[3], const double b[3]);
void ont_sense_heading(const double pelvis_x[3], double fwd[2], double left[2]);
void ont_sense_to_heading(const double pelvis[3], const double fwd[2], const double left[2],
                          const double world[3], double out[3]);
void ont_sense_from_heading(const double pelvis[3], const double fwd[2], const double left[2],
                            const double p[3], double out[3]);
void ont_sense_com_offset(const double com[3], const double sole_r[3], const double sole_l[3],
                          const double fwd[2], const double left[2], double out[2]);
double ont_sense_feet_apart(const double sole_r[3], const double sole_l[3]);
void ont_sense_inputs(const ont_body* b, double standing_com_height, const double scale[15], double reach,
                      double in[15]);
void ont_reach_goal(int state, const double rest_hand[3], const double offset[3], double goal[3]);
int ont_reach_frame(int* state, int* state_frames, double goal[3], const double rest_hand[3],
                    const double offset[3], double tol, int hold_frames, const double hand[3]);

#ifdef __cplusplus
}
#endif
#endif /* ONT_SENSE_H */
