"""``fishbot-inspect``: a contact sheet (frames with their gate labels drawn on) and an episode mp4."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from fishbot.cli.common import USAGE_EXIT, check_output_dir, check_positive, one_line, parse_config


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

    try:
        cfg = parse_config(InspectConfig, sys.argv[1:] if argv is None else argv)
        root = Path(cfg.root)
        if not (root / "meta" / "info.json").is_file():
            raise ValueError(
                f"{root} is not a LeRobot dataset (no meta/info.json); pass a recording's --root"
            )
        check_positive("--frames", cfg.frames)
        out = Path(cfg.output_dir) if cfg.output_dir else root.with_name(root.name + "_inspect")
        check_output_dir(out)
        try:
            repo_id = cfg.repo_id or recorded_repo_id(root)
            ds = load_dataset(repo_id, root)
        except Exception as e:  # json, pyarrow and LeRobot each raise their own types
            raise ValueError(
                f"{root} cannot be read as a fishbot recording ({type(e).__name__}: {one_line(e)[:200]}); "
                "record it again or restore it"
            ) from None
        if not 0 <= cfg.episode < ds.meta.total_episodes:
            raise ValueError(f"--episode must be in [0, {ds.meta.total_episodes - 1}], got {cfg.episode}")
    except ValueError as e:
        print(f"fishbot-inspect: error: {one_line(e)}", file=sys.stderr)
        return USAGE_EXIT
    sheet = contact_sheet(ds, out / "contact_sheet.png", n=cfg.frames)
    video = episode_video(ds, cfg.episode, out / f"episode_{cfg.episode:04d}.mp4")
    print(f"contact sheet: {sheet}\nepisode video: {video}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
