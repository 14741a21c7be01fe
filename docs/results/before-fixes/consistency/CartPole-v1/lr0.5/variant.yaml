name: half-lc
label: 1/2 l^c
group: consistency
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
  consistency_weight: 0.5
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr0.5/seed0
  wall_s: 193.91
  env_steps: 779680
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr0.5/seed1
  wall_s: 147.53
  env_steps: 893376
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr0.5/seed2
  wall_s: 121.12
  env_steps: 822944
  commit: null
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr0.5/seed3
  wall_s: 124.44
  env_steps: 783488
  commit: null
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole/runs/consistency/CartPole-v1/lr0.5/seed4
  wall_s: 96.65
  env_steps: 646624
  commit: null
