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
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed0
  wall_s: 567.37
  env_steps: 756640
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed1
  wall_s: 297.7
  env_steps: 726016
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed2
  wall_s: 243.79
  env_steps: 743008
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed3
  wall_s: 633.4
  env_steps: 758272
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed4
  wall_s: 619.14
  env_steps: 759232
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
