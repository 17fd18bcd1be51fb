# DAgger in dynamic mode (the MuJoCo rigid body under the velocity controller): the paper's noisy S,
# S and circle tracks and 18 random tracks in schools of 3, with a policy trained on kinematic data
# driving most fish, so that the policy learns the commands that fly the body it will fly. The
# expert's command is stored on every state the learner visits. Seed 7500: none of its tracks is a
# suite's.
# Reproduce: fishbot-record --recipe=fishbot_dynamic_dagger --policy_path=$(fishbot-zoo path cmvae@0.4.0) \
#   --dagger_beta=0.7 --root=outputs/datasets/fishbot/dynamic_dagger
repo_id: fishbot/dynamic_dagger
tracks: [noisy_s_curve, s_curve, circle]
scenes_per_track: 2
random_tracks:
  scenes: 18
  n_gates: 8
  spacing: 7.5
  curvature: 0.09
  height_noise: 0.8
  yaw_noise: 0.3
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
