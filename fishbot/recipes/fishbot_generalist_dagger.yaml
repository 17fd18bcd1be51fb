# DAgger where a generalist must fly everything the expert flies, in kinematic mode, 3 fish: the paper's
# S-curves in both directions (s_curve_cw is the mirror image), the paper's circle both ways, 12 seeded
# circles from their centre (radius 10-24 m, 10-18 gates, alternating direction) and 14 sharp random
# tracks (half of them mirrored), under fishbot_broad_train's water, fog, light and gate-size ranges,
# capped at 900 steps. Recorded with a policy driving most fish (--policy_path, --dagger_beta), the
# expert's command stored on every state it visits, the lane input of every fish with it.
# Reproduce: fishbot-record --recipe=fishbot_generalist_dagger --policy_path=<checkpoint> --dagger_beta=0.7 \
#   --root=outputs/datasets/fishbot/generalist_dagger
repo_id: fishbot/generalist_dagger
tracks: [noisy_s_curve, s_curve, s_curve_cw, circle, circle_cw]
scenes_per_track: 2
random_tracks:
  scenes: 14
  n_gates: 10
  spacing: 7.0
  curvature: 0.09
  height_noise: 0.8
  yaw_noise: 0.3
  direction: both
random_circles:
  scenes: 12
  direction: both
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
seed: 7400
workers: 2
