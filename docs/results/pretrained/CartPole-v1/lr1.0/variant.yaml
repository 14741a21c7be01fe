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
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed0
  wall_s: 660.58
  env_steps: 1037152
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed1
  wall_s: 358.83
  env_steps: 1006048
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed2
  wall_s: 504.25
  env_steps: 1023168
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed3
  wall_s: 809.26
  env_steps: 1027840
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed4
  wall_s: 375.5
  env_steps: 1082048
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
