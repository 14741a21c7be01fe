name: half-lg-half-lc
label: 1/2 l^g + 1/2 l^c
group: hybrid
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
  consistency_weight: 0.5
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr0.5/seed0
  wall_s: 185.49
  env_steps: 814464
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr0.5/seed1
  wall_s: 137.39
  env_steps: 867264
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr0.5/seed2
  wall_s: 129.27
  env_steps: 862720
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr0.5/seed3
  wall_s: 131.03
  env_steps: 765824
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/hybrid/CartPole-v1/lr0.5/seed4
  wall_s: 102.17
  env_steps: 766016
  commit: null
