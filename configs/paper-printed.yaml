# The paper's readings at the quick scale: configs/quick.yaml's scenario
# (16 x 16 maps, 50-step episodes), the reward of eqs. 10-14 as
# we read it (docs/config.md: r1 a step, r2 signed with weight 1), Table 3's
# learning rates and batch size. With these no TD3 variant learns the task
# (docs/learning.md, "printed"): kept so that the measurement can be
# repeated. configs/quick.yaml is the formulation that learns.
#
# Keys, defaults and rules: docs/config.md.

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
    c1: 1.0
    c2: 1.0
    c3: 1.0
    r1: step
    r2: signed
    # r3 as printed (min P / mean |P| in dBm) rewards equal powers over
    # strong ones and is negative (docs/env.md); the normalised weakest-user
    # power makes the quick learning curves and the oracle fraction of
    # `uavrelay evaluate` meaningful. configs/paper.yaml keeps the printed r3.
    r3: normalised_min

  pca:
    # Rows mode with the paper's share of features, 22% (4 of 16 components):
    # on 16 x 16 synthetic maps the paper's 99.5% variance target keeps 15 of
    # 16 components (measured: the E-TD3 stack would be 16 x 60, four times
    # the raw map), so the fraction is used here. A small warm-up and fit
    # batch: 20 maps from random positions fit the first basis in
    # milliseconds at 16 x 16.
    fraction: 0.22
    warmup_maps: 20
    fit_batch_maps: 20
    fit_while_acting: true   # Algorithm 1: partial fits while acting

# The agents (docs/training.md): Table 3 as in configs/paper.yaml, with
# networks of Table 1's shape at half the convolution channels and half the
# dense widths, which train about 3x faster on 2 cores at 16 x 16.
agent:
  conv_channels: [16, 32, 32]
  dense: [256, 128, 128]
  batch_size: 100
  preactivation_penalty: 0.0
  warmup_hold_steps: 1
  warmup_start: env
  td3: {actor_lr: 1.0e-3, critic_lr: 4.0e-4, gamma: 0.99}
  td3_pca: {actor_lr: 1.0e-3, critic_lr: 5.0e-4, gamma: 0.95}
  etd3: {actor_lr: 1.0e-5, critic_lr: 6.4e-4, gamma: 0.95}

train:
  episodes: 100          # the paper trains 500 (Fig. 4)
  eval_every: 10
  eval_episodes: 1
  checkpoint_every: 10
