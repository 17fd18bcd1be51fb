"""Open-loop errors and latent content of CM-VAE checkpoints, side by side (two-stage against joint).

    python experiments/latent_report/run.py \
        --checkpoint two_stage=outputs/train/broad/cmvae_two_stage/control/checkpoints/last/pretrained_model \
        --checkpoint joint=outputs/train/broad/cmvae_joint/checkpoints/005000/pretrained_model \
        --eval_root outputs/datasets/fishbot/broad_val --eval_root outputs/datasets/fishbot/heldout_eval \
        --out docs/results/latent

Each checkpoint is scored on each dataset with its own processors, as the β ablation scores its runs
(``fishbot.training.open_loop.score``): image MSE of the decoded latent mean, the gate-pose decoder's
error (normalised MSE and median absolute error per component in m and degrees), the behaviour-cloning
MSE on normalised actions (the open-loop error), the KL per frame and the number of active latent
dimensions (var(μ) > 0.01). Set these beside the checkpoint's closed-loop gate rate from ``fishbot-
benchmark``: a low open-loop error with a low gate rate points at closed-loop drift, a high one at
what the latent lost.

Writes ``<out>/results.json`` and ``<out>/results.md``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fishbot.logs import quiet_third_party_logs
from fishbot.training.open_loop import score


def main(argv: list[str] | None = None) -> None:
    """Score every checkpoint on every dataset; print and write the table."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", action="append", required=True, help="LABEL=PATH of a cmvae checkpoint")
    p.add_argument("--eval_root", action="append", required=True, help="a dataset to score on (repeatable)")
    p.add_argument("--out", default="outputs/latent_report")
    a = p.parse_args(argv)
    quiet_third_party_logs()
    checkpoints = []
    for item in a.checkpoint:
        label, sep, path = item.partition("=")
        if not sep or not (Path(path) / "config.json").is_file():
            p.error(f"--checkpoint must be LABEL=PATH of a checkpoint folder with config.json, got {item!r}")
        checkpoints.append((label, Path(path)))
    results = [
        {"checkpoint": label, "path": str(path), "eval_root": root, **score(path, Path(root))}
        for label, path in checkpoints
        for root in a.eval_root
    ]
    lines = []
    for root in a.eval_root:
        rows = [r for r in results if r["eval_root"] == root]
        lines += [
            f"scored on {root} (image MSE of its mean image: {rows[0]['recon_mean_image']:.4f}):",
            "",
            "| checkpoint | BC MSE | gate MSE | r (m) | θ (°) | ψ (°) | φ_rel (°) | image MSE | KL/frame "
            "| active dims |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        lines += [
            f"| {r['checkpoint']} | {r['bc']:.4f} | {r['gate']:.3f} | {r['r_m']:.2f} | "
            f"{r['theta_deg']:.1f} | {r['psi_deg']:.1f} | {r['phi_deg']:.1f} | {r['recon']:.4f} | "
            f"{r['kl']:.1f} | {r['active']} |"
            for r in rows
        ]
        lines.append("")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "results.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
