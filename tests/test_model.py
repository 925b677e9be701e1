"""The humanoid of section 3.1 / Tables A.1-A.2, as loaded through the Python bindings."""

import subprocess
import sys

import mujoco
import numpy as np
import pytest

from ontogeny.core import model as hm


@pytest.fixture(scope="module")
def m():
    return hm.load()


@pytest.fixture(scope="module")
def info(m):
    return hm.describe(m)


def test_counts(m, info):
    assert len(info.bodies) == 16
    assert len(info.joints) == 15
    assert len(info.dofs) == 27
    assert m.nu == 27 and m.nactuator == 27
    assert m.nv == 6 + 27
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE and m.body(m.jnt_bodyid[0]).name == "pelvis"


def test_dof_per_joint(info):
    per_joint = {j: sum(d.joint == j for d in info.dofs) for j in info.joints}
    want = {"lumbar": 3, "hip": 3, "knee": 1, "ankle": 1, "mtp": 1, "shoulder": 3, "elbow": 1, "wrist": 2}
    for joint, n in per_joint.items():
        assert n == want[joint.split("_")[0]], joint


def test_total_mass_and_shares(info):
    assert info.total_mass == pytest.approx(hm.TOTAL_MASS_KG, abs=1e-9)
    shares = info.part_share_percent()
    assert set(shares) == set(hm.TABLE_A2_PERCENT)
    for part, want in hm.TABLE_A2_PERCENT.items():
        # Table A.2 sums to 99.9 %; each share is within 0.1 point of the table and rounds to it.
        assert shares[part] == pytest.approx(want, abs=0.1), part
        assert round(shares[part], 1) == want, part
    for name, mass in info.bodies:  # both sides weigh the same
        if name.endswith("_r"):
            assert mass == dict(info.bodies)[name[:-2] + "_l"]


def test_height_and_rest_clearance(m, info):
    assert info.height == pytest.approx(hm.HEIGHT_M, abs=0.005)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("rest").id)
    mujoco.mj_forward(m, d)
    soles = [d.site(f"foot_{s}").xpos[2] for s in "rl"]
    assert soles == pytest.approx([0.02, 0.02], abs=1e-9)  # a couple of cm above the floor
    assert d.ncon == 0


def test_joint_ranges_are_realistic(info):
    for dof in info.dofs:
        assert dof.lo < 0.0 < dof.hi or dof.lo <= 0.0 <= dof.hi, dof.name  # rest pose inside
        assert dof.hi - dof.lo <= 2 * np.pi, dof.name
        assert dof.hi - dof.lo >= 0.3, dof.name


def test_collision_shapes_and_friction(m):
    for g in range(m.ngeom):
        body = m.body(m.geom_bodyid[g]).name
        if body == "world":
            continue
        part = hm.body_part(body)
        if part in ("talus", "toes"):
            assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX, body
            assert m.geom_friction[g][0] == 0.8, body
        else:
            assert int(m.geom_type[g]) in (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_SPHERE)), body
            assert m.geom_friction[g][0] == 0.5, body


def test_motors_are_200nm_torque_per_dof(m, info):
    for dof in info.dofs:
        a = dof.actuator
        assert m.actuator_gear[a][0] == 1.0
        assert tuple(m.actuator_ctrlrange[a]) == (-200.0, 200.0)
        assert m.actuator(a).name == dof.name
    assert [d.dof for d in info.dofs] == list(range(6, 33))  # actuator order is DoF order


def test_passive_springs_option():
    plain, sprung = hm.load(), hm.load(passive_springs=True)
    hinges = sprung.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    assert np.all(plain.jnt_stiffness == 0)
    assert np.all(sprung.jnt_stiffness[hinges] == hm.PASSIVE_SPRING_NM_PER_RAD)
    assert sprung.jnt_stiffness[0] == 0  # not the free root


@pytest.mark.parametrize("springs", [False, True])
def test_ten_seconds_passive_stay_finite(springs):
    m = hm.load(passive_springs=springs)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("rest").id)
    for _ in range(int(round(10.0 / m.opt.timestep))):
        mujoco.mj_step(m, d)
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
    assert d.time == pytest.approx(10.0)
    assert sum(w.number for w in d.warning) == 0


def test_bad_model_paths_are_named(tmp_path):
    with pytest.raises(hm.ModelError, match="not found"):
        hm.load(tmp_path / "missing.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body><geom type='nonsense'/></body></worldbody></mujoco>")
    with pytest.raises(hm.ModelError, match="bad.xml"):
        hm.load(bad)


def test_model_info_command():
    out = subprocess.run(
        [sys.executable, "-m", "ontogeny.cli", "model-info"], capture_output=True, text=True, check=True
    ).stdout
    assert "16 bodies, 15 joints, 27 DoF, 75.16 kg" in out
    assert "thorax" in out and "mtp_l_extension" in out


def test_model_info_bad_model_exits_2(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "ontogeny.cli", "model-info", "--model", str(tmp_path / "nope.xml")],
        capture_output=True, text=True,
    )
    assert r.returncode == 2 and "nope.xml" in r.stderr and "Traceback" not in r.stderr


def test_mujoco_build_flags_point_at_the_wheel():
    from ontogeny.core import mujoco_build

    lib = mujoco_build.library_path()
    assert lib.name == f"libmujoco.so.{mujoco.__version__}" and lib.is_file()
    assert (mujoco_build.include_dir() / "mujoco" / "mujoco.h").is_file()
    assert f"-l:{lib.name}" in mujoco_build.libs() and "-Wl,-rpath," in mujoco_build.libs()
