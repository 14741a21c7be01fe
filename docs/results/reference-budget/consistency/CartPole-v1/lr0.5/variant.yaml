name: half-lc
label: 1/2 l^c
group: consistency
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
  consistency_weight: 0.5
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed0
  wall_s: 1785.12
  env_steps: 6759
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed1
  wall_s: 138.54
  env_steps: 6816
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed2
  wall_s: 151.87
  env_steps: 6759
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed3
  wall_s: 167.45
  env_steps: 6812
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed4
  wall_s: 312.9
  env_steps: 6757
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed5
  wall_s: 129.53
  env_steps: 6769
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed6
  wall_s: 110.44
  env_steps: 7059
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed7
  wall_s: 126.66
  env_steps: 6891
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed8
  wall_s: 123.11
  env_steps: 6872
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr0.5/seed9
  wall_s: 165.03
  env_steps: 6842
