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
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 67.53
  env_steps: 6737
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 63.57
  env_steps: 6889
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 66.37
  env_steps: 6871
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 72.33
  env_steps: 6897
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 67.55
  env_steps: 6925
