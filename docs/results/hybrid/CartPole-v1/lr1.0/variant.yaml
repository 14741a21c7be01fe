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
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed0
  wall_s: 527.12
  env_steps: 802208
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed1
  wall_s: 243.75
  env_steps: 772608
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed2
  wall_s: 312.21
  env_steps: 830560
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed3
  wall_s: 611.34
  env_steps: 821280
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed4
  wall_s: 357.61
  env_steps: 840608
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
