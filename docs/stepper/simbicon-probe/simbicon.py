"""Feasibility probe: a SIMBICON gait (Yin, Loken, van de Panne 2007) on humanoid27 under the
project's PD law (kp per contract.DEFAULT_KP, kv = 2 sqrt(kp), |tau| <= 200, PD at 500 Hz,
targets at 100 Hz). Reads the full state (research only). Torso held in the world frame through
the stance hip: tau_stance = tau_torso - tau_swing (realised as a PD target that gives that
torque at the control instant)."""
import math
import sys

import mujoco
import numpy as np

XML = str(__import__("pathlib").Path(__file__).resolve().parents[3] / "hierarchies" / "models" / "humanoid27.xml")
KP = {"lumbar": 1000.0, "hip": 500.0, "knee": 500.0, "ankle": 400.0, "mtp": 100.0, "shoulder": 400.0,
      "elbow": 300.0, "wrist": 100.0}
TAU = 200.0

# parameter vector: name, default
PARAMS = [
    ("T", 0.30),          # state A duration (s)
    ("swh_a", 0.50),      # swing hip world angle, state A (rad forward)
    ("swk_a", 1.10),      # swing knee flexion A
    ("swa_a", 0.30),      # swing ankle dorsiflexion A
    ("swh_b", -0.10),     # swing hip world angle, state B
    ("swk_b", 0.05),
    ("swa_b", 0.00),
    ("stk", 0.05),        # stance knee
    ("cd", 0.50),         # sagittal feedback on d (COM - stance ankle)
    ("cv", 0.20),         # and v
    ("cd_l", 0.50),       # lateral feedback
    ("cv_l", 0.20),
    ("lat0", 0.00),       # swing hip world adduction (outward negative)
    ("torso_kp", 1000.0),
    ("torso_kd", 100.0),
    ("torso_pitch", 0.0),
]
NAMES = [p[0] for p in PARAMS]
DEF = np.array([p[1] for p in PARAMS])


class Sim:
    def __init__(self):
        self.m = mujoco.MjModel.from_xml_path(XML)
        self.d = mujoco.MjData(self.m)
        m = self.m
        self.jn = [m.joint(i).name for i in range(1, m.njnt)]
        self.qa = np.array([m.joint(n).qposadr[0] for n in self.jn])
        self.va = np.array([m.joint(n).dofadr[0] for n in self.jn])
        self.kp = np.array([KP[n.split("_")[0]] for n in self.jn])
        self.kv = 2 * np.sqrt(self.kp)
        self.lo = np.array([m.joint(n).range[0] for n in self.jn])
        self.hi = np.array([m.joint(n).range[1] for n in self.jn])
        self.act = np.array([m.actuator(n).id for n in self.jn])
        self.J = {n: k for k, n in enumerate(self.jn)}
        self.body = {m.body(i).name: i for i in range(m.nbody)}
        self.foot_geoms = {s: {g for g in range(m.ngeom) if m.geom_bodyid[g] in (self.body[f"talus_{s}"], self.body[f"toes_{s}"])}
                           for s in "rl"}
        # passive spring-damper of section 5.2.1 is applied by runtime_c; leave it off here

    def reset(self):
        mujoco.mj_resetDataKeyframe(self.m, self.d, 0)
        mujoco.mj_forward(self.m, self.d)

    def q(self):
        return self.d.qpos[self.qa].copy(), self.d.qvel[self.va].copy()

    def foot_force(self):
        f = {"r": 0.0, "l": 0.0}
        c6 = np.zeros(6)
        for i in range(self.d.ncon):
            c = self.d.contact[i]
            for s in "rl":
                if c.geom1 in self.foot_geoms[s] or c.geom2 in self.foot_geoms[s]:
                    mujoco.mj_contactForce(self.m, self.d, i, c6)
                    f[s] += abs(c6[0])
        return f


def yaw_of(R):
    x = R[:, 0]
    return math.atan2(x[1], x[0])


def heading_frame(v, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]])


class Gait:
    def __init__(self, sim, p, speed_gain=0.0):
        self.s, self.p = sim, dict(zip(NAMES, p))
        self.stance = "r"
        self.t = 0.0
        self.state = 0  # 0: A, 1: B
        self.steps = 0

    def control(self, dt, f, push_vel_cmd=0.0):
        s, p, d = self.s, self.p, self.s.d
        q, qd = s.q()
        target = np.zeros(len(q))
        Rp = d.xmat[s.body["pelvis"]].reshape(3, 3)
        yaw = yaw_of(Rp)
        zax = heading_frame(Rp[:, 2], yaw)
        pitch = math.atan2(zax[0], zax[2])  # forward positive
        roll = math.atan2(zax[1], zax[2])   # lean left positive
        w = heading_frame(d.cvel[s.body["pelvis"]][:3], yaw)  # angular velocity (world rot in heading)
        pitch_rate, roll_rate = w[1], -w[0]
        com = d.subtree_com[0].copy()
        vel = heading_frame(d.subtree_linvel[0], 0.0)
        vel = heading_frame(vel, yaw)
        st, sw = self.stance, ("l" if self.stance == "r" else "r")
        ank = d.xpos[s.body[f"talus_{st}"]]
        dd = heading_frame(com - ank, yaw)
        # state machine
        self.t += dt
        if self.state == 0 and self.t >= p["T"]:
            self.state = 1
        elif self.state == 1 and (f[sw] > 50.0 or self.t > 3 * p["T"]):
            self.stance, self.state, self.t = sw, 0, 0.0
            self.steps += 1
            st, sw = sw, st
            ank = d.xpos[s.body[f"talus_{st}"]]
            dd = heading_frame(com - ank, yaw)
        a = self.state == 0
        # swing hip: world-frame thigh angles
        hip = d.xpos[s.body[f"femur_{sw}"]]
        knee = d.xpos[s.body[f"tibia_{sw}"]]
        th = heading_frame(knee - hip, yaw)
        fwd = math.atan2(th[0], -th[2])
        side = math.atan2(th[1], -th[2])  # knee to the left positive
        sig = 1.0 if sw == "r" else -1.0  # adduction of the right leg moves the knee left
        want_fwd = (p["swh_a"] if a else p["swh_b"]) + p["cd"] * dd[0] + p["cv"] * vel[0]
        # lateral: place the foot outward with the COM drift (lat0: adduction, world)
        want_side_left = sig * p["lat0"] + p["cd_l"] * dd[1] + p["cv_l"] * vel[1]
        J = s.J
        target[J[f"hip_{sw}_flexion"]] = q[J[f"hip_{sw}_flexion"]] + (want_fwd - fwd)
        target[J[f"hip_{sw}_adduction"]] = q[J[f"hip_{sw}_adduction"]] + sig * (want_side_left - side)
        target[J[f"knee_{sw}_flexion"]] = p["swk_a"] if a else p["swk_b"]
        target[J[f"ankle_{sw}_dorsiflexion"]] = p["swa_a"] if a else p["swa_b"]
        target[J[f"knee_{st}_flexion"]] = p["stk"]
        target[J[f"ankle_{st}_dorsiflexion"]] = 0.0
        # swing hip torques (what its PD gives now)
        def pd_tau(n):
            k = J[n]
            return float(np.clip(s.kp[k] * (target[k] - q[k]) - s.kv[k] * qd[k], -TAU, TAU))
        tb_f = pd_tau(f"hip_{sw}_flexion")
        tb_a = pd_tau(f"hip_{sw}_adduction")
        tb_r = pd_tau(f"hip_{sw}_rotation")
        kt, kdt = p["torso_kp"], p["torso_kd"]
        tq_pitch = kt * (p["torso_pitch"] - pitch) - kdt * pitch_rate
        tq_roll = kt * (0.0 - roll) - kdt * roll_rate
        tq_yaw = 300.0 * (0.0 - yaw) - 30.0 * w[2]
        # pelvis pitch-forward torque = tau_flex_A + tau_flex_B
        ta_f = tq_pitch - tb_f
        # lean-left torque = tau_add_r - tau_add_l
        if st == "r":
            ta_a = tq_roll + tb_a
            ta_r = -tq_yaw + tb_r
        else:
            ta_a = -tq_roll + tb_a
            ta_r = tq_yaw + tb_r
        for n, tau in ((f"hip_{st}_flexion", ta_f), (f"hip_{st}_adduction", ta_a), (f"hip_{st}_rotation", ta_r)):
            k = J[n]
            target[k] = q[k] + (tau + s.kv[k] * qd[k]) / s.kp[k]
        return target


def episode(p, seconds=10.0, push=None, trace=False):
    """push: (t0, dur, fx, fy) on the thorax. -> (time survived, distance forward, steps, trace)"""
    s = Sim()
    s.reset()
    g = Gait(s, p)
    dt_c = 0.01
    n_sub = 5
    tr = []
    target = np.zeros(len(s.jn))
    t = 0.0
    thor = s.body["thorax"]
    f = {"r": 0.0, "l": 0.0}
    while t < seconds:
        mujoco.mj_subtreeVel(s.m, s.d)
        target = g.control(dt_c, f)
        target = np.clip(target, s.lo, s.hi)
        for _ in range(n_sub):
            q, qd = s.q()
            tau = np.clip(s.kp * (target - q) - s.kv * qd, -TAU, TAU)
            s.d.ctrl[s.act] = tau
            s.d.xfrc_applied[:] = 0
            if push is not None and push[0] <= t < push[0] + push[1]:
                s.d.xfrc_applied[thor, 0] = push[2]
                s.d.xfrc_applied[thor, 1] = push[3]
            mujoco.mj_step(s.m, s.d)
            t += s.m.opt.timestep
        f = s.foot_force()
        com = s.d.subtree_com[0]
        if trace:
            tr.append((t, com[0], com[1], com[2], g.stance, g.state, f["r"], f["l"]))
        if com[2] < 0.6:
            return t, com[0], g.steps, tr
    return t, s.d.subtree_com[0][0], g.steps, tr


if __name__ == "__main__":
    t, x, n, tr = episode(DEF, 10.0, trace=True)
    print(f"survived {t:.2f} s, com x {x:.2f} m, steps {n}")
    for row in tr[::10]:
        print(" ".join(f"{v:.2f}" if isinstance(v, float) else str(v) for v in row))
