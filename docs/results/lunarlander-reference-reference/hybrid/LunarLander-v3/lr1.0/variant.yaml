name: lg-lc
label: l^g + l^c
group: hybrid
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
- 3
- 4
protocol: reference
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 808.57
  env_steps: 60334
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 747.22
  env_steps: 60455
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 807.17
  env_steps: 60288
- seed: 3
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/hybrid/LunarLander-v3/lr1.0/seed3
  wall_s: 1029.51
  env_steps: 60202
- seed: 4
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/hybrid/LunarLander-v3/lr1.0/seed4
  wall_s: 690.71
  env_steps: 60289
