#!/usr/bin/env bash
# The generalist study (README.md): the chain that makes the one `cmvae` entry, from an empty disk, then
# its selection and its suites. Each command resumes where a killed one stopped (fishbot-record,
# fishbot-train and fishbot-benchmark skip what is complete), so rerunning this script continues it.
# Every run of a stage appends its wall time to $OUT/wall_times.tsv (a rerun of a finished stage adds
# the seconds it took to find it done).
set -euo pipefail
export MUJOCO_GL=${MUJOCO_GL:-egl} HF_HUB_OFFLINE=${HF_HUB_OFFLINE:-1}
OUT=${OUT:-outputs/train/generalist}
mkdir -p "$OUT"
TRAIN=(-- --policy.device=cpu --num_workers=1 --log_freq=100)
stage() {  # $1: name, then the command
  local name=$1 start=$SECONDS; shift
  "$@"
  printf '%s\t%s\n' "$name" "$((SECONDS - start))" >> "$OUT/wall_times.tsv"
}

stage record_broad fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train \
  --resume=true

# One DAgger round from cmvae 0.4.0: the generalist recipes (both directions, circles from their centre,
# sharp tracks), dynamic mode and schools of five; the head also reads the fish's motion and its lane.
stage dagger fishbot-train --dataset.root=outputs/datasets/fishbot/broad_train --dagger_from=cmvae@0.4.0 \
  --dagger_recipe=fishbot_generalist_dagger \
  --dagger_extra_recipes='[fishbot_generalist_dynamic,fishbot_school5_dagger]' \
  --dagger_rounds=1 --dagger_beta=0.7 --dagger_steps=1500 --dagger_lr=1e-4 --dagger_keep_stats=true \
  --save_freq=500 --output_dir="$OUT/cmvae" "${TRAIN[@]}" --policy.hflip_prob=0.5 \
  '--policy.state_inputs=[u,v,w,r,lane]'

# Selection on val and sharp between the round's checkpoints at steps 1000 and 1500; and, seen during
# the search, the suites that measure what the round was for (the school of five, the paper's school of
# three, the circle from its centre, both ways round).
CK=$OUT/cmvae/dagger/round-1/train/checkpoints
BENCH=(--video=false --time_env=false)
for s in sharp val school5 school; do
  fishbot-benchmark --suite=$s --policy.path=$CK/001000/pretrained_model --policy.path=$CK/001500/pretrained_model \
    '--labels=[r1_1000,r1_1500]' "${BENCH[@]}" --output_dir=docs/results/$s-kinematic-generalist-r1
done
for s in paper circles; do
  fishbot-benchmark --suite=$s --policy.path=$CK/001500/pretrained_model '--labels=[r1_1500]' "${BENCH[@]}" \
    --output_dir=docs/results/$s-kinematic-generalist-r1
done
# The zoo's entries on the two new suites, for comparison.
for s in circles school5; do
  fishbot-benchmark --suite=$s --policy.path=policies/cmvae/0.4.0 --policy.path=policies/cmvae_circle/0.1.0 \
    '--labels=[0.4.0,circle 0.1.0]' "${BENCH[@]}" --output_dir=docs/results/$s-kinematic-zoo
done
# What the latent sees at the first frame of a circle from its centre.
for ck in policies/cmvae/0.4.0 policies/cmvae_circle/0.1.0 $CK/001000/pretrained_model; do
  python experiments/generalist/probe_start.py --policy.path=$ck
done

# After the search on round 1: can the latent learn to see the far post? The expert's first 15 s of
# circles from their centre in water clear enough to see it (fishbot_circle_starts), merged with round 1's
# aggregate, and 1000 more steps from round 1's step 1000 (its config: lr 1e-4, mirroring, lanes).
R1=$OUT/cmvae/dagger/round-1
stage record_circle_starts fishbot-record --recipe=fishbot_circle_starts \
  --root=outputs/datasets/fishbot/circle_starts --resume=true
stage aggregate_circle_starts python experiments/generalist/aggregate.py \
  --out=$OUT/circle_starts/aggregate --stats_from=$CK/001000/pretrained_model $R1/aggregate \
  outputs/datasets/fishbot/circle_starts
stage circle_starts fishbot-train --policy.path=$CK/001000/pretrained_model --steps=1000 --save_freq=500 \
  --dataset.root=$OUT/circle_starts/aggregate --dataset.repo_id=fishbot/broad_train \
  --output_dir=$OUT/circle_starts/train "${TRAIN[@]}"
CS=$OUT/circle_starts/train/checkpoints
python experiments/generalist/probe_start.py --policy.path=$CS/001000/pretrained_model
fishbot-benchmark --suite=circles --policy.path=$CS/000500/pretrained_model --policy.path=$CS/001000/pretrained_model \
  '--labels=[starts_500,starts_1000]' "${BENCH[@]}" --output_dir=docs/results/circles-kinematic-generalist-starts

# After the search: does the latent take the gate after next (--policy.next_gate_weight)? The broad set
# recorded again with that label, round 1's step 1000 fine-tuned 1000 steps on it with round 1's
# normalisation kept (the new label's own stats come from the data), and the loss terms compared.
stage record_broad_next fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train_next \
  --resume=true
python -c "from pathlib import Path; from fishbot.training.dagger import pin_stats; \
pin_stats(Path('outputs/datasets/fishbot/broad_train_next'), Path('$CK/001000/pretrained_model'))"
stage next_gate fishbot-train --policy.path=$CK/001000/pretrained_model --steps=1000 --save_freq=500 \
  --dataset.root=outputs/datasets/fishbot/broad_train_next --output_dir=$OUT/next_gate/train \
  "${TRAIN[@]}" --policy.next_gate_weight=1
NG=$OUT/next_gate/train/checkpoints
fishbot-benchmark --suite=val --policy.path=$NG/001000/pretrained_model '--labels=[next_1000]' "${BENCH[@]}" \
  --output_dir=docs/results/val-kinematic-generalist-next
python experiments/generalist/label_spread.py outputs/datasets/fishbot/broad_train_next
