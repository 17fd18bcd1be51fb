"""``fishbot-inspect``: a contact sheet (frames with their gate labels drawn on) and an episode mp4."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import draccus


@dataclass
class InspectConfig:
    """Look at a recorded fishbot dataset."""

    root: str
    """Dataset folder (as given to ``fishbot-record --root``)."""
    repo_id: str | None = None
    """Dataset id; default: the one stored in the dataset."""
    episode: int = 0
    """Episode to write as mp4."""
    frames: int = 16
    """Frames on the contact sheet."""
    output_dir: str | None = None
    """Where to write; default ``<root>/../<name>_inspect``."""


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    from fishbot.logs import quiet_third_party_logs
    from fishbot.recording import recorded_repo_id

    quiet_third_party_logs()
    from fishbot.recording.inspect import contact_sheet, episode_video, load_dataset

    cfg = draccus.parse(InspectConfig, args=sys.argv[1:] if argv is None else argv)
    root = Path(cfg.root)
    if not (root / "meta" / "info.json").is_file():
        print(f"fishbot-inspect: error: {root} is not a LeRobot dataset (no meta/info.json)", file=sys.stderr)
        return 2
    repo_id = cfg.repo_id or recorded_repo_id(root)
    ds = load_dataset(repo_id, root)
    if not 0 <= cfg.episode < ds.meta.total_episodes:
        print(
            f"fishbot-inspect: error: --episode must be in [0, {ds.meta.total_episodes - 1}]", file=sys.stderr
        )
        return 2
    out = Path(cfg.output_dir) if cfg.output_dir else root.with_name(root.name + "_inspect")
    sheet = contact_sheet(ds, out / "contact_sheet.png", n=cfg.frames)
    video = episode_video(ds, cfg.episode, out / f"episode_{cfg.episode:04d}.mp4")
    print(f"contact sheet: {sheet}\nepisode video: {video}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
