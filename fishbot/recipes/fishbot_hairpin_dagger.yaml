# DAgger on hairpins: random tracks sharper than any suite's (heading noise 0.12 rad/m against the
# sharp tracks' 0.09, gate yaw noise 0.35 rad), so that the rare hairpin of a sharp track is common
# here; recorded with a policy driving most fish (--policy_path, --dagger_beta), the expert's commands
# stored on the states it visits. scripts/train_policy.py --dagger_recipe=fishbot_hairpin_dagger
# records round r with seed 5000 + r - 1. New seeds: none of its tracks is a suite's track.
# Reproduce one round: fishbot-record --recipe=fishbot_hairpin_dagger --policy_path=policies/cmvae/0.3.0 \
#   --dagger_beta=0.7 --root=outputs/datasets/fishbot/hairpin_dagger
repo_id: fishbot/hairpin_dagger
tracks: []
random_tracks:
  scenes: 24
  n_gates: 12
  spacing: 7.0
  curvature: 0.12
  height_noise: 0.8
  yaw_noise: 0.35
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
seed: 5000
workers: 2
