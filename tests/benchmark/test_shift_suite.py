"""The ``shift`` suite: graded appearance shift, one look parameter per condition, on seeds of its own."""

import dataclasses
import itertools
import re

import numpy as np
import pytest

from fishbot.benchmark.suites import LOOK_FIELDS, Condition, get_suite, suites
from fishbot.cli.record import parse_args
from fishbot.envs.school import FishSchool
from fishbot.recipes import recipe_names
from fishbot.recording.plan import make_plan
from fishbot.sim.scene import SceneConfig

SHIFT = get_suite("shift")
STEP = re.compile(r"^(?P<family>.+)_(?P<step>\d+)$")
FAMILIES = ["water_hue", "fog", "light", "gate_colour", "distractors", "camera_noise", "camera_blur"]


def families() -> dict[str, list[Condition]]:
    """Shift family → its conditions in step order (step 0, ``none``, not included)."""
    out: dict[str, list[Condition]] = {}
    for c in SHIFT.conditions[1:]:
        m = STEP.match(c.name)
        assert m, f"{c.name}: a shift condition is named <family>_<step>"
        out.setdefault(m["family"], []).append(c)
    return out


def changed_fields(c: Condition) -> dict[str, object]:
    """The scene fields a condition sets away from the default look."""
    default, scene = SceneConfig(), c.scene() or SceneConfig()
    return {
        f.name: getattr(scene, f.name)
        for f in dataclasses.fields(SceneConfig)
        if getattr(scene, f.name) != getattr(default, f.name)
    }


def test_each_shift_condition_changes_only_its_own_parameter():
    none = SHIFT.conditions[0]
    assert none.name == "none" and none.look is None and none.water is None
    fams = families()
    assert list(fams) == FAMILIES
    seen = set()
    for family, conds in fams.items():
        assert [int(STEP.match(c.name)["step"]) for c in conds] == [1, 2, 3]
        fields = {tuple(changed_fields(c)) for c in conds}
        assert len(fields) == 1, f"{family}: every step shifts the same one parameter"
        (field,) = fields.pop()
        assert field in LOOK_FIELDS and field not in seen, "one parameter per family, each its own"
        seen.add(field)
        # The steps go further from the training look, one after the other.
        base = getattr(SceneConfig(), field)  # light None: the sun's default 0.55
        default = np.atleast_1d(np.asarray(0.55 if base is None else base, dtype=float))
        dist = [
            np.abs(np.atleast_1d(np.asarray(changed_fields(c)[field], float)) - default).sum() for c in conds
        ]
        assert dist[0] > 0 and all(a < b for a, b in itertools.pairwise(dist)), (family, dist)
        for c in conds:
            # Everything else about a trial is the zero-shift one's: task, school, seeds, start jitter.
            for k in range(c.trials):
                assert dataclasses.replace(c.trial_config(k), scene=None) == none.trial_config(k)


@pytest.mark.parametrize(
    "family", ["water_hue", "fog", "light", "gate_colour", "distractors", "camera_noise"]
)
def test_a_far_shift_changes_the_frame_and_nothing_the_fish_does(family):
    """The far step of a family, against the training look: other pixels, the same poses and labels."""
    none, far = SHIFT.conditions[0], families()[family][-1]
    schools = [FishSchool(c.trial_config(0)) for c in (none, far)]
    for s in schools:
        s.reset(seed=none.trial_seed(0))
    command = np.array([[0.8, 0.0, 0.0, 0.2]])
    for _ in range(3):
        outs = [s.step(command) for s in schools]
        for key in outs[0]:
            np.testing.assert_array_equal(outs[0][key], outs[1][key])
    np.testing.assert_array_equal(schools[0].poses(), schools[1].poses())
    np.testing.assert_array_equal(schools[0].gate_pose(), schools[1].gate_pose())
    np.testing.assert_array_equal(schools[0].environment_state(), schools[1].environment_state())
    a, b = (s.fpv(0).astype(int) for s in schools)
    assert np.abs(a - b).mean() > 0.5, f"{far.name} must change what the camera sees"
    for s in schools:
        s.close()


def test_shift_seeds_are_in_no_recipe_and_no_other_suite():
    recorded = {s.track.seed for name in recipe_names() for s in make_plan(parse_args([f"--recipe={name}"]))}
    mine = {
        seed
        for c in SHIFT.conditions
        for k in range(c.trials)
        for seed in (c.trial_seed(k), c.track_spec(k).seed)
    }
    assert len({c.trial_seed(k) for c in SHIFT.conditions for k in range(c.trials)}) == 6  # one block
    assert not mine & recorded
    others = {
        seed
        for name, suite in suites().items()
        if name != "shift"
        for c in suite.conditions
        for k in range(c.trials)
        for seed in (c.trial_seed(k), c.track_spec(k).seed)
    }
    assert not mine & others


def test_a_look_with_unknown_keys_or_beside_water_is_refused():
    with pytest.raises(ValueError, match="unknown look keys \\['fpv_width'\\]"):
        Condition(name="x", task="short", look={"fpv_width": 32})
    with pytest.raises(ValueError, match="either water .* or look"):
        Condition(name="x", task="short", look={"light": 0.2}, water={"fog_end": [5.0, 6.0]})
    with pytest.raises(ValueError, match="camera_blur"):
        Condition(name="x", task="short", look={"camera_blur": 50.0})
