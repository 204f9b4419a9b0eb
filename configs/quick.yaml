# Quick configuration: the paper's scenario (Table 2) shrunk so that a
# comparison of TD3, TD3-PCA and E-TD3 trains in minutes on 2 CPU cores.
# Keys, defaults and rules: docs/config.md. Keys not named here keep their
# defaults (Table 2 of the paper; see configs/paper.yaml for every value).
#
# Use:  uavrelay config --config configs/quick.yaml --set env.grid.cells=24
#       uavrelay.load_config("configs/quick.yaml", overrides={"env.grid.cells": 24})

seed: 0

env:
  # The paper's 28 km x 28 km area and its 15 users, 1 relay, heights and
  # powers are kept, so results stay comparable in kind with the paper's.
  area_m: 28000.0

  grid:
    # 16 x 16 coverage maps (1750 m cells) instead of 64 x 64: each step
    # computes 16x fewer map cells, and the raw-map TD3 baseline gets a
    # 16 x 16 input its networks learn from quickly. 24 is a good next step.
    cells: 16

  episode:
    # Short episodes: 50 steps are enough to cross the area at the speed
    # below (50 x 1000 m = 50 km > the 28 km side).
    steps: 50

  movement:
    # A cell (1750 m) in about two steps at |action| = 1; the 500 m default
    # suits 64-cell grids and 100-step episodes.
    max_horizontal_m: 1000.0
    max_vertical_m: 30.0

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
    # Rows mode with the paper's share of features, 22% (4 of 16 components):
    # on 16 x 16 synthetic maps the paper's 99.5% variance target keeps 15 of
    # 16 components (measured: the E-TD3 stack would be 16 x 60, four times
    # the raw map), so the fraction is used here. A small warm-up and fit
    # batch: 20 maps from random positions fit the first basis in
    # milliseconds at 16 x 16. The basis stays the warm-up's
    # (env.pca.fit_while_acting defaults to false; docs/learning.md round 4).
    fraction: 0.22
    warmup_maps: 20
    fit_batch_maps: 20

# The agents (docs/training.md): networks of Table 1's shape at half the
# convolution channels and half the dense widths (about 3x faster on 2 cores
# at 16 x 16), and one learning setting for the three algorithms, measured
# in docs/learning.md: Adam 3e-4 for actor and critics, batch 256, the
# actor's saturation penalty, and a warm-up whose random actions are held for
# 10 steps (10 km at full speed) from starts anywhere in the area, so that
# the critic sees every region before the policy commits. Table 3's
# per-algorithm rates (E-TD3's actor at 1e-5) are in configs/paper-printed.yaml.
agent:
  conv_channels: [16, 32, 32]
  dense: [256, 128, 128]
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  gamma: 0.99
  batch_size: 256
  preactivation_penalty: 0.1
  warmup_hold_steps: 10
  warmup_start: random   # the warm-up's episodes start anywhere in the area

train:
  episodes: 100          # the paper trains 500 (Fig. 4)
  eval_every: 5
  eval_episodes: 1
  checkpoint_every: 10
