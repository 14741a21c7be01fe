name: lg-lc
label: l^g + l^c
group: hybrid
weight: '1.0'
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
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 2007
  run_dir: docs/results/lunarlander-fair/support-value/runs/hybrid/LunarLander-v3/lr1.0/seed2007
  wall_s: 1867.5
  env_steps: 302496
  commit: aa1a4d6e7543aec47a9d6d3755a828d84c803277
- seed: 2008
  run_dir: docs/results/lunarlander-fair/support-value/runs/hybrid/LunarLander-v3/lr1.0/seed2008
  wall_s: 1465.12
  env_steps: 302400
  commit: aa1a4d6e7543aec47a9d6d3755a828d84c803277
- seed: 2009
  run_dir: docs/results/lunarlander-fair/support-value/runs/hybrid/LunarLander-v3/lr1.0/seed2009
  wall_s: 1312.77
  env_steps: 302176
  commit: aa1a4d6e7543aec47a9d6d3755a828d84c803277
