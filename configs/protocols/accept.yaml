# make reproduce PART=accept: TD3, TD3-PCA and E-TD3, 10 seeds x 300 episodes on the quick
# preset (docs/reproduction.md). Its runs are seeds 0-9 of compare's folder.
description: TD3, TD3-PCA, E-TD3 x 10 seeds x 300 episodes, quick preset
config: ../quick.yaml
algos: [td3, td3_pca, etd3]
seeds: 0-9
episodes: 300
out: quick-compare
report: {oracle_episodes: 1}
