/* harness_view.h: the GLFW viewer (viewer.c, linked into harness-view only; a weak symbol,
 * NULL in the headless build). It steps the simulation (harness_sim.h) against the wall clock
 * and takes the same per-tick samples as the run loop (harness_stats.h). */
#ifndef HARNESS_VIEW_H
#define HARNESS_VIEW_H

#include "harness_sim.h"
#include "harness_stats.h"

typedef struct hs_view_opts {
  double duration;          /* s of simulated time, <= 0: until the window closes */
  int frames;               /* > 0: close after this many frames */
  const char* screenshot;   /* with frames: save the last frame as PNG */
  int width, height;
  int stop_on_failure;
} hs_view_opts;

/* Returns 0, or -1 with a message (no display, no OpenGL). */
int harness_view(hs_sim* s, const hs_view_opts* o, hs_record* rec, char* error, int error_sz)
    __attribute__((weak));

#endif /* HARNESS_VIEW_H */
