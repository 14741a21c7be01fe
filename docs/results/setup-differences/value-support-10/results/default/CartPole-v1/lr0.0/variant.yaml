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
- 5
- 6
- 7
- 8
- 9
protocol: greedy
seeds_planned:
- 0
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
- 9
training_steps: 10000
pretrain_steps: 0
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 160.81
  env_steps: 6843
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 1
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 173.49
  env_steps: 6824
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 2
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 112.53
  env_steps: 6902
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 3
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 103.8
  env_steps: 6771
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 4
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 99.1
  env_steps: 6971
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 5
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed5
  wall_s: 97.51
  env_steps: 7132
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 6
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed6
  wall_s: 90.02
  env_steps: 6943
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 7
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed7
  wall_s: 90.43
  env_steps: 6855
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 8
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed8
  wall_s: 101.38
  env_steps: 7176
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 9
  run_dir: docs/results/setup-differences/value-support-10/runs/default/CartPole-v1/lr0.0/seed9
  wall_s: 105.15
  env_steps: 7090
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
