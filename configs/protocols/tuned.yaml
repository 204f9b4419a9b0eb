# make reproduce PART=tuned: 20 seeds x 300 episodes with the rates tune.yaml chose
# (tune/chosen.txt); runs trained identically in quick-compare are copied, not trained again.
description: TD3, TD3-PCA, E-TD3 x 20 seeds x 300 episodes with the tuned rates
config: ../quick.yaml
set_from: tune/chosen.txt
after: tune
algos: [td3, td3_pca, etd3]
seeds: 0-19
episodes: 300
out: quick-tuned
reuse: [quick-compare]
report: {oracle_episodes: 1}
