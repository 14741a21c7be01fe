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
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr1.0/seed0
  wall_s: 284.69
  env_steps: 737600
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr1.0/seed1
  wall_s: 144.72
  env_steps: 904384
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr1.0/seed2
  wall_s: 130.81
  env_steps: 808960
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr1.0/seed3
  wall_s: 118.26
  env_steps: 779392
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr1.0/seed4
  wall_s: 96.58
  env_steps: 724512
  commit: null
