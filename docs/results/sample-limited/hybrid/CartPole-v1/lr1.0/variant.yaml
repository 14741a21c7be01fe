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
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 10000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/hybrid/CartPole-v1/lr1.0/seed0
  wall_s: 74.23
  env_steps: 6932
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/hybrid/CartPole-v1/lr1.0/seed1
  wall_s: 73.99
  env_steps: 7065
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/hybrid/CartPole-v1/lr1.0/seed2
  wall_s: 76.83
  env_steps: 7135
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/hybrid/CartPole-v1/lr1.0/seed3
  wall_s: 81.4
  env_steps: 7034
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/hybrid/CartPole-v1/lr1.0/seed4
  wall_s: 76.25
  env_steps: 6899
