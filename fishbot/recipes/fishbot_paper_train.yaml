# Training set: the paper's four tracks (§3.2) with 3 fish each plus seeded random tracks, domain
# randomisation (water colour, fog, light, gate colour and size, start pose), DART noise on the
# executed actions and 10 % of the scenes without gate labels.
# Reproduce: fishbot-record --recipe=fishbot_paper_train --root=outputs/datasets/fishbot/paper_train
repo_id: fishbot/paper_train
tracks: [straight, s_curve, circle, noisy_s_curve]
scenes_per_track: 1
random_tracks:
  scenes: 2
  n_gates: 10
  spacing: 8.0
  curvature: 0.05
  height_noise: 0.6
  yaw_noise: 0.2
n_fish: 3
motion_mode: kinematic
fpv_width: 64
fpv_height: 64
image_dtype: video
vcodec: h264
randomization:
  enable: true
  ranges:
    water_rgb_low: [0.0, 0.15, 0.2]
    water_rgb_high: [0.15, 0.45, 0.5]
    fog_end: [14.0, 40.0]
    light: [0.3, 0.8]
    gate_rgb_jitter: 0.12
  gate_width: [1.4, 2.0]
  gate_height: [1.0, 1.4]
dart_noise: [0.15, 0.05, 0.05, 0.15]
unlabelled_fraction: 0.1
seed: 0
workers: 2
