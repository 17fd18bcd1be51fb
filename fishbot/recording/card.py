"""The dataset card: features, recipe, counts and a sample frame.

It is written to the dataset's ``README.md`` and pushed to the Hub by ``LeRobotDataset.push_to_hub``
with the same content.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from fishbot import schema
from fishbot.recording import read_fishbot_meta

SAMPLE = "meta/fishbot_sample.png"
PAPER = (
    "Wang et al., A Novel Obstacle Traversal Method for Multiple Robotic Fish Based on Cross-Modal "
    "Variational Autoencoders and Imitation Learning"
)


def card_kwargs(root: Path) -> dict:
    """Template values for LeRobot's dataset card (``create_lerobot_dataset_card``)."""
    info = json.loads((root / "meta" / "info.json").read_text())
    fb = read_fishbot_meta(root)
    episodes = fb["episodes"]
    per_track = Counter(e["track"]["name"] for e in episodes)
    frames_per_track: Counter = Counter()
    for e in episodes:
        frames_per_track[e["track"]["name"]] += e["frames"]
    passed = sum(e["gates_passed"] for e in episodes)
    total = sum(e["n_gates"] for e in episodes)
    labelled = sum(e["frames"] for e in episodes if e["labelled"])
    recipe = fb["recipe"]
    rows = "\n".join(f"| {t} | {per_track[t]} | {frames_per_track[t]} |" for t in sorted(per_track))

    def names(v: dict) -> str:
        return "H, W, C" if v["dtype"] in ("video", "image") else ", ".join(v.get("names") or [])

    feats = "\n".join(
        f"| `{k}` | {v['dtype']} | {tuple(v['shape'])} | {names(v)} |"
        for k, v in info["features"].items()
        if k in schema.dataset_features()
    )
    school = ""
    if schema.KEY_ENV_STATE in info["features"]:
        sensor = episodes[0].get("neighbour_sensor") if episodes else None
        heard = (
            f" (range {sensor['range']} m, noise {sensor['range_noise']} m and {sensor['bearing_noise']} rad)"
            if isinstance(sensor, dict)
            else ""
        )
        school = f"""

`observation.environment_state` [lane, nb_range, nb_bearing] is what a fish knows of its school: its
lane slot in the formation (+ left, -1 to 1), and its nearest neighbour's range over the sensing range
(1: none within it) and bearing in its heading frame over π, from an acoustic sensor{heard}."""
    following = ""
    if schema.KEY_GATE_POSE_NEXT in info["features"]:
        following = """ `observation.gate_pose_next` is the same label of the gate after that one in the
track's sequence (laps wrap); where `observation.gate_pose_next_valid` is 0 there is none (the run's last
gate) or the frame is unlabelled, and the label copies `observation.gate_pose` (its stats cover the
other frames only)."""
    status = "Complete." if fb["complete"] else "**Incomplete** (recording interrupted)."
    description = f"""Privileged-expert rollouts of robotic fish swimming through gate frames, recorded with
fishbot in MuJoCo ({recipe["motion_mode"]} motion mode, {recipe["n_fish"]} fish per
scene, every fish its own episode). {status}

![sample frames with their gate labels]({SAMPLE})

**Counts:** {info["total_episodes"]} episodes, {info["total_frames"]} frames at {info["fps"]} fps;
{labelled} frames labelled ({labelled / max(info["total_frames"], 1):.0%}); the expert passed
{passed}/{total} gates ({passed / max(total, 1):.2%}).

| track | episodes | frames |
|---|---:|---:|
{rows}

**Features**

| key | dtype | shape | names |
|---|---|---|---|
{feats}

`observation.gate_pose` is the training-only label [r, θ, ψ, φ_rel] of the next gate (Bonatti et al.
2020's convention, fish body frame); where `observation.gate_pose_valid` is 0 the frame is unlabelled
and the label holds zeros (its stats cover labelled frames only). `action` is the expert's clean
command; the executed one carried DART noise (std {recipe["dart_noise"]}).{following}{school}

**Reproducing:** `meta/fishbot.json` holds the recipe and, per episode, the track spec, reset seed,
noise seed, fish index, drawn randomisation values, label flag, neighbour sensor and expert version;
`fishbot-record` with that recipe rebuilds the dataset exactly.

```json
{json.dumps(recipe, indent=1)}
```
"""
    return {
        "dataset_description": description,
        "paper": PAPER,
        "license": "apache-2.0",
        "repo_id": info.get("repo_id") or recipe["repo_id"],
    }


def write_card(root: Path) -> Path:
    """Render the sample sheet and save the card as ``<root>/README.md``."""
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
    from lerobot.datasets.utils import create_lerobot_dataset_card

    from fishbot.recording.inspect import contact_sheet, load_dataset

    recipe = read_fishbot_meta(root)["recipe"]
    contact_sheet(load_dataset(recipe["repo_id"], root), root / SAMPLE, n=8)
    meta = LeRobotDatasetMetadata(recipe["repo_id"], root=root)
    kwargs = card_kwargs(root)
    card = create_lerobot_dataset_card(
        tags=["fishbot", "robotic-fish", "mujoco"], dataset_info=meta.info, **kwargs
    )
    path = root / "README.md"
    card.save(path)
    return path
