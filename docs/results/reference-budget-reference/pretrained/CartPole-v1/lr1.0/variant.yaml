name: lg-lc-pre
label: l^g + l^c pre
group: pretrained
weight: '1.0'
env: CartPole-v1
seeds:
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
pretrain_steps: 5000
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
  pretrain_steps: 5000
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed0
  wall_s: 190.39
  env_steps: 10278
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed1
  wall_s: 190.45
  env_steps: 10410
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed2
  wall_s: 243.21
  env_steps: 10223
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed3
  wall_s: 250.35
  env_steps: 10210
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed4
  wall_s: 223.81
  env_steps: 10370
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed5
  wall_s: 173.33
  env_steps: 10464
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed6
  wall_s: 169.79
  env_steps: 10427
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed7
  wall_s: 177.3
  env_steps: 10082
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed8
  wall_s: 170.92
  env_steps: 10093
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/pretrained/CartPole-v1/lr1.0/seed9
  wall_s: 310.93
  env_steps: 10084
