# Benchmark suites of fishbot-benchmark: the one home of their conditions and seeds.
#
# A condition is one scene family: a task (a track name, or a seeded track 'random:{seed},...' or
# 'circle:{seed},...' whose {seed} becomes the trial's seed), a school size and a number of trials.
# Trial k of a condition resets the env with seed `seed + k`; with `water` set, the water, fog and light
# are drawn per trial from those ranges (start-pose jitter included), otherwise the scene keeps its
# default look. The env is deterministic, so a fixed track in the default look needs
# `start_jitter: true` for its trials to differ.

paper:
  description: >-
    The paper's Table 1 protocol: the noisy S-track, 3 fish x 15 gates x 10 trials = 450 gate
    traversals per strategy, default water, a seeded start-pose jitter per trial.
  conditions:
    - name: noisy_s_curve
      task: noisy_s_curve
      n_fish: 3
      trials: 10
      seed: 0
      start_jitter: true

single:
  description: >-
    One fish on the paper's straight, S-curve and circle (3 laps) tracks (its section 3.2.1).
  conditions:
    - {name: straight, task: straight, n_fish: 1, trials: 3, seed: 100, start_jitter: true}
    - {name: s_curve, task: s_curve, n_fish: 1, trials: 3, seed: 200, start_jitter: true}
    - {name: circle, task: circle, n_fish: 1, trials: 3, seed: 300, start_jitter: true}

# Beyond the paper: its circle from the centre flown by a school of three (the paper flies it with one).
school:
  description: >-
    A school of 3 fish on the paper's circle from its centre (3 laps, 3 trials with start jitter): the
    single suite's circle with the paper suite's school, fish-fish contacts counted.
  conditions:
    - {name: circle, task: circle, n_fish: 3, trials: 3, seed: 330, start_jitter: true}

# Held out: track seeds and water that no training recipe records (their track seeds are drawn from
# 2**31 per scene; tests/benchmark checks none of these appears in a shipped recipe's plan).
heldout:
  description: >-
    Random tracks and water conditions no training recipe contains: new track seeds, gentle and sharp
    curvature, murky green water, clear bright water, dim light, small and large gates. One fish,
    5 trials per condition, a new track per trial.
  # Anchored (&name) so that the suites below reuse a condition with other seeds and trials.
  conditions:
    - &tracks_gentle
      name: tracks_gentle
      task: "random:{seed},n_gates=10,curvature=0.04,height_noise=0.6"
      n_fish: 1
      trials: 5
      seed: 910000
    - &tracks_sharp
      name: tracks_sharp
      task: "random:{seed},n_gates=12,spacing=7.0,curvature=0.09,height_noise=0.8,yaw_noise=0.3"
      n_fish: 1
      trials: 5
      seed: 920000
    - &murky_green
      name: murky_green
      task: "random:{seed},n_gates=10"
      n_fish: 1
      trials: 5
      seed: 930000
      water: {water_rgb_low: [0.15, 0.35, 0.05], water_rgb_high: [0.3, 0.5, 0.15], fog_end: [8.0, 12.0], light: [0.2, 0.35]}
    - &clear_bright
      name: clear_bright
      task: "random:{seed},n_gates=10"
      n_fish: 1
      trials: 5
      seed: 940000
      water: {water_rgb_low: [0.1, 0.35, 0.45], water_rgb_high: [0.2, 0.5, 0.6], fog_end: [45.0, 60.0], light: [0.85, 1.0]}
    - &dim
      name: dim
      task: "random:{seed},n_gates=10"
      n_fish: 1
      trials: 5
      seed: 950000
      water: {fog_end: [14.0, 30.0], light: [0.1, 0.15]}
    - &small_gates
      name: small_gates
      task: "random:{seed},n_gates=10,gate_width=1.15,gate_height=0.85"
      n_fish: 1
      trials: 5
      seed: 960000
    - &large_gates
      name: large_gates
      task: "random:{seed},n_gates=10,gate_width=2.2,gate_height=1.6"
      n_fish: 1
      trials: 5
      seed: 970000

# The zoo's fine-tuning experiment (experiments/finetune/run.py): the two families cmvae 0.2.0 flies
# worst, with track seeds of their own (not the held-out suite's).
sharp:
  description: >-
    Sharp random tracks (12 gates 7 m apart, curvature 0.09 rad/m; 10 trials, one new track each) and
    the circle from its centre (3 laps, 3 trials with start jitter). One fish.
  conditions:
    - {<<: *tracks_sharp, trials: 10, seed: 925000}
    - {name: circle, task: circle, n_fish: 1, trials: 3, seed: 310, start_jitter: true}

# Checkpoint selection: the held-out suite's conditions with seeds of their own, so that a candidate is
# chosen here and the held-out suite is run once, for the chosen one. Sharp tracks, where the
# candidates differ most, get 30 trials (the `sharp` suite's 10 cannot tell apart checkpoints a few
# gates apart).
val:
  description: >-
    Validation twin of the held-out suite, for checkpoint selection: its seven conditions (same
    tracks, water and gates) with seeds in no recipe and in no other suite; 30 sharp tracks, 30
    small-gate tracks, 5 trials of each other condition. One fish, a new track per trial.
  conditions:
    - {<<: *tracks_gentle, seed: 911000}
    - {<<: *tracks_sharp, trials: 30, seed: 927000}
    - {<<: *murky_green, seed: 931000}
    - {<<: *clear_bright, seed: 941000}
    - {<<: *dim, seed: 951000}
    - {<<: *small_gates, trials: 30, seed: 961000}
    - {<<: *large_gates, seed: 971000}

# Sealed test: the held-out suite's conditions again with seeds of their own, and long tracks. A zoo
# entry is chosen on `val` only; `test` is run once per entry after that, and its number goes into the
# card as it came out (docs/evaluation.md). Nothing is tuned on it.
test:
  description: >-
    Sealed test twin of the held-out suite, run once per zoo entry after it is chosen on val: its seven
    conditions with seeds in no recipe and in no other suite, and long random tracks of 25 gates. One
    fish, 5 trials per condition, a new track per trial.
  conditions:
    - {<<: *tracks_gentle, seed: 912000}
    - {<<: *tracks_sharp, seed: 922000}
    - {<<: *murky_green, seed: 932000}
    - {<<: *clear_bright, seed: 942000}
    - {<<: *dim, seed: 952000}
    - {<<: *small_gates, seed: 962000}
    - {<<: *large_gates, seed: 972000}
    - name: tracks_long
      task: "random:{seed},n_gates=25,spacing=7.5,curvature=0.07,height_noise=0.6,yaw_noise=0.25"
      n_fish: 1
      trials: 5
      seed: 980000

# Beyond the paper: seeded circles (radius 10-24 m, 10-18 gates, one lap) flown both ways from the
# centre; a new circle per trial. Their track seeds are in no recipe and no other suite (tests/benchmark).
circles:
  description: >-
    Circles of any radius, in either direction, started from the centre: a new seeded circle per
    trial (radius 10-24 m, 10-18 gates, one lap), 10 counter-clockwise and 10 clockwise, with start
    jitter. One fish.
  conditions:
    - {name: circles_ccw, task: "circle:{seed},direction=ccw", n_fish: 1, trials: 10, seed: 1010000, start_jitter: true}
    - {name: circles_cw, task: "circle:{seed},direction=cw", n_fish: 1, trials: 10, seed: 1020000, start_jitter: true}

# Beyond the paper: a school of five (three lanes, two fish in a row behind) on random tracks, fish-fish
# contacts counted. Its track seeds are in no recipe and no other suite (tests/benchmark).
school5:
  description: >-
    A school of 5 fish on seeded random tracks of 10 gates (a new track per trial, 6 trials, start
    jitter): three lanes and a row of two behind, fish-fish contacts counted.
  conditions:
    - {name: random_school5, task: "random:{seed},n_gates=10", n_fish: 5, trials: 6, seed: 1030000, start_jitter: true}

# The appearance-shift study (experiments/appearance_shift): tracks like fishbot_shift_train's, in its
# default look (step 0) and with one look parameter shifted per condition, three steps from near to far
# outside training. Every condition flies the same six tracks and starts (one seed block), so two
# conditions differ in their look alone. Its seeds are in no recipe and no other suite (tests/benchmark).
shift:
  description: >-
    Graded appearance shift: six seeded random tracks of 6 gates (start jitter) flown in the default
    look and with one of water hue, fog distance, light, gate colour, distractor objects, camera noise
    or camera blur shifted, three steps each. One fish; every condition has the same tracks.
  conditions:
    - &shift_none {name: none, task: "random:{seed},n_gates=6", n_fish: 1, trials: 6, seed: 1100000, start_jitter: true}
    - {<<: *shift_none, name: water_hue_1, look: {water_rgb: [0.05, 0.21, 0.38]}}
    - {<<: *shift_none, name: water_hue_2, look: {water_rgb: [0.05, 0.073, 0.38]}}
    - {<<: *shift_none, name: water_hue_3, look: {water_rgb: [0.275, 0.05, 0.38]}}
    - {<<: *shift_none, name: fog_1, look: {fog_end: 18.0}}
    - {<<: *shift_none, name: fog_2, look: {fog_end: 11.0}}
    - {<<: *shift_none, name: fog_3, look: {fog_end: 7.0}}
    - {<<: *shift_none, name: light_1, look: {light: 0.35}}
    - {<<: *shift_none, name: light_2, look: {light: 0.2}}
    - {<<: *shift_none, name: light_3, look: {light: 0.1}}
    - {<<: *shift_none, name: gate_colour_1, look: {gate_rgb: [0.85, 0.409, 0.06]}}
    - {<<: *shift_none, name: gate_colour_2, look: {gate_rgb: [0.85, 0.738, 0.06]}}
    - {<<: *shift_none, name: gate_colour_3, look: {gate_rgb: [0.172, 0.85, 0.06]}}
    - {<<: *shift_none, name: distractors_1, look: {distractors: 1}}
    - {<<: *shift_none, name: distractors_2, look: {distractors: 2}}
    - {<<: *shift_none, name: distractors_3, look: {distractors: 4}}
    - {<<: *shift_none, name: camera_noise_1, look: {camera_noise: 6.0}}
    - {<<: *shift_none, name: camera_noise_2, look: {camera_noise: 15.0}}
    - {<<: *shift_none, name: camera_noise_3, look: {camera_noise: 30.0}}
    - {<<: *shift_none, name: camera_blur_1, look: {camera_blur: 0.8}}
    - {<<: *shift_none, name: camera_blur_2, look: {camera_blur: 1.5}}
    - {<<: *shift_none, name: camera_blur_3, look: {camera_blur: 2.5}}

smoke:
  description: A short straight track with 2 fish (2 trials) and a short random track (tests, quick checks).
  conditions:
    - {name: short, task: short, n_fish: 2, trials: 2, seed: 0}
    - {name: short_random, task: "random:{seed},n_gates=3,spacing=6.0", n_fish: 1, trials: 1, seed: 990000}

# The appearance-shift study's toy size (tests): a short track in the default look and one shifted look.
shift_smoke:
  description: A short straight track in the default look and with camera noise (tests of the shift study).
  conditions:
    - &shift_smoke_none {name: none, task: short, n_fish: 1, trials: 1, seed: 990100, start_jitter: true}
    - {<<: *shift_smoke_none, name: camera_noise_1, look: {camera_noise: 15.0}}
