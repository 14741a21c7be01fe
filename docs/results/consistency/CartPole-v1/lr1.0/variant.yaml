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
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed0
  wall_s: 500.82
  env_steps: 759648
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed1
  wall_s: 230.52
  env_steps: 703616
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed2
  wall_s: 270.69
  env_steps: 744512
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed3
  wall_s: 626.89
  env_steps: 770496
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed4
  wall_s: 659.59
  env_steps: 788736
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
