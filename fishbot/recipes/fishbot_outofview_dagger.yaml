# DAgger where the next gate leaves the camera's view: the circle started from its centre (the gate in
# front is the circle's last, the first lies to the left, seen edge-on) and long sharp random tracks
# (25 gates 7 m apart, heading noise 0.1 rad/m, gate yaw noise 0.35 rad), whose hairpins put the next
# gate beside or behind the fish. Recorded with a policy driving most fish (--policy_path,
# --dagger_beta); the privileged expert's command is stored on every state the learner visits,
# out-of-view ones included (it knows where the gate is). Seed 7000: none of its tracks is a suite's.
# Reproduce: fishbot-record --recipe=fishbot_outofview_dagger --policy_path=$(fishbot-zoo path cmvae@0.4.0) \
#   --dagger_beta=0.7 --root=outputs/datasets/fishbot/outofview_dagger
repo_id: fishbot/outofview_dagger
tracks: [circle]
scenes_per_track: 12
random_tracks:
  scenes: 24
  n_gates: 25
  spacing: 7.0
  curvature: 0.1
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
seed: 7000
workers: 2
