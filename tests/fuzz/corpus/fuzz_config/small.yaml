seed: 3
env:
  grid:
    cells: 16
  pca:
    n_components: 4
agent:
  td3:
    actor_lr: 5.0e-4
