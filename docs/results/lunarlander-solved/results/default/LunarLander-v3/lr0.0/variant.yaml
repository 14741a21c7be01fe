name: muzero
label: MuZero
group: default
weight: '0.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
protocol: greedy
seeds_planned:
- 0
- 1
- 2
training_steps: 30000
pretrain_steps: 0
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/lunarlander-solved/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 1348.52
  env_steps: 303424
  commit: ba15c98eb0ae14d6168f49d0b44769132db9a10b
- seed: 1
  run_dir: docs/results/lunarlander-solved/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 784.99
  env_steps: 302272
  commit: 6722424529d6997e3afe53ce9fd02b75879f1103
- seed: 2
  run_dir: docs/results/lunarlander-solved/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 855.55
  env_steps: 303552
  commit: 6722424529d6997e3afe53ce9fd02b75879f1103
