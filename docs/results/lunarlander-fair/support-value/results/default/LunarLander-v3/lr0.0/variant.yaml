name: muzero
label: MuZero
group: default
weight: '0.0'
env: LunarLander-v3
seeds:
- 2007
- 2008
- 2009
protocol: greedy
seeds_planned:
- 2007
- 2008
- 2009
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 0.0
  consistency_weight: 0.0
runs:
- seed: 2007
  run_dir: docs/results/lunarlander-fair/support-value/runs/default/LunarLander-v3/lr0.0/seed2007
  wall_s: 1649.1
  env_steps: 302432
  commit: aa1a4d6e7543aec47a9d6d3755a828d84c803277
- seed: 2008
  run_dir: docs/results/lunarlander-fair/support-value/runs/default/LunarLander-v3/lr0.0/seed2008
  wall_s: 1586.26
  env_steps: 302336
  commit: aa1a4d6e7543aec47a9d6d3755a828d84c803277
- seed: 2009
  run_dir: docs/results/lunarlander-fair/support-value/runs/default/LunarLander-v3/lr0.0/seed2009
  wall_s: 1333.41
  env_steps: 301920
  commit: aa1a4d6e7543aec47a9d6d3755a828d84c803277
