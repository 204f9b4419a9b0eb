# One relay for one group of a team (docs/generalisation.md, "Several
# relays"): the generalist's scenarios with the group sizes and extents a
# team's users split into (uavrelay.partition: k-means, one group per relay):
# 1 to 15 users over 0.5-5 km. Trained with one relay, flown on every relay
# of a team by uavrelay.PerRelayPolicy(view="group"), any team size.
#
# Use:  uavrelay train --config configs/relay-groups.yaml --algo td3 --out runs/groups
#       uavrelay benchmark runs/groups --per-relay group --suite relays --suite relays-3

seed: 0

env:
  # A 10 km x 10 km area (the paper's is 28 km): the shipped real DEM
  # (matplotlib's Jacksboro sample, about 30 km x 32 km) then holds tiles in
  # both its training (west 60%) and held-out (east 40%) regions.
  area_m: 10000.0
  grid:
    cells: 16              # 625 m cells
  episode:
    steps: 40              # 40 x 500 m = 20 km, more than the area's diagonal
  movement:
    max_horizontal_m: 500.0
    max_vertical_m: 30.0

  users:
    count: 15              # 15 slots in the vector, as the generalist's
    min_count: 1           # a group of a team: 1 to 15 users
    max_spread_m: 5000.0   # groups of the relays suites span 0.5-5 km
    min_spread_m: 500.0

  scenario:
    redraw: per_episode
    split: train
  terrain:
    source: synthetic
    pool_size: 256         # synthetic seeds 0-255 (the training split)
    split: train

  reward:
    # The formulation of configs/quick.yaml (docs/learning.md).
    c1: 1.0
    c2: 0.0
    c3: 1.0
    r1: overshoot
    r3: normalised_min

  observation:
    # Offsets from the relay to the BS and to the users, weakest user first,
    # with their powers (docs/env.md); the map is not an input of the
    # networks below (agent.conv_channels: []).
    mode: raw
    vector: relative

agent:
  conv_channels: []
  conv_kernels: []
  conv_strides: []
  dense: [256, 256]
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  gamma: 0.95
  batch_size: 256
  preactivation_penalty: 0.1
  warmup_steps: 4000
  warmup_hold_steps: 10
  warmup_start: random
  updates_per_step: 0.25

train:
  episodes: 4000
  num_envs: 8
  eval_every: 200
  eval_episodes: 8
  checkpoint_every: 200
