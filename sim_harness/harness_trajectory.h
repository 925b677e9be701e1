/* harness_trajectory.h: the --trajectory recording and its .npy file (harness_trajectory.c).
 *
 * The rows are allocated before the run (harness.c's main); hs_trajectory_frame fills them in
 * the loop without allocating, and hs_write_npy writes them afterwards as a float64 .npy
 * (columns: time, reach state, mask, goal x, y, z, then qpos). */
#ifndef HARNESS_TRAJECTORY_H
#define HARNESS_TRAJECTORY_H

#include "harness_sim.h"

/* --trajectory: rows of time, reach state, mask, goal (3) and qpos (nq), one every every_t s */
typedef struct hs_trajectory {
  double* v;
  long rows, cols, n;
  double next_t, every_t;
} hs_trajectory;

/* Record a row when the simulated time has reached the next frame's (nothing without rows, or when full). */
void hs_trajectory_frame(hs_trajectory* tr, const hs_sim* s);

/* Write the rows recorded as PATH (.npy, version 1.0): 0, or -1 after a message. */
int hs_write_npy(const char* path, const hs_trajectory* tr);

#endif /* HARNESS_TRAJECTORY_H */
