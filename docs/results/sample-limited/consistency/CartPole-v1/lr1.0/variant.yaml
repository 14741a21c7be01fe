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
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/consistency/CartPole-v1/lr1.0/seed0
  wall_s: 67.27
  env_steps: 6769
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/consistency/CartPole-v1/lr1.0/seed1
  wall_s: 68.46
  env_steps: 6757
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/consistency/CartPole-v1/lr1.0/seed2
  wall_s: 70.22
  env_steps: 6916
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/consistency/CartPole-v1/lr1.0/seed3
  wall_s: 78.48
  env_steps: 6781
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited/runs/consistency/CartPole-v1/lr1.0/seed4
  wall_s: 69.15
  env_steps: 7181
