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
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed0
  wall_s: 368.69
  env_steps: 7071
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed1
  wall_s: 134.83
  env_steps: 6772
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed2
  wall_s: 120.6
  env_steps: 7010
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed3
  wall_s: 113.09
  env_steps: 6836
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed4
  wall_s: 101.36
  env_steps: 6987
