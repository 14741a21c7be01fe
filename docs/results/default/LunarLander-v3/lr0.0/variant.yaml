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
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 383.34
  env_steps: 1103648
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 378.3
  env_steps: 1117504
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 383.25
  env_steps: 1161760
  commit: null
