"""Sharing a recorded dataset on the Hugging Face Hub (``LeRobotDataset.push_to_hub``)."""

from __future__ import annotations

from pathlib import Path


class HubUnreachableError(RuntimeError):
    """The Hub cannot be reached (offline, no network or no token); the local dataset is intact."""


def push(root: Path, repo_id: str, private: bool = False) -> None:
    """Upload ``root`` with LeRobot's ``push_to_hub`` and fishbot's dataset card.

    Raises:
        HubUnreachableError: one clear sentence instead of a traceback when the Hub is unreachable.
    """
    import huggingface_hub
    import requests
    from huggingface_hub.errors import HfHubHTTPError, LocalTokenNotFoundError, OfflineModeIsEnabled
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from fishbot.recording.card import card_kwargs

    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    try:
        ds.push_to_hub(private=private, tags=["fishbot", "robotic-fish", "mujoco"], **card_kwargs(Path(root)))
    except (
        OfflineModeIsEnabled,
        LocalTokenNotFoundError,
        HfHubHTTPError,
        requests.ConnectionError,
        OSError,
    ) as e:
        offline = huggingface_hub.constants.HF_HUB_OFFLINE
        first_line = (str(e).splitlines() or [""])[0][:80]
        why = "HF_HUB_OFFLINE=1 is set" if offline else f"{type(e).__name__}: {first_line}"
        raise HubUnreachableError(
            f"could not push {repo_id} to the Hugging Face Hub ({why}); the dataset is saved at {root}; "
            "log in (`huggingface-cli login`) and re-run with --resume=true --push_to_hub=true"
        ) from None
