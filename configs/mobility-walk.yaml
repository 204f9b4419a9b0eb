# Walking users (docs/generalisation.md, "Moving users"): the generalist's
# scenarios with every user on a random-waypoint course at 1-2 m/s, one
# step standing for 25 s (the relay's 500 m per step and axis is 20 m/s).
# The observation adds the last 3 steps' vectors to the current one
# (vector_history: 3), so the users' motion is observable, and the hint of
# configs/mobility-vehicle.yaml, the lookahead planner's move, which the
# action corrects by at most a quarter of a move per axis (a bounded
# residual policy: a zero action flies the planner).
#
# Use:  uavrelay train --config configs/mobility-walk.yaml --algo td3 --out runs/walk
#       uavrelay benchmark runs/walk --suite walking --baseline runs/generalist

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
    step_duration_s: 25.0  # 40 steps: 1000 s
  movement:
    max_horizontal_m: 500.0
    max_vertical_m: 30.0

  users:
    count: 15              # Table 2's 15 as the most; 5 to 15 per scenario
    min_count: 5
    max_spread_m: 6000.0   # the paper's users spread up to 10 km in 28 km
    min_spread_m: 2000.0
    mobility: random_waypoint
    min_speed_m_s: 1.0
    max_speed_m_s: 2.0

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
    vector_history: 3      # the last 3 steps' vectors too: the users' motion
    oracle_hint: true      # the hint, the move the action corrects: the
    oracle_hint_lead: 1.0  # lookahead planner of configs/mobility-vehicle.yaml
    oracle_hint_search: reachable  # (the users led one step at their last
    oracle_hint_samples: 32        # step's velocity, 32 futures 90 m per axis
    oracle_hint_spread_m: 90.0     # around them, ties to the move nearest the
    oracle_hint_ties: nearest      # prediction's answer; docs/env.md)
                           # (1.6-3 ms per step), the move the action corrects:

  action:
    base: oracle_hint      # a zero action flies it; the policy learns the correction,
    residual_scale: 0.25   # at most 125 m (and 7.5 m in height) from the hint's move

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
  episodes: 2000
  num_envs: 8
  eval_every: 200
  eval_episodes: 8
  checkpoint_every: 200
