name: half-lg
label: 1/2 l^g
group: reconstruction
weight: '0.5'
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
overrides:
  reconstruction_weight: 0.5
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr0.5/seed0
  wall_s: 190.4
  env_steps: 799296
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr0.5/seed1
  wall_s: 146.68
  env_steps: 811040
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr0.5/seed2
  wall_s: 130.76
  env_steps: 861760
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr0.5/seed3
  wall_s: 143.59
  env_steps: 822496
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr0.5/seed4
  wall_s: 100.21
  env_steps: 712704
  commit: null
