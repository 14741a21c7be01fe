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
  reconstruction_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr1.0/seed0
  wall_s: 295.97
  env_steps: 752384
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr1.0/seed1
  wall_s: 143.97
  env_steps: 884384
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr1.0/seed2
  wall_s: 122.83
  env_steps: 804928
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr1.0/seed3
  wall_s: 124.5
  env_steps: 819008
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/reconstruction/CartPole-v1/lr1.0/seed4
  wall_s: 99.64
  env_steps: 750208
  commit: null
