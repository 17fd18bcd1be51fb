# Narrow-appearance training set of the appearance-shift study (experiments/appearance_shift): seeded
# random tracks of 6 gates, one fish, in the scene's default look only (default water, fog and light, red
# gates); only the start pose is jittered. The `shift` suite flies tracks like these with one look
# parameter shifted per condition; its track seeds are in no recipe (tests/benchmark checks them). The
# study's label budgets record it again with --unlabelled_fraction=0.9 and 0.99: the same scenes, frames
# and actions, fewer gate labels (the labelled scenes of 1 % are among those of 10 %).
# Reproduce: fishbot-record --recipe=fishbot_shift_train --root=outputs/datasets/fishbot/shift_train
repo_id: fishbot/shift_train
tracks: []
random_tracks:
  scenes: 150
  n_gates: 6
n_fish: 1
motion_mode: kinematic
fpv_width: 64
fpv_height: 64
image_dtype: image
vcodec: h264
randomization:
  enable: true
  ranges:
    appearance: false
dart_noise: [0.15, 0.05, 0.05, 0.15]
unlabelled_fraction: 0.0
seed: 8100
workers: 2
