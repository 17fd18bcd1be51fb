# The first 15 s of circles started from their centre, both ways round, recorded by the expert: from the
# centre the first gate is 10-24 m away and seen edge-on (its near post about a pixel wide), so a policy
# can only turn the right way if its latent sees that post. 48 seeded circles (radius 10-24 m, 10-18
# gates, alternating direction) and the paper's circle both ways round 6 times each, 3 fish, the broad
# recipe's water colour, light and gate sizes but fog no closer than 25 m (in denser fog the post is not
# in the image, and its label would teach the latent to guess), capped at 150 steps.
# Reproduce: fishbot-record --recipe=fishbot_circle_starts --root=outputs/datasets/fishbot/circle_starts
repo_id: fishbot/circle_starts
tracks: [circle, circle_cw]
scenes_per_track: 6
random_circles:
  scenes: 48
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
    fog_end: [25.0, 60.0]
    light: [0.3, 1.0]
    gate_rgb_jitter: 0.15
  gate_width: [1.05, 2.3]
  gate_height: [0.8, 1.7]
dart_noise: [0.15, 0.05, 0.05, 0.15]
unlabelled_fraction: 0.0
max_steps: 150
seed: 7700
workers: 2
