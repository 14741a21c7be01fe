name: lg-lc-pre
label: l^g + l^c pre
group: pretrained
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
pretrain_steps: 5000
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
  pretrain_steps: 5000
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/pretrained/CartPole-v1/lr1.0/seed0
  wall_s: 200.26
  env_steps: 1185216
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/pretrained/CartPole-v1/lr1.0/seed1
  wall_s: 172.64
  env_steps: 1114048
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/pretrained/CartPole-v1/lr1.0/seed2
  wall_s: 186.9
  env_steps: 1151424
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/pretrained/CartPole-v1/lr1.0/seed3
  wall_s: 141.02
  env_steps: 1015648
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/pretrained/CartPole-v1/lr1.0/seed4
  wall_s: 139.59
  env_steps: 983904
  commit: null
