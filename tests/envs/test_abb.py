"""bsc/ABBTrophyInspection-v0: kinematics, detection, Algorithm 6, the operators."""

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from bsc_gym.envs.abb_inspection import OBJECTS, make_inspection_env, segment
from bsc_gym.envs.abb_inspection.world_mujoco import CAMERA_M, IMAGE_WH
from bsc_gym.human_models.camera_operator import camera_novices, make_camera_operator
from bsc_gym.shared_control.manipulation import (
    VisionSharedController,
    centring_action,
    dynamic_angle,
    irb4600_chain,
)
from bsc_gym.wrappers import GameControllerInterface, VisionSharedControl

ENV_ID = "bsc/ABBTrophyInspection-v0"
ALL = ("ball", "trophy", "cube", "can")


def test_poe_forward_kinematics_matches_the_camera_frame():
    base = make_inspection_env()
    m, d = base.model, base.data
    chain = irb4600_chain(CAMERA_M)
    cam = m.camera("center").id
    rng = np.random.default_rng(0)
    for _ in range(30):
        q = np.array([rng.uniform(lo, hi) for lo, hi in zip(base.world.dofs.low,
                                                           base.world.dofs.high, strict=True)])
        d.qpos[:6] = q
        mujoco.mj_forward(m, d)
        T = chain.fk(q)
        np.testing.assert_allclose(T[:3, 3], d.cam_xpos[cam], atol=1e-6)
        np.testing.assert_allclose(T[:3, :3], d.cam_xmat[cam].reshape(3, 3), atol=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_projection_and_colour_segmentation_agree_on_rendered_frames(seed):
    env = gym.make(ENV_ID)
    _, info = env.reset(seed=seed, options={"objects": ("ball", "cube", "can")})
    world = env.unwrapped.world
    img = world.camera_image()
    assert img.shape == (IMAGE_WH[1], IMAGE_WH[0], 3)
    seen = segment(img, [o for o in OBJECTS if o.name in world.present])
    det = info["detections"]
    assert set(det) == set(seen) and len(det) >= 2
    for name in det:
        assert abs(det[name][0] - seen[name][0]) < 0.03
        assert abs(det[name][1] - seen[name][1]) < 0.03
    env.close()


@pytest.mark.parametrize("camera", ["center", "side_view", "side"])
def test_the_cameras_see_no_bookkeeping_sites(camera):
    """The flange, camera and grasp sites (group 4) are not drawn into an image: it is
    the same with every site made transparent (the grasp site used to show as a grey
    ball in the middle of the centre camera's image)."""
    env = gym.make(ENV_ID, render_mode="rgb_array", camera=camera)
    env.reset(seed=0)
    model = env.unwrapped.model
    seen = env.render()
    saved = model.site_rgba.copy()
    try:
        model.site_rgba[:, 3] = 0.0
        assert np.array_equal(env.render(), seen)
    finally:
        model.site_rgba[:] = saved
    env.close()


def test_a_hidden_object_is_not_detected():
    env = gym.make(ENV_ID)
    env.reset(seed=0, options={"objects": ("ball", "can")})
    w = env.unwrapped.world
    d, m = w.data, w.model
    cam = d.cam_xpos[m.camera("center").id]
    ball = d.site("ball").xpos.copy()
    a = w._obj_q["can"]  # the can between the camera and the ball, on the line of sight
    d.qpos[a:a + 3] = cam + 0.6 * (ball - cam)
    mujoco.mj_forward(m, d)
    seen = w.detect()
    assert "can" in seen and "ball" not in seen
    from bsc_gym.envs.abb_inspection import project

    unhidden = project(m, d, m.camera("center").id, [o for o in OBJECTS if o.name == "ball"],
                       occlusion=False)
    assert "ball" in unhidden
    env.close()


# ------------------------------------------------------------------ Algorithm 6


def test_centring_action_and_dynamic_angle_hand_worked():
    np.testing.assert_allclose(centring_action(0.2, -0.1, 2.0), [-0.2, -0.4, 0, 0, 0, 0])
    assert dynamic_angle([1.0, 0.0], [0.0, 1.0]) == pytest.approx(math.pi / 2)
    assert dynamic_angle([1.0, 1.0], [2.0, 2.0]) == pytest.approx(0.0, abs=1e-7)
    assert dynamic_angle([0.0, 0.0], [1.0, 0.0]) == math.pi  # no input: no evidence


def test_algorithm_6_cases():
    ctrl = VisionSharedController(theta_star=math.radians(10), kp=1.0)
    u_h = np.array([0.3, 0.0, 0.1, 0.02, 0.0, -0.01])
    # 1. nothing detected: manual
    u_b, diag = ctrl.step(u_h, {})
    np.testing.assert_array_equal(u_b, u_h)
    assert not diag["assisting"] and diag["target"] is None
    # the ball at (0, 0.3) wants omega = (0.3, 0): aligned with u_h1 -> assisted (7.28)
    dets = {"ball": (0.0, 0.3, 0.1), "cube": (-0.5, -0.2, 0.1)}
    u_b, diag = ctrl.step(u_h, dets)
    assert diag["assisting"] and diag["target"] == "ball" and diag["theta"] < 1e-9
    np.testing.assert_allclose(u_b, [0.3, 0.0, 0.1, 0.02, 0.0, -0.01])  # [0, 0, u_h2] + u_a
    # 2. the operator turns 45 deg off every object: theta > theta* -> manual
    u_off = np.array([0.2, 0.2, 0, 0, 0, 0])
    u_b, diag = ctrl.step(u_off, {"ball": (0.0, 0.3, 0.1)})
    assert not diag["assisting"] and diag["theta"] == pytest.approx(math.pi / 4)
    np.testing.assert_array_equal(u_b, u_off)
    # 3. zero X/Y rotation input keeps the last target and angle (here: the ball, 45 deg)
    u_b, diag = ctrl.step(np.array([0, 0, 0, 0.05, 0, 0]), dets)
    assert diag["target"] == "ball" and diag["theta"] == pytest.approx(math.pi / 4)
    ctrl.step(u_h, dets)  # predicted again: assisting
    u_b, diag = ctrl.step(np.array([0, 0, 0, 0.05, 0, 0]), dets)
    assert diag["assisting"] and diag["target"] == "ball"
    np.testing.assert_allclose(u_b, [0.3, 0.0, 0.0, 0.05, 0.0, 0.0])
    # 4. the kept target leaves the view: manual
    u_b, diag = ctrl.step(np.array([0, 0, 0, 0.05, 0, 0]), {"cube": (-0.5, -0.2, 0.1)})
    assert not diag["assisting"]
    np.testing.assert_array_equal(u_b, [0, 0, 0, 0.05, 0, 0])
    ctrl.reset()
    assert ctrl.target is None and ctrl.theta is None
    with pytest.raises(ValueError, match="theta_star"):
        VisionSharedController(theta_star=-1.0)


def test_centring_converges_for_a_static_operator_input():
    env = VisionSharedControl(gym.make(ENV_ID))
    _, info = env.reset(seed=3, options={"objects": ("ball", "cube", "can")})
    x, y, _ = info["detections"]["ball"]
    push = np.array([y, -x]) / math.hypot(x, y)  # toward centring the ball, then let go
    for k in range(200):
        a = np.zeros(9, np.float32)
        a[4:8] = -1.0
        if k < 5:
            a[2:4] = 0.5 * push
        _, _, _, _, info = env.step(a)
    assert info["target"] == "ball" and info["assisting"]
    bx, by, _ = info["detections"]["ball"]
    assert math.hypot(bx, by) < 0.02
    env.close()


def test_without_shared_control_the_same_input_does_not_centre():
    env = GameControllerInterface(gym.make(ENV_ID))
    _, info = env.reset(seed=3, options={"objects": ("ball", "cube", "can")})
    x0, y0, _ = info["detections"]["ball"]
    for _ in range(200):
        _, _, _, _, info = env.step(np.concatenate([np.zeros(4), -np.ones(4), [0]])
                                    .astype(np.float32))
    x1, y1, _ = info["detections"]["ball"]
    assert math.hypot(x1 - x0, y1 - y0) < 0.02  # it stays off-centre


# ------------------------------------------------------------------ env and operators


def test_options_image_mode_and_metrics_before_events():
    env = gym.make(ENV_ID, obs_mode="image")
    obs, info = env.reset(seed=0, options={"objects": ("ball", "trophy"), "target": "trophy"})
    assert obs["image"].shape == (120, 160, 3) and obs["image"].dtype == np.uint8
    assert env.observation_space.contains(obs)
    m = info["metrics"]
    assert m["centring_error_rms"] is None and m["correct_target"] is None
    assert env.unwrapped.plan().target == "trophy"
    with pytest.raises(ValueError, match="target"):
        env.reset(seed=0, options={"objects": ("ball",), "target": "cube"})
    with pytest.raises(ValueError, match="objects"):
        env.reset(seed=0, options={"objects": ("ball", "vase")})
    with pytest.raises(ValueError, match="obs_mode"):
        make_inspection_env(obs_mode="pixels")
    env.close()


@pytest.mark.parametrize("wrapper", [GameControllerInterface, VisionSharedControl])
def test_skilled_operator_inspects_and_grasps_the_ball(wrapper):
    from bsc_gym.shared_control.manipulation import GamepadScales

    env = wrapper(gym.make(ENV_ID), scales=GamepadScales(translation_m_s=0.1))
    op = make_camera_operator("skilled", dt=env.unwrapped.dt)
    obs, info = env.reset(seed=4, options={"objects": ("ball", "cube", "can")})
    op.reset(seed=4, plan=env.unwrapped.plan())
    events = []
    for _ in range(3000):
        obs, _, term, trunc, info = env.step(op.act(obs, info))
        events += info["events"]
        if term or trunc:
            break
    m = info["metrics"]
    assert term and events.index("centred") < events.index("inspected") < \
        events.index("grasped")
    assert m["grasp_success"] == 1 and m["correct_target"] == 1
    assert m["centring_error_rms"] < 0.15 and m["path_error_m"] < 0.03
    env.close()


def test_novice_populations_are_reproducible():
    a, b = camera_novices(3, 9, dt=0.02), camera_novices(3, 9, dt=0.02)
    assert [x.traits() for x in a] == [y.traits() for y in b]
    assert len({x.traits()["reaction_delay_s"] for x in a}) == 3
    with pytest.raises(ValueError, match="name"):
        make_camera_operator("expert", dt=0.02)
