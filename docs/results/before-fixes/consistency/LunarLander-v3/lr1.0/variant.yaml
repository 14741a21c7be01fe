name: lc
label: l^c
group: consistency
weight: '1.0'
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
overrides:
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander/runs/consistency/LunarLander-v3/lr1.0/seed0
  wall_s: 354.22
  env_steps: 1120800
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander/runs/consistency/LunarLander-v3/lr1.0/seed1
  wall_s: 347.19
  env_steps: 1169504
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander/runs/consistency/LunarLander-v3/lr1.0/seed2
  wall_s: 331.56
  env_steps: 1084704
  commit: null
