name: muzero
label: MuZero
group: default
weight: '0.0'
env: LunarLander-v3
seeds:
- 0
protocol: greedy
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
