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
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed0
  wall_s: 379.95
  env_steps: 6909
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 1
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed1
  wall_s: 259.62
  env_steps: 6855
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 2
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed2
  wall_s: 298.89
  env_steps: 6748
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 3
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed3
  wall_s: 248.99
  env_steps: 6909
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 4
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed4
  wall_s: 231.01
  env_steps: 7146
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 5
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed5
  wall_s: 253.16
  env_steps: 7029
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 6
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed6
  wall_s: 265.84
  env_steps: 6906
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 7
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed7
  wall_s: 257.66
  env_steps: 6908
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 8
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed8
  wall_s: 232.26
  env_steps: 7039
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
- seed: 9
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed9
  wall_s: 223.15
  env_steps: 6761
  commit: 5d33160878795aebe4ce652b26d451adf6e48397
