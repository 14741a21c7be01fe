name: half-lg
label: 1/2 l^g
group: reconstruction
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
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed0
  wall_s: 617.4
  env_steps: 811712
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed1
  wall_s: 442.85
  env_steps: 750656
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed2
  wall_s: 336.49
  env_steps: 829248
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed3
  wall_s: 569.49
  env_steps: 792192
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed4
  wall_s: 606.99
  env_steps: 785888
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
