name: lg-lc
label: l^g + l^c
group: hybrid
weight: '1.0'
env: CartPole-v1
seeds:
- 0
- 1
- 2
protocol: reference
seeds_planned:
- 0
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
- 9
training_steps: 10000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed0
  wall_s: 580.65
  env_steps: 6883
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed1
  wall_s: 175.75
  env_steps: 6974
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed2
  wall_s: 197.68
  env_steps: 7189
