name: lg-lc-pre
label: l^g + l^c pre
group: pretrained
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
pretrain_steps: 5000
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
  pretrain_steps: 5000
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander/runs/pretrained/LunarLander-v3/lr1.0/seed0
  wall_s: 441.17
  env_steps: 1416064
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander/runs/pretrained/LunarLander-v3/lr1.0/seed1
  wall_s: 411.48
  env_steps: 1384960
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander/runs/pretrained/LunarLander-v3/lr1.0/seed2
  wall_s: 400.73
  env_steps: 1352384
  commit: null
