# make reproduce PART=ablate: E-TD3 without each of its elements, in the comparison's folder
# (its E-TD3 seeds 0-9 are the reference).
description: the four E-TD3 ablations x 10 seeds x 300 episodes, quick preset
config: ../quick.yaml
algos: [ablations]
seeds: 0-9
episodes: 300
out: quick-compare
report: {oracle_episodes: 1}
