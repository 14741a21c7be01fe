name: lg
label: l^g
group: reconstruction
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
  reconstruction_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander/runs/reconstruction/LunarLander-v3/lr1.0/seed0
  wall_s: 339.76
  env_steps: 1074016
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander/runs/reconstruction/LunarLander-v3/lr1.0/seed1
  wall_s: 396.32
  env_steps: 1203200
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander/runs/reconstruction/LunarLander-v3/lr1.0/seed2
  wall_s: 384.58
  env_steps: 1140928
  commit: null
