# make reproduce PART=medium: the comparison on the medium preset (configs/medium.yaml).
description: TD3, TD3-PCA, E-TD3 x 10 seeds x 300 episodes, medium preset
config: ../medium.yaml
algos: [td3, td3_pca, etd3]
seeds: 0-9
episodes: 300
out: medium
report: {oracle_episodes: 1}
