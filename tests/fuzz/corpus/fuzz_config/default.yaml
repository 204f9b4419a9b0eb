# uavrelay configuration, every key resolved (docs/config.md)
seed: 0
env:
  area_m: 28000.0
  grid:
    cells: 64
  terrain:
    source: synthetic
    relief_m: 300.0
    forest_fraction: 0.3
    seed: null
    dem_path: ""
    forest_path: ""
    forest_classes: [1]
    forest_resampling: mode
    center: null
    center_is_lonlat: true
  radio:
    carrier_hz: 2.0e+09
    diffraction: bullington
    earth_k: 1.3333333333333333
    forest_loss_db: 5.0
    canopy_height_m: 20.0
  users:
    count: 15
    height_m: 1.5
    max_spread_m: 10000.0
    mobility: static
    speed_m_per_step: 0.0
  bs:
    height_m: 10.0
    power_dbm: 36.98
  uavs:
    count: 1
    power_dbm: 36.98
    min_height_m: 10.0
    max_height_m: 300.0
    start: above_bs
    start_height_m: 100.0
  movement:
    max_horizontal_m: 500.0
    max_vertical_m: 30.0
  episode:
    steps: 100
  scenario:
    redraw: per_run
  reward:
    c1: 1.0
    c2: 0.0
    c3: 1.0
    r1: overshoot
    r2: signed
    r3: normalised_min
    backhaul_min_dbm: null
    backhaul_penalty: 1.0
  observation:
    mode: pca_stack
    min_dbm: -150.0
    max_dbm: -40.0
    coverage_threshold_dbm: -100.0
  pca:
    mode: rows
    n_components: null
    fraction: null
    variance: 0.995
    stack_depth: 4
    fit_batch_maps: 100
    warmup_maps: 100
    fit_while_acting: false
