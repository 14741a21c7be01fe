name: lg-lc
label: l^g + l^c
group: hybrid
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
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed3
  wall_s: 124.0
  env_steps: 6751
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed4
  wall_s: 134.61
  env_steps: 6850
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed5
  wall_s: 161.31
  env_steps: 6986
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed6
  wall_s: 134.32
  env_steps: 6943
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed7
  wall_s: 129.23
  env_steps: 6994
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed8
  wall_s: 126.1
  env_steps: 7007
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/hybrid/CartPole-v1/lr1.0/seed9
  wall_s: 226.57
  env_steps: 6785
