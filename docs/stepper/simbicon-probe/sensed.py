"""The SIMBICON probe with only what the product senses (heading-frame COM, velocity, soles,
pelvis tilt and spin, sole heights): joint angles estimated from the body's geometry."""
import math
import numpy as np
import mujoco
import simbicon as sb

L, HH = 0.9, 0.09


class SensedGait(sb.Gait):
    def __init__(self, sim, p, tau_b=False, yaw=False):
        super().__init__(sim, p)
        self.tau_b, self.yaw = tau_b, yaw
        self.site = {k: sim.m.site(f"foot_{k}").id for k in "rl"}

    def sense(self):
        s, d = self.s, self.s.d
        R = d.xmat[s.body["pelvis"]].reshape(3, 3)
        fx, fy = R[0, 0], R[1, 0]
        n = math.hypot(fx, fy)
        fwd = np.array([fx / n, fy / n]); left = np.array([-fwd[1], fwd[0]])
        sr, sl = d.site_xpos[self.site["r"]], d.site_xpos[self.site["l"]]
        com = d.subtree_com[0]; vel = d.subtree_linvel[0]
        mid = 0.5 * (sr[:2] + sl[:2])
        h = lambda v: np.array([v[0] * fwd[0] + v[1] * fwd[1], v[0] * left[0] + v[1] * left[1]])
        c = h(com[:2] - mid); v = h(vel[:2]); f = h(sr[:2] - sl[:2])
        tilt = h(R[:, 2]); w = h(d.cvel[s.body["pelvis"]][:3])
        return c, v, f, sr[2], sl[2], tilt, w

    def control(self, dt, force, push_vel_cmd=0.0):
        s, p = self.s, self.p
        c, v, f, hr, hl, tilt, w = self.sense()
        pitch, roll = tilt[0], tilt[1]
        pitch_rate, roll_rate = w[1], -w[0]
        self.t += dt
        st, sw = self.stance, ("l" if self.stance == "r" else "r")
        hsw = hr if sw == "r" else hl
        if self.state == 0 and self.t >= p["T"]:
            self.state = 1
        elif self.state == 1 and (hsw < 0.03 or self.t > 3 * p["T"]):
            self.stance, self.state, self.t = sw, 0, 0.0
            self.steps += 1
            st, sw = sw, st
        a = self.state == 0
        sig_st = 1.0 if st == "r" else -1.0
        sig = -sig_st
        s_st = 0.5 * f * sig_st  # the stance sole from the midpoint
        dd = c - s_st
        J = s.J
        q, qd = s.q()
        target = np.zeros(len(q))
        want_fwd = (p["swh_a"] if a else p["swh_b"]) + p["cd"] * dd[0] + p["cv"] * v[0]
        want_left = sig * p["lat0"] + p["cd_l"] * dd[1] + p["cv_l"] * v[1]
        target[J[f"hip_{sw}_flexion"]] = want_fwd + pitch
        target[J[f"hip_{sw}_adduction"]] = sig * (want_left + roll)
        target[J[f"knee_{sw}_flexion"]] = p["swk_a"] if a else p["swk_b"]
        target[J[f"ankle_{sw}_dorsiflexion"]] = p["swa_a"] if a else p["swa_b"]
        target[J[f"knee_{st}_flexion"]] = p["stk"]
        kt, kdt = p["torso_kp"], p["torso_kd"]
        tq_pitch = kt * (p["torso_pitch"] - pitch) - kdt * pitch_rate
        tq_roll = kt * (0.0 - roll) - kdt * roll_rate
        tb_f = tb_a = 0.0
        if self.tau_b:  # needs the swing hip's angle: full state (not sensed)
            for n in ("flexion", "adduction"):
                k = J[f"hip_{sw}_{n}"]
                t = float(np.clip(s.kp[k] * (target[k] - q[k]) - s.kv[k] * qd[k], -200, 200))
                if n == "flexion": tb_f = t
                else: tb_a = t
        ta_f = tq_pitch - tb_f
        ta_a = (tq_roll if st == "r" else -tq_roll) + tb_a
        # the stance hip's angles from the geometry: thigh from hip (COM, HH outward) to the sole
        th_f = -dd[0] / L + pitch
        thd_f = -v[0] / L + pitch_rate
        th_a = sig_st * ((-dd[1] + sig_st * HH) / L + roll)
        thd_a = sig_st * (-v[1] / L + roll_rate)
        k = J[f"hip_{st}_flexion"]
        target[k] = th_f + (ta_f + s.kv[k] * thd_f) / s.kp[k]
        k = J[f"hip_{st}_adduction"]
        target[k] = th_a + (ta_a + s.kv[k] * thd_a) / s.kp[k]
        return target


def episode(p, seconds=10.0, push=None, trace=False, **kw):
    orig = sb.Gait
    sb.Gait = lambda sim, p_: SensedGait(sim, p_, **kw)
    try:
        return sb.episode(p, seconds, push, trace)
    finally:
        sb.Gait = orig


if __name__ == "__main__":
    import sys
    from multiprocessing import Pool
    from pushes import draws
    for kw in ({}, {"tau_b": True}):
        t, x, n, tr = episode(sb.DEF, 10.0, trace=True, **kw)
        print(kw, f"unpushed: survived {t:.2f} s, com x {x:.2f}, y {tr[-1][2]:.2f}, steps {n}")
