"""The generated controller's contract: the model it was trained on, sensing, the reach state
machine, falling and the start-up model check (sections of <prefix>.h and <prefix>.c).

The C of the sensing and of the reach state machine is ontogeny.generator.templates_sensing's
CORE, the text runtime_c/ont_sense.c is rendered from; this module wraps it in the public
functions and emits the constants (ontogeny.generator.model_contract) they use.
"""

from __future__ import annotations

from . import model_contract, templates_sensing
from .c_text import c_comment, c_string, double as _r, table as _table

FELL_BITS = (("com_low", "COM_LOW", 1), ("foot_high", "FOOT_HIGH", 2), ("feet_apart", "FEET_APART", 4))


def state_fields(spec) -> list:
    """Rows (code, comment) added to <prefix>_state: the reach state machine."""
    P = spec.prefix
    return [
        ("int reach_state;", "the reach state machine: 0 rest, 1 reach (the next reach input)"),
        ("int reach_frames;", "control frames in that state"),
        ("int reaches, returns;", "goals reached since init: reach goals, rest goals after a reach"),
        ("double reach_goal[3];", f"the current goal, heading frame from the pelvis, m ({P}_reach_goal_world)"),
    ]


def header(spec) -> str:
    """The contract's sections of <prefix>.h, after the controller's data."""
    return "".join(f(spec) for f in (_model_section, _sensing_section, _reach_section, _fall_section))


def _model_section(spec) -> str:
    """The model, springs, joints, rates and the start-up model check."""
    P, U, c, k = spec.prefix, spec.upper, spec.c, spec.contract
    every = int(round(c.physics_hz / c.control_hz))
    springs = (f"ON: {_r(k.spring_stiffness)} Nm/rad on every hinge of the character, about its reference "
               "angle") if k.passive_springs else \
        "OFF: the hinges have the MJCF's own stiffness (none in the shipped humanoid)"
    nbody = len(k.body_names)
    integrator = k.integrator.removeprefix("mjINT_").capitalize() if k.integrator == "mjINT_EULER" else \
        k.integrator.removeprefix("mjINT_").lower()
    flags_on = [name.split("_", 1)[1].lower() for name, disable, _bit, on in k.option_flags if on != bool(disable)]
    flags_off = [name.split("_", 1)[1].lower() for name, disable, _bit, on in k.option_flags if on == bool(disable)]
    flags = "; ".join(x for x in (f"on: {', '.join(flags_on)}" if flags_on else "",
                                  f"off: {', '.join(flags_off)}" if flags_off else "") if x)
    same = lambda values: len(set(values)) == 1  # noqa: E731
    armature = f"{_r(k.joint_armature[0])} on every hinge here" if same(k.joint_armature) else "per joint"
    stiffness = f"{_r(k.joint_stiffness[0])} on every hinge here" if same(k.joint_stiffness) else "per joint"
    damping = _r(k.joint_damping[0]) if same(k.joint_damping) else \
        f"{_r(min(k.joint_damping))} to {_r(max(k.joint_damping))}"
    drop = f"{k.rest_sole_height:.3g}"  # m: the keyframe's lower sole above the floor
    steps = [s for s in range(int(3.0 * c.physics_hz)) if 2.0 <= s * (1.0 / c.physics_hz) < 2.0 + 0.1]  # the example
    push_first, push_last = steps[0], steps[-1]
    semi = " (semi-implicit: velocity first,\n *               then the position from the new velocity)" \
        if k.integrator == "mjINT_EULER" else ""
    return f"""
/* ==== The contract: what the controller was trained on ======================================
 *
 * Model: {k.model_file}{' (a copy is beside this header)' if k.model_text is not None else ''} (file sha256 {k.model_sha256};
 *   compiled by MuJoCo {k.mujoco_version}: mj_saveModel sha256 {k.mjb_sha256}),
 *   the character: {nbody} bodies ({U}_NBODY: the pelvis and the {nbody - 1} below it; MuJoCo's m->nbody
 *   is {k.nbody} for this file: it counts the world body too), {_r(k.total_mass)} kg.
 * Passive springs: {springs}.
 *   {U}_PASSIVE_SPRINGS says which; {P}_mujoco.h's {P}_mj_prepare_model sets the trained stiffness
 *   either way (stiffness alone: the springs add no damping; joint damping is not in the contract).
 * Joints: {U}_JOINT_* / {P}_joint_names are the model's hinge joints of those names (the order of
 *   its motors). theta is the hinge angle in rad, 0 at the joint's reference (the pose the MJCF
 *   is written in; MuJoCo's qpos), positive by the right-hand rule about the joint axis as the
 *   MJCF gives it; dtheta its rate (rad/s); tau the torque about the same axis (Nm; MuJoCo: a
 *   motor of gear 1), |tau| <= {U}_TAU_MAX. Targets span {P}_joint_lo..{P}_joint_hi, the
 *   model's joint ranges.
 * Rates: {P}_physics_step on every physics step of 1/{U}_PHYSICS_HZ s; {P}_control_step (or
 *   {P}_control_step_body) on the first physics step after a reset and every {U}_CONTROL_EVERY
 *   ({every}) steps after, before that step's {P}_physics_step; both from the state at the
 *   start of the step. Other rates change the behaviour the gains were trained for.
 * Reset (training's episode start, `ontogeny harness`, {P}_mujoco.h's {P}_mj_reset_data): the model's
 *   'rest' keyframe as written and nothing else: the pelvis's free joint at {P}_rest_root (x, y, z in m,
 *   then qw, qx, qy, qz: upright, facing +x, the lower sole {drop} m above a floor at z 0),
 *   every joint at {P}_rest_angle (rad), every velocity 0, time 0; then {P}_init. No settling
 *   and no warm-up: physics step 0 is a control step on exactly that state, and the character
 *   drops the {drop} m onto the floor under the controller. Push times and the control
 *   ticks count physics steps from the reset.
 * Pushes (`ontogeny harness --push BODY:FORCE:DX,DY,DZ:START:DURATION`, training's perturbations,
 *   {P}_mujoco.h's {P}_mj_apply_pushes): a constant force FORCE * ((DX, DY, DZ) / |(DX, DY, DZ)|) N,
 *   world frame, acting at the body's centre of mass (MuJoCo: the body's xfrc_applied[0..2],
 *   which MuJoCo applies at its xipos; no torque), on physics step k (counted from the reset)
 *   when START <= k * timestep < START + DURATION, in double as written: k times the timestep,
 *   not an accumulated time, and START + DURATION added once. It is set before the step's
 *   physics and acts for the whole step. At {_r(c.physics_hz)} Hz a push at 2 s for 0.1 s acts on steps
 *   {push_first} to {push_last} ({push_last - push_first + 1} steps: an impulse of FORCE * {_r((push_last - push_first + 1) / c.physics_hz)} N s).
 * Engine settings as trained ({P}_mujoco.h's {P}_mj_init checks each; another engine can match them):
 *   timestep    {U}_MODEL_TIMESTEP s (1/{U}_PHYSICS_HZ), fixed
 *   integrator  {U}_MODEL_INTEGRATOR: MuJoCo's {c_comment(k.integrator)}{semi}
 *   gravity     {P}_model_gravity ({", ".join(_r(v) for v in k.gravity)}) m/s^2, world frame
 *   armature    {P}_joint_armature[j], kg m^2 ({armature}): rotor inertia added to
 *               the joint's own (MuJoCo dof_armature, within 1e-9 relative); the explicit PD
 *               is stable at 1/{U}_PHYSICS_HZ s with it
 *   stiffness   {P}_joint_stiffness[j], Nm/rad ({stiffness}): a passive spring
 *               torque -stiffness * theta (MuJoCo jnt_stiffness, exactly; springref the
 *               reference pose)
 *   damping     not checked: any >= 0 passes (trained with {damping} Nm s/rad, MuJoCo dof_damping)
 *   flags       MuJoCo's mjOption flags that switch forces and constraints,
 *               {c_comment(flags)}
 *   not checked: friction, contacts, geometry (but through the standing COM height)
 * Start-up checks for any engine (each returns {U}_MODEL_OK or what differs first, with its index):
 *   {P}_check_model        the joint count, each joint range (within 1e-5 rad) and the total mass
 *                          (within {U}_MODEL_MASS_TOLERANCE of {U}_MODEL_MASS, relative);
 *   {P}_check_joint_axes   each joint's axis direction (sign included: a flipped axis turns every
 *                          torque around), in its body's frame as the MJCF writes it ({P}_joint_axis;
 *                          the trained model's bodies are not rotated at rest, so this is also the
 *                          world axis in the rest pose, facing +x);
 *   {P}_check_body_masses  the character's {U}_NBODY bodies ({P}_body_names) and each one's mass
 *                          (within {U}_BODY_MASS_TOLERANCE of the total: the same total with mass
 *                          moved between bodies moves the COM the inputs are measured from).
 * {P}_mujoco.h's {P}_mj_init runs all three and checks what MuJoCo knows besides: the engine
 * settings above, the motors, and the standing COM height recomputed from the engine's model.
 */
#define {U}_MODEL_FILE {_c(k.model_file)}
#define {U}_MODEL_SHA256 {_c(k.model_sha256)}
#define {U}_MODEL_MJB_SHA256 {_c(k.mjb_sha256)}
#define {U}_MODEL_MASS {_r(k.total_mass)}  /* kg: the character's total mass */
#define {U}_MODEL_MASS_TOLERANCE {_r(0.01)}  /* relative */
#define {U}_PASSIVE_SPRINGS {int(k.passive_springs)}  /* 1: trained with passive springs on every hinge */
#define {U}_PASSIVE_SPRING_STIFFNESS {_r(k.spring_stiffness)}  /* Nm/rad, when {U}_PASSIVE_SPRINGS */
#define {U}_NBODY {nbody}  /* the character's bodies: the pelvis and the bodies below it (no world body) */
#define {U}_BODY_NAME_MAX {max(len(n) for n in k.body_names) + 1}  /* bytes per {P}_body_names entry, NUL included */
#define {U}_BODY_MASS_TOLERANCE {_r(model_contract.BODY_MASS_TOLERANCE)}  /* of {U}_MODEL_MASS: each body's mass within this */
extern const char {P}_body_names[{U}_NBODY][{U}_BODY_NAME_MAX];  /* model order, pelvis first */
extern const double {P}_body_mass[{U}_NBODY];                    /* kg */
extern const double {P}_joint_axis[{U}_NJOINT][3];               /* unit axis, the joint's body frame */
#define {U}_MODEL_TIMESTEP {_r(1.0 / c.physics_hz)}  /* s: 1/{U}_PHYSICS_HZ */
#define {U}_MODEL_INTEGRATOR {_c(integrator)}  /* MuJoCo's {k.integrator} */
extern const double {P}_model_gravity[3];                        /* m/s^2, world frame */
extern const double {P}_joint_armature[{U}_NJOINT];              /* kg m^2, each joint's (MuJoCo dof_armature) */
extern const double {P}_joint_stiffness[{U}_NJOINT];             /* Nm/rad, each joint's passive spring (MuJoCo jnt_stiffness) */
extern const double {P}_rest_root[7];                            /* the reset: the pelvis's x, y, z (m), qw, qx, qy, qz */
extern const double {P}_rest_angle[{U}_NJOINT];                  /* the reset: each joint's angle (rad) */

/* The start-up checks' answers: {U}_MODEL_OK, or what differs first. */
enum {{
  {U}_MODEL_OK = 0,
  {U}_MODEL_NJOINT = 0x70000,        /* the joint count is not {U}_NJOINT */
  {U}_MODEL_RANGE = 0x80000,         /* + j: joint j's range is not {P}_joint_lo[j]..{P}_joint_hi[j] */
  {U}_MODEL_MASS_DIFFERS = 0x90000,  /* the total mass is not {U}_MODEL_MASS within the tolerance */
  {U}_MODEL_AXIS = 0xA0000,          /* + j: joint j's axis is not {P}_joint_axis[j] (within 1e-6) */
  {U}_MODEL_NBODY = 0xB0000,         /* the body count is not {U}_NBODY */
  {U}_MODEL_BODY_MASS = 0xC0000      /* + i: body i's mass is not {P}_body_mass[i] within the tolerance */
}};

/* Does an engine's character match? njoint joints in {U}_JOINT_* order with ranges lo..hi (rad)
 * and total_mass (kg). NaN never matches. */
int {P}_check_model(int njoint, const double lo[], const double hi[], double total_mass);
/* axis[3 j..3 j+2]: joint j's axis, any length > 0, in its body's frame (the direction is compared). */
int {P}_check_joint_axes(const double axis[3 * {U}_NJOINT]);
/* nbody bodies' masses (kg) in {P}_body_names order. */
int {P}_check_body_masses(int nbody, const double mass[]);
const char* {P}_model_status_string(int status);

"""


def _sensing_section(spec) -> str:
    """The body struct and the sensing."""
    P, U, c, k = spec.prefix, spec.upper, spec.c, spec.contract
    return f"""/* ==== Sensing: the body -> the network inputs ============================================
 *
 * Fill a {P}_body from the engine's physics, world coordinates, z up, metres, every control
 * tick, from the current state: positions and velocities of the same instant (in MuJoCo after
 * mj_step1 or mj_forward plus mj_subtreeVel, not the state mj_step leaves behind).
 *   com, com_vel  the whole character's centre of mass and its linear velocity (MuJoCo: the
 *                 pelvis subtree's subtree_com and subtree_linvel; elsewhere: sum of body mass
 *                 times body COM over the total mass, likewise for velocity: {P}_body_set_com)
 *   pelvis_pos    the pelvis body's frame origin (MuJoCo xpos)
 *   pelvis_x      the pelvis's local x axis in world coordinates: the first column of its
 *                 body-to-world rotation (MuJoCo xmat[0], xmat[3], xmat[6]; from a quaternion:
 *                 {P}_body_set_pelvis_quat)
 *   sole_r/l      the sole centres: the model's sites foot_r and foot_l (not the origins of the
 *                 talus bodies, the ankles)
 *   hand_r        the right hand: site hand_r
 *   pelvis_z      the pelvis's local z axis in world coordinates: the third column of its
 *                 rotation (MuJoCo xmat[2], xmat[5], xmat[8]; {P}_body_set_pelvis_quat sets it)
 *   pelvis_angvel the pelvis's angular velocity, world frame, rad/s (MuJoCo: cvel[0..2] of the
 *                 pelvis, which mj_step1 computes)
 *   (pelvis_z and pelvis_angvel feed only the recovery inputs: a controller of {U}_NINPUT = 7
 *   never reads them)
 * Frames: the heading is pelvis_x projected on the floor (forward), left = z x forward; if the
 * pelvis x axis is within 1e-9 of vertical, forward is world +x.
 * Inputs ({P}_sense), divided by their scales ({P}_input_scale) in this order:
 *   com_forward, com_left  COM minus the midpoint of sole_r and sole_l, ground plane, heading frame
 *   vel_forward, vel_left  com_vel in the ground plane, heading frame
 *   com_height             com z minus {U}_STANDING_COM_HEIGHT
 *   reach                  the reach state (below); bias 1
 * and, where {U}_NINPUT is 15, the recovery inputs:
 *   tilt_forward, tilt_left   pelvis_z along forward and left (the sine of the pelvis's lean)
 *   spin_forward, spin_left   pelvis_angvel about the forward and the left axis
 *   feet_forward, feet_left   sole_r minus sole_l, ground plane, heading frame
 *   sole_r_height, sole_l_height  the soles' z (foot contact: near 0)
 * {U}_STANDING_COM_HEIGHT is the COM height of the model's 'rest' keyframe minus its lower sole
 * (the keyframe starts the soles above the floor: do not use the keyframe's COM height).
 * Not finite: a NaN or infinite body value makes the inputs that use it NaN or infinite;
 * {P}_control_step then returns {U}_BAD_INPUT + i and the torques are 0 (never full torque),
 * and the reach state machine does not toggle.
 */
typedef struct {P}_body {{
  double com[3];        /* whole-body centre of mass, m */
  double com_vel[3];    /* its linear velocity, m/s */
  double pelvis_pos[3]; /* pelvis frame origin, m */
  double pelvis_x[3];   /* pelvis local x axis, world */
  double sole_r[3];     /* site foot_r, m */
  double sole_l[3];     /* site foot_l, m */
  double hand_r[3];     /* site hand_r, m */
  double pelvis_z[3];   /* pelvis local z axis, world */
  double pelvis_angvel[3]; /* pelvis angular velocity, world, rad/s */
}} {P}_body;

#define {U}_STANDING_COM_HEIGHT {_r(k.standing_com_height)}  /* m */

/* For engines without a whole-body COM: b->com and b->com_vel from n bodies' masses (kg),
 * centres of mass pos[3 i..3 i+2] (m) and their velocities vel[3 i..] (m/s; NULL: com_vel
 * left alone), mass-weighted. A total mass not > 0 gives NaN (and so {U}_BAD_INPUT). MuJoCo's
 * subtree_com sums in its own order: with MuJoCo use it ({P}_mujoco.h does). */
void {P}_body_set_com({P}_body* b, int n, const double mass[], const double pos[], const double vel[]);

/* For engines that give the pelvis orientation as a unit quaternion (w, x, y, z; body to
 * world): b->pelvis_x, the rotated x axis (1 - 2(y^2 + z^2), 2(xy + wz), 2(xz - wy)), and
 * b->pelvis_z, the rotated z axis (2(xz + wy), 2(yz - wx), 1 - 2(x^2 + y^2)). */
void {P}_body_set_pelvis_quat({P}_body* b, double w, double x, double y, double z);

/* The inputs for body b with this reach input (0 or 1). */
void {P}_sense(const {P}_body* b, {P}_real reach, {P}_real input[{U}_NINPUT]);

"""


def _reach_section(spec) -> str:
    """The reach state machine and the control step from the body."""
    P, U, c, k = spec.prefix, spec.upper, spec.c, spec.contract
    if k.reach:
        reach_doc = f"""\
 * Trained with reaching (module '{k.module}'): on every control tick, {P}_control_step_body first
 * advances the state machine with the right hand's position, then gives its state as the reach
 * input. The goal is the rest hand position ({U}_REST_HAND_*), plus {U}_REACH_OFFSET_* while
 * reaching, in the heading frame relative to the pelvis. After at least {U}_REACH_HOLD_FRAMES
 * control frames ({_r(k.reach_hold_s)} s) in a state, the first frame with the hand within
 * {U}_REACH_TOLERANCE of the goal toggles the state. s->reaches counts the reach goals reached,
 * s->returns the rest goals reached after a first reach. {P}_reach_toggle toggles by hand (no
 * count). The reach
 * input only moves the arm while the reaching module's bit is in the mask; with the bit off the
 * state machine still runs (the hand stays at rest, so the machine waits in state 1)."""
    else:
        reach_doc = f"""\
 * Not trained with reaching (module '{k.module}'): the state machine is off, the reach input
 * is always 0 and {P}_reach_toggle does nothing; the constants below are the thesis's defaults."""
    return f"""/* ==== The reach state machine, in {P}_state ===============================================
 *
{reach_doc}
 */
#define {U}_REACH {int(k.reach)}  /* 1: {P}_control_step_body runs the state machine */
#define {U}_REACH_OFFSET_FORWARD {_r(k.reach_offset[0])}  /* m, heading frame */
#define {U}_REACH_OFFSET_LEFT {_r(k.reach_offset[1])}
#define {U}_REACH_OFFSET_UP {_r(k.reach_offset[2])}
#define {U}_REACH_TOLERANCE {_r(k.reach_tol)}  /* m */
#define {U}_REACH_HOLD_S {_r(k.reach_hold_s)}
#define {U}_REACH_HOLD_FRAMES {k.reach_hold_frames}  /* control frames */
#define {U}_REST_HAND_FORWARD {_r(k.rest_hand[0])}  /* m: hand_r in the rest keyframe, heading frame from the pelvis */
#define {U}_REST_HAND_LEFT {_r(k.rest_hand[1])}
#define {U}_REST_HAND_UP {_r(k.rest_hand[2])}

/* State 0, the rest goal, no goals counted ({P}_init does this). */
void {P}_reach_reset({P}_state* s);
/* Toggle now: the goal switches, nothing is counted (nothing when {U}_REACH is 0). */
void {P}_reach_toggle({P}_state* s);
/* The current goal in world coordinates, for the body's current pelvis (for drawing). */
void {P}_reach_goal_world(const {P}_state* s, const {P}_body* b, double out[3]);

/* ==== One control tick from the body ======================================================
 * The reach state machine ({U}_REACH), {P}_sense with its state, {P}_control_step. */
int {P}_control_step_body({P}_state* s, const {P}_body* b);

"""


def _fall_section(spec) -> str:
    """The fall rules."""
    P, U, c, k = spec.prefix, spec.upper, spec.c, spec.contract
    rules = ", ".join(k.fall_rules)
    reflex = (f" the step reflex may fire on\n * the fall's velocity jumps ({P}_state.reflex_fired counts them)"
              if c.reflex is not None else "")
    whose = ("the body's alone, the stepper's (" if getattr(c, "step", None) is not None
             else "the standing module's failure rules (")
    return f"""/* ==== Falling: {whose}{c_comment(rules)}) =================
 * Bits of {P}_fallen, checked on control ticks as training did; 0: standing. A body holding a NaN
 * or an infinity is never standing: {U}_FELL_NOT_FINITE, whatever the rules.
 * {P}_fallen only reports the body it is given: it keeps no state, and its bits can clear again
 * (a sole lifted above {U}_FALL_FOOT_HIGH and put down). The first control tick with bits is the
 * fall: training ended an episode there, before that tick's torques.
 * After a fall the controller changes nothing: it has no fallen state and does not switch off
 * or get up. {P}_control_step goes on turning inputs into targets and {P}_physics_step targets
 * into torques (within {U}_TAU_MAX) for as long as they are called, on a body lying in a pose it
 * was never trained in; the reach state machine goes on{";" if reflex else "."}{reflex}{"." if reflex else ""}
 * `ontogeny harness` and {P}_mujoco.h record the first tick's rule (the report's fell,
 * fall_time_s, fall_rule; ch.fell, ch.fell_step) and keep driving to the end (`ontogeny harness
 * --stop-on-failure` ends at the training task's first failure instead). To stop: reset (the
 * keyframe, then {P}_init), or stop calling {P}_physics_step and write zero torques (a ragdoll). */
#define {U}_FELL_COM_LOW 0x1u     /* com z below {U}_STANDING_COM_HEIGHT - {U}_FALL_COM_DROP */
#define {U}_FELL_FOOT_HIGH 0x2u   /* a sole higher than {U}_FALL_FOOT_HIGH */
#define {U}_FELL_FEET_APART 0x4u  /* soles further apart than {U}_FALL_FEET_APART, horizontally */
#define {U}_FELL_NOT_FINITE 0x8u  /* a body value is NaN or infinite: the physics broke; counted as fallen */
#define {U}_FALL_COM_DROP {_r(k.com_drop)}  /* m */
#define {U}_FALL_FOOT_HIGH {_r(k.foot_high)}  /* m */
#define {U}_FALL_FEET_APART {_r(k.feet_apart)}  /* m */
unsigned {P}_fallen(const {P}_body* b);
"""


def _c(text) -> str:
    return c_string(text)


def source(spec) -> str:
    P, U, k = spec.prefix, spec.upper, spec.contract
    scales = ", ".join(_r(s) for s in k.scales)
    lo = _table([_r(o["lo"]) for o in spec.c.outputs], 6)
    hi = _table([_r(o["hi"]) for o in spec.c.outputs], 6)
    body_names = _table([_c(n) for n in k.body_names], 6)
    body_mass = _table([_r(v) for v in k.body_masses], 6)
    axes = _table(["{" + ", ".join(_r(v) for v in a) + "}" for a in k.joint_axes], 4)
    fell = []
    for rule, ident, _ in FELL_BITS:
        if rule not in k.fall_rules:
            continue
        if rule == "com_low":
            fell.append(f"  if (b->com[2] - {U}_STANDING_COM_HEIGHT < -{U}_FALL_COM_DROP) bits |= {U}_FELL_COM_LOW;")
        elif rule == "foot_high":
            fell.append(f"  if (b->sole_r[2] > {U}_FALL_FOOT_HIGH || b->sole_l[2] > {U}_FALL_FOOT_HIGH) bits |= {U}_FELL_FOOT_HIGH;")
        else:
            fell.append(f"  if ({P}_sense_feet_apart(b->sole_r, b->sole_l) > {U}_FALL_FEET_APART) bits |= {U}_FELL_FEET_APART;")
    if "feet_apart" not in k.fall_rules:
        fell.append(f"  (void){P}_sense_feet_apart;")
    fell_body = "\n".join(fell)
    core = templates_sensing.core(P, static=True)
    return f"""
/* ---- the contract: sensing, the reach state machine, falling, the model check ------------- */

static const double {P}_sense_scale[15] = {{{scales}}};  /* every input's scale, in double */
static const double {P}_rest_hand[3] = {{{U}_REST_HAND_FORWARD, {U}_REST_HAND_LEFT, {U}_REST_HAND_UP}};
static const double {P}_reach_offset[3] = {{{U}_REACH_OFFSET_FORWARD, {U}_REACH_OFFSET_LEFT, {U}_REACH_OFFSET_UP}};

/* the joint ranges, in double ({P}_check_model) */
static const double {P}_range_lo[{U}_NJOINT] = {{
{lo}
}};
static const double {P}_range_hi[{U}_NJOINT] = {{
{hi}
}};

/* the character's bodies and the joint axes: the public tables, and the copies the checks read
 * ({P}_check_body_masses, {P}_check_joint_axes; internal, so -fPIC code reads no GOT) */
const char {P}_body_names[{U}_NBODY][{U}_BODY_NAME_MAX] = {{
{body_names}
}};
const double {P}_body_mass[{U}_NBODY] = {{
{body_mass}
}};
const double {P}_joint_axis[{U}_NJOINT][3] = {{
{axes}
}};
const double {P}_model_gravity[3] = {{{", ".join(_r(v) for v in k.gravity)}}};
const double {P}_joint_armature[{U}_NJOINT] = {{
{_table([_r(v) for v in k.joint_armature], 6)}
}};
const double {P}_joint_stiffness[{U}_NJOINT] = {{
{_table([_r(v) for v in k.joint_stiffness], 6)}
}};
const double {P}_rest_root[7] = {{{", ".join(_r(v) for v in (k.rest_root or (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)))}}};
const double {P}_rest_angle[{U}_NJOINT] = {{
{_table([_r(v) for v in k.rest_angles], 6)}
}};
static const double {P}_check_mass[{U}_NBODY] = {{
{body_mass}
}};
static const double {P}_check_axis[{U}_NJOINT][3] = {{
{axes}
}};

/* -- generator/templates_sensing.py's CORE: the text of runtime_c/ont_sense.c -- */

{core}
/* -- the public functions -- */

void {P}_sense(const {P}_body* b, {P}_real reach, {P}_real input[{U}_NINPUT]) {{
  double in[15];
  int i;
  {P}_sense_inputs(b, {U}_STANDING_COM_HEIGHT, {P}_sense_scale, (double)reach, in);
  for (i = 0; i < {U}_NINPUT; i++) input[i] = ({P}_real)in[i];
}}

void {P}_body_set_com({P}_body* b, int n, const double mass[], const double pos[], const double vel[]) {{
  double total = 0.0, p[3] = {{0.0, 0.0, 0.0}}, v[3] = {{0.0, 0.0, 0.0}};
  int i, k;
  for (i = 0; i < n; i++) {{
    total += mass[i];
    for (k = 0; k < 3; k++) {{
      p[k] += mass[i] * pos[3 * i + k];
      if (vel) v[k] += mass[i] * vel[3 * i + k];
    }}
  }}
  for (k = 0; k < 3; k++) {{
    b->com[k] = total > 0.0 ? p[k] / total : (double)NAN;
    if (vel) b->com_vel[k] = total > 0.0 ? v[k] / total : (double)NAN;
  }}
}}

void {P}_body_set_pelvis_quat({P}_body* b, double w, double x, double y, double z) {{
  b->pelvis_x[0] = 1.0 - 2.0 * (y * y + z * z);
  b->pelvis_x[1] = 2.0 * (x * y + w * z);
  b->pelvis_x[2] = 2.0 * (x * z - w * y);
  b->pelvis_z[0] = 2.0 * (x * z + w * y);
  b->pelvis_z[1] = 2.0 * (y * z - w * x);
  b->pelvis_z[2] = 1.0 - 2.0 * (x * x + y * y);
}}

void {P}_reach_reset({P}_state* s) {{
  s->reach_state = 0;
  s->reach_frames = 0;
  s->reaches = 0;
  s->returns = 0;
  {P}_reach_goal(0, {P}_rest_hand, {P}_reach_offset, s->reach_goal);
}}

void {P}_reach_toggle({P}_state* s) {{
  if (!{U}_REACH) return;
  s->reach_state = !s->reach_state;
  s->reach_frames = 0;
  {P}_reach_goal(s->reach_state, {P}_rest_hand, {P}_reach_offset, s->reach_goal);
}}

void {P}_reach_goal_world(const {P}_state* s, const {P}_body* b, double out[3]) {{
  double fwd[2], left[2];
  {P}_sense_heading(b->pelvis_x, fwd, left);
  {P}_sense_from_heading(b->pelvis_pos, fwd, left, s->reach_goal, out);
}}

int {P}_control_step_body({P}_state* s, const {P}_body* b) {{
  {P}_real input[{U}_NINPUT];
  if ({U}_REACH) {{ /* ont_objectives_frame's order: the state machine, then the inputs */
    double fwd[2], left[2], hand[3];
    int reached;
    {P}_sense_heading(b->pelvis_x, fwd, left);
    {P}_sense_to_heading(b->pelvis_pos, fwd, left, b->hand_r, hand);
    reached = {P}_reach_frame(&s->reach_state, &s->reach_frames, s->reach_goal, {P}_rest_hand, {P}_reach_offset,
                              {U}_REACH_TOLERANCE, {U}_REACH_HOLD_FRAMES, hand);
    if (reached == 1) s->reaches++;
    else if (reached == 2 && s->reaches > 0) s->returns++;
  }}
  {P}_sense(b, s->reach_state ? ({P}_real)1 : ({P}_real)0, input);
  return {P}_control_step(s, input);
}}

unsigned {P}_fallen(const {P}_body* b) {{
  unsigned bits = 0;
  int k;
  for (k = 0; k < 3; k++)
    if (!isfinite(b->com[k]) || !isfinite(b->com_vel[k]) || !isfinite(b->pelvis_pos[k]) || !isfinite(b->pelvis_x[k]) ||
        !isfinite(b->sole_r[k]) || !isfinite(b->sole_l[k]) || !isfinite(b->hand_r[k]))
      bits = {U}_FELL_NOT_FINITE;
{fell_body}
  return bits;
}}

int {P}_check_model(int njoint, const double lo[], const double hi[], double total_mass) {{
  int j;
  if (njoint != {U}_NJOINT) return {U}_MODEL_NJOINT;
  for (j = 0; j < {U}_NJOINT; j++)
    if (!(fabs(lo[j] - {P}_range_lo[j]) <= 1e-5) || !(fabs(hi[j] - {P}_range_hi[j]) <= 1e-5))
      return {U}_MODEL_RANGE + j;
  if (!(fabs(total_mass - {U}_MODEL_MASS) <= {U}_MODEL_MASS_TOLERANCE * {U}_MODEL_MASS)) return {U}_MODEL_MASS_DIFFERS;
  return {U}_MODEL_OK;
}}

int {P}_check_joint_axes(const double axis[3 * {U}_NJOINT]) {{
  int j, k;
  for (j = 0; j < {U}_NJOINT; j++) {{
    const double* a = axis + 3 * j;
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (k = 0; k < 3; k++)
      if (!(n > 0.0) || !(fabs(a[k] / n - {P}_check_axis[j][k]) <= 1e-6)) return {U}_MODEL_AXIS + j;
  }}
  return {U}_MODEL_OK;
}}

int {P}_check_body_masses(int nbody, const double mass[]) {{
  int i;
  if (nbody != {U}_NBODY) return {U}_MODEL_NBODY;
  for (i = 0; i < {U}_NBODY; i++)
    if (!(fabs(mass[i] - {P}_check_mass[i]) <= {U}_BODY_MASS_TOLERANCE * {U}_MODEL_MASS)) return {U}_MODEL_BODY_MASS + i;
  return {U}_MODEL_OK;
}}

const char* {P}_model_status_string(int status) {{
  if (status == {U}_MODEL_OK) return "the model matches";
  switch ({U}_STATUS_KIND(status)) {{
    case {U}_MODEL_NJOINT: return "the joint count differs";
    case {U}_MODEL_RANGE: return "a joint range differs";
    case {U}_MODEL_MASS_DIFFERS: return "the total mass differs";
    case {U}_MODEL_AXIS: return "a joint axis differs";
    case {U}_MODEL_NBODY: return "the body count differs";
    case {U}_MODEL_BODY_MASS: return "a body's mass differs";
    default: break;
  }}
  return "unknown model status";
}}
"""
