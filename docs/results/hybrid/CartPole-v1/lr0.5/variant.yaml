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
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed0
  wall_s: 551.14
  env_steps: 813344
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed1
  wall_s: 252.24
  env_steps: 786144
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed2
  wall_s: 329.68
  env_steps: 831552
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed3
  wall_s: 641.26
  env_steps: 839136
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed4
  wall_s: 407.52
  env_steps: 831072
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
