"""The scene's appearance knobs (``SceneConfig.light``, ``distractors``, ``camera_noise``, ``camera_blur``).

At their defaults the MJCF text is the one the scene always had; each knob changes the FPV frames and
nothing else: poses, labels, the school input, ``info`` and every other random draw stay bit for bit.
"""

import math

import mujoco
import numpy as np
import pytest

from fishbot import schema
from fishbot.envs.fish_gates_v0 import FishGatesEnv
from fishbot.envs.school import FishSchool
from fishbot.sim import scene as sc
from fishbot.tracks import build_track, get_track_spec

TASK = "random:5,n_gates=3,spacing=6.0"
KNOBS = {
    "light": {"light": 1.2},
    "distractors": {"distractors": 3},
    "camera_noise": {"camera_noise": 10.0},
    "camera_blur": {"camera_blur": 1.5},
}
COMMAND = np.array([[0.9, 0.05, 0.02, 0.15], [0.8, -0.05, 0.0, 0.1]])
"""A constant command for two fish (no expert): the same in both schools compared."""


def school(mode: str = "kinematic", n_fish: int = 2, **look) -> FishSchool:
    return FishSchool(
        task=TASK, n_fish=n_fish, motion_mode=mode, fpv_width=64, fpv_height=64, scene=sc.SceneConfig(**look)
    )


def frames(s: FishSchool) -> np.ndarray:
    return np.stack([s.fpv(i) for i in range(s.n_fish)])


def everything_but_pixels(s: FishSchool) -> dict:
    label, label_next = s.gate_pose(), s.gate_pose_next()
    return {
        "poses": s.poses(),
        "state": s.fish_state(),
        "env_state": s.environment_state(),
        "gate_pose": label,
        "gate_pose_next": label_next,
        "info": s.info(),
        "done": s.done.copy(),
    }


def test_defaults_keep_the_scene_text():
    track = build_track(get_track_spec("noisy_s_curve"))
    default = sc.build_mjcf(track, 3, sc.SceneConfig())
    explicit = sc.SceneConfig(light=None, distractors=0, camera_noise=0.0, camera_blur=0.0)
    assert sc.build_mjcf(track, 3, explicit) == default
    assert "distractor" not in default and 'diffuse="0.55 0.6 0.6"' in default
    # Noise and blur act on the frames, not the model.
    assert sc.build_mjcf(track, 3, sc.SceneConfig(camera_noise=5.0, camera_blur=1.0)) == default
    lit = sc.build_mjcf(track, 3, sc.SceneConfig(light=1.2))
    assert (
        'diffuse="1.2 1.2 1.2"' in lit
        and lit.replace('diffuse="1.2 1.2 1.2"', 'diffuse="0.55 0.6 0.6"') == default
    )


@pytest.mark.parametrize("mode", ["kinematic", "dynamic"])
@pytest.mark.parametrize("knob", sorted(KNOBS))
def test_each_knob_changes_the_frames_and_nothing_else(knob, mode):
    base, shifted = school(mode), school(mode, **KNOBS[knob])
    for s in (base, shifted):
        s.reset(seed=7)
    assert not np.array_equal(frames(base), frames(shifted)), f"{knob} left the frame as it was"
    for t in range(6):
        a, b = everything_but_pixels(base), everything_but_pixels(shifted)
        np.testing.assert_equal(b, a, err_msg=f"{knob}, step {t}")
        for s in (base, shifted):
            frames(s)  # rendering (and its noise draws) between steps moves nothing
        outs = [s.step(COMMAND) for s in (base, shifted)]
        np.testing.assert_equal(outs[1], outs[0], err_msg=f"{knob}, step {t}")
    assert base.steps == shifted.steps == 6
    # No other generator moved: the school's and the neighbour sensor's next draws agree.
    assert shifted.rng.random() == base.rng.random()
    assert shifted.sensor_rng.random() == base.sensor_rng.random()
    for s in (base, shifted):
        s.close()


def test_distractors_are_visual_only_fixed_by_the_track_and_beside_it():
    per_gate = 3
    s = school(distractors=per_gate)
    m = s.physics.model
    track = s.track
    bodies = [m.body(i).name for i in range(m.nbody) if m.body(i).name.startswith("distractor")]
    geoms = [m.geom(i) for i in range(m.ngeom) if m.geom(i).name.startswith("distractor")]
    assert len(bodies) == per_gate * len(track.gate_pos)
    # Kinds in turn: seaweed (one capsule), rock (one ellipsoid), frame (four bars).
    assert len(geoms) == len(track.gate_pos) * (1 + 1 + 4)
    assert {mujoco.mjtGeom(int(g.type[0])).name for g in geoms} == {
        "mjGEOM_CAPSULE",
        "mjGEOM_ELLIPSOID",
        "mjGEOM_BOX",
    }
    for g in geoms:
        assert g.contype[0] == 0 and g.conaffinity[0] == 0, g.name
    gate_mat = m.material("gate_mat").id
    frame_mat = m.material("distractor_frame_mat").id
    bars = [g for g in geoms if int(g.type[0]) == mujoco.mjtGeom.mjGEOM_BOX]
    assert bars and all(int(g.matid[0]) == frame_mat != gate_mat for g in bars)
    # Nowhere near an opening: every distractor stands well clear of every gate centre.
    pos = np.array([m.body_pos[m.body(n).id] for n in bodies])
    gap = np.linalg.norm(pos[:, None, :2] - track.gate_pos[None, :, :2], axis=2)
    assert gap.min() >= 1.9, gap.min()
    # The same track gives the same objects; another track other ones.
    xml = sc.build_mjcf(track, 2, s.scene_config)
    assert sc.build_mjcf(build_track(get_track_spec(TASK)), 2, s.scene_config) == xml
    other = build_track(get_track_spec("random:6,n_gates=3,spacing=6.0"))

    def placed(text: str) -> list[str]:
        return [line for line in text.splitlines() if '<body name="distractor' in line]

    assert len(placed(xml)) == len(bodies) and placed(sc.build_mjcf(other, 2, s.scene_config)) != placed(xml)
    assert "distractor_0_0" in xml and "distractor_2_2" in xml and "distractor_3_0" not in xml
    # The randomised gate colour leaves the distractor frames' own colour alone.
    before = m.mat_rgba[frame_mat].copy()
    s.randomize = True
    s.reset(seed=1)
    assert not np.array_equal(m.mat_rgba[gate_mat, :3], [0.85, 0.08, 0.06])
    np.testing.assert_array_equal(m.mat_rgba[frame_mat], before)
    s.close()


def test_camera_noise_is_seeded_and_of_its_size():
    clean, noisy = school(), school(camera_noise=10.0)
    clean.reset(seed=3)
    noisy.reset(seed=3)
    first = frames(noisy)
    np.testing.assert_array_equal(frames(noisy), first)  # one exposure per step
    mad = np.abs(first.astype(float) - frames(clean)).mean()
    assert 4.0 < mad < 12.0, mad  # E|N(0, 10)| = 8 levels, a little less where pixels clip
    noisy.reset(seed=3)
    np.testing.assert_array_equal(frames(noisy), first)
    noisy.reset()  # no seed: the stream goes on
    assert not np.array_equal(frames(noisy), first)
    noisy.reset(seed=4)
    assert not np.array_equal(frames(noisy), first)
    noisy.step(COMMAND)
    assert frames(noisy).dtype == np.uint8
    for s in (clean, noisy):
        s.close()


def test_the_env_seeds_the_camera_noise_from_its_reset_seed():
    env = FishGatesEnv(task=TASK, fpv_width=64, fpv_height=64, scene=sc.SceneConfig(camera_noise=10.0))
    a = env.reset(seed=11)[0][schema.ENV_KEY_PIXELS][schema.ENV_CAMERA].copy()
    b = env.reset(seed=11)[0][schema.ENV_KEY_PIXELS][schema.ENV_CAMERA]
    np.testing.assert_array_equal(a, b)
    env.close()


def test_camera_blur_smooths_and_is_deterministic():
    sharp, blurred = school(), school(camera_blur=1.5)
    sharp.reset(seed=0)
    blurred.reset(seed=0)
    img = frames(blurred)

    def gradient(x: np.ndarray) -> float:
        return float(np.abs(np.diff(x.astype(float), axis=2)).mean())

    assert gradient(img) < 0.8 * gradient(frames(sharp))
    blurred.reset(seed=5)
    np.testing.assert_array_equal(frames(blurred), img)
    for s in (sharp, blurred):
        s.close()


def test_a_brighter_sun_gives_a_brighter_frame():
    dim, bright = school(light=0.2), school(light=1.2)
    dim.reset(seed=0)
    bright.reset(seed=0)
    assert frames(bright).astype(float).mean() > frames(dim).astype(float).mean() + 5
    for s in (dim, bright):
        s.close()


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("camera_noise", -1.0),
        ("camera_noise", 200.0),
        ("camera_blur", 20.0),
        ("camera_blur", math.inf),
        ("distractors", 9),
        ("distractors", -1),
        ("distractors", 1.5),
        ("light", math.nan),
        ("light", 3.0),
    ],
)
def test_bad_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        sc.SceneConfig(**{field: value}).validate()
    with pytest.raises(ValueError, match=field):
        school(**{field: value})
