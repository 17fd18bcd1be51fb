"""Zoo entries on the Hugging Face Hub: one model repo per name, one tag ``v<version>`` per version.

``push`` uploads a verified entry folder (its card is the repo's ``README.md``) and tags the commit;
``pull`` downloads a tag into a temporary folder next to the cache, checks every file against the
registry and only then moves it into place, so the cache never holds a half-written or unverified
entry. The entry is validated and its destination checked to lie inside the cache before anything
is written, so a registry from elsewhere cannot make it write or delete outside the cache. Both say
in one sentence why they cannot run (offline, unknown repo or tag, bad file).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from huggingface_hub import is_offline_mode

from fishbot.zoo.registry import ZooEntry, ZooError, cached_folder, check_files


def install(entry: ZooEntry, source: Path, cache_dir: Path | None = None) -> Path:
    """Check ``source`` against the registry, then copy the entry's files into the cache atomically.

    Args:
        entry: the entry ``source`` claims to be.
        source: a downloaded folder.
        cache_dir: the cache (default :func:`~fishbot.zoo.registry.default_cache_dir`).

    Returns:
        The installed folder.

    Raises:
        ZooError: a malformed entry (its name or version would leave the cache), a destination
            outside the cache, or a missing or changed file; nothing is written or removed then.
    """
    entry.validate()  # again: a caller may hand in an entry that did not come from Registry.load
    dest = cached_folder(entry, cache_dir)  # inside the cache, links resolved, before any write
    check_files(entry, source, allow_extra=True)
    dest.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{entry.version}-", dir=dest.parent))
    try:
        for name in entry.files:
            shutil.copy2(source / name, staging / name)
        check_files(entry, staging)
        if dest.exists():
            shutil.rmtree(dest)
        staging.rename(dest)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return dest


def pull(entry: ZooEntry, cache_dir: Path | None = None, *, force: bool = False) -> Path:
    """Download ``entry`` (its repo at tag ``v<version>``) into the cache, verified before use.

    A cached copy that passes the hash check is used as it is, without network (``force`` downloads
    again).

    Raises:
        ZooError: a malformed entry or a destination outside the cache (before anything is written),
            offline, the repo or tag does not exist, or the download does not match the registry.
    """
    entry.validate()
    dest = cached_folder(entry, cache_dir)
    if dest.is_dir() and not force:
        check_files(entry, dest)
        return dest
    if is_offline_mode():
        raise ZooError(
            f"cannot pull {entry.ref}: HF_HUB_OFFLINE is set and it is not in the cache ({dest}); "
            "unset HF_HUB_OFFLINE, or use the clone's policies/ folder"
        )
    from huggingface_hub import snapshot_download
    from huggingface_hub.errors import HfHubHTTPError, RepositoryNotFoundError, RevisionNotFoundError

    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".download-{entry.version}-", dir=dest.parent) as tmp:
        try:
            snapshot_download(repo_id=entry.hub_repo, revision=entry.tag, local_dir=tmp)
        except RevisionNotFoundError:
            raise ZooError(f"{entry.hub_repo} has no tag {entry.tag}; was {entry.ref} pushed?") from None
        except RepositoryNotFoundError:
            raise ZooError(
                f"no Hub repo {entry.hub_repo} (or no access to it); check hub_repo in the registry"
            ) from None
        except (HfHubHTTPError, OSError) as e:
            raise ZooError(f"cannot download {entry.ref} from {entry.hub_repo}: {e}") from None
        download = Path(tmp)
        return install(entry, download, cache_dir)


def push(entry: ZooEntry, folder: Path, *, private: bool = False) -> str:
    """Upload a verified ``folder`` as ``entry`` and tag the commit ``v<version>``.

    Returns:
        The commit's URL.

    Raises:
        ZooError: the folder does not match the registry, the tag exists, or the Hub cannot be reached.
    """
    entry.validate()
    check_files(entry, folder)
    if is_offline_mode():
        raise ZooError(f"cannot push {entry.ref}: HF_HUB_OFFLINE is set; unset it and log in (hf auth login)")
    from huggingface_hub import HfApi
    from huggingface_hub.errors import HfHubHTTPError

    api = HfApi()
    try:
        api.create_repo(entry.hub_repo, repo_type="model", private=private, exist_ok=True)
        if any(t.name == entry.tag for t in api.list_repo_refs(entry.hub_repo).tags):
            raise ZooError(
                f"{entry.hub_repo} already has tag {entry.tag}; give the new weights a new version"
            )
        commit = api.upload_folder(
            repo_id=entry.hub_repo,
            folder_path=folder,
            allow_patterns=sorted(entry.files),
            commit_message=f"{entry.name} {entry.version}",
        )
        api.create_tag(entry.hub_repo, tag=entry.tag, revision=commit.oid, tag_message=entry.ref)
    except HfHubHTTPError as e:
        raise ZooError(f"cannot push {entry.ref} to {entry.hub_repo}: {e}") from None
    except OSError as e:
        raise ZooError(f"cannot push {entry.ref}: the Hub is unreachable ({e})") from None
    return str(commit.commit_url)
