/* harness_config.h: what the controller was trained on, as C data: harness_config.c, which
 * hierarchies/harness/driver.py generates for each controller (the top module's training task, the
 * standing module's failure rules, the model). Read by main (harness.c), the options, the
 * report and the viewer; it includes nothing of the harness. */
#ifndef HARNESS_CONFIG_H
#define HARNESS_CONFIG_H

#include "ont_episode.h"

extern const ont_task harness_task;          /* the top module's training task */
extern const char harness_task_module[];     /* its module's name */
extern const double harness_reach_hold_s;    /* its reach hold time (hold frames follow the control rate) */
extern const double harness_task_duration_s; /* its episode length */
extern const ont_task harness_fall_task;     /* the standing module's failure rules (what "fell" means) */
extern const char harness_model_path[];      /* the MJCF it was trained on */
extern const int harness_passive_springs;    /* the spec's passive_springs */

#endif /* HARNESS_CONFIG_H */
