# make reproduce PART=tune: the same learning-rate grid for each algorithm on the study seeds
# (bench/studies/learning_study.py tune); writes tune/tune.md and tune/chosen.txt, which tuned.yaml reads.
description: the learning-rate grid of the learning study, study seeds 100-104
kind: study
study: {script: ../../bench/studies/learning_study.py, command: tune}
config: ../quick.yaml
algos: [td3, td3_pca, etd3]
seeds: 100-104
episodes: 150
out: tune
