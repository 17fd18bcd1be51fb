# DAgger on the paper's circle started from its centre (§3.2.1): from there every gate is seen edge-on,
# 16 m away, as a thin sliver, and the first lies 22 degrees to the left of the start heading. 36 starts
# with 3 fish each under fishbot_broad_train's water, fog, light and gate-size ranges and start jitter,
# capped at 900 steps; recorded with a policy driving most fish (--policy_path, --dagger_beta), the
# expert's command stored on every state it visits. Seed 7200: the suites' circle trials use seeds 300,
# 310 and 330 without randomisation, and no suite draws its water from this seed.
# Reproduce: fishbot-record --recipe=fishbot_circle_dagger --policy_path=<checkpoint> --dagger_beta=0.7 \
#   --root=outputs/datasets/fishbot/circle_dagger
repo_id: fishbot/circle_dagger
tracks: [circle]
scenes_per_track: 36
random_tracks:
  scenes: 0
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
seed: 7200
workers: 2
