name: lg
label: l^g
group: reconstruction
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
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed0
  wall_s: 564.44
  env_steps: 776416
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed1
  wall_s: 496.78
  env_steps: 758944
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed2
  wall_s: 441.26
  env_steps: 791616
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed3
  wall_s: 609.51
  env_steps: 773504
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed4
  wall_s: 592.2
  env_steps: 761728
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
