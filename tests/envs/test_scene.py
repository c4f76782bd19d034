import mujoco
import numpy as np
import pytest

from cpgdraw import assets
from cpgdraw.envs import kinematics as K
from cpgdraw.envs.scene import MARKER_NAMES, load_model, make_sheet


@pytest.fixture(scope="module")
def model():
    return load_model()


@pytest.mark.parametrize("xml", ["scene.xml", "nao_left_arm.xml"])
def test_every_scene_steps_with_random_controls_without_warnings(xml):
    m = mujoco.MjModel.from_xml_path(str(assets.path(xml)))
    d = mujoco.MjData(m)
    if m.nkey:
        mujoco.mj_resetDataKeyframe(m, d, 0)
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange.T
    for step in range(int(2.0 / m.opt.timestep)):
        if step % 50 == 0:
            d.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning), [w.number for w in d.warning]


def test_named_elements_exist(model):
    for j in K.JOINT_LIMITS:
        assert model.joint(j).range.tolist() == pytest.approx(list(K.JOINT_LIMITS[j]))
    for name in ("pen_tip", "sheet_origin", "l_gripper"):
        model.site(name)
    for cam in ("overview", "nao_bottom", "top"):
        model.camera(cam)
    model.body("torso")
    assert model.key("home").id == 0
    assert model.actuator("LShoulderRoll").forcerange.tolist() == pytest.approx([-1.7835, 1.7835])
    assert model.actuator("LElbowRoll").forcerange.tolist() == pytest.approx([-1.532, 1.532])
    assert model.geom_friction[model.geom("pen_tip").id, 0] > 0


def _pose(model, q):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, 0)
    for name, value in q.items():
        d.qpos[model.jnt_qposadr[model.joint(name).id]] = value
    mujoco.mj_kinematics(model, d)
    return d


def test_pen_tip_matches_nao_forward_kinematics_over_the_roll_limits(model):
    rng = np.random.default_rng(1)
    for q in rng.uniform(K.ROLL_LOW, K.ROLL_HIGH, size=(200, 2)):
        d = _pose(model, {"LShoulderRoll": q[0], "LElbowRoll": q[1]})
        fk = K.gripper_position({**K.DRAWING_POSTURE, "LShoulderRoll": q[0], "LElbowRoll": q[1]})
        assert np.abs(d.site("pen_tip").xpos[:2] - fk[:2]).max() < 1e-3
        np.testing.assert_allclose(K.planar_fk(q), fk[:2], atol=1e-9)


def test_gripper_site_matches_five_joint_urdf_chain(model):
    rng = np.random.default_rng(2)
    for _ in range(100):
        q = {j: rng.uniform(*K.JOINT_LIMITS[j]) for j in K.JOINT_LIMITS}
        d = _pose(model, q)
        np.testing.assert_allclose(d.site("l_gripper").xpos, K.gripper_position(q), atol=1e-9)


def test_planar_ik_inverts_fk_and_rejects_out_of_reach():
    rng = np.random.default_rng(3)
    q = rng.uniform(K.ROLL_LOW, K.ROLL_HIGH, size=(500, 2))
    np.testing.assert_allclose(K.planar_ik(K.planar_fk(q)), q, atol=1e-9)
    assert np.isnan(K.planar_ik(np.array([0.5, 0.0]))).all()  # beyond arm's length
    assert np.isnan(K.planar_ik(np.array([0.0, 0.098]))).all()  # at the shoulder


def test_sheet_frame_site_and_markers(model):
    sheet = make_sheet()
    d = _pose(model, {})
    origin = d.site("sheet_origin")
    np.testing.assert_allclose(origin.xpos[:2], sheet.to_torso(np.zeros(2)), atol=1e-12)
    R = origin.xmat.reshape(3, 3)
    np.testing.assert_allclose(R[:, 0], [0, -1, 0], atol=1e-12)  # sheet x = torso -y
    np.testing.assert_allclose(R[:, 1], [1, 0, 0], atol=1e-12)  # sheet y = torso +x
    corners = [(0, 0), (60, 0), (60, 60), (0, 60)]
    for name, c in zip(MARKER_NAMES, corners):
        np.testing.assert_allclose(sheet.to_sheet(d.geom(name).xpos[:2]), c, atol=1e-9)
    p = np.array([12.5, 47.0])
    np.testing.assert_allclose(sheet.to_sheet(sheet.to_torso(p)), p)


def test_sheet_that_leaves_the_reachable_region_is_refused():
    with pytest.raises(ValueError, match="reachable"):
        make_sheet((120, 120))
    with pytest.raises(ValueError):
        make_sheet((0, 60))
    small = make_sheet((40, 30))
    m = load_model(small)
    d = _pose(m, {})
    np.testing.assert_allclose(small.to_sheet(d.geom("marker_tr").xpos[:2]), (40, 30), atol=1e-9)


def test_the_robot_shell_is_visual_only():
    import mujoco

    from cpgdraw.envs.scene import load_model

    model = load_model()
    for g in range(model.ngeom):
        if model.geom_group[g] in (1, 2) and model.geom_bodyid[g] != 0:  # the NAO's shell and the pen's looks
            assert model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0, mujoco.mj_id2name(model, 5, g)
    masses = {model.body(b).name: model.body_mass[b] for b in range(model.nbody)}
    for body, mass in (("LBicep", 0.158), ("LElbow", 0.065), ("LForeArm", 0.078), ("l_wrist", 0.185)):
        assert masses[body] == pytest.approx(mass)  # the URDF masses: no geom adds any
