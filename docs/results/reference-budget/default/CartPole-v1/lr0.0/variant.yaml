name: muzero
label: MuZero
group: default
weight: '0.0'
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
protocol: greedy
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
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 455.75
  env_steps: 7031
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 143.05
  env_steps: 6820
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 128.67
  env_steps: 6804
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 163.94
  env_steps: 6921
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 172.61
  env_steps: 7093
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed5
  wall_s: 120.64
  env_steps: 6975
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed6
  wall_s: 140.04
  env_steps: 7083
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed7
  wall_s: 118.04
  env_steps: 6887
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed8
  wall_s: 120.27
  env_steps: 6826
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/default/CartPole-v1/lr0.0/seed9
  wall_s: 119.04
  env_steps: 6977
