# make reproduce PART=compare: 20 seeds x 300 episodes each on the learnable default, in
# accept's folder (accept's runs are its seeds 0-9).
description: TD3, TD3-PCA, E-TD3 x 20 seeds x 300 episodes, quick preset
config: ../quick.yaml
algos: [td3, td3_pca, etd3]
seeds: 0-19
episodes: 300
out: quick-compare
report: {oracle_episodes: 1}
