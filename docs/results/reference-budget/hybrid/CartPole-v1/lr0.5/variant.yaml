name: half-lg-half-lc
label: 1/2 l^g + 1/2 l^c
group: hybrid
weight: '0.5'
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
overrides:
  reconstruction_weight: 0.5
  consistency_weight: 0.5
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed0
  wall_s: 769.52
  env_steps: 6933
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed1
  wall_s: 182.89
  env_steps: 7026
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed2
  wall_s: 197.56
  env_steps: 6797
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed3
  wall_s: 158.37
  env_steps: 6821
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed4
  wall_s: 127.69
  env_steps: 6894
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed5
  wall_s: 130.64
  env_steps: 7052
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed6
  wall_s: 115.54
  env_steps: 6761
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed7
  wall_s: 137.11
  env_steps: 6997
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed8
  wall_s: 127.22
  env_steps: 6909
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr0.5/seed9
  wall_s: 224.36
  env_steps: 7031
