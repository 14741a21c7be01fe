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
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 10000
pretrain_steps: 0
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 78.72
  env_steps: 6745
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 137.15
  env_steps: 7071
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 224.8
  env_steps: 6910
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 137.53
  env_steps: 6888
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 122.64
  env_steps: 6841
