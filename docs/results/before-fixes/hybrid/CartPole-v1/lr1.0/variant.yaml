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
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr1.0/seed0
  wall_s: 156.53
  env_steps: 897184
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr1.0/seed1
  wall_s: 139.99
  env_steps: 880960
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr1.0/seed2
  wall_s: 134.4
  env_steps: 905792
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr1.0/seed3
  wall_s: 120.39
  env_steps: 743168
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr1.0/seed4
  wall_s: 103.9
  env_steps: 774048
  commit: null
