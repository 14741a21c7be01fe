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
  run_dir: docs/results/experiments/paper-lunarlander/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 342.09
  env_steps: 1089088
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 279.3
  env_steps: 961536
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 284.74
  env_steps: 959840
  commit: null
