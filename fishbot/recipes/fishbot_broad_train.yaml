# Broad training set: the paper's four tracks with 3 fish plus 60 seeded random tracks of 6 gates, at
# about fishbot_diverse_train's frame budget spread over twice its scenes, with wider ranges of track
# curvature (0.09 rad/m), water colour, fog (opaque at 6-60 m), light (0.08-1.0) and gate size
# (1.05-2.3 x 0.8-1.7 m). Its ranges cover the held-out benchmark's conditions; the held-out suite
# still uses track seeds and water draws this recipe never records (tests/benchmark checks the seeds).
# Reproduce: fishbot-record --recipe=fishbot_broad_train --root=outputs/datasets/fishbot/broad_train
repo_id: fishbot/broad_train
tracks: [straight, s_curve, circle, noisy_s_curve]
scenes_per_track: 1
random_tracks:
  scenes: 60
  n_gates: 6
  spacing: 7.5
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
seed: 2000
workers: 2
