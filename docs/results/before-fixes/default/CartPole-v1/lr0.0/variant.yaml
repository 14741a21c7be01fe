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
protocol: greedy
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
  run_dir: docs/results/experiments/paper-cartpole/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 253.45
  env_steps: 745760
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 129.2
  env_steps: 792608
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 119.99
  env_steps: 760192
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 119.88
  env_steps: 746912
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 94.15
  env_steps: 656064
  commit: null
