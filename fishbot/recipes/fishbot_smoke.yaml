# Tiny dataset for tests and CI: 2 scenes on the short track with 2 fish each (4 episodes, ~520
# frames), randomised look, one scene without labels.
# Reproduce: fishbot-record --recipe=fishbot_smoke --root=outputs/datasets/fishbot/smoke
repo_id: fishbot/smoke
tracks: [short]
scenes_per_track: 2
n_fish: 2
motion_mode: kinematic
unlabelled_fraction: 0.5
seed: 3
workers: 1
