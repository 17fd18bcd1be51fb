# The generalist's DAgger round for schools of five (three lanes, two fish in a row behind): the noisy
# S-track twice, 2 seeded circles from their centre and 8 random tracks of 10 gates (half mirrored),
# kinematic, the broad ranges of fishbot_generalist_dagger, capped at 900 steps; a policy drives most
# fish and the expert's command is stored on every state it visits.
# Reproduce: fishbot-record --recipe=fishbot_school5_dagger --policy_path=<checkpoint> --dagger_beta=0.7 \
#   --root=outputs/datasets/fishbot/school5_dagger
repo_id: fishbot/school5_dagger
tracks: [noisy_s_curve]
scenes_per_track: 2
random_tracks:
  scenes: 8
  n_gates: 10
  spacing: 8.0
  curvature: 0.06
  height_noise: 0.5
  yaw_noise: 0.2
  direction: both
random_circles:
  scenes: 2
  direction: both
n_fish: 5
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
seed: 7600
workers: 2
