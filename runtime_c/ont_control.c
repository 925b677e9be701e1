#include "ont_control.h"

const char* const ont_input_names[ONT_NINPUT] = {
    "com_forward", "com_left", "vel_forward", "vel_left", "com_height", "reach", "bias",
    "tilt_forward", "tilt_left", "spin_forward", "spin_left", "feet_forward", "feet_left",
    "sole_r_height", "sole_l_height",
};
