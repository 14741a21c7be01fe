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
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/reconstruction/CartPole-v1/lr1.0/seed0
  wall_s: 72.13
  env_steps: 6943
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/reconstruction/CartPole-v1/lr1.0/seed1
  wall_s: 70.64
  env_steps: 6912
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/reconstruction/CartPole-v1/lr1.0/seed2
  wall_s: 70.47
  env_steps: 7133
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/reconstruction/CartPole-v1/lr1.0/seed3
  wall_s: 129.17
  env_steps: 6763
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/reconstruction/CartPole-v1/lr1.0/seed4
  wall_s: 69.13
  env_steps: 6948
