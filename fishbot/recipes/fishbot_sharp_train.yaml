# Sharp-turn and circle supplement: the two track families the broad-data CM-VAE (cmvae 0.2.0) flies
# worst, long random tracks of 12 gates 7 m apart at curvature 0.09 rad/m and the circle's start from
# its centre, under fishbot_broad_train's water, light and gate ranges. Used alone for the zoo's
# fine-tuning experiment and merged with fishbot_broad_train (docs/results.md); new seeds, so none of
# its tracks is a held-out suite track.
# Reproduce: fishbot-record --recipe=fishbot_sharp_train --root=outputs/datasets/fishbot/sharp_train
repo_id: fishbot/sharp_train
tracks: [circle]
scenes_per_track: 6
random_tracks:
  scenes: 24
  n_gates: 12
  spacing: 7.0
  curvature: 0.09
  height_noise: 0.8
  yaw_noise: 0.3
n_fish: 3
motion_mode: kinematic
fpv_width: 64
fpv_height: 64
image_dtype: image
vcodec: h264
randomization:
  enable: true
  ranges:
    water_rgb_low: [0.0, 0.1, 0.0]
    water_rgb_high: [0.35, 0.55, 0.6]
    fog_end: [6.0, 60.0]
    light: [0.08, 1.0]
    gate_rgb_jitter: 0.15
  gate_width: [1.05, 2.3]
  gate_height: [0.8, 1.7]
dart_noise: [0.15, 0.05, 0.05, 0.15]
unlabelled_fraction: 0.0
max_steps: 900
seed: 3000
workers: 2
