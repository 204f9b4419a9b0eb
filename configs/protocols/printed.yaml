# make reproduce PART=printed: the paper's printed readings (configs/paper-printed.yaml).
description: TD3, TD3-PCA, E-TD3 x 10 seeds x 300 episodes, the paper's printed readings
config: ../paper-printed.yaml
algos: [td3, td3_pca, etd3]
seeds: 0-9
episodes: 300
out: quick-printed
report: {oracle_episodes: 1}
