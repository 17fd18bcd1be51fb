# DAgger on sharp turns: the sharp random tracks of fishbot_sharp_train (12 gates 7 m apart, curvature
# 0.09 rad/m) without its circle scenes, recorded with a policy driving most fish
# (--policy_path, --dagger_beta) so that the expert's commands are stored on the states the policy
# visits. scripts/train_policy.py --dagger_recipe=fishbot_sharp_dagger records round r with seed
# 4000 + r - 1; cmvae 0.3.0 is one such round from cmvae 0.2.0. New seeds: none of its tracks is a
# held-out or sharp suite track.
# Reproduce round 1: fishbot-record --recipe=fishbot_sharp_dagger --policy_path=policies/cmvae/0.2.0 \
#   --dagger_beta=0.7 --root=outputs/datasets/fishbot/sharp_dagger
repo_id: fishbot/sharp_dagger
tracks: []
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
seed: 4000
workers: 2
