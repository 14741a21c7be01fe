name: muzero
label: MuZero
group: default
weight: '0.0'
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
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 639.73
  env_steps: 675552
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 427.03
  env_steps: 727360
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 416.06
  env_steps: 684160
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 291.12
  env_steps: 691872
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 516.61
  env_steps: 683872
  commit: 0164aa0683d21ef5ec35bf80b5ff92412f19ee21
