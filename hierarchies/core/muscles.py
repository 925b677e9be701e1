"""The muscle layer in Python: the reference of generator/templates_muscle.py's C, and the muscle
table `ontogeny model-info --muscles` prints.

The functions below are CORE's (runtime_c/ont_muscle.c, every generated <prefix>.c) operation for
operation, so on the same doubles they give the same bits (tests/test_muscles.py); MuJoCo's
muscle curves (mju_muscleGain, mju_muscleBias, mju_muscleDynamics) copied as the C copies them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# The antagonist's activation: enough to keep it taut and its force in the feed-forward, low
# enough to cost little (see README "Muscles").
COCONTRACTION = 0.05
# The general layer (PFX_muscle_solve): sweeps of coordinate descent per physics step (8: the
# reaching fitness changes < 0.1 % from 8 to 32), the regularisation weight relative to each
# muscle's squared torque per unit activation (a tie-breaker among muscles that make the same
# torques; 0.1 % of the torque), and the activation it pulls toward (README "Muscles").
SOLVE_SWEEPS = 8
SOLVE_LAMBDA = 0.001
SOLVE_AREF = 0.0

MINVAL = 1e-15  # mjMINVAL


@dataclass(frozen=True)
class Muscle:
    """One muscle on a fixed tendon of one hinge: ont_muscle's fields."""
    name: str
    dof: int
    coef: float  # actuator length per radian, m; < 0 pulls the angle up
    lengthrange: tuple
    prm: tuple  # gainprm: range[2], force, scale, lmin, lmax, vmax, fpmax, fvmax
    dynprm: tuple  # tau_act, tau_deact, tausmooth
    acc0: float


def _max(a, b):
    return a if a > b else b


def _unit(x):
    return (x if x < 1.0 else 1.0) if x > 0.0 else 0.0


def gain_length(length, lmin, lmax):
    if lmin <= length and length <= lmax:
        a, b = 0.5 * (lmin + 1), 0.5 * (1 + lmax)
        if length <= a:
            x = (length - lmin) / _max(MINVAL, a - lmin)
            return 0.5 * x * x
        if length <= 1:
            x = (1 - length) / _max(MINVAL, 1 - a)
            return 1 - 0.5 * x * x
        if length <= b:
            x = (length - 1) / _max(MINVAL, b - 1)
            return 1 - 0.5 * x * x
        x = (lmax - length) / _max(MINVAL, lmax - b)
        return 0.5 * x * x
    return 0.0


def _fmax(mu):
    return mu.prm[3] / _max(MINVAL, mu.acc0) if mu.prm[2] < 0 else mu.prm[2]


def gain(mu, length, vel):
    prm = mu.prm
    force, vmax, fvmax = _fmax(mu), prm[6], prm[8]
    L0 = (mu.lengthrange[1] - mu.lengthrange[0]) / _max(MINVAL, prm[1] - prm[0])
    L = prm[0] + (length - mu.lengthrange[0]) / _max(MINVAL, L0)
    V = vel / _max(MINVAL, L0 * vmax)
    FL, y = gain_length(L, prm[4], prm[5]), fvmax - 1
    if V <= -1:
        FV = 0.0
    elif V <= 0:
        FV = (V + 1) * (V + 1)
    elif V <= y:
        FV = fvmax - (y - V) * (y - V) / _max(MINVAL, y)
    else:
        FV = fvmax
    return -force * FL * FV


def bias(mu, length):
    prm = mu.prm
    force, lmax, fpmax = _fmax(mu), prm[5], prm[7]
    L0 = (mu.lengthrange[1] - mu.lengthrange[0]) / _max(MINVAL, prm[1] - prm[0])
    L = prm[0] + (length - mu.lengthrange[0]) / _max(MINVAL, L0)
    b = 0.5 * (1 + lmax)
    if L <= 1:
        return 0.0
    if L <= b:
        x = (L - 1) / _max(MINVAL, b - 1)
        return -force * fpmax * 0.5 * x * x
    x = (L - b) / _max(MINVAL, b - 1)
    return -force * fpmax * (0.5 + x)


def dynamics(mu, ctrl, act):
    ctrlclamp = 0.0 if ctrl < 0 else (1.0 if ctrl > 1 else ctrl)
    actclamp = 0.0 if act < 0 else (1.0 if act > 1 else act)
    tau_act, tau_deact = mu.dynprm[0] * (0.5 + 1.5 * actclamp), mu.dynprm[1] / (0.5 + 1.5 * actclamp)
    dctrl = ctrlclamp - act
    if mu.dynprm[2] < MINVAL:
        tau = tau_act if dctrl > 0 else tau_deact
    else:
        x = dctrl / mu.dynprm[2] + 0.5
        s = 0.0 if x <= 0 else (1.0 if x >= 1 else x * x * x * (3 * x * (2 * x - 5) + 10))
        tau = tau_deact + (tau_act - tau_deact) * s
    return dctrl / _max(MINVAL, tau)


def excitation(mu, act, act_next, dt):
    actclamp = 0.0 if act < 0 else (1.0 if act > 1 else act)
    tau = mu.dynprm[0] * (0.5 + 1.5 * actclamp) if act_next > act else mu.dynprm[1] / (0.5 + 1.5 * actclamp)
    return _unit(act + (act_next - act) * tau / dt)


def activations(mus, pos, neg, tau, theta, dtheta, act, dt, cocontraction=COCONTRACTION) -> np.ndarray:
    """The excitations (indexed like mus and act) for the DoF torques tau (ont_muscle_activations)."""
    ctrl = np.zeros(len(mus))
    for j in range(len(pos)):
        t = float(tau[j])
        ag, an = (neg[j], pos[j]) if t < 0 else (pos[j], neg[j])
        g, n = mus[ag], mus[an]
        len_n, vel_n = n.coef * float(theta[j]), n.coef * float(dtheta[j])
        u_n = excitation(n, float(act[an]), cocontraction, dt)
        a_n = float(act[an]) + dynamics(n, u_n, float(act[an])) * dt
        gain_n = gain(n, len_n, vel_n)
        f_n = gain_n * a_n + bias(n, len_n)
        len_g, vel_g = g.coef * float(theta[j]), g.coef * float(dtheta[j])
        need = (t - n.coef * f_n) / g.coef
        gn, bs = gain(g, len_g, vel_g), bias(g, len_g)
        a = (need - bs) / gn if gn < 0 else (1.0 if need < bs else 0.0)
        u_g = excitation(g, float(act[ag]), _unit(a), dt)
        a_g = float(act[ag]) + dynamics(g, u_g, float(act[ag])) * dt
        rest = t - g.coef * (gn * a_g + bs) - n.coef * f_n
        extra = rest / (n.coef * gain_n) if gain_n < 0 else 0.0
        if extra > 0:
            u_n = excitation(n, float(act[an]), _unit(a_n + extra), dt)
        ctrl[ag] = u_g
        ctrl[an] = u_n
    return ctrl


def _clamp(x, lo, hi):
    return (x if x < hi else hi) if x > lo else lo


def _finite0(x):
    return x * 0.0 == 0.0


def solve(mus, length, velocity, rownnz, rowadr, colind, moment, tau, act, dt, sweeps=SOLVE_SWEEPS,
          lam=SOLVE_LAMBDA, aref=SOLVE_AREF) -> np.ndarray:
    """The general layer (ont_muscle_solve): excitations for the DoF torques tau from muscles whose
    moment arms d length / d angle are the CSR rows (rownnz, rowadr, colind, moment)."""
    nm, ndof = len(mus), len(tau)
    r = [float(t) for t in tau]
    gain_, bias_, lo, hi, a, norm, weight = ([0.0] * nm for _ in range(7))
    rows = [range(int(rowadr[i]), int(rowadr[i]) + int(rownnz[i])) for i in range(nm)]
    mom = [float(x) for x in moment]
    col = [int(x) for x in colind]
    for i, mu in enumerate(mus):
        ln, v, ac = float(length[i]), float(velocity[i]), float(act[i])
        gain_[i], bias_[i] = gain(mu, ln, v), bias(mu, ln)
        lo[i] = ac + dynamics(mu, 0.0, ac) * dt
        hi[i] = ac + dynamics(mu, 1.0, ac) * dt
        ok = gain_[i] * 0.0 + bias_[i] * 0.0 + lo[i] * 0.0 + hi[i] * 0.0 + ln * 0.0 + v * 0.0
        for k in rows[i]:
            ok += mom[k] * 0.0 + r[col[k]] * 0.0
        norm[i] = 0.0 if ok == 0.0 else -1.0
    for j in range(ndof):
        if not _finite0(r[j]):
            r[j] = 0.0
    for i in range(nm):
        if norm[i] < 0:
            continue
        a[i] = _clamp(float(act[i]), lo[i], hi[i])
        for k in rows[i]:
            c = mom[k] * gain_[i]
            r[col[k]] -= c * a[i] + mom[k] * bias_[i]
            norm[i] += c * c
        weight[i] = lam * norm[i] + 1e-9
        norm[i] += weight[i]
    for _ in range(sweeps):
        for i in range(nm):
            if norm[i] < 0:
                continue
            dot = 0.0
            for k in rows[i]:
                dot += mom[k] * gain_[i] * r[col[k]]
            nxt = _clamp(a[i] + (dot - weight[i] * (a[i] - aref)) / norm[i], lo[i], hi[i])
            step = nxt - a[i]
            for k in rows[i]:
                r[col[k]] -= mom[k] * gain_[i] * step
            a[i] = nxt
    return np.array([0.0 if norm[i] < 0 else excitation(mus[i], float(act[i]), a[i], dt) for i in range(nm)])


def moments(model, data, hinges=None):
    """MuJoCo's sparse actuator_moment rows with the columns mapped to the hinges' DoF order and
    the root's dropped (ont_character_moments): rownnz, rowadr, colind, moment."""
    import mujoco

    if hinges is None:
        hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    dof_of = {int(model.jnt_dofadr[j]): k for k, j in enumerate(hinges)}
    rownnz, rowadr, colind, moment = [], [], [], []
    for a in range(model.nu):
        rowadr.append(len(colind))
        start = int(data.moment_rowadr[a])
        for k in range(start, start + int(data.moment_rownnz[a])):
            v = int(data.moment_colind[k])
            if v in dof_of:
                colind.append(dof_of[v])
                moment.append(float(data.actuator_moment[k]))
        rownnz.append(len(colind) - rowadr[-1])
    return rownnz, rowadr, colind, moment


@dataclass(frozen=True)
class MuscleSet:
    muscles: list  # Muscle, actuator order
    pos: list  # per DoF: index of the muscle that pulls the angle up (the pair layer; [] for general)
    neg: list
    dof_names: list
    general: bool = False  # muscles on spatial or multi-joint tendons: the general layer (solve)


def from_model(model) -> MuscleSet | None:
    """The model's muscles as ont_character_init reads them; None for a torque model. Refuses
    (ValueError) what the layer cannot drive, as the C does."""
    import mujoco

    if model.nu == 0 or model.actuator_gaintype[0] != mujoco.mjtGain.mjGAIN_MUSCLE:
        return None
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    index = {j: k for k, j in enumerate(hinges)}
    if any(model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON and
           (model.tendon_num[model.actuator_trnid[a, 0]] != 1 or
            model.wrap_type[model.tendon_adr[model.actuator_trnid[a, 0]]] != mujoco.mjtWrap.mjWRAP_JOINT)
           for a in range(model.nu)):
        return _general_from_model(model, hinges)
    pos, neg, mus = [-1] * len(hinges), [-1] * len(hinges), []
    for a in range(model.nu):
        t = int(model.actuator_trnid[a, 0])
        adr = int(model.tendon_adr[t])
        if (model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_TENDON or model.tendon_num[t] != 1
                or model.wrap_type[adr] != mujoco.mjtWrap.mjWRAP_JOINT or int(model.wrap_objid[adr]) not in index):
            raise ValueError(f"actuator {a}: a muscle must pull a fixed tendon of one hinge")
        dof = index[int(model.wrap_objid[adr])]
        mu = Muscle(model.actuator(a).name, dof, float(model.wrap_prm[adr] * model.actuator_gear[a, 0]),
                    tuple(float(x) for x in model.actuator_lengthrange[a]), tuple(float(x) for x in model.actuator_gainprm[a, :9]),
                    tuple(float(x) for x in model.actuator_dynprm[a, :3]), float(model.actuator_acc0[a]))
        side = pos if mu.coef < 0 else neg
        if side[dof] >= 0:
            raise ValueError(f"actuator {a}: each hinge needs exactly one muscle pulling it up and one down")
        side[dof] = a
        mus.append(mu)
    return MuscleSet(mus, pos, neg, [model.joint(j).name for j in hinges])


def _muscle(model, a, dof=-1, coef=0.0) -> Muscle:
    return Muscle(model.actuator(a).name, dof, coef, tuple(float(x) for x in model.actuator_lengthrange[a]),
                  tuple(float(x) for x in model.actuator_gainprm[a, :9]), tuple(float(x) for x in model.actuator_dynprm[a, :3]),
                  float(model.actuator_acc0[a]))


def _general_from_model(model, hinges) -> MuscleSet:
    """The general layer's muscles (runtime_c's muscles_general_init, its refusals too)."""
    import mujoco

    for a in range(model.nu):
        name = model.actuator(a).name
        if (model.actuator_gaintype[a] != mujoco.mjtGain.mjGAIN_MUSCLE or model.actuator_biastype[a] != mujoco.mjtBias.mjBIAS_MUSCLE
                or model.actuator_dyntype[a] != mujoco.mjtDyn.mjDYN_MUSCLE):
            raise ValueError(f"actuator {a} ({name}): in a muscle model every actuator must be a <muscle>")
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_TENDON:
            raise ValueError(f"actuator {a} ({name}): a muscle must pull a tendon")
        if model.actuator_dynprm[a, 2] != 0.0:
            raise ValueError(f"actuator {a} ({name}): the muscle layer needs tausmooth 0 (hard switching)")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "rest"))
    mujoco.mj_forward(model, data)
    rownnz, rowadr, colind, moment = moments(model, data, hinges)
    up, down = set(), set()
    for a in range(model.nu):
        for k in range(rowadr[a], rowadr[a] + rownnz[a]):
            (up if moment[k] < -1e-6 else down if moment[k] > 1e-6 else set()).add(colind[k])
    for k, j in enumerate(hinges):
        if k not in up or k not in down:
            raise ValueError(f"hinge '{model.joint(j).name}' has no muscle pulling it {'down' if k in up else 'up'} at rest")
    return MuscleSet([_muscle(model, a) for a in range(model.nu)], [], [], [model.joint(j).name for j in hinges], True)


def moment_arms_at_rest(model) -> np.ndarray:
    """Moment arm of every actuator about every hinge at the 'rest' keyframe (nu x nhinge, m):
    the torque per newton of pull, -d length / d angle by central differences of MuJoCo's own
    actuator_length, so it holds for any tendon, fixed or spatial."""
    import mujoco

    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "rest")
    out = np.zeros((model.nu, len(hinges)))
    h = 1e-6
    for k, j in enumerate(hinges):
        lengths = []
        for step in (h, -h):
            mujoco.mj_resetDataKeyframe(model, data, key)
            data.qpos[model.jnt_qposadr[j]] += step
            mujoco.mj_forward(model, data)
            lengths.append(data.actuator_length.copy())
        out[:, k] = -(lengths[0] - lengths[1]) / (2 * h)
    return out


def format_table(model) -> str:
    """The table `ontogeny model-info --muscles` prints."""
    import mujoco

    if model.nu == 0 or model.actuator_gaintype[0] != mujoco.mjtGain.mjGAIN_MUSCLE:
        return "no muscles: the model's actuators are torque motors"
    hinges = [model.joint(j).name for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    arms = moment_arms_at_rest(model)
    lines = [f"{'muscle':<28}{'F_max N':>9}{'moment arms at rest, m (+ pulls the angle up)':>48}"]
    for a in range(model.nu):
        spans = "  ".join(f"{hinges[k]} {arms[a, k]:+.4f}" for k in np.flatnonzero(np.abs(arms[a]) > 1e-9))
        lines.append(f"{model.actuator(a).name:<28}{model.actuator_gainprm[a, 2]:>9.0f}    {spans}")
    lines.append("")
    lines.append(f"{model.nu} muscles, {model.ntendon} tendons, activation time constants "
                 f"{model.actuator_dynprm[0, 0] * 1000:g} / {model.actuator_dynprm[0, 1] * 1000:g} ms")
    return "\n".join(lines)
