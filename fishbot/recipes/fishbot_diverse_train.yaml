# Diverse training set: the paper's four tracks with 3 fish plus 30 seeded random tracks, under broad
# domain randomisation (water colour, fog, light, gate colour and size, start pose), DART noise on the
# executed actions and every frame labelled. More scenes than fishbot_paper_train (34 vs 6), so a
# policy sees many track shapes and water conditions; the held-out benchmark suite uses other seeds.
# Reproduce: fishbot-record --recipe=fishbot_diverse_train --root=outputs/datasets/fishbot/diverse_train
repo_id: fishbot/diverse_train
tracks: [straight, s_curve, circle, noisy_s_curve]
scenes_per_track: 1
random_tracks:
  scenes: 30
  n_gates: 8
  spacing: 7.5
  curvature: 0.07
  height_noise: 0.8
  yaw_noise: 0.25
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
    water_rgb_high: [0.35, 0.55, 0.55]
    fog_end: [7.0, 45.0]
    light: [0.12, 0.9]
    gate_rgb_jitter: 0.15
  gate_width: [1.2, 2.0]
  gate_height: [0.9, 1.4]
dart_noise: [0.15, 0.05, 0.05, 0.15]
unlabelled_fraction: 0.0
seed: 0
workers: 2
