# The generalist's DAgger round in dynamic mode (MuJoCo rigid body + motion controller), 3 fish: the
# noisy S-track and the mirrored S-curve, 6 seeded circles from their centre (alternating direction) and
# 10 sharp random tracks (half mirrored), the broad ranges of fishbot_generalist_dagger, capped at 900
# steps; a policy drives most fish and the expert's command is stored on every state it visits.
# Reproduce: fishbot-record --recipe=fishbot_generalist_dynamic --policy_path=<checkpoint> --dagger_beta=0.7 \
#   --root=outputs/datasets/fishbot/generalist_dynamic
repo_id: fishbot/generalist_dynamic
tracks: [noisy_s_curve, s_curve_cw]
scenes_per_track: 2
random_tracks:
  scenes: 10
  n_gates: 10
  spacing: 7.0
  curvature: 0.09
  height_noise: 0.8
  yaw_noise: 0.3
  direction: both
random_circles:
  scenes: 6
  direction: both
n_fish: 3
motion_mode: dynamic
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
seed: 7500
workers: 2
