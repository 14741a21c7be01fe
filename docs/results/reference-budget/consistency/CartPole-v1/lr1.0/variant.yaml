name: lc
label: l^c
group: consistency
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
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed0
  wall_s: 404.54
  env_steps: 6886
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed1
  wall_s: 167.04
  env_steps: 6952
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed2
  wall_s: 160.38
  env_steps: 6757
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed3
  wall_s: 240.1
  env_steps: 6829
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed4
  wall_s: 179.31
  env_steps: 6763
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed5
  wall_s: 127.74
  env_steps: 6917
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed6
  wall_s: 1921.9
  env_steps: 6945
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed7
  wall_s: 132.72
  env_steps: 6914
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed8
  wall_s: 134.4
  env_steps: 6881
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/consistency/CartPole-v1/lr1.0/seed9
  wall_s: 161.67
  env_steps: 6751
