"""β (and loss-weight) ablation of the ``cmvae`` policy, trained with the stock ``lerobot-train``.

    python experiments/beta_ablation/run.py --train_root outputs/datasets/fishbot/paper_train_scenes \
        --eval_root outputs/datasets/fishbot/paper_val --eval_root outputs/datasets/fishbot/heldout_eval \
        --betas 1e-3 1e-2 1e-1 --gate_weights 0.1 --gate_beta 1e-2 --representation_steps 2200 \
        --out outputs/ablation_v3

``paper_train_scenes`` is the training recipe with one fish per scene (18 scenes, 19 k frames), stored
as images: ``fishbot-record --recipe=fishbot_paper_train --repo_id=fishbot/paper_train_scenes --n_fish=1
--scenes_per_track=3 --random_tracks.scenes=6 --image_dtype=image
--root=outputs/datasets/fishbot/paper_train_scenes``.

``paper_val`` is an in-distribution validation set (the training recipe, other seed and tracks):
``fishbot-record --recipe=fishbot_paper_train --repo_id=fishbot/paper_val --seed=7
--random_tracks.scenes=1 --tracks='[s_curve]' --root=outputs/datasets/fishbot/paper_val``;
``heldout_eval`` is the out-of-distribution one (its own recipe: other water, fog, light, tracks).

Each configuration runs both stages of ``fishbot-train``'s two-stage schedule (``fishbot.training``:
representation, then control with the encoder frozen) and is scored on the held-out dataset with the
checkpoint's own processors (``fishbot.training.open_loop.score``):

* **recon**: image MSE of the decoded latent mean, on [-1, 1] pixels (and, for scale, that of
  predicting the eval set's mean image for every frame);
* **gate**: the gate-pose MSE on labelled frames in the policy's normalised units (the training
  objective: each component min/max-mapped to [-1, 1]), and the median absolute error of each
  component in physical units (m, degrees);
* **bc**: the behaviour-cloning MSE on normalised actions, the downstream number that matters;
* **kl** per frame and **active**: latent dimensions whose posterior mean varies (var(μ) > 0.01),
  a direct read-out of posterior collapse.

Writes ``<out>/results.json``, ``<out>/results.md`` and ``<out>/ablation.png`` (first eval root).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from tqdm import tqdm

from fishbot.logs import quiet_third_party_logs
from fishbot.training import TrainConfig, train
from fishbot.training.configuration import DatasetArgs, PolicyArgs
from fishbot.training.open_loop import score


def plot(results: list[dict], path: Path) -> None:
    """Validation losses and active dimensions against β (gate weight 1), written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in results if r["gate_weight"] == 1.0]
    betas = [r["beta"] for r in rows]
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2))
    for ax, key, title in zip(
        axes,
        ("recon", "gate", "bc", "active"),
        ("image MSE", "gate-pose MSE (norm.)", "BC MSE (norm.)", "active latent dims"),
        strict=True,
    ):
        ax.plot(betas, [r[key] for r in rows], "o-")
        ax.set_xscale("log")
        ax.set_xlabel("β")
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    """Train and score every setting; print the table and write the plot."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--train_root", required=True)
    p.add_argument("--eval_root", action="append", required=True, help="a dataset to score on (repeatable)")
    p.add_argument("--betas", type=float, nargs="+", default=[1e-4, 1e-3, 1e-2, 1e-1, 1.0])
    p.add_argument("--gate_weights", type=float, nargs="*", default=[], help="extra runs at --gate_beta")
    p.add_argument("--gate_beta", type=float, default=1e-2)
    p.add_argument("--representation_steps", type=int, default=600)
    p.add_argument("--control_steps", type=int, default=300)
    p.add_argument("--batch_size", type=int, default=64)
    p.add_argument("--out", default="outputs/ablation")
    a = p.parse_args()
    quiet_third_party_logs()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    configs = [(b, 1.0) for b in a.betas] + [(a.gate_beta, g) for g in a.gate_weights]
    results = []
    for beta, gate_weight in tqdm(configs, desc="ablation", unit="config"):
        run = out / f"beta{beta:g}_gate{gate_weight:g}"
        ckpt = run / "control" / "checkpoints" / "last" / "pretrained_model"
        if not (ckpt / "model.safetensors").is_file():  # finished runs are reused: rerunning resumes
            config = TrainConfig(
                policy=PolicyArgs(type="cmvae"),
                dataset=DatasetArgs(root=a.train_root),
                representation_steps=a.representation_steps,
                control_steps=a.control_steps,
                batch_size=a.batch_size,
                output_dir=str(run),
            )
            extra = ["--policy.device=cpu", f"--policy.beta={beta}", f"--policy.gate_weight={gate_weight}"]
            extra += ["--num_workers=0", "--env_eval_freq=0", "--log_freq=100", "--seed=0"]
            train(config, extra)
        for root in a.eval_root:
            results.append(
                {"beta": beta, "gate_weight": gate_weight, "eval_root": root, **score(ckpt, Path(root))}
            )
    (out / "results.json").write_text(json.dumps(results, indent=2))
    lines = [
        f"cmvae, {a.representation_steps} representation + {a.control_steps} control steps, batch "
        f"{a.batch_size}, trained on {a.train_root}",
    ]
    for root in a.eval_root:
        lines += [
            "",
            f"scored on {root} (image MSE of its mean image: "
            f"{next(r for r in results if r['eval_root'] == root)['recon_mean_image']:.4f}):",
            "",
            "| β | gate weight | image MSE | gate MSE | BC MSE | KL/frame | active dims "
            "| r (m) | θ (°) | ψ (°) | φ_rel (°) |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for r in (r for r in results if r["eval_root"] == root):
            lines.append(
                f"| {r['beta']:g} | {r['gate_weight']:g} | {r['recon']:.4f} | {r['gate']:.3f} | "
                f"{r['bc']:.4f} | {r['kl']:.1f} | {r['active']} | {r['r_m']:.2f} | {r['theta_deg']:.1f} | "
                f"{r['psi_deg']:.1f} | {r['phi_deg']:.1f} |"
            )
    (out / "results.md").write_text("\n".join(lines) + "\n")
    plot([r for r in results if r["eval_root"] == a.eval_root[0]], out / "ablation.png")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
