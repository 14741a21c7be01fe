name: lg
label: l^g
group: reconstruction
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
- 3
- 4
protocol: reference
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/reconstruction/LunarLander-v3/lr1.0/seed0
  wall_s: 697.52
  env_steps: 60471
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/reconstruction/LunarLander-v3/lr1.0/seed1
  wall_s: 660.7
  env_steps: 60415
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/reconstruction/LunarLander-v3/lr1.0/seed2
  wall_s: 652.35
  env_steps: 60415
- seed: 3
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/reconstruction/LunarLander-v3/lr1.0/seed3
  wall_s: 1039.12
  env_steps: 60480
- seed: 4
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/reconstruction/LunarLander-v3/lr1.0/seed4
  wall_s: 553.7
  env_steps: 60372
