# Medium configuration: configs/quick.yaml at twice the resolution and
# episode length (32 x 32 maps of 875 m cells, 100-step episodes of 500 m
# moves), between the quick preset and the paper's 64 x 64 (configs/paper.yaml).
# Keys, defaults and rules: docs/config.md. Keys not named here keep their
# defaults (Table 2 of the paper; see configs/paper.yaml for every value).
#
# Use:  uavrelay train --config configs/medium.yaml --algo etd3 --seed 0 --out runs/medium

seed: 0

env:
  # The paper's 28 km x 28 km area and its 15 users, 1 relay, heights and
  # powers are kept, so results stay comparable in kind with the paper's.
  area_m: 28000.0

  grid:
    cells: 32

  episode:
    # 100 steps of 500 m cross the area as quick's 50 of 1000 m do.
    steps: 100

  movement:
    max_horizontal_m: 500.0
    max_vertical_m: 15.0

  scenario:
    # Fixed users and BS per run, as in the paper's Fig. 4: the learning
    # curves of the three algorithms are then comparable episode by episode.
    redraw: per_run

  reward:
    # The formulation that learns (docs/learning.md; every departure from the
    # paper in docs/model.md): the weakest user's power on the observation
    # scale as the objective (r3 normalised_min), r2 off (the displacement
    # term rewards motion, not position, and drew every agent into the
    # bounds), and r1 as minus the attempted overshoot past a bound, 0
    # inside: a penalty that grows with the push, without eq. 10's constant
    # 1 per step. configs/paper-printed.yaml keeps the paper's readings.
    c1: 1.0
    c2: 0.0
    c3: 1.0
    r1: overshoot
    r3: normalised_min

  pca:
    # Rows mode with the paper's share of features, 22% (7 of 32 components),
    # as in configs/quick.yaml.
    fraction: 0.22
    warmup_maps: 40
    fit_batch_maps: 40

# The agents (docs/training.md): networks of Table 1's shape at half the
# convolution channels and half the dense widths, with stride 2 in every
# convolution (Table 1: 2, 1, 1), and one learning setting for the three
# algorithms, measured in docs/learning.md: Adam 3e-4 for actor and critics,
# batch 256 and the actor's saturation penalty. The strides are what fits:
# with Table 1's, the first dense layer reads 32 x 14 x 14 features and an
# update took 0.19 s here (95 min per 300-episode run); with 2, 2, 2 it
# reads 32 x 4 x 4 and an update took 0.040 s (20 min; docs/reproduction.md).
# Table 3's per-algorithm rates (E-TD3's actor at 1e-5) are in
# configs/paper-printed.yaml.
agent:
  conv_channels: [16, 32, 32]
  conv_strides: [2, 2, 2]
  dense: [256, 128, 128]
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  gamma: 0.99
  batch_size: 256
  preactivation_penalty: 0.1
  warmup_hold_steps: 10
  warmup_start: random

train:
  episodes: 300
  eval_every: 5
  eval_episodes: 1
  checkpoint_every: 10
