name: lg-lc
label: l^g + l^c
group: hybrid
weight: '1.0'
env: CartPole-v1
seeds:
- 0
- 1
- 2
seeds_planned:
- 0
- 1
- 2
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
