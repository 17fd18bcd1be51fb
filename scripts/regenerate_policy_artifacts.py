"""Rewrite the policy regression artifacts (``tests/policies/artifacts/*.safetensors``).

Run after an *intended* change to a policy's architecture or losses, check the diff of the printed
values, and commit the new files: ``python scripts/regenerate_policy_artifacts.py``.
"""

from pathlib import Path

from safetensors.torch import save_file

from fishbot.policies import LEARNED_POLICY_TYPES
from fishbot.policies.reference import reference_outputs

ARTIFACTS = Path(__file__).resolve().parents[1] / "tests" / "policies" / "artifacts"


def main() -> None:
    """Write one artifact per learned policy type and print its values."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    for name in LEARNED_POLICY_TYPES:
        out = reference_outputs(name)
        save_file({k: v.contiguous() for k, v in out.items()}, ARTIFACTS / f"{name}.safetensors")
        print(name, {k: round(float(v.flatten()[0]), 6) for k, v in out.items()})


if __name__ == "__main__":
    main()
