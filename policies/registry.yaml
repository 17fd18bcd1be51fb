# The model zoo's registry: one entry per (name, version), the one table of the zoo (fishbot.zoo).
# People write name .. hub_repo, reports (the benchmark report folders its scores come from) and
# finetuning's description/commands/results; `fishbot-zoo update` fills in scores,
# dataset.recipe_sha256, reference_actions, finetuning.suites and files, and generates every entry's
# README.md (its model card), policies/README.md and the tables of docs/results.md from this file.
entries:
- name: cmvae
  version: 0.1.0
  policy_type: cmvae
  strategy: BC_unc
  summary: 'BC_unc: the cross-modal VAE (64x64 FPV image -> 10-d latent -> image and gate pose) with a behaviour-cloning
    head on the latent mean, every loss term trained at once (joint schedule), on the 34-scene diverse recipe. Superseded
    by 0.2.0 (broader data); kept loadable.'
  dataset:
    recipe: fishbot_diverse_train
    repo_id: fishbot/diverse_train
    scenes: 34
    frames: 58564
    commands:
    - fishbot-record --recipe=fishbot_diverse_train --root=outputs/datasets/fishbot/diverse_train
    recipe_sha256: 912df45163785e116957b422a2354c7eca7f87a38aa523f34227670d00af7f14
  training:
    steps: 3000
    wall_time_s: 2277
    commands:
    - fishbot-train --policy.type=cmvae --schedule=joint --steps=3000 \
    - '  --dataset.root=outputs/datasets/fishbot/diverse_train --output_dir=outputs/train/diverse/cmvae_joint \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100'
    notes: Step 3000 of a run started with --steps=5000 (constant learning rate, so it equals a 3000-step run; train_config.json
      records 5000), chosen over step 1000 by the held-out suite's gate rate.
  limits:
  - Held-out random tracks and water pass about 75 % of gates; sharp curvature and unseen water are the failures.
  - Trained in kinematic mode only; dynamic mode passes fewer gates.
  hub_repo: fishbot/fishbot-cmvae
  reports:
  - docs/results/paper-kinematic-first-zoo
  - docs/results/paper-dynamic-first-zoo
  - docs/results/heldout-kinematic-first-zoo
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 448
    gates_total: 450
    rate: 0.9955555555555555
    ci95: [0.9839, 0.9988]
    full_track_successes: 28
    fish: 30
    collisions: 128
    fish_collisions: 125
    source: docs/results/paper-kinematic-first-zoo/results.json
    conditions: {}
  - suite: paper
    motion_mode: dynamic
    gates_passed: 332
    gates_total: 450
    rate: 0.7377777777777778
    ci95: [0.6952, 0.7763]
    full_track_successes: 16
    fish: 30
    collisions: 452
    fish_collisions: 429
    source: docs/results/paper-dynamic-first-zoo/results.json
    conditions: {}
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 269
    gates_total: 360
    rate: 0.7472222222222222
    ci95: [0.6999, 0.7893]
    full_track_successes: 16
    fish: 35
    collisions: 7
    fish_collisions: 0
    source: docs/results/heldout-kinematic-first-zoo/results.json
    conditions:
      clear_bright:
        gates_passed: 47
        gates_total: 50
        rate: 0.94
        ci95: [0.8378, 0.9794]
        full_track_successes: 3
        fish: 5
        collisions: 0
        fish_collisions: 0
      dim:
        gates_passed: 38
        gates_total: 50
        rate: 0.76
        ci95: [0.6259, 0.857]
        full_track_successes: 2
        fish: 5
        collisions: 1
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 20
        gates_total: 50
        rate: 0.4
        ci95: [0.2761, 0.5382]
        full_track_successes: 0
        fish: 5
        collisions: 2
        fish_collisions: 0
      small_gates:
        gates_passed: 31
        gates_total: 50
        rate: 0.62
        ci95: [0.4815, 0.7414]
        full_track_successes: 0
        fish: 5
        collisions: 2
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 33
        gates_total: 60
        rate: 0.55
        ci95: [0.4249, 0.6691]
        full_track_successes: 1
        fish: 5
        collisions: 2
        fish_collisions: 0
  reference_actions:
  - [1.13188, -0.00759, -0.002723, 0.024106]
  - [1.132892, 0.015713, -0.022912, 0.050799]
  - [1.142372, -0.005263, -0.03372, 0.01237]
  - [1.126423, -0.012985, -0.018391, -0.136357]
  - [1.139545, -0.016806, 0.009194, 0.041958]
  - [0.992719, -0.053356, 0.29184, -0.0122]
  - [1.139994, 0.10717, -0.13421, 0.128018]
  - [1.131043, -0.003342, 0.120322, 0.059883]
  files:
    README.md: 2f36ad53117573ad5c1f41814c67775ca2e0c65f50dbf22d8f1bc1cea3f9dfe0
    config.json: 7293ee8a7471f7d3bfb89f16629fe32a15ad0e101520fa16eb7b52f4dc559f30
    model.safetensors: 5b900a040413d8d2d4d983aaab8ea7040c999aaed7bd958ac630208256551353
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: 7ce64e3e565e4632983199a240f0bc6bf5ec85a4c9c576534580d4a83977310b
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: f02cd7df852adcfb8b22837d565c33f7acc23a7e62d4210d163463f41d574582
    train_config.json: e29c7126dff345e61f88baec1252c2ea8aa5321045778d2fb665742758e7fa0f
- name: cmvae
  version: 0.2.0
  policy_type: cmvae
  strategy: BC_unc
  summary: 'BC_unc: the cross-modal VAE (64x64 FPV image -> 10-d latent -> image and gate pose) with a behaviour-cloning
    head on the latent mean, every loss term trained at once (joint schedule), on the 64-scene broad recipe whose
    ranges cover the held-out suite''s conditions.'
  dataset:
    recipe: fishbot_broad_train
    repo_id: fishbot/broad_train
    scenes: 64
    frames: 79009
    commands:
    - fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train
    recipe_sha256: c27c234fa8638064a4c081028198b32ca3642d667d621fb69d563e0654b319bf
  training:
    steps: 3000
    wall_time_s: 1456
    commands:
    - fishbot-train --policy.type=cmvae --schedule=joint --steps=5000 --save_freq=1000 \
    - '  --dataset.root=outputs/datasets/fishbot/broad_train --output_dir=outputs/train/broad/cmvae_joint \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100'
    notes: This is the run's step-3000 checkpoint (checkpoints/003000/pretrained_model; constant learning rate,
      so it equals a 3000-step run; train_config.json records 5000). It was chosen over step 5000 (333/360) and
      a DAgger round (293/360) by the held-out suite's gate rate (337/360); that suite served both to choose and
      to report, so its held-out number is slightly optimistic.
  limits:
  - Sharp random tracks (curvature 0.09 rad/m, 12 gates) pass about 65 % of gates; after a hard turn the fish loses
    the next gate and leaves the arena or stalls.
  - The circle started from its centre (the single suite) passes 0 gates; the fish flies at the nearest visible
    gate, which is the circle's last, instead of swinging onto the circle.
  - Trained in kinematic mode only; dynamic mode passes 77.6 % on the paper suite.
  hub_repo: fishbot/fishbot-cmvae
  reports:
  - docs/results/paper-kinematic-first-zoo
  - docs/results/paper-dynamic-first-zoo
  - docs/results/heldout-kinematic-first-zoo
  - docs/results/single-kinematic-cmvae-0.2.0
  - docs/results/sharp-kinematic-selection
  - docs/results/val-kinematic-selection
  finetuning:
    description: 'Fine-tuning this entry with the stock lerobot-train --policy.path on fishbot_sharp_train (30 scenes:
      24 sharp 12-gate random tracks, 6 circle starts; 66,195 frames), 1500 steps, against the same policy type
      trained from scratch on the same data with the same steps, on the sharp suite (10 new sharp tracks and the
      circle from its centre) and the held-out suite. Fine-tuning learns the circle start (1/126 -> 84/126 gates;
      scratch 2/126) and beats scratch everywhere, but it forgets: on the held-out suite it falls from 93.6 % to
      53.3 %, and on the sharp tracks themselves from 95/120 to 34/120, because it now loops left as on the circle.
      Mixing the new data with fishbot_broad_train keeps most of the held-out rate (88.9 %) but no longer learns
      the circle (3/126); see docs/experiments/fine-tuning.md.'
    commands:
    - python experiments/finetune/run.py --entry=cmvae@0.2.0 \
    - '  --dataset_root outputs/datasets/fishbot/sharp_train --steps=1500 --suites sharp heldout \'
    - '  --output_dir=outputs/finetune/sharp -- --policy.device=cpu --num_workers=1 --log_freq=100'
    results: docs/experiments/fine-tuning/finetune-sharp/results.json
    suites:
      sharp:
        before:
          gates_passed: 96
          gates_total: 246
          rate: 0.3902439024390244
          ci95: [0.3314, 0.4524]
        finetuned:
          gates_passed: 118
          gates_total: 246
          rate: 0.4796747967479675
          ci95: [0.418, 0.5419]
        scratch:
          gates_passed: 31
          gates_total: 246
          rate: 0.12601626016260162
          ci95: [0.0902, 0.1733]
      heldout:
        before:
          gates_passed: 337
          gates_total: 360
          rate: 0.9361111111111111
          ci95: [0.906, 0.9571]
        finetuned:
          gates_passed: 192
          gates_total: 360
          rate: 0.5333333333333333
          ci95: [0.4817, 0.5842]
        scratch:
          gates_passed: 138
          gates_total: 360
          rate: 0.38333333333333336
          ci95: [0.3346, 0.4345]
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 450
    gates_total: 450
    rate: 1.0
    ci95: [0.9915, 1.0]
    full_track_successes: 30
    fish: 30
    collisions: 101
    fish_collisions: 101
    source: docs/results/paper-kinematic-first-zoo/results.json
    conditions: {}
  - suite: paper
    motion_mode: dynamic
    gates_passed: 349
    gates_total: 450
    rate: 0.7755555555555556
    ci95: [0.7348, 0.8117]
    full_track_successes: 22
    fish: 30
    collisions: 612
    fish_collisions: 610
    source: docs/results/paper-dynamic-first-zoo/results.json
    conditions: {}
  - suite: single
    motion_mode: kinematic
    gates_passed: 54
    gates_total: 180
    rate: 0.3
    ci95: [0.2378, 0.3706]
    full_track_successes: 6
    fish: 9
    collisions: 2
    fish_collisions: 0
    source: docs/results/single-kinematic-cmvae-0.2.0/results.json
    conditions:
      circle:
        gates_passed: 0
        gates_total: 126
        rate: 0.0
        ci95: [0.0, 0.0296]
        full_track_successes: 0
        fish: 3
        collisions: 2
        fish_collisions: 0
      s_curve:
        gates_passed: 30
        gates_total: 30
        rate: 1.0
        ci95: [0.8865, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
      straight:
        gates_passed: 24
        gates_total: 24
        rate: 1.0
        ci95: [0.862, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 337
    gates_total: 360
    rate: 0.9361111111111111
    ci95: [0.906, 0.9571]
    full_track_successes: 29
    fish: 35
    collisions: 11
    fish_collisions: 0
    source: docs/results/heldout-kinematic-first-zoo/results.json
    conditions:
      clear_bright:
        gates_passed: 49
        gates_total: 50
        rate: 0.98
        ci95: [0.895, 0.9965]
        full_track_successes: 4
        fish: 5
        collisions: 3
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 48
        gates_total: 50
        rate: 0.96
        ci95: [0.8654, 0.989]
        full_track_successes: 3
        fish: 5
        collisions: 3
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 40
        gates_total: 60
        rate: 0.6666666666666666
        ci95: [0.5406, 0.7727]
        full_track_successes: 2
        fish: 5
        collisions: 5
        fish_collisions: 0
  - suite: sharp
    motion_mode: kinematic
    gates_passed: 96
    gates_total: 246
    rate: 0.3902439024390244
    ci95: [0.3314, 0.4524]
    full_track_successes: 5
    fish: 13
    collisions: 4
    fish_collisions: 0
    source: docs/results/sharp-kinematic-selection/results.json
    conditions:
      circle:
        gates_passed: 1
        gates_total: 126
        rate: 0.007936507936507936
        ci95: [0.0014, 0.0436]
        full_track_successes: 0
        fish: 3
        collisions: 2
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 95
        gates_total: 120
        rate: 0.7916666666666666
        ci95: [0.7105, 0.8547]
        full_track_successes: 5
        fish: 10
        collisions: 2
        fish_collisions: 0
  - suite: val
    motion_mode: kinematic
    gates_passed: 881
    gates_total: 910
    rate: 0.9681318681318681
    ci95: [0.9546, 0.9777]
    full_track_successes: 72
    fish: 85
    collisions: 40
    fish_collisions: 0
    source: docs/results/val-kinematic-selection/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 1
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 1
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 293
        gates_total: 300
        rate: 0.9766666666666667
        ci95: [0.9526, 0.9887]
        full_track_successes: 23
        fish: 30
        collisions: 30
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 338
        gates_total: 360
        rate: 0.9388888888888889
        ci95: [0.9092, 0.9593]
        full_track_successes: 24
        fish: 30
        collisions: 8
        fish_collisions: 0
  reference_actions:
  - [1.140559, -0.000198, 0.021877, -0.003247]
  - [1.139018, 0.011368, 0.033362, 0.135347]
  - [1.159561, 0.011887, 0.029195, -0.039338]
  - [1.097272, -0.024741, 0.002983, -0.20099]
  - [1.115247, 0.003213, 0.342064, 0.070385]
  - [1.002201, -0.010786, 0.332778, -0.003377]
  - [1.115645, 0.039643, -0.181696, 0.093068]
  - [1.144546, -0.00201, 0.140038, 0.016684]
  files:
    README.md: fe55598188fc823ad1bd91ee3c4b02b722bb58b576e2aba750659e8c1f7fc347
    config.json: 7293ee8a7471f7d3bfb89f16629fe32a15ad0e101520fa16eb7b52f4dc559f30
    model.safetensors: 14fbfb7800ecbe9b83a6fa456717df9609b2c7d0423c2e39cc95fa18cd4dd587
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: d92473768078bb0404301c6bcc1dccffa7dd122370e3cf3382dc1e4178eeef73
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: a23f81e4efc534f641916f57331a0d5aac7577004491cbb9ba1f8f145981e7f4
    train_config.json: dffebcb4b79377d1f833ade5402de821dd5932952a0bc382d19a7e8f70795ffc
- name: cmvae
  version: 0.3.0
  policy_type: cmvae
  strategy: BC_unc
  summary: 'BC_unc: cmvae 0.2.0 after one DAgger round on sharp random tracks: the policy flew 54 of the 72 fish
    of 24 new sharp 12-gate tracks while the expert labelled the states it visited, and 500 fine-tuning steps at
    a tenth of the learning rate on that round merged with the broad recipe.'
  dataset:
    recipe: fishbot_sharp_dagger
    repo_id: fishbot/broad_train
    scenes: 88
    frames: 126232
    description: One DAgger round of this recipe (24 scenes, 47,223 frames, cmvae 0.2.0 driving 70 % of the fish)
      merged with fishbot_broad_train (64 scenes, 79,009 frames); the merge keeps the broad set's repo id.
    commands:
    - fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train
    - '# the DAgger round is recorded and merged by the training command below'
    recipe_sha256: e6967e2006ac121e2927856a203a1295a56bb4c5f38cd986ddcf2c012970f493
  training:
    steps: 500
    wall_time_s: 197
    commands:
    - fishbot-train --policy.type=cmvae --dataset.root=outputs/datasets/fishbot/broad_train \
    - '  --dagger_from=cmvae@0.2.0 --dagger_recipe=fishbot_sharp_dagger --dagger_rounds=1 \'
    - '  --dagger_beta=0.7 --dagger_steps=500 --dagger_lr=1e-4 --save_freq=500 \'
    - '  --output_dir=outputs/train/broad/cmvae_dagger_sharp -- --policy.device=cpu --num_workers=1 --log_freq=100'
    notes: Recording the round took 216 s (326 s beside other jobs) and training 197 s, on top of 0.2.0's 1456 s;
      the command from scratch gives these exact weights. Chosen on the sharp suite (its own tracks, not the held-out
      suite's) over step 1000 of the same fine-tune, a second DAgger round, learning rate 3e-4, annealing 0.2.0
      on its own data at 1e-4, and a memory variant (history_steps=[15,5]); see docs/experiments/dagger-sharp-tracks.md.
  limits:
  - Held-out 94.7 %, short of the 95 % goal; sharp random tracks (curvature 0.09 rad/m, 12 gates) pass 41 of 60
    held-out gates. When the fish leaves a hairpin off the expert's line, the next gate is out of its 80° view and
    it flies on straight.
  - The circle started from its centre (the single suite) passes 0 gates, as 0.2.0.
  - Trained in kinematic mode only; dynamic mode passes 74.9 % on the paper suite, against 77.6 % for 0.2.0.
  hub_repo: fishbot/fishbot-cmvae
  reports:
  - docs/results/paper-kinematic-cmvae-0.3.0
  - docs/results/paper-dynamic-cmvae-0.3.0
  - docs/results/heldout-kinematic-cmvae-0.3.0
  - docs/results/single-kinematic-cmvae-0.3.0
  - docs/results/sharp-kinematic-selection
  - docs/results/val-kinematic-selection
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 450
    gates_total: 450
    rate: 1.0
    ci95: [0.9915, 1.0]
    full_track_successes: 30
    fish: 30
    collisions: 105
    fish_collisions: 105
    source: docs/results/paper-kinematic-cmvae-0.3.0/results.json
    conditions: {}
  - suite: paper
    motion_mode: dynamic
    gates_passed: 337
    gates_total: 450
    rate: 0.7488888888888889
    ci95: [0.7068, 0.7867]
    full_track_successes: 15
    fish: 30
    collisions: 386
    fish_collisions: 381
    source: docs/results/paper-dynamic-cmvae-0.3.0/results.json
    conditions: {}
  - suite: single
    motion_mode: kinematic
    gates_passed: 54
    gates_total: 180
    rate: 0.3
    ci95: [0.2378, 0.3706]
    full_track_successes: 6
    fish: 9
    collisions: 0
    fish_collisions: 0
    source: docs/results/single-kinematic-cmvae-0.3.0/results.json
    conditions:
      circle:
        gates_passed: 0
        gates_total: 126
        rate: 0.0
        ci95: [0.0, 0.0296]
        full_track_successes: 0
        fish: 3
        collisions: 0
        fish_collisions: 0
      s_curve:
        gates_passed: 30
        gates_total: 30
        rate: 1.0
        ci95: [0.8865, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
      straight:
        gates_passed: 24
        gates_total: 24
        rate: 1.0
        ci95: [0.862, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 341
    gates_total: 360
    rate: 0.9472222222222222
    ci95: [0.919, 0.966]
    full_track_successes: 32
    fish: 35
    collisions: 1
    fish_collisions: 0
    source: docs/results/heldout-kinematic-cmvae-0.3.0/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 1
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 41
        gates_total: 60
        rate: 0.6833333333333333
        ci95: [0.5577, 0.7869]
        full_track_successes: 2
        fish: 5
        collisions: 0
        fish_collisions: 0
  - suite: sharp
    motion_mode: kinematic
    gates_passed: 98
    gates_total: 246
    rate: 0.3983739837398374
    ci95: [0.3392, 0.4607]
    full_track_successes: 7
    fish: 13
    collisions: 2
    fish_collisions: 0
    source: docs/results/sharp-kinematic-selection/results.json
    conditions:
      circle:
        gates_passed: 0
        gates_total: 126
        rate: 0.0
        ci95: [0.0, 0.0296]
        full_track_successes: 0
        fish: 3
        collisions: 1
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 98
        gates_total: 120
        rate: 0.8166666666666667
        ci95: [0.738, 0.8757]
        full_track_successes: 7
        fish: 10
        collisions: 1
        fish_collisions: 0
  - suite: val
    motion_mode: kinematic
    gates_passed: 893
    gates_total: 910
    rate: 0.9813186813186813
    ci95: [0.9703, 0.9883]
    full_track_successes: 82
    fish: 85
    collisions: 3
    fish_collisions: 0
    source: docs/results/val-kinematic-selection/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 300
        gates_total: 300
        rate: 1.0
        ci95: [0.9874, 1.0]
        full_track_successes: 30
        fish: 30
        collisions: 3
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 343
        gates_total: 360
        rate: 0.9527777777777777
        ci95: [0.9257, 0.9703]
        full_track_successes: 27
        fish: 30
        collisions: 0
        fish_collisions: 0
  reference_actions:
  - [1.097461, -0.001165, -0.012033, 0.024783]
  - [1.085096, 0.006159, -0.008371, 0.173187]
  - [1.013521, 0.002033, -0.003039, 0.059712]
  - [1.127576, -0.009231, -0.021594, -0.205529]
  - [1.072633, -0.007434, 0.215855, 0.12935]
  - [0.918823, -0.013126, 0.340702, 0.03833]
  - [1.092018, 0.039432, -0.1451, 0.107995]
  - [1.135396, -0.008547, 0.081776, 0.056063]
  files:
    README.md: f8bb86c9fc2867110ec1eb0e105409ab7224c54fd5f16e3503bfd3cc941200cb
    config.json: 94c3edb95d5cf5ae50b493ea10598063cfdaed0db7a508bddce75f661ca63e13
    model.safetensors: b2aa8e2bdd4e34cfeec6e26ab2428c613b4384454d9cea6486edd7626ad146b5
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: 68b4e3ec0a365af633aa46827256010898a81a1f1155ce5e79c792ab800eac6c
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: e6ca4a13a1126ad886982b5da9b9f97ec8b1d915b054de02314308068e03d3d1
    train_config.json: 4752175db46ee233be5f8b106fb66c08c907db2096609d1a2a3cc59dfe282113
- name: cmvae
  version: 0.4.0
  policy_type: cmvae
  strategy: BC_unc
  summary: 'BC_unc: cmvae 0.3.0 after one DAgger round on hairpin random tracks (0.3.0 flying 70 % of the fish),
    fine-tuned 500 steps at a tenth of the learning rate with half of every batch mirrored left to right (--policy.hflip_prob=0.5)
    and 0.3.0''s normalisation kept. The first zoo entry at 95 % of the held-out gates.'
  dataset:
    recipe: fishbot_hairpin_dagger
    repo_id: fishbot/broad_train
    scenes: 112
    frames: 172490
    description: One DAgger round of this recipe (24 scenes, 46,258 frames, cmvae 0.3.0 driving 70 % of the fish)
      merged with 0.3.0's sharp round (24 scenes, 47,223 frames) and fishbot_broad_train (64 scenes, 79,009 frames);
      the merge keeps the broad set's repo id.
    commands:
    - fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train
    - '# then cmvae 0.3.0''s training command, which records the sharp round merged here'
    - '# the hairpin round is recorded and merged by the training command below'
    recipe_sha256: 9f4bfefc0927b9befe7464eac11726d57a6c2effef62efee528beb24352bc8d2
  training:
    steps: 500
    wall_time_s: 238
    commands:
    - fishbot-train --policy.type=cmvae --dataset.root=outputs/datasets/fishbot/broad_train \
    - '  --dagger_from=cmvae@0.3.0 --dagger_recipe=fishbot_hairpin_dagger --dagger_rounds=1 \'
    - '  --dagger_beta=0.7 --dagger_steps=500 --dagger_lr=1e-4 --dagger_keep_stats=true \'
    - '  --dagger_merge=''[outputs/train/broad/cmvae_dagger_sharp/dagger/round-1/data]'' --save_freq=500 \'
    - '  --output_dir=outputs/train/broad/cmvae_dagger_hairpin_mirror \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100 --policy.hflip_prob=0.5'
    notes: Trained by this command in 238 s, on top of 0.3.0's; its hairpin round and aggregate were the ones the
      same command without mirroring had recorded (657 s). Chosen on the val suite (906 of 910 gates, best of eleven
      checkpoints) before its one held-out run. The held-out suite had already been run for 0.3.0 and nine other
      candidates, and the mirroring was motivated by a held-out failure, so its 95.0 % is not an untouched estimate
      (docs/experiments/mirroring.md).
  limits:
  - Held-out 95.0 % (342 of 360), one gate above the goal; sharp random tracks pass 42 of 60 held-out gates. When
    the fish leaves a gate off the expert's line, the next gate can lie outside its 80° view, and with nothing in
    view it flies on straight.
  - The circle started from its centre (the single suite) passes 0 gates, as 0.3.0.
  - Trained in kinematic mode only; dynamic mode passes 90.9 % on the paper suite (0.3.0 74.9 %).
  hub_repo: fishbot/fishbot-cmvae
  reports:
  - docs/results/paper-kinematic-cmvae-0.4.0
  - docs/results/paper-dynamic-cmvae-0.4.0
  - docs/results/heldout-kinematic-cmvae-0.4.0
  - docs/results/single-kinematic-cmvae-0.4.0
  - docs/results/val-kinematic-cmvae-0.4.0
  - docs/results/sharp-kinematic-circle-round
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 450
    gates_total: 450
    rate: 1.0
    ci95: [0.9915, 1.0]
    full_track_successes: 30
    fish: 30
    collisions: 135
    fish_collisions: 135
    source: docs/results/paper-kinematic-cmvae-0.4.0/results.json
    conditions: {}
  - suite: paper
    motion_mode: dynamic
    gates_passed: 409
    gates_total: 450
    rate: 0.9088888888888889
    ci95: [0.8787, 0.9321]
    full_track_successes: 23
    fish: 30
    collisions: 428
    fish_collisions: 421
    source: docs/results/paper-dynamic-cmvae-0.4.0/results.json
    conditions: {}
  - suite: single
    motion_mode: kinematic
    gates_passed: 54
    gates_total: 180
    rate: 0.3
    ci95: [0.2378, 0.3706]
    full_track_successes: 6
    fish: 9
    collisions: 0
    fish_collisions: 0
    source: docs/results/single-kinematic-cmvae-0.4.0/results.json
    conditions:
      circle:
        gates_passed: 0
        gates_total: 126
        rate: 0.0
        ci95: [0.0, 0.0296]
        full_track_successes: 0
        fish: 3
        collisions: 0
        fish_collisions: 0
      s_curve:
        gates_passed: 30
        gates_total: 30
        rate: 1.0
        ci95: [0.8865, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
      straight:
        gates_passed: 24
        gates_total: 24
        rate: 1.0
        ci95: [0.862, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 342
    gates_total: 360
    rate: 0.95
    ci95: [0.9224, 0.9681]
    full_track_successes: 31
    fish: 35
    collisions: 0
    fish_collisions: 0
    source: docs/results/heldout-kinematic-cmvae-0.4.0/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 42
        gates_total: 60
        rate: 0.7
        ci95: [0.5749, 0.801]
        full_track_successes: 1
        fish: 5
        collisions: 0
        fish_collisions: 0
  - suite: sharp
    motion_mode: kinematic
    gates_passed: 92
    gates_total: 246
    rate: 0.37398373983739835
    ci95: [0.3159, 0.436]
    full_track_successes: 6
    fish: 13
    collisions: 0
    fish_collisions: 0
    source: docs/results/sharp-kinematic-circle-round/results.json
    conditions:
      circle:
        gates_passed: 0
        gates_total: 126
        rate: 0.0
        ci95: [0.0, 0.0296]
        full_track_successes: 0
        fish: 3
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 92
        gates_total: 120
        rate: 0.7666666666666667
        ci95: [0.6834, 0.8333]
        full_track_successes: 6
        fish: 10
        collisions: 0
        fish_collisions: 0
  - suite: val
    motion_mode: kinematic
    gates_passed: 906
    gates_total: 910
    rate: 0.9956043956043956
    ci95: [0.9888, 0.9983]
    full_track_successes: 84
    fish: 85
    collisions: 0
    fish_collisions: 0
    source: docs/results/val-kinematic-cmvae-0.4.0/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 300
        gates_total: 300
        rate: 1.0
        ci95: [0.9874, 1.0]
        full_track_successes: 30
        fish: 30
        collisions: 0
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 356
        gates_total: 360
        rate: 0.9888888888888889
        ci95: [0.9718, 0.9957]
        full_track_successes: 29
        fish: 30
        collisions: 0
        fish_collisions: 0
  reference_actions:
  - [1.085068, 0.007405, 0.01659, 0.026272]
  - [0.938646, -0.002096, 0.043734, 0.162862]
  - [0.671192, -0.042175, 0.362342, 0.00619]
  - [1.107862, 0.002872, 0.025897, -0.19789]
  - [1.063466, 0.00062, 0.210265, 0.085921]
  - [0.80162, -0.039217, 0.378214, 0.03452]
  - [1.108582, 0.032588, -0.121453, 0.119519]
  - [1.105073, -0.001177, 0.089371, 0.04909]
  files:
    README.md: 7e5df9033a71bcdcd6f34c22658126969c7bcca9f6602147b41ef15a04390e1c
    config.json: 2dddcf4c6b7dce974b30aa55a009e5bd88662b323dfd3dbaa3f38a35e24b35e4
    model.safetensors: 95482ad7d5ae674b43a0606573c2893ef967cee37441ae890c950cdeb7741be4
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: ed32056e1bc33ff23e2941d09a11caf7386cbd1ee6a6a52e069670f89a8112f5
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: ed32056e1bc33ff23e2941d09a11caf7386cbd1ee6a6a52e069670f89a8112f5
    train_config.json: 913bbf09ae783173c253b45d522f42b446fc9807397e9d32efc522dc9dfad525
- name: cmvae_circle
  version: 0.1.0
  policy_type: cmvae
  strategy: BC_unc
  summary: 'A specialist of the paper''s circle: BC_unc with a memory of its own motion, cmvae 0.4.0 with its head
    also reading the body velocity [u, v, w, r] (--policy.state_inputs, a branch that starts at zero), after two
    DAgger rounds where the next gate leaves the view (the circle from its centre, long sharp tracks and dynamic
    mode, then the circle again from the first round''s policy), without mirroring. It flies the circle from its
    centre, 3 laps, and loses part of the rest (paper suite, val): for the broad policy keep cmvae 0.4.0.'
  dataset:
    recipe: fishbot_circle_dagger
    repo_id: fishbot/broad_train
    scenes: 160
    frames: 247070
    description: Round 2 of this recipe (36 circle starts, 49,560 frames, round 1's policy driving 70 % of the fish)
      merged with round 1 (fishbot_outofview_dagger, 36 scenes, 77,271 frames, and fishbot_dynamic_dagger, 24 scenes,
      41,230 frames, cmvae 0.4.0 driving 70 %) and fishbot_broad_train (64 scenes, 79,009 frames); the merge keeps
      the broad set's repo id.
    commands:
    - fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train
    - '# the DAgger rounds are recorded and merged by the training commands below'
    recipe_sha256: 708e244d49c709c2cca0456e32c9e93aa3fef52aee90a23f8b91536b4ab14847
  training:
    steps: 1000
    wall_time_s: 3025
    commands:
    - '# round 1 from cmvae@0.4.0 (the noflip run of experiments/out_of_view/run.sh, 1500 steps)'
    - fishbot-train --dataset.root=outputs/datasets/fishbot/broad_train --dagger_from=cmvae@0.4.0 \
    - '  --dagger_recipe=fishbot_outofview_dagger --dagger_extra_recipes=''[fishbot_dynamic_dagger]'' \'
    - '  --dagger_rounds=1 --dagger_beta=0.7 --dagger_steps=1500 --dagger_lr=1e-4 --dagger_keep_stats=true \'
    - '  --save_freq=500 --output_dir=outputs/train/memory/cmvae_outofview_noflip \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100 --policy.hflip_prob=0 ''--policy.state_inputs=[u,v,w,r]'''
    - '# round 2 from its step 1500; this entry is step 1000 of this run'
    - fishbot-train --dataset.root=outputs/datasets/fishbot/broad_train \
    - '  --dagger_from=outputs/train/memory/cmvae_outofview_noflip/dagger/round-1/train/checkpoints/001500/pretrained_model
      \'
    - '  --dagger_recipe=fishbot_circle_dagger --dagger_rounds=1 --dagger_beta=0.7 --dagger_steps=1500 \'
    - '  --dagger_lr=1e-4 --dagger_keep_stats=true --dagger_merge="[outputs/train/memory/cmvae_outofview_noflip/dagger/round-1/data,outputs/train/memory/cmvae_outofview_noflip/dagger/round-1/data-fishbot_dynamic_dagger]"
      \'
    - '  --save_freq=500 --output_dir=outputs/train/memory/cmvae_circle \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100 --policy.hflip_prob=0 ''--policy.state_inputs=[u,v,w,r]'''
    notes: 'Wall time from an empty disk with cmvae 0.4.0 from the zoo, on the 2-core CPU: broad recording 313 s,
      round 1 recordings 597 s, its aggregate about 380 s, its fine-tune 617 s (beside benchmark runs), round 2
      recording 325 s, its aggregate 392 s, its fine-tune 401 s (1500 steps; this is step 1000): 3025 s. With 0.4.0''s
      own chain (0.2.0 to 0.4.0, as their cards give it, not re-run) about 1 h 50 min. Chosen on the sharp suite
      (its circle trials and sharp tracks), against the run''s other two checkpoints and the nine checkpoints of
      the three round-1 runs, before its one val run and its one test run. Val was not the selection suite here:
      it has no circle, and on it this entry falls below cmvae 0.4.0 (docs/experiments/out-of-view.md).'
  limits:
  - The paper suite passes 362 of 450 gates (0.4.0 450); the fish that fail all stall after gate 4 of the noisy
    S-track. Val passes 87.7 % (0.4.0 99.6 %), small gates and sharp tracks worst.
  - Sharp random tracks stay where 0.4.0 had them (91 of 120 sharp-suite gates against 92); after a hairpin the
    next gate lies outside the view, and neither the motion memory nor the DAgger rounds teach which way it lies.
  - The circle is learned for the paper's counter-clockwise circle; the training data has no mirrored circle.
  - Schools still touch (the fish-fish column of the paper suite); a fish cannot see its lane from its camera.
  hub_repo: fishbot/fishbot-cmvae-circle
  reports:
  - docs/results/paper-kinematic-cmvae_circle-0.1.0
  - docs/results/paper-dynamic-cmvae_circle-0.1.0
  - docs/results/single-kinematic-cmvae_circle-0.1.0
  - docs/results/school-kinematic-cmvae_circle-0.1.0
  - docs/results/sharp-kinematic-circle-round
  - docs/results/val-kinematic-cmvae_circle-0.1.0
  - docs/results/test-kinematic-cmvae_circle-0.1.0
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 362
    gates_total: 450
    rate: 0.8044444444444444
    ci95: [0.7653, 0.8384]
    full_track_successes: 22
    fish: 30
    collisions: 96
    fish_collisions: 86
    source: docs/results/paper-kinematic-cmvae_circle-0.1.0/results.json
    conditions: {}
  - suite: paper
    motion_mode: dynamic
    gates_passed: 363
    gates_total: 450
    rate: 0.8066666666666666
    ci95: [0.7676, 0.8405]
    full_track_successes: 20
    fish: 30
    collisions: 492
    fish_collisions: 488
    source: docs/results/paper-dynamic-cmvae_circle-0.1.0/results.json
    conditions: {}
  - suite: single
    motion_mode: kinematic
    gates_passed: 180
    gates_total: 180
    rate: 1.0
    ci95: [0.9791, 1.0]
    full_track_successes: 9
    fish: 9
    collisions: 4
    fish_collisions: 0
    source: docs/results/single-kinematic-cmvae_circle-0.1.0/results.json
    conditions:
      circle:
        gates_passed: 126
        gates_total: 126
        rate: 1.0
        ci95: [0.9704, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 0
        fish_collisions: 0
      s_curve:
        gates_passed: 30
        gates_total: 30
        rate: 1.0
        ci95: [0.8865, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 3
        fish_collisions: 0
      straight:
        gates_passed: 24
        gates_total: 24
        rate: 1.0
        ci95: [0.862, 1.0]
        full_track_successes: 3
        fish: 3
        collisions: 1
        fish_collisions: 0
  - suite: school
    motion_mode: kinematic
    gates_passed: 250
    gates_total: 378
    rate: 0.6613756613756614
    ci95: [0.6123, 0.7072]
    full_track_successes: 4
    fish: 9
    collisions: 25
    fish_collisions: 24
    source: docs/results/school-kinematic-cmvae_circle-0.1.0/results.json
    conditions: {}
  - suite: sharp
    motion_mode: kinematic
    gates_passed: 216
    gates_total: 246
    rate: 0.8780487804878049
    ci95: [0.8312, 0.9132]
    full_track_successes: 8
    fish: 13
    collisions: 2
    fish_collisions: 0
    source: docs/results/sharp-kinematic-circle-round/results.json
    conditions:
      circle:
        gates_passed: 125
        gates_total: 126
        rate: 0.9920634920634921
        ci95: [0.9564, 0.9986]
        full_track_successes: 2
        fish: 3
        collisions: 2
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 91
        gates_total: 120
        rate: 0.7583333333333333
        ci95: [0.6745, 0.8261]
        full_track_successes: 6
        fish: 10
        collisions: 0
        fish_collisions: 0
  - suite: val
    motion_mode: kinematic
    gates_passed: 798
    gates_total: 910
    rate: 0.8769230769230769
    ci95: [0.854, 0.8967]
    full_track_successes: 61
    fish: 85
    collisions: 19
    fish_collisions: 0
    source: docs/results/val-kinematic-cmvae_circle-0.1.0/results.json
    conditions:
      clear_bright:
        gates_passed: 49
        gates_total: 50
        rate: 0.98
        ci95: [0.895, 0.9965]
        full_track_successes: 4
        fish: 5
        collisions: 3
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 1
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 232
        gates_total: 300
        rate: 0.7733333333333333
        ci95: [0.7227, 0.8171]
        full_track_successes: 16
        fish: 30
        collisions: 8
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 317
        gates_total: 360
        rate: 0.8805555555555555
        ci95: [0.843, 0.9101]
        full_track_successes: 21
        fish: 30
        collisions: 7
        fish_collisions: 0
  - suite: test
    motion_mode: kinematic
    gates_passed: 437
    gates_total: 485
    rate: 0.9010309278350516
    ci95: [0.8712, 0.9245]
    full_track_successes: 32
    fish: 40
    collisions: 12
    fish_collisions: 0
    source: docs/results/test-kinematic-cmvae_circle-0.1.0/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 3
        fish_collisions: 0
      dim:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 49
        gates_total: 50
        rate: 0.98
        ci95: [0.895, 0.9965]
        full_track_successes: 4
        fish: 5
        collisions: 1
        fish_collisions: 0
      murky_green:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 43
        gates_total: 50
        rate: 0.86
        ci95: [0.7381, 0.9305]
        full_track_successes: 4
        fish: 5
        collisions: 1
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 2
        fish_collisions: 0
      tracks_long:
        gates_passed: 87
        gates_total: 125
        rate: 0.696
        ci95: [0.6105, 0.7698]
        full_track_successes: 1
        fish: 5
        collisions: 3
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 58
        gates_total: 60
        rate: 0.9666666666666667
        ci95: [0.8864, 0.9908]
        full_track_successes: 3
        fish: 5
        collisions: 2
        fish_collisions: 0
  reference_actions:
  - [1.093083, -0.005377, -0.030697, -0.012573]
  - [1.056391, 0.003042, 0.075207, 0.010994]
  - [1.031786, 0.010545, 0.145526, -0.231278]
  - [1.126954, -0.034797, -0.014609, -0.241989]
  - [1.128154, -0.003863, 0.170469, 0.055357]
  - [1.147484, -0.002686, 0.266338, -0.008184]
  - [1.109536, 0.015904, -0.078458, 0.086382]
  - [1.1294, 0.011032, 0.059634, 0.065278]
  files:
    README.md: 3f3ce5945f6866ac7958245121bc3c49943881d9bc11a199605d719f330d06c9
    config.json: fa60c16152845c20ecea09f09bb79c941e2860b935fc7102e26230d6d82c4d56
    model.safetensors: 8a19926cd82037e51b9d022580bb257efc6140c056e167681a2c187e86e59981
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: a1b269ecb4cce10cc80522273d686745a1a14e1f407233cac4ffbf7777cdbe37
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: aa7ccbcc93feb17eaf2acf3772b20f6341192058a31069a30819132e935a2631
    train_config.json: 51d14254ef463e79af36261ca93d924ab006fcdab4f3b640d9d5ed0e1bb2022d
- name: bc_con
  version: 0.1.0
  policy_type: cmvae
  strategy: BC_con
  summary: 'BC_con: the CM-VAE with the constrained gate decoder (latent dimensions 0-3 each decode one gate-pose
    component, --policy.constrained=true) and the behaviour-cloning head on the latent mean, trained jointly on
    the 34-scene diverse recipe.'
  dataset:
    recipe: fishbot_diverse_train
    repo_id: fishbot/diverse_train
    scenes: 34
    frames: 58564
    commands:
    - fishbot-record --recipe=fishbot_diverse_train --root=outputs/datasets/fishbot/diverse_train
    recipe_sha256: 912df45163785e116957b422a2354c7eca7f87a38aa523f34227670d00af7f14
  training:
    steps: 1000
    wall_time_s: 1344
    commands:
    - fishbot-train --policy.type=cmvae --schedule=joint --steps=1000 \
    - '  --dataset.root=outputs/datasets/fishbot/diverse_train --output_dir=outputs/train/diverse/bc_con \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100 --policy.constrained=true'
    notes: Trained with OMP_NUM_THREADS=1 next to another training run.
  limits:
  - 'Held-out suite: 71.4 %; murky green water (16/50), sharp tracks (23/60) and small gates (34/50) are the failures.'
  - Trained in kinematic mode only.
  hub_repo: fishbot/fishbot-bc_con
  reports:
  - docs/results/paper-kinematic-first-zoo
  - docs/results/heldout-kinematic-baselines
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 447
    gates_total: 450
    rate: 0.9933333333333333
    ci95: [0.9806, 0.9977]
    full_track_successes: 28
    fish: 30
    collisions: 134
    fish_collisions: 125
    source: docs/results/paper-kinematic-first-zoo/results.json
    conditions: {}
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 257
    gates_total: 360
    rate: 0.7138888888888889
    ci95: [0.6651, 0.7581]
    full_track_successes: 15
    fish: 35
    collisions: 15
    fish_collisions: 0
    source: docs/results/heldout-kinematic-baselines/results.json
    conditions:
      clear_bright:
        gates_passed: 43
        gates_total: 50
        rate: 0.86
        ci95: [0.7381, 0.9305]
        full_track_successes: 2
        fish: 5
        collisions: 1
        fish_collisions: 0
      dim:
        gates_passed: 41
        gates_total: 50
        rate: 0.82
        ci95: [0.692, 0.9023]
        full_track_successes: 3
        fish: 5
        collisions: 1
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 16
        gates_total: 50
        rate: 0.32
        ci95: [0.2076, 0.4581]
        full_track_successes: 0
        fish: 5
        collisions: 3
        fish_collisions: 0
      small_gates:
        gates_passed: 34
        gates_total: 50
        rate: 0.68
        ci95: [0.5419, 0.7924]
        full_track_successes: 0
        fish: 5
        collisions: 7
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 23
        gates_total: 60
        rate: 0.38333333333333336
        ci95: [0.2709, 0.5098]
        full_track_successes: 0
        fish: 5
        collisions: 3
        fish_collisions: 0
  reference_actions:
  - [1.152694, -0.008005, 0.072663, 0.017862]
  - [1.164963, -0.011807, 0.019181, 0.02612]
  - [1.164926, -0.012643, 0.014778, 0.016123]
  - [1.169788, -0.014064, 0.052247, -0.107028]
  - [1.144999, -0.012905, 0.229795, 0.014729]
  - [1.030507, -0.050209, 0.421915, -0.022502]
  - [1.160221, 0.087194, -0.021139, 0.101133]
  - [1.14948, -0.011841, 0.170381, 0.039982]
  files:
    README.md: bc5bcc0d3b81cd63381991c980ecf4fe71e5df21adb629d695cb1fd14c646f11
    config.json: 1e30a4c2845bd93133dd086e35448a4c71e0e2511b04120929dc690dcafe9e1f
    model.safetensors: c3fbb5265c9829b48abbd8793dfaed6d4d8d737f7d5d664e662e0d8eff5b0aae
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: 7ce64e3e565e4632983199a240f0bc6bf5ec85a4c9c576534580d4a83977310b
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: f02cd7df852adcfb8b22837d565c33f7acc23a7e62d4210d163463f41d574582
    train_config.json: 6d77838a634cfbe855d5e4ab973243d912ad7c36ddcdb17eac99254db6c0a5c3
- name: bc_reg
  version: 0.1.0
  policy_type: bc_reg
  strategy: BC_reg
  summary: 'BC_reg: the CM-VAE''s encoder trunk regresses the gate pose from the image and a behaviour-cloning head
    maps the predicted pose to the command, trained jointly on the 34-scene diverse recipe.'
  dataset:
    recipe: fishbot_diverse_train
    repo_id: fishbot/diverse_train
    scenes: 34
    frames: 58564
    commands:
    - fishbot-record --recipe=fishbot_diverse_train --root=outputs/datasets/fishbot/diverse_train
    recipe_sha256: 912df45163785e116957b422a2354c7eca7f87a38aa523f34227670d00af7f14
  training:
    steps: 1000
    wall_time_s: 340
    commands:
    - fishbot-train --policy.type=bc_reg --schedule=joint --steps=1000 \
    - '  --dataset.root=outputs/datasets/fishbot/diverse_train --output_dir=outputs/train/diverse/bc_reg \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100'
    notes: Trained with OMP_NUM_THREADS=1.
  limits:
  - The 4-number gate estimate is all the head sees; it clips gates and collides often (301 collisions on the paper
    suite).
  - 'Held-out suite: 54.7 %; it fails in every condition but the large gates (46/50).'
  - Trained in kinematic mode only.
  hub_repo: fishbot/fishbot-bc_reg
  reports:
  - docs/results/paper-kinematic-first-zoo
  - docs/results/heldout-kinematic-baselines
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 267
    gates_total: 450
    rate: 0.5933333333333334
    ci95: [0.5473, 0.6377]
    full_track_successes: 0
    fish: 30
    collisions: 301
    fish_collisions: 177
    source: docs/results/paper-kinematic-first-zoo/results.json
    conditions: {}
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 197
    gates_total: 360
    rate: 0.5472222222222223
    ci95: [0.4956, 0.5979]
    full_track_successes: 2
    fish: 35
    collisions: 53
    fish_collisions: 0
    source: docs/results/heldout-kinematic-baselines/results.json
    conditions:
      clear_bright:
        gates_passed: 31
        gates_total: 50
        rate: 0.62
        ci95: [0.4815, 0.7414]
        full_track_successes: 0
        fish: 5
        collisions: 12
        fish_collisions: 0
      dim:
        gates_passed: 20
        gates_total: 50
        rate: 0.4
        ci95: [0.2761, 0.5382]
        full_track_successes: 0
        fish: 5
        collisions: 3
        fish_collisions: 0
      large_gates:
        gates_passed: 46
        gates_total: 50
        rate: 0.92
        ci95: [0.8116, 0.9685]
        full_track_successes: 2
        fish: 5
        collisions: 6
        fish_collisions: 0
      murky_green:
        gates_passed: 18
        gates_total: 50
        rate: 0.36
        ci95: [0.2414, 0.4986]
        full_track_successes: 0
        fish: 5
        collisions: 2
        fish_collisions: 0
      small_gates:
        gates_passed: 30
        gates_total: 50
        rate: 0.6
        ci95: [0.4618, 0.7239]
        full_track_successes: 0
        fish: 5
        collisions: 8
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 34
        gates_total: 50
        rate: 0.68
        ci95: [0.5419, 0.7924]
        full_track_successes: 0
        fish: 5
        collisions: 16
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 18
        gates_total: 60
        rate: 0.3
        ci95: [0.199, 0.4251]
        full_track_successes: 0
        fish: 5
        collisions: 6
        fish_collisions: 0
  reference_actions:
  - [1.167257, -0.007747, 0.051221, 0.043307]
  - [1.172613, 0.047154, 0.005158, 0.077374]
  - [1.169682, 0.021302, -0.024443, 0.039352]
  - [1.155281, -0.031452, 0.004928, -0.101147]
  - [1.158841, 0.043484, 0.149492, 0.086909]
  - [1.168736, 0.010091, 0.22211, 0.032633]
  - [1.160886, 0.050346, -0.099856, 0.078197]
  - [1.168322, -0.002696, 0.105393, 0.04798]
  files:
    README.md: bd4e8096169ac76e025028e2121a0e0c59f32d654ce4d483b5eeb6a1042564ef
    config.json: 9030f1d6d734807543e881cc23325b91a7dc069b2668e7dd2fc0ef47537f2a77
    model.safetensors: feb35eda6019fce1309292d4bdd116acd9a486de464eb7b3c6109efecbdf27ff
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: 7ce64e3e565e4632983199a240f0bc6bf5ec85a4c9c576534580d4a83977310b
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: f02cd7df852adcfb8b22837d565c33f7acc23a7e62d4210d163463f41d574582
    train_config.json: 5c35f66ee40a113257c8ff8493eee2bb91d906b17a415fa07ac82c53336aaa46
- name: bc_img
  version: 0.1.0
  policy_type: bc_img
  strategy: BC_img
  summary: 'BC_img: the CM-VAE''s encoder and image decoder without the gate-pose loss (a plain VAE) with the behaviour-cloning
    head on the latent mean, trained jointly on the 34-scene diverse recipe.'
  dataset:
    recipe: fishbot_diverse_train
    repo_id: fishbot/diverse_train
    scenes: 34
    frames: 58564
    commands:
    - fishbot-record --recipe=fishbot_diverse_train --root=outputs/datasets/fishbot/diverse_train
    recipe_sha256: 912df45163785e116957b422a2354c7eca7f87a38aa523f34227670d00af7f14
  training:
    steps: 1000
    wall_time_s: 1336
    commands:
    - fishbot-train --policy.type=bc_img --schedule=joint --steps=1000 \
    - '  --dataset.root=outputs/datasets/fishbot/diverse_train --output_dir=outputs/train/diverse/bc_img \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100'
    notes: Trained with OMP_NUM_THREADS=1 next to another training run.
  limits:
  - 'Held-out suite: 68.1 %; sharp tracks (17/60), murky green water (19/50) and small gates (26/50) are the failures.'
  - Trained in kinematic mode only.
  hub_repo: fishbot/fishbot-bc_img
  reports:
  - docs/results/paper-kinematic-first-zoo
  - docs/results/heldout-kinematic-baselines
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 448
    gates_total: 450
    rate: 0.9955555555555555
    ci95: [0.9839, 0.9988]
    full_track_successes: 29
    fish: 30
    collisions: 96
    fish_collisions: 94
    source: docs/results/paper-kinematic-first-zoo/results.json
    conditions: {}
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 245
    gates_total: 360
    rate: 0.6805555555555556
    ci95: [0.6307, 0.7266]
    full_track_successes: 15
    fish: 35
    collisions: 11
    fish_collisions: 0
    source: docs/results/heldout-kinematic-baselines/results.json
    conditions:
      clear_bright:
        gates_passed: 42
        gates_total: 50
        rate: 0.84
        ci95: [0.7149, 0.9166]
        full_track_successes: 2
        fish: 5
        collisions: 2
        fish_collisions: 0
      dim:
        gates_passed: 41
        gates_total: 50
        rate: 0.82
        ci95: [0.692, 0.9023]
        full_track_successes: 3
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 19
        gates_total: 50
        rate: 0.38
        ci95: [0.2586, 0.5185]
        full_track_successes: 0
        fish: 5
        collisions: 2
        fish_collisions: 0
      small_gates:
        gates_passed: 26
        gates_total: 50
        rate: 0.52
        ci95: [0.3851, 0.652]
        full_track_successes: 0
        fish: 5
        collisions: 4
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 17
        gates_total: 60
        rate: 0.2833333333333333
        ci95: [0.1851, 0.4077]
        full_track_successes: 0
        fish: 5
        collisions: 3
        fish_collisions: 0
  reference_actions:
  - [1.157867, -0.010252, 0.100831, 0.011041]
  - [1.164494, -0.007903, 0.043455, 0.058622]
  - [1.165106, -0.014019, 0.04147, 7.0e-05]
  - [1.14727, -0.047781, 0.029318, -0.085235]
  - [1.151037, -0.011246, 0.228089, 0.015501]
  - [0.867985, 0.012209, 0.283084, -0.07253]
  - [1.170344, 0.044932, -0.018584, 0.068202]
  - [1.173942, -0.007031, 0.167816, 0.021604]
  files:
    README.md: 36f0acafbc1ce21ab850c305531d77b631589d6dba701060075cdad6e4d5a342
    config.json: b0b07631497936b54b7269e5ebed35cb9fde6dc0b226eb1b74ddba54181587b4
    model.safetensors: 49ab8cb0e61af1ef689f71aa00c73fda78b82d6560b04495cfc478fbc54adc33
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: 7ce64e3e565e4632983199a240f0bc6bf5ec85a4c9c576534580d4a83977310b
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: f02cd7df852adcfb8b22837d565c33f7acc23a7e62d4210d163463f41d574582
    train_config.json: 427bc9cdaffaade4bbf7ccdf2a4049408bbf37af2b923319d95c04a8f2481758
- name: bc_full
  version: 0.1.0
  policy_type: bc_full
  strategy: BC_full
  summary: 'BC_full: one end-to-end network from the image to the command (no representation loss), trained on the
    34-scene diverse recipe.'
  dataset:
    recipe: fishbot_diverse_train
    repo_id: fishbot/diverse_train
    scenes: 34
    frames: 58564
    commands:
    - fishbot-record --recipe=fishbot_diverse_train --root=outputs/datasets/fishbot/diverse_train
    recipe_sha256: 912df45163785e116957b422a2354c7eca7f87a38aa523f34227670d00af7f14
  training:
    steps: 2000
    wall_time_s: 528
    commands:
    - fishbot-train --policy.type=bc_full --steps=2000 \
    - '  --dataset.root=outputs/datasets/fishbot/diverse_train --output_dir=outputs/train/diverse/bc_full \'
    - '  -- --policy.device=cpu --num_workers=1 --log_freq=100'
    notes: Trained with OMP_NUM_THREADS=1 next to a benchmark run.
  limits:
  - 'Held-out suite: 86.4 %; small gates (38/50), sharp tracks (40/60), murky green water (41/50) and dim light
    (42/50) cost the most.'
  - Trained in kinematic mode only.
  hub_repo: fishbot/fishbot-bc_full
  reports:
  - docs/results/paper-kinematic-first-zoo
  - docs/results/heldout-kinematic-baselines
  scores:
  - suite: paper
    motion_mode: kinematic
    gates_passed: 450
    gates_total: 450
    rate: 1.0
    ci95: [0.9915, 1.0]
    full_track_successes: 30
    fish: 30
    collisions: 151
    fish_collisions: 151
    source: docs/results/paper-kinematic-first-zoo/results.json
    conditions: {}
  - suite: heldout
    motion_mode: kinematic
    gates_passed: 311
    gates_total: 360
    rate: 0.8638888888888889
    ci95: [0.8246, 0.8955]
    full_track_successes: 27
    fish: 35
    collisions: 1
    fish_collisions: 0
    source: docs/results/heldout-kinematic-baselines/results.json
    conditions:
      clear_bright:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      dim:
        gates_passed: 42
        gates_total: 50
        rate: 0.84
        ci95: [0.7149, 0.9166]
        full_track_successes: 4
        fish: 5
        collisions: 0
        fish_collisions: 0
      large_gates:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      murky_green:
        gates_passed: 41
        gates_total: 50
        rate: 0.82
        ci95: [0.692, 0.9023]
        full_track_successes: 4
        fish: 5
        collisions: 0
        fish_collisions: 0
      small_gates:
        gates_passed: 38
        gates_total: 50
        rate: 0.76
        ci95: [0.6259, 0.857]
        full_track_successes: 2
        fish: 5
        collisions: 1
        fish_collisions: 0
      tracks_gentle:
        gates_passed: 50
        gates_total: 50
        rate: 1.0
        ci95: [0.9287, 1.0]
        full_track_successes: 5
        fish: 5
        collisions: 0
        fish_collisions: 0
      tracks_sharp:
        gates_passed: 40
        gates_total: 60
        rate: 0.6666666666666666
        ci95: [0.5406, 0.7727]
        full_track_successes: 2
        fish: 5
        collisions: 0
        fish_collisions: 0
  reference_actions:
  - [1.146639, 0.003589, 0.040967, 0.037555]
  - [1.135329, 0.007577, 0.027424, 0.180141]
  - [1.195893, 0.00115, -0.051738, -0.002543]
  - [1.160102, -0.020943, 0.015261, -0.240971]
  - [1.148016, 0.000396, 0.216627, 0.046125]
  - [1.082775, -0.015282, 0.315586, -0.019857]
  - [1.098728, 0.164992, -0.12969, 0.088375]
  - [1.177467, 0.010857, 0.113472, 0.083159]
  files:
    README.md: 73f383fdaab3ca992286118d60c1b826e16f250d0e8ddd833604b2b9acc83607
    config.json: 08494f870ce7257a894445baf545890d0c8add92a1dbf11f49a82d3c510e05b2
    model.safetensors: 44a75cebe782b917029292e93137a9528605ef8c51a5b410636c7979251c2318
    policy_postprocessor.json: 123b52dcc83a52903b63fd51f116738f240c7b6bc7b92352926c8582605fe748
    policy_postprocessor_step_0_unnormalizer_processor.safetensors: 7ce64e3e565e4632983199a240f0bc6bf5ec85a4c9c576534580d4a83977310b
    policy_preprocessor.json: c27b6e235d166e91eec860bbe170ad8db4e73c9d2b0a74f89888607efcf53cc4
    policy_preprocessor_step_3_normalizer_processor.safetensors: f02cd7df852adcfb8b22837d565c33f7acc23a7e62d4210d163463f41d574582
    train_config.json: c6d67bdd931d11e220328cb13c42ee14d1779adb8d035dce0d2f9e31c7bee4ae
