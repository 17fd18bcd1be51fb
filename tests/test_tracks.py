"""Track specs (paper §3.2), their determinism, and the random-track generator."""

import dataclasses
import hashlib
import json
import math

import numpy as np
import pytest

from fishbot.tracks import (
    CIRCLE_APPROACH,
    CIRCLE_GATES_RANGE,
    CIRCLE_RADIUS_RANGE,
    PAPER_TRACKS,
    TRACKS,
    GateSize,
    TrackSpec,
    build_track,
    circle_track_spec,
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
        ("random:1,n_gates=x", "n_gates must be an integer, got 'x'"),
        ("random:1,curvature=x", "curvature must be a number, got 'x'"),
        ("random:1,spacing=-1", "spacing must be a positive number"),
        ("random:1,direction=up", r"random track 'random:1,direction=up': direction must be one of ccw, cw"),
        ("nope", "a random track 'random:<seed>"),
        ("nope", "a circle 'circle:<seed>.*keys: radius, n_gates, laps, direction"),
        ("circle:x", "circle track 'circle:x': the seed must be an integer >= 0"),
        ("circle:-3", "the seed must be an integer >= 0"),
        ("circle:1,direction=left", "direction must be one of ccw, cw, got 'left'"),
        ("circle:1,spokes=3", "'spokes=3' is not key=value with a key in radius, n_gates, laps, direction"),
        ("circle:1,radius", "'radius' is not key=value with a key in"),
        ("circle:1,radius=big", "radius must be a number, got 'big'"),
        ("circle:1,n_gates=2.5", "n_gates must be an integer, got '2.5'"),
        ("circle:1,radius=0", r"radius must be a positive number of metres \(> 0\), got 0.0"),
        ("circle:1,radius=-4", "radius must be a positive number"),
        ("circle:1,radius=inf", "radius must be a positive number"),
        ("circle:1,laps=0", "laps must be >= 1"),
        ("circle:1,radius=12,radius=13", "radius is given twice"),
        ("circle:1,radius=10,n_gates=30", "gates would be 2.09 m apart; need n_gates <= 19 for radius 10"),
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


def assert_mirrored(cw, ccw):
    """``cw`` is ``ccw`` mirrored about the start's x-z plane: y, every yaw and the start yaw negated."""
    np.testing.assert_array_equal(cw.gate_pos[:, [0, 2]], ccw.gate_pos[:, [0, 2]])
    np.testing.assert_array_equal(cw.gate_pos[:, 1], -ccw.gate_pos[:, 1])
    np.testing.assert_array_equal(cw.gate_yaw, -ccw.gate_yaw)
    np.testing.assert_array_equal(cw.start_pos, ccw.start_pos * [1, -1, 1])
    assert cw.start_yaw == -ccw.start_yaw
    np.testing.assert_array_equal(cw.sequence, ccw.sequence)


@pytest.mark.parametrize(("cw_name", "ccw_name"), [("circle_cw", "circle"), ("s_curve_cw", "s_curve")])
def test_registered_clockwise_tracks_mirror_the_paper_ones(cw_name, ccw_name):
    cw, ccw = build_track(TRACKS[cw_name]), build_track(TRACKS[ccw_name])
    assert (TRACKS[cw_name].direction, TRACKS[ccw_name].direction) == ("cw", "ccw")
    assert_mirrored(cw, ccw)
    assert "paper" not in TRACKS[cw_name].tags and cw_name not in PAPER_TRACKS
    # Only the direction (and name, tags) differ from the paper's track.
    same = dataclasses.replace(TRACKS[cw_name], name=ccw_name, direction="ccw", tags=TRACKS[ccw_name].tags)
    assert same == TRACKS[ccw_name]


def test_clockwise_turns_the_other_way():
    # The clockwise circle's gates go round with decreasing polar angle; the S's first bend goes right.
    circle = build_track(TRACKS["circle_cw"])
    angle = np.unwrap(np.arctan2(circle.gate_pos[:, 1], circle.gate_pos[:, 0]))
    assert (np.diff(angle) < 0).all()
    assert circle.start_yaw == pytest.approx(math.atan2(CIRCLE_APPROACH, 16.0))  # 5 m before gate 0, left
    s = build_track(TRACKS["s_curve_cw"])
    assert s.gate_pos[1, 1] < -1.0 and s.start_yaw < 0
    # A gate's yaw is still its passage heading: the next gate lies ahead of it.
    d = np.diff(circle.gate_pos[:, :2], axis=0)
    ahead = np.cos(circle.gate_yaw[:-1]) * d[:, 0] + np.sin(circle.gate_yaw[:-1]) * d[:, 1]
    assert (ahead > 0).all()


def test_a_clockwise_random_track_mirrors_the_same_seed():
    kwargs = {"n_gates": 12, "curvature": 0.09, "height_noise": 0.8, "yaw_noise": 0.3}
    ccw = build_track(random_track_spec(21, **kwargs))
    cw = build_track(random_track_spec(21, direction="cw", **kwargs))
    assert_mirrored(cw, ccw)
    assert np.ptp(ccw.gate_pos[:, 2]) > 0.3 and np.abs(ccw.gate_pos[:, 1]).max() > 1.0  # not a trivial mirror
    # The task string reaches the same spec.
    assert get_track_spec("random:21,direction=cw,n_gates=12").direction == "cw"
    assert_mirrored(
        build_track(get_track_spec("random:21,direction=cw,n_gates=12")),
        build_track(get_track_spec("random:21,n_gates=12")),
    )


def track_digest(track):
    """A hash of every byte of a track's gates and start."""
    h = hashlib.sha256()
    for a in (track.gate_pos, track.gate_yaw, track.sequence, track.start_pos, np.float64(track.start_yaw)):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


# Digests of the tracks as built before tracks had a direction (the code of that time, this function):
# "ccw", the default, leaves them byte for byte as they were.
_BEFORE_DIRECTION = {
    "straight": "de9956cc502e3219",
    "s_curve": "4d701a376a41eef2",
    "circle": "ef9fd1791c51ba47",
    "noisy_s_curve": "0d80398a2a3f7b4b",
    "short": "8cb719436198c37e",
    "random:3": "597cbd06b87ab62e",
    "random:12,n_gates=12,spacing=7.0,curvature=0.09,height_noise=0.8,yaw_noise=0.3": "da89585a18a453a0",
}


@pytest.mark.parametrize("task", sorted(_BEFORE_DIRECTION))
def test_ccw_is_the_old_default(task):
    spec = get_track_spec(task)
    assert spec.direction == "ccw"
    assert track_digest(build_track(spec)) == _BEFORE_DIRECTION[task]
    explicit = dataclasses.replace(spec, direction="ccw")
    assert track_digest(build_track(explicit)) == _BEFORE_DIRECTION[task]
    mirrored = dataclasses.replace(spec, direction="cw")
    assert track_digest(build_track(mirrored)) != _BEFORE_DIRECTION[task]


def test_direction_is_validated():
    with pytest.raises(ValueError, match="direction must be one of ccw, cw, got 'clockwise'"):
        build_track(dataclasses.replace(TRACKS["circle"], direction="clockwise"))
    with pytest.raises(ValueError, match="direction must be one of ccw, cw"):
        random_track_spec(1, direction="CW")


def test_seeded_circles_are_deterministic_and_in_range():
    specs = [get_track_spec(f"circle:{seed}") for seed in range(40)]
    assert specs[5] == get_track_spec("circle:5") == circle_track_spec(5, name="circle:5")
    assert specs[5] == get_track_spec(specs[5].name)  # the name resolves back to the same track
    radii = [s.radius for s in specs]
    gates = {s.n_gates for s in specs}
    assert all(CIRCLE_RADIUS_RANGE[0] <= r <= CIRCLE_RADIUS_RANGE[1] for r in radii)
    assert gates <= set(range(CIRCLE_GATES_RANGE[0], CIRCLE_GATES_RANGE[1] + 1)) and len(gates) > 4
    assert np.ptp(radii) > 8.0  # the seed really draws them
    assert all((s.kind, s.laps, s.direction) == ("circle", 1, "ccw") for s in specs)
    rng = np.random.default_rng(7)  # the documented draw
    assert get_track_spec("circle:7").radius == rng.uniform(10.0, 24.0)
    assert get_track_spec("circle:7").n_gates == rng.integers(10, 19)
    track = build_track(specs[3])
    np.testing.assert_allclose(np.linalg.norm(track.gate_pos[:, :2], axis=1), specs[3].radius)
    np.testing.assert_array_equal(track.start_pos[:2], [0.0, 0.0])  # from the centre, as the paper circle
    assert track.start_yaw == math.atan2(-CIRCLE_APPROACH, specs[3].radius)
    assert track.n_targets == specs[3].n_gates
    np.testing.assert_array_equal(build_track(get_track_spec("circle:3")).gate_pos, track.gate_pos)


def test_circle_keys_override_the_draw():
    drawn = get_track_spec("circle:9")
    spec = get_track_spec("circle:9,radius=12.5,laps=2,direction=cw")
    assert (spec.radius, spec.laps, spec.direction, spec.n_gates) == (12.5, 2, "cw", drawn.n_gates)
    assert spec.length == pytest.approx(2 * math.pi * 12.5)
    assert get_track_spec("circle:9,n_gates=11").radius == drawn.radius  # one key leaves the other drawn
    assert get_track_spec("circle:9,n_gates=11").n_gates == 11
    assert_mirrored(
        build_track(get_track_spec("circle:9,direction=cw")), build_track(get_track_spec("circle:9"))
    )
    # The paper circle is this family's circle of radius 16 m, 14 gates and 3 laps.
    paper = build_track(get_track_spec("circle:0,radius=16,n_gates=14,laps=3"))
    np.testing.assert_allclose(paper.gate_pos, build_track(TRACKS["circle"]).gate_pos, atol=1e-12)
    assert paper.start_yaw == build_track(TRACKS["circle"]).start_yaw


def test_an_expert_flies_a_clockwise_circle():
    """The env and the expert take the mirrored geometry: from the centre the fish swings onto a
    clockwise circle (with one right turn) and passes its first gates."""
    from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv
    from fishbot.rollout import ExpertActor, rollout

    env = FishSchoolVectorEnv(n_fish=1, task="circle:3,direction=cw", observe_fpv=False)
    assert env.school.track.spec.direction == "cw" and env.school.track.spec.radius < 12
    episode = rollout(env, ExpertActor.for_env(env), seed=0, max_steps=300, keep=("infos",))
    env.close()
    assert int(episode.final_info["gates_passed"][0]) >= 3
    assert int(episode.final_info["collisions"][0]) == 0
    xy = np.array([info["fish_pose"][0, :2] for info in episode.infos])
    angle = np.unwrap(np.arctan2(xy[50:, 1], xy[50:, 0]))  # round the centre, once off it
    assert angle[-1] - angle[0] < -0.5  # clockwise: the polar angle falls
    assert xy[-1, 1] < -3.0  # past gate 0 at (r, 0) the cw gates lie at y < 0
