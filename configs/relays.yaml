# Two relays (docs/generalisation.md, "Several relays"): the generalist's
# scenarios with users spread wider (3-8 km) and two UAVs that keep 500 m
# apart: the setting of the relays suites. Trained as is, it is one joint
# actor for both relays (6 action values) that sees the scene from each
# relay (vector: relative_per_uav); the reported team policy is instead a
# one-relay policy per group of users (configs/relay-groups.yaml,
# --per-relay group). The benchmark's reference is the joint oracle
# (best_position(method="joint"), exact on its grid).
#
# Use:  uavrelay train --config configs/relays.yaml --algo td3 --out runs/relays
#       uavrelay benchmark runs/relays --suite relays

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
    count: 15              # Table 2's 15 as the most; 5 to 15 per scenario
    min_count: 5
    max_spread_m: 8000.0   # wider than the generalist's: two relays matter
    min_spread_m: 3000.0

  uavs:
    count: 2
    min_separation_m: 500.0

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
    vector: relative_per_uav   # the relative frame from each relay, concatenated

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
