name: muzero
label: MuZero
group: default
weight: '0.0'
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
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 648.67
  env_steps: 60397
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 449.49
  env_steps: 60307
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 736.19
  env_steps: 60273
- seed: 3
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/default/LunarLander-v3/lr0.0/seed3
  wall_s: 811.74
  env_steps: 60474
- seed: 4
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/default/LunarLander-v3/lr0.0/seed4
  wall_s: 626.15
  env_steps: 60247
