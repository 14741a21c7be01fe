name: lg
label: l^g
group: reconstruction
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
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed0
  wall_s: 1789.91
  env_steps: 7025
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed1
  wall_s: 165.15
  env_steps: 6760
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed2
  wall_s: 163.08
  env_steps: 6819
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed3
  wall_s: 193.55
  env_steps: 7062
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed4
  wall_s: 182.69
  env_steps: 6865
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed5
  wall_s: 132.9
  env_steps: 6785
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed6
  wall_s: 130.51
  env_steps: 7215
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed7
  wall_s: 151.63
  env_steps: 6984
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed8
  wall_s: 109.29
  env_steps: 6796
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr1.0/seed9
  wall_s: 189.96
  env_steps: 7044
