# make reproduce PART=table3: the comparison with Table 3 of the paper (per-algorithm actor
# and critic rates, discounts, batch 100) on the learnable formulation of configs/quick.yaml.
description: compare with Table 3's rates, batch and discounts
config: ../quick.yaml
set:
  - agent.batch_size=100
  - agent.td3.actor_lr=1e-3
  - agent.td3.critic_lr=4e-4
  - agent.td3.gamma=0.99
  - agent.td3_pca.actor_lr=1e-3
  - agent.td3_pca.critic_lr=5e-4
  - agent.td3_pca.gamma=0.95
  - agent.etd3.actor_lr=1e-5
  - agent.etd3.critic_lr=6.4e-4
  - agent.etd3.gamma=0.95
algos: [td3, td3_pca, etd3]
seeds: 0-19
episodes: 300
out: quick-table3
report: {oracle_episodes: 1}
