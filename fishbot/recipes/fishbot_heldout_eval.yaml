# Held-out evaluation set: tracks and water the training recipe never shows — random tracks from
# other seeds with sharper curvature and 12 gates, greener and murkier water, dimmer light — one fish
# per scene, no action noise, every frame labelled.
# Reproduce: fishbot-record --recipe=fishbot_heldout_eval --root=outputs/datasets/fishbot/heldout_eval
repo_id: fishbot/heldout_eval
tracks: []
scenes_per_track: 0
random_tracks:
  scenes: 4
  n_gates: 12
  spacing: 7.0
  curvature: 0.09
  height_noise: 0.8
  yaw_noise: 0.3
n_fish: 1
motion_mode: kinematic
image_dtype: video
vcodec: h264
randomization:
  enable: true
  ranges:
    water_rgb_low: [0.15, 0.35, 0.05]
    water_rgb_high: [0.3, 0.5, 0.15]
    fog_end: [8.0, 14.0]
    light: [0.15, 0.3]
    gate_rgb_jitter: 0.12
dart_noise: [0.0, 0.0, 0.0, 0.0]
unlabelled_fraction: 0.0
seed: 1000
workers: 2
