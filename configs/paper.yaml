# The paper's configuration: Tables 2 and 3 as printed, and our choices
# where the paper gives no value (marked "ours"). Keys, defaults and rules:
# docs/config.md. Every key of the environment is written out.
#
# The paper trains each algorithm for 500 episodes and averages 100 random
# runs (Fig. 4, fixed users); those belong to the training/experiment
# drivers, not to this file's env section.

seed: 0

env:
  area_m: 28000.0            # Table 2: 28000 x 28000 m^2 coverage maps
  grid:
    cells: 64                # ours: the paper gives no grid size (64 x 64 cells of 437.5 m)

  terrain:
    source: synthetic        # ours: seeded fractal relief; set "file" and dem_path for a DEM
    relief_m: 300.0          # ours
    forest_fraction: 0.3     # ours (the paper uses forest cover datasets)
    seed: null               # the run's seed
    dem_path: ""
    forest_path: ""
    forest_classes: [1]
    forest_resampling: mode
    center: null             # the DEM's centre
    center_is_lonlat: true

  radio:
    carrier_hz: 2.0e+09      # ours: the paper does not print fc
    diffraction: bullington  # ours: the paper's KED term without its expressions (ITU-R P.526)
    earth_k: 1.3333333333333333  # ours: effective Earth radius factor 4/3
    forest_loss_db: 5.0      # paper, section II-A: F_j = 5 dB in forest
    canopy_height_m: 20.0    # ours

  users:
    count: 15                # Table 2: terrestrial users
    height_m: 1.5            # Table 2: users height
    max_spread_m: 10000.0    # Table 2: max distance between users
    mobility: static         # the paper's users do not move
    speed_m_per_step: 0.0

  bs:
    height_m: 10.0           # Table 2: BS height
    power_dbm: 36.98         # Table 2: BS power

  uavs:
    count: 1                 # Table 2: relay UAVs
    power_dbm: 36.98         # Table 2: UAV power
    min_height_m: 10.0       # Table 2: relay height 10 - 300 m
    max_height_m: 300.0
    start: above_bs          # ours
    start_height_m: 100.0    # ours

  movement:
    max_horizontal_m: 500.0  # ours: per step and axis at |action| = 1
    max_vertical_m: 30.0     # ours

  episode:
    steps: 100               # ours: the paper gives no episode length

  scenario:
    redraw: per_run          # Fig. 4: a fixed users scenario

  reward:                    # eqs. 10-14
    c1: 1.0
    c2: 1.0
    c3: 1.0
    r1: step                 # eqs. 10-11: 0 on a step that tried to leave
    r2: signed               # the reading of eq. 12 by section II-C's text
    r3: printed              # eq. 13: min P / mean |P|
    backhaul_min_dbm: null
    backhaul_penalty: 1.0

  observation:
    mode: pca_stack          # E-TD3: the current and 3 previous compressed maps
    min_dbm: -150.0          # ours: map normalisation range
    max_dbm: -40.0

  pca:
    mode: rows               # Fig. 3: a map's rows are the samples
    n_components: null
    fraction: null
    variance: 0.995          # section III: 99.5% variance (about 22% of the features)
    stack_depth: 4           # Algorithm 1: C_pca-3 .. C_pca
    fit_batch_maps: 100      # Algorithm 1: batch_size 100
    warmup_maps: 100         # ours
    fit_while_acting: true   # Algorithm 1: partial fits while acting

# Table 3, for the agents (validated by their owner, not by the env).
agent:
  td3:
    actor_lr: 1.0e-3
    critic_lr: 4.0e-4
    gamma: 0.99
  td3_pca:
    actor_lr: 1.0e-3
    critic_lr: 5.0e-4
    gamma: 0.95
  etd3:
    actor_lr: 1.0e-5
    critic_lr: 6.4e-4
    gamma: 0.95
  batch_size: 100
  preactivation_penalty: 0.0   # Fujimoto's TD3: no saturation penalty
  warmup_hold_steps: 1         # Fujimoto's TD3: a new random action per step
  warmup_start: env            # every episode starts above the BS
  tau: 0.005
