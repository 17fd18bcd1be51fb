#!/usr/bin/env bash
# The out-of-view study (README.md): every run of it, in order. Each command resumes where a killed one
# stopped (fishbot-record, fishbot-train and fishbot-benchmark skip what is complete), so rerunning
# this script after an interruption continues it.
set -euo pipefail
export MUJOCO_GL=${MUJOCO_GL:-egl} HF_HUB_OFFLINE=${HF_HUB_OFFLINE:-1}
OUT=${OUT:-outputs/train/memory}
R1=$OUT/cmvae_outofview/dagger/round-1
TRAIN=(-- --policy.device=cpu --num_workers=1 --log_freq=100)

fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train

# Round 1 from cmvae 0.4.0: out-of-view tracks and dynamic mode, recorded once (by the first run) and
# fine-tuned three ways from the same aggregate.
round1() {  # $1: run folder, then lerobot-train flags
  local run=$1; shift
  if [ "$run" != "$OUT/cmvae_outofview" ]; then  # share round 1's recordings and aggregate
    mkdir -p "$run/dagger/round-1"
    for d in data data-fishbot_dynamic_dagger aggregate; do ln -sfn "$(realpath "$R1/$d")" "$run/dagger/round-1/$d"; done
  fi
  fishbot-train --dataset.root=outputs/datasets/fishbot/broad_train --dagger_from=cmvae@0.4.0 \
    --dagger_recipe=fishbot_outofview_dagger --dagger_extra_recipes='[fishbot_dynamic_dagger]' \
    --dagger_rounds=1 --dagger_beta=0.7 --dagger_steps=1500 --dagger_lr=1e-4 --dagger_keep_stats=true \
    --save_freq=500 --output_dir="$run" "${TRAIN[@]}" "$@"
}
round1 "$OUT/cmvae_outofview" --policy.hflip_prob=0.5 '--policy.state_inputs=[u,v,w,r]'  # motion
round1 "$OUT/cmvae_outofview_nostate" --policy.hflip_prob=0.5                                # dagger
round1 "$OUT/cmvae_outofview_noflip" --policy.hflip_prob=0 '--policy.state_inputs=[u,v,w,r]' # noflip

# Round 2 from noflip's step 1500 on the circle from its centre, merged with round 1's recordings.
fishbot-train --dataset.root=outputs/datasets/fishbot/broad_train \
  --dagger_from=$OUT/cmvae_outofview_noflip/dagger/round-1/train/checkpoints/001500/pretrained_model \
  --dagger_recipe=fishbot_circle_dagger --dagger_rounds=1 --dagger_beta=0.7 --dagger_steps=1500 \
  --dagger_lr=1e-4 --dagger_keep_stats=true --dagger_merge="[$R1/data,$R1/data-fishbot_dynamic_dagger]" \
  --save_freq=500 --output_dir=$OUT/cmvae_circle "${TRAIN[@]}" --policy.hflip_prob=0 '--policy.state_inputs=[u,v,w,r]'

# Selection on the sharp suite (its own sharp tracks and circle trials).
for run in cmvae_outofview:motion cmvae_outofview_nostate:dagger cmvae_outofview_noflip:noflip; do
  dir=${run%%:*} label=${run##*:}
  ck=$OUT/$dir/dagger/round-1/train/checkpoints
  fishbot-benchmark --suite=sharp --policy.path=$ck/000500/pretrained_model --policy.path=$ck/001000/pretrained_model \
    --policy.path=$ck/001500/pretrained_model --labels="[${label}_500,${label}_1000,${label}_1500]" \
    --video=false --time_env=false --output_dir=docs/results/sharp-kinematic-outofview-$label
done
ck=$OUT/cmvae_circle/dagger/round-1/train/checkpoints
fishbot-benchmark --suite=sharp --policy.path=policies/cmvae/0.4.0 --policy.path=$ck/000500/pretrained_model \
  --policy.path=$ck/001000/pretrained_model --policy.path=$ck/001500/pretrained_model \
  --labels='[0.4.0,circle_500,circle_1000,circle_1500]' --video=false --time_env=false --output_dir=docs/results/sharp-kinematic-circle-round

# The chosen checkpoint (circle_1000, zoo entry cmvae_circle 0.1.0): val once, then the reported suites, and the
# sealed test suite once.
# The reports name the zoo folder (tests/zoo matches a report to an entry by its path), so the
# checkpoint goes into the zoo first; its registry entry gives the hashes `fishbot-zoo update` checks.
P=policies/cmvae_circle/0.1.0
mkdir -p $P && cp $OUT/cmvae_circle/dagger/round-1/train/checkpoints/001000/pretrained_model/* $P/
for s in val single paper test school; do
  fishbot-benchmark --suite=$s --policy.path=$P '--labels=[BC_unc circle 0.1.0]' --video=false --time_env=false \
    --output_dir=docs/results/$s-kinematic-cmvae_circle-0.1.0
done
fishbot-benchmark --suite=paper --motion_mode=dynamic --policy.path=$P '--labels=[BC_unc circle 0.1.0]' --video=false \
  --time_env=false --output_dir=docs/results/paper-dynamic-cmvae_circle-0.1.0

# After the choice: the latent-only head (the paper's BC_unc, no state input, no mirroring) fine-tuned from
# cmvae 0.4.0 on round 2's aggregate, on the sharp suite and, for its checkpoint with the circle, on val.
fishbot-train --policy.path=cmvae@0.4.0 --steps=1000 --save_freq=500 \
  --dataset.root=$OUT/cmvae_circle/dagger/round-1/aggregate --dataset.repo_id=fishbot/broad_train \
  --output_dir=$OUT/cmvae_latent_only "${TRAIN[@]}" --policy.hflip_prob=0 --policy.optimizer_lr=1e-4
ck=$OUT/cmvae_latent_only/checkpoints
fishbot-benchmark --suite=sharp --policy.path=$ck/000500/pretrained_model --policy.path=$ck/001000/pretrained_model \
  --labels='[latent_500,latent_1000]' --video=false --time_env=false --output_dir=docs/results/sharp-kinematic-outofview-latent
fishbot-benchmark --suite=val --policy.path=$ck/001000/pretrained_model '--labels=[latent_1000]' --video=false \
  --time_env=false --output_dir=docs/results/val-kinematic-outofview-latent
