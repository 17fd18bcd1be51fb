"""The MJCF scene: names, look, sensors, and the physics accessors against MuJoCo's own kinematics."""

import mujoco
import numpy as np
import pytest

from fishbot.sim import scene as sc
from fishbot.sim.physics import FishPhysics
from fishbot.tracks import TRACKS, build_track

NAMED_TYPES = [
    mujoco.mjtObj.mjOBJ_BODY,
    mujoco.mjtObj.mjOBJ_JOINT,
    mujoco.mjtObj.mjOBJ_GEOM,
    mujoco.mjtObj.mjOBJ_SITE,
    mujoco.mjtObj.mjOBJ_CAMERA,
    mujoco.mjtObj.mjOBJ_LIGHT,
    mujoco.mjtObj.mjOBJ_MATERIAL,
    mujoco.mjtObj.mjOBJ_TEXTURE,
    mujoco.mjtObj.mjOBJ_ACTUATOR,
]


@pytest.fixture(scope="module")
def physics():
    track = build_track(TRACKS["noisy_s_curve"])
    ph = FishPhysics(sc.build_mjcf(track, 3, sc.SceneConfig()), 3, (64, 64), (240, 320))
    ph.reset(sc.fish_start_poses(track, 3))
    yield ph
    ph.close()


@pytest.mark.parametrize("n_fish", [1, 3])
@pytest.mark.parametrize("track_name", sorted(TRACKS))
def test_every_element_named_and_unique(track_name, n_fish):
    track = build_track(TRACKS[track_name])
    model = mujoco.MjModel.from_xml_string(sc.build_mjcf(track, n_fish, sc.SceneConfig()))
    counts = {
        mujoco.mjtObj.mjOBJ_BODY: model.nbody,
        mujoco.mjtObj.mjOBJ_JOINT: model.njnt,
        mujoco.mjtObj.mjOBJ_GEOM: model.ngeom,
        mujoco.mjtObj.mjOBJ_SITE: model.nsite,
        mujoco.mjtObj.mjOBJ_CAMERA: model.ncam,
        mujoco.mjtObj.mjOBJ_LIGHT: model.nlight,
        mujoco.mjtObj.mjOBJ_MATERIAL: model.nmat,
        mujoco.mjtObj.mjOBJ_TEXTURE: model.ntex,
        mujoco.mjtObj.mjOBJ_ACTUATOR: model.nu,
    }
    for obj, count in counts.items():
        names = [mujoco.mj_id2name(model, obj, i) for i in range(count)]
        assert all(names), f"unnamed {obj.name}: {names}"
        assert len(set(names)) == len(names), f"duplicate {obj.name} names"
    assert model.ncam == 2 * n_fish + 1  # FPV + chase per fish, one overview
    assert model.ngeom == 1 + 4 * len(track.gate_pos) + 7 * n_fish  # seabed, 4 bars per gate, fish parts


def test_fast_render_settings_and_fog(physics):
    m = physics.model
    assert m.vis.quality.shadowsize == 0 and m.vis.quality.offsamples == 0
    assert m.stat.extent == 1.0  # fog distances are metres
    assert m.geom_size[m.geom("seabed").id][2] >= 5  # coarse floor grid (render cost)
    img = physics.render_fpv(0)
    assert img.shape == (64, 64, 3) and img.dtype == np.uint8
    assert physics._fpv_renderer.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] == 1
    # The background is water (fog colour), not black, and the first gate shows red in the view.
    top = img[:8].reshape(-1, 3).mean(axis=0)
    assert top.min() > 10 and top[1] > top[0]
    red = (img[..., 0].astype(int) - img[..., 1]) > 60
    assert red.sum() > 20


def test_fpv_resolution_configurable():
    track = build_track(TRACKS["short"])
    cfg = sc.SceneConfig(fpv_width=96, fpv_height=48)
    ph = FishPhysics(sc.build_mjcf(track, 1, cfg), 1, (48, 96), (240, 320))
    ph.reset(sc.fish_start_poses(track, 1))
    assert ph.render_fpv(0).shape == (48, 96, 3)
    assert ph.render_camera("overview").shape == (240, 320, 3)
    ph.close()


def test_bad_scene_config():
    with pytest.raises(ValueError, match="fpv_width"):
        sc.SceneConfig(fpv_width=0).validate()
    with pytest.raises(ValueError, match="fog_start"):
        sc.SceneConfig(fog_start=5, fog_end=2).validate()


def test_body_velocity_accessor_matches_mujoco(physics):
    """Eq. 4 (our J) written into qvel, read back by MuJoCo's own body-frame velocity."""
    rng = np.random.default_rng(3)
    poses = physics.poses()
    poses[:, 3:] = rng.uniform([-0.3, -0.3, -3], [0.3, 0.3, 3], size=(3, 3))
    nu = rng.uniform(-1, 1, size=(3, 6))
    from fishbot.sim.kinematics import pose_derivative

    physics.set_poses(poses, pose_derivative(poses, nu))
    mujoco.mj_forward(physics.model, physics.data)
    np.testing.assert_allclose(physics.poses(), poses, atol=1e-12)
    np.testing.assert_allclose(physics.body_velocities(), nu, atol=1e-10)
    res = np.zeros(6)
    m = physics.model
    for i in range(3):
        # MuJoCo's velocity of the thrust site (axes = body axes) in its local frame: [ω, v + ω × r].
        site = m.site(f"{sc.fish_body(i)}_thrust")
        mujoco.mj_objectVelocity(m, physics.data, mujoco.mjtObj.mjOBJ_SITE, site.id, res, 1)
        np.testing.assert_allclose(res[:3], nu[i, 3:], atol=1e-10)
        np.testing.assert_allclose(res[3:], nu[i, :3] + np.cross(nu[i, 3:], site.pos), atol=1e-10)
    # The body rotation MuJoCo computes is the paper's S.
    from fishbot.sim.kinematics import rotation_S

    np.testing.assert_allclose(physics.rotations(), rotation_S(poses[:, 3:]), atol=1e-12)


def test_fish_is_neutrally_buoyant_and_self_righting():
    track = build_track(TRACKS["short"])
    ph = FishPhysics(sc.build_mjcf(track, 1, sc.SceneConfig()), 1, (64, 64), (240, 320))
    start = sc.fish_start_poses(track, 1)
    start[0, 3:5] = [0.4, -0.3]  # rolled and pitched
    ph.reset(start)
    for _ in range(300):  # 3 s, servos idle
        ph.step(1)
    pose = ph.poses()[0]
    assert abs(pose[2] - start[0, 2]) < 0.02  # neither sinks nor floats up
    assert abs(pose[3]) < 0.02 and abs(pose[4]) < 0.02  # back to level


def test_lane_offsets_and_their_one_spacing():
    """The lanes the expert and the task aim at (values as before the spacing had its own function)."""
    from fishbot.tracks import GateSize

    wide, narrow = GateSize(width=2.0), GateSize(width=1.0)  # spacing min(0.45, 0.28 × width)
    assert sc.lane_spacing(1, wide) == 0.0 and sc.lane_spacing(2, wide) == 0.45
    assert sc.lane_spacing(5, narrow) == 0.28
    expected = {
        (1, wide): [0.0],
        (2, wide): [-0.225, 0.225],
        (3, wide): [-0.45, 0.0, 0.45],
        (5, wide): [-0.45, 0.0, 0.45, -0.45, 0.0],
        (2, narrow): [-0.14, 0.14],
        (4, narrow): [-0.28, 0.0, 0.28, -0.28],
    }
    for (n, gate), lanes in expected.items():
        np.testing.assert_allclose(sc.lane_offsets(n, gate), lanes, rtol=0, atol=1e-15)
        spacing = sc.lane_spacing(n, gate)
        if n > 1:  # neighbouring lanes are one spacing apart
            assert np.diff(np.unique(sc.lane_offsets(n, gate))) == pytest.approx(spacing)
