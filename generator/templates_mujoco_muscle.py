"""The MuJoCo adapter's muscle side (<prefix>_mujoco.h): finding a character's muscles at
start-up and turning the controller's output into their excitations every tick, as the harness
does (sim_harness/harness_sim.c's hs_step, runtime_c's ont_character_ctrl) with the generated layers:

  motors          ctrl = the PD torque (templates_mujoco's tick, unchanged)
  muscle pairs    one antagonist pair per hinge on fixed tendons: <prefix>_muscle_excitations
  muscles         tendons of any kind (spatial, two-joint): <prefix>_muscle_solve on the moment arms
                  MuJoCo computed this step (d->actuator_moment's sparse rows, columns mapped from
                  qvel addresses to the controller's joints, the free root's dropped)
  motor layer     a controller trained through the evolved lower motor layer (<U>_MOTOR_LAYER):
                  <prefix>_motor_excitations from the targets, on muscle pairs only

Which one a model has is decided as runtime_c's ont_character_init decides it, per character
(its actuators: motors on its hinges, or muscles on tendons whose first wrap object lies in its
pelvis's tree), so a torque-trained controller drives a muscle model as the harness does. The
muscles keep the model's actuator order (the solve's Gauss-Seidel order, hence the bits). Kept
apart from templates_mujoco.py (the torque adapter) and templates_mujoco_check.py (its model check).
"""

from __future__ import annotations

KIND_CONSTANTS = {"motors": "MOTORS", "muscle_pairs": "MUSCLE_PAIRS", "muscles": "MUSCLES"}

# <prefix>_mj's muscle fields: (code, comment)
STRUCT_ROWS = (
    ('int actuation;', '{U}_MJ_MOTORS, {U}_MJ_MUSCLE_PAIRS or {U}_MJ_MUSCLES: what drives the joints'),
    ('int nmuscle;', "the character's muscles (0 with motors), model actuator order"),
    ('int muscle_actuator[{U}_MUSCLE_MAX];', "each muscle's actuator id: its d->ctrl index"),
    ('int muscle_act[{U}_MUSCLE_MAX];', 'its activation: d->act address'),
    ('int muscle_pos[{U}_NJOINT];', 'muscle pairs: the muscle (index above) pulling joint j up'),
    ('int muscle_neg[{U}_NJOINT];', 'and the one pulling it down'),
    ('{P}_muscle muscle[{U}_MUSCLE_MAX];', "MuJoCo's parameters of each, copied at init"),
    ('double act[{U}_MUSCLE_MAX];', 'per tick: activations read from d->act'),
    ('double len[{U}_MUSCLE_MAX];', 'actuator lengths (muscles: the general layer)'),
    ('double vel[{U}_MUSCLE_MAX];', 'and velocities'),
    ('double excite[{U}_MUSCLE_MAX];', 'the excitations written to d->ctrl'),
    ('int mom_rownnz[{U}_MUSCLE_MAX];', "the moment arms' sparse rows, controller joints as columns"),
    ('int mom_rowadr[{U}_MUSCLE_MAX];', ''),
    ('int mom_colind[{U}_MUSCLE_MAX * {U}_NJOINT];', ''),
    ('double moment[{U}_MUSCLE_MAX * {U}_NJOINT];', ''),
    ('{P}_muscle_work work;', "{P}_muscle_solve's workspace"),
    ('int dof_lo;', 'the lowest of the joints\' qvel addresses'),
    ('int dof_in_table;', '1: every joint is in joint_at'),
    ('int joint_at[2 * {U}_NJOINT];', 'the joint of qvel address dof_lo + i, or -1'),
)


def constants(spec) -> str:
    """The actuation kinds and the one the controller was trained on."""
    from .c_text import c_comment

    P, U, k = spec.prefix, spec.upper, spec.contract
    trained = KIND_CONSTANTS[k.actuation]
    return f"""/* What drives a character's joints ({P}_mj.actuation, found by {P}_mj_init). */
enum {{
  {U}_MJ_MOTORS = 0,        /* a torque motor (gear 1) on each hinge: ctrl = the PD torque */
  {U}_MJ_MUSCLE_PAIRS = 1,  /* an antagonist pair of muscles per hinge on fixed tendons: {P}_muscle_excitations */
  {U}_MJ_MUSCLES = 2        /* muscles on tendons of any kind (spatial, two-joint): {P}_muscle_solve */
}};
#define {U}_MJ_TRAINED_ACTUATION {U}_MJ_{trained}  /* the model it was trained on ({c_comment(k.model_file)}) */

"""


def init(spec) -> str:
    """<prefix>_mj_init_muscles: the character's muscles, checked as runtime_c checks them."""
    P, U, k = spec.prefix, spec.upper, spec.contract
    layer = spec.motor_layer is not None
    from .c_text import c_string, table as _table

    pos = _table([c_string(n) for n in k.muscle_pos], 4, "    ") if layer and k.muscle_pos else ""
    neg = _table([c_string(n) for n in k.muscle_neg], 4, "    ") if layer and k.muscle_neg else ""
    names = (f"""  static const char* const trained_pos[{U}_NJOINT] = {{
{pos}
  }};
  static const char* const trained_neg[{U}_NJOINT] = {{
{neg}
  }};
""" if pos else "")
    model = c_string(k.model_file)
    layer_check = f"""  if (c->actuation != {U}_MJ_MUSCLE_PAIRS) {{ /* the evolved modules map one pair per hinge */
    if (error_sz) snprintf(error, (size_t)error_sz, "the controller drives an evolved lower motor layer (trained on %s), "
                           "which needs one antagonist pair of muscles per hinge on fixed tendons; the character under "
                           "%spelvis has %s", {model}, prefix,
                           c->actuation == {U}_MJ_MOTORS ? "torque motors" : "muscles on tendons spanning several joints");
    return -1;
  }}
""" if layer else ""
    name_check = f"""  for (j = 0; j < {U}_NJOINT; j++) {{ /* the pairs the layer was evolved on, by name */
    const char* side[2];
    int s;
    side[0] = trained_pos[j], side[1] = trained_neg[j];
    for (s = 0; s < 2; s++) {{
      const char* have = mj_id2name(m, mjOBJ_ACTUATOR, c->muscle_actuator[s ? c->muscle_neg[j] : c->muscle_pos[j]]);
      if (snprintf(name, sizeof(name), "%s%s", prefix, side[s]) >= (int)sizeof(name) || !have || strcmp(have, name) != 0) {{
        if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' is pulled %s by muscle '%s', but the motor layer "
                               "was evolved with '%s'", prefix, {P}_joint_names[j], s ? "down" : "up",
                               have ? have : "(unnamed)", name);
        return -1;
      }}
    }}
  }}
""" if pos else ""
    return f"""/* The body a tendon's path starts in (its first wrap object's), or -1. */
static inline int {P}_mj_tendon_body(const mjModel* m, int tendon) {{
  int w;
  for (w = m->tendon_adr[tendon]; w < m->tendon_adr[tendon] + m->tendon_num[tendon]; w++) {{
    int id = m->wrap_objid[w];
    if (id < 0) continue;
    if (m->wrap_type[w] == mjWRAP_JOINT) return m->jnt_bodyid[id];
    if (m->wrap_type[w] == mjWRAP_SITE) return m->site_bodyid[id];
    if (m->wrap_type[w] == mjWRAP_SPHERE || m->wrap_type[w] == mjWRAP_CYLINDER) return m->geom_bodyid[id];
  }}
  return -1;
}}

/* 1 when actuator a is a muscle-like actuator of this character: it pulls a tendon that starts
 * in the tree of c's pelvis. */
static inline int {P}_mj_character_tendon(const {P}_mj* c, const mjModel* m, int a) {{
  int b;
  if (m->actuator_trntype[a] != mjTRN_TENDON) return 0;
  b = {P}_mj_tendon_body(m, m->actuator_trnid[2 * a]);
  return b >= 0 && m->body_rootid[b] == m->body_rootid[c->pelvis];
}}

/* The joint (controller order) whose qvel address is v, or -1 (the free root, another character):
 * a table over the character's qvel addresses where they lie close together (one character's do). */
static inline int {P}_mj_joint_of_dof(const {P}_mj* c, int v) {{
  int j;
  if (v >= c->dof_lo && v - c->dof_lo < 2 * {U}_NJOINT) return c->joint_at[v - c->dof_lo];
  if (c->dof_in_table) return -1;
  for (j = 0; j < {U}_NJOINT; j++)
    if (c->dof[j] == v) return j;
  return -1;
}}

static inline void {P}_mj_dof_table({P}_mj* c) {{
  int j;
  c->dof_lo = c->dof[0];
  for (j = 1; j < {U}_NJOINT; j++)
    if (c->dof[j] < c->dof_lo) c->dof_lo = c->dof[j];
  for (j = 0; j < 2 * {U}_NJOINT; j++) c->joint_at[j] = -1;
  c->dof_in_table = 1;
  for (j = 0; j < {U}_NJOINT; j++)
    if (c->dof[j] - c->dof_lo < 2 * {U}_NJOINT) c->joint_at[c->dof[j] - c->dof_lo] = j;
    else c->dof_in_table = 0;
}}

/* The moment arms of d's state (after mj_step1 or mj_fwdPosition), as runtime_c's
 * ont_character_moments maps them: each muscle's sparse row, columns as controller joints. */
static inline void {P}_mj_moments({P}_mj* c, const mjData* d) {{
  int i, k, j, n = 0;
  for (i = 0; i < c->nmuscle; i++) {{
    int a = c->muscle_actuator[i];
    c->mom_rowadr[i] = n;
    for (k = d->moment_rowadr[a]; k < d->moment_rowadr[a] + d->moment_rownnz[a]; k++) {{
      if ((j = {P}_mj_joint_of_dof(c, d->moment_colind[k])) < 0 || n == {U}_MUSCLE_MAX * {U}_NJOINT) continue;
      c->mom_colind[n] = j;
      c->moment[n++] = d->actuator_moment[k];
    }}
    c->mom_rownnz[i] = n - c->mom_rowadr[i];
  }}
}}

/* After the joints are found: the character's muscles (none: motors), checked as runtime_c's
 * ont_character_init checks a muscle model; 0, or -1 with a message naming the actuator or hinge. */
static inline int {P}_mj_init_muscles({P}_mj* c, const mjModel* m, const char* prefix, char* error, int error_sz) {{
{names}  char name[256];
  int a, j, i, general = 0;
  c->actuation = {U}_MJ_MOTORS;
  c->nmuscle = 0;
  {P}_mj_dof_table(c);
  for (a = 0; a < m->nu; a++) {{
    if (!{P}_mj_character_tendon(c, m, a)) continue;
    if (c->nmuscle == {U}_MUSCLE_MAX) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "the character under %spelvis has more than %d muscles "
                             "({U}_MUSCLE_MAX)", prefix, {U}_MUSCLE_MAX);
      return -1;
    }}
    c->muscle_actuator[c->nmuscle++] = a;
  }}
  if (!c->nmuscle) {{
{layer_check}    return 0;
  }}
  for (j = 0; j < {U}_NJOINT; j++) {{
    c->muscle_pos[j] = c->muscle_neg[j] = -1;
    if (c->actuator[j] >= 0) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' is driven by a motor (actuator %d), but the "
                             "character's tendons are pulled by muscles: a model is all motors or all muscles",
                             prefix, {P}_joint_names[j], c->actuator[j]);
      return -1;
    }}
  }}
  for (i = 0; i < c->nmuscle; i++) {{
    int t, w;
    const char* an;
    a = c->muscle_actuator[i];
    an = mj_id2name(m, mjOBJ_ACTUATOR, a);
    t = m->actuator_trnid[2 * a];
    w = m->tendon_adr[t];
    if (m->actuator_gaintype[a] != mjGAIN_MUSCLE || m->actuator_biastype[a] != mjBIAS_MUSCLE ||
        m->actuator_dyntype[a] != mjDYN_MUSCLE || m->actuator_actnum[a] != 1) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "actuator %d ('%s'): in a muscle model every actuator must be a "
                             "<muscle> (MuJoCo's muscle gain, bias and dynamics)", a, an ? an : "");
      return -1;
    }}
    if (m->actuator_dynprm[mjNDYN * a + 2] != 0.0) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "actuator %d ('%s'): the muscle layer needs tausmooth 0 "
                             "(hard switching)", a, an ? an : "");
      return -1;
    }}
    if (m->tendon_num[t] != 1 || m->wrap_type[w] != mjWRAP_JOINT) general = 1;
    c->muscle_act[i] = m->actuator_actadr[a];
    for (j = 0; j < 2; j++) c->muscle[i].lengthrange[j] = m->actuator_lengthrange[2 * a + j];
    for (j = 0; j < 9; j++) c->muscle[i].prm[j] = m->actuator_gainprm[mjNGAIN * a + j];
    for (j = 0; j < 3; j++) c->muscle[i].dynprm[j] = m->actuator_dynprm[mjNDYN * a + j];
    c->muscle[i].acc0 = m->actuator_acc0[a];
    c->muscle[i].dof = -1;
    c->muscle[i].coef = 0.0;
  }}
  if (general) {{ /* the general layer: at rest every hinge needs a muscle pulling it each way */
    unsigned up[{U}_NJOINT], down[{U}_NJOINT];
    int k;
    mjData* t = mj_makeData(m);
    c->actuation = {U}_MJ_MUSCLES;
    if (!t) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "mj_makeData failed (for the muscles' moment arms at rest)");
      return -1;
    }}
    {P}_mj_set_rest_pose(c, m, t, 0.0, 0.0);
    mj_fwdPosition(m, t);
    {P}_mj_moments(c, t);
    mj_deleteData(t);
    for (j = 0; j < {U}_NJOINT; j++) up[j] = down[j] = 0;
    for (i = 0; i < c->nmuscle; i++)
      for (k = c->mom_rowadr[i]; k < c->mom_rowadr[i] + c->mom_rownnz[i]; k++) {{
        if (c->moment[k] < -1e-6) up[c->mom_colind[k]] = 1;
        if (c->moment[k] > 1e-6) down[c->mom_colind[k]] = 1;
      }}
    for (j = 0; j < {U}_NJOINT; j++)
      if (!up[j] || !down[j]) {{
        if (error_sz) snprintf(error, (size_t)error_sz, "hinge '%s%s' has no muscle pulling it %s at rest", prefix,
                               {P}_joint_names[j], up[j] ? "down" : "up");
        return -1;
      }}
  }} else {{ /* the pair layer: exactly one muscle pulling each hinge up (coef < 0) and one down */
    c->actuation = {U}_MJ_MUSCLE_PAIRS;
    for (i = 0; i < c->nmuscle; i++) {{
      int t, w, *side;
      a = c->muscle_actuator[i];
      t = m->actuator_trnid[2 * a];
      w = m->tendon_adr[t];
      for (j = 0; j < {U}_NJOINT; j++)
        if (m->jnt_qposadr[m->wrap_objid[w]] == c->qpos[j] && m->jnt_type[m->wrap_objid[w]] == mjJNT_HINGE) break;
      if (j == {U}_NJOINT) {{
        if (error_sz) snprintf(error, (size_t)error_sz, "actuator %d: its fixed tendon pulls a joint the controller "
                               "does not drive", a);
        return -1;
      }}
      c->muscle[i].dof = j;
      c->muscle[i].coef = m->wrap_prm[w] * m->actuator_gear[6 * a];
      side = c->muscle[i].coef < 0 ? &c->muscle_pos[j] : &c->muscle_neg[j];
      if (!(c->muscle[i].coef != 0.0) || *side >= 0) {{
        if (error_sz) snprintf(error, (size_t)error_sz, "actuator %d: each hinge needs exactly one muscle pulling it up "
                               "and one down ('%s%s' has another, or the coefficient is 0)", a, prefix, {P}_joint_names[j]);
        return -1;
      }}
      *side = i;
    }}
    for (j = 0; j < {U}_NJOINT; j++)
      if (c->muscle_pos[j] < 0 || c->muscle_neg[j] < 0) {{
        if (error_sz) snprintf(error, (size_t)error_sz, "hinge '%s%s' has no muscle pulling it %s", prefix,
                               {P}_joint_names[j], c->muscle_pos[j] < 0 ? "up" : "down");
        return -1;
      }}
  }}
{layer_check}{name_check}  (void)name;
  return 0;
}}

"""


def tick(spec) -> str:
    """<prefix>_mj_muscles: one tick's excitations into d->ctrl, the harness's order."""
    P, U = spec.prefix, spec.upper
    if spec.motor_layer is not None:
        body = f"""  (void)m, (void)tau; /* the evolved layer: the targets, not the PD torque */
  {P}_motor_excitations(c->muscle_pos, c->muscle_neg, c->ctl.target, theta, dtheta, c->act, c->excite);"""
    else:
        body = f"""  if (c->actuation == {U}_MJ_MUSCLES) {{ /* muscles spanning several joints: this state's moment arms */
    for (i = 0; i < c->nmuscle; i++) {{
      c->len[i] = d->actuator_length[c->muscle_actuator[i]];
      c->vel[i] = d->actuator_velocity[c->muscle_actuator[i]];
    }}
    {P}_mj_moments(c, d);
    {P}_muscle_solve(c->muscle, c->nmuscle, c->len, c->vel, c->mom_rownnz, c->mom_rowadr, c->mom_colind, c->moment,
                    tau, c->act, m->opt.timestep, &c->work, c->excite);
  }} else {{
    {P}_muscle_excitations(c->muscle, c->nmuscle, c->muscle_pos, c->muscle_neg, tau, theta, dtheta, c->act,
                          m->opt.timestep, c->excite);
  }}"""
    return f"""/* A muscle character's tick (after {P}_physics_step): the excitations of its muscles into d->ctrl. */
static inline void {P}_mj_muscles({P}_mj* c, const mjModel* m, mjData* d, const {P}_real theta[{U}_NJOINT],
                                 const {P}_real dtheta[{U}_NJOINT], const {P}_real tau[{U}_NJOINT]) {{
  int i;
  for (i = 0; i < c->nmuscle; i++) c->act[i] = d->act[c->muscle_act[i]];
{body}
  for (i = 0; i < c->nmuscle; i++) d->ctrl[c->muscle_actuator[i]] = c->excite[i];
}}

"""


def doc(spec) -> str:
    """The adapter header's paragraph on muscles."""
    from .c_text import c_comment

    P, U, k = spec.prefix, spec.upper, spec.contract
    layer = (f" * This controller was trained through an evolved lower motor layer ({U}_MOTOR_LAYER 1): it needs\n"
             f" * muscle pairs, the same muscles by name as {c_comment(k.model_file)} ({P}_motor_excitations replaces the PD torque).\n"
             if spec.motor_layer is not None else "")
    return f""" * Muscles: {P}_mj_init finds what drives the joints (ch.actuation, {U}_MJ_TRAINED_ACTUATION is what
 * {c_comment(k.model_file)} has) as Ontogeny's runtime does: a torque motor per hinge ({U}_MJ_MOTORS); or
 * muscles (MuJoCo <muscle>, hard-switching activation) on tendons starting in the character's
 * bodies, in actuator order: one antagonist pair per hinge on fixed tendons ({U}_MJ_MUSCLE_PAIRS:
 * every tick {P}_muscle_excitations turns the PD torque into excitations), or tendons of any kind
 * ({U}_MJ_MUSCLES: {P}_muscle_solve on the moment arms MuJoCo computed in mj_step1, every hinge
 * pulled both ways at rest). A PD controller drives any of the three (as `ontogeny harness --model`
 * does); the model is refused, naming the actuator or hinge, where it mixes motors and muscles,
 * an actuator is not a muscle, or a hinge lacks a pair. The workspace lives in {P}_mj (room for
 * {U}_MUSCLE_MAX muscles: sizeof({P}_mj) is about 74 kB); nothing is allocated per tick. Called
 * after mj_step instead of between mj_step1 and mj_step2, the muscles' lengths and moment arms
 * are those of the state before the step on ticks without a control step (positions stale).
{layer} *
"""

