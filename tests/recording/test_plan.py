"""Recipes parse, validate and expand into the same scene plan every time."""

from pathlib import Path

import pytest

from fishbot.cli.record import parse_args
from fishbot.recipes import recipe_names
from fishbot.recording.plan import make_plan

RECIPES = recipe_names()
DATASETS_DIR = Path(__file__).resolve().parents[2] / "datasets"


def test_the_standard_recipes_exist():
    assert {"fishbot_paper_train", "fishbot_heldout_eval", "fishbot_smoke"} <= set(RECIPES)
    for name in RECIPES:
        assert (DATASETS_DIR / name / "README.md").is_file()  # each has its card


@pytest.mark.parametrize("name", RECIPES)
def test_recipe_plan_is_deterministic(name, tmp_path):
    config = parse_args([f"--recipe={name}", f"--root={tmp_path / 'ds'}"])
    config.validate()
    a, b = make_plan(config), make_plan(parse_args([f"--recipe={name}"]))
    assert a == b and len(a) == config.n_scenes() > 0


def test_heldout_is_disjoint_from_training():
    train = make_plan(parse_args(["--recipe=fishbot_paper_train"]))
    held = parse_args(["--recipe=fishbot_heldout_eval"])
    train_tracks = {s.track for s in train}
    assert not train_tracks & {s.track for s in make_plan(held)}
    # Its water colour box is disjoint from the training one in at least one channel.
    tr = parse_args(["--recipe=fishbot_paper_train"]).randomization.ranges
    hr = held.randomization.ranges
    channels = zip(hr.water_rgb_low, hr.water_rgb_high, tr.water_rgb_low, tr.water_rgb_high, strict=True)
    assert any(h_hi < t_lo or h_lo > t_hi for h_lo, h_hi, t_lo, t_hi in channels)
    assert hr.fog_end[1] <= tr.fog_end[0]  # murkier than any training scene


def test_flags_override_the_recipe():
    config = parse_args(["--recipe=fishbot_smoke", "--n_fish=1", "--randomization.ranges.fog_end=[5,9]"])
    assert config.n_fish == 1 and config.randomization.ranges.fog_end == (5.0, 9.0)
    assert config.tracks == ["short"]


def test_recipe_by_path(tmp_path):
    recipe = tmp_path / "mine.yaml"
    recipe.write_text("repo_id: me/fish\ntracks: [straight]\nscenes_per_track: 3\n")
    config = parse_args([f"--recipe={recipe}"])
    assert config.repo_id == "me/fish"
    assert [s.track.name for s in make_plan(config)] == ["straight"] * 3


def test_a_recipe_path_still_works(tmp_path):
    recipe = tmp_path / "mine.yaml"
    recipe.write_text("repo_id: me/fish\ntracks: [short]\nn_fish: 2\n")
    config = parse_args([f"--recipe={recipe}"])
    assert (config.repo_id, config.tracks, config.n_fish) == ("me/fish", ["short"], 2)
    with pytest.raises(ValueError, match="fishbot_smoke"):
        parse_args(["--recipe=no_such_recipe"])


@pytest.mark.parametrize("name", RECIPES)
def test_every_dagger_round_of_a_recipe_plans_valid_tracks(name):
    """Round r of a DAgger run records a recipe at its seed + r - 1: every such plan (five rounds) builds
    its tracks, gate sizes drawn included (a small circle caps the drawn width at two widths apart)."""
    from fishbot.tracks import build_track

    config = parse_args([f"--recipe={name}"])
    for r in range(5):
        config.seed = parse_args([f"--recipe={name}"]).seed + r
        for scene in make_plan(config):
            build_track(scene.track)
