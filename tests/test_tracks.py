"""Track specs (paper §3.2), their determinism, and the random-track generator."""

import dataclasses
import json
import math

import numpy as np
import pytest

from fishbot.tracks import (
    PAPER_TRACKS,
    TRACKS,
    GateSize,
    TrackSpec,
    build_track,
    get_track_spec,
    random_track_spec,
)


def polyline_length(track):
    pts = np.vstack([track.start_pos[None], track.gate_pos])
    return np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1).sum()


def test_paper_tracks_match_section_3_2():
    assert set(PAPER_TRACKS) == {"straight", "s_curve", "circle", "noisy_s_curve"}
    straight = build_track(TRACKS["straight"])
    assert len(straight.gate_pos) == 8 and straight.n_targets == 8
    assert abs(straight.gate_pos[-1, 0] - 50.0) < 1e-6  # 50 m from the start
    s = build_track(TRACKS["s_curve"])
    assert len(s.gate_pos) == 10
    assert 85.0 < polyline_length(s) <= 90.0 + 1e-6  # chords of a 90 m curve
    assert np.ptp(s.gate_pos[:, 1]) > 8.0  # it really is an S
    noisy = build_track(TRACKS["noisy_s_curve"])
    assert len(noisy.gate_pos) == 15 and 130 < polyline_length(noisy) <= 140 + 1e-6
    assert np.ptp(noisy.gate_pos[:, 2]) > 0.5  # random gate heights
    circle = build_track(TRACKS["circle"])
    assert len(circle.gate_pos) == 14 and circle.n_targets == 42  # 3 laps
    np.testing.assert_allclose(np.linalg.norm(circle.gate_pos[:, :2], axis=1), 16.0)
    np.testing.assert_allclose(circle.start_pos[:2], [0, 0])  # starts at the centre
    assert math.isclose(TRACKS["circle"].length, 100.53, abs_tol=0.1)


@pytest.mark.parametrize("name", ["straight", "s_curve", "noisy_s_curve", "short"])
def test_first_gate_three_metres_ahead(name):
    t = build_track(TRACKS[name])
    d = t.gate_pos[0] - t.start_pos
    assert math.isclose(np.linalg.norm(d[:2]), 3.0, abs_tol=1e-6)
    # Straight ahead of the start heading, and the gate faces the fish.
    assert math.isclose(math.atan2(d[1], d[0]), t.start_yaw, abs_tol=1e-6)
    assert math.isclose(t.gate_yaw[0], t.start_yaw, abs_tol=1e-6)


@pytest.mark.parametrize("name", sorted(TRACKS))
def test_same_spec_same_track(name):
    a, b = build_track(TRACKS[name]), build_track(dataclasses.replace(TRACKS[name]))
    np.testing.assert_array_equal(a.gate_pos, b.gate_pos)
    np.testing.assert_array_equal(a.gate_yaw, b.gate_yaw)


def test_random_tracks_seeded():
    a = build_track(random_track_spec(seed=5, n_gates=12, height_noise=0.8, yaw_noise=0.3))
    b = build_track(random_track_spec(seed=5, n_gates=12, height_noise=0.8, yaw_noise=0.3))
    c = build_track(random_track_spec(seed=6, n_gates=12, height_noise=0.8, yaw_noise=0.3))
    np.testing.assert_array_equal(a.gate_pos, b.gate_pos)
    assert not np.allclose(a.gate_pos, c.gate_pos)
    assert len(a.gate_pos) == 12
    spacing = np.linalg.norm(np.diff(a.gate_pos[:, :2], axis=0), axis=1)
    assert spacing.min() > 5.0 and spacing.max() <= 8.0 + 1e-6
    g = build_track(random_track_spec(seed=5, gate=GateSize(width=2.5, height=2.0)))
    assert g.spec.gate.width == 2.5


def test_track_specs_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        TRACKS["straight"].n_gates = 3  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_gates": 0}, "n_gates must be an integer >= 1"),
        ({"n_gates": -3}, "n_gates must be an integer >= 1"),
        ({"gate": GateSize(width=0.0)}, "gate width must be a positive"),
        ({"gate": GateSize(height=-1.0)}, "gate height must be a positive"),
        ({"length": -5.0}, "length must be a positive"),
        ({"kind": "spiral"}, "track kind must be one of"),
        ({"height_noise": 5.0}, "height_noise must be in"),
        ({"n_gates": 40}, "need n_gates <="),
    ],
)
def test_invalid_specs_raise_clear_errors(kwargs, match):
    spec = dataclasses.replace(TRACKS["straight"], **kwargs)
    with pytest.raises(ValueError, match=match):
        build_track(spec)


def test_unknown_track_and_bad_generator_args():
    with pytest.raises(ValueError, match="unknown track 'moon'.*straight"):
        get_track_spec("moon")
    with pytest.raises(ValueError, match="spacing must be a positive"):
        random_track_spec(seed=0, spacing=0.0)
    with pytest.raises(ValueError, match="n_gates must be an integer >= 1"):
        random_track_spec(seed=0, n_gates=0)
    assert isinstance(TRACKS["short"], TrackSpec)


def test_a_new_track_needs_only_its_registry_entry(monkeypatch, tmp_path):
    """Adding a track touches one file (``fishbot/tracks.py``): a throwaway entry, put into the registry
    here rather than in the file, is at once an env task, a recorder track and a LeRobot env task."""
    import gymnasium as gym
    from lerobot.envs.factory import make_env

    import fishbot.envs  # noqa: F401  (registers the gym id)
    from fishbot.cli.record import parse_args
    from fishbot.envs.configs import FishbotEnv
    from fishbot.expert.gate_expert import GateExpert
    from fishbot.recording.plan import make_plan

    spec = TrackSpec("throwaway_zigzag", "s_curve", n_gates=4, length=24.0, amplitude=2.0, seed=5)
    monkeypatch.setitem(TRACKS, spec.name, spec)

    env = gym.make_vec(
        "fishbot/FishGates-v0", num_envs=2, vectorization_mode="vector_entry_point", task=spec.name
    )
    _, info = env.reset(seed=0)
    expert = GateExpert.for_env(env)
    done = np.zeros(2, dtype=bool)
    while not done.all():
        _, _, terminated, truncated, info = env.step(expert.act(info["fish_pose"], info["target_gate"]))
        done |= terminated | truncated
    env.close()
    assert list(info["gates_passed"]) == [4, 4]

    config = parse_args([f"--tracks=[{spec.name}]", "--n_fish=2", f"--root={tmp_path / 'ds'}"])
    config.validate()
    assert [s.track for s in make_plan(config)] == [spec]

    envs = make_env(FishbotEnv(task=spec.name, n_fish=2), n_envs=1)  # what lerobot-eval builds
    (vec,) = (v for suite in envs.values() for v in suite.values())
    vec.reset(seed=0)
    assert vec.school.track.spec == spec
    vec.close()


def test_random_task_strings_resolve_and_round_trip():
    spec = get_track_spec("random:12,curvature=0.09,n_gates=6,gate_width=1.3")
    assert spec == get_track_spec(spec.name)
    same = random_track_spec(12, n_gates=6, curvature=0.09, gate=GateSize(width=1.3), name=spec.name)
    assert spec == same
    assert get_track_spec("random:3").n_gates == random_track_spec(3).n_gates


@pytest.mark.parametrize(
    ("task", "match"),
    [
        ("random:x", "the seed must be an integer"),
        ("random:1,foo=2", "is not key=value with a key in"),
        ("random:1,n_gates=x", "n_gates must be a number"),
        ("random:1,spacing=-1", "spacing must be a positive number"),
        ("nope", "a random track 'random:<seed>"),
    ],
)
def test_bad_task_strings_say_what_is_accepted(task, match):
    with pytest.raises(ValueError, match=match):
        get_track_spec(task)


def test_a_track_file(tmp_path):
    path = tmp_path / "my_track.json"
    path.write_text(json.dumps({"kind": "straight", "n_gates": 4, "length": 30.0, "gate": {"width": 1.8}}))
    spec = get_track_spec(str(path))
    assert (spec.name, spec.n_gates, spec.gate.width) == ("my_track", 4, 1.8)
    path.write_text(json.dumps({"kind": "straight", "n_gates": 4, "lenght": 30.0}))
    with pytest.raises(ValueError, match=r"unknown fields \['lenght'\]"):
        get_track_spec(str(path))
    with pytest.raises(ValueError, match="does not exist"):
        get_track_spec(str(tmp_path / "missing.json"))
