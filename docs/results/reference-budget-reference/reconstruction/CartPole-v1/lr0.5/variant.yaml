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
- 5
- 6
- 7
- 8
- 9
protocol: reference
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
overrides:
  reconstruction_weight: 0.5
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed0
  wall_s: 523.92
  env_steps: 6860
- seed: 1
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed1
  wall_s: 153.11
  env_steps: 6916
- seed: 2
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed2
  wall_s: 153.17
  env_steps: 6754
- seed: 3
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed3
  wall_s: 3646.63
  env_steps: 6919
- seed: 4
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed4
  wall_s: 127.01
  env_steps: 6817
- seed: 5
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed5
  wall_s: 111.94
  env_steps: 6767
- seed: 6
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed6
  wall_s: 125.32
  env_steps: 6831
- seed: 7
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed7
  wall_s: 113.76
  env_steps: 6846
- seed: 8
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed8
  wall_s: 106.78
  env_steps: 6742
- seed: 9
  run_dir: docs/results/experiments/paper-cartpole-reference-budget/runs/reconstruction/CartPole-v1/lr0.5/seed9
  wall_s: 148.64
  env_steps: 6753
